/* The following behaviour: stand-off, arrival and hold, turn discipline, lost-Leader mode, the
 * filtered v_L^e and the Blended strategy (docs/model.md, "Following behaviour"). */
#include "testutil.h"

static arrest_pattern_t pat;

static int setup(void **state)
{
    (void)state;
    arrest_pattern_model(&pat);
    return 0;
}

static void make(arrest_tracker_t *t, arrest_strategy_t s, arrest_tracker_config_t *out)
{
    arrest_tracker_config_t cfg;
    assert_int_equal(arrest_tracker_config_default(&cfg, s), ARREST_OK);
    assert_int_equal(arrest_tracker_init(t, &cfg, &pat), ARREST_OK);
    if (out != NULL) {
        *out = cfg;
    }
}

/* One closed-loop period on an exact (or noisy: sd_m of distance) external observation. */
static void loop_step(arrest_tracker_t *t, world_t *w, double *v_prev, double sd_m, trng_t *r,
                      arrest_tracker_result_t *res)
{
    double d, b;
    world_relative(w, &d, &b);
    if (r != NULL) {
        d += sd_m * trng_normal(r);
        d = d < 0.05 ? 0.05 : d;
    }
    assert_int_equal(arrest_tracker_step_obs(t, (arrest_real_t)d, (arrest_real_t)wrap180(b),
                                             (arrest_real_t)*v_prev, 0, res),
                     ARREST_OK);
    world_move_bot(w, res);
    *v_prev = (double)res->v_f_cmd_mps;
}

/* The defaults the documentation states; the paper's tracker has none of it. */
static void test_defaults(void **state)
{
    arrest_tracker_config_t c;
    (void)state;
    assert_int_equal(arrest_tracker_config_default(&c, ARREST_STRATEGY_PRAGMATIC), ARREST_OK);
    assert_near(c.standoff_m, 1.0, 0);
    assert_int_equal(c.follow, 1);
    assert_true(c.lost_k1 < c.lost_k2 && c.lost_k2 < c.lost_k3);
    assert_true(c.lost_decay <= ARREST_R(0.5));
    assert_int_equal(arrest_tracker_config_paper(&c, ARREST_STRATEGY_PRAGMATIC), ARREST_OK);
    assert_near(c.standoff_m, 0.0, 0);
    assert_int_equal(c.follow, 0);
    assert_int_equal(arrest_tracker_config_paper(&c, ARREST_STRATEGY_BLENDED), ARREST_ERR_PARAM);
    assert_int_equal(arrest_tracker_config_default(&c, ARREST_STRATEGY_BLENDED), ARREST_OK);
    assert_int_equal(c.gains.strategy, ARREST_STRATEGY_PRAGMATIC); /* runs with its gains */
}

/* A static Leader 5 m ahead: every strategy arrives at d* and then holds still: no speed, no
 * turn; without the following behaviour but with the stand-off the LQR also settles near d*. */
static void test_arrive_and_hold(void **state)
{
    static const arrest_strategy_t s[] = { ARREST_STRATEGY_OPTIMISTIC, ARREST_STRATEGY_PRAGMATIC,
                                           ARREST_STRATEGY_BLENDED };
    int k, n;
    (void)state;
    for (k = 0; k < 3; k++) {
        arrest_tracker_t t;
        arrest_tracker_result_t res;
        world_t w;
        double v = 0.0, d, b;
        int held = 0;
        memset(&w, 0, sizeof(w));
        w.lx = 5.0;
        w.ly = 0.5;
        make(&t, s[k], NULL);
        for (n = 0; n < 40; n++) {
            loop_step(&t, &w, &v, 0.0, NULL, &res);
            if (n >= 20) {
                world_relative(&w, &d, &b);
                assert_true(fabs(d - 1.0) <= 0.3);
                assert_int_equal(res.mode, ARREST_MODE_HOLD);
                assert_near(res.v_f_cmd_mps, 0.0, 0);
                assert_near(res.turn_deg, 0.0, 0);
                held++;
            }
        }
        assert_int_equal(held, 20);
    }
}

/* A static Leader only 0.4 m ahead (it stopped nearer than the estimate said): the TrackBot
 * backs away, straight, to within the tolerance of d*, then holds still; a TrackBot that may not
 * reverse stands where it is. */
static void test_back_away(void **state)
{
    int rev, n;
    (void)state;
    for (rev = 0; rev <= 1; rev++) {
        arrest_tracker_t t;
        arrest_tracker_config_t c;
        arrest_tracker_result_t res;
        world_t w;
        double v = 0.0, d, b;
        int backs = 0;
        memset(&w, 0, sizeof(w));
        w.lx = 0.4;
        assert_int_equal(arrest_tracker_config_default(&c, ARREST_STRATEGY_PRAGMATIC), ARREST_OK);
        assert_int_equal(c.reverse, 1);
        c.reverse = (uint8_t)rev;
        assert_int_equal(arrest_tracker_init(&t, &c, &pat), ARREST_OK);
        for (n = 0; n < 20; n++) {
            loop_step(&t, &w, &v, 0.0, NULL, &res);
            assert_true((double)res.v_f_cmd_mps >= -(double)c.v_f_max_mps);
            if (res.v_f_cmd_mps < ARREST_R(0.0)) {
                assert_int_equal(res.mode, ARREST_MODE_HOLD);
                assert_near(res.turn_deg, 0.0, 0);
                backs++;
            }
        }
        world_relative(&w, &d, &b);
        assert_int_equal(res.mode, ARREST_MODE_HOLD);
        assert_near(res.v_f_cmd_mps, 0.0, 0);
        if (rev) {
            assert_true(backs >= 1 && backs <= 3);
            assert_true(fabs(d - 1.0) <= (double)c.hold_tol_m);
        } else {
            assert_int_equal(backs, 0);
            assert_true(d < 0.5);
        }
    }
}

/* In hold the distance is the mean of the sweeps since it began: one sweep far too near does not
 * back the TrackBot away; a Leader that really is nearer does, once the mean says so. */
static void test_hold_mean(void **state)
{
    arrest_tracker_t t;
    arrest_tracker_result_t res;
    int n, backs = 0;
    (void)state;
    make(&t, ARREST_STRATEGY_PRAGMATIC, NULL);
    for (n = 0; n < 12; n++) {
        assert_int_equal(arrest_tracker_step_obs(&t, ARREST_R(1.0), ARREST_R(0.0), ARREST_R(0.0),
                                                 0, &res), ARREST_OK);
    }
    assert_int_equal(res.mode, ARREST_MODE_HOLD);
    assert_int_equal(arrest_tracker_step_obs(&t, ARREST_R(0.4), ARREST_R(0.0), ARREST_R(0.0), 0,
                                             &res), ARREST_OK);
    assert_int_equal(res.mode, ARREST_MODE_HOLD);
    assert_near(res.v_f_cmd_mps, 0.0, 0);
    for (n = 0; n < 40 && backs == 0; n++) { /* now it stands at 0.5 m */
        assert_int_equal(arrest_tracker_step_obs(&t, ARREST_R(0.5), ARREST_R(0.0), ARREST_R(0.0),
                                                 0, &res), ARREST_OK);
        assert_int_equal(res.mode, ARREST_MODE_HOLD);
        backs = res.v_f_cmd_mps < ARREST_R(0.0);
    }
    assert_int_equal(backs, 1);
    assert_true(n > 3); /* the mean took several sweeps to leave the tolerance */
}

/* In hold the TrackBot turns only when the bearing leaves the dead band. */
static void test_dead_band(void **state)
{
    arrest_tracker_t t;
    arrest_tracker_config_t c;
    arrest_tracker_result_t res;
    int n;
    (void)state;
    make(&t, ARREST_STRATEGY_OPTIMISTIC, &c);
    for (n = 0; n < 15; n++) { /* a static Leader at d*, 10 degrees off the heading */
        assert_int_equal(arrest_tracker_step_obs(&t, ARREST_R(1.0), ARREST_R(10.0), ARREST_R(0.0),
                                                 0, &res), ARREST_OK);
    }
    assert_int_equal(res.mode, ARREST_MODE_HOLD);
    assert_near(res.turn_deg, 0.0, 0);
    assert_true(fabs((double)res.x_post[2] - 10.0) < 1.0); /* the bearing is kept, not turned */
    for (n = 0; n < 3; n++) { /* now it stands 40 degrees off (it walked round, then stopped) */
        assert_int_equal(arrest_tracker_step_obs(&t, ARREST_R(1.0), ARREST_R(40.0), ARREST_R(0.0),
                                                 0, &res), ARREST_OK);
        if (fabs((double)res.turn_deg) > 0.0) {
            break;
        }
    }
    assert_true((double)res.turn_deg > (double)c.hold_band_deg);
}

/* No observation: predict-only for k1 - 1 periods, then decaying speed, stop at k2, search at k3,
 * travel below k1 periods at v_F^max; the first observation restarts the state from it. */
static void test_lost_leader(void **state)
{
    arrest_tracker_t t;
    arrest_tracker_config_t c;
    arrest_tracker_result_t res;
    double v = 0.0, travel = 0.0, vmax;
    int n, m;
    world_t w;
    (void)state;
    make(&t, ARREST_STRATEGY_PRAGMATIC, &c);
    vmax = (double)c.v_f_max_mps;
    memset(&w, 0, sizeof(w));
    w.lx = 8.0; /* far: the TrackBot is driving at full speed when the beacons go */
    for (n = 0; n < 3; n++) {
        loop_step(&t, &w, &v, 0.0, NULL, &res);
    }
    for (m = 1; m <= c.lost_k3 + 3; m++) {
        assert_int_equal(arrest_tracker_step(&t, NULL, (arrest_real_t)v, 0, &res), ARREST_OK);
        assert_true(res.flags & ARREST_TRK_PREDICT_ONLY);
        if (m < c.lost_k1) {
            assert_int_equal(res.mode, ARREST_MODE_TRACK);
        } else if (m < c.lost_k2) {
            assert_int_equal(res.mode, ARREST_MODE_PREDICT);
            assert_true((double)res.v_f_cmd_mps <=
                        vmax * pow((double)c.lost_decay, (double)(m - c.lost_k1 + 1)) + 1e-6);
        } else if (m < c.lost_k3) {
            assert_int_equal(res.mode, ARREST_MODE_STOP);
            assert_near(res.v_f_cmd_mps, 0.0, 0);
            assert_near(res.turn_deg, 0.0, 0);
        } else {
            assert_int_equal(res.mode, ARREST_MODE_SEARCH);
            assert_near(res.v_f_cmd_mps, 0.0, 0);
            assert_near(res.turn_deg, c.search_turn_deg, 1e-4);
        }
        v = (double)res.v_f_cmd_mps;
        travel += v * (double)c.dt_s;
    }
    assert_true(travel <= vmax * (double)c.dt_s * (double)c.lost_k1);
    /* reacquired: the state restarts from the observation, whatever the prediction said */
    assert_int_equal(arrest_tracker_step_obs(&t, ARREST_R(4.0), ARREST_R(-120.0), ARREST_R(0.0), 0,
                                             &res), ARREST_OK);
    assert_true(res.flags & ARREST_TRK_INIT);
    assert_int_equal(res.mode, ARREST_MODE_TRACK);
    assert_near(res.x_post[2], -120.0, 1e-3);
    assert_near(res.turn_deg, -120.0, 1e-3);
}

/* Far away (reach v_L^max dt + 0.5 m = 1.5 m at 6 m: 14.5 degrees), one sweep at 180 degrees
 * cannot flip the TrackBot; two that agree can. */
static void test_no_flip_from_one_sweep(void **state)
{
    arrest_tracker_t t;
    arrest_tracker_result_t res;
    int n;
    (void)state;
    make(&t, ARREST_STRATEGY_PRAGMATIC, NULL);
    for (n = 0; n < 10; n++) {
        assert_int_equal(arrest_tracker_step_obs(&t, ARREST_R(6.0), ARREST_R(0.0), ARREST_R(0.0),
                                                 0, &res), ARREST_OK);
    }
    assert_int_equal(arrest_tracker_step_obs(&t, ARREST_R(6.0), ARREST_R(-180.0), ARREST_R(0.0), 0,
                                             &res), ARREST_OK);
    assert_true(fabs((double)res.turn_deg) <= 14.5 + 1e-3);
    assert_int_equal(arrest_tracker_step_obs(&t, ARREST_R(6.0), ARREST_R(-180.0), ARREST_R(0.0), 0,
                                             &res), ARREST_OK);
    assert_true(fabs((double)res.turn_deg) > 90.0);
}

/* A Leader walking straight away at 0.5 m/s, distance observations with 0.3 m of noise: the
 * filter's velocity settles at the true speed (v_L^e is vl_persist of it), with a variance, and
 * scatters far less than the raw estimate of eq. (13). */
static void test_filtered_speed(void **state)
{
    arrest_tracker_t t;
    arrest_tracker_result_t res;
    trng_t r = { 12345u };
    world_t w;
    double v = 0.0, s1 = 0.0, s2 = 0.0, q1 = 0.0, q2 = 0.0, var = 0.0;
    int n, k = 0;
    (void)state;
    make(&t, ARREST_STRATEGY_PRAGMATIC, NULL);
    memset(&w, 0, sizeof(w));
    w.lx = 2.0;
    for (n = 0; n < 400; n++) {
        loop_step(&t, &w, &v, 0.3, &r, &res);
        w.lx += 0.5;
        if (n >= 100) {
            /* v_L^e predicts the period ahead: vl_persist of the filtered (present) velocity */
            double f = (double)res.v_l_est_mps / (double)t.cfg.vl_persist - 0.5;
            double raw = (double)res.speed.v_l_next_mps - 0.5;
            s1 += f;
            q1 += f * f;
            s2 += raw;
            q2 += raw * raw;
            var += (double)res.v_l_var;
            k++;
        }
    }
    print_message("filtered v_L^e error mean %.3f rms %.3f, raw mean %.3f rms %.3f, "
                  "reported sd %.3f m/s\n",
                  s1 / k, sqrt(q1 / k), s2 / k, sqrt(q2 / k), sqrt(var / k));
    assert_true(fabs(s1 / k) < 0.1);
    assert_true(sqrt(q1 / k) < 0.5 * sqrt(q2 / k));
    assert_true(var > 0.0);
    /* the reported variance is of the right order: within a factor 3 of the measured one */
    assert_true(var / k > (q1 / k) / 9.0 && var / k < 9.0 * (q1 / k));
}

/* Blended weighs Pragmatic by the Leader's filtered speed: 0 at a static Leader, 1 at a fast one. */
static void test_blend_weight(void **state)
{
    arrest_tracker_t t;
    arrest_tracker_result_t res;
    world_t w;
    double v = 0.0;
    int n;
    (void)state;
    make(&t, ARREST_STRATEGY_BLENDED, NULL);
    memset(&w, 0, sizeof(w));
    w.lx = 3.0;
    for (n = 0; n < 30; n++) {
        loop_step(&t, &w, &v, 0.0, NULL, &res);
    }
    assert_near(res.blend_w, 0.0, 0);
    for (n = 0; n < 30; n++) {
        loop_step(&t, &w, &v, 0.0, NULL, &res);
        w.lx += 1.0;
    }
    assert_near(res.blend_w, 1.0, 0);
}

/* A Leader walking away at 0.3 m/s, inside the static/moving hysteresis band (0.2 .. 0.4 m/s), with
 * 5 cm of distance noise: its speed is significant, so Blended is Pragmatic (w = 1), not a mix. */
static void test_blend_weight_slow_walker(void **state)
{
    arrest_tracker_t t;
    arrest_tracker_result_t res;
    trng_t r = { 777u };
    world_t w;
    double v = 0.0, sum = 0.0;
    int n;
    (void)state;
    make(&t, ARREST_STRATEGY_BLENDED, NULL);
    memset(&w, 0, sizeof(w));
    w.lx = 2.0;
    for (n = 0; n < 60; n++) {
        loop_step(&t, &w, &v, 0.05, &r, &res);
        w.lx += 0.3;
        if (n >= 40) {
            sum += (double)res.blend_w;
        }
    }
    print_message("slow walker: mean Blended weight %.3f\n", sum / 20.0);
    assert_true(sum / 20.0 > 0.9);
}

static void test_bad_follow_config(void **state)
{
    arrest_tracker_t t;
    arrest_tracker_config_t c;
    (void)state;
    arrest_tracker_config_default(&c, ARREST_STRATEGY_PRAGMATIC);
    c.standoff_m = ARREST_R(-0.1);
    assert_int_equal(arrest_tracker_init(&t, &c, &pat), ARREST_ERR_PARAM);
    arrest_tracker_config_default(&c, ARREST_STRATEGY_PRAGMATIC);
    c.lost_decay = ARREST_R(0.6); /* the drift bound needs <= 1/2 */
    assert_int_equal(arrest_tracker_init(&t, &c, &pat), ARREST_ERR_PARAM);
    arrest_tracker_config_default(&c, ARREST_STRATEGY_PRAGMATIC);
    c.lost_k2 = 1; /* below k1 */
    assert_int_equal(arrest_tracker_init(&t, &c, &pat), ARREST_ERR_PARAM);
    arrest_tracker_config_default(&c, ARREST_STRATEGY_PRAGMATIC);
    c.vl_alpha = ARREST_R(1.0);
    assert_int_equal(arrest_tracker_init(&t, &c, &pat), ARREST_ERR_PARAM);
    arrest_tracker_config_default(&c, ARREST_STRATEGY_PRAGMATIC);
    c.static_off_mps = ARREST_R(0.1); /* below static_on */
    assert_int_equal(arrest_tracker_init(&t, &c, &pat), ARREST_ERR_PARAM);
    arrest_tracker_config_default(&c, ARREST_STRATEGY_PRAGMATIC);
    c.hold_tol_m = (arrest_real_t)NAN;
    assert_int_equal(arrest_tracker_init(&t, &c, &pat), ARREST_ERR_NONFINITE);
    /* off: the following parameters are not looked at, except the stand-off */
    arrest_tracker_config_default(&c, ARREST_STRATEGY_PRAGMATIC);
    c.follow = 0;
    c.lost_decay = ARREST_R(5.0);
    assert_int_equal(arrest_tracker_init(&t, &c, &pat), ARREST_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_arrive_and_hold),
        cmocka_unit_test(test_back_away),
        cmocka_unit_test(test_hold_mean),
        cmocka_unit_test(test_dead_band),
        cmocka_unit_test(test_lost_leader),
        cmocka_unit_test(test_no_flip_from_one_sweep),
        cmocka_unit_test(test_filtered_speed),
        cmocka_unit_test(test_blend_weight),
        cmocka_unit_test(test_blend_weight_slow_walker),
        cmocka_unit_test(test_bad_follow_config),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
