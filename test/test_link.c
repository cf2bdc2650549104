/* Reliable link: stop-and-wait ARQ through a simulated serial line that flips bits, drops and
 * duplicates bytes and whole frames; simulated time; counters that add up. */
#include "testutil.h"

#include "arrest/link.h"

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

/* Record i: [i u32 LE][len-4 bytes derived from i], len 4..ARREST_HDLC_MAX_PAYLOAD. */
static size_t make_record(uint32_t i, uint8_t *buf)
{
    trng_t r = { 0x1234567ull + i * 7919ull };
    size_t len = 4u + (size_t)(trng_next(&r) % (ARREST_HDLC_MAX_PAYLOAD - 3));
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
    assert_int_equal(st->rx_data, st->rx_delivered + st->rx_duplicates);
    assert_int_equal(ds->frames,
                     st->rx_data + st->rx_acks + st->rx_nacks + st->rx_stale + st->rx_other);
    assert_int_equal(st->rx_acks, st->tx_acked);
    assert_int_equal(st->tx_dropped, e->timeouts);
    assert_int_equal(st->rx_delivered, e->n_rx);
    assert_int_equal(e->writes, st->tx_data_frames + st->tx_acks + st->tx_nacks);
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
    uint8_t frame[ARREST_HDLC_ENCODED_MAX(4)];
    arrest_err_t n;
    uint64_t t;
    (void)state;
    /* hand B a damaged copy of A's frame, then let the line run */
    n = arrest_hdlc_encode(ARREST_HDLC_DATA, 0, pl, 4, frame, sizeof(frame));
    frame[4] ^= 0x01;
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
    arrest_err_t n = arrest_hdlc_encode(ARREST_HDLC_DATA, 0, rec, len, frame, sizeof(frame));
    (void)state;
    assert_int_equal(arrest_link_send(&s->a.link, rec, len), ARREST_OK);
    s->a.inflight = 0;
    s->a.next_tx = 1;
    line_send(s, &s->ab, frame, (size_t)n); /* the same frame again */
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

static void test_bad_args(void **state)
{
    arrest_link_t l;
    arrest_platform_t p;
    arrest_link_config_t cfg = ARREST_LINK_CONFIG_INIT;
    uint8_t big[ARREST_HDLC_MAX_PAYLOAD + 1];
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_clean_line),
        cmocka_unit_test(test_impaired_line_all_delivered),
        cmocka_unit_test(test_lossy_line_bounded_retries),
        cmocka_unit_test(test_timeout_and_retry_bound),
        cmocka_unit_test(test_nack_fast_retransmit),
        cmocka_unit_test(test_duplicate_suppressed),
        cmocka_unit_test(test_resync_after_seven_drops),
        cmocka_unit_test(test_bad_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
