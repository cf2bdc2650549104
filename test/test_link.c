/* Reliable link: stop-and-wait ARQ through a simulated serial line that flips bits, drops and
 * duplicates bytes and whole frames; simulated time; counters that add up. */
#include "testutil.h"

#include "arrest/link.h"
#include "arrest/proto.h"

/* ---- a simulated 115200 8N1 line in each direction, with impairments */

#define PIPE_CAP (1u << 18)
#define BYTE_US 87u /* 10 bits at 115200 baud */

typedef struct {
    uint8_t b[PIPE_CAP];
    uint64_t t_us[PIPE_CAP];
    size_t head, tail;
    uint64_t line_free_us; /* when the transmitter finishes what it has queued */
} pipe_t;

typedef struct {
    double p_flip;       /* per byte: flip one random bit */
    double p_drop_byte;  /* per byte: lost */
    double p_dup_byte;   /* per byte: received twice */
    double p_drop_frame; /* per uart_write: the whole write lost */
    double p_dup_frame;  /* per uart_write: the whole write received twice */
    int dead;            /* nothing gets through */
} impair_t;

typedef struct sim sim_t;

typedef struct {
    sim_t *sim;
    pipe_t *out;
    arrest_platform_t plat;
    arrest_link_t link;
    /* application: records sent and received */
    uint32_t next_tx;    /* next record index to send */
    uint32_t n_tx;       /* records to send */
    int32_t inflight;    /* record index awaiting its ACK, -1 none */
    uint8_t *acked;      /* per record: 1 acked, 2 dropped */
    uint32_t n_rx;       /* records delivered */
    int64_t last_rx;     /* index of the last delivered record, -1 none */
    uint8_t *got;        /* per record of the peer: delivered */
    uint32_t bad_rx;     /* deliveries that were not a record the peer sent, or out of order */
    uint32_t timeouts;   /* ARREST_ERR_TIMEOUT returns */
    uint32_t writes;
} end_t;

struct sim {
    uint64_t now_us;
    impair_t imp;
    trng_t r;
    pipe_t ab, ba;
    end_t a, b;
};

static uint32_t sim_clock(void *user)
{
    end_t *e = user;
    return (uint32_t)(e->sim->now_us / 1000u);
}

static void pipe_push(pipe_t *p, uint8_t b, uint64_t t)
{
    assert_true(p->tail - p->head < PIPE_CAP);
    p->b[p->tail % PIPE_CAP] = b;
    p->t_us[p->tail % PIPE_CAP] = t;
    p->tail++;
}

static void line_send(sim_t *s, pipe_t *p, const uint8_t *data, size_t n)
{
    size_t i;
    if (p->line_free_us < s->now_us) {
        p->line_free_us = s->now_us;
    }
    for (i = 0; i < n; i++) {
        uint8_t b = data[i];
        p->line_free_us += BYTE_US;
        if (s->imp.dead || trng_uniform(&s->r) < s->imp.p_drop_byte) {
            continue;
        }
        if (trng_uniform(&s->r) < s->imp.p_flip) {
            b ^= (uint8_t)(1u << (trng_next(&s->r) % 8));
        }
        pipe_push(p, b, p->line_free_us);
        if (trng_uniform(&s->r) < s->imp.p_dup_byte) {
            pipe_push(p, b, p->line_free_us);
        }
    }
}

static arrest_err_t sim_uart_write(void *user, const uint8_t *data, size_t len)
{
    end_t *e = user;
    sim_t *s = e->sim;
    e->writes++;
    if (trng_uniform(&s->r) < s->imp.p_drop_frame) {
        return ARREST_OK; /* the whole write vanished (e.g. a UART overrun at the peer) */
    }
    line_send(s, e->out, data, len);
    if (trng_uniform(&s->r) < s->imp.p_dup_frame) {
        line_send(s, e->out, data, len);
    }
    return ARREST_OK;
}

/* Record i: [i u32 LE][len-4 bytes derived from i], len 4..ARREST_LINK_MAX_PAYLOAD. */
static size_t make_record(uint32_t i, uint8_t *buf)
{
    trng_t r = { 0x1234567ull + i * 7919ull };
    size_t len = 4u + (size_t)(trng_next(&r) % (ARREST_LINK_MAX_PAYLOAD - 3));
    size_t k;
    buf[0] = (uint8_t)i;
    buf[1] = (uint8_t)(i >> 8);
    buf[2] = (uint8_t)(i >> 16);
    buf[3] = (uint8_t)(i >> 24);
    for (k = 4; k < len; k++) {
        uint64_t x = trng_next(&r);
        buf[k] = (x % 5 == 0) ? 0x7E : (x % 5 == 1) ? 0x7D : (uint8_t)(x >> 16);
    }
    return len;
}

/* A data frame as the link sends it (docs/firmware.md, "Link header"), built here from the
 * documented layout, not by the link: flags, counter u16 LE, nonce u32 LE, message. */
static size_t link_frame(uint8_t flags, uint16_t ctr, uint32_t nonce, const uint8_t *msg,
                         size_t len, uint8_t *out, size_t cap)
{
    uint8_t pl[ARREST_HDLC_MAX_PAYLOAD];
    arrest_err_t n;
    assert_true(len <= sizeof(pl) - 7);
    pl[0] = flags;
    pl[1] = (uint8_t)ctr;
    pl[2] = (uint8_t)(ctr >> 8);
    pl[3] = (uint8_t)nonce;
    pl[4] = (uint8_t)(nonce >> 8);
    pl[5] = (uint8_t)(nonce >> 16);
    pl[6] = (uint8_t)(nonce >> 24);
    memcpy(pl + 7, msg, len);
    n = arrest_hdlc_encode(ARREST_HDLC_DATA, (uint8_t)(ctr & 7u), pl, 7 + len, out, cap);
    assert_true(n > 0);
    return (size_t)n;
}

static void on_deliver(void *user, const uint8_t *payload, uint16_t len)
{
    end_t *e = user;
    end_t *peer = (e == &e->sim->a) ? &e->sim->b : &e->sim->a;
    uint8_t expect[ARREST_HDLC_MAX_PAYLOAD];
    uint32_t i;
    size_t n;
    e->n_rx++;
    if (len < 4) {
        e->bad_rx++;
        return;
    }
    i = (uint32_t)payload[0] | ((uint32_t)payload[1] << 8) | ((uint32_t)payload[2] << 16) |
        ((uint32_t)payload[3] << 24);
    if (i >= peer->n_tx) {
        e->bad_rx++;
        return;
    }
    n = make_record(i, expect);
    if (n != len || memcmp(expect, payload, n) != 0 || (int64_t)i <= e->last_rx) {
        e->bad_rx++; /* not what was sent, or not in order, or twice */
        return;
    }
    e->last_rx = i;
    e->got[i] = 1;
}

static void end_init(sim_t *s, end_t *e, pipe_t *out, uint32_t n_tx, uint32_t n_peer,
                     const arrest_link_config_t *cfg)
{
    memset(e, 0, sizeof(*e));
    e->sim = s;
    e->out = out;
    e->plat.user = e;
    e->plat.clock_ms = sim_clock;
    e->plat.uart_write = sim_uart_write;
    e->n_tx = n_tx;
    e->inflight = -1;
    e->last_rx = -1;
    e->acked = calloc(n_tx + 1, 1);
    e->got = calloc(n_peer + 1, 1);
    assert_non_null(e->acked);
    assert_non_null(e->got);
    assert_int_equal(arrest_link_init(&e->link, cfg, &e->plat, on_deliver, e), ARREST_OK);
}

static void end_free(end_t *e)
{
    free(e->acked);
    free(e->got);
}

static void deliver_due(sim_t *s, pipe_t *p, end_t *to)
{
    while (p->head != p->tail && p->t_us[p->head % PIPE_CAP] <= s->now_us) {
        uint8_t b = p->b[p->head % PIPE_CAP];
        p->head++;
        assert_true(arrest_link_input(&to->link, &b, 1) >= 0);
    }
}

static void app_step(end_t *e)
{
    arrest_err_t r = arrest_link_poll(&e->link);
    if (r == ARREST_ERR_TIMEOUT) {
        e->timeouts++;
        assert_true(e->inflight >= 0);
        e->acked[e->inflight] = 2;
        e->inflight = -1;
    } else {
        assert_int_equal(r, ARREST_OK);
    }
    if (e->inflight >= 0 && !arrest_link_busy(&e->link)) {
        e->acked[e->inflight] = 1;
        e->inflight = -1;
    }
    if (e->inflight < 0 && e->next_tx < e->n_tx) {
        uint8_t buf[ARREST_HDLC_MAX_PAYLOAD];
        size_t n = make_record(e->next_tx, buf);
        assert_int_equal(arrest_link_send(&e->link, buf, n), ARREST_OK);
        assert_int_equal(arrest_link_send(&e->link, buf, n), ARREST_ERR_STATE);
        e->inflight = (int32_t)e->next_tx;
        e->next_tx++;
    }
}

static int done(const sim_t *s)
{
    return s->a.next_tx == s->a.n_tx && s->b.next_tx == s->b.n_tx && s->a.inflight < 0 &&
           s->b.inflight < 0 && s->ab.head == s->ab.tail && s->ba.head == s->ba.tail;
}

/* Run until both ends have sent everything (or max_ms of simulated time). */
static void run(sim_t *s, uint64_t max_ms)
{
    uint64_t t;
    for (t = 0; t < max_ms && !done(s); t++) {
        s->now_us = t * 1000u;
        deliver_due(s, &s->ab, &s->b);
        deliver_due(s, &s->ba, &s->a);
        app_step(&s->a);
        app_step(&s->b);
    }
    assert_true(done(s));
}

/* The counters of one end add up (see arrest/link.h). */
static void check_counters(const end_t *e)
{
    const arrest_link_stats_t *st = &e->link.stats;
    const arrest_hdlc_stats_t *ds = &e->link.dec.stats;
    assert_int_equal(st->tx_accepted,
                     st->tx_acked + st->tx_dropped + (uint32_t)arrest_link_busy(&e->link));
    assert_int_equal(st->tx_data_frames, st->tx_accepted + st->tx_retries);
    assert_int_equal(st->rx_data, st->rx_delivered + st->rx_duplicates + st->rx_stale_data +
                                      st->rx_no_session + st->rx_bad_header);
    assert_int_equal(ds->frames, st->rx_data + st->rx_acks + st->rx_nacks + st->rx_resyncs +
                                     st->rx_stale + st->rx_other);
    assert_int_equal(st->rx_acks, st->tx_acked);
    assert_int_equal(st->tx_resyncs, st->rx_no_session);
    assert_int_equal(st->tx_dropped, e->timeouts);
    assert_int_equal(st->rx_delivered, e->n_rx);
    assert_int_equal(e->writes, st->tx_data_frames + st->tx_acks + st->tx_nacks + st->tx_resyncs);
    assert_true(st->tx_retries <= (uint32_t)e->link.cfg.max_retries * st->tx_accepted);
}

static void check_delivery(const end_t *rx, const end_t *tx, int expect_all)
{
    uint32_t i;
    uint32_t n_got = 0;
    assert_int_equal(rx->bad_rx, 0); /* every delivery was a sent record, in order, once */
    for (i = 0; i < tx->n_tx; i++) {
        n_got += rx->got[i];
        if (tx->acked[i] == 1) {
            assert_int_equal(rx->got[i], 1); /* an ACKed record was delivered */
        }
        if (expect_all) {
            assert_int_equal(tx->acked[i], 1);
            assert_int_equal(rx->got[i], 1);
        }
    }
    assert_int_equal(n_got, rx->n_rx);
}

static sim_t *sim_new(const impair_t *imp, uint64_t seed, uint32_t n_ab, uint32_t n_ba,
                      const arrest_link_config_t *cfg)
{
    sim_t *s = calloc(1, sizeof(*s));
    assert_non_null(s);
    s->imp = *imp;
    s->r.s = seed;
    end_init(s, &s->a, &s->ab, n_ab, n_ba, cfg);
    end_init(s, &s->b, &s->ba, n_ba, n_ab, cfg);
    return s;
}

static void sim_free(sim_t *s)
{
    end_free(&s->a);
    end_free(&s->b);
    free(s);
}

/* A clean line: everything delivered once, no retries. */
static void test_clean_line(void **state)
{
    impair_t imp = { 0, 0, 0, 0, 0, 0 };
    sim_t *s = sim_new(&imp, 1, 500, 300, NULL);
    (void)state;
    run(s, 100000);
    check_delivery(&s->b, &s->a, 1);
    check_delivery(&s->a, &s->b, 1);
    check_counters(&s->a);
    check_counters(&s->b);
    assert_int_equal(s->a.link.stats.tx_retries, 0);
    assert_int_equal(s->b.link.stats.rx_duplicates, 0);
    assert_int_equal(s->b.link.dec.stats.fcs_errors, 0);
    sim_free(s);
}

/* A bad line, full duplex, with enough retries: all records delivered, in order, once. */
static void test_impaired_line_all_delivered(void **state)
{
    impair_t imp = { 0.003, 0.002, 0.002, 0.05, 0.05, 0 };
    arrest_link_config_t cfg = ARREST_LINK_CONFIG_INIT;
    uint64_t seed;
    (void)state;
    cfg.max_retries = 40;
    for (seed = 1; seed <= 4; seed++) {
        sim_t *s = sim_new(&imp, seed, 1500, 800, &cfg);
        run(s, 10000000);
        check_delivery(&s->b, &s->a, 1);
        check_delivery(&s->a, &s->b, 1);
        check_counters(&s->a);
        check_counters(&s->b);
        /* the impairments were exercised: every kind of counter moved */
        assert_true(s->a.link.stats.tx_retries > 0);
        assert_true(s->b.link.stats.rx_duplicates > 0);
        assert_true(s->b.link.dec.stats.fcs_errors > 0);
        assert_true(s->a.link.stats.rx_nacks > 0);
        assert_true(s->a.link.stats.rx_stale > 0);
        assert_int_equal(s->a.link.stats.tx_dropped, 0);
        assert_int_equal(s->b.link.stats.rx_gaps, 0);
        sim_free(s);
    }
}

/* A worse line and few retries: some records are dropped, but every delivered one was sent, in
 * order, once; every ACKed one was delivered; the counters add up; the receiver sees the gaps. */
static void test_lossy_line_bounded_retries(void **state)
{
    impair_t imp = { 0.01, 0.005, 0.005, 0.15, 0.05, 0 };
    arrest_link_config_t cfg = ARREST_LINK_CONFIG_INIT;
    sim_t *s;
    (void)state;
    uint64_t seed;
    cfg.max_retries = 1;
    for (seed = 99; seed < 103; seed++) {
        s = sim_new(&imp, seed, 2000, 2000, &cfg);
        run(s, 10000000);
        check_delivery(&s->b, &s->a, 0);
        check_delivery(&s->a, &s->b, 0);
        check_counters(&s->a);
        check_counters(&s->b);
        assert_true(s->a.link.stats.tx_dropped > 0);
        assert_true(s->b.link.stats.rx_gaps > 0);
        assert_true(s->b.n_rx > 1000);
        sim_free(s);
    }
}

/* Dead line: the frame goes out at 0, then every rto_ms max_retries times, and is dropped
 * (ARREST_ERR_TIMEOUT, once) one rto after the last retry. */
static void test_timeout_and_retry_bound(void **state)
{
    impair_t imp = { 0, 0, 0, 0, 0, 1 };
    sim_t *s = sim_new(&imp, 3, 0, 0, NULL);
    arrest_link_t *l = &s->a.link;
    uint8_t pl[3] = { 1, 2, 3 };
    uint32_t writes_at[16];
    uint32_t nw = 0;
    uint64_t t;
    int drops = 0;
    (void)state;
    assert_int_equal(l->cfg.rto_ms, 50);
    assert_int_equal(l->cfg.max_retries, 5);
    assert_int_equal(arrest_link_send(l, pl, 3), ARREST_OK);
    writes_at[nw++] = 0;
    for (t = 0; t <= 400; t++) {
        uint32_t before = l->stats.tx_data_frames;
        arrest_err_t r;
        s->now_us = t * 1000u;
        r = arrest_link_poll(l);
        if (l->stats.tx_data_frames != before) {
            writes_at[nw++] = (uint32_t)t;
        }
        if (r == ARREST_ERR_TIMEOUT) {
            drops++;
            assert_int_equal(t, 6 * 50);
        } else {
            assert_int_equal(r, ARREST_OK);
        }
    }
    assert_int_equal(drops, 1);
    assert_int_equal(nw, 6);
    for (t = 0; t < 6; t++) {
        assert_int_equal(writes_at[t], 50 * t);
    }
    assert_int_equal(l->stats.tx_retries, 5);
    assert_int_equal(l->stats.tx_dropped, 1);
    assert_false(arrest_link_busy(l));
    /* the next payload takes the next sequence number */
    assert_int_equal(l->tx_seq, 1);
    sim_free(s);
}

/* A damaged frame is NACKed and retransmitted at once, long before the timeout. */
static void test_nack_fast_retransmit(void **state)
{
    impair_t imp = { 0, 0, 0, 0, 0, 0 };
    sim_t *s = sim_new(&imp, 5, 0, 0, NULL);
    uint8_t pl[4] = { 9, 8, 7, 6 };
    uint8_t frame[ARREST_HDLC_ENCODED_MAX(4 + 7)];
    arrest_err_t n;
    uint64_t t;
    (void)state;
    /* hand B a damaged copy of A's frame, then let the line run */
    n = (arrest_err_t)link_frame(1, 0, 0, pl, 4, frame, sizeof(frame));
    frame[12] ^= 0x01;
    assert_int_equal(arrest_link_send(&s->a.link, pl, 4), ARREST_OK);
    s->ab.head = s->ab.tail; /* A's good copy is lost */
    assert_int_equal(arrest_link_input(&s->b.link, frame, (size_t)n), 0);
    assert_int_equal(s->b.link.stats.tx_nacks, 1);
    for (t = 1; t < 20; t++) {
        s->now_us = t * 1000u;
        deliver_due(s, &s->ab, &s->b);
        deliver_due(s, &s->ba, &s->a);
        assert_int_equal(arrest_link_poll(&s->a.link), ARREST_OK);
    }
    assert_int_equal(s->a.link.stats.rx_nacks, 1);
    assert_int_equal(s->a.link.stats.tx_retries, 1);
    assert_int_equal(s->a.link.stats.tx_acked, 1);
    assert_int_equal(s->b.link.stats.rx_delivered, 1);
    assert_false(arrest_link_busy(&s->a.link));
    sim_free(s);
}

/* A doubled frame is delivered once and ACKed twice; the second ACK is stale. */
static void test_duplicate_suppressed(void **state)
{
    impair_t imp = { 0, 0, 0, 0, 0, 0 };
    sim_t *s = sim_new(&imp, 6, 1, 0, NULL);
    uint8_t frame[ARREST_HDLC_ENCODED_MAX(ARREST_HDLC_MAX_PAYLOAD)];
    uint8_t rec[ARREST_HDLC_MAX_PAYLOAD];
    size_t len = make_record(0, rec);
    size_t n = link_frame(1, 0, 0, rec, len, frame, sizeof(frame));
    (void)state;
    assert_int_equal(arrest_link_send(&s->a.link, rec, len), ARREST_OK);
    s->a.inflight = 0;
    s->a.next_tx = 1;
    line_send(s, &s->ab, frame, n); /* the same frame again */
    run(s, 1000);
    assert_int_equal(s->b.link.stats.rx_delivered, 1);
    assert_int_equal(s->b.link.stats.rx_duplicates, 1);
    assert_int_equal(s->b.link.stats.tx_acks, 2);
    assert_int_equal(s->a.link.stats.rx_stale, 1);
    assert_int_equal(s->b.n_rx, 1);
    check_counters(&s->a);
    check_counters(&s->b);
    sim_free(s);
}

/* Regression (found by test_lossy_line_bounded_retries): 7 frames in a row dropped by the sender
 * without the receiver seeing any; the 8th carries the number of the last delivered frame. With
 * duplicate detection by number alone it was ACKed and lost; it must be delivered. */
static void test_resync_after_seven_drops(void **state)
{
    impair_t imp = { 0, 0, 0, 0, 0, 0 };
    arrest_link_config_t cfg = ARREST_LINK_CONFIG_INIT;
    sim_t *s;
    uint64_t t = 0;
    uint32_t k;
    (void)state;
    cfg.max_retries = 0;
    s = sim_new(&imp, 8, 9, 0, &cfg);
    for (k = 0; k < 9; k++) {
        uint8_t rec[ARREST_HDLC_MAX_PAYLOAD];
        size_t len = make_record(k, rec);
        s->imp.dead = (k >= 1 && k <= 7);
        assert_int_equal(arrest_link_send(&s->a.link, rec, len), ARREST_OK);
        assert_int_equal(s->a.link.tx_seq, k % 8);
        for (;;) {
            arrest_err_t r;
            s->now_us = t * 1000u;
            deliver_due(s, &s->ab, &s->b);
            deliver_due(s, &s->ba, &s->a);
            r = arrest_link_poll(&s->a.link);
            t++;
            if (!arrest_link_busy(&s->a.link)) {
                assert_int_equal(r, s->imp.dead ? ARREST_ERR_TIMEOUT : ARREST_OK);
                break;
            }
        }
    }
    assert_int_equal(s->a.link.stats.tx_dropped, 7);
    assert_int_equal(s->a.link.stats.tx_acked, 2);
    assert_int_equal(s->b.link.stats.rx_delivered, 2);
    assert_int_equal(s->b.link.stats.rx_duplicates, 0);
    assert_int_equal(s->b.got[0], 1);
    assert_int_equal(s->b.got[8], 1);
    assert_int_equal(s->b.bad_rx, 0);
    sim_free(s);
}

/* ---- replays (a byte-exact copy of an old frame put on the line again) */

/* Send records 0..n-1 from A to B on a clean line, one at a time, keeping a copy of the bytes A
 * wrote for record `keep` (its first transmission) in frame/len. */
static void send_clean(sim_t *s, uint32_t from, uint32_t n, uint32_t keep, uint8_t *frame,
                       size_t *len, uint64_t *t)
{
    uint32_t k;
    for (k = from; k < from + n; k++) {
        uint8_t rec[ARREST_LINK_MAX_PAYLOAD];
        size_t rl = make_record(k, rec);
        size_t tail0 = s->ab.tail;
        assert_int_equal(arrest_link_send(&s->a.link, rec, rl), ARREST_OK);
        if (k == keep) {
            size_t i;
            *len = s->ab.tail - tail0;
            for (i = 0; i < *len; i++) {
                frame[i] = s->ab.b[(tail0 + i) % PIPE_CAP];
            }
        }
        while (arrest_link_busy(&s->a.link)) {
            s->now_us = ++*t * 1000u;
            deliver_due(s, &s->ab, &s->b);
            deliver_due(s, &s->ba, &s->a);
            assert_int_equal(arrest_link_poll(&s->a.link), ARREST_OK);
        }
    }
}

/* Reliability R11: a byte-exact replay of an old data frame. Frame 1 and frame 9 carry the same
 * 3-bit sequence number; replayed after frame 9, frame 1 was delivered again (a duplicate row in
 * arrest-record) and counted as 7 frames lost. With the 16-bit counter it is stale: refused, not
 * ACKed, nothing lost; so is a replay of any older frame, and the stream goes on. */
static void test_replay_old_frame_refused(void **state)
{
    impair_t imp = { 0, 0, 0, 0, 0, 0 };
    sim_t *s = sim_new(&imp, 11, 20, 0, NULL);
    uint8_t f1[ARREST_HDLC_ENCODED_MAX(ARREST_HDLC_MAX_PAYLOAD)];
    uint8_t f4[ARREST_HDLC_ENCODED_MAX(ARREST_HDLC_MAX_PAYLOAD)];
    size_t n1 = 0, n4 = 0;
    uint64_t t = 0;
    uint32_t acks;
    (void)state;
    send_clean(s, 0, 4, 1, f1, &n1, &t);
    send_clean(s, 4, 6, 4, f4, &n4, &t);
    assert_int_equal(s->b.link.stats.rx_delivered, 10);
    acks = s->b.link.stats.tx_acks;
    assert_int_equal(arrest_link_input(&s->b.link, f1, n1), 0); /* same number as the last */
    assert_int_equal(arrest_link_input(&s->b.link, f4, n4), 0); /* an older number */
    assert_int_equal(s->b.link.stats.rx_stale_data, 2);
    assert_int_equal(s->b.link.stats.tx_acks, acks); /* not answered */
    assert_int_equal(s->b.link.stats.rx_lost, 0);
    assert_int_equal(s->b.link.stats.rx_gaps, 0);
    assert_int_equal(s->b.link.stats.rx_duplicates, 0);
    send_clean(s, 10, 10, 99, f1, &n1, &t);
    assert_int_equal(s->b.n_rx, 20);
    assert_int_equal(s->b.bad_rx, 0); /* nothing twice, nothing out of order */
    for (t = 0; t < 20; t++) {
        assert_int_equal(s->b.got[t], 1);
    }
    sim_free(s);
}

/* A replayed old ACK carrying the outstanding frame's sequence number does not acknowledge it (a
 * number alone would: the frame would count as delivered and be lost). */
static void test_replay_old_ack_stale(void **state)
{
    impair_t imp = { 0, 0, 0, 0, 0, 0 };
    sim_t *s = sim_new(&imp, 12, 10, 0, NULL);
    uint8_t ack1[32];
    size_t n_ack = 0;
    uint8_t dummy[ARREST_HDLC_ENCODED_MAX(ARREST_HDLC_MAX_PAYLOAD)];
    size_t nd = 0;
    uint8_t rec[ARREST_LINK_MAX_PAYLOAD];
    uint64_t t = 0;
    size_t tail0, i;
    (void)state;
    send_clean(s, 0, 1, 99, dummy, &nd, &t);
    tail0 = s->ba.tail;
    send_clean(s, 1, 1, 99, dummy, &nd, &t); /* B's ACK of frame 1, kept */
    n_ack = s->ba.tail - tail0;
    assert_true(n_ack > 0 && n_ack <= sizeof(ack1));
    for (i = 0; i < n_ack; i++) {
        ack1[i] = s->ba.b[(tail0 + i) % PIPE_CAP];
    }
    send_clean(s, 2, 7, 99, dummy, &nd, &t);
    /* frame 9 (sequence number 1 again) outstanding, its copy lost on the line */
    assert_int_equal(arrest_link_send(&s->a.link, rec, make_record(9, rec)), ARREST_OK);
    s->ab.head = s->ab.tail;
    assert_int_equal(s->a.link.tx_seq, 1);
    assert_int_equal(arrest_link_input(&s->a.link, ack1, n_ack), 0);
    assert_true(arrest_link_busy(&s->a.link));
    assert_int_equal(s->a.link.stats.rx_stale, 1);
    assert_int_equal(s->a.link.stats.tx_acked, 9);
    sim_free(s);
}

/* ---- sessions: resets at every point of an exchange (reliability B5) */

#define X_MSGS 5u
#define X_NONE (-1)
#define X_BOOT (-2)
#define X_NEVER UINT64_MAX

/* One end of the exchange: sends a fixed "booted" message first after every boot (the same bytes
 * each time), then its messages 0..X_MSGS-1 ([0x4D, index]); the application keeps its index over
 * a reset and counts the message in flight at a reset as lost. */
typedef struct {
    end_t *e;
    uint32_t boots;      /* boots so far (the first included) */
    int pending_boot;    /* the booted message is still to be sent */
    int inflight;        /* X_NONE, X_BOOT or the index awaiting its ACK */
    uint32_t next;       /* next index to send */
    uint8_t acked[X_MSGS];
    uint32_t boot_acked; /* booted messages ACKed */
    uint32_t boot_lost;  /* booted messages in flight at a reset */
    uint32_t boot_sent;  /* booted messages sent */
    /* what this end received from the peer */
    int rx[4 * X_MSGS];
    uint32_t n_rx;
    uint32_t boot_rx;    /* booted messages delivered */
    uint32_t resets;
} xend_t;

static xend_t *xa_of, *xb_of; /* the two ends of the running exchange */

static void x_deliver(void *user, const uint8_t *p, uint16_t len)
{
    xend_t *x = ((end_t *)user == xa_of->e) ? xa_of : xb_of;
    if (len == 1 && p[0] == 0xB0) {
        x->boot_rx++;
    } else {
        assert_int_equal(len, 2);
        assert_int_equal(p[0], 0x4D);
        assert_true(x->n_rx < 4 * X_MSGS);
        x->rx[x->n_rx++] = p[1];
    }
}

static void x_boot(xend_t *x, uint32_t nonce_base)
{
    arrest_link_config_t cfg = ARREST_LINK_CONFIG_INIT;
    cfg.boot_nonce = nonce_base + x->boots * 0x9E3779B9u; /* differs between boots */
    x->boots++;
    x->pending_boot = 1;
    x->inflight = X_NONE;
    assert_int_equal(arrest_link_init(&x->e->link, &cfg, &x->e->plat, x_deliver, x->e), ARREST_OK);
}

static void x_step(xend_t *x)
{
    static const uint8_t booted[1] = { 0xB0 };
    arrest_err_t r = arrest_link_poll(&x->e->link);
    assert_true(r == ARREST_OK); /* a clean line: nothing is dropped */
    if (x->inflight != X_NONE && !arrest_link_busy(&x->e->link)) {
        if (x->inflight == X_BOOT) {
            x->boot_acked++;
        } else {
            x->acked[x->inflight] = 1;
        }
        x->inflight = X_NONE;
    }
    if (x->inflight == X_NONE && x->pending_boot) {
        assert_int_equal(arrest_link_send(&x->e->link, booted, 1), ARREST_OK);
        x->pending_boot = 0;
        x->inflight = X_BOOT;
        x->boot_sent++;
    } else if (x->inflight == X_NONE && x->next < X_MSGS) {
        uint8_t m[2] = { 0x4D, (uint8_t)x->next };
        assert_int_equal(arrest_link_send(&x->e->link, m, 2), ARREST_OK);
        x->inflight = (int)x->next++;
    }
}

static int x_done(const sim_t *s, const xend_t *a, const xend_t *b)
{
    return a->inflight == X_NONE && b->inflight == X_NONE && !a->pending_boot &&
           !b->pending_boot && a->next == X_MSGS && b->next == X_MSGS && s->ab.head == s->ab.tail &&
           s->ba.head == s->ba.tail;
}

/* What r received from its peer s: every booted message s saw ACKed was delivered (the second
 * boot's, byte for byte the first one's, is not taken for a retransmission), every ACKed message
 * was delivered, in order; a message twice only right after a reset of r (its ACK was cut, the
 * peer sent it again, and r had forgotten it), at most once per reset of r. */
static void x_check(const xend_t *r, const xend_t *snd)
{
    uint32_t i, k, dups = 0;
    assert_int_equal(snd->boot_acked + snd->boot_lost, snd->boot_sent);
    assert_true(r->boot_rx >= snd->boot_acked);
    assert_true(r->boot_rx <= snd->boot_acked + snd->boot_lost + r->resets);
    for (i = 0; i < r->n_rx; i++) {
        if (i > 0 && r->rx[i] <= r->rx[i - 1]) {
            assert_int_equal(r->rx[i], r->rx[i - 1]);
            dups++;
        }
    }
    assert_true(dups <= r->resets);
    for (k = 0; k < X_MSGS; k++) {
        int seen = 0;
        for (i = 0; i < r->n_rx; i++) {
            seen |= (r->rx[i] == (int)k);
        }
        if (snd->acked[k]) {
            assert_true(seen);
        }
    }
}

/* Run the exchange (both ends sending at once on a clean line) and reset one end at time
 * reset_us (its link re-initialised with a new boot nonce; the bytes it had not yet put on the
 * line lost). Returns the time the exchange took, us. */
static uint64_t x_run(int reset_b, uint64_t reset_us)
{
    impair_t imp = { 0, 0, 0, 0, 0, 0 };
    sim_t *s = sim_new(&imp, 21, 0, 0, NULL);
    xend_t xa, xb;
    xend_t *xr = reset_b ? &xb : &xa;
    pipe_t *cut = reset_b ? &s->ba : &s->ab;
    uint64_t t;
    memset(&xa, 0, sizeof(xa));
    memset(&xb, 0, sizeof(xb));
    xa.e = &s->a;
    xb.e = &s->b;
    xa_of = &xa;
    xb_of = &xb;
    x_boot(&xa, 0x1000u);
    x_boot(&xb, 0x2000u);
    for (t = 0; t < 2000000u && !(x_done(s, &xa, &xb) && (t > reset_us || reset_us == X_NEVER));
         t += 50u) {
        s->now_us = t;
        if (t == reset_us) {
            if (xr->inflight == X_BOOT) {
                xr->boot_lost++; /* lost with the reset (the application knows) */
            }
            while (cut->tail > cut->head && cut->t_us[(cut->tail - 1u) % PIPE_CAP] > t) {
                cut->tail--; /* not yet on the line: lost */
            }
            xr->resets++;
            x_boot(xr, reset_b ? 0x2000u : 0x1000u);
        }
        deliver_due(s, &s->ab, &s->b);
        deliver_due(s, &s->ba, &s->a);
        x_step(&xa);
        x_step(&xb);
    }
    if (!x_done(s, &xa, &xb)) {
        print_message("reset %c at %llu us: A next %u inflight %d busy %d, B next %u inflight %d "
                      "busy %d\n", reset_b ? 'B' : 'A', (unsigned long long)reset_us, xa.next,
                      xa.inflight, arrest_link_busy(&s->a.link), xb.next, xb.inflight,
                      arrest_link_busy(&s->b.link));
    }
    assert_true(x_done(s, &xa, &xb)); /* no deadlock */
    x_check(&xb, &xa);
    x_check(&xa, &xb);
    assert_int_equal(s->a.link.stats.rx_stale_data + s->b.link.stats.rx_stale_data, 0);
    assert_int_equal(s->a.link.stats.rx_bad_header + s->b.link.stats.rx_bad_header, 0);
    sim_free(s);
    return t;
}

static void test_reset_every_point(void **state)
{
    uint64_t len, t;
    int side;
    (void)state;
    len = x_run(0, X_NEVER); /* no reset: how long the exchange lasts */
    assert_true(len > 1000u && len < 100000u);
    for (side = 0; side < 2; side++) {
        for (t = 0; t <= len + 100u; t += 50u) {
            x_run(side, t);
        }
    }
    print_message("resets: %llu points per side (every 50 us of a %llu us exchange)\n",
                  (unsigned long long)(len / 50u + 3u), (unsigned long long)len);
}

/* A peer that boots again with the nonce of its previous boot (a misconfigured source): its first
 * payload is refused as stale until dropped, the next session (nonce + 1) gets through. */
static void test_reset_same_nonce_recovers(void **state)
{
    impair_t imp = { 0, 0, 0, 0, 0, 0 };
    sim_t *s = sim_new(&imp, 22, 0, 0, NULL);
    uint8_t m[1] = { 0xB0 };
    uint64_t t = 0;
    int boot, k;
    (void)state;
    for (boot = 0; boot < 2; boot++) {
        assert_int_equal(arrest_link_init(&s->a.link, NULL, &s->a.plat, on_deliver, &s->a),
                         ARREST_OK);
        for (k = 0; k < 2; k++) {
            assert_int_equal(arrest_link_send(&s->a.link, m, 1), ARREST_OK);
            while (arrest_link_busy(&s->a.link)) {
                s->now_us = ++t * 1000u;
                deliver_due(s, &s->ab, &s->b);
                deliver_due(s, &s->ba, &s->a);
                (void)arrest_link_poll(&s->a.link);
            }
        }
    }
    /* boot 1: both delivered; boot 2: the first refused (6 copies) and dropped, the second in */
    assert_int_equal(s->b.link.stats.rx_delivered, 3);
    assert_int_equal(s->b.link.stats.rx_stale_data, 6);
    assert_int_equal(s->a.link.stats.tx_dropped, 1);
    assert_int_equal(s->b.link.stats.rx_sessions, 2);
    sim_free(s);
}

static void test_bad_args(void **state)
{
    arrest_link_t l;
    arrest_platform_t p;
    arrest_link_config_t cfg = ARREST_LINK_CONFIG_INIT;
    uint8_t big[ARREST_LINK_MAX_PAYLOAD + 1];
    (void)state;
    memset(&p, 0, sizeof(p));
    memset(big, 0, sizeof(big));
    assert_int_equal(arrest_link_init(NULL, NULL, &p, NULL, NULL), ARREST_ERR_NULL);
    assert_int_equal(arrest_link_init(&l, NULL, &p, NULL, NULL), ARREST_ERR_NULL);
    p.clock_ms = sim_clock;
    assert_int_equal(arrest_link_init(&l, NULL, &p, NULL, NULL), ARREST_ERR_NULL);
    p.uart_write = sim_uart_write;
    cfg.rto_ms = 0;
    assert_int_equal(arrest_link_init(&l, &cfg, &p, NULL, NULL), ARREST_ERR_PARAM);
    assert_int_equal(arrest_link_send(&l, big, 1), ARREST_ERR_NULL); /* zeroed by the failed init */
    {
        impair_t imp = { 0, 0, 0, 0, 0, 1 };
        sim_t *s = sim_new(&imp, 7, 0, 0, NULL);
        assert_int_equal(arrest_link_send(&s->a.link, big, sizeof(big)), ARREST_ERR_NOSPACE);
        assert_int_equal(arrest_link_send(&s->a.link, NULL, 3), ARREST_ERR_NULL);
        assert_false(arrest_link_busy(&s->a.link));
        assert_int_equal(s->a.link.stats.tx_accepted, 0);
        assert_int_equal(arrest_link_send(&s->a.link, NULL, 0), ARREST_OK); /* empty payload */
        assert_int_equal(arrest_link_input(&s->a.link, NULL, 2), ARREST_ERR_NULL);
        assert_int_equal(arrest_link_poll(NULL), ARREST_ERR_NULL);
        sim_free(s);
    }
    assert_false(arrest_link_busy(NULL));
}

/* ---- arrest_proto_link_send(): the same frame as arrest_proto_encode() + arrest_link_send() */

typedef struct {
    uint8_t b[256];
    size_t n;
} capture_t;

static arrest_err_t cap_write(void *user, const uint8_t *data, size_t len)
{
    capture_t *c = user;
    assert_true(c->n + len <= sizeof(c->b));
    memcpy(c->b + c->n, data, len);
    c->n += len;
    return ARREST_OK;
}

static uint32_t zero_clock(void *user)
{
    (void)user;
    return 0;
}

static void cap_link(arrest_link_t *l, arrest_platform_t *p, capture_t *c)
{
    memset(p, 0, sizeof(*p));
    memset(c, 0, sizeof(*c));
    p->user = c;
    p->clock_ms = zero_clock;
    p->uart_write = cap_write;
    assert_int_equal(arrest_link_init(l, NULL, p, NULL, NULL), ARREST_OK);
}

static void test_proto_link_send(void **state)
{
    arrest_link_t l1, l2;
    arrest_platform_t p1, p2;
    capture_t c1, c2;
    arrest_msg_t m, bad;
    uint8_t enc[ARREST_PROTO_MAX];
    arrest_err_t n;
    (void)state;
    memset(&m, 0, sizeof(m));
    m.id = (uint8_t)ARREST_MSG_TIME_REQ;
    m.u.time_req.seq = 0x1234;
    m.u.time_req.t_ctrl_ms = 987654u;
    cap_link(&l1, &p1, &c1);
    cap_link(&l2, &p2, &c2);
    n = arrest_proto_encode(&m, enc, sizeof(enc));
    assert_true(n > 0);
    assert_int_equal(arrest_link_send(&l2, enc, (size_t)n), ARREST_OK);
    assert_int_equal(arrest_proto_link_send(&l1, &m), ARREST_OK);
    assert_true(c1.n > (size_t)n);
    assert_int_equal(c1.n, c2.n);
    assert_memory_equal(c1.b, c2.b, c1.n);
    assert_int_equal(arrest_proto_link_send(&l1, &m), ARREST_ERR_STATE); /* one outstanding */
    /* a message the encoder refuses sends nothing */
    cap_link(&l1, &p1, &c1);
    bad = m;
    bad.id = 0xEE;
    assert_int_equal(arrest_proto_link_send(&l1, &bad), ARREST_ERR_PARAM);
    assert_int_equal(c1.n, 0);
    assert_false(arrest_link_busy(&l1));
    assert_int_equal(arrest_proto_link_send(NULL, &m), ARREST_ERR_NULL);
    assert_int_equal(arrest_proto_link_send(&l1, NULL), ARREST_ERR_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_clean_line),
        cmocka_unit_test(test_proto_link_send),
        cmocka_unit_test(test_impaired_line_all_delivered),
        cmocka_unit_test(test_lossy_line_bounded_retries),
        cmocka_unit_test(test_timeout_and_retry_bound),
        cmocka_unit_test(test_nack_fast_retransmit),
        cmocka_unit_test(test_duplicate_suppressed),
        cmocka_unit_test(test_resync_after_seven_drops),
        cmocka_unit_test(test_replay_old_frame_refused),
        cmocka_unit_test(test_replay_old_ack_stale),
        cmocka_unit_test(test_reset_every_point),
        cmocka_unit_test(test_reset_same_nonce_recovers),
        cmocka_unit_test(test_bad_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
