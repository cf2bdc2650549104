/*
 * Fuzz target: the serial receive path of the controller MCU, byte by byte:
 * arrest_hdlc_feed -> arrest_link_input -> arrest_proto_decode -> arrest_scan_record, or
 * arrest_clock_answer (TIME_RESP) and arrest_clock_to_local -> arrest_scan_record_at.
 *
 * The input is a little program (so that the fuzzer reaches past the FCS): each op byte selects
 * raw line bytes, a well-formed frame (optionally damaged in one byte), a message encoded in a
 * data frame, a clock advance with arrest_link_poll / arrest_scan_poll, or an outgoing send.
 * Data frames carry the link header (arrest/link.h) with a counter, nonce and SYN flag from the
 * input, often near the receiver's session so that frames get delivered; ACKs and RESYNCs often
 * echo the outstanding frame.
 *
 * Invariants: the decoder returns 1/0/CORRUPT/NOSPACE only, never a payload longer than
 * ARREST_HDLC_MAX_PAYLOAD, and every good frame's FCS recomputes; a stand-alone decoder fed the
 * same bytes agrees with the link's; every uart_write of the link is exactly one good frame;
 * the link counters add up as arrest/link.h states after every op; within a session (same nonce,
 * no new session started) every delivered frame's counter is ahead of the last one's, so no frame
 * is delivered twice (a replay is refused); every delivered payload that
 * decodes re-encodes to the same bytes, and one that does not is refused as CORRUPT with a
 * zeroed message; the scan's sweep stays consistent (n_valid = bins with a count).
 */
#include "fuzz_common.h"

#include "arrest/arrest.h"
#include "arrest/link.h"
#include "arrest/clock.h"
#include "arrest/proto.h"
#include "arrest/scan.h"

typedef struct {
    uint32_t now_ms;
    uint32_t writes;
    uint32_t uart_fail; /* fail the next uart_write when 1 */
    uint32_t delivered;
    arrest_hdlc_decoder_t check; /* decodes what the link writes */
    arrest_scan_t scan;
    arrest_clock_t clock; /* fed with every TIME_RESP; records go by time once it is valid */
    arrest_antenna_t ant;
    arrest_sweep_t sweep;
    arrest_link_t link;
    arrest_hdlc_decoder_t solo; /* the same input bytes, without the link */
    uint32_t solo_frames;
    int have_prev;              /* the session and counter of the last delivery */
    uint32_t prev_sessions, prev_nonce;
    uint16_t prev_ctr;
} world_t;

static world_t w;

static uint32_t clock_cb(void *user)
{
    return ((world_t *)user)->now_ms;
}

static void step_dir_cb(void *user, int dir)
{
    (void)user;
    FUZZ_CHECK(dir == ARREST_DIR_CCW || dir == ARREST_DIR_CW);
}

static void step_cb(void *user)
{
    (void)user;
}

static arrest_err_t uart_cb(void *user, const uint8_t *data, size_t len)
{
    world_t *s = user;
    size_t i;
    int good = 0;
    s->writes++;
    FUZZ_CHECK(len >= 6 && len <= ARREST_HDLC_ENCODED_MAX(ARREST_HDLC_MAX_PAYLOAD));
    FUZZ_CHECK(data[0] == ARREST_HDLC_FLAG && data[len - 1] == ARREST_HDLC_FLAG);
    for (i = 0; i < len; i++) {
        arrest_hdlc_frame_t f;
        arrest_err_t r = arrest_hdlc_feed(&s->check, data[i], &f);
        FUZZ_CHECK(r == 0 || r == 1);
        if (r == 1) {
            FUZZ_CHECK(i == len - 1);
            FUZZ_CHECK(f.kind != ARREST_HDLC_OTHER);
            good++;
        }
    }
    FUZZ_CHECK(good == 1);
    if (s->uart_fail) {
        s->uart_fail = 0;
        return ARREST_ERR_STATE;
    }
    return ARREST_OK;
}

static arrest_platform_t plat;

static void check_counters(void)
{
    const arrest_link_stats_t *st = &w.link.stats;
    const arrest_hdlc_stats_t *ds = &w.link.dec.stats;
    FUZZ_CHECK(st->tx_accepted ==
               st->tx_acked + st->tx_dropped + (uint32_t)arrest_link_busy(&w.link));
    FUZZ_CHECK(st->tx_data_frames == st->tx_accepted + st->tx_retries);
    FUZZ_CHECK(st->rx_data == st->rx_delivered + st->rx_duplicates + st->rx_stale_data +
                                  st->rx_no_session + st->rx_bad_header);
    FUZZ_CHECK(ds->frames == st->rx_data + st->rx_acks + st->rx_nacks + st->rx_resyncs +
                                 st->rx_stale + st->rx_other);
    FUZZ_CHECK(st->rx_acks == st->tx_acked);
    FUZZ_CHECK(st->tx_resyncs == st->rx_no_session);
    FUZZ_CHECK(st->rx_sessions <= st->rx_delivered);
    FUZZ_CHECK(st->rx_delivered == w.delivered);
    FUZZ_CHECK(w.writes == st->tx_data_frames + st->tx_acks + st->tx_nacks + st->tx_resyncs);
    FUZZ_CHECK(st->tx_retries <= (uint32_t)w.link.cfg.max_retries * st->tx_accepted);
    FUZZ_CHECK(st->rx_gaps <= st->rx_delivered);
    /* the link's decoder and the stand-alone one saw the same bytes */
    FUZZ_CHECK(memcmp(ds, &w.solo.stats, sizeof(*ds)) == 0);
}

static void check_sweep(void)
{
    uint32_t k, valid = 0, total = 0;
    for (k = 0; k < ARREST_SWEEP_BINS; k++) {
        valid += w.sweep.count[k] > 0;
        total += w.sweep.count[k];
    }
    FUZZ_CHECK(valid == w.sweep.n_valid && total == w.sweep.n_samples);
}

static void on_deliver(void *user, const uint8_t *payload, uint16_t len)
{
    world_t *s = user;
    arrest_msg_t msg;
    arrest_err_t e;
    s->delivered++;
    FUZZ_CHECK(len <= ARREST_LINK_MAX_PAYLOAD);
    FUZZ_CHECK(s->link.rx_have);
    if (s->have_prev && s->link.stats.rx_sessions == s->prev_sessions) {
        uint16_t d = (uint16_t)(s->link.rx_ctr - s->prev_ctr);
        FUZZ_CHECK(s->link.rx_nonce == s->prev_nonce);
        FUZZ_CHECK(d >= 1u && d < 0x8000u);
    }
    s->have_prev = 1;
    s->prev_sessions = s->link.stats.rx_sessions;
    s->prev_nonce = s->link.rx_nonce;
    s->prev_ctr = s->link.rx_ctr;
    FUZZ_CHECK((payload == NULL) == (len == 0));
    e = arrest_proto_decode(payload, len, &msg);
    if (len == 0 && payload == NULL) {
        FUZZ_CHECK(e == ARREST_ERR_NULL || e == ARREST_ERR_CORRUPT);
        return;
    }
    if (e != ARREST_OK) {
        static const arrest_msg_t zero;
        FUZZ_CHECK(e == ARREST_ERR_CORRUPT);
        FUZZ_CHECK(memcmp(&msg, &zero, sizeof(msg)) == 0);
        return;
    }
    {
        uint8_t again[ARREST_PROTO_MAX];
        arrest_err_t n = arrest_proto_encode(&msg, again, sizeof(again));
        FUZZ_CHECK(n > 0 && (size_t)n == len && (size_t)n == arrest_proto_size(msg.id));
        FUZZ_CHECK(memcmp(again, payload, len) == 0);
    }
    if (msg.id == ARREST_MSG_TIME_RESP) {
        e = arrest_clock_answer(&s->clock, &msg.u.time_resp, s->now_ms);
        FUZZ_CHECK(e == ARREST_OK || e == ARREST_ERR_RANGE);
        FUZZ_CHECK(!s->clock.valid || s->clock.cur.lo_us < s->clock.cur.hi_us);
    }
    if (msg.id == ARREST_MSG_RSSI) {
        uint32_t t;
        uint32_t err;
        if (arrest_clock_to_local(&s->clock, msg.u.rssi.timestamp_ms, s->now_ms, &t, &err) ==
            ARREST_OK) {
            e = arrest_scan_record_at(&s->scan, &msg.u.rssi, t);
        } else {
            e = arrest_scan_record(&s->scan, &msg.u.rssi);
        }
        FUZZ_CHECK(e == ARREST_OK || e == ARREST_ERR_STATE || e == ARREST_ERR_RANGE ||
                   e == ARREST_ERR_OVERFLOW);
        check_sweep();
    }
}

/* Feed bytes to the link and, one by one, to the stand-alone decoder. */
static void line_in(const uint8_t *b, size_t n)
{
    size_t i;
    arrest_err_t r;
    for (i = 0; i < n; i++) {
        arrest_hdlc_frame_t f;
        r = arrest_hdlc_feed(&w.solo, b[i], &f);
        FUZZ_CHECK(r == 1 || r == 0 || r == ARREST_ERR_CORRUPT || r == ARREST_ERR_NOSPACE);
        if (r == 1) {
            uint8_t hdr[2];
            uint16_t fcs;
            w.solo_frames++;
            FUZZ_CHECK(f.len <= ARREST_HDLC_MAX_PAYLOAD);
            FUZZ_CHECK((f.payload == NULL) == (f.len == 0));
            FUZZ_CHECK(f.seq <= ARREST_HDLC_SEQ_MASK && f.kind <= ARREST_HDLC_OTHER);
            hdr[0] = ARREST_HDLC_ADDRESS;
            hdr[1] = f.ctrl;
            fcs = ARREST_HDLC_FCS_INIT;
            fcs = arrest_hdlc_fcs_update(fcs, hdr[0]);
            fcs = arrest_hdlc_fcs_update(fcs, hdr[1]);
            {
                uint16_t k;
                for (k = 0; k < f.len; k++) {
                    fcs = arrest_hdlc_fcs_update(fcs, f.payload[k]);
                }
            }
            FUZZ_CHECK((uint16_t)(fcs ^ 0xFFFFu) == f.fcs);
        } else {
            FUZZ_CHECK(f.len == 0 && f.payload == NULL);
        }
    }
    r = arrest_link_input(&w.link, b, n);
    FUZZ_CHECK(r >= 0);
}

/* A counter and nonce: the receiver's session (near its last counter), the outstanding frame's,
 * or from the input. */
static void pick_session(fuzz_in_t *in, uint8_t how, uint16_t *ctr, uint32_t *nonce)
{
    uint16_t near = (uint16_t)(fuzz_u8(in) % 5u);
    switch (how % 4u) {
    case 0:
        *ctr = (uint16_t)(w.link.rx_ctr + near - 1u);
        *nonce = w.link.rx_nonce;
        break;
    case 1:
        *ctr = w.link.tx_ctr;
        *nonce = w.link.tx_nonce;
        break;
    case 2:
        *ctr = (uint16_t)(w.link.rx_ctr + near - 1u);
        *nonce = w.link.rx_nonce + 1u;
        break;
    default:
        *ctr = fuzz_u16(in);
        *nonce = (uint32_t)fuzz_u16(in) | ((uint32_t)fuzz_u16(in) << 16);
        break;
    }
}

/* A frame: data (the link header and the payload), or an ACK/NACK (no payload, or the 6-byte
 * echo); its sequence number mostly the counter's. */
static void feed_frame(fuzz_in_t *in, const uint8_t *payload, size_t len)
{
    uint8_t kind = (uint8_t)(fuzz_u8(in) % 3u);
    uint8_t how = fuzz_u8(in);
    uint8_t damage = fuzz_u8(in);
    uint8_t frame[ARREST_HDLC_ENCODED_MAX(ARREST_HDLC_MAX_PAYLOAD)];
    uint8_t pl[ARREST_HDLC_MAX_PAYLOAD];
    size_t n_pl = 0;
    uint16_t ctr;
    uint32_t nonce;
    uint8_t seq;
    arrest_err_t n;
    pick_session(in, how, &ctr, &nonce);
    seq = (how & 0x40u) ? (uint8_t)(fuzz_u8(in) & ARREST_HDLC_SEQ_MASK)
                        : (uint8_t)(ctr & ARREST_HDLC_SEQ_MASK);
    if (kind == ARREST_HDLC_DATA && !(how & 0x80u)) {
        pl[n_pl++] = (how & 0x20u) ? (uint8_t)ARREST_LINK_SYN : 0u;
    }
    if (kind == ARREST_HDLC_DATA ? !(how & 0x80u) : (how & 0x10u) == 0u) {
        pl[n_pl++] = (uint8_t)ctr;
        pl[n_pl++] = (uint8_t)(ctr >> 8);
        pl[n_pl++] = (uint8_t)nonce;
        pl[n_pl++] = (uint8_t)(nonce >> 8);
        pl[n_pl++] = (uint8_t)(nonce >> 16);
        pl[n_pl++] = (uint8_t)(nonce >> 24);
    }
    if (kind == ARREST_HDLC_DATA) {
        if (len > sizeof(pl) - n_pl) {
            len = sizeof(pl) - n_pl;
        }
        if (len > 0u) {
            memcpy(pl + n_pl, payload, len);
        }
        n_pl += len;
    }
    n = arrest_hdlc_encode((arrest_hdlc_kind_t)kind, seq, n_pl ? pl : NULL, n_pl, frame,
                           sizeof(frame));
    FUZZ_CHECK(n > 0);
    if (damage & 0x80u) {
        frame[(size_t)(damage & 0x7Fu) % (size_t)n] ^= fuzz_u8(in);
    }
    line_in(frame, (size_t)n);
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_keep_stderr();
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fuzz_in_t in = { data, size, 0 };
    arrest_link_config_t cfg;
    arrest_scan_config_t scfg = ARREST_SCAN_CONFIG_INIT;
    uint8_t c0 = fuzz_u8(&in);
    int ops = 0;

    memset(&w, 0, sizeof(w));
    memset(&plat, 0, sizeof(plat));
    plat.user = &w;
    plat.clock_ms = clock_cb;
    plat.uart_write = uart_cb;
    plat.stepper_dir = step_dir_cb;
    plat.stepper_step = step_cb;
    cfg.max_retries = (uint8_t)(c0 & 7u);
    cfg.nack_on_error = (uint8_t)((c0 >> 3) & 1u);
    cfg.rto_ms = 1u + fuzz_u8(&in);
    cfg.boot_nonce = (uint32_t)fuzz_u8(&in) * 0x01010101u;
    scfg.duration_ms = 200u + 10u * (uint32_t)fuzz_u8(&in);
    FUZZ_CHECK(arrest_hdlc_decoder_init(&w.check) == ARREST_OK);
    FUZZ_CHECK(arrest_hdlc_decoder_init(&w.solo) == ARREST_OK);
    FUZZ_CHECK(arrest_link_init(&w.link, &cfg, &plat, on_deliver, &w) == ARREST_OK);
    FUZZ_CHECK(arrest_antenna_init(&w.ant, &plat, ARREST_SWEEP_BINS / 2) == ARREST_OK);
    scfg.max_step_hz = (c0 & 0x80u) ? 300u : 0u;
    FUZZ_CHECK(arrest_scan_init(&w.scan, &scfg, &w.ant) == ARREST_OK);
    FUZZ_CHECK(arrest_clock_init(&w.clock, NULL) == ARREST_OK);
    FUZZ_CHECK(arrest_scan_start(&w.scan, &w.sweep, NULL) == ARREST_OK);

    while (fuzz_more(&in) && ops++ < 4096) {
        uint8_t op = fuzz_u8(&in);
        switch (op & 7u) {
        case 0:
        case 1:
        case 2: { /* raw line bytes */
            size_t n = 1u + (size_t)(op >> 3);
            size_t left = in.n - in.i;
            if (n > left) {
                n = left;
            }
            line_in(in.p + in.i, n);
            in.i += n;
            break;
        }
        case 3: { /* a frame with a payload taken from the input */
            uint8_t buf[ARREST_HDLC_MAX_PAYLOAD];
            size_t len = (size_t)(op >> 3) % (ARREST_HDLC_MAX_PAYLOAD + 1u);
            size_t k;
            for (k = 0; k < len; k++) {
                buf[k] = fuzz_u8(&in);
            }
            feed_frame(&in, len ? buf : NULL, len);
            break;
        }
        case 4: { /* a message in a data frame: id and fields from the input */
            uint8_t buf[ARREST_PROTO_MAX];
            size_t len = arrest_proto_size((uint8_t)(1u + (op >> 3) % 7u));
            size_t k;
            buf[0] = ARREST_PROTO_VERSION;
            buf[1] = (uint8_t)(1u + (op >> 3) % 7u);
            for (k = 2; k < len; k++) {
                buf[k] = fuzz_u8(&in);
            }
            feed_frame(&in, buf, len);
            break;
        }
        case 5: { /* time passes */
            arrest_err_t r;
            w.now_ms += fuzz_u16(&in) >> (op >> 5);
            r = arrest_link_poll(&w.link);
            FUZZ_CHECK(r == ARREST_OK || r == ARREST_ERR_TIMEOUT);
            r = arrest_scan_poll(&w.scan);
            FUZZ_CHECK(r == 0 || r == 1);
            if (w.scan.state == ARREST_SCAN_DONE) {
                check_sweep();
                FUZZ_CHECK(arrest_scan_start(&w.scan, &w.sweep, NULL) == ARREST_OK);
            }
            break;
        }
        case 6: { /* the application sends */
            uint8_t buf[ARREST_LINK_MAX_PAYLOAD + 1];
            size_t len = (size_t)(op >> 3) % (ARREST_LINK_MAX_PAYLOAD + 2u);
            int busy = arrest_link_busy(&w.link);
            arrest_err_t r;
            memset(buf, 0xA5, sizeof(buf));
            r = arrest_link_send(&w.link, buf, len);
            if (busy) {
                FUZZ_CHECK(r == ARREST_ERR_STATE);
            } else if (len > ARREST_LINK_MAX_PAYLOAD) {
                FUZZ_CHECK(r == ARREST_ERR_NOSPACE);
            } else {
                FUZZ_CHECK(r == ARREST_OK);
            }
            break;
        }
        default: /* the next uart_write fails */
            w.uart_fail = 1;
            break;
        }
        check_counters();
    }
    return 0;
}
