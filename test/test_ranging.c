/* TDoA ranging (Section IX-B): the REQ/RDY/GO exchange with timeouts and retries, the 18-degree
 * ranging sweep, distance = c (TDoA - latency), smallest valid TDoA -> angle, outlier retries.
 * A simulated world: controller MCU <-> radio MCU over a message queue (through the real
 * encoder/decoder), radio MCU <-> the LeaderBot's RangeMote over the air. */
#include "testutil.h"

#include "arrest/platform.h"
#include "arrest/proto.h"
#include "arrest/ranging.h"
#include "arrest/scan.h"

#define C_SOUND 343.2
#define LATENCY_US 1500.0

/* ---- message queue between the MCUs (encoded, 2 ms latency) */
#define QN 64
typedef struct {
    uint8_t b[QN][ARREST_PROTO_MAX];
    size_t len[QN];
    uint32_t t[QN];
    size_t head, tail;
} mq_t;

typedef struct world world_t2;

struct world {
    uint32_t now;
    /* controller */
    arrest_platform_t cplat;
    arrest_antenna_t ant;
    arrest_ranging_sweep_t rs;
    int dir;
    int32_t pos; /* antenna steps from home, CCW positive */
    uint32_t n_steps;
    uint32_t step_t[2 * N]; /* when each step was made */
    mq_t to_radio, to_ctrl;
    uint32_t fail_ctrl_sends; /* make the next n controller sends fail (link busy) */
    uint32_t drop_results;    /* lose the next n RANGE_RESULTs */
    /* radio MCU */
    arrest_platform_t rplat;
    arrest_ranging_exchange_t x;
    uint8_t channel;
    int8_t power;
    uint32_t reqs_on_wrong_channel;
    /* the LeaderBot's RangeMote and the world geometry */
    double bearing_deg, dist_m, refl_bearing_deg, refl_dist_m;
    uint32_t drop_reqs;       /* the RangeMote misses the next n REQs */
    uint32_t spurious_once;   /* 1: the next direct ping arrives implausibly early (an echo) */
    int rdy_due;              /* 1: RDY pending */
    uint32_t rdy_at;
    uint8_t rdy_session;
    int ping_due;
    uint32_t rf_at_ms;
    uint32_t rf_us, us_us;
    int us_valid;
    uint32_t pings;
};

static uint32_t w_clock(void *u)
{
    return ((world_t2 *)u)->now;
}

static void w_dir(void *u, int d)
{
    ((world_t2 *)u)->dir = d;
}

static void w_step(void *u)
{
    world_t2 *w = u;
    w->pos += w->dir;
    if (w->n_steps < 2u * N) {
        w->step_t[w->n_steps] = w->now;
    }
    w->n_steps++;
}

static void mq_push(mq_t *q, const arrest_msg_t *m, uint32_t t)
{
    arrest_err_t n;
    assert_true(q->tail - q->head < QN);
    n = arrest_proto_encode(m, q->b[q->tail % QN], ARREST_PROTO_MAX);
    assert_true(n > 0);
    q->len[q->tail % QN] = (size_t)n;
    q->t[q->tail % QN] = t;
    q->tail++;
}

static int mq_pop(mq_t *q, uint32_t now, arrest_msg_t *m)
{
    if (q->head == q->tail || q->t[q->head % QN] > now) {
        return 0;
    }
    assert_int_equal(arrest_proto_decode(q->b[q->head % QN], q->len[q->head % QN], m), ARREST_OK);
    q->head++;
    return 1;
}

static arrest_err_t ctrl_send(void *u, const arrest_msg_t *m)
{
    world_t2 *w = u;
    if (w->fail_ctrl_sends > 0) {
        w->fail_ctrl_sends--;
        return ARREST_ERR_STATE;
    }
    mq_push(&w->to_radio, m, w->now + 2);
    return ARREST_OK;
}

static arrest_err_t radio_msg_send(void *u, const arrest_msg_t *m)
{
    world_t2 *w = u;
    if (m->id == ARREST_MSG_RANGE_RESULT && w->drop_results > 0) {
        w->drop_results--;
        return ARREST_OK; /* lost on the serial line */
    }
    mq_push(&w->to_ctrl, m, w->now + 2);
    return ARREST_OK;
}

static arrest_err_t r_channel(void *u, uint8_t ch)
{
    ((world_t2 *)u)->channel = ch;
    return ARREST_OK;
}

static arrest_err_t r_power(void *u, int8_t p)
{
    ((world_t2 *)u)->power = p;
    return ARREST_OK;
}

/* Antenna orientation in R_F, degrees. */
static double orientation(const world_t2 *w)
{
    return wrap180((double)w->pos * STEP);
}

/* The RangeMote's side of the air. */
static arrest_err_t r_radio_send(void *u, const uint8_t *pkt, size_t len)
{
    world_t2 *w = u;
    assert_int_equal(len, ARREST_RANGE_PKT_LEN);
    if (w->channel != ARREST_CHANNEL_RANGING) {
        w->reqs_on_wrong_channel++;
        return ARREST_OK;
    }
    if (pkt[0] == ARREST_RANGE_PKT_REQ) {
        if (w->drop_reqs > 0) {
            w->drop_reqs--;
            return ARREST_OK;
        }
        w->rdy_due = 1;
        w->rdy_at = w->now + 3;
        w->rdy_session = pkt[1];
    } else if (pkt[0] == ARREST_RANGE_PKT_GO) {
        /* one RF packet 2 ms later and one ping: heard through the sonar's +-10 degree cone on
         * the direct path or on the reflection, detected later the further off axis */
        double off_d = angdiff(orientation(w), w->bearing_deg);
        double off_r = angdiff(orientation(w), w->refl_bearing_deg);
        double path = -1.0;
        double off = 0.0;
        w->ping_due = 1;
        w->rf_at_ms = w->now + 2;
        w->rf_us = (w->now + 2) * 1000u + 123u;
        if (off_d <= 10.0) {
            path = w->dist_m;
            off = off_d;
        } else if (off_r <= 10.0) {
            path = w->refl_dist_m;
            off = off_r;
        }
        w->us_valid = path > 0;
        if (w->us_valid) {
            double tdoa = path / C_SOUND * 1e6 + LATENCY_US + 10.0 * off;
            if (w->spurious_once && path == w->dist_m) {
                tdoa = 80.0; /* 2.7 cm: implausible */
                w->spurious_once = 0;
            }
            w->us_us = w->rf_us + (uint32_t)floor(tdoa + 0.5);
        }
        w->pings++;
    }
    return ARREST_OK;
}

static void world_init(world_t2 *w, double bearing, double dist)
{
    arrest_ranging_config_t cfg;
    memset(w, 0, sizeof(*w));
    w->bearing_deg = bearing;
    w->dist_m = dist;
    w->refl_bearing_deg = wrap180(bearing + 150.0);
    w->refl_dist_m = dist + 2.0;
    w->channel = ARREST_CHANNEL_TRACKING;
    w->cplat.user = w;
    w->cplat.clock_ms = w_clock;
    w->cplat.stepper_dir = w_dir;
    w->cplat.stepper_step = w_step;
    w->rplat.user = w;
    w->rplat.clock_ms = w_clock;
    w->rplat.radio_channel = r_channel;
    w->rplat.radio_power = r_power;
    w->rplat.radio_send = r_radio_send;
    assert_int_equal(arrest_antenna_init(&w->ant, &w->cplat, N / 2), ARREST_OK);
    assert_int_equal(arrest_ranging_config_default(&cfg), ARREST_OK);
    cfg.latency_us = (arrest_real_t)LATENCY_US;
    assert_int_equal(arrest_ranging_sweep_init(&w->rs, &cfg, &w->ant, ctrl_send, w), ARREST_OK);
    assert_int_equal(arrest_ranging_exchange_init(&w->x, NULL, &w->rplat, radio_msg_send, w),
                     ARREST_OK);
}

/* One ms of the world. Returns 1 when the sweep finished. */
static int world_tick(world_t2 *w)
{
    arrest_msg_t m;
    int done = 0;
    while (mq_pop(&w->to_radio, w->now, &m)) {
        assert_int_equal(arrest_ranging_exchange_handle(&w->x, &m), ARREST_OK);
    }
    if (w->rdy_due && w->now >= w->rdy_at) {
        uint8_t pkt[2] = { ARREST_RANGE_PKT_RDY, w->rdy_session };
        w->rdy_due = 0;
        assert_int_equal(arrest_ranging_exchange_radio(&w->x, pkt, 2), ARREST_OK);
    }
    if (w->ping_due && w->now >= w->rf_at_ms) {
        w->ping_due = 0;
        assert_int_equal(arrest_ranging_exchange_rf(&w->x, w->rf_us), ARREST_OK);
        if (w->us_valid) {
            assert_int_equal(arrest_ranging_exchange_ultrasound(&w->x, w->us_us), ARREST_OK);
        }
    }
    assert_true(arrest_ranging_exchange_poll(&w->x) >= 0);
    while (mq_pop(&w->to_ctrl, w->now, &m)) {
        assert_int_equal(m.id, ARREST_MSG_RANGE_RESULT);
        assert_int_equal(arrest_ranging_sweep_result(&w->rs, &m.u.range_result), ARREST_OK);
    }
    if (arrest_ranging_sweep_poll(&w->rs) == 1) {
        done = 1;
    }
    w->now++;
    return done;
}

static void run_sweep(world_t2 *w)
{
    uint32_t t0 = w->now;
    assert_int_equal(arrest_ranging_sweep_start(&w->rs), ARREST_OK);
    assert_int_equal(arrest_ranging_sweep_start(&w->rs), ARREST_ERR_STATE);
    while (!world_tick(w)) {
        assert_true(w->now - t0 < 60000);
    }
    assert_int_equal(w->rs.state, ARREST_RSWEEP_DONE);
    for (t0 = 0; t0 < 5; t0++) { /* the last RADIO_CFG reaches the radio MCU */
        assert_int_equal(world_tick(w), 0);
    }
}

/* What the library computes from the world's rounded TDoA, seen off_deg off the sonar's axis. */
static double expect_distance(double d, double off_deg)
{
    double tdoa = floor(d / C_SOUND * 1e6 + LATENCY_US + 10.0 * off_deg + 0.5);
    return (double)(arrest_real_t)C_SOUND * (tdoa - LATENCY_US) * 1e-6;
}

/* Two sweeps, counter-clockwise then clockwise: both find the bearing and the distance, the
 * antenna ends where it started, the radio ranged on channel 25 and is back on 26. */
static void test_sweep_finds_leader(void **state)
{
    world_t2 *w = calloc(1, sizeof(*w));
    int s;
    (void)state;
    world_init(w, 54.0, 3.0);
    for (s = 0; s < 2; s++) {
        const arrest_ranging_result_t *r = &w->rs.result;
        run_sweep(w);
        assert_int_equal(r->err, ARREST_OK);
        /* the antenna angle of the orientation facing the Leader: exactly 54 degrees at 200 bins,
         * the nearest whole step otherwise */
        assert_near(r->angle_deg, arrest_sweep_bin_angle(w->rs.bin[r->best]), 1e-4);
        assert_near(r->angle_deg, 54.0, (N % 20 == 0) ? 1e-3 : 9.0);
        assert_near(r->distance_m, expect_distance(3.0, angdiff(r->angle_deg, 54.0)), 1e-4);
        /* the direct path and the reflection (with steps off the 18-degree grid, a neighbour
         * may fall within the sonar's cone too) */
        if (N % 20 == 0) {
            assert_int_equal(r->n_valid, 2);
        } else {
            assert_true(r->n_valid >= 2 && r->n_valid <= 4);
        }
        assert_int_equal(r->retries, 0);
        assert_int_equal(w->pos, s == 0 ? N : 0);
        assert_int_equal(w->ant.bin, N / 2);
        assert_int_equal(w->channel, ARREST_CHANNEL_TRACKING);
        assert_int_equal(w->power, ARREST_RADIO_POWER_DBM);
        assert_int_equal(w->reqs_on_wrong_channel, 0);
        assert_int_equal(w->pings, 20u * (uint32_t)(s + 1));
        /* the orientations are 18 degrees (round(N / 20) steps) apart */
        assert_int_equal(w->rs.bin[1], (uint16_t)(N / 2 + (s == 0 ? 1 : -1) * ((N + 10) / 20)));
    }
    free(w);
}

/* 8 orientations: 25-step moves. Paced (200 -> 400 steps/s at 2000 steps/s^2): never two steps
 * in one millisecond, none closer than 1000/400 ms, each move's first step at least 1000/200 ms
 * after the previous; the same result as moving in bursts (which put 25 steps in one ms). */
static void move_run(world_t2 *w, uint16_t max_hz, uint32_t *burst, uint32_t *min_gap,
                     uint32_t *move_ms)
{
    arrest_ranging_config_t cfg;
    uint32_t i, run = 1, t_first = 0;
    world_init(w, 54.0, 3.0);
    assert_int_equal(arrest_ranging_config_default(&cfg), ARREST_OK);
    cfg.latency_us = (arrest_real_t)LATENCY_US;
    cfg.orientations = 8;
    cfg.move_max_hz = max_hz;
    assert_int_equal(arrest_ranging_sweep_init(&w->rs, &cfg, &w->ant, ctrl_send, w), ARREST_OK);
    run_sweep(w);
    assert_int_equal(w->n_steps, N);
    *burst = 1;
    *min_gap = UINT32_MAX;
    for (i = 1; i < w->n_steps; i++) {
        uint32_t gap = w->step_t[i] - w->step_t[i - 1];
        run = gap == 0 ? run + 1 : 1;
        *burst = run > *burst ? run : *burst;
        *min_gap = gap < *min_gap ? gap : *min_gap;
    }
    /* the first move: from its first step to its 25th */
    t_first = w->step_t[0];
    *move_ms = w->step_t[N / 8 - 1] - t_first;
}

static void test_paced_moves(void **state)
{
    world_t2 *w = calloc(1, sizeof(*w));
    uint32_t burst, gap, move_ms, i;
    arrest_real_t d_paced, a_paced;
    (void)state;
    move_run(w, 400, &burst, &gap, &move_ms);
    assert_int_equal(w->rs.result.err, ARREST_OK);
    d_paced = w->rs.result.distance_m;
    a_paced = w->rs.result.angle_deg;
    assert_int_equal(burst, 1);
    assert_true(gap >= 3u); /* ceil(1000 / 400) */
    for (i = 1; i < w->n_steps; i += N / 8) {
        if (i > 1) {
            assert_true(w->step_t[i - 1] - w->step_t[i - 2] >= 5u); /* a move's first step */
        }
    }
    print_message("ranging: 25-step move in %u ms, steps >= %u ms apart\n", (unsigned)move_ms,
                  (unsigned)gap);
    move_run(w, 0, &burst, &gap, &move_ms);
    assert_int_equal(burst, N / 8); /* a burst: 25 steps in one ms */
    assert_int_equal(move_ms, 0);
    assert_true(w->rs.result.distance_m == d_paced && w->rs.result.angle_deg == a_paced);
    free(w);
}

/* Lost REQs, a lost result, a busy link and an implausible echo: retried, still right. */
static void test_retries_and_outliers(void **state)
{
    world_t2 *w = calloc(1, sizeof(*w));
    const arrest_ranging_result_t *r;
    (void)state;
    world_init(w, -90.0, 1.5);
    w->drop_reqs = 2;       /* the exchange sends REQ again (no RDY within 20 ms) */
    w->drop_results = 1;    /* the controller times out and asks again */
    w->fail_ctrl_sends = 3; /* the link is busy: sends are tried again on the next poll */
    run_sweep(w);
    r = &w->rs.result;
    assert_int_equal(r->err, ARREST_OK);
    assert_near(r->angle_deg, -90.0, (N % 20 == 0) ? 1e-3 : 9.0);
    assert_near(r->distance_m, expect_distance(1.5, angdiff(r->angle_deg, -90.0)), 1e-4);
    assert_int_equal(w->x.req_retries, 2);
    assert_int_equal(r->retries, 1);
    assert_int_equal(r->outliers, 0);

    /* an echo 2.7 cm away at the Leader's orientation on the first try: refused, measured again */
    w->now += 1000;
    w->spurious_once = 1; /* on the direct path only */
    run_sweep(w);
    assert_int_equal(w->spurious_once, 0);
    assert_int_equal(r->err, ARREST_OK);
    assert_int_equal(r->outliers, 1);
    assert_int_equal(r->retries, 1);
    assert_near(r->angle_deg, -90.0, (N % 20 == 0) ? 1e-3 : 9.0);
    assert_near(r->distance_m, expect_distance(1.5, angdiff(r->angle_deg, -90.0)), 1e-4);
    free(w);
}

/* No LeaderBot at all: every exchange fails after its retries; the sweep reports EMPTY. */
static void test_no_leader(void **state)
{
    world_t2 *w = calloc(1, sizeof(*w));
    (void)state;
    world_init(w, 0.0, 2.0);
    w->drop_reqs = 1000000;
    run_sweep(w);
    assert_int_equal(w->rs.result.err, ARREST_ERR_EMPTY);
    assert_int_equal(w->rs.result.n_valid, 0);
    assert_int_equal(w->rs.result.retries, 20 * 2);
    /* each exchange: 1 + 3 REQs, 20 ms apart */
    assert_int_equal(w->x.req_retries, 20u * 3u * 3u);
    assert_int_equal(w->x.exchanges, 60);
    assert_int_equal(w->ant.bin, N / 2);
    assert_int_equal(w->channel, ARREST_CHANNEL_TRACKING);
    free(w);
}

/* The exchange alone: its timeouts, statuses and the busy answer. */
static void test_exchange_edges(void **state)
{
    world_t2 *w = calloc(1, sizeof(*w));
    arrest_msg_t req;
    arrest_msg_t m;
    uint32_t t;
    (void)state;
    world_init(w, 0.0, 2.0);
    w->channel = ARREST_CHANNEL_RANGING;
    memset(&req, 0, sizeof(req));
    req.id = ARREST_MSG_RANGE_REQ;
    req.u.range_req.req_id = 77;
    req.u.range_req.orientation = 4;
    req.u.range_req.timeout_ms = 40;

    /* no ping after GO: NO_PING with TDoA 0 after the REQ's 40 ms */
    assert_int_equal(arrest_ranging_exchange_handle(&w->x, &req), ARREST_OK);
    /* a second request while busy is answered BUSY at once */
    req.u.range_req.req_id = 78;
    assert_int_equal(arrest_ranging_exchange_handle(&w->x, &req), ARREST_OK);
    w->now += 2;
    assert_int_equal(mq_pop(&w->to_ctrl, w->now, &m), 1);
    assert_int_equal(m.u.range_result.req_id, 78);
    assert_int_equal(m.u.range_result.status, ARREST_RANGE_BUSY);
    w->now = 3;
    {
        uint8_t rdy[2] = { ARREST_RANGE_PKT_RDY, w->x.session };
        uint8_t old[2] = { ARREST_RANGE_PKT_RDY, (uint8_t)(w->x.session - 1u) };
        assert_int_equal(arrest_ranging_exchange_radio(&w->x, old, 2), ARREST_OK);
        assert_int_equal(w->x.state, ARREST_XCHG_WAIT_RDY); /* a late RDY of an old session */
        assert_int_equal(arrest_ranging_exchange_radio(&w->x, rdy, 2), ARREST_OK);
        assert_int_equal(w->x.state, ARREST_XCHG_WAIT_PING);
    }
    for (t = 3; t < 43; t++) {
        w->now = t;
        assert_int_equal(arrest_ranging_exchange_poll(&w->x), ARREST_OK);
    }
    w->now = 43;
    assert_int_equal(arrest_ranging_exchange_poll(&w->x), 1);
    w->now += 2;
    assert_int_equal(mq_pop(&w->to_ctrl, w->now, &m), 1);
    assert_int_equal(m.u.range_result.req_id, 77);
    assert_int_equal(m.u.range_result.orientation, 4);
    assert_int_equal(m.u.range_result.status, ARREST_RANGE_NO_PING);
    assert_int_equal(m.u.range_result.tdoa_us, 0);

    /* ultrasound before RF: BAD */
    req.u.range_req.req_id = 79;
    assert_int_equal(arrest_ranging_exchange_handle(&w->x, &req), ARREST_OK);
    {
        uint8_t rdy[2] = { ARREST_RANGE_PKT_RDY, w->x.session };
        assert_int_equal(arrest_ranging_exchange_radio(&w->x, rdy, 2), ARREST_OK);
    }
    assert_int_equal(arrest_ranging_exchange_ultrasound(&w->x, 1000), ARREST_OK);
    assert_int_equal(arrest_ranging_exchange_rf(&w->x, 2000), ARREST_OK);
    assert_int_equal(arrest_ranging_exchange_poll(&w->x), 1);
    w->now += 2;
    assert_int_equal(mq_pop(&w->to_ctrl, w->now, &m), 1);
    assert_int_equal(m.u.range_result.status, ARREST_RANGE_BAD);

    /* a good one, across a wrap of the microsecond timer */
    req.u.range_req.req_id = 80;
    assert_int_equal(arrest_ranging_exchange_handle(&w->x, &req), ARREST_OK);
    {
        uint8_t rdy[2] = { ARREST_RANGE_PKT_RDY, w->x.session };
        assert_int_equal(arrest_ranging_exchange_radio(&w->x, rdy, 2), ARREST_OK);
    }
    assert_int_equal(arrest_ranging_exchange_rf(&w->x, 0xFFFFF000u), ARREST_OK);
    assert_int_equal(arrest_ranging_exchange_ultrasound(&w->x, 0x00001000u), ARREST_OK);
    assert_int_equal(arrest_ranging_exchange_poll(&w->x), 1);
    w->now += 2;
    assert_int_equal(mq_pop(&w->to_ctrl, w->now, &m), 1);
    assert_int_equal(m.u.range_result.status, ARREST_RANGE_OK);
    assert_int_equal(m.u.range_result.tdoa_us, 0x2000);

    /* radio configuration through the platform */
    memset(&m, 0, sizeof(m));
    m.id = ARREST_MSG_RADIO_CFG;
    m.u.radio_cfg.channel = 11;
    m.u.radio_cfg.power_dbm = -3;
    assert_int_equal(arrest_ranging_exchange_handle(&w->x, &m), ARREST_OK);
    assert_int_equal(w->channel, 11);
    assert_int_equal(w->power, -3);
    m.u.radio_cfg.channel = 30;
    assert_int_equal(arrest_ranging_exchange_handle(&w->x, &m), ARREST_ERR_RANGE);
    free(w);
}

static void test_distance_and_calibration(void **state)
{
    arrest_ranging_config_t cfg;
    arrest_real_t d;
    arrest_real_t lat;
    const arrest_real_t dk[4] = { ARREST_R(0.5), ARREST_R(1.0), ARREST_R(2.0), ARREST_R(4.0) };
    uint32_t tk[4];
    int i;
    (void)state;
    arrest_ranging_config_default(&cfg);
    assert_int_equal(cfg.orientations, 20);
    assert_near(cfg.c_sound_mps, 343.2, 1e-4);
    /* d = c * TDoA: 10 ms is 3.432 m */
    assert_int_equal(arrest_ranging_distance(&cfg, 10000, &d), ARREST_OK);
    assert_near(d, 3.432, 1e-5);
    cfg.latency_us = ARREST_R(1000.0);
    assert_int_equal(arrest_ranging_distance(&cfg, 10000, &d), ARREST_OK);
    assert_near(d, 3.0888, 1e-5);
    /* outside the plausible window: ARREST_ERR_RANGE, value still given */
    assert_int_equal(arrest_ranging_distance(&cfg, 1000, &d), ARREST_ERR_RANGE);
    assert_near(d, 0.0, 1e-9);
    assert_int_equal(arrest_ranging_distance(&cfg, 40000, &d), ARREST_ERR_RANGE);
    assert_near(d, 13.3848, 1e-4);
    cfg.c_sound_mps = 0;
    assert_int_equal(arrest_ranging_distance(&cfg, 1000, &d), ARREST_ERR_PARAM);
    /* calibration recovers the latency from known distances */
    for (i = 0; i < 4; i++) {
        tk[i] = (uint32_t)floor((double)dk[i] / 343.2 * 1e6 + 1234.0 + 0.5);
    }
    assert_int_equal(arrest_ranging_calibrate(dk, tk, 4, ARREST_R(343.2), &lat), 4);
    assert_near(lat, 1234.0, 0.6);
    assert_int_equal(arrest_ranging_calibrate(dk, tk, 0, ARREST_R(343.2), &lat), ARREST_ERR_PARAM);
    assert_int_equal(arrest_ranging_calibrate(NULL, tk, 4, ARREST_R(343.2), &lat), ARREST_ERR_NULL);
}

static void test_bad_config(void **state)
{
    world_t2 *w = calloc(1, sizeof(*w));
    arrest_ranging_config_t cfg;
    arrest_ranging_sweep_t rs;
    (void)state;
    world_init(w, 0.0, 1.0);
    arrest_ranging_config_default(&cfg);
    cfg.orientations = 0;
    assert_int_equal(arrest_ranging_sweep_init(&rs, &cfg, &w->ant, ctrl_send, w), ARREST_ERR_PARAM);
    arrest_ranging_config_default(&cfg);
    cfg.orientations = ARREST_RANGING_MAX_ORIENT + 1;
    assert_int_equal(arrest_ranging_sweep_init(&rs, &cfg, &w->ant, ctrl_send, w), ARREST_ERR_PARAM);
    arrest_ranging_config_default(&cfg);
    cfg.d_max_m = cfg.d_min_m;
    assert_int_equal(arrest_ranging_sweep_init(&rs, &cfg, &w->ant, ctrl_send, w), ARREST_ERR_PARAM);
    arrest_ranging_config_default(&cfg);
    cfg.latency_us = (arrest_real_t)NAN;
    assert_int_equal(arrest_ranging_sweep_init(&rs, &cfg, &w->ant, ctrl_send, w),
                     ARREST_ERR_NONFINITE);
    assert_int_equal(arrest_ranging_sweep_init(&rs, NULL, &w->ant, NULL, w), ARREST_ERR_NULL);
    assert_int_equal(arrest_ranging_sweep_init(&rs, NULL, &w->ant, ctrl_send, w), ARREST_OK);
    w->rplat.radio_send = NULL;
    assert_int_equal(arrest_ranging_exchange_init(&w->x, NULL, &w->rplat, radio_msg_send, w),
                     ARREST_ERR_NULL);
    assert_int_equal(arrest_ranging_sweep_poll(NULL), ARREST_ERR_NULL);
    free(w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sweep_finds_leader),
        cmocka_unit_test(test_retries_and_outliers),
        cmocka_unit_test(test_no_leader),
        cmocka_unit_test(test_exchange_edges),
        cmocka_unit_test(test_distance_and_calibration),
        cmocka_unit_test(test_bad_config),
        cmocka_unit_test(test_paced_moves),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
