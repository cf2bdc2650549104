/* The tracker: closed loops, Baseline, Multipath Angle Correction, bad input, no NaN. */
#include "testutil.h"

static arrest_pattern_t pat;

static int setup(void **state)
{
    (void)state;
    arrest_pattern_model(&pat);
    return 0;
}

static void make_tracker(arrest_tracker_t *t, arrest_strategy_t s)
{
    arrest_tracker_config_t cfg;
    assert_int_equal(arrest_tracker_config_paper(&cfg, s), ARREST_OK);
    cfg.pathloss.p_ref_dbm = ARREST_R(-40.0);
    cfg.pathloss.eta = ARREST_R(2.0);
    assert_int_equal(arrest_tracker_init(t, &cfg, &pat), ARREST_OK);
}

/* A sweep of the world as the TrackBot sees it: the channel of test_distance (P_ref -40 dBm sweep
 * average at 1 m, eta 2), model pattern, sigma dB of noise. */
static void world_sweep(const world_t *w, arrest_sweep_t *s, double sigma, trng_t *r)
{
    double d, b;
    world_relative(w, &d, &b);
    if (d < 0.3) {
        d = 0.3;
    }
    synth_sweep(s, &pat, -40.0 - 20.0 * log10(d) - (double)arrest_pattern_mean(&pat), b, sigma, NULL, r);
}

static void assert_result_finite(const arrest_tracker_result_t *res)
{
    int i;
    for (i = 0; i < 3; i++) {
        assert_true(arrest_isfinite(res->x_prior[i]) && arrest_isfinite(res->x_post[i]));
    }
    assert_true(arrest_isfinite(res->turn_deg) && arrest_isfinite(res->v_f_cmd_mps));
    assert_true(arrest_isfinite(res->v_l_est_mps) && arrest_isfinite(res->v_rel_est_mps));
    assert_true(res->v_f_cmd_mps >= ARREST_R(0.0));
}

/* Run a closed loop for `periods`; the Leader moves at (vx, vy) m/s. Returns the mean distance
 * over the last `tail` periods and the largest distance over them. */
static void closed_loop(arrest_strategy_t s, double vx, double vy, int periods, int tail,
                        double *mean_tail, double *max_tail, double *v_l_mean_tail)
{
    arrest_tracker_t t;
    world_t w = { { ARREST_R(0.0), ARREST_R(0.0), ARREST_R(0.0) }, 8.0, 3.0 };
    trng_t r = { 77 };
    double last_v = 0.0;
    int n;
    *mean_tail = 0.0;
    *max_tail = 0.0;
    *v_l_mean_tail = 0.0;
    make_tracker(&t, s);
    for (n = 0; n < periods; n++) {
        arrest_sweep_t sw;
        arrest_tracker_result_t res;
        double d, b;
        world_sweep(&w, &sw, 2.0, &r);
        assert_int_equal(arrest_tracker_step(&t, &sw, (arrest_real_t)last_v, 0, &res), ARREST_OK);
        assert_result_finite(&res);
        assert_true(res.v_f_cmd_mps <= t.cfg.v_f_max_mps);
        world_move_bot(&w, &res);
        last_v = (double)res.v_f_cmd_mps;
        w.lx += vx * (double)t.cfg.dt_s;
        w.ly += vy * (double)t.cfg.dt_s;
        world_relative(&w, &d, &b);
        if (n >= periods - tail) {
            *mean_tail += d / tail;
            *max_tail = d > *max_tail ? d : *max_tail;
            *v_l_mean_tail += (double)res.v_l_est_mps / tail;
        }
    }
}

static void test_static_leader_reached_and_held(void **state)
{
    double mean, mx, vl;
    (void)state;
    closed_loop(ARREST_STRATEGY_OPTIMISTIC, 0, 0, 60, 30, &mean, &mx, &vl);
    print_message("optimistic static: mean %.2f max %.2f m\n", mean, mx);
    assert_true(mx < 2.0);
    closed_loop(ARREST_STRATEGY_PRAGMATIC, 0, 0, 60, 30, &mean, &mx, &vl);
    print_message("pragmatic static: mean %.2f max %.2f m\n", mean, mx);
    assert_true(mx < 2.0);
    closed_loop(ARREST_STRATEGY_BASELINE, 0, 0, 60, 30, &mean, &mx, &vl);
    print_message("baseline static: mean %.2f max %.2f m\n", mean, mx);
    assert_true(mx < 2.0);
}

/* A Leader walking straight at 0.6 m/s (below v_L^max = 1 of the default design): the TrackBot
 * keeps up (stays within 5 m, the paper's D_th) and the Pragmatic v_L^e approaches the Leader's
 * speed along the line of sight (here almost all of it). */
static void test_moving_leader(void **state)
{
    double mean, mx, vl;
    (void)state;
    closed_loop(ARREST_STRATEGY_PRAGMATIC, 0.6, 0.0, 120, 60, &mean, &mx, &vl);
    print_message("pragmatic moving: mean %.2f max %.2f m, v_L^e %.2f m/s\n", mean, mx, vl);
    assert_true(mx < 5.0);
    assert_near(vl, 0.6, 0.2);
    closed_loop(ARREST_STRATEGY_OPTIMISTIC, 0.6, 0.0, 120, 60, &mean, &mx, &vl);
    print_message("optimistic moving: mean %.2f max %.2f m\n", mean, mx);
    assert_true(mx < 5.0);
    assert_near(vl, 0.0, 0); /* eq. (12): v_L^e = 0 */
}

/* Without noise and with the command executed, the tracker's prior is exactly A S + B U of
 * eq. (4) with U = -L S after the rotation tweak (docs/model.md, "Prior"). */
static void test_prior_matches_eq4(void **state)
{
    arrest_tracker_t t;
    arrest_tracker_result_t res;
    world_t w = { { ARREST_R(0.0), ARREST_R(0.0), ARREST_R(0.0) }, 6.0, -2.0 };
    double x[3];
    double u2;
    int n;
    (void)state;
    make_tracker(&t, ARREST_STRATEGY_OPTIMISTIC);
    for (n = 0; n < 5; n++) {
        arrest_sweep_t sw;
        double dt = (double)t.cfg.dt_s;
        world_sweep(&w, &sw, 0.0, NULL);
        assert_int_equal(arrest_tracker_step(&t, &sw, n == 0 ? ARREST_R(0.0) : res.v_f_cmd_mps, 0, &res),
                         ARREST_OK);
        if (n > 0) {
            assert_near(res.x_prior[0], x[0] - dt * x[1] - dt * u2, 1e-4);
            assert_near(res.x_prior[1], x[1] + u2, 1e-4);
            assert_near(res.x_prior[2], 0.0, 1e-4);
        }
        if (!(res.flags & (ARREST_TRK_CLAMP_LOW | ARREST_TRK_CLAMP_HIGH))) {
            /* the posterior after the tweak and the LQR's u_2 */
            x[0] = (double)res.x_post[0];
            x[1] = (double)res.x_post[1];
            x[2] = 0.0;
            u2 = -((double)t.cfg.gains.L[1][0] * x[0] + (double)t.cfg.gains.L[1][1] * x[1]);
            assert_near(res.v_rel_est_mps, x[1] + u2, 1e-4);
            assert_near(res.v_f_cmd_mps, res.v_l_est_mps + res.v_rel_est_mps, 1e-5);
        } else {
            /* clamped: the prior uses the speed actually driven */
            x[0] = (double)res.x_post[0];
            x[1] = (double)res.x_post[1];
            u2 = (double)res.v_f_cmd_mps - (double)res.v_l_est_mps - x[1];
        }
        world_move_bot(&w, &res);
    }
}

/* A TrackBot that does not turn (a replayed trace of a static robot): told so with
 * arrest_tracker_set_turn(0), its bearing estimate converges to the true bearing; without it, the
 * tracker assumes it faced the Leader each period and the estimate stays near 0.618 * 60. */
static void test_set_turn(void **state)
{
    arrest_tracker_t a;
    arrest_tracker_t b;
    arrest_tracker_result_t ra, rb;
    world_t w = { { ARREST_R(0.0), ARREST_R(0.0), ARREST_R(0.0) }, 2.5, 4.33 }; /* 5 m at 60 deg */
    int n;
    (void)state;
    make_tracker(&a, ARREST_STRATEGY_OPTIMISTIC);
    make_tracker(&b, ARREST_STRATEGY_OPTIMISTIC);
    for (n = 0; n < 20; n++) {
        arrest_sweep_t sw;
        world_sweep(&w, &sw, 0.0, NULL);
        if (n > 0) {
            assert_int_equal(arrest_tracker_set_turn(&a, ARREST_R(0.0)), ARREST_OK);
        }
        arrest_tracker_step(&a, &sw, ARREST_R(0.0), 0, &ra);
        arrest_tracker_step(&b, &sw, ARREST_R(0.0), 0, &rb);
    }
    assert_near(ra.x_post[2], 59.4, 2.0);
    assert_true(rb.x_post[2] < 45.0);
    assert_int_equal(arrest_tracker_set_turn(&a, (arrest_real_t)NAN), ARREST_ERR_NONFINITE);
}

static void test_baseline(void **state)
{
    arrest_tracker_t t;
    arrest_tracker_result_t res;
    world_t w = { { ARREST_R(0.0), ARREST_R(0.0), ARREST_R(0.0) }, -3.0, 0.5 };
    arrest_sweep_t sw;
    arrest_aoa_result_t basic;
    arrest_aoa_config_t bc = { ARREST_AOA_BASIC, ARREST_METRIC_L2SQ, 0 };
    (void)state;
    make_tracker(&t, ARREST_STRATEGY_BASELINE);
    world_sweep(&w, &sw, 2.0, &(trng_t){ 4 });
    arrest_aoa_estimate(&sw, &pat, &bc, &basic);
    assert_int_equal(arrest_tracker_step(&t, &sw, ARREST_R(0.0), 0, &res), ARREST_OK);
    /* basic correlation, turn to it, v = min(v_F^max, d / dt) */
    assert_near(res.aoa_obs_deg, basic.aoa_deg, 0);
    assert_near(res.turn_deg, basic.aoa_deg, 0);
    assert_near(res.v_f_cmd_mps, fmin((double)t.cfg.v_f_max_mps, (double)res.d_obs_m / (double)t.cfg.dt_s),
                1e-6);
    /* far away: limited to v_F^max */
    w.lx = -30.0;
    world_sweep(&w, &sw, 0.0, NULL);
    assert_int_equal(arrest_tracker_step(&t, &sw, ARREST_R(0.0), 0, &res), ARREST_OK);
    assert_near(res.v_f_cmd_mps, t.cfg.v_f_max_mps, 0);
    assert_true(res.flags & ARREST_TRK_CLAMP_HIGH);
    /* no observation: stop */
    assert_int_equal(arrest_tracker_step(&t, NULL, ARREST_R(0.0), 0, &res), ARREST_OK);
    assert_true(res.flags & ARREST_TRK_PREDICT_ONLY);
    assert_near(res.v_f_cmd_mps, 0.0, 0);
}

/* Multipath Angle Correction: k = 3 consecutive obstacle periods trigger a random heading; at
 * least mpc_spacing = 5 ordinary periods separate two randomised ones; reproducible by seed. */
static int run_mpc(uint32_t seed, int obstacle_always, double *turns, int *when, int max_events)
{
    arrest_tracker_t t;
    arrest_tracker_config_t cfg;
    int n;
    int events = 0;
    arrest_tracker_config_paper(&cfg, ARREST_STRATEGY_PRAGMATIC);
    cfg.mpc_enable = 1;
    cfg.seed = seed;
    assert_int_equal(arrest_tracker_init(&t, &cfg, &pat), ARREST_OK);
    for (n = 0; n < 40; n++) {
        arrest_tracker_result_t res;
        /* the Leader at a steady 4 m straight ahead (external observation): "stuck" once the
         * estimate settles */
        assert_int_equal(arrest_tracker_step_obs(&t, ARREST_R(4.0), ARREST_R(0.0), ARREST_R(0.0),
                                                 obstacle_always, &res), ARREST_OK);
        assert_result_finite(&res);
        if ((res.flags & ARREST_TRK_RANDOMISED) && events < max_events) {
            turns[events] = (double)res.turn_deg;
            when[events] = n;
            events++;
        }
    }
    return events;
}

static void test_multipath_trigger_and_spacing(void **state)
{
    double ta[16], tb[16], tc[16];
    int wa[16], wb[16], wc[16];
    int na, nb, nc, i;
    (void)state;
    na = run_mpc(1, 1, ta, wa, 16);
    nb = run_mpc(1, 1, tb, wb, 16);
    nc = run_mpc(2, 1, tc, wc, 16);
    assert_true(na >= 3);
    /* first trigger after the third obstacle period (periods 0, 1, 2) */
    assert_int_equal(wa[0], 2);
    for (i = 1; i < na; i++) {
        assert_true(wa[i] - wa[i - 1] >= 6); /* at least five ordinary periods between */
    }
    /* reproducible by seed, different for another seed */
    assert_int_equal(na, nb);
    assert_memory_equal(ta, tb, (size_t)na * sizeof(double));
    assert_int_equal(nc, na);
    assert_true(fabs(ta[0] - tc[0]) > 1e-3);
    for (i = 0; i < na; i++) {
        assert_true(ta[i] >= -180.0 && ta[i] < 180.0);
    }
}

static void test_multipath_distance_stuck(void **state)
{
    /* no obstacle, but the external distance never changes: after the estimate settles (changes
     * less than 0.2 m over 3 periods) the correction fires */
    double t[16];
    int w[16];
    int n;
    (void)state;
    n = run_mpc(5, 0, t, w, 16);
    assert_true(n >= 1);
    /* disabled by default */
    {
        arrest_tracker_t trk;
        arrest_tracker_result_t res;
        int i;
        make_tracker(&trk, ARREST_STRATEGY_PRAGMATIC);
        for (i = 0; i < 30; i++) {
            arrest_tracker_step_obs(&trk, ARREST_R(4.0), ARREST_R(0.0), ARREST_R(0.0), 1, &res);
            assert_false(res.flags & ARREST_TRK_RANDOMISED);
        }
    }
}

static void test_bad_config(void **state)
{
    arrest_tracker_t t;
    arrest_tracker_config_t cfg;
    (void)state;
    arrest_tracker_config_default(&cfg, ARREST_STRATEGY_OPTIMISTIC);
    cfg.dt_s = ARREST_R(0.0);
    assert_int_equal(arrest_tracker_init(&t, &cfg, &pat), ARREST_ERR_PARAM);
    arrest_tracker_config_default(&cfg, ARREST_STRATEGY_OPTIMISTIC);
    cfg.v_f_max_mps = ARREST_R(-1.0);
    assert_int_equal(arrest_tracker_init(&t, &cfg, &pat), ARREST_ERR_PARAM);
    arrest_tracker_config_default(&cfg, ARREST_STRATEGY_OPTIMISTIC);
    cfg.dt_s = cfg.gains.dt_s * ARREST_R(2.0); /* gains of another design */
    assert_int_equal(arrest_tracker_init(&t, &cfg, &pat), ARREST_ERR_PARAM);
    arrest_tracker_config_default(&cfg, ARREST_STRATEGY_OPTIMISTIC);
    cfg.mpc_k = 0;
    assert_int_equal(arrest_tracker_init(&t, &cfg, &pat), ARREST_ERR_PARAM);
    arrest_tracker_config_default(&cfg, ARREST_STRATEGY_OPTIMISTIC);
    cfg.pathloss.eta = (arrest_real_t)NAN;
    assert_int_equal(arrest_tracker_init(&t, &cfg, &pat), ARREST_ERR_NONFINITE);
    arrest_tracker_config_default(&cfg, ARREST_STRATEGY_OPTIMISTIC);
    cfg.strategy = (arrest_strategy_t)7;
    assert_int_equal(arrest_tracker_init(&t, &cfg, &pat), ARREST_ERR_PARAM);
    assert_int_equal(arrest_tracker_config_default(&cfg, (arrest_strategy_t)7), ARREST_ERR_PARAM);
    arrest_tracker_config_default(&cfg, ARREST_STRATEGY_OPTIMISTIC);
    assert_int_equal(arrest_tracker_init(&t, &cfg, NULL), ARREST_ERR_NULL);
}

/* Bad sweeps never produce NaN: empty, one sample, all equal, NULL; before the first observation
 * the command is stop; afterwards the tracker predicts only and says why. */
static void test_bad_sweeps_predict_only(void **state)
{
    arrest_tracker_t t;
    arrest_tracker_result_t res;
    arrest_sweep_t sw;
    world_t w = { { ARREST_R(0.0), ARREST_R(0.0), ARREST_R(0.0) }, 5.0, 1.0 };
    uint32_t k;
    (void)state;
    make_tracker(&t, ARREST_STRATEGY_PRAGMATIC);
    arrest_sweep_init(&sw);
    assert_int_equal(arrest_tracker_step(&t, &sw, ARREST_R(0.0), 0, &res), ARREST_OK);
    assert_int_equal(res.obs_err, ARREST_ERR_EMPTY);
    assert_true(res.flags & ARREST_TRK_NO_STATE);
    assert_near(res.v_f_cmd_mps, 0.0, 0);
    assert_near(res.turn_deg, 0.0, 0);
    world_sweep(&w, &sw, 0.0, NULL);
    assert_int_equal(arrest_tracker_step(&t, &sw, ARREST_R(0.0), 0, &res), ARREST_OK);
    assert_true(res.flags & ARREST_TRK_INIT);
    arrest_sweep_init(&sw);
    arrest_sweep_add_bin(&sw, 4, -60);
    assert_int_equal(arrest_tracker_step(&t, &sw, res.v_f_cmd_mps, 0, &res), ARREST_OK);
    assert_int_equal(res.obs_err, ARREST_ERR_TOO_FEW);
    assert_true(res.flags & ARREST_TRK_PREDICT_ONLY);
    assert_result_finite(&res);
    for (k = 0; k < N; k++) {
        arrest_sweep_add_bin(&sw, (uint16_t)k, -60);
    }
    assert_int_equal(arrest_tracker_step(&t, &sw, res.v_f_cmd_mps, 0, &res), ARREST_OK);
    assert_int_equal(res.obs_err, ARREST_ERR_FLAT);
    assert_result_finite(&res);
    assert_int_equal(arrest_tracker_step(&t, NULL, res.v_f_cmd_mps, 0, &res), ARREST_OK);
    assert_int_equal(res.obs_err, ARREST_ERR_EMPTY);
    assert_result_finite(&res);
    /* invalid external observations */
    assert_int_equal(arrest_tracker_step_obs(&t, (arrest_real_t)NAN, ARREST_R(0.0), ARREST_R(0.0), 0, &res),
                     ARREST_OK);
    assert_int_equal(res.obs_err, ARREST_ERR_NONFINITE);
    assert_int_equal(arrest_tracker_step_obs(&t, ARREST_R(3.0), ARREST_R(180.0), ARREST_R(0.0), 0, &res),
                     ARREST_OK);
    assert_int_equal(res.obs_err, ARREST_ERR_RANGE);
    assert_int_equal(arrest_tracker_step_obs(&t, ARREST_R(-1.0), ARREST_R(0.0), ARREST_R(0.0), 0, &res),
                     ARREST_OK);
    assert_int_equal(res.obs_err, ARREST_ERR_RANGE);
    assert_result_finite(&res);
    /* absurd values: a distance beyond ARREST_D_LIMIT_M is no observation; a speed beyond
     * ARREST_V_LIMIT_MPS is refused (regression: fuzz_tracker found 1e30 m/s overflowing the
     * prior to infinity) */
    assert_int_equal(arrest_tracker_step_obs(&t, ARREST_R(1e30), ARREST_R(0.0), ARREST_R(0.0), 0, &res),
                     ARREST_OK);
    assert_int_equal(res.obs_err, ARREST_ERR_RANGE);
    assert_result_finite(&res);
    {
        arrest_tracker_t before = t;
        assert_int_equal(arrest_tracker_step(&t, NULL, ARREST_R(1e30), 0, &res), ARREST_ERR_RANGE);
        assert_memory_equal(&before, &t, sizeof(t));
        assert_int_equal(arrest_tracker_step(&t, NULL, ARREST_R(-1e30), 0, &res), ARREST_ERR_RANGE);
    }
    /* a NaN own speed is refused and leaves the state untouched */
    {
        arrest_tracker_t before = t;
        assert_int_equal(arrest_tracker_step(&t, NULL, (arrest_real_t)NAN, 0, &res), ARREST_ERR_NONFINITE);
        assert_memory_equal(&before, &t, sizeof(t));
        assert_near(res.v_f_cmd_mps, 0.0, 0);
    }
    assert_int_equal(arrest_tracker_step(NULL, NULL, ARREST_R(0.0), 0, &res), ARREST_ERR_NULL);
}

#define RABS_T(x) ((x) < 0 ? -(x) : (x))

/* Garbage in: random sparse, saturated, floor-level sweeps and random speeds; the state stays
 * finite and every command is within [0, v_F^max]. */
static void test_garbage_never_nan(void **state)
{
    arrest_strategy_t s;
    (void)state;
    for (s = ARREST_STRATEGY_OPTIMISTIC; s <= ARREST_STRATEGY_BASELINE; s++) {
        arrest_tracker_t t;
        trng_t r = { 1234 + (uint64_t)s };
        int n;
        make_tracker(&t, s);
        t.cfg.mpc_enable = 1;
        for (n = 0; n < 3000; n++) {
            arrest_sweep_t sw;
            arrest_tracker_result_t res;
            uint32_t k;
            uint32_t m = (uint32_t)(trng_next(&r) % (N + 1));
            arrest_sweep_init(&sw);
            for (k = 0; k < m; k++) {
                int v = ARREST_RSSI_MIN_DBM +
                        (int)(trng_next(&r) % (uint64_t)(ARREST_RSSI_MAX_DBM - ARREST_RSSI_MIN_DBM + 1));
                if (trng_uniform(&r) < 0.2) {
                    v = ARREST_RSSI_MAX_DBM;
                }
                arrest_sweep_add_bin(&sw, (uint16_t)(trng_next(&r) % N), (int16_t)v);
            }
            {
                /* own speeds beyond the plausibility limit (v_f_limit_x v_F^max; none in the
                 * paper mode but ARREST_V_LIMIT_MPS) are refused */
                arrest_real_t v = (arrest_real_t)(trng_uniform(&r) * 5.0 - 1.0);
                arrest_err_t want = t.cfg.v_f_limit_x > 0 &&
                                            RABS_T(v) > t.cfg.v_f_limit_x * t.cfg.v_f_max_mps
                                        ? ARREST_ERR_RANGE : ARREST_OK;
                assert_int_equal(arrest_tracker_step(&t, &sw, v, (int)(trng_next(&r) % 2), &res),
                                 want);
            }
            assert_result_finite(&res);
            assert_true(res.v_f_cmd_mps <= t.cfg.v_f_max_mps);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_static_leader_reached_and_held),
        cmocka_unit_test(test_moving_leader),
        cmocka_unit_test(test_prior_matches_eq4),
        cmocka_unit_test(test_set_turn),
        cmocka_unit_test(test_baseline),
        cmocka_unit_test(test_multipath_trigger_and_spacing),
        cmocka_unit_test(test_multipath_distance_stuck),
        cmocka_unit_test(test_bad_config),
        cmocka_unit_test(test_bad_sweeps_predict_only),
        cmocka_unit_test(test_garbage_never_nan),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
