/* Records binned at the angle the antenna had when the beacon was heard, through the whole chain:
 * a simulated radio MCU with its own drifting clock queues RSSI records (32 deep, as the RIOT
 * port) and answers the controller's TIME_REQ heartbeats; both ends run arrest_link over a
 * simulated 115200-baud serial line that loses, damages and doubles frames; the controller runs
 * arrest_cycle (scan, clock estimate, decisions). For every record the cycle accepts, the bin it
 * used is compared with the bin the antenna (the test's stepper log, in true time) pointed at
 * when the radio heard the beacon: the error must stay within 1 bin in every scenario, while
 * binning by arrival time (what the controller did before) is off by several bins.
 *
 * Time: true time in microseconds; controller clock floor(tau / 1000) ms; radio clock
 * floor(theta0 + (1 + rho) tau / 1000) ms. Both MCUs run their loop every 1 ms. */
#include "testutil.h"

#include "arrest/clock.h"
#include "arrest/link.h"
#include "arrest/move.h"
#include "arrest/proto.h"
#include "arrest/scan.h"

#define US_PER_BYTE 87.0 /* 10 bits at 115200 baud */
#define WIRE_MAX 4096
#define RADIO_QUEUE 32
#define MAX_RECORDS 65536
#define MAX_STEPS 200000

typedef struct {
    double p_drop;     /* a frame lost on the line */
    double p_corrupt;  /* a frame with one byte damaged (FCS error, NACK) */
    double p_dup;      /* a frame delivered twice */
    uint32_t pause_ms; /* the radio stops sending this long once per period (queue fills) */
    double beacon_hz;
    double rho;        /* radio clock drift */
    const char *name;
} scenario_t;

/* One direction of the serial line: chunks (one uart_write each) delivered in order. */
typedef struct {
    uint8_t buf[WIRE_MAX];
    uint16_t len[64];
    double at[64];
    uint32_t head, n, bytes_head, bytes_used;
    double free_at;
} wire_t;

typedef struct tworld tworld_t;

typedef struct {
    tworld_t *w;
    arrest_platform_t plat;
    arrest_link_t link;
    wire_t *tx;
} end_t;

struct tworld {
    const scenario_t *sc;
    trng_t rng;
    double tau;       /* us */
    double theta0_ms;
    wire_t to_radio, to_ctrl;
    end_t ctrl, radio;
    /* controller */
    arrest_antenna_t ant;
    arrest_pattern_t pat;
    arrest_tracker_t trk;
    arrest_cycle_t cyc;
    int dir;
    int32_t pos;
    double *step_t;   /* true time of each step, us */
    uint16_t *step_bin; /* bin after it */
    uint32_t nsteps;
    /* radio */
    arrest_msg_rssi_t q[RADIO_QUEUE];
    uint32_t q_head, q_len, q_drops;
    arrest_msg_time_resp_t resp;
    int resp_pending;
    uint16_t sweep_id;
    uint16_t serial;
    double *heard_us; /* by serial */
    uint8_t *in_scan; /* by serial: heard while the revolution ran */
    double next_beacon;
    double pause_from, pause_until;
    /* results */
    uint32_t timed, untimed_ok, refused, err_hist[4], arrival_max, timed_max;
    uint32_t delivered;
    uint32_t lost_in_scan; /* heard during a revolution, refused (arrived too late) */
};

static uint32_t ctrl_ms(const tworld_t *w)
{
    return (uint32_t)(uint64_t)floor(w->tau / 1000.0);
}

static uint32_t radio_ms(const tworld_t *w)
{
    return (uint32_t)(uint64_t)(int64_t)floor(w->theta0_ms + (1.0 + w->sc->rho) * w->tau / 1000.0);
}

static uint32_t e_clock(void *u)
{
    end_t *e = u;
    return (e == &e->w->ctrl) ? ctrl_ms(e->w) : radio_ms(e->w);
}

static void wire_put(wire_t *x, const uint8_t *d, size_t n, double at)
{
    uint32_t slot;
    size_t i;
    if (x->n == 64 || x->bytes_used + n > WIRE_MAX) {
        return; /* the UART's buffer is full: lost (the link retransmits) */
    }
    slot = (x->head + x->n) % 64u;
    x->len[slot] = (uint16_t)n;
    x->at[slot] = at;
    for (i = 0; i < n; i++) {
        x->buf[(x->bytes_head + x->bytes_used + i) % WIRE_MAX] = d[i];
    }
    x->bytes_used += (uint32_t)n;
    x->n++;
}

static arrest_err_t e_write(void *u, const uint8_t *d, size_t n)
{
    end_t *e = u;
    tworld_t *w = e->w;
    wire_t *x = e->tx;
    uint8_t tmp[256];
    double start = (x->free_at > w->tau) ? x->free_at : w->tau;
    double u1 = trng_uniform(&w->rng);
    assert_true(n <= sizeof(tmp));
    memcpy(tmp, d, n);
    x->free_at = start + US_PER_BYTE * (double)n;
    if (u1 < w->sc->p_drop) {
        return ARREST_OK;
    }
    if (u1 < w->sc->p_drop + w->sc->p_corrupt) {
        tmp[1 + trng_next(&w->rng) % (n - 2)] ^= 0x10;
    }
    wire_put(x, tmp, n, x->free_at);
    if (trng_uniform(&w->rng) < w->sc->p_dup) {
        wire_put(x, tmp, n, x->free_at);
    }
    return ARREST_OK;
}

/* Deliver the chunks whose last byte has arrived. */
static void wire_deliver(tworld_t *w, wire_t *x, end_t *to)
{
    while (x->n > 0 && x->at[x->head] <= w->tau) {
        uint8_t tmp[256];
        uint16_t n = x->len[x->head];
        uint16_t i;
        for (i = 0; i < n; i++) {
            tmp[i] = x->buf[(x->bytes_head + i) % WIRE_MAX];
        }
        x->bytes_head = (x->bytes_head + n) % WIRE_MAX;
        x->bytes_used -= n;
        x->head = (x->head + 1u) % 64u;
        x->n--;
        (void)arrest_link_input(&to->link, tmp, n);
    }
}

/* ------------------------------------------------------------------ the controller */

static void c_dir(void *u, int d)
{
    ((tworld_t *)u)->dir = d;
}

static void c_step(void *u)
{
    tworld_t *w = u;
    w->pos += w->dir;
    assert_true(w->nsteps < MAX_STEPS);
    w->step_t[w->nsteps] = w->tau;
    w->step_bin[w->nsteps] = (uint16_t)(((w->pos % N) + N) % N);
    w->nsteps++;
}

static void c_motors(void *u, int16_t l, int16_t r)
{
    (void)u;
    (void)l;
    (void)r;
}

static arrest_err_t c_send(void *u, const arrest_msg_t *m)
{
    tworld_t *w = u;
    return arrest_proto_link_send(&w->ctrl.link, m);
}

/* The bin the antenna pointed at, at true time t (from the step log). */
static uint16_t true_bin(const tworld_t *w, double t)
{
    uint32_t lo = 0, hi = w->nsteps;
    while (lo < hi) {
        uint32_t mid = (lo + hi) / 2u;
        if (w->step_t[mid] <= t) {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    return (lo == 0) ? (uint16_t)(N / 2) : w->step_bin[lo - 1u];
}

static uint32_t bin_dist(uint32_t a, uint32_t b)
{
    uint32_t d = (a + N - b) % N;
    return (d > N / 2) ? N - d : d;
}

static void on_record(tworld_t *w, const arrest_msg_t *m)
{
    static arrest_sweep_t before;
    uint32_t k, got = N;
    uint32_t timed0 = w->cyc.scan.timed;
    uint16_t truth = true_bin(w, w->heard_us[m->u.rssi.index]);
    uint16_t arrival = w->ant.bin;
    memcpy(&before, &w->cyc.sweep, sizeof(before));
    if (arrest_cycle_message(&w->cyc, m) != ARREST_OK) {
        w->refused++;
        w->lost_in_scan += w->in_scan[m->u.rssi.index];
        return;
    }
    for (k = 0; k < N; k++) {
        if (w->cyc.sweep.count[k] != before.count[k]) {
            got = k;
        }
    }
    assert_true(got < N);
    if (w->cyc.scan.timed == timed0) {
        w->untimed_ok++; /* before the first clock estimate: by arrival */
        return;
    }
    w->timed++;
    k = bin_dist(got, truth);
    w->err_hist[k < 3 ? k : 3]++;
    if (k > w->timed_max) {
        w->timed_max = k;
    }
    k = bin_dist(arrival, truth);
    if (k > w->arrival_max) {
        w->arrival_max = k;
    }
}

static void c_deliver(void *u, const uint8_t *p, uint16_t len)
{
    tworld_t *w = u;
    arrest_msg_t m;
    assert_int_equal(arrest_proto_decode(p, len, &m), ARREST_OK);
    w->delivered++;
    if (m.id == ARREST_MSG_RSSI) {
        on_record(w, &m);
    } else {
        (void)arrest_cycle_message(&w->cyc, &m);
    }
}

/* ------------------------------------------------------------------ the radio MCU */

static void r_deliver(void *u, const uint8_t *p, uint16_t len)
{
    tworld_t *w = u;
    arrest_msg_t m;
    assert_int_equal(arrest_proto_decode(p, len, &m), ARREST_OK);
    if (m.id == ARREST_MSG_SWEEP_START) {
        w->sweep_id = m.u.sweep_start.sweep_id;
    } else if (m.id == ARREST_MSG_TIME_REQ) {
        w->resp.seq = m.u.time_req.seq;
        w->resp.t_ctrl_ms = m.u.time_req.t_ctrl_ms;
        w->resp.t_radio_ms = radio_ms(w); /* stamped when delivered */
        w->resp_pending = 1;
    }
}

static void r_hear(tworld_t *w)
{
    arrest_msg_rssi_t *rec;
    if (w->q_len == RADIO_QUEUE) {
        w->q_drops++;
        return;
    }
    rec = &w->q[(w->q_head + w->q_len) % RADIO_QUEUE];
    memset(rec, 0, sizeof(*rec));
    rec->sweep_id = w->sweep_id;
    rec->index = w->serial;
    rec->rssi_dbm = -60;
    rec->lqi = 200;
    rec->timestamp_ms = radio_ms(w);
    w->heard_us[w->serial] = w->tau;
    w->in_scan[w->serial] = (w->cyc.scan.state == ARREST_SCAN_RUNNING);
    w->serial++;
    w->q_len++;
}

static void r_flush(tworld_t *w)
{
    arrest_msg_t m;
    uint8_t buf[ARREST_PROTO_MAX];
    if ((w->tau >= w->pause_from && w->tau < w->pause_until) ||
        arrest_link_busy(&w->radio.link)) {
        return;
    }
    memset(&m, 0, sizeof(m));
    if (w->resp_pending) {
        m.id = ARREST_MSG_TIME_RESP;
        m.u.time_resp = w->resp;
        w->resp_pending = 0;
    } else if (w->q_len > 0) {
        m.id = ARREST_MSG_RSSI;
        m.u.rssi = w->q[w->q_head];
        w->q_head = (w->q_head + 1u) % RADIO_QUEUE;
        w->q_len--;
    } else {
        return;
    }
    assert_int_equal(arrest_link_send(&w->radio.link, buf,
                                      (size_t)arrest_proto_encode(&m, buf, sizeof(buf))),
                     ARREST_OK);
}

/* ------------------------------------------------------------------ the run */

static void end_init(tworld_t *w, end_t *e, wire_t *tx, arrest_link_deliver_t deliver)
{
    e->w = w;
    e->tx = tx;
    e->plat.user = e;
    e->plat.clock_ms = e_clock;
    e->plat.uart_write = e_write;
    assert_int_equal(arrest_link_init(&e->link, NULL, &e->plat, deliver, w), ARREST_OK);
}

static tworld_t *world_new(const scenario_t *sc, uint64_t seed)
{
    tworld_t *w = calloc(1, sizeof(*w));
    assert_non_null(w);
    w->step_t = calloc(MAX_STEPS, sizeof(double));
    w->step_bin = calloc(MAX_STEPS, sizeof(uint16_t));
    w->heard_us = calloc(MAX_RECORDS, sizeof(double));
    w->in_scan = calloc(MAX_RECORDS, 1);
    assert_true(w->step_t != NULL && w->step_bin != NULL && w->heard_us != NULL &&
                w->in_scan != NULL);
    w->sc = sc;
    w->rng.s = seed;
    w->tau = 3.7e6;
    w->theta0_ms = 1e6 * trng_uniform(&w->rng) - 2e5;
    w->pos = N / 2;
    end_init(w, &w->ctrl, &w->to_radio, c_deliver);
    end_init(w, &w->radio, &w->to_ctrl, r_deliver);
    return w;
}

static uint32_t w_clock(void *u)
{
    return ctrl_ms((tworld_t *)u);
}

static void world_start(tworld_t *w, arrest_platform_t *plat)
{
    arrest_tracker_config_t tc;
    arrest_cycle_config_t cc = ARREST_CYCLE_CONFIG_INIT;
    memset(plat, 0, sizeof(*plat));
    plat->user = w;
    plat->clock_ms = w_clock;
    plat->stepper_dir = c_dir;
    plat->stepper_step = c_step;
    plat->motors_pwm = c_motors;
    assert_int_equal(arrest_antenna_init(&w->ant, plat, N / 2), ARREST_OK);
    arrest_pattern_model(&w->pat);
    assert_int_equal(arrest_tracker_config_default(&tc, ARREST_STRATEGY_BASELINE), ARREST_OK);
    tc.dt_s = ARREST_R(4.0);
    assert_int_equal(arrest_tracker_init(&w->trk, &tc, &w->pat), ARREST_OK);
    cc.grace_ms = 200; /* records still queued at the close */
    assert_int_equal(arrest_cycle_init(&w->cyc, &cc, NULL, &w->ant, &w->trk, c_send, w),
                     ARREST_OK);
    assert_int_equal(arrest_cycle_start(&w->cyc), ARREST_OK);
    w->next_beacon = w->tau;
}

static void world_run(tworld_t *w, double seconds)
{
    double end = w->tau + seconds * 1e6;
    double next_ms = w->tau;
    uint32_t last_period = 0;
    while (w->tau < end) {
        wire_deliver(w, &w->to_radio, &w->radio);
        wire_deliver(w, &w->to_ctrl, &w->ctrl);
        while (w->next_beacon <= w->tau) {
            r_hear(w);
            w->next_beacon += -log(1.0 - trng_uniform(&w->rng)) * 1e6 / w->sc->beacon_hz;
        }
        if (w->tau >= next_ms) {
            next_ms += 1000.0;
            (void)arrest_cycle_poll(&w->cyc);
            (void)arrest_link_poll(&w->ctrl.link);
            r_flush(w);
            (void)arrest_link_poll(&w->radio.link);
            if (w->sc->pause_ms > 0 && w->cyc.periods != last_period) {
                /* once per period, mid-scan of the next one: the radio is busy */
                last_period = w->cyc.periods;
                w->pause_from = w->tau + 4.5e6;
                w->pause_until = w->pause_from + 1000.0 * (double)w->sc->pause_ms;
            }
        }
        w->tau += 100.0;
    }
}

static void world_free(tworld_t *w)
{
    free(w->step_t);
    free(w->step_bin);
    free(w->heard_us);
    free(w->in_scan);
    free(w);
}

static void run_scenario(const scenario_t *sc, uint64_t seed, uint32_t *arrival_max)
{
    static arrest_platform_t plat;
    tworld_t *w = world_new(sc, seed);
    world_start(w, &plat);
    world_run(w, 60.0);
    print_message("timebin %-10s seed %2u: %u timed (err 0/1/2/>2 bins: %u/%u/%u/%u), %u by "
                  "arrival before the first estimate, %u refused (%u of them heard in a "
                  "revolution), queue drops %u, link drops "
                  "%u+%u, retries %u+%u; arrival binning max error %u bins; clock width %d ms\n",
                  sc->name, (unsigned)seed, (unsigned)w->timed, (unsigned)w->err_hist[0],
                  (unsigned)w->err_hist[1], (unsigned)w->err_hist[2], (unsigned)w->err_hist[3],
                  (unsigned)w->untimed_ok, (unsigned)w->refused, (unsigned)w->lost_in_scan,
                  (unsigned)w->q_drops,
                  (unsigned)w->ctrl.link.stats.tx_dropped,
                  (unsigned)w->radio.link.stats.tx_dropped,
                  (unsigned)w->ctrl.link.stats.tx_retries,
                  (unsigned)w->radio.link.stats.tx_retries, (unsigned)w->arrival_max,
                  (int)((w->cyc.clock.cur.hi_us - w->cyc.clock.cur.lo_us) / 1000));
    /* the whole chain ran: scans, decisions, records timed */
    assert_true(w->cyc.periods >= 9u);
    assert_true(w->timed > 1000u);
    assert_true(w->timed_max <= 1u);
    assert_int_equal(w->cyc.clock.stats.resets, 0);
    *arrival_max = w->arrival_max;
    world_free(w);
}

static const scenario_t SC_CLEAN = { 0.0, 0.0, 0.0, 0, 100.0, 150e-6, "clean" };
static const scenario_t SC_LOSSY = { 0.05, 0.03, 0.0, 0, 100.0, -150e-6, "lossy" };
static const scenario_t SC_DUP = { 0.0, 0.0, 0.10, 0, 100.0, 190e-6, "duplicates" };
static const scenario_t SC_QUEUE = { 0.02, 0.01, 0.02, 400, 100.0, 120e-6, "full-queue" };

/* Seeds 1-3 of a scenario; the largest arrival-binning error seen. */
static uint32_t run_seeds(const scenario_t *sc)
{
    uint32_t am = 0, worst = 0;
    uint64_t seed;
    for (seed = 1; seed <= 3; seed++) {
        run_scenario(sc, seed, &am);
        worst = am > worst ? am : worst;
    }
    return worst;
}

static void test_clean(void **state)
{
    (void)state;
    (void)run_seeds(&SC_CLEAN);
}

static void test_retransmissions(void **state)
{
    (void)state;
    /* the scenario really delays records: 50 ms retransmissions are 5 slots */
    assert_true(run_seeds(&SC_LOSSY) >= 4u);
}

static void test_duplicates(void **state)
{
    (void)state;
    (void)run_seeds(&SC_DUP);
}

static void test_full_queue(void **state)
{
    (void)state;
    /* a 400 ms pause: the queued records arrive up to ~40 slots late */
    assert_true(run_seeds(&SC_QUEUE) >= 20u);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_clean),
        cmocka_unit_test(test_retransmissions),
        cmocka_unit_test(test_duplicates),
        cmocka_unit_test(test_full_queue),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
