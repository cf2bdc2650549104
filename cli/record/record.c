/*
 * arrest-record: read the radio MCU's framed serial stream (HDLC frames of arrest/hdlc.h carrying
 * link-layer data frames of arrest/link.h, whose payloads are the messages of arrest/proto.h) from
 * a serial device or a file/pipe, and write an RSSI trace (traces/FORMAT.md) row by row, or feed
 * the records live to the tracker (--track) and print per-sweep estimates like arrest-replay.
 * docs/record.md. Exit codes: 0 success, 1 runtime error, 2 usage error, 130 SIGINT (143 SIGTERM).
 *
 * Constant memory: one read buffer, the link's decoder, one sweep (--track).
 */
#define _DEFAULT_SOURCE /* CRTSCTS, IXANY and the higher baud rates of <termios.h> (glibc) */

#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "arrest/arrest.h"
#include "arrest/hdlc.h"
#include "arrest/link.h"
#include "arrest/proto.h"
#include "cliutil.h"
#include "csv.h"
#include "patternfile.h"
#include "record_config.h"
#include "record_opts.h"
#include "record_scan.h"
#include "replay_out.h"

#define PROG "arrest-record"
#define usage_error(...) cli_usage_error(PROG, __VA_ARGS__)
/* A record tagged with a sweep id at most this many sweeps behind the current one is late (sent
 * before the new sweep began, delivered after); further behind, the controller restarted. */
#define LATE_WINDOW 8
/* A sweep id this far ahead of the current one is taken for a restart of the controller's ids,
 * not for lost sweeps (at one sweep a second, 17 minutes of silence): CRC-valid frames
 * alternating two far-apart ids would otherwise push the trace's ids past what a trace may hold
 * (reliability R4). Counted as id_jumps. */
#define SWEEP_JUMP_MAX 1024
/* Largest sweep id of a trace (traces/FORMAT.md; what the trace reader accepts). */
#define TRACE_SWEEP_MAX 2000000000L

/* ---------------------------------------------------------------- state ---- */

/* Every counter, cumulative; the periodic report prints differences of two snapshots. */
typedef struct {
    unsigned long long bytes;
    unsigned long long frames;     /* good HDLC frames (data, ACK/NACK, other) */
    unsigned long long records;    /* RSSI messages decoded */
    unsigned long long rows;       /* trace rows written (records accepted) */
    unsigned long long crc;        /* frames with a bad FCS */
    unsigned long long framing;    /* runts, aborts, other addresses, overlong frames */
    unsigned long long noise;      /* bytes before the first flag */
    unsigned long long duplicates; /* data frames equal to the last delivered one */
    unsigned long long lost;       /* data frames missing from the link's frame counters */
    unsigned long long gaps;       /* ... the jumps they make */
    unsigned long long replays;    /* data frames older than the last delivered one: refused */
    unsigned long long skipped;    /* antenna steps skipped between two records of a sweep */
    unsigned long long malformed;  /* messages refused by the decoder; RSSI out of range */
    unsigned long long unknown;    /* messages of an unknown id */
    unsigned long long late;       /* records of a closed or older sweep */
    unsigned long long unplaced;   /* records without an antenna step index */
    unsigned long long other;      /* other messages (STATUS, RANGE_RESULT, ...) */
    unsigned long long acks;       /* ACK / NACK frames seen (the radio acknowledging) */
    unsigned long long clock_back; /* record timestamps that went backwards */
    unsigned long long id_jumps;   /* sweep ids that jumped too far: taken for restarts */
} counts_t;

typedef struct {
    FILE *fp;
    const char *name; /* for messages */
    int is_stdout;
} sink_t;

typedef struct {
    const opts_t *o;
    arrest_link_t link;
    arrest_platform_t plat;
    int fd;
    int is_tty;
    int acking;
    int ack_fd;

    /* own counters (the rest come from the link and its decoder) */
    unsigned long long records, rows, skipped, malformed, unknown, late, unplaced, other,
        clock_back, id_jumps;
    int warned_version;
    uint32_t mcu_ctr[ARREST_CTR_COUNT]; /* the MCU's STATUS counter reports: the last value */
    uint32_t mcu_seen;                  /* bit id: that counter was reported */

    /* the sweep */
    int have_sweep;
    uint16_t id16;    /* id of the current sweep as sent (0: untagged records) */
    long sweep;       /* its id in the trace (unwrapped, non-decreasing) */
    int open;         /* 0 once its SWEEP_STOP arrived */
    int dir;          /* +1 CCW, -1 CW, 0 unknown (inferred from the first move) */
    uint16_t steps;   /* steps per revolution */
    int have_bin;
    uint16_t last_bin;

    /* time: the radio's 32-bit millisecond clock, unwrapped */
    int have_t;
    uint32_t last_ts;
    long long t_ms;

    /* outputs */
    sink_t trace;     /* the trace (--output, or --save with --track) */
    int have_trace;
    sink_t est;       /* --track: the estimates */
    int write_errno;
    const char *write_name;

    /* --track */
    arrest_tracker_t trk;
    arrest_pattern_t pattern;
    arrest_sweep_t sw;
    int sw_used;
    long sw_id;
    double sw_t_last;
    int calibrated;
    double last_cmd_v;
    replay_out_t out;
    unsigned long long sweeps_stepped, track_errors;

    /* --scan */
    recscan_t rs;
    int scanning;
    FILE *steplog;
} rec_t;

static volatile sig_atomic_t stop_signal;
/* Self-pipe: the handler makes it readable, so a signal that arrives just before poll() still
 * wakes it (checking the flag, then polling, alone would miss it until the next byte). */
static int sig_pipe[2] = { -1, -1 };

static void on_signal(int sig)
{
    int saved = errno;
    stop_signal = sig;
    if (sig_pipe[1] >= 0) {
        ssize_t n = write(sig_pipe[1], "", 1);
        (void)n;
    }
    errno = saved;
}

static double mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static uint32_t clock_ms_cb(void *user)
{
    (void)user;
    return (uint32_t)(unsigned long long)(mono_s() * 1000.0);
}

/* The link's boot nonce (arrest/link.h): different on every run, so that a radio which keeps its
 * session across a restart of arrest-record is asked for a RESYNC, and vice versa. */
static uint32_t boot_nonce(void)
{
    uint32_t n = 0;
    FILE *f = fopen("/dev/urandom", "rb");
    if (f == NULL || fread(&n, sizeof(n), 1, f) != 1) {
        n = (uint32_t)time(NULL) ^ ((uint32_t)getpid() << 16) ^ clock_ms_cb(NULL);
    }
    if (f != NULL) {
        fclose(f);
    }
    return n;
}

/* The link's ACKs and NACKs: to the terminal when acknowledging, else nowhere. Non-blocking: a
 * full output queue loses the ACK (the radio retransmits; counted in the link's tx_uart_errors). */
static arrest_err_t uart_write_cb(void *user, const uint8_t *data, size_t len)
{
    rec_t *r = user;
    ssize_t n;
    if (!r->acking) {
        return ARREST_OK;
    }
    n = write(r->ack_fd, data, len);
    return (n == (ssize_t)len) ? ARREST_OK : ARREST_ERR_NOSPACE;
}

static void snapshot(const rec_t *r, counts_t *c)
{
    const arrest_hdlc_stats_t *d = &r->link.dec.stats;
    const arrest_link_stats_t *l = &r->link.stats;
    c->bytes = d->bytes;
    c->frames = d->frames;
    c->crc = d->fcs_errors;
    c->framing = (unsigned long long)d->runts + d->aborts + d->bad_address + d->overlong;
    c->noise = d->hunt_bytes;
    c->duplicates = l->rx_duplicates;
    c->acks = (unsigned long long)l->rx_acks + l->rx_nacks + l->rx_resyncs + l->rx_stale;
    c->records = r->records;
    c->rows = r->rows;
    c->lost = l->rx_lost;
    c->gaps = l->rx_gaps;
    c->replays = l->rx_stale_data;
    c->skipped = r->skipped;
    c->malformed = r->malformed + l->rx_bad_header; /* and frames without a valid link header */
    c->unknown = r->unknown;
    c->late = r->late;
    c->unplaced = r->unplaced;
    c->other = r->other + l->rx_other;
    c->clock_back = r->clock_back;
    c->id_jumps = r->id_jumps;
}

/* The MCU's own counters, as its last STATUS counter reports gave them (not per interval). */
static void print_mcu_counters(const rec_t *r)
{
    uint8_t id;
    for (id = 1u; id < (uint8_t)ARREST_CTR_COUNT; id++) {
        if ((r->mcu_seen >> id) & 1u) {
            fprintf(stderr, " mcu_%s=%lu", arrest_counter_name(id),
                    (unsigned long)r->mcu_ctr[id]);
        }
    }
}

static void print_counts(const char *what, double secs, const counts_t *c, const counts_t *base,
                         const rec_t *r)
{
    static const counts_t zero;
    if (base == NULL) {
        base = &zero;
    }
#define D(f) (c->f - base->f)
    fprintf(stderr,
            "%s: %s %.1f s: bytes=%llu frames=%llu records=%llu rows=%llu crc=%llu framing=%llu "
            "noise=%llu duplicates=%llu replays=%llu lost=%llu gaps=%llu skipped_steps=%llu "
            "malformed=%llu "
            "unknown=%llu late=%llu unplaced=%llu other=%llu acks=%llu clock_back=%llu "
            "id_jumps=%llu",
            PROG, what, secs, D(bytes), D(frames), D(records), D(rows), D(crc), D(framing),
            D(noise), D(duplicates), D(replays), D(lost), D(gaps), D(skipped), D(malformed),
            D(unknown),
            D(late), D(unplaced), D(other), D(acks), D(clock_back), D(id_jumps));
#undef D
    if (r->acking && base == &zero) {
        fprintf(stderr, " acks_sent=%lu nacks_sent=%lu ack_write_errors=%lu",
                (unsigned long)r->link.stats.tx_acks, (unsigned long)r->link.stats.tx_nacks,
                (unsigned long)r->link.stats.tx_uart_errors);
    }
    if (r->o->track && base == &zero) {
        fprintf(stderr, " sweeps=%llu", r->sweeps_stepped);
    }
    if (r->scanning && base == &zero) {
        fprintf(stderr, " timed=%llu untimed=%llu imprecise=%llu outside=%llu probes=%llu "
                "answers=%llu clock_err_max_ms=%lu", r->rs.timed, r->rs.untimed, r->rs.imprecise,
                r->rs.refused, r->rs.probes, r->rs.answers, (unsigned long)r->rs.err_max_ms);
    }
    print_mcu_counters(r);
    fputc('\n', stderr);
}

/* ---------------------------------------------------------------- output ---- */

static int sink_fail(rec_t *r, const sink_t *s)
{
    if (r->write_errno == 0) {
        r->write_errno = errno != 0 ? errno : EIO;
        r->write_name = s->name;
    }
    return -1;
}

/* One trace row. t_s to the millisecond (exact: printed from the integer). */
static int trace_row(rec_t *r, long long t_ms, long sweep, double angle, int prec, int rssi,
                     unsigned lqi)
{
    sink_t *s = &r->trace;
    int rc;
    long long sec = t_ms / 1000, ms = t_ms % 1000;
    if (!r->have_trace) {
        return 0;
    }
    if (r->o->lqi) {
        rc = fprintf(s->fp, "%lld.%03lld,%ld,%.*f,%d,%u\n", sec, ms, sweep, prec, angle, rssi, lqi);
    } else {
        rc = fprintf(s->fp, "%lld.%03lld,%ld,%.*f,%d\n", sec, ms, sweep, prec, angle, rssi);
    }
    return rc < 0 ? sink_fail(r, s) : 0;
}

/* --track: one decision period from the sweep just closed, as arrest-replay does it. */
static int track_close(rec_t *r)
{
    arrest_tracker_result_t res;
    replay_row_t row;
    arrest_err_t e;
    if (!r->o->track || !r->sw_used) {
        return 0;
    }
    r->sw_used = 0;
    if (r->sw.n_valid == 0) {
        return 0;
    }
    if (!r->calibrated) {
        arrest_real_t m, et;
        if (arrest_sweep_mean(&r->sw, &m) != ARREST_OK ||
            arrest_eta_initial((arrest_real_t)r->o->pref, m, (arrest_real_t)r->o->d0,
                               ARREST_R(ARREST_D_REF_M), &et) != ARREST_OK) {
            fprintf(stderr, "%s: sweep %ld: cannot estimate eta by eq. (7) (d0 %g m, "
                    "P_ref %g dBm): "
                    "power not below P_ref; waiting for the next sweep\n", PROG, r->sw_id, r->o->d0,
                    r->o->pref);
            r->track_errors++;
            return 0;
        }
        r->trk.cfg.pathloss.eta = et;
        r->calibrated = 1;
        fprintf(stderr, "%s: eta %.4f from the first sweep (eq. (7))\n", PROG, (double)et);
    }
    e = arrest_tracker_step(&r->trk, &r->sw, (arrest_real_t)r->last_cmd_v, 0, &res);
    if (e != ARREST_OK) {
        fprintf(stderr, "%s: sweep %ld: tracker refused the period: %s\n", PROG, r->sw_id,
                arrest_strerror(e));
        r->track_errors++;
        return 0;
    }
    r->sweeps_stepped++;
    r->last_cmd_v = (double)res.v_f_cmd_mps;
    memset(&row, 0, sizeof(row));
    row.sweep = r->sw_id;
    row.t_s = r->sw_t_last;
    row.res = &res;
    row.truth_d = row.truth_aoa = row.truth_vl = NAN;
    if (replay_out_row(&r->out, &row) != 0) {
        return sink_fail(r, &r->est);
    }
    return 0;
}

/* ---------------------------------------------------------------- decoding ---- */

/* Serial-number difference of two 16-bit sweep ids, in [-32768, 32767]. */
static long id_diff(uint16_t a, uint16_t b)
{
    long d = (long)(uint16_t)(a - b);
    return d >= 32768 ? d - 65536 : d;
}

/* A new sweep begins: close the current one (--track), advance the trace id by `advance`. */
static void new_sweep(rec_t *r, uint16_t id16, long advance, int dir, uint16_t steps)
{
    (void)track_close(r);
    if (!r->have_sweep) {
        r->sweep = id16;
    } else {
        if (advance > SWEEP_JUMP_MAX) {
            advance = 1;
            r->id_jumps++;
        }
        /* still bounded after ~2 million jumps: the last id is kept (rows stay in order) */
        r->sweep = r->sweep <= TRACE_SWEEP_MAX - advance ? r->sweep + advance : TRACE_SWEEP_MAX;
    }
    r->have_sweep = 1;
    r->id16 = id16;
    r->open = 1;
    r->dir = dir;
    r->steps = steps;
    r->have_bin = 0;
}

static void on_sweep_start(rec_t *r, const arrest_msg_sweep_start_t *m)
{
    uint16_t steps = m->steps != 0u ? m->steps : (uint16_t)ARREST_SWEEP_BINS;
    long d;
    if (!r->have_sweep) {
        new_sweep(r, m->sweep_id, 0, m->dir, steps);
        return;
    }
    d = id_diff(m->sweep_id, r->id16);
    if (d == 0 && r->open) {
        r->dir = m->dir; /* the same sweep announced again: learn its direction */
        r->steps = steps;
        return;
    }
    /* later id: the next sweep; an earlier or the same (closed) one: the controller restarted */
    new_sweep(r, m->sweep_id, d > 0 ? d : 1, m->dir, steps);
}

static void on_sweep_stop(rec_t *r, const arrest_msg_sweep_stop_t *m)
{
    if (r->have_sweep && r->open && m->sweep_id == r->id16) {
        r->open = 0;
        (void)track_close(r);
    }
}

static void place_row(rec_t *r, const arrest_msg_rssi_t *m, uint16_t bin);

/* --scan: a record without a step index, at the step of its reception time. */
static void on_rssi_timed(rec_t *r, const arrest_msg_rssi_t *m)
{
    uint16_t bin;
    if (!r->have_sweep || !r->open) {
        r->late++; /* before the first revolution */
        return;
    }
    if (m->rssi_dbm < ARREST_RSSI_MIN_DBM || m->rssi_dbm > ARREST_RSSI_MAX_DBM) {
        r->malformed++;
        return;
    }
    if (recscan_record(&r->rs, m, clock_ms_cb(r), &bin) == 0) {
        place_row(r, m, bin);
    }
}

static void on_rssi(rec_t *r, const arrest_msg_rssi_t *m)
{
    enum { ACCEPT, NEW, LATE } act = ACCEPT;
    long advance = 0;
    uint16_t steps;
    r->records++;
    if (r->scanning && !(m->flags & ARREST_RSSI_INDEX_IS_STEP)) {
        on_rssi_timed(r, m);
        return;
    }
    /* which sweep: the record's tag; untagged ones belong to the open sweep */
    if (m->sweep_id != 0u) {
        if (!r->have_sweep) {
            act = NEW;
        } else {
            long d = id_diff(m->sweep_id, r->id16);
            if (d == 0) {
                act = r->open ? ACCEPT : LATE;
            } else if (d > 0) {
                act = NEW;
                advance = d;
            } else if (d >= -LATE_WINDOW) {
                act = LATE;
            } else {
                act = NEW; /* far behind: the controller restarted its ids */
                advance = 1;
            }
        }
    } else if (!r->have_sweep) {
        act = NEW; /* untagged records and no sweep message: one sweep, id 0 */
    } else if (!r->open) {
        act = LATE; /* between a SWEEP_STOP and the next SWEEP_START */
    }
    if (act == LATE) {
        r->late++;
        return;
    }
    steps = (act == ACCEPT) ? r->steps : (uint16_t)ARREST_SWEEP_BINS;
    if (!(m->flags & ARREST_RSSI_INDEX_IS_STEP)) {
        r->unplaced++; /* a sample counter: only the controller knows the antenna's step */
        return;
    }
    if (m->index >= steps || m->rssi_dbm < ARREST_RSSI_MIN_DBM ||
        m->rssi_dbm > ARREST_RSSI_MAX_DBM) {
        r->malformed++;
        return;
    }
    if (act == NEW) {
        new_sweep(r, m->sweep_id, advance, 0, steps);
    }
    place_row(r, m, m->index);
}

/* A record's row at its bin (and, with --track, into the sweep). */
static void place_row(rec_t *r, const arrest_msg_rssi_t *m, uint16_t bin)
{
    double angle;
    int prec;

    /* steps skipped since the previous record of this sweep, in the scan direction */
    if (r->have_bin) {
        long n = (long)r->steps;
        long fwd = ((long)bin - (long)r->last_bin) % n;
        long d;
        if (fwd < 0) {
            fwd += n;
        }
        if (r->dir == 0 && fwd != 0) {
            r->dir = (fwd <= n / 2) ? ARREST_DIR_CCW : ARREST_DIR_CW; /* inferred */
        }
        d = (r->dir == ARREST_DIR_CW) ? (n - fwd) % n : fwd;
        if (d >= 2 && d <= n / 2) {
            r->skipped += (unsigned long long)(d - 1);
        }
    }
    r->have_bin = 1;
    r->last_bin = bin;

    /* time, non-decreasing: a clock that goes back (a restarted radio) continues from the last */
    if (!r->have_t) {
        r->t_ms = (long long)m->timestamp_ms;
        r->have_t = 1;
    } else {
        int32_t dt = (int32_t)(m->timestamp_ms - r->last_ts);
        if (dt < 0) {
            r->clock_back++;
        } else {
            r->t_ms += dt;
        }
    }
    r->last_ts = m->timestamp_ms;

    if (r->steps == (uint16_t)ARREST_SWEEP_BINS) {
        angle = (double)arrest_sweep_bin_angle(bin);
        prec = (3600 % ARREST_SWEEP_BINS) == 0 ? 1 : 4;
    } else {
        angle = -180.0 + 360.0 * (double)bin / (double)r->steps;
        prec = 4;
    }
    r->rows++;
    if (trace_row(r, r->t_ms, r->sweep, angle, prec, m->rssi_dbm, m->lqi) != 0) {
        return;
    }
    if (r->o->track) {
        if (!r->sw_used) {
            arrest_sweep_init(&r->sw);
            r->sw_used = 1;
            r->sw_id = r->sweep;
        }
        if (r->steps == (uint16_t)ARREST_SWEEP_BINS) {
            (void)arrest_sweep_add_bin(&r->sw, bin, m->rssi_dbm);
        } else {
            (void)arrest_sweep_add(&r->sw, (arrest_real_t)angle, m->rssi_dbm);
        }
        r->sw_t_last = (double)r->t_ms / 1000.0;
    }
}

/* Every payload the link delivers (duplicates already suppressed). */
static void on_payload(void *user, const uint8_t *p, uint16_t len)
{
    rec_t *r = user;
    arrest_msg_t m;
    if (arrest_proto_decode(p, len, &m) != ARREST_OK) {
        if (len >= ARREST_PROTO_HDR && p[0] == ARREST_PROTO_VERSION &&
            arrest_proto_size(p[1]) == 0) {
            r->unknown++;
        } else {
            if (len >= 1 && p[0] != ARREST_PROTO_VERSION && !r->warned_version) {
                fprintf(stderr, "%s: warning: a message of protocol version %u (this build speaks "
                        "version %u)\n", PROG, (unsigned)p[0], (unsigned)ARREST_PROTO_VERSION);
                r->warned_version = 1;
            }
            r->malformed++;
        }
        return;
    }
    switch (m.id) {
    case ARREST_MSG_SWEEP_START: on_sweep_start(r, &m.u.sweep_start); break;
    case ARREST_MSG_SWEEP_STOP: on_sweep_stop(r, &m.u.sweep_stop); break;
    case ARREST_MSG_RSSI: on_rssi(r, &m.u.rssi); break;
    case ARREST_MSG_TIME_RESP:
        if (r->scanning) {
            recscan_answer(&r->rs, &m.u.time_resp, clock_ms_cb(r));
        } else {
            r->other++;
        }
        break;
    case ARREST_MSG_STATUS:
        if (m.u.status.source == ARREST_STATUS_SRC_COUNTER &&
            arrest_counter_name(m.u.status.state) != NULL) {
            r->mcu_ctr[m.u.status.state] = m.u.status.value;
            r->mcu_seen |= 1u << m.u.status.state;
        }
        r->other++;
        break;
    default: r->other++; break;
    }
}

/* ---------------------------------------------------------------- input ---- */

static int setup_tty(rec_t *r, const char *path, long baud, struct termios *saved)
{
    struct termios tio;
    const baud_t *b = rec_find_baud(baud);
    if (tcgetattr(r->fd, &tio) != 0) {
        fprintf(stderr, "%s: %s: cannot read the terminal settings: %s\n", PROG, path,
                strerror(errno));
        return -1;
    }
    *saved = tio;
    /* raw: no line editing, no echo, no signals, no CR/NL mapping, no software flow control */
    tio.c_iflag &= (tcflag_t) ~(IGNBRK | BRKINT | PARMRK | ISTRIP | INLCR | IGNCR | ICRNL | IXON |
                               IXOFF | IXANY | INPCK);
    tio.c_oflag &= (tcflag_t)~OPOST;
    tio.c_lflag &= (tcflag_t) ~(ECHO | ECHONL | ICANON | ISIG | IEXTEN);
    /* 8N1, receiver on, modem lines ignored, no hardware flow control */
    tio.c_cflag &= (tcflag_t) ~(CSIZE | PARENB | CSTOPB);
#ifdef CRTSCTS
    tio.c_cflag &= (tcflag_t)~CRTSCTS;
#endif
    tio.c_cflag |= CS8 | CREAD | CLOCAL;
    tio.c_cc[VMIN] = 1;
    tio.c_cc[VTIME] = 0;
    if (cfsetispeed(&tio, b->code) != 0 || cfsetospeed(&tio, b->code) != 0 ||
        tcsetattr(r->fd, TCSANOW, &tio) != 0) {
        fprintf(stderr, "%s: %s: cannot set %ld baud, raw 8N1: %s\n", PROG, path, baud,
                strerror(errno));
        return -1;
    }
    if (tcgetattr(r->fd, &tio) == 0 && cfgetispeed(&tio) != b->code) {
        fprintf(stderr, "%s: warning: %s: the driver did not keep %ld baud\n", PROG, path, baud);
    }
    return 0;
}

static int open_input(rec_t *r, const opts_t *o)
{
    struct stat sb;
    int chr = 0;
    if (strcmp(o->input, "-") == 0) {
        r->fd = STDIN_FILENO;
    } else {
        int flags = O_RDONLY | O_NOCTTY;
        if (stat(o->input, &sb) == 0 && S_ISCHR(sb.st_mode)) {
            chr = 1;
            /* non-blocking: open does not wait for a carrier; ACK writes never block */
            flags = (o->no_ack ? O_RDONLY : O_RDWR) | O_NOCTTY | O_NONBLOCK;
        }
        r->fd = open(o->input, flags);
        if (r->fd < 0 && chr && errno == EACCES && !o->no_ack) {
            r->fd = open(o->input, O_RDONLY | O_NOCTTY | O_NONBLOCK);
            if (r->fd >= 0) {
                fprintf(stderr, "%s: warning: %s is not writable: frames are not acknowledged\n",
                        PROG, o->input);
                chr = 2;
            }
        }
        if (r->fd < 0) {
            if (!(errno == EINTR && stop_signal)) { /* a FIFO waits for its writer in open() */
                fprintf(stderr, "%s: cannot open %s: %s\n", PROG, o->input, strerror(errno));
            }
            return -1;
        }
        r->is_tty = isatty(r->fd);
    }
    if (o->have_baud && r->fd == STDIN_FILENO) {
        fprintf(stderr, "%s: warning: --baud ignored for standard input (give the device's path)\n",
                PROG);
    } else if (o->have_baud && !r->is_tty) {
        fprintf(stderr, "%s: warning: --baud ignored: %s is not a terminal\n", PROG, o->input);
    }
    r->acking = r->is_tty && !o->no_ack && chr == 1;
    r->ack_fd = r->fd;
    return 0;
}

static void quote_arg(char *dst, size_t n, const char *a)
{
    size_t len = strlen(dst);
    const char *safe = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_./=:,+@%";
    int plain = a[0] != '\0' && strspn(a, safe) == strlen(a);
    if (plain) {
        snprintf(dst + len, n - len, "%s", a);
        return;
    }
    /* single-quoted for a shell; a quote or backslash inside becomes a plain '?' (the line is a
     * comment for people, not a command that must run) */
    if (len + 1 < n) {
        dst[len++] = '\'';
    }
    for (; *a != '\0' && len + 2 < n; a++) {
        dst[len++] = (*a == '\'' || *a == '"' || *a == '\\' || (unsigned char)*a < 0x20) ? '?' : *a;
    }
    dst[len++] = '\'';
    dst[len] = '\0';
}

static int write_trace_header(rec_t *r, int argc, char **argv)
{
    char gen[2048] = "";
    char when[64] = "unknown time";
    time_t now = time(NULL);
    struct tm tmv;
    int i;
    for (i = 0; i < argc; i++) {
        if (i > 0 && strlen(gen) + 2 < sizeof(gen)) {
            strcat(gen, " ");
        }
        quote_arg(gen, sizeof(gen) - 4, i == 0 ? PROG : argv[i]);
    }
    if (gmtime_r(&now, &tmv) != NULL) {
        strftime(when, sizeof(when), "%Y-%m-%dT%H:%M:%SZ", &tmv);
    }
    if (fprintf(r->trace.fp,
                "# arrest-trace 1 recorded generator=\"%s\"\n"
                "# recorded from %s at %s; t_s: the radio MCU's clock (timestamp_ms / 1000); "
                "sweep: SWEEP_START / RSSI sweep ids; angle_deg: the records' antenna steps\n"
                "t_s,sweep,angle_deg,rssi_dbm%s\n",
                gen, strcmp(r->o->input, "-") == 0 ? "standard input" : r->o->input, when,
                r->o->lqi ? ",lqi" : "") < 0 ||
        fflush(r->trace.fp) != 0) {
        return sink_fail(r, &r->trace);
    }
    return 0;
}

static int open_sink(sink_t *s, const char *path)
{
    if (path == NULL || strcmp(path, "-") == 0) {
        s->fp = stdout;
        s->name = "standard output";
        s->is_stdout = 1;
        return 0;
    }
    s->fp = fopen(path, "w");
    s->name = path;
    if (s->fp == NULL) {
        fprintf(stderr, "%s: cannot write %s: %s\n", PROG, path, strerror(errno));
        return -1;
    }
    return 0;
}

static int close_sink(rec_t *r, sink_t *s)
{
    int rc = 0;
    if (s->fp == NULL) {
        return 0;
    }
    if (fflush(s->fp) != 0 || ferror(s->fp)) {
        rc = sink_fail(r, s);
    }
    if (!s->is_stdout && fclose(s->fp) != 0 && rc == 0) {
        rc = sink_fail(r, s);
    }
    s->fp = NULL;
    return rc;
}

static int flush_outputs(rec_t *r)
{
    if (r->have_trace && fflush(r->trace.fp) != 0) {
        return sink_fail(r, &r->trace);
    }
    if (r->o->track && fflush(r->est.fp) != 0) {
        return sink_fail(r, &r->est);
    }
    return 0;
}

static int setup_tracker(rec_t *r, const opts_t *o)
{
    arrest_tracker_config_t cfg;
    char err[CSV_MAX_LINE + 300];
    arrest_err_t e;
    if (o->pattern != NULL) {
        if (patternfile_load(o->pattern, &r->pattern, err, sizeof(err)) != 0) {
            fprintf(stderr, "%s: %s\n", PROG, err);
            return -1;
        }
    } else {
        arrest_pattern_model(&r->pattern);
    }
    arrest_tracker_config_default(&cfg, o->strategy);
    cfg.aoa = o->aoa;
    cfg.seed = 1; /* as arrest-replay's default --seed */
    cfg.pathloss.p_ref_dbm = (arrest_real_t)o->pref;
    cfg.pathloss.eta = (arrest_real_t)(o->have_eta ? o->eta : 2.0);
    cfg.pathloss.d_ref_m = ARREST_R(ARREST_D_REF_M);
    r->calibrated = o->have_eta;
    e = arrest_tracker_init(&r->trk, &cfg, &r->pattern);
    if (e != ARREST_OK) {
        fprintf(stderr, "%s: invalid tracker configuration: %s\n", PROG, arrest_strerror(e));
        return -1;
    }
    return 0;
}

/* The running state of main's loop. */
typedef struct {
    double t_start, t_last_report, next_report, t_end;
    counts_t last;
    const char *end_reason;
    int status;
    struct termios saved_tio;
} run_t;

enum { RUN_GO, RUN_STOP, RUN_WRITE_ERROR };

static void catch_signals(void)
{
    struct sigaction sa;
    if (pipe(sig_pipe) == 0) {
        fcntl(sig_pipe[0], F_SETFL, O_NONBLOCK);
        fcntl(sig_pipe[1], F_SETFL, O_NONBLOCK);
    }
    memset(&sa, 0, sizeof(sa));
    sa.sa_handler = on_signal; /* no SA_RESTART: poll() and read() return EINTR */
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN); /* a closed reader shows as EPIPE on the next write */
}

/* --scan: the controller's scan on this end of an acknowledged terminal. */
static int start_scan(rec_t *r, const opts_t *o)
{
    if (!r->acking) {
        fprintf(stderr, "%s: --scan needs a terminal it acknowledges (%s is not one)\n"
                "Try '%s --help' for more information.\n", PROG, o->input, PROG);
        return -1;
    }
    if (o->step_log != NULL) {
        r->steplog = fopen(o->step_log, "w");
        if (r->steplog == NULL) {
            fprintf(stderr, "%s: cannot write %s: %s\n", PROG, o->step_log, strerror(errno));
            return -1;
        }
        setvbuf(r->steplog, NULL, _IOLBF, 0); /* a stepper driver reads it line by line */
    }
    if (recscan_init(&r->rs, &r->link, (uint32_t)o->scan_ms, r->steplog) != 0) {
        fprintf(stderr, "%s: --scan %ld: the scan refused its configuration\n", PROG, o->scan_ms);
        return -1;
    }
    r->scanning = 1;
    return 0;
}

/* --scan: the scan's steps and messages; a new revolution opens the trace's next sweep, the end
 * of one's grace closes it. */
static void scan_service(rec_t *r)
{
    int ev;
    if (!r->scanning) {
        return;
    }
    ev = recscan_poll(&r->rs, clock_ms_cb(r));
    if (ev == RECSCAN_STARTED) {
        long d = r->have_sweep ? id_diff(r->rs.scan.sweep_id, r->id16) : 0;
        new_sweep(r, r->rs.scan.sweep_id, d > 0 ? d : 1, r->rs.scan.dir,
                  (uint16_t)ARREST_SWEEP_BINS);
    } else if (ev == RECSCAN_CLOSED && r->have_sweep) {
        r->open = 0;
        (void)track_close(r);
    }
}

/* Input, outputs and the link layer. 0, an exit status, or -1 for a write error. */
static int start(rec_t *r, const opts_t *o, run_t *u, int argc, char **argv)
{
    arrest_link_config_t lcfg = ARREST_LINK_CONFIG_INIT;
    if (o->track && setup_tracker(r, o) != 0) {
        return 1;
    }
    if (open_input(r, o) != 0) {
        return stop_signal ? 128 + stop_signal : 1;
    }
    if (r->is_tty && strcmp(o->input, "-") != 0 &&
        setup_tty(r, o->input, o->baud, &u->saved_tio) != 0) {
        close(r->fd);
        return 1;
    }
    if (o->track) {
        if (open_sink(&r->est, o->output) != 0) {
            return 1;
        }
        replay_out_init(&r->out, r->est.fp, o->jsonl, 0, 0);
        if (o->save != NULL) {
            if (open_sink(&r->trace, o->save) != 0) {
                return 1;
            }
            r->have_trace = 1;
        }
    } else {
        if (open_sink(&r->trace, o->output) != 0) {
            return 1;
        }
        r->have_trace = 1;
    }
    r->plat.user = r;
    r->plat.clock_ms = clock_ms_cb;
    r->plat.uart_write = uart_write_cb;
    /* not acknowledging (a file, a pipe, --no-ack): a listener that cannot ask for a RESYNC */
    lcfg.passive = (uint8_t)!r->acking;
    lcfg.boot_nonce = boot_nonce();
    if (arrest_link_init(&r->link, &lcfg, &r->plat, on_payload, r) != ARREST_OK) {
        fprintf(stderr, "%s: cannot initialise the link layer\n", PROG);
        return 1;
    }
    r->link.cfg.nack_on_error = (uint8_t)r->acking;
    if (o->scan_ms != 0 && start_scan(r, o) != 0) {
        return r->acking ? 1 : 2;
    }
    if (r->have_trace && write_trace_header(r, argc, argv) != 0) {
        return -1;
    }
    if (o->track && (replay_out_header(&r->out) != 0 || fflush(r->est.fp) != 0)) {
        sink_fail(r, &r->est);
        return -1;
    }
    return 0;
}

/* The periodic --stats-interval report; poll()'s timeout to the next report or --duration. */
static int next_timeout(rec_t *r, const opts_t *o, run_t *u, double tn)
{
    double wake = -1.0;
    if (o->stats_interval > 0 && tn >= u->next_report) {
        counts_t now_c;
        snapshot(r, &now_c);
        if (!o->quiet) {
            print_counts("stats", tn - u->t_last_report, &now_c, &u->last, r);
        }
        u->last = now_c;
        u->t_last_report = tn;
        while (u->next_report <= tn) {
            u->next_report += o->stats_interval;
        }
    }
    if (o->stats_interval > 0) {
        wake = u->next_report;
    }
    if (o->have_duration && (wake < 0 || u->t_end < wake)) {
        wake = u->t_end;
    }
    if (wake >= 0) {
        double ms = (wake - tn) * 1000.0 + 1.0;
        return ms > 1e9 ? 1000000000 : (ms < 0 ? 0 : (int)ms);
    }
    return -1;
}

/* Bytes read into the link layer, one at a time (a frame may end anywhere). */
static int feed(rec_t *r, const opts_t *o, run_t *u, const uint8_t *buf, ssize_t n)
{
    ssize_t i;
    for (i = 0; i < n; i++) {
        arrest_link_input(&r->link, &buf[i], 1);
        if (r->write_errno != 0) {
            return RUN_WRITE_ERROR;
        }
        if (o->max_frames != 0 && r->link.dec.stats.frames >= o->max_frames) {
            u->end_reason = "--max-frames reached";
            return flush_outputs(r) != 0 ? RUN_WRITE_ERROR : RUN_STOP;
        }
    }
    return flush_outputs(r) != 0 ? RUN_WRITE_ERROR : RUN_GO;
}

/* One wait for input (or a timer, or a signal) and what it brings. */
static int step(rec_t *r, const opts_t *o, run_t *u)
{
    static uint8_t buf[4096];
    struct pollfd pfd[2];
    double tn;
    int pr;
    int timeout;
    ssize_t n;
    if (stop_signal) {
        return RUN_STOP;
    }
    scan_service(r);
    tn = mono_s();
    if (o->have_duration && tn >= u->t_end) {
        u->end_reason = "--duration reached";
        return RUN_STOP;
    }
    pfd[0].fd = r->fd;
    pfd[0].events = POLLIN;
    pfd[0].revents = 0;
    pfd[1].fd = sig_pipe[0];
    pfd[1].events = POLLIN;
    pfd[1].revents = 0;
    timeout = next_timeout(r, o, u, tn);
    if (r->scanning && (timeout < 0 || timeout > 1)) {
        timeout = 1; /* the scan steps every T / N ms: poll it every millisecond */
    }
    pr = poll(pfd, sig_pipe[0] >= 0 ? 2 : 1, timeout);
    if (pr < 0) {
        if (errno == EINTR) {
            return RUN_GO;
        }
        fprintf(stderr, "%s: %s: %s\n", PROG, o->input, strerror(errno));
        u->status = 1;
        return RUN_STOP;
    }
    if (pr == 0 || pfd[0].revents == 0) {
        return RUN_GO; /* a timer, or a signal (the flag is checked at the top) */
    }
    n = read(r->fd, buf, sizeof(buf));
    if (n < 0) {
        if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) {
            return RUN_GO;
        }
        if (errno == EIO && r->is_tty) {
            u->end_reason = "the terminal hung up";
            return RUN_STOP;
        }
        fprintf(stderr, "%s: read error on %s: %s\n", PROG,
                strcmp(o->input, "-") == 0 ? "standard input" : o->input, strerror(errno));
        u->status = 1;
        return RUN_STOP;
    }
    if (n == 0) {
        if (r->is_tty) {
            u->end_reason = "the terminal hung up";
        }
        return RUN_STOP;
    }
    return feed(r, o, u, buf, n);
}

static void restore_tty(rec_t *r, const opts_t *o, run_t *u)
{
    if (r->is_tty && strcmp(o->input, "-") != 0) {
        tcsetattr(r->fd, TCSANOW, &u->saved_tio);
    }
}

static int write_error(rec_t *r, const opts_t *o, run_t *u)
{
    counts_t now_c;
    errno = r->write_errno;
    if (cli_epipe()) { /* the reader went away: quietly, with SIGPIPE's status */
        restore_tty(r, o, u);
        return cli_exit_status(1);
    }
    fprintf(stderr, "%s: write error on %s: %s\n", PROG,
            r->write_name != NULL ? r->write_name : "output",
            strerror(r->write_errno != 0 ? r->write_errno : EIO));
    if (!o->quiet) {
        snapshot(r, &now_c);
        print_counts("total", mono_s() - u->t_start, &now_c, NULL, r);
    }
    restore_tty(r, o, u);
    return 1;
}

/* The end: the last sweep, complete or not, makes a period (as at the end of a replay); the
 * trace's closing comment, the totals; the exit status. */
static int finish(rec_t *r, const opts_t *o, run_t *u)
{
    counts_t now_c;
    if (track_close(r) != 0) {
        return write_error(r, o, u);
    }
    snapshot(r, &now_c);
    if (r->have_trace && r->trace.fp != NULL &&
        fprintf(r->trace.fp, "# arrest-record: %s; records=%llu rows=%llu crc=%llu framing=%llu "
                "duplicates=%llu lost=%llu malformed=%llu unknown=%llu late=%llu unplaced=%llu\n",
                stop_signal == SIGINT ? "interrupted" : stop_signal ? "terminated" : u->end_reason,
                now_c.records, now_c.rows, now_c.crc, now_c.framing, now_c.duplicates, now_c.lost,
                now_c.malformed, now_c.unknown, now_c.late, now_c.unplaced) < 0) {
        sink_fail(r, &r->trace);
        return write_error(r, o, u);
    }
    if (close_sink(r, &r->trace) != 0 || close_sink(r, &r->est) != 0) {
        return write_error(r, o, u);
    }
    if (r->steplog != NULL && (fclose(r->steplog) != 0 || r->rs.log_failed)) {
        r->steplog = NULL;
        fprintf(stderr, "%s: write error on %s\n", PROG, o->step_log);
        u->status = 1;
    }
    if (!o->quiet) {
        if (stop_signal) {
            fprintf(stderr, "%s: %s\n", PROG, stop_signal == SIGINT ? "interrupted" : "terminated");
        } else if (u->status == 0) {
            fprintf(stderr, "%s: %s\n", PROG, u->end_reason);
        }
        print_counts("total", mono_s() - u->t_start, &now_c, NULL, r);
    }
    restore_tty(r, o, u);
    if (r->fd > STDIN_FILENO) {
        close(r->fd);
    }
    if (u->status != 0) {
        return u->status;
    }
    if (stop_signal) {
        return stop_signal == SIGINT ? 130 : 128 + stop_signal;
    }
    return 0;
}

/* --config: open the device read-write, raw, one request and its answer. */
static int config_main(rec_t *r, const opts_t *o, run_t *u)
{
    int rc = record_config_check(o->config_op, o->config_arg);
    if (rc != 0) {
        return rc;
    }
    if (open_input(r, o) != 0) {
        return 1;
    }
    if (!r->is_tty || !r->acking) {
        fprintf(stderr, "%s: --config needs a writable terminal (the MCU's serial line): %s\n",
                PROG, o->input);
        return 1;
    }
    if (setup_tty(r, o->input, o->baud, &u->saved_tio) != 0) {
        return 1;
    }
    rc = record_config(r->fd, o->config_op, o->config_arg, boot_nonce());
    restore_tty(r, o, u);
    close(r->fd);
    return rc;
}

int main(int argc, char **argv)
{
    static opts_t o;
    static rec_t r;
    static run_t u;
    int k;

    u.t_start = mono_s();
    u.end_reason = "end of input";
    rec_parse_opts(argc, argv, &o);
    r.o = &o;
    r.fd = -1;
    if (o.config_op != NULL) {
        return config_main(&r, &o, &u);
    }
    catch_signals();
    k = start(&r, &o, &u, argc, argv);
    if (k < 0) {
        return write_error(&r, &o, &u);
    }
    if (k > 0) {
        return k;
    }
    if (!o.quiet) {
        fprintf(stderr, "%s: reading %s%s\n", PROG,
                strcmp(o.input, "-") == 0 ? "standard input" : o.input,
                !r.is_tty ? "" : r.acking ? " (terminal, acknowledging frames)"
                                          : " (terminal, not acknowledging frames)");
    }
    u.t_start = mono_s();
    u.t_last_report = u.t_start;
    if (o.stats_interval > 0) {
        u.next_report = u.t_start + o.stats_interval;
    }
    if (o.have_duration) {
        u.t_end = u.t_start + o.duration;
    }
    while ((k = step(&r, &o, &u)) == RUN_GO) {
    }
    if (k == RUN_WRITE_ERROR) {
        return write_error(&r, &o, &u);
    }
    return finish(&r, &o, &u);
}
