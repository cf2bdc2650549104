/* The decision cycle's fail-safe: the radio MCU's silence stops the motors within the link
 * timeout (300 ms after its last message), not before it answered a first heartbeat; a late poll
 * (an overrun loop) stops a running pulse; duty ramps go up at the configured slew and through
 * zero at once on a reversal; the heartbeat keeps its period and a refused control message is
 * sent again. The rig: a robot whose radio MCU answers every TIME_REQ 3 ms later and reports a
 * beacon every 10 ms, both until `cut_at`. */
#include "testutil.h"

#include "arrest/move.h"
#include "arrest/platform.h"
#include "arrest/scan.h"

#define MAXEV 4096

typedef struct {
    uint32_t t;
    int16_t l, r;
} ev_t;

typedef struct {
    uint32_t now;
    uint32_t cut_at;    /* the link dies here (no message from the radio from then on) */
    uint32_t busy_until; /* the link refuses sends until then */
    arrest_msg_time_resp_t resp;
    uint32_t resp_at;
    int resp_due;
    uint32_t probes, probe_t[1024];
    uint32_t steps, step_t[4096];
    uint32_t starts;
    ev_t ev[MAXEV];
    uint32_t nev;
    arrest_pattern_t pat;
} bot_t;

typedef struct {
    bot_t b;
    arrest_platform_t plat;
    arrest_antenna_t ant;
    arrest_tracker_t trk;
    arrest_cycle_t cyc;
} rig_t;

static uint32_t b_clock(void *u)
{
    return ((bot_t *)u)->now;
}

static void b_dir(void *u, int d)
{
    (void)u;
    (void)d;
}

static void b_step(void *u)
{
    bot_t *b = u;
    if (b->steps < 4096u) {
        b->step_t[b->steps] = b->now;
    }
    b->steps++;
}

static void b_motors(void *u, int16_t l, int16_t r)
{
    bot_t *b = u;
    assert_true(b->nev < MAXEV);
    b->ev[b->nev].t = b->now;
    b->ev[b->nev].l = l;
    b->ev[b->nev].r = r;
    b->nev++;
}

static arrest_err_t b_send(void *u, const arrest_msg_t *m)
{
    bot_t *b = u;
    if (b->now < b->busy_until) {
        return ARREST_ERR_STATE;
    }
    if (m->id == ARREST_MSG_SWEEP_START) {
        b->starts++;
    }
    if (m->id == ARREST_MSG_TIME_REQ) {
        if (b->probes < 1024u) {
            b->probe_t[b->probes] = b->now;
        }
        b->probes++;
        b->resp.seq = m->u.time_req.seq;
        b->resp.t_ctrl_ms = m->u.time_req.t_ctrl_ms;
        b->resp.t_radio_ms = b->now + 1u + 77000u; /* radio clock: controller + 77 s */
        b->resp_at = b->now + 3u;
        b->resp_due = 1;
    }
    return ARREST_OK;
}

static void rig_init(rig_t *g, const arrest_cycle_config_t *cc)
{
    arrest_tracker_config_t tc;
    memset(g, 0, sizeof(*g));
    g->b.now = 5000;
    g->b.cut_at = UINT32_MAX;
    arrest_pattern_model(&g->b.pat);
    g->plat.user = &g->b;
    g->plat.clock_ms = b_clock;
    g->plat.stepper_dir = b_dir;
    g->plat.stepper_step = b_step;
    g->plat.motors_pwm = b_motors;
    assert_int_equal(arrest_antenna_init(&g->ant, &g->plat, N / 2), ARREST_OK);
    assert_int_equal(arrest_tracker_config_default(&tc, ARREST_STRATEGY_BASELINE), ARREST_OK);
    tc.dt_s = ARREST_R(4.0);
    tc.v_f_max_mps = ARREST_R(0.10);
    assert_int_equal(arrest_tracker_init(&g->trk, &tc, &g->b.pat), ARREST_OK);
    assert_int_equal(arrest_cycle_init(&g->cyc, cc, NULL, &g->ant, &g->trk, b_send, &g->b),
                     ARREST_OK);
    assert_int_equal(arrest_cycle_start(&g->cyc), ARREST_OK);
}

/* One ms: poll, then what the radio says. The Leader sits at +60 degrees. */
static void rig_tick(rig_t *g, int answer)
{
    bot_t *b = &g->b;
    (void)arrest_cycle_poll(&g->cyc);
    if (b->now < b->cut_at) {
        arrest_msg_t m;
        if (answer && b->resp_due && b->now >= b->resp_at) {
            memset(&m, 0, sizeof(m));
            m.id = ARREST_MSG_TIME_RESP;
            m.u.time_resp = b->resp;
            b->resp_due = 0;
            assert_int_equal(arrest_cycle_message(&g->cyc, &m), ARREST_OK);
        }
        if (b->now % 10u == 7u) {
            double phi = (double)arrest_sweep_bin_angle(g->ant.bin);
            memset(&m, 0, sizeof(m));
            m.id = ARREST_MSG_RSSI;
            m.u.rssi.rssi_dbm = (int16_t)floor(synth_rssi(&b->pat, -55.0, 60.0, phi) + 0.5);
            m.u.rssi.timestamp_ms = b->now + 77000u;
            (void)arrest_cycle_message(&g->cyc, &m);
        }
    }
    b->now++;
}

/* The last motor event at or before t: the duties then. */
static const ev_t *duty_at(const bot_t *b, uint32_t t)
{
    const ev_t *e = NULL;
    uint32_t i;
    for (i = 0; i < b->nev && b->ev[i].t <= t; i++) {
        e = &b->ev[i];
    }
    return e;
}

/* The link dies in the middle of the rotation pulse: duty 0 at most 300 ms after the radio's
 * last message; no motor pulse starts while it stays silent. */
static void test_link_cut_stops_motors(void **state)
{
    rig_t *g = calloc(1, sizeof(*g));
    uint32_t t_rot;
    const ev_t *e;
    uint32_t i;
    (void)state;
    assert_non_null(g);
    rig_init(g, NULL);
    /* run to the first rotation pulse of the second period (the first decision turns towards
     * the Leader at 60 degrees: a long pulse) */
    while (!(g->cyc.periods == 2 && g->cyc.phase == ARREST_CYCLE_ROTATE && g->cyc.motors_on)) {
        rig_tick(g, 1);
        assert_true(g->b.now < 30000u);
    }
    assert_true(g->cyc.clock.valid);
    assert_true(g->cyc.plan.rot_on_ms >= 400u);
    t_rot = g->b.now;
    g->b.cut_at = t_rot + 50u;
    for (i = 0; i < 8000u; i++) {
        rig_tick(g, 1);
    }
    /* the radio's last message came before cut_at: stopped by cut_at + 300 at the latest */
    e = duty_at(&g->b, g->b.cut_at + 300u);
    assert_non_null(e);
    assert_int_equal(e->l, 0);
    assert_int_equal(e->r, 0);
    assert_true(e->t > g->b.cut_at && e->t <= g->b.cut_at + 300u);
    assert_int_equal(g->cyc.link_stops, 1);
    assert_int_equal(g->cyc.link_lost, 1);
    /* nothing moved after the stop */
    for (i = 0; i < g->b.nev; i++) {
        if (g->b.ev[i].t > e->t) {
            assert_int_equal(g->b.ev[i].l, 0);
            assert_int_equal(g->b.ev[i].r, 0);
        }
    }
    print_message("failsafe: link cut at %u ms, motors 0 at %u ms (%u ms later)\n",
                  (unsigned)g->b.cut_at, (unsigned)e->t, (unsigned)(e->t - g->b.cut_at));
    free(g);
}

/* A radio that never answers a probe does not arm the supervision (today's behaviour). */
static void test_unarmed_without_answer(void **state)
{
    rig_t *g = calloc(1, sizeof(*g));
    (void)state;
    assert_non_null(g);
    rig_init(g, NULL);
    while (g->cyc.periods < 3) {
        rig_tick(g, 0);
    }
    assert_int_equal(g->cyc.clock.valid, 0);
    assert_int_equal(g->cyc.link_stops, 0);
    assert_true(g->cyc.untimed > 0u);
    assert_int_equal(g->cyc.scan.timed, 0);
    free(g);
}

/* A poll 200 ms late in the middle of a pulse stops it on that poll. */
static void test_overrun_stops_pulse(void **state)
{
    rig_t *g = calloc(1, sizeof(*g));
    const ev_t *e;
    uint32_t t_late;
    (void)state;
    assert_non_null(g);
    rig_init(g, NULL);
    while (!(g->cyc.periods == 2 && g->cyc.phase == ARREST_CYCLE_ROTATE && g->cyc.motors_on)) {
        rig_tick(g, 1);
    }
    rig_tick(g, 1);
    g->b.now += 200u; /* the loop hung for 200 ms */
    t_late = g->b.now;
    rig_tick(g, 1);
    e = duty_at(&g->b, t_late);
    assert_non_null(e);
    assert_int_equal(e->t, t_late);
    assert_int_equal(e->l, 0);
    assert_int_equal(g->cyc.overruns, 1);
    assert_int_equal(g->cyc.motors_on, 0);
    free(g);
}

/* 10 permille/ms: a full-duty pulse reaches 1000 after 100 ms, 10 per poll; a reversal of one
 * side goes to 0 first. */
static void test_ramp(void **state)
{
    rig_t *g = calloc(1, sizeof(*g));
    arrest_cycle_config_t cc = ARREST_CYCLE_CONFIG_INIT;
    uint32_t i, first = 0;
    int seen_pulse = 0;
    (void)state;
    assert_non_null(g);
    cc.ramp_permille_per_ms = 10;
    rig_init(g, &cc);
    while (g->cyc.periods < 3) {
        rig_tick(g, 1);
    }
    for (i = 1; i < g->b.nev; i++) {
        const ev_t *p = &g->b.ev[i - 1];
        const ev_t *e = &g->b.ev[i];
        int dl = abs(e->l) - abs(p->l);
        int dt = (int)(e->t - p->t);
        /* never up by more than 10 per ms; never from one sign to the other without 0 */
        assert_true(dl <= 10 * (dt > 1 ? dt : 1));
        assert_false((p->l > 0 && e->l < 0) || (p->l < 0 && e->l > 0));
        assert_false((p->r > 0 && e->r < 0) || (p->r < 0 && e->r > 0));
        if (!seen_pulse && p->l == 0 && e->l != 0) {
            first = i;
            seen_pulse = 1;
        }
    }
    assert_true(seen_pulse);
    assert_int_equal(abs(g->b.ev[first].l), 10);
    free(g);
}

/* Probes every 100 ms while the link takes them; a SWEEP_START refused by a busy link is sent on
 * the next poll. */
static void test_heartbeat_and_resend(void **state)
{
    rig_t *g = calloc(1, sizeof(*g));
    uint32_t i;
    (void)state;
    assert_non_null(g);
    rig_init(g, NULL);
    for (i = 0; i < 1000u; i++) {
        rig_tick(g, 1);
    }
    assert_int_equal(g->b.probes, 10);
    for (i = 1; i < g->b.probes; i++) {
        assert_int_equal(g->b.probe_t[i] - g->b.probe_t[i - 1], 100);
    }
    assert_int_equal(g->b.starts, 1); /* the first period's */
    /* the next period's SWEEP_START meets a busy link for 5 ms */
    while (!(g->cyc.phase == ARREST_CYCLE_TRANSLATE)) {
        rig_tick(g, 1);
    }
    g->b.busy_until = g->cyc.t_period_ms + 6000u + 5u;
    while (g->cyc.phase != ARREST_CYCLE_SCAN) {
        rig_tick(g, 1);
    }
    assert_int_equal(g->cyc.have_pending, 1);
    while (g->b.now < g->b.busy_until + 1u) {
        rig_tick(g, 1);
    }
    assert_int_equal(g->cyc.have_pending, 0);
    assert_int_equal(g->b.starts, 2);
    free(g);
}

/* The scan 200 ms late (the loop hung mid-revolution), 400 steps/s at most: no burst, the bins
 * passed while catching up are missing, the revolution still completes. Without the limit the
 * 20 steps due go out in one poll (today's behaviour, shown first). */
static void late_scan(rig_t *g, uint32_t max_hz, uint32_t *min_gap, uint32_t *burst)
{
    arrest_cycle_config_t cc = ARREST_CYCLE_CONFIG_INIT;
    uint32_t i, first;
    cc.max_step_hz = max_hz;
    rig_init(g, &cc);
    while (g->cyc.scan.slot < 50u) {
        rig_tick(g, 1);
    }
    first = g->b.steps;
    g->b.now += 200u;
    while (g->cyc.phase == ARREST_CYCLE_SCAN && g->cyc.scan.state == ARREST_SCAN_RUNNING) {
        rig_tick(g, 1);
    }
    *min_gap = UINT32_MAX;
    *burst = 1;
    for (i = first + 1u; i < g->b.steps; i++) {
        uint32_t gap = g->b.step_t[i] - g->b.step_t[i - 1u];
        uint32_t run = 1;
        while (i + run < g->b.steps && g->b.step_t[i + run] == g->b.step_t[i - 1u + run] &&
               g->b.step_t[i - 1u + run] == g->b.step_t[i - 1u]) {
            run++;
        }
        *min_gap = gap < *min_gap ? gap : *min_gap;
        *burst = run > *burst ? run : *burst;
    }
    assert_int_equal(g->cyc.scan.slot, N);
}

/* The bins marked missing: every one empty in the sweep; returns how many. */
static uint32_t missing_bins_empty(const rig_t *g)
{
    uint32_t k, empty = 0;
    for (k = 0; k < N; k++) {
        if ((g->cyc.scan.skip[k / 8u] >> (k % 8u)) & 1u) {
            assert_int_equal(g->cyc.sweep.count[k], 0);
            empty++;
        }
    }
    assert_int_equal(empty, g->cyc.scan.skipped);
    return empty;
}

static void test_late_stepper(void **state)
{
    rig_t *g = calloc(1, sizeof(*g));
    uint32_t gap, burst, empty;
    (void)state;
    assert_non_null(g);
    late_scan(g, 0, &gap, &burst);
    assert_int_equal(gap, 0); /* the burst: 20 steps in one poll */
    assert_int_equal(g->cyc.scan.skipped, 0);
    late_scan(g, 400, &gap, &burst);
    assert_true(gap >= 3u); /* 400 steps/s, 1 ms polls: one step per 3 ms at most */
    assert_int_equal(burst, 1);
    assert_true(g->cyc.scan.skipped >= 20u);
    empty = missing_bins_empty(g);
    print_message("failsafe: 200 ms late, 400 steps/s: no burst (steps >= %u ms apart), %u bins "
                  "marked missing\n", (unsigned)gap, (unsigned)empty);
    free(g);
}

/* The ramp a revolution's steps must keep (checked from the step times alone, independently of
 * the scan's code): a step more than 1000 / v0 ms after the previous one starts a run from
 * rest, any other continues the run; the j-th step of a run (j >= 1) comes no sooner than 1000 / min(max, sqrt(v0^2 + 2 a j))
 * ms after the previous one (acceleration), and no sooner than 1000 / sqrt(v0^2 + 2 a r) with r
 * the steps left in the revolution after it (the stop at its end). Returns the violations. */
static uint32_t ramp_violations(const uint32_t *t, uint32_t n, uint32_t v0, uint32_t a,
                                uint32_t max_hz)
{
    uint32_t i, j = 0, bad = 0;
    for (i = 1; i < n; i++) {
        double dt = (double)(t[i] - t[i - 1u]);
        double v_acc, v_dec;
        if (dt * (double)v0 > 1000.0) {
            j = 0; /* from rest: any rate up to v0 */
            continue;
        }
        j++;
        v_acc = sqrt((double)v0 * v0 + 2.0 * a * j);
        v_dec = sqrt((double)v0 * v0 + 2.0 * a * (double)(n - 1u - i));
        if (dt * (v_acc < (double)max_hz ? v_acc : (double)max_hz) < 1000.0 ||
            dt * v_dec < 1000.0) {
            bad++;
        }
    }
    return bad;
}

/* One revolution of scan_ms from the cycle's start, stalled for stall_ms at slot 50 (0: none);
 * the step times of the revolution into g->b.step_t; returns its length, ms. */
static uint32_t ramp_scan(rig_t *g, uint32_t scan_ms, uint32_t stall_ms, int ramp)
{
    arrest_cycle_config_t cc = ARREST_CYCLE_CONFIG_INIT;
    uint32_t t0;
    cc.scan_ms = scan_ms;
    cc.max_step_hz = 400u;
    if (ramp) {
        cc.ramp_start_hz = 200u;
        cc.ramp_accel = 2000u;
    }
    rig_init(g, &cc);
    t0 = g->b.now;
    while (stall_ms > 0u && g->cyc.scan.slot < 50u) {
        rig_tick(g, 1);
    }
    g->b.now += stall_ms;
    while (g->cyc.phase == ARREST_CYCLE_SCAN && g->cyc.scan.state == ARREST_SCAN_RUNNING) {
        rig_tick(g, 1);
    }
    assert_int_equal(g->cyc.scan.slot, N);
    assert_int_equal(g->b.steps, N);
    return g->b.step_t[N - 1u] - t0;
}

static void test_scan_ramp(void **state)
{
    rig_t *g = calloc(1, sizeof(*g));
    uint32_t len, len0, empty, bad0, bad_fast0;
    (void)state;
    assert_non_null(g);
    /* 200 ms late in a 2 s revolution: without the ramp the catch-up starts at 333 steps/s from
     * rest; with it, the steps keep the ramp, and the bins passed late are still missing */
    (void)ramp_scan(g, 2000u, 200u, 0);
    bad0 = ramp_violations(g->b.step_t, N, 200u, 2000u, 400u);
    assert_true(bad0 > 0u);
    len = ramp_scan(g, 2000u, 200u, 1);
    assert_int_equal(ramp_violations(g->b.step_t, N, 200u, 2000u, 400u), 0);
    assert_true(g->cyc.scan.skipped >= 10u); /* the dwells under 5 ms (half a slot) */
    empty = missing_bins_empty(g);
    print_message("failsafe: scan ramp (v0 200, a 2000, max 400 steps/s), 2 s revolution 200 ms "
                  "late: %u ramp violations without it, 0 with it (%u bins missing, last step "
                  "at %u ms)\n", (unsigned)bad0, (unsigned)empty, (unsigned)len);
    /* a 600 ms revolution (333 steps/s, above the start-stop rate): starts and stops on the
     * ramp, a little late */
    len0 = ramp_scan(g, 600u, 0u, 0);
    bad_fast0 = ramp_violations(g->b.step_t, N, 200u, 2000u, 400u);
    assert_true(bad_fast0 > 0u);
    len = ramp_scan(g, 600u, 0u, 1);
    assert_int_equal(ramp_violations(g->b.step_t, N, 200u, 2000u, 400u), 0);
    assert_int_equal(g->cyc.scan.skipped, 0);
    print_message("failsafe: 600 ms revolution: %u ramp violations without the ramp (last step "
                  "at %u ms), 0 with it (last step at %u ms)\n", (unsigned)bad_fast0,
                  (unsigned)len0, (unsigned)len);
    free(g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_link_cut_stops_motors),
        cmocka_unit_test(test_unarmed_without_answer),
        cmocka_unit_test(test_overrun_stops_pulse),
        cmocka_unit_test(test_ramp),
        cmocka_unit_test(test_heartbeat_and_resend),
        cmocka_unit_test(test_late_stepper),
        cmocka_unit_test(test_scan_ramp),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
