/* Angle of arrival: eq. (8)-(11), conventions, quality figures, bad input. */
#include "testutil.h"

static const arrest_aoa_method_t methods[3] = { ARREST_AOA_BASIC, ARREST_AOA_CLUSTER,
                                                ARREST_AOA_WEIGHTED };

static arrest_real_t estimate(const arrest_sweep_t *s, const arrest_pattern_t *p,
                              arrest_aoa_method_t m, arrest_metric_t metric, int refine)
{
    arrest_aoa_config_t cfg = ARREST_AOA_CONFIG_INIT;
    arrest_aoa_result_t res;
    cfg.method = m;
    cfg.metric = metric;
    cfg.refine = (uint8_t)refine;
    assert_int_equal(arrest_aoa_estimate(s, p, &cfg, &res), ARREST_OK);
    assert_true(res.aoa_deg >= ARREST_R(-180.0) && res.aoa_deg < ARREST_R(180.0));
    return res.aoa_deg;
}

/* Noise-free full sweeps recover every one of the bin angles exactly, with all three methods and
 * both metrics, with an asymmetric pattern (which a sign error in the shift would mirror). */
static void test_noise_free_all_bins_asym(void **state)
{
    arrest_pattern_t p;
    uint32_t b;
    int m;
    (void)state;
    test_pattern_asym(&p);
    for (b = 0; b < N; b++) {
        arrest_sweep_t s;
        double beta = (double)arrest_sweep_bin_angle(b);
        synth_sweep(&s, &p, -50.0, beta, 0.0, NULL, NULL);
        for (m = 0; m < 3; m++) {
            assert_near(estimate(&s, &p, methods[m], ARREST_METRIC_L2SQ, 0), beta, 1e-3);
            assert_near(estimate(&s, &p, methods[m], ARREST_METRIC_L1, 0), beta, 1e-3);
        }
    }
}

/* The same with the built-in model pattern (non-integer gains, RSSI rounded to integer dBm). */
static void test_noise_free_all_bins_model(void **state)
{
    arrest_pattern_t p;
    uint32_t b;
    int m;
    (void)state;
    arrest_pattern_model(&p);
    for (b = 0; b < N; b++) {
        arrest_sweep_t s;
        double beta = (double)arrest_sweep_bin_angle(b);
        synth_sweep(&s, &p, -47.0, beta, 0.0, NULL, NULL);
        for (m = 0; m < 3; m++) {
            assert_near(estimate(&s, &p, methods[m], ARREST_METRIC_L2SQ, 0), beta, 1e-3);
        }
    }
}

/* The sign convention: a pattern mirrored (g(x) -> g(-x)) must give a different answer for this
 * asymmetric pattern, so the tests above do pin the direction of the shift. */
static void test_mirrored_pattern_is_caught(void **state)
{
    arrest_pattern_t p;
    arrest_pattern_t mirror;
    arrest_real_t g[N];
    arrest_sweep_t s;
    uint32_t j;
    (void)state;
    test_pattern_asym(&p);
    for (j = 0; j < N; j++) {
        g[j] = p.g_db[(N - j) % N];
    }
    assert_int_equal(arrest_pattern_set(&mirror, g, N), ARREST_OK);
    synth_sweep(&s, &p, -50.0, 45.0, 0.0, NULL, NULL);
    assert_true(angdiff((double)estimate(&s, &mirror, ARREST_AOA_BASIC, ARREST_METRIC_L2SQ, 0),
                        45.0) > 5.0);
}

/* Noise-free sparse sweeps (bursty loss, clusters smaller than gaps) that keep the peak bin:
 * the cost is exactly zero at the truth, so every method is exact. */
static void test_noise_free_sparse_exact(void **state)
{
    arrest_pattern_t p;
    trng_t r = { 11 };
    uint32_t b;
    int m;
    (void)state;
    test_pattern_asym(&p);
    for (b = 0; b < N; b++) {
        arrest_sweep_t s;
        arrest_aoa_result_t res;
        arrest_aoa_config_t cfg = ARREST_AOA_CONFIG_INIT;
        uint8_t keep[N];
        double beta = (double)arrest_sweep_bin_angle(b);
        burst_mask(keep, 4.0, 9.0, &r);
        keep[b] = 1;
        synth_sweep(&s, &p, -60.0, beta, 0.0, keep, NULL);
        for (m = 0; m < 3; m++) {
            assert_near(estimate(&s, &p, methods[m], ARREST_METRIC_L2SQ, 0), beta, 1e-3);
        }
        assert_int_equal(arrest_aoa_estimate(&s, &p, &cfg, &res), ARREST_OK);
        if (res.mean_cluster_deg <= res.mean_gap_deg) {
            assert_near(res.blend, res.mean_cluster_deg / res.mean_gap_deg, 1e-5);
        }
    }
}

/* With noise (sigma 2 dB, the prototype's sigma^2 ~ 4) and clustered missing samples (about 40%
 * lost in bursts), the model pattern's error stays within the bounds stated here: median <= 4
 * degrees, 95th percentile <= 15, all <= 45 (a third of the 70 degree beam width plus margin) for
 * each method. The bounds come from the beam width and the noise, not from a tuned run. */
static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a;
    double y = *(const double *)b;
    return (x > y) - (x < y);
}

static void test_noisy_clustered_bounds(void **state)
{
    enum { TRIALS = 400 };
    static double err[3][TRIALS];
    arrest_pattern_t p;
    trng_t r = { 2024 };
    int t;
    int m;
    (void)state;
    arrest_pattern_model(&p);
    for (t = 0; t < TRIALS; t++) {
        arrest_sweep_t s;
        uint8_t keep[N];
        double beta = -180.0 + 360.0 * trng_uniform(&r);
        burst_mask(keep, 12.0, 8.0, &r);
        synth_sweep(&s, &p, -55.0, beta, 2.0, keep, &r);
        for (m = 0; m < 3; m++) {
            err[m][t] = angdiff((double)estimate(&s, &p, methods[m], ARREST_METRIC_L2SQ, 0), beta);
        }
    }
    for (m = 0; m < 3; m++) {
        qsort(err[m], TRIALS, sizeof(double), cmp_double);
        print_message("method %d: P50 %.2f P95 %.2f max %.2f deg\n", m, err[m][TRIALS / 2],
                      err[m][TRIALS * 95 / 100], err[m][TRIALS - 1]);
        assert_true(err[m][TRIALS / 2] <= 4.0);
        assert_true(err[m][TRIALS * 95 / 100] <= 15.0);
        assert_true(err[m][TRIALS - 1] <= 45.0);
    }
}

/* A Leader behind the TrackBot, with the only cluster crossing +-180 degrees. */
static void test_wraparound_cluster(void **state)
{
    arrest_pattern_t p;
    arrest_sweep_t s;
    arrest_aoa_result_t res;
    uint8_t keep[N];
    uint32_t k;
    int m;
    (void)state;
    arrest_pattern_model(&p);
    memset(keep, 0, sizeof(keep));
    for (k = 0; k < 25; k++) {
        keep[k] = 1;
        keep[N - 1 - k] = 1;
    }
    synth_sweep(&s, &p, -50.0, 178.2, 0.0, keep, NULL);
    for (m = 0; m < 3; m++) {
        arrest_aoa_config_t cfg = ARREST_AOA_CONFIG_INIT;
        cfg.method = methods[m];
        assert_int_equal(arrest_aoa_estimate(&s, &p, &cfg, &res), ARREST_OK);
        assert_int_equal(res.n_clusters, 1);
        assert_near(res.mean_cluster_deg, 50 * STEP, 1e-3);
        assert_near(angdiff((double)res.aoa_deg, 178.2), 0.0, 1e-3);
    }
}

/* eq. (11) on the circle: a blend of 179 and -179 is near +-180, never 0. */
static void test_circular_blend(void **state)
{
    (void)state;
    assert_near(angdiff((double)arrest_aoa_blend_deg(ARREST_R(179.0), ARREST_R(-179.0),
                                                     ARREST_R(0.5)), 180.0), 0.0, 1e-4);
    assert_near(arrest_aoa_blend_deg(ARREST_R(179.0), ARREST_R(-179.0), ARREST_R(0.25)), -179.5, 1e-4);
    /* equals the paper's linear blend when the two are less than 180 apart */
    assert_near(arrest_aoa_blend_deg(ARREST_R(20.0), ARREST_R(10.0), ARREST_R(0.25)),
                0.25 * 20.0 + 0.75 * 10.0, 1e-4);
    assert_near(arrest_aoa_blend_deg(ARREST_R(-100.0), ARREST_R(60.0), ARREST_R(0.5)),
                -20.0, 1e-4);
    assert_near(arrest_aoa_blend_deg(ARREST_R(30.0), ARREST_R(-40.0), ARREST_R(1.0)), 30.0, 1e-4);
    assert_near(arrest_aoa_blend_deg(ARREST_R(30.0), ARREST_R(-40.0), ARREST_R(0.0)), -40.0, 1e-4);
}

/* The weighted method near +-180: its two components straddle the seam and the result must stay
 * near the truth. */
static void test_weighted_near_seam(void **state)
{
    arrest_pattern_t p;
    trng_t r = { 99 };
    int t;
    (void)state;
    arrest_pattern_model(&p);
    for (t = 0; t < 200; t++) {
        arrest_sweep_t s;
        uint8_t keep[N];
        double beta = (t % 2) ? 179.0 : -179.5;
        burst_mask(keep, 3.0, 10.0, &r);
        synth_sweep(&s, &p, -55.0, beta, 1.0, keep, &r);
        if (s.n_valid < 20) {
            continue;
        }
        assert_true(angdiff((double)estimate(&s, &p, ARREST_AOA_WEIGHTED, ARREST_METRIC_L2SQ, 0),
                            beta) < 40.0);
    }
}

/* Sub-bin refinement lowers the error for bearings between bins. */
static void test_refinement(void **state)
{
    arrest_pattern_t p;
    trng_t r = { 5 };
    double e0 = 0.0;
    double e1 = 0.0;
    int t;
    (void)state;
    arrest_pattern_model(&p);
    for (t = 0; t < 200; t++) {
        arrest_sweep_t s;
        arrest_real_t acc[N];
        uint32_t k;
        double beta = -170.0 + 340.0 * trng_uniform(&r);
        /* many noise-free but unquantised samples: average 20 quantised noisy hits per bin */
        arrest_sweep_init(&s);
        for (k = 0; k < N; k++) {
            int h;
            double phi = (double)arrest_sweep_bin_angle(k);
            for (h = 0; h < 20; h++) {
                double v = floor(synth_rssi(&p, -40.0, beta, phi) + 0.5 * trng_normal(&r) + 0.5);
                arrest_sweep_add_bin(&s, (uint16_t)k, (int16_t)v);
            }
        }
        (void)acc;
        e0 += angdiff((double)estimate(&s, &p, ARREST_AOA_BASIC, ARREST_METRIC_L2SQ, 0), beta);
        e1 += angdiff((double)estimate(&s, &p, ARREST_AOA_BASIC, ARREST_METRIC_L2SQ, 1), beta);
    }
    print_message("mean error: grid %.3f deg, refined %.3f deg\n", e0 / 200, e1 / 200);
    assert_true(e1 < 0.7 * e0);
    assert_true(e0 / 200 <= STEP / 2 + 0.2);
}

static void test_quality_figures(void **state)
{
    arrest_pattern_t p;
    arrest_sweep_t s;
    arrest_aoa_result_t res;
    uint32_t k;
    (void)state;
    arrest_pattern_model(&p);
    synth_sweep(&s, &p, -50.0, 30.6, 0.0, NULL, NULL);
    assert_int_equal(arrest_aoa_estimate(&s, &p, NULL, &res), ARREST_OK);
    assert_int_equal(res.n_valid, N);
    assert_int_equal(res.n_clusters, 1);
    assert_near(res.mean_gap_deg, 0.0, 0);
    assert_near(res.blend, 1.0, 0); /* no gaps: lambda_a > mu_a, theta^1 alone */
    assert_true(res.contrast > 0.9 && res.contrast <= 1.0);
    assert_true(res.margin > 0.3 && res.margin <= 1.0);
    /* two equally strong directions (a strong reflection at -60 as strong as the Leader at 60):
     * the margin collapses */
    arrest_sweep_init(&s);
    for (k = 0; k < N; k++) {
        double phi = (double)arrest_sweep_bin_angle(k);
        double a = synth_rssi(&p, -50.0, 60.0, phi);
        double b = synth_rssi(&p, -50.0, -60.0, phi);
        double v = 10.0 * log10(pow(10.0, a / 10.0) + pow(10.0, b / 10.0));
        arrest_sweep_add_bin(&s, (uint16_t)k, (int16_t)floor(v + 0.5));
    }
    assert_int_equal(arrest_aoa_estimate(&s, &p, NULL, &res), ARREST_OK);
    assert_true(res.margin < 0.1);
}

static void test_cost_curve(void **state)
{
    arrest_pattern_t p;
    arrest_sweep_t s;
    arrest_real_t c[N];
    uint32_t b;
    uint32_t best = 0;
    (void)state;
    test_pattern_asym(&p);
    synth_sweep(&s, &p, -50.0, -90.0, 0.0, NULL, NULL);
    assert_int_equal(arrest_aoa_cost(&s, &p, ARREST_METRIC_L2SQ, 0, c), ARREST_OK);
    for (b = 0; b < N; b++) {
        assert_true(c[b] >= ARREST_R(0.0));
        if (c[b] < c[best]) {
            best = b;
        }
    }
    assert_int_equal(best, 50); /* -90 degrees */
    assert_near(c[best], 0.0, 1e-6);
    assert_int_equal(arrest_aoa_cost(&s, &p, (arrest_metric_t)7, 0, c), ARREST_ERR_PARAM);
}

static void test_bad_input(void **state)
{
    arrest_pattern_t p;
    arrest_sweep_t s;
    arrest_aoa_result_t res;
    arrest_aoa_config_t cfg = ARREST_AOA_CONFIG_INIT;
    arrest_real_t c[N];
    uint32_t k;
    (void)state;
    arrest_pattern_model(&p);
    arrest_sweep_init(&s);
    assert_int_equal(arrest_aoa_estimate(&s, &p, NULL, &res), ARREST_ERR_EMPTY);
    assert_near(res.aoa_deg, 0.0, 0);
    assert_int_equal(arrest_aoa_cost(&s, &p, ARREST_METRIC_L2SQ, 0, c), ARREST_ERR_EMPTY);
    arrest_sweep_add_bin(&s, 3, -50);
    assert_int_equal(arrest_aoa_estimate(&s, &p, NULL, &res), ARREST_ERR_TOO_FEW);
    assert_int_equal(res.n_valid, 1);
    assert_near(res.aoa_deg, 0.0, 0);
    for (k = 0; k < N; k += 2) {
        arrest_sweep_add_bin(&s, (uint16_t)k, -50);
    }
    assert_int_equal(arrest_aoa_estimate(&s, &p, NULL, &res), ARREST_ERR_FLAT);
    assert_near(res.aoa_deg, 0.0, 0);
    assert_near(res.contrast, 0.0, 0);
    arrest_sweep_add_bin(&s, 8, -40);
    cfg.method = (arrest_aoa_method_t)9;
    assert_int_equal(arrest_aoa_estimate(&s, &p, &cfg, &res), ARREST_ERR_PARAM);
    cfg.method = ARREST_AOA_BASIC;
    cfg.metric = (arrest_metric_t)9;
    assert_int_equal(arrest_aoa_estimate(&s, &p, &cfg, &res), ARREST_ERR_PARAM);
    assert_int_equal(arrest_aoa_estimate(NULL, &p, NULL, &res), ARREST_ERR_NULL);
    assert_int_equal(arrest_aoa_estimate(&s, NULL, NULL, &res), ARREST_ERR_NULL);
    assert_int_equal(arrest_aoa_estimate(&s, &p, NULL, NULL), ARREST_ERR_NULL);
    assert_int_equal(arrest_aoa_estimate(&s, &p, NULL, &res), ARREST_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_noise_free_all_bins_asym),
        cmocka_unit_test(test_noise_free_all_bins_model),
        cmocka_unit_test(test_mirrored_pattern_is_caught),
        cmocka_unit_test(test_noise_free_sparse_exact),
        cmocka_unit_test(test_noisy_clustered_bounds),
        cmocka_unit_test(test_wraparound_cluster),
        cmocka_unit_test(test_circular_blend),
        cmocka_unit_test(test_weighted_near_seam),
        cmocka_unit_test(test_refinement),
        cmocka_unit_test(test_quality_figures),
        cmocka_unit_test(test_cost_curve),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
