/* PRICE: the movement translator (command -> motor on-times) and the 6 s decision cycle of
 * Section VIII-A (2 s scan, 2 s rotation, 2 s translation, delta t = 4 s), obstacle stop. */
#include "testutil.h"

#include "arrest/move.h"
#include "arrest/platform.h"
#include "arrest/scan.h"

static arrest_cycle_config_t cyc_default(void)
{
    arrest_cycle_config_t c = ARREST_CYCLE_CONFIG_INIT;
    return c;
}

static void test_plan_rotation(void **state)
{
    arrest_move_calib_t cal;
    arrest_cycle_config_t cyc = cyc_default();
    arrest_move_plan_t p;
    (void)state;
    assert_int_equal(arrest_move_calib_default(&cal), ARREST_OK);
    /* Section VI-A: a 2 s pulse turns the chassis by about 180 degrees */
    assert_int_equal(arrest_move_plan(&cal, &cyc, ARREST_R(90.0), 0, ARREST_R(4.0), &p), ARREST_OK);
    assert_int_equal(p.rot_on_ms, 1000);
    assert_int_equal(p.rot_dir, ARREST_DIR_CCW);
    assert_int_equal(p.rot_duty, 1000);
    assert_near(p.turn_deg, 90.0, 1e-4);
    assert_int_equal(p.fwd_on_ms, 0);
    assert_int_equal(p.flags, 0);
    assert_int_equal(arrest_move_plan(&cal, &cyc, ARREST_R(-180.0), 0, ARREST_R(4.0), &p),
                     ARREST_OK);
    assert_int_equal(p.rot_on_ms, 2000);
    assert_int_equal(p.rot_dir, ARREST_DIR_CW);
    assert_near(p.turn_deg, -180.0, 1e-4);
    assert_int_equal(p.flags, 0);
    /* whole milliseconds: 12.345 degrees = 137.17 ms -> 137 ms = 12.33 degrees */
    assert_int_equal(arrest_move_plan(&cal, &cyc, ARREST_R(12.345), 0, ARREST_R(4.0), &p),
                     ARREST_OK);
    assert_int_equal(p.rot_on_ms, 137);
    assert_near(p.turn_deg, 12.33, 1e-4);
    assert_int_equal(arrest_move_plan(&cal, &cyc, ARREST_R(0.0), 0, ARREST_R(4.0), &p), ARREST_OK);
    assert_int_equal(p.rot_on_ms, 0);
    assert_int_equal(p.rot_dir, 0);
    /* a slower chassis: 180 degrees does not fit a 2 s window */
    cal.rot_deg_per_s = ARREST_R(80.0);
    assert_int_equal(arrest_move_plan(&cal, &cyc, ARREST_R(180.0), 0, ARREST_R(4.0), &p),
                     ARREST_OK);
    assert_int_equal(p.rot_on_ms, 2000);
    assert_int_equal(p.flags, ARREST_MOVE_TURN_LIMITED);
    assert_near(p.turn_deg, 160.0, 1e-4);
}

static void test_plan_translation(void **state)
{
    arrest_move_calib_t cal;
    arrest_cycle_config_t cyc = cyc_default();
    arrest_move_plan_t p;
    (void)state;
    arrest_move_calib_default(&cal);
    /* 0.1 m/s for dt = 4 s: 0.4 m in the 2 s window, 0.2 m/s, duty 667 of a 0.30 m/s top speed */
    assert_int_equal(arrest_move_plan(&cal, &cyc, 0, ARREST_R(0.1), ARREST_R(4.0), &p), ARREST_OK);
    assert_int_equal(p.fwd_on_ms, 2000);
    assert_int_equal(p.fwd_duty, 667);
    assert_near(p.dist_m, 0.4002, 1e-5);
    assert_int_equal(p.flags, 0);
    /* faster than the chassis: top speed, distance cut */
    assert_int_equal(arrest_move_plan(&cal, &cyc, 0, ARREST_R(0.2), ARREST_R(4.0), &p), ARREST_OK);
    assert_int_equal(p.fwd_duty, 1000);
    assert_near(p.dist_m, 0.6, 1e-5);
    assert_int_equal(p.flags, ARREST_MOVE_SPEED_LIMITED);
    /* exactly the top speed is not a cut */
    assert_int_equal(arrest_move_plan(&cal, &cyc, 0, ARREST_R(0.15), ARREST_R(4.0), &p), ARREST_OK);
    assert_int_equal(p.flags, 0);
    assert_int_equal(p.fwd_duty, 1000);
    /* stop */
    assert_int_equal(arrest_move_plan(&cal, &cyc, 0, ARREST_R(0.0), ARREST_R(4.0), &p), ARREST_OK);
    assert_int_equal(p.fwd_on_ms, 0);
    assert_int_equal(p.fwd_duty, 0);
    /* backwards: the forward plan of the same speed with the duty and the distance negated */
    {
        arrest_move_plan_t fw;
        assert_int_equal(arrest_move_plan(&cal, &cyc, 0, ARREST_R(0.1), ARREST_R(4.0), &fw),
                         ARREST_OK);
        assert_int_equal(arrest_move_plan(&cal, &cyc, 0, ARREST_R(-0.1), ARREST_R(4.0), &p),
                         ARREST_OK);
        assert_true(fw.fwd_duty > 0);
        assert_int_equal(p.fwd_duty, -fw.fwd_duty);
        assert_int_equal(p.fwd_on_ms, fw.fwd_on_ms);
        assert_near(p.dist_m, -fw.dist_m, 0);
        assert_near(arrest_move_speed(&cal, p.fwd_duty), -arrest_move_speed(&cal, fw.fwd_duty), 0);
        assert_near(arrest_move_speed(&cal, INT16_MIN), -arrest_move_speed(&cal, 1000), 0);
    }
    /* a dead zone: below 30 % duty the wheels do not turn, 5 cm/s there */
    cal.n_points = 3;
    cal.fwd_duty[0] = 300;
    cal.fwd_speed_mps[0] = ARREST_R(0.05);
    cal.fwd_duty[1] = 600;
    cal.fwd_speed_mps[1] = ARREST_R(0.20);
    cal.fwd_duty[2] = 1000;
    cal.fwd_speed_mps[2] = ARREST_R(0.30);
    assert_near(arrest_move_speed(&cal, 200), 0.0, 0);
    assert_near(arrest_move_speed(&cal, 450), 0.125, 1e-6);
    assert_near(arrest_move_speed(&cal, 800), 0.25, 1e-6);
    assert_near(arrest_move_speed(&cal, 1000), 0.30, 1e-6);
    /* 4 cm: slower than 5 cm/s over 2 s, so 5 cm/s for 0.8 s */
    assert_int_equal(arrest_move_plan(&cal, &cyc, 0, ARREST_R(0.01), ARREST_R(4.0), &p), ARREST_OK);
    assert_int_equal(p.flags, ARREST_MOVE_SHORT_PULSE);
    assert_int_equal(p.fwd_duty, 300);
    assert_int_equal(p.fwd_on_ms, 800);
    assert_near(p.dist_m, 0.04, 1e-5);
    /* 0.25 m/s over 2 s = 0.5 m: on the second segment, duty 800 */
    assert_int_equal(arrest_move_plan(&cal, &cyc, 0, ARREST_R(0.125), ARREST_R(4.0), &p),
                     ARREST_OK);
    assert_int_equal(p.fwd_duty, 800);
    assert_int_equal(p.fwd_on_ms, 2000);
}

static void test_calib_checks(void **state)
{
    arrest_move_calib_t cal;
    arrest_cycle_config_t cyc = cyc_default();
    arrest_move_plan_t p;
    (void)state;
    arrest_move_calib_default(&cal);
    assert_int_equal(arrest_move_calib_check(&cal), ARREST_OK);
    cal.fwd_speed_mps[1] = ARREST_R(0.0); /* not increasing */
    assert_int_equal(arrest_move_calib_check(&cal), ARREST_ERR_PARAM);
    assert_int_equal(arrest_move_plan(&cal, &cyc, 10, ARREST_R(0.1), 4, &p), ARREST_ERR_PARAM);
    assert_int_equal(p.rot_on_ms, 0); /* a stop plan */
    arrest_move_calib_default(&cal);
    cal.n_points = 1;
    assert_int_equal(arrest_move_calib_check(&cal), ARREST_ERR_PARAM);
    arrest_move_calib_default(&cal);
    cal.rot_deg_per_s = (arrest_real_t)NAN;
    assert_int_equal(arrest_move_calib_check(&cal), ARREST_ERR_NONFINITE);
    arrest_move_calib_default(&cal);
    cal.fwd_duty[1] = 1001;
    assert_int_equal(arrest_move_calib_check(&cal), ARREST_ERR_PARAM);
    arrest_move_calib_default(&cal);
    assert_int_equal(arrest_move_plan(&cal, &cyc, (arrest_real_t)INFINITY, 0, 4, &p),
                     ARREST_ERR_NONFINITE);
    assert_int_equal(arrest_move_plan(NULL, &cyc, 0, 0, 4, &p), ARREST_ERR_NULL);
    assert_int_equal(arrest_move_plan_command(&cal, &cyc, NULL, &p), ARREST_ERR_NULL);
    {
        arrest_tracker_result_t res;
        memset(&res, 0, sizeof(res));
        res.turn_deg = ARREST_R(-45.0);
        res.v_f_cmd_mps = ARREST_R(0.05);
        res.duration_s = ARREST_R(4.0);
        assert_int_equal(arrest_move_plan_command(&cal, &cyc, &res, &p), ARREST_OK);
        assert_int_equal(p.rot_on_ms, 500);
        assert_int_equal(p.rot_dir, ARREST_DIR_CW);
        assert_near(p.dist_m, 0.2, 1e-3);
    }
    assert_int_equal(arrest_move_plan(&cal, &cyc, 0, 0, 4, NULL), ARREST_ERR_NULL);
}

/* ---- the decision cycle on a fake robot */

#define MAXEV 256
typedef struct {
    uint32_t t;
    int16_t l, r;
} mev_t;

typedef struct {
    uint32_t now;
    int dir;
    int32_t pos;
    uint32_t steps;
    mev_t ev[MAXEV];
    uint32_t nev;
    uint32_t obstacle_from, obstacle_to; /* the front range is 50 mm in [from, to) */
    uint32_t sends;
    uint32_t starts, stops;
    arrest_pattern_t pat;
    double beta;
} robot_t;

static uint32_t r_clock(void *u)
{
    return ((robot_t *)u)->now;
}

static void r_dir(void *u, int d)
{
    ((robot_t *)u)->dir = d;
}

static void r_step(void *u)
{
    robot_t *r = u;
    r->pos += r->dir;
    r->steps++;
}

static void r_motors(void *u, int16_t l, int16_t rr)
{
    robot_t *r = u;
    assert_true(r->nev < MAXEV);
    r->ev[r->nev].t = r->now;
    r->ev[r->nev].l = l;
    r->ev[r->nev].r = rr;
    r->nev++;
}

static arrest_err_t r_ultra(void *u, uint16_t *mm)
{
    robot_t *r = u;
    if (r->now >= r->obstacle_from && r->now < r->obstacle_to) {
        *mm = 50;
        return ARREST_OK;
    }
    *mm = 2000;
    return ARREST_OK;
}

static arrest_err_t r_send(void *u, const arrest_msg_t *m)
{
    robot_t *r = u;
    r->sends++;
    if (m->id == ARREST_MSG_SWEEP_START) {
        r->starts++;
    }
    if (m->id == ARREST_MSG_SWEEP_STOP) {
        r->stops++;
    }
    return ARREST_OK;
}

typedef struct {
    robot_t rb;
    arrest_platform_t plat;
    arrest_antenna_t ant;
    arrest_tracker_t trk;
    arrest_tracker_t ref; /* the same tracker, stepped by the test with the inputs it expects */
    arrest_cycle_t cyc;
} rig_t;

static void rig_init(rig_t *g)
{
    arrest_tracker_config_t tc;
    memset(g, 0, sizeof(*g));
    g->rb.beta = 60.0;
    g->rb.obstacle_from = g->rb.obstacle_to = 0;
    arrest_pattern_model(&g->rb.pat);
    g->plat.user = &g->rb;
    g->plat.clock_ms = r_clock;
    g->plat.stepper_dir = r_dir;
    g->plat.stepper_step = r_step;
    g->plat.motors_pwm = r_motors;
    g->plat.ultrasonic_mm = r_ultra;
    assert_int_equal(arrest_antenna_init(&g->ant, &g->plat, N / 2), ARREST_OK);
    assert_int_equal(arrest_tracker_config_default(&tc, ARREST_STRATEGY_BASELINE), ARREST_OK);
    tc.dt_s = ARREST_R(4.0); /* Section VIII-A */
    tc.v_f_max_mps = ARREST_R(0.10);
    assert_int_equal(arrest_tracker_init(&g->trk, &tc, &g->rb.pat), ARREST_OK);
    assert_int_equal(arrest_tracker_init(&g->ref, &tc, &g->rb.pat), ARREST_OK);
    assert_int_equal(arrest_cycle_init(&g->cyc, NULL, NULL, &g->ant, &g->trk, r_send, &g->rb),
                     ARREST_OK);
}

/* One ms: poll, then a beacon every 10 ms from the Leader at bearing beta (in the current R_F). */
static int rig_tick(rig_t *g)
{
    int r = arrest_cycle_poll(&g->cyc);
    assert_true(r >= 0);
    if (g->rb.now % 10 == 3) {
        arrest_msg_rssi_t rec;
        double phi = (double)arrest_sweep_bin_angle(g->ant.bin);
        memset(&rec, 0, sizeof(rec));
        rec.rssi_dbm = (int16_t)floor(synth_rssi(&g->rb.pat, -55.0, g->rb.beta, phi) + 0.5);
        if (g->cyc.phase == ARREST_CYCLE_SCAN) {
            assert_int_equal(arrest_cycle_rssi(&g->cyc, &rec), ARREST_OK);
        } else {
            assert_int_equal(arrest_cycle_rssi(&g->cyc, &rec), ARREST_ERR_STATE);
        }
    }
    g->rb.now++;
    return r;
}

/* The 6 s period: decisions at 2 s, 8 s, 14 s...; rotation pulse from 2 s, translation from 4 s,
 * next scan at 6 s; each scan one alternating revolution; the tracker gets what the robot did. */
static void test_cycle_timing(void **state)
{
    rig_t *g = calloc(1, sizeof(*g));
    arrest_sweep_t sw_copy;
    arrest_real_t v_f_expect = ARREST_R(0.0);
    arrest_real_t turn_expect = ARREST_R(0.0);
    uint32_t t0 = 1000;
    uint32_t decisions = 0;
    uint32_t ev_seen = 0;
    (void)state;
    rig_init(g);
    g->rb.now = t0;
    assert_int_equal(arrest_cycle_start(&g->cyc), ARREST_OK);
    assert_int_equal(arrest_cycle_start(&g->cyc), ARREST_ERR_STATE);
    while (decisions < 4) {
        uint32_t now = g->rb.now;
        if (g->cyc.phase == ARREST_CYCLE_SCAN && g->cyc.scan.slot == N - 1) {
            memcpy(&sw_copy, &g->cyc.sweep, sizeof(sw_copy));
        }
        if (rig_tick(g) == 1) {
            arrest_tracker_result_t ref;
            const arrest_move_plan_t *p = &g->cyc.plan;
            memcpy(&sw_copy, &g->cyc.sweep, sizeof(sw_copy));
            assert_int_equal(now, t0 + 2000u + 6000u * decisions);
            assert_int_equal(g->rb.steps, N * (decisions + 1));
            assert_int_equal(g->rb.pos, (decisions % 2 == 0) ? N : 0);
            assert_int_equal(g->cyc.sweep.n_valid, N);
            /* the reference tracker, stepped with the speed and turn the robot made */
            if (decisions > 0) {
                assert_int_equal(arrest_tracker_set_turn(&g->ref, turn_expect), ARREST_OK);
            }
            assert_int_equal(arrest_tracker_step(&g->ref, &sw_copy, v_f_expect, 0, &ref),
                             ARREST_OK);
            assert_true(ref.turn_deg == g->cyc.res.turn_deg);
            assert_true(ref.v_f_cmd_mps == g->cyc.res.v_f_cmd_mps);
            assert_near(g->cyc.res.aoa_obs_deg, g->rb.beta, STEP / 2 + 1e-3);
            assert_near(g->cyc.res.duration_s, 4.0, 0);
            turn_expect = p->turn_deg;
            v_f_expect = arrest_move_speed(&g->cyc.cal, p->fwd_duty) *
                         ((arrest_real_t)p->fwd_on_ms * ARREST_R(0.001)) / ARREST_R(4.0);
            decisions++;
            /* the robot turns towards the Leader: it is then ahead */
            g->rb.beta = wrap180(g->rb.beta - (double)p->turn_deg);
        }
        /* motor events of this period: rotation on at 2 s, off after rot_on_ms; forward on at
         * 4 s, off after fwd_on_ms */
        while (ev_seen < g->rb.nev) {
            const mev_t *e = &g->rb.ev[ev_seen];
            const arrest_move_plan_t *p = &g->cyc.plan;
            uint32_t ps = t0 + 6000u * (decisions - 1u);
            if (e->l != 0 && e->r != 0 && e->l == -e->r) {
                assert_int_equal(e->t, ps + 2000u);
                assert_int_equal(e->r, p->rot_dir == ARREST_DIR_CCW ? p->rot_duty : -p->rot_duty);
            } else if (e->l != 0) {
                assert_int_equal(e->t, ps + 4000u);
                assert_int_equal(e->l, p->fwd_duty);
                assert_int_equal(e->r, p->fwd_duty);
            } else {
                assert_true(e->t == ps + 2000u + p->rot_on_ms || e->t == ps + 4000u + p->fwd_on_ms);
            }
            ev_seen++;
        }
        assert_true(g->rb.now < t0 + 30000u);
    }
    assert_true(g->rb.nev >= 4); /* the first period turned (60 degrees) and drove */
    assert_int_equal(g->cyc.periods, 4);
    assert_int_equal(g->rb.starts, 4);
    assert_int_equal(g->rb.stops, 4);
    free(g);
}

/* Section VI-A: the translation stops at once when the front range drops below 10 cm; the next
 * decision gets the obstacle flag and the speed actually driven. */
static void test_obstacle_stop(void **state)
{
    rig_t *g = calloc(1, sizeof(*g));
    uint32_t t0 = 0;
    arrest_move_plan_t p1;
    int decisions = 0;
    (void)state;
    rig_init(g);
    g->rb.beta = 0.0; /* straight ahead: drive */
    g->rb.obstacle_from = t0 + 4500;
    g->rb.obstacle_to = t0 + 100000;
    g->rb.now = t0;
    assert_int_equal(arrest_cycle_start(&g->cyc), ARREST_OK);
    while (decisions < 1) {
        decisions += rig_tick(g);
    }
    p1 = g->cyc.plan;
    assert_true(p1.fwd_on_ms > 600);
    while (g->rb.now <= t0 + 6000) {
        assert_int_equal(rig_tick(g), 0);
    }
    assert_int_equal(g->cyc.obstacle, 1);
    assert_int_equal(g->cyc.obstacle_stops, 1);
    assert_int_equal(g->cyc.fwd_driven_ms, 500);
    assert_near(g->cyc.v_f_mps,
                (double)arrest_move_speed(&g->cyc.cal, p1.fwd_duty) * 0.5 / 4.0, 1e-6);
    /* the forward pulse ended at 4.5 s */
    assert_int_equal(g->rb.ev[g->rb.nev - 1].t, t0 + 4500);
    assert_int_equal(g->rb.ev[g->rb.nev - 1].l, 0);
    /* the next period does not even start the motors forward while the obstacle is there */
    while (g->rb.now < t0 + 12000) {
        rig_tick(g);
    }
    {
        uint32_t k;
        for (k = 0; k < g->rb.nev; k++) {
            const mev_t *e = &g->rb.ev[k];
            if (e->t >= t0 + 6000 && e->l != 0) {
                assert_true(e->l == -e->r); /* rotations only */
            }
        }
    }
    assert_int_equal(g->cyc.obstacle_stops, 2);
    assert_int_equal(arrest_cycle_stop(&g->cyc), ARREST_OK);
    assert_int_equal(g->cyc.phase, ARREST_CYCLE_IDLE);
    assert_int_equal(g->rb.ev[g->rb.nev - 1].l, 0);
    free(g);
}

/* A backwards pulse is not stopped by the front range finder (it looks the other way): both
 * sides get the negative duty for the plan's on-time, and v_F of the next decision is negative. */
static void test_reverse_pulse(void **state)
{
    rig_t *g = calloc(1, sizeof(*g));
    uint32_t t0 = 0;
    uint32_t k;
    int on = 0;
    int decisions = 0;
    (void)state;
    rig_init(g);
    g->rb.obstacle_from = t0;
    g->rb.obstacle_to = t0 + 100000;
    g->rb.now = t0;
    assert_int_equal(arrest_cycle_start(&g->cyc), ARREST_OK);
    while (decisions < 1) {
        decisions += rig_tick(g);
    }
    /* the decision's plan, replaced by a backwards one before its translation window (4 s) */
    assert_int_equal(arrest_move_plan(&g->cyc.cal, &g->cyc.cfg, 0, ARREST_R(-0.05), ARREST_R(4.0),
                                      &g->cyc.plan), ARREST_OK);
    assert_true(g->cyc.plan.fwd_duty < 0);
    while (g->rb.now <= t0 + 6000) {
        assert_int_equal(rig_tick(g), 0);
    }
    for (k = 0; k < g->rb.nev; k++) {
        const mev_t *e = &g->rb.ev[k];
        if (e->l != 0 && e->l == e->r) {
            assert_int_equal(e->l, g->cyc.plan.fwd_duty);
            assert_int_equal(e->t, t0 + 4000);
            on++;
        }
    }
    assert_int_equal(on, 1);
    assert_int_equal(g->cyc.obstacle_stops, 0);
    assert_int_equal(g->cyc.fwd_driven_ms, g->cyc.plan.fwd_on_ms);
    assert_near(g->cyc.v_f_mps, (double)g->cyc.plan.dist_m / 4.0, 1e-6);
    assert_true(g->cyc.v_f_mps < ARREST_R(0.0));
    free(g);
}

static void test_cycle_config(void **state)
{
    rig_t *g = calloc(1, sizeof(*g));
    arrest_cycle_config_t cfg = ARREST_CYCLE_CONFIG_INIT;
    arrest_cycle_t c;
    (void)state;
    rig_init(g);
    cfg.dt_s = ARREST_R(1.0); /* the tracker was set up for delta t = 4 s */
    assert_int_equal(arrest_cycle_init(&c, &cfg, NULL, &g->ant, &g->trk, NULL, NULL),
                     ARREST_ERR_PARAM);
    cfg.dt_s = ARREST_R(4.0);
    cfg.scan_ms = 0;
    assert_int_equal(arrest_cycle_init(&c, &cfg, NULL, &g->ant, &g->trk, NULL, NULL),
                     ARREST_ERR_PARAM);
    cfg.scan_ms = 1000;
    assert_int_equal(arrest_cycle_init(&c, &cfg, NULL, &g->ant, &g->trk, NULL, NULL), ARREST_OK);
    assert_int_equal(c.scan.cfg.duration_ms, 1000);
    assert_int_equal(arrest_cycle_init(&c, &cfg, NULL, &g->ant, NULL, NULL, NULL), ARREST_ERR_NULL);
    g->plat.motors_pwm = NULL;
    assert_int_equal(arrest_cycle_init(&c, &cfg, NULL, &g->ant, &g->trk, NULL, NULL),
                     ARREST_ERR_NULL);
    assert_int_equal(arrest_cycle_poll(NULL), ARREST_ERR_NULL);
    free(g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_plan_rotation),
        cmocka_unit_test(test_plan_translation),
        cmocka_unit_test(test_calib_checks),
        cmocka_unit_test(test_cycle_timing),
        cmocka_unit_test(test_obstacle_stop),
        cmocka_unit_test(test_reverse_pulse),
        cmocka_unit_test(test_cycle_config),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
