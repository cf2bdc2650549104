/*
 * record_feed: the radio MCU's side of the serial line, for test/cli/test_record.sh.
 *
 * Writes to stdout the byte stream a TrackBot radio MCU sends while the antenna sweeps: RSSI
 * records (and optionally SWEEP_START / SWEEP_STOP and other messages) encoded with
 * arrest_proto_encode() and sent through a sender arrest_link_t (HDLC data frames, sequence
 * numbers, retransmissions on NACK or timeout, drops after max_retries), on simulated time.
 * The line between the radio and the recorder is then impaired:
 *
 *   --faults   a schedule of faults whose effect on a receiver is exactly known: single bit
 *              flips, dropped or doubled bytes (each makes exactly one FCS error; the byte is
 *              never a flag or part of an escape, and the damaged frame is checked to fail its
 *              FCS), frames retransmitted after a NACK or a lost ACK (duplicates), frames the
 *              line doubles, frames lost on every try (the sender drops them: a sequence gap),
 *              garbage between frames (runts, FCS errors, overlong frames), line noise before
 *              the first flag, and messages a decoder must refuse (unknown id, other version,
 *              wrong length, step index or RSSI out of range, records without a step index,
 *              late records, STATUS / RANGE_RESULT messages, ACK frames of the radio).
 *   --noise P  random damage instead: per byte, with probability P each, a flipped bit, a lost
 *              byte, a doubled byte; whole frames lost or doubled; random garbage with flags
 *              and escapes. No counter is predicted, only the set of records that were sent.
 *
 * --expect FILE gets the trace rows (t_s,sweep,angle_deg,rssi_dbm, formatted independently of
 * arrest-record) that a correct receiver must write: with --faults exactly those rows, with --noise
 * the rows of every record sent (a receiver writes a subsequence). --counts FILE gets the
 * counters a receiver must report, key=value (exact with --faults).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "arrest/arrest.h"
#include "arrest/hdlc.h"
#include "arrest/link.h"
#include "arrest/proto.h"
#include "arrest/rng.h"

#define N_BINS ARREST_SWEEP_BINS
#define BEACON_MS 5u      /* 200 beacons/s */
#define SWEEP_MS 2000u    /* one revolution */
#define PERIOD_MS 6000u   /* decision period */
#define P_BEACON_LOST 0.3 /* over the air: no record at all */

typedef enum {
    P_CLEAN,
    P_FLIP_LOST,     /* first copy has a flipped bit; never sent again (the tap missed it) */
    P_FLIP_RETX,     /* first copy flipped; NACK; clean retransmission */
    P_DROPBYTE_LOST, /* first copy lost a byte */
    P_DUPBYTE_RETX,  /* first copy has a doubled byte; NACK; clean retransmission */
    P_LOST_ACK,      /* clean; the ACK is lost; the sender retransmits after rto: a duplicate */
    P_DOUBLED,       /* the line delivers the frame twice */
    P_DROPPED        /* lost on every try: the sender gives up (a gap in sequence numbers) */
} plan_t;

typedef enum { G_NONE, G_RUNT, G_CRC, G_LONG } garbage_t;

static struct {
    long sweeps;
    uint32_t seed;
    int faults;
    double noise;
    int sweep_msgs;
    int untagged;
    long sleep_ms;
    uint16_t first_id;
    uint64_t t0_ms;
    const char *expect_path;
    const char *counts_path;
} opt;

static arrest_rng_t rng;
static arrest_link_t tx;
static arrest_platform_t plat;
static uint32_t now_ms;
static plan_t cur_plan;
static int cur_try;
static FILE *out, *expect_fp;

/* what a receiver must count */
static struct {
    unsigned long frames, records, rows, crc, framing, noise, duplicates, lost, gaps, skipped,
        malformed, unknown, late, unplaced, other, acks, data_frames;
    int counters; /* the MCU's STATUS counter reports were sent (--faults) */
} want;

/* receiver model: frame counters (arrest/link.h) of delivered frames */
static int have_seq;
static uint16_t last_ctr;

static double uni(void)
{
    return (double)arrest_rng_uniform(&rng);
}

static uint32_t below(uint32_t n)
{
    return arrest_rng_next(&rng) % n;
}

/* CRC-16/X.25, bit by bit (independent of the library's table-free loop) */
static uint16_t crc_x25(const uint8_t *p, size_t n)
{
    uint16_t c = 0xFFFFu;
    size_t i;
    int b;
    for (i = 0; i < n; i++) {
        c ^= p[i];
        for (b = 0; b < 8; b++) {
            c = (uint16_t)((c & 1u) ? (c >> 1) ^ 0x8408u : c >> 1);
        }
    }
    return (uint16_t)(c ^ 0xFFFFu);
}

/* 1 if the bytes between the flags (escaped) of frame d[0..n) would pass the FCS check */
static int frame_checks(const uint8_t *d, size_t n)
{
    uint8_t u[512];
    size_t i, k = 0;
    int esc = 0;
    for (i = 1; i + 1 < n && k < sizeof(u); i++) {
        if (d[i] == 0x7D) {
            esc = 1;
            continue;
        }
        u[k++] = esc ? (uint8_t)(d[i] ^ 0x20u) : d[i];
        esc = 0;
    }
    if (k < 4) {
        return 0;
    }
    return crc_x25(u, k - 2) == (uint16_t)(u[k - 2] | (u[k - 1] << 8));
}

static void emit(const uint8_t *d, size_t n)
{
    if (n > 0 && fwrite(d, 1, n, out) != n) {
        perror("record_feed: write");
        exit(1);
    }
}

/* a position strictly between the flags whose byte is plain: not an escape, not escaped */
static size_t plain_pos(const uint8_t *d, size_t n)
{
    for (;;) {
        size_t i = 1 + below((uint32_t)(n - 2));
        if (d[i] != 0x7D && d[i - 1] != 0x7D) {
            return i;
        }
    }
}

static void emit_damaged(const uint8_t *d, size_t n, plan_t p)
{
    uint8_t b[512];
    size_t i, m;
    for (;;) {
        i = plain_pos(d, n);
        if (p == P_FLIP_LOST || p == P_FLIP_RETX) {
            uint8_t v;
            do {
                v = (uint8_t)(d[i] ^ (1u << below(8)));
            } while (v == 0x7E || v == 0x7D);
            memcpy(b, d, n);
            b[i] = v;
            m = n;
        } else if (p == P_DROPBYTE_LOST) {
            memcpy(b, d, i);
            memcpy(b + i, d + i + 1, n - i - 1);
            m = n - 1;
        } else {
            memcpy(b, d, i + 1);
            memcpy(b + i + 1, d + i, n - i);
            m = n + 1;
        }
        if (!frame_checks(b, m)) {
            break;
        }
    }
    want.crc++;
    emit(b, m);
}

static void emit_noisy(const uint8_t *d, size_t n)
{
    size_t i;
    if (uni() < 0.01) {
        return; /* the whole frame lost */
    }
    for (i = 0; i < n; i++) {
        uint8_t v = d[i];
        double u = uni();
        if (u < opt.noise) {
            continue; /* lost */
        }
        if (u < 2 * opt.noise) {
            v = (uint8_t)(v ^ (1u << below(8)));
        }
        emit(&v, 1);
        if (u >= 2 * opt.noise && u < 3 * opt.noise) {
            emit(&v, 1);
        }
    }
    if (uni() < 0.01) {
        emit(d, n); /* doubled */
    }
    if (uni() < 0.02) {
        uint8_t g[32];
        size_t k = 1 + below(sizeof(g));
        for (i = 0; i < k; i++) {
            g[i] = (uint8_t)below(256); /* anything, flags and escapes too */
        }
        emit(g, k);
    }
}

/* the sender link's UART: one call per transmitted frame */
static arrest_err_t uart_write(void *user, const uint8_t *d, size_t n)
{
    int k = cur_try++;
    (void)user;
    if (opt.noise > 0) {
        emit_noisy(d, n);
        return ARREST_OK;
    }
    if (cur_plan == P_DROPPED) {
        return ARREST_OK;
    }
    if (k == 0 && (cur_plan == P_FLIP_LOST || cur_plan == P_FLIP_RETX ||
                   cur_plan == P_DROPBYTE_LOST || cur_plan == P_DUPBYTE_RETX)) {
        emit_damaged(d, n, cur_plan);
        return ARREST_OK;
    }
    emit(d, n);
    want.frames++;
    if (k == 0 && cur_plan == P_DOUBLED) {
        emit(d, n);
        want.frames++;
    }
    return ARREST_OK;
}

static uint32_t clock_cb(void *user)
{
    (void)user;
    return now_ms;
}

/* An ACK names the frame by its counter and nonce (arrest/link.h); a NACK carries no payload. */
static void feed_sframe(arrest_hdlc_kind_t kind, uint8_t seq)
{
    uint8_t b[32];
    uint8_t echo[ARREST_LINK_ECHO];
    arrest_err_t n;
    echo[0] = (uint8_t)tx.tx_ctr;
    echo[1] = (uint8_t)(tx.tx_ctr >> 8);
    echo[2] = (uint8_t)tx.tx_nonce;
    echo[3] = (uint8_t)(tx.tx_nonce >> 8);
    echo[4] = (uint8_t)(tx.tx_nonce >> 16);
    echo[5] = (uint8_t)(tx.tx_nonce >> 24);
    n = arrest_hdlc_encode(kind, seq, echo, kind == ARREST_HDLC_ACK ? sizeof(echo) : 0u, b,
                           sizeof(b));
    arrest_link_input(&tx, b, (size_t)n);
}

static void emit_garbage(garbage_t g)
{
    uint8_t b[128];
    size_t n, i;
    if (g == G_NONE) {
        return;
    }
    for (;;) {
        n = g == G_RUNT ? 1 + below(3) : g == G_CRC ? 4 + below(37) : 70 + below(21);
        for (i = 0; i < n; i++) {
            do {
                b[i] = (uint8_t)below(256);
            } while (b[i] == 0x7E || b[i] == 0x7D);
        }
        /* as a frame between two flags it must fail: FCS wrong (a good FCS with another address
         * would count as framing, not as an FCS error) */
        if (g != G_CRC || crc_x25(b, n - 2) != (uint16_t)(b[n - 2] | (b[n - 1] << 8))) {
            break;
        }
    }
    if (g == G_CRC) {
        want.crc++;
    } else {
        want.framing++;
    }
    emit(b, n);
}

/* Send one payload through the radio's link under a plan; returns 1 if a receiver gets it. */
static int send_payload(const uint8_t *p, size_t len, plan_t plan)
{
    int delivered = 1;
    uint8_t seq = tx.tx_seq;
    uint16_t ctr = tx.tx_ctr;
    cur_plan = opt.noise > 0 ? P_CLEAN : plan;
    cur_try = 0;
    if (arrest_link_send(&tx, p, len) != ARREST_OK) {
        fprintf(stderr, "record_feed: link busy\n");
        exit(1);
    }
    switch (cur_plan) {
    case P_FLIP_RETX:
    case P_DUPBYTE_RETX:
        feed_sframe(ARREST_HDLC_NACK, seq); /* the receiver NACKs: retransmitted at once */
        feed_sframe(ARREST_HDLC_ACK, seq);
        break;
    case P_LOST_ACK:
        now_ms += tx.cfg.rto_ms; /* the ACK got lost: retransmitted after the timeout */
        arrest_link_poll(&tx);
        want.duplicates++;
        feed_sframe(ARREST_HDLC_ACK, seq);
        break;
    case P_DOUBLED:
        want.duplicates++;
        feed_sframe(ARREST_HDLC_ACK, seq);
        break;
    case P_DROPPED:
        while (arrest_link_busy(&tx)) {
            now_ms += tx.cfg.rto_ms;
            arrest_link_poll(&tx);
        }
        delivered = 0;
        break;
    case P_FLIP_LOST:
    case P_DROPBYTE_LOST:
        delivered = 0;
        feed_sframe(ARREST_HDLC_ACK, seq); /* the controller got it; the tap did not */
        break;
    default:
        feed_sframe(ARREST_HDLC_ACK, seq);
        break;
    }
    if (arrest_link_busy(&tx)) {
        fprintf(stderr, "record_feed: frame not acknowledged\n");
        exit(1);
    }
    now_ms += 1;
    if (delivered) {
        want.data_frames++;
        if (have_seq) {
            unsigned missing = (uint16_t)(ctr - last_ctr - 1u);
            if (missing != 0) {
                want.lost += missing;
                want.gaps++;
            }
        }
        have_seq = 1;
        last_ctr = ctr;
    }
    return delivered;
}

static int send_msg(const arrest_msg_t *m, plan_t plan)
{
    uint8_t p[ARREST_PROTO_MAX];
    arrest_err_t n = arrest_proto_encode(m, p, sizeof(p));
    if (n <= 0) {
        fprintf(stderr, "record_feed: encode: %s\n", arrest_strerror(n));
        exit(1);
    }
    return send_payload(p, (size_t)n, plan);
}

static plan_t pick_plan(void)
{
    double u;
    if (!opt.faults) {
        return P_CLEAN;
    }
    u = uni();
    if (u < 0.03) {
        return P_FLIP_LOST;
    }
    if (u < 0.06) {
        return P_FLIP_RETX;
    }
    if (u < 0.08) {
        return P_DROPBYTE_LOST;
    }
    if (u < 0.10) {
        return P_DUPBYTE_RETX;
    }
    if (u < 0.12) {
        return P_LOST_ACK;
    }
    if (u < 0.13) {
        return P_DOUBLED;
    }
    if (u < 0.15) {
        return P_DROPPED;
    }
    return P_CLEAN;
}

static garbage_t pick_garbage(void)
{
    double u;
    if (!opt.faults) {
        return G_NONE;
    }
    u = uni();
    return u < 0.01 ? G_RUNT : u < 0.02 ? G_CRC : u < 0.03 ? G_LONG : G_NONE;
}

static void fmt_time(char *b, size_t n, uint64_t t)
{
    snprintf(b, n, "%llu.%03llu", (unsigned long long)(t / 1000u), (unsigned long long)(t % 1000u));
}

/* the row of an accepted record, formatted from first principles */
static void expect_row(uint64_t t, long sweep, unsigned bin, int rssi)
{
    char ts[40];
    int tenths = (int)(bin * 3600u / N_BINS) - 1800;
    fmt_time(ts, sizeof(ts), t);
    fprintf(expect_fp, "%s,%ld,%s%d.%d,%d\n", ts, sweep, tenths < 0 ? "-" : "", abs(tenths) / 10,
            abs(tenths) % 10, rssi);
}

static void send_raw_record(const arrest_msg_t *m, int version, int truncate)
{
    uint8_t p[ARREST_PROTO_MAX];
    arrest_err_t n = arrest_proto_encode(m, p, sizeof(p));
    p[0] = (uint8_t)version;
    send_payload(p, (size_t)n - (size_t)truncate, P_CLEAN);
    want.malformed++;
}

static void usage(void)
{
    fprintf(stderr, "usage: record_feed [--seed N] [--sweeps N] [--faults | --noise P] "
            "[--no-sweep-msgs] [--untagged] [--first-id N] [--t0 MS] [--sleep-ms MS] "
            "[--expect FILE] [--counts FILE]\n");
    exit(2);
}

int main(int argc, char **argv)
{
    static const arrest_link_config_t lcfg = ARREST_LINK_CONFIG_INIT;
    arrest_pattern_t pat;
    uint64_t t = 0;
    uint16_t id16;
    long trace_id;
    long s;
    int i;
    opt.sweeps = 6;
    opt.seed = 1;
    opt.sweep_msgs = 1;
    opt.first_id = 1;
    opt.t0_ms = 5000;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--faults") == 0) {
            opt.faults = 1;
        } else if (strcmp(a, "--no-sweep-msgs") == 0) {
            opt.sweep_msgs = 0;
        } else if (strcmp(a, "--untagged") == 0) {
            opt.untagged = 1;
        } else if (v == NULL) {
            usage();
        } else if (strcmp(a, "--seed") == 0) {
            opt.seed = (uint32_t)strtoul(v, NULL, 10), i++;
        } else if (strcmp(a, "--sweeps") == 0) {
            opt.sweeps = strtol(v, NULL, 10), i++;
        } else if (strcmp(a, "--noise") == 0) {
            opt.noise = strtod(v, NULL), i++;
        } else if (strcmp(a, "--sleep-ms") == 0) {
            opt.sleep_ms = strtol(v, NULL, 10), i++;
        } else if (strcmp(a, "--first-id") == 0) {
            opt.first_id = (uint16_t)strtoul(v, NULL, 10), i++;
        } else if (strcmp(a, "--t0") == 0) {
            opt.t0_ms = strtoull(v, NULL, 10), i++;
        } else if (strcmp(a, "--expect") == 0) {
            opt.expect_path = v, i++;
        } else if (strcmp(a, "--counts") == 0) {
            opt.counts_path = v, i++;
        } else {
            usage();
        }
    }
    if ((opt.untagged && !opt.sweep_msgs) || opt.first_id == 0 || (opt.faults && opt.noise > 0)) {
        usage();
    }
    out = stdout;
    expect_fp = fopen(opt.expect_path != NULL ? opt.expect_path : "/dev/null", "w");
    if (expect_fp == NULL) {
        perror("record_feed: --expect");
        return 1;
    }
    arrest_rng_seed(&rng, opt.seed);
    arrest_pattern_model(&pat);
    plat.clock_ms = clock_cb;
    plat.uart_write = uart_write;
    if (arrest_link_init(&tx, &lcfg, &plat, NULL, NULL) != ARREST_OK) {
        return 1;
    }

    if (opt.faults) {
        /* line noise before the first flag: a partial frame at start-up */
        uint8_t junk[17];
        for (i = 0; i < (int)sizeof(junk); i++) {
            do {
                junk[i] = (uint8_t)below(256);
            } while (junk[i] == 0x7E);
        }
        emit(junk, sizeof(junk));
        want.noise = sizeof(junk);
    }

    id16 = opt.first_id;
    trace_id = opt.first_id;
    for (s = 0; s < opt.sweeps; s++) {
        int dir = (s % 2 == 0) ? ARREST_DIR_CCW : ARREST_DIR_CW;
        unsigned start_bin = N_BINS / 2;
        double bearing = 40.0 + 3.0 * (double)s;
        double dist = 5.0 - 0.1 * (double)s;
        uint64_t t_sweep = opt.t0_ms + (uint64_t)s * PERIOD_MS;
        int have_bin = 0;
        unsigned last_bin = 0;
        uint32_t j;
        arrest_msg_t m;
        if (s > 0) {
            uint16_t next = (uint16_t)(id16 + 1u);
            if (next == 0) {
                next = 1; /* 0 marks untagged records */
            }
            trace_id += (uint16_t)(next - id16);
            id16 = next;
        }
        if (opt.sweep_msgs) {
            memset(&m, 0, sizeof(m));
            m.id = ARREST_MSG_SWEEP_START;
            m.u.sweep_start.sweep_id = id16;
            m.u.sweep_start.duration_ms = SWEEP_MS;
            m.u.sweep_start.steps = N_BINS;
            m.u.sweep_start.dir = (int8_t)dir;
            send_msg(&m, P_CLEAN);
        }
        if (opt.faults && s == 1) {
            /* messages that are not records, and records a receiver must refuse */
            uint8_t unk[5] = { ARREST_PROTO_VERSION, 0x42, 1, 2, 3 };
            memset(&m, 0, sizeof(m));
            m.id = ARREST_MSG_STATUS;
            m.u.status.source = ARREST_STATUS_SRC_LINK;
            m.u.status.err = ARREST_ERR_TIMEOUT;
            m.u.status.value = 3;
            send_msg(&m, P_CLEAN);
            want.other++;
            /* the radio's counter reports: record_drops 17, then 19 (the last value counts),
             * index_drift 1 */
            memset(&m, 0, sizeof(m));
            m.id = ARREST_MSG_STATUS;
            m.u.status.source = ARREST_STATUS_SRC_COUNTER;
            m.u.status.state = ARREST_CTR_RECORD_DROPS;
            m.u.status.value = 17;
            send_msg(&m, P_CLEAN);
            m.u.status.value = 19;
            send_msg(&m, P_CLEAN);
            m.u.status.state = ARREST_CTR_INDEX_DRIFT;
            m.u.status.value = 1;
            send_msg(&m, P_CLEAN);
            want.other += 3;
            want.counters = 1;
            memset(&m, 0, sizeof(m));
            m.id = ARREST_MSG_RANGE_RESULT;
            m.u.range_result.req_id = 9;
            m.u.range_result.status = ARREST_RANGE_NO_PING;
            send_msg(&m, P_CLEAN);
            want.other++;
            send_payload(unk, sizeof(unk), P_CLEAN);
            want.unknown++;
            {
                static const uint8_t echo[ARREST_LINK_ECHO] = { 3, 0, 9, 9, 9, 9 };
                uint8_t ack[32];
                arrest_err_t n = arrest_hdlc_encode(ARREST_HDLC_ACK, 3, echo, sizeof(echo), ack,
                                                    sizeof(ack));
                emit(ack, (size_t)n); /* the radio acknowledging a controller frame */
                want.frames++;
                want.acks++;
            }
            memset(&m, 0, sizeof(m));
            m.id = ARREST_MSG_RSSI;
            m.u.rssi.sweep_id = opt.untagged ? 0 : id16;
            m.u.rssi.index = 7;
            m.u.rssi.flags = ARREST_RSSI_INDEX_IS_STEP;
            m.u.rssi.rssi_dbm = -70;
            m.u.rssi.timestamp_ms = (uint32_t)t_sweep;
            send_raw_record(&m, 2, 0); /* another protocol version */
            send_raw_record(&m, ARREST_PROTO_VERSION, 1); /* one byte short */
            m.u.rssi.index = N_BINS + 5; /* no such step */
            send_msg(&m, P_CLEAN);
            want.records++;
            want.malformed++;
            m.u.rssi.index = 7;
            m.u.rssi.rssi_dbm = -300; /* outside the radio's range */
            send_msg(&m, P_CLEAN);
            want.records++;
            want.malformed++;
            m.u.rssi.rssi_dbm = -70;
            m.u.rssi.flags = 0; /* a sample counter, not a step */
            send_msg(&m, P_CLEAN);
            want.records++;
            want.unplaced++;
        }
        for (j = 0; j < SWEEP_MS / BEACON_MS; j++) {
            unsigned slot = j * BEACON_MS * N_BINS / SWEEP_MS;
            unsigned bin = (unsigned)((int)start_bin + dir * (int)slot + N_BINS) % N_BINS;
            double phi = -180.0 + 360.0 * bin / N_BINS;
            double off = fmod(bearing - phi + 540.0, 360.0) - 180.0;
            int rssi;
            plan_t plan;
            if (uni() < P_BEACON_LOST) {
                continue;
            }
            t = t_sweep + j * BEACON_MS + below(3);
            rssi = (int)lround(-40.0 - 20.0 * log10(dist) +
                               (double)arrest_pattern_gain(&pat, (arrest_real_t)off) +
                               (double)((int)below(3) - 1));
            memset(&m, 0, sizeof(m));
            m.id = ARREST_MSG_RSSI;
            m.u.rssi.sweep_id = opt.untagged ? 0 : id16;
            m.u.rssi.index = (uint16_t)bin;
            m.u.rssi.flags = ARREST_RSSI_INDEX_IS_STEP;
            m.u.rssi.rssi_dbm = (int16_t)rssi;
            m.u.rssi.lqi = (uint8_t)(60 + below(50));
            m.u.rssi.timestamp_ms = (uint32_t)t;
            plan = pick_plan();
            if (send_msg(&m, plan) || opt.noise > 0) {
                if (opt.noise == 0) {
                    want.records++;
                    want.rows++;
                    if (have_bin) {
                        unsigned d =
                            (unsigned)(((int)bin - (int)last_bin) * dir + 2 * N_BINS) % N_BINS;
                        if (d >= 2 && d <= N_BINS / 2) {
                            want.skipped += d - 1;
                        }
                    }
                    have_bin = 1;
                    last_bin = bin;
                }
                expect_row(t, trace_id, bin, rssi);
            }
            emit_garbage(pick_garbage());
        }
        if (opt.faults && !opt.untagged && s == 1) {
            /* late: a record of the previous sweep after records of this one */
            memset(&m, 0, sizeof(m));
            m.id = ARREST_MSG_RSSI;
            m.u.rssi.sweep_id = (uint16_t)(id16 - 1u);
            m.u.rssi.index = 7;
            m.u.rssi.flags = ARREST_RSSI_INDEX_IS_STEP;
            m.u.rssi.rssi_dbm = -70;
            m.u.rssi.timestamp_ms = (uint32_t)t;
            send_msg(&m, P_CLEAN);
            want.records++;
            want.late++;
        }
        if (opt.sweep_msgs) {
            memset(&m, 0, sizeof(m));
            m.id = ARREST_MSG_SWEEP_STOP;
            m.u.sweep_stop.sweep_id = id16;
            m.u.sweep_stop.reason = ARREST_SWEEP_STOP_DONE;
            send_msg(&m, P_CLEAN);
        }
        if (opt.faults && opt.untagged && s == 1) {
            /* an untagged record between SWEEP_STOP and the next SWEEP_START */
            memset(&m, 0, sizeof(m));
            m.id = ARREST_MSG_RSSI;
            m.u.rssi.index = 3;
            m.u.rssi.flags = ARREST_RSSI_INDEX_IS_STEP;
            m.u.rssi.rssi_dbm = -60;
            m.u.rssi.timestamp_ms = (uint32_t)(t + 1);
            send_msg(&m, P_CLEAN);
            want.records++;
            want.late++;
        }
        if (opt.sleep_ms > 0) {
            struct timespec ts;
            fflush(out);
            ts.tv_sec = opt.sleep_ms / 1000;
            ts.tv_nsec = (opt.sleep_ms % 1000) * 1000000L;
            nanosleep(&ts, NULL);
        }
    }
    if (fflush(out) != 0 || fclose(expect_fp) != 0) {
        perror("record_feed");
        return 1;
    }
    if (opt.counts_path != NULL) {
        FILE *c = fopen(opt.counts_path, "w");
        if (c == NULL) {
            perror("record_feed: --counts");
            return 1;
        }
        fprintf(c, "frames=%lu\nrecords=%lu\nrows=%lu\ncrc=%lu\nframing=%lu\nnoise=%lu\n"
                   "duplicates=%lu\nlost=%lu\ngaps=%lu\nskipped_steps=%lu\nmalformed=%lu\n"
                   "unknown=%lu\nlate=%lu\nunplaced=%lu\nother=%lu\nacks=%lu\ndata_frames=%lu\n",
                want.frames, want.records, want.rows, want.crc, want.framing, want.noise,
                want.duplicates, want.lost, want.gaps, want.skipped, want.malformed, want.unknown,
                want.late, want.unplaced, want.other, want.acks, want.data_frames);
        if (want.counters) {
            fprintf(c, "mcu_record_drops=19\nmcu_index_drift=1\n");
        }
        fclose(c);
    }
    return 0;
}
