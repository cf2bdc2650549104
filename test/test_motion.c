/*
 * Motion-aware sensing and the robust filter (docs/model.md, "Motion during the scan", "Robust
 * filter"): sample times of a revolution, the sweep referred to one instant against geometry
 * computed here in double precision, floor codes, the gate's statistic against its formula, and
 * the tracker's flags, gate, re-initialisation and paper mode.
 */
#include "testutil.h"

static arrest_pattern_t pat;

static int setup(void **state)
{
    (void)state;
    arrest_pattern_model(&pat);
    return 0;
}

static void test_timing(void **state)
{
    arrest_sweep_timing_t tm;
    (void)state;
    assert_int_equal(arrest_motion_timing_revolution(&tm, ARREST_R(1.0), ARREST_R(0.0), 0, 1),
                     ARREST_OK);
    assert_near(arrest_motion_bin_time(&tm, 0), -1.0 + 0.5 / N, 1e-6);
    assert_near(arrest_motion_bin_time(&tm, N - 1), -0.5 / N, 1e-6);
    assert_near(arrest_motion_bin_time(&tm, N), -1.0 + 0.5 / N, 1e-6); /* modulo N */
    assert_near(arrest_motion_mid_time(&tm), -0.5, 1e-6);
    assert_int_equal(arrest_motion_timing_revolution(&tm, ARREST_R(2.0), ARREST_R(-1.0), 10, -1),
                     ARREST_OK);
    /* clockwise from bin 10: bin 9 is the second step */
    assert_near(arrest_motion_bin_time(&tm, 10), -3.0 + 1.0 / N, 1e-6);
    assert_near(arrest_motion_bin_time(&tm, 9), -3.0 + 3.0 / N, 1e-6);
    assert_near(arrest_motion_bin_time(&tm, 11), -3.0 + 2.0 * (N - 1) / N + 1.0 / N, 1e-5);
    assert_int_equal(arrest_motion_timing_revolution(NULL, 1, 0, 0, 1), ARREST_ERR_NULL);
    assert_int_equal(arrest_motion_timing_revolution(&tm, -1, 0, 0, 1), ARREST_ERR_PARAM);
    assert_int_equal(arrest_motion_timing_revolution(&tm, 1, 0, N, 1), ARREST_ERR_PARAM);
    assert_int_equal(arrest_motion_timing_revolution(&tm, 1, 0, 0, 0), ARREST_ERR_PARAM);
    assert_int_equal(arrest_motion_timing_revolution(&tm, (arrest_real_t)NAN, 0, 0, 1),
                     ARREST_ERR_NONFINITE);
}

/* Geometry of the test, in double: the Leader relative to the TrackBot at time t. */
typedef struct {
    double x0, y0, vx, vy, t0;
} geo_t;

static void geo_at(const geo_t *g, double t, double *d, double *b_deg)
{
    double x = g->x0 + g->vx * (t - g->t0);
    double y = g->y0 + g->vy * (t - g->t0);
    *d = sqrt(x * x + y * y);
    *b_deg = atan2(y, x) * 180.0 / 3.14159265358979323846;
}

/* A sweep sampled along g: bin k at its time of tm, RSSI = P(d_k) + gain(b_k - phi_k). */
static void moving_sweep(arrest_sweep_t *sw, const geo_t *g, const arrest_sweep_timing_t *tm)
{
    uint32_t k;
    arrest_sweep_init(sw);
    for (k = 0; k < N; k++) {
        double d, b;
        geo_at(g, (double)arrest_motion_bin_time(tm, k), &d, &b);
        double v = -40.0 - 20.0 * log10(d) - (double)arrest_pattern_mean(&pat) +
                   (double)arrest_pattern_gain(&pat, (arrest_real_t)(b - arrest_sweep_bin_angle(k)));
        assert_int_equal(arrest_sweep_add_bin(sw, (uint16_t)k, (int16_t)floor(v + 0.5)), ARREST_OK);
    }
}

/* The TrackBot drives past a static Leader: the bearing turns by ~90 degrees during the
 * revolution. Referred to its mid-time, the sweep's angle estimate is the bearing at mid-time
 * (within 2 bins); the raw sweep's is not. Distance: the sweep mean's path loss gives the
 * mid-time distance within 10 %. */
static void test_rewrite_moving(void **state)
{
    static arrest_aoa_work_t work;
    arrest_sweep_timing_t tm;
    arrest_sweep_t sw, raw;
    arrest_motion_t m;
    arrest_aoa_result_t a_raw, a_fix;
    arrest_pathloss_t pl = { ARREST_R(-40.0), ARREST_R(2.0), ARREST_R(1.0) };
    geo_t g = { 1.0, 2.0, -2.0, 0.0, -1.0 };
    int dir;
    (void)state;
    for (dir = -1; dir <= 1; dir += 2) {
        double d_mid, b_mid;
        arrest_real_t d_obs, p;
        uint16_t moved = 0;
        assert_int_equal(arrest_motion_timing_revolution(&tm, 1, 0, 0, dir), ARREST_OK);
        moving_sweep(&raw, &g, &tm);
        sw = raw;
        m.x_m = (arrest_real_t)g.x0;
        m.y_m = (arrest_real_t)g.y0;
        m.vx_mps = (arrest_real_t)g.vx;
        m.vy_mps = (arrest_real_t)g.vy;
        m.t0_s = (arrest_real_t)g.t0;
        assert_int_equal(arrest_motion_rewrite(&sw, &tm, &m, ARREST_R(2.0),
                                               arrest_motion_mid_time(&tm), ARREST_R(0.25), &work,
                                               &moved),
                         ARREST_OK);
        assert_true(moved > 100);
        geo_at(&g, -0.5, &d_mid, &b_mid);
        assert_int_equal(arrest_aoa_estimate(&raw, &pat, NULL, &a_raw), ARREST_OK);
        assert_int_equal(arrest_aoa_estimate(&sw, &pat, NULL, &a_fix), ARREST_OK);
        print_message("dir %+d: bearing at mid-time %.1f deg, raw sweep %.1f, referred %.1f\n",
                      dir, b_mid, (double)a_raw.aoa_deg, (double)a_fix.aoa_deg);
        assert_true(angdiff((double)a_fix.aoa_deg, b_mid) <= 2.0 * STEP + 1e-6);
        assert_true(angdiff((double)a_raw.aoa_deg, b_mid) > 4.0 * STEP);
        assert_int_equal(arrest_distance_observe(&pl, &sw, NULL, a_fix.aoa_deg, &d_obs, &p),
                         ARREST_OK);
        assert_near(d_obs, d_mid, 0.1 * d_mid);
    }
    /* argument checks, the sweep unchanged on error */
    sw = raw;
    assert_int_equal(arrest_motion_rewrite(&sw, &tm, &m, 0, 0, ARREST_R(0.25), &work, NULL),
                     ARREST_ERR_PARAM);
    assert_memory_equal(&sw, &raw, sizeof(sw));
    m.vx_mps = (arrest_real_t)INFINITY;
    assert_int_equal(arrest_motion_rewrite(&sw, &tm, &m, 2, 0, ARREST_R(0.25), &work, NULL),
                     ARREST_ERR_NONFINITE);
    assert_memory_equal(&sw, &raw, sizeof(sw));
    assert_int_equal(arrest_motion_rewrite(NULL, &tm, &m, 2, 0, 1, &work, NULL), ARREST_ERR_NULL);
}

static void test_drop_codes(void **state)
{
    arrest_sweep_t sw;
    uint16_t dropped = 0, sat = 0;
    uint32_t k;
    (void)state;
    arrest_sweep_init(&sw);
    for (k = 0; k < N; k++) {
        int16_t v = k < 10 ? (int16_t)ARREST_RSSI_MIN_DBM : (k < 15 ? (int16_t)-5 : (int16_t)-60);
        assert_int_equal(arrest_sweep_add_bin(&sw, (uint16_t)k, v), ARREST_OK);
    }
    assert_int_equal(arrest_sweep_add_bin(&sw, 20, ARREST_RSSI_MIN_DBM), ARREST_OK); /* mean above */
    assert_int_equal(arrest_motion_drop_codes(&sw, ARREST_RSSI_MIN_DBM, -10, &dropped, &sat),
                     ARREST_OK);
    assert_int_equal(dropped, 10);
    assert_int_equal(sat, 5);
    assert_int_equal(sw.n_valid, N - 10);
    assert_int_equal(sw.n_samples, N + 1 - 10);
    assert_int_equal(sw.count[0], 0);
    assert_int_equal(sw.count[20], 2);
    assert_int_equal(arrest_motion_drop_codes(NULL, 0, 0, NULL, NULL), ARREST_ERR_NULL);
}

static void test_nis(void **state)
{
    double r = 1.0 / 2.0; /* s / d_pred */
    double nd = log(3.0 / 2.0);
    double nt = 0.5;
    (void)state;
    assert_near(arrest_motion_nis(3, 0.5, 2, 0, ARREST_R(0.3), ARREST_R(0.2), 1, ARREST_R(0.25)),
                nd * nd / (0.09 + r * r) + nt * nt / (0.04 + r * r), 1e-4);
    assert_near(arrest_motion_nis(3, 0.5, 2, 0, ARREST_R(0.3), 0, 1, ARREST_R(0.25)),
                nd * nd / (0.09 + r * r), 1e-5);
    /* the bearing difference is wrapped; a prediction below d_min counts as d_min */
    assert_near(arrest_motion_nis(1, 3.0, 0.1, -3.0, ARREST_R(0.3), ARREST_R(0.2), 0,
                                  ARREST_R(0.25)),
                pow(log(1.0 / 0.25), 2) / 0.09 + pow(6.0 - 2.0 * 3.14159265358979323846, 2) / 0.04, 1e-3);
    assert_true(arrest_motion_nis(0, 0, 1, 0, 1, 1, 1, 1) < 0);
    assert_true(arrest_motion_nis(1, 0, 1, 0, 0, 1, 1, 1) < 0);
    assert_true(arrest_motion_nis(1, (arrest_real_t)NAN, 1, 0, 1, 1, 1, 1) < 0);
}

static void make(arrest_tracker_t *t, arrest_strategy_t s, int paper)
{
    arrest_tracker_config_t cfg;
    if (paper) {
        assert_int_equal(arrest_tracker_config_paper(&cfg, s), ARREST_OK);
    } else {
        assert_int_equal(arrest_tracker_config_default(&cfg, s), ARREST_OK);
    }
    assert_int_equal(arrest_tracker_init(t, &cfg, &pat), ARREST_OK);
}

/* The paper configuration is the default with the extensions off. */
static void test_paper_config(void **state)
{
    arrest_tracker_config_t d, p;
    (void)state;
    assert_int_equal(arrest_tracker_config_default(&d, ARREST_STRATEGY_PRAGMATIC), ARREST_OK);
    assert_int_equal(arrest_tracker_config_paper(&p, ARREST_STRATEGY_PRAGMATIC), ARREST_OK);
    assert_int_equal(d.motion_comp, 1);
    assert_int_equal(d.gate, 1);
    assert_int_equal(d.drop_codes, 1);
    assert_int_equal(p.motion_comp, 0);
    assert_int_equal(p.gate, 0);
    assert_int_equal(p.drop_codes, 0);
    assert_near(p.v_f_limit_x, 0.0, 0);
    p.motion_comp = d.motion_comp;
    p.gate = d.gate;
    p.drop_codes = d.drop_codes;
    p.v_f_limit_x = d.v_f_limit_x;
    p.standoff_m = d.standoff_m; /* the following behaviour's own switches */
    p.follow = d.follow;
    assert_memory_equal(&p, &d, sizeof(d));
    assert_int_equal(arrest_tracker_config_paper(&p, (arrest_strategy_t)9), ARREST_ERR_PARAM);
    d.gate_chi2 = 0;
    {
        arrest_tracker_t t;
        assert_int_equal(arrest_tracker_init(&t, &d, &pat), ARREST_ERR_PARAM);
    }
}

/* A Leader 3 m ahead, static; good sweeps, then sweeps 50 dB too strong (a distance of 1 cm):
 * gated with the state kept while the gate widens by v_L^max dt per period, and after
 * reinit_after such periods the state re-initialised from the next one. The paper mode takes
 * every one of them. */
static void test_gate_and_reinit(void **state)
{
    static arrest_tracker_t t;
    arrest_sweep_t sw;
    arrest_tracker_result_t res;
    int paper;
    (void)state;
    for (paper = 0; paper <= 1; paper++) {
        int n;
        make(&t, ARREST_STRATEGY_OPTIMISTIC, paper);
        for (n = 0; n < 10; n++) {
            synth_sweep(&sw, &pat, -40.0 - 20.0 * log10(3.0) - (double)arrest_pattern_mean(&pat),
                        0.0, 0.0, NULL, NULL);
            assert_int_equal(arrest_tracker_step_timed(&t, &sw, NULL, 0, 0, &res), ARREST_OK);
        }
        assert_near(res.x_post[0], 3.0, 0.3);
        for (n = 0; n < 5; n++) {
            synth_sweep(&sw, &pat, 10.0 - 20.0 * log10(3.0) - (double)arrest_pattern_mean(&pat),
                        0.0, 0.0, NULL, NULL);
            assert_int_equal(arrest_tracker_step_timed(&t, &sw, NULL, 0, 0, &res), ARREST_OK);
            if (paper) {
                assert_int_equal(res.flags & (ARREST_TRK_GATED | ARREST_TRK_PREDICT_ONLY), 0);
            } else if (n < 3) {
                assert_true(res.flags & ARREST_TRK_GATED);
                assert_true(res.flags & ARREST_TRK_PREDICT_ONLY);
                assert_int_equal(res.obs_err, ARREST_OK);
                assert_true(res.nis > t.cfg.gate_chi2);
                assert_near(res.x_post[0], 3.0, 0.3);
            } else if (n == 3) {
                assert_true(res.flags & ARREST_TRK_REINIT);
                assert_true(res.flags & ARREST_TRK_INIT);
                assert_near(res.x_post[0], res.d_obs_m, 1e-6);
            } else {
                assert_int_equal(res.flags & ARREST_TRK_GATED, 0); /* the new state agrees */
            }
        }
    }
}

/* Floor codes are dropped and flagged; a mostly saturated sweep gives no distance; an own speed
 * beyond twice v_F^max is refused (the paper mode: beyond ARREST_V_LIMIT_MPS only). */
static void test_codes_and_limits(void **state)
{
    static arrest_tracker_t t;
    arrest_sweep_t sw;
    arrest_tracker_result_t res;
    arrest_sweep_timing_t tm;
    uint32_t k;
    (void)state;
    make(&t, ARREST_STRATEGY_PRAGMATIC, 0);
    synth_sweep(&sw, &pat, -50.0, 30.0, 0.0, NULL, NULL);
    for (k = 100; k < 150; k++) {
        sw.sum[k] = ARREST_RSSI_MIN_DBM * (int32_t)sw.count[k];
    }
    assert_int_equal(arrest_tracker_step_timed(&t, &sw, NULL, 0, 0, &res), ARREST_OK);
    assert_true(res.flags & ARREST_TRK_FLOOR);
    assert_int_equal(res.n_dropped, 50);
    assert_int_equal(res.obs_err, ARREST_OK);
    assert_near(res.aoa_obs_deg, 30.0, 2.0 * STEP);
    synth_sweep(&sw, &pat, 60.0, 30.0, 0.0, NULL, NULL); /* all at ARREST_RSSI_MAX_DBM */
    assert_int_equal(arrest_tracker_step_timed(&t, &sw, NULL, 0, 0, &res), ARREST_OK);
    assert_true(res.flags & ARREST_TRK_SATURATED);
    assert_true(res.flags & ARREST_TRK_PREDICT_ONLY);
    assert_int_equal(res.obs_err, ARREST_ERR_RANGE);
    assert_int_equal(arrest_tracker_step_timed(&t, NULL, NULL, ARREST_R(3.7), 0, &res),
                     ARREST_ERR_RANGE);
    assert_int_equal(arrest_tracker_step_timed(&t, NULL, NULL, ARREST_R(3.5), 0, &res), ARREST_OK);
    tm.dir = 0;
    tm.first_bin = 0;
    tm.t_first_s = 0;
    tm.step_s = 0;
    assert_int_equal(arrest_tracker_step_timed(&t, &sw, &tm, 0, 0, &res), ARREST_ERR_PARAM);
    make(&t, ARREST_STRATEGY_PRAGMATIC, 1);
    assert_int_equal(arrest_tracker_step_timed(&t, NULL, NULL, ARREST_R(50.0), 0, &res), ARREST_OK);
}

/* A timed sweep of a TrackBot driving towards a static Leader 4 m ahead at 1.8 m/s: with the
 * motion compensation the distance observation is the one at the decision instant (within 15 %),
 * without it (paper) the one of about mid-scan. */
static void test_compensated_distance(void **state)
{
    static arrest_tracker_t t;
    int paper;
    (void)state;
    for (paper = 0; paper <= 1; paper++) {
        arrest_tracker_result_t res;
        arrest_sweep_t sw;
        arrest_sweep_timing_t tm;
        geo_t g = { 4.0, 0.0, 0.0, 0.0, -1.0 };
        double d_now;
        int n;
        make(&t, ARREST_STRATEGY_OPTIMISTIC, paper);
        assert_int_equal(arrest_motion_timing_revolution(&tm, 1, 0, 0, 1), ARREST_OK);
        for (n = 0; n < 3; n++) {
            /* standing still: the state learns the Leader at 4 m */
            moving_sweep(&sw, &g, &tm);
            assert_int_equal(arrest_tracker_step_timed(&t, &sw, &tm, 0, 0, &res), ARREST_OK);
            assert_int_equal(arrest_tracker_set_turn(&t, 0), ARREST_OK);
        }
        g.vx = -1.8; /* then one period driving at 1.8 m/s */
        moving_sweep(&sw, &g, &tm);
        assert_int_equal(arrest_tracker_step_timed(&t, &sw, &tm, ARREST_R(1.8), 0, &res),
                         ARREST_OK);
        d_now = 4.0 - 1.8;
        print_message("paper %d: d^m %.2f m (now %.2f, mid-scan %.2f)\n", paper,
                      (double)res.d_obs_m, d_now, 4.0 - 0.9);
        if (!paper) {
            assert_true(res.flags & ARREST_TRK_COMPENSATED);
            assert_near(res.t_obs_s, -0.5, 0.01);
            assert_near(res.d_obs_m, d_now, 0.15 * d_now);
        } else {
            assert_int_equal(res.flags & ARREST_TRK_COMPENSATED, 0);
            assert_true(res.d_obs_m > 1.2 * d_now);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_timing),
        cmocka_unit_test(test_rewrite_moving),
        cmocka_unit_test(test_drop_codes),
        cmocka_unit_test(test_nis),
        cmocka_unit_test(test_paper_config),
        cmocka_unit_test(test_gate_and_reinit),
        cmocka_unit_test(test_codes_and_limits),
        cmocka_unit_test(test_compensated_distance),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
