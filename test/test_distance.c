/* Path loss, eq. (6)-(7), pairwise eta (Section VII-A), sweep powers. */
#include "testutil.h"

static void test_inverse(void **state)
{
    arrest_pathloss_t pl = { ARREST_R(-42.0), ARREST_R(2.3), ARREST_R(1.0) };
    double d;
    (void)state;
    for (d = 0.3; d < 40.0; d *= 1.17) {
        arrest_real_t p;
        arrest_real_t back;
        assert_int_equal(arrest_pathloss_power(&pl, (arrest_real_t)d, &p), ARREST_OK);
        assert_near(p, -42.0 - 23.0 * log10(d), 1e-3);
        assert_int_equal(arrest_pathloss_distance(&pl, p, &back), ARREST_OK);
        assert_near(back, d, 1e-4 * d);
    }
    /* 10 eta dB weaker than P_ref is 10 d_ref */
    {
        arrest_real_t dd;
        arrest_pathloss_distance(&pl, ARREST_R(-65.0), &dd);
        assert_near(dd, 10.0, 1e-3);
    }
}

static void test_eta_initial(void **state)
{
    arrest_real_t eta = ARREST_R(7.0);
    (void)state;
    /* eq. (7): (-40 - -64) / (10 log10 10) = 2.4 */
    assert_int_equal(arrest_eta_initial(ARREST_R(-40.0), ARREST_R(-64.0), ARREST_R(10.0), ARREST_R(1.0), &eta),
                     ARREST_OK);
    assert_near(eta, 2.4, 1e-5);
    assert_int_equal(arrest_eta_initial(ARREST_R(-40.0), ARREST_R(-64.0), ARREST_R(1.0), ARREST_R(1.0), &eta),
                     ARREST_ERR_CALIB);
    assert_near(eta, 0.0, 0);
    assert_int_equal(arrest_eta_initial(ARREST_R(-40.0), ARREST_R(-64.0), ARREST_R(0.5), ARREST_R(1.0), &eta),
                     ARREST_ERR_CALIB);
    /* stronger than the reference at a longer distance: no positive eta */
    assert_int_equal(arrest_eta_initial(ARREST_R(-40.0), ARREST_R(-30.0), ARREST_R(3.0), ARREST_R(1.0), &eta),
                     ARREST_ERR_CALIB);
    assert_int_equal(arrest_eta_initial(ARREST_R(-40.0), (arrest_real_t)NAN, ARREST_R(3.0), ARREST_R(1.0), &eta),
                     ARREST_ERR_NONFINITE);
    assert_int_equal(arrest_eta_initial(ARREST_R(-40.0), ARREST_R(-50.0), ARREST_R(3.0), ARREST_R(0.0), &eta),
                     ARREST_ERR_PARAM);
}

static void test_eta_pairwise(void **state)
{
    /* noise-free powers at 1, 2, 4, 8 m (two sweeps at 2 m) with eta 2.7, P_ref -38 */
    arrest_real_t d[5] = { ARREST_R(1.0), ARREST_R(2.0), ARREST_R(2.0), ARREST_R(4.0), ARREST_R(8.0) };
    arrest_real_t p[5];
    arrest_real_t eta;
    arrest_real_t pref;
    int i;
    (void)state;
    for (i = 0; i < 5; i++) {
        p[i] = (arrest_real_t)(-38.0 - 27.0 * log10((double)d[i]));
    }
    /* 10 pairs minus the one at equal distance */
    assert_int_equal(arrest_eta_pairwise(d, p, 5, ARREST_R(1.0), &eta, &pref), 9);
    assert_near(eta, 2.7, 1e-5);
    assert_near(pref, -38.0, 1e-4);
    /* noisy powers: the average of the pairwise estimates, checked against a direct computation */
    {
        trng_t r = { 8 };
        double acc = 0.0;
        int n = 0;
        int j;
        for (i = 0; i < 5; i++) {
            p[i] = (arrest_real_t)(-38.0 - 27.0 * log10((double)d[i]) + trng_normal(&r));
        }
        for (i = 0; i < 5; i++) {
            for (j = i + 1; j < 5; j++) {
                if (d[i] != d[j]) {
                    acc += ((double)p[i] - (double)p[j]) / (10.0 * log10((double)d[j] / (double)d[i]));
                    n++;
                }
            }
        }
        assert_int_equal(arrest_eta_pairwise(d, p, 5, ARREST_R(1.0), &eta, NULL), n);
        assert_near(eta, acc / n, 1e-5);
    }
    /* one distance only: no pair */
    assert_int_equal(arrest_eta_pairwise(d + 1, p + 1, 2, ARREST_R(1.0), &eta, &pref), ARREST_ERR_CALIB);
    assert_near(eta, 0.0, 0);
    d[0] = ARREST_R(-1.0);
    assert_int_equal(arrest_eta_pairwise(d, p, 5, ARREST_R(1.0), &eta, &pref), ARREST_ERR_PARAM);
    d[0] = (arrest_real_t)NAN;
    assert_int_equal(arrest_eta_pairwise(d, p, 5, ARREST_R(1.0), &eta, &pref), ARREST_ERR_NONFINITE);
}

/* Regression: two sweeps 10 um apart gave eta 2,460,436, and a distance of 1e38 m moved P_ref
 * by 41 dB; now pairs closer than ARREST_CALIB_MIN_D_RATIO are skipped, distances beyond
 * ARREST_D_LIMIT_M refused and an eta above ARREST_ETA_MAX is a calibration error. */
static void test_eta_pairwise_bounds(void **state)
{
    arrest_real_t d[3] = { ARREST_R(2.0), ARREST_R(2.00001), ARREST_R(4.0) };
    arrest_real_t p[3] = { ARREST_R(-46.0), ARREST_R(-47.0), ARREST_R(-52.0) };
    arrest_real_t eta;
    (void)state;
    /* the near pair is skipped: the two pairs with the 4 m sweep remain */
    assert_int_equal(arrest_eta_pairwise(d, p, 3, ARREST_R(1.0), &eta, NULL), 2);
    assert_near(eta, 0.5 * (6.0 / (10.0 * log10(2.0)) + 5.0 / (10.0 * log10(4.0 / 2.00001))),
                1e-4);
    /* only the near pair: no information */
    assert_int_equal(arrest_eta_pairwise(d, p, 2, ARREST_R(1.0), &eta, NULL), ARREST_ERR_CALIB);
    /* 5 % apart: skipped too; 10.5 % apart: a pair */
    d[1] = ARREST_R(2.1);
    assert_int_equal(arrest_eta_pairwise(d, p, 2, ARREST_R(1.0), &eta, NULL), ARREST_ERR_CALIB);
    d[1] = ARREST_R(2.21);
    assert_int_equal(arrest_eta_pairwise(d, p, 2, ARREST_R(1.0), &eta, NULL), 1);
    /* eta 23 (a 70 dB drop over a factor 2) is not a path-loss exponent */
    p[1] = ARREST_R(-116.0);
    d[1] = ARREST_R(4.0);
    assert_int_equal(arrest_eta_pairwise(d, p, 2, ARREST_R(1.0), &eta, NULL), ARREST_ERR_CALIB);
    assert_near(eta, 0.0, 0);
    /* distances beyond the tracker's limit */
    d[1] = ARREST_R(1e38);
    assert_int_equal(arrest_eta_pairwise(d, p, 2, ARREST_R(1.0), &eta, NULL), ARREST_ERR_PARAM);
}

static void test_sweep_power(void **state)
{
    /* Sweep from a pattern at P(boresight) = -50: the plain mean is -50 + mean(g) with a full
     * sweep; with the main lobe lost the plain mean is biased low, the compensated one is not. */
    arrest_pattern_t pat;
    arrest_sweep_t s;
    uint8_t keep[N];
    arrest_real_t p;
    double full;
    uint32_t k;
    (void)state;
    test_pattern_asym(&pat);
    synth_sweep(&s, &pat, -50.0, 30.6, 0.0, NULL, NULL);
    assert_int_equal(arrest_distance_power(&s, NULL, ARREST_R(0.0), &p), ARREST_OK);
    full = (double)p;
    assert_near(full, -50.0 + (double)arrest_pattern_mean(&pat), 1e-4);
    assert_int_equal(arrest_distance_power(&s, &pat, ARREST_R(30.6), &p), ARREST_OK);
    assert_near(p, full, 1e-4);
    for (k = 0; k < N; k++) {
        keep[k] = angdiff((double)arrest_sweep_bin_angle(k), 30.6) > 40.0;
    }
    synth_sweep(&s, &pat, -50.0, 30.6, 0.0, keep, NULL);
    assert_int_equal(arrest_distance_power(&s, NULL, ARREST_R(0.0), &p), ARREST_OK);
    assert_true((double)p < full - 1.0);
    assert_int_equal(arrest_distance_power(&s, &pat, ARREST_R(30.6), &p), ARREST_OK);
    assert_near(p, full, 1e-4);
}

static void test_observe(void **state)
{
    /* distance observation inverts the model for a synthetic full sweep at 6 m */
    arrest_pathloss_t pl = { ARREST_R(-40.0), ARREST_R(2.0), ARREST_R(1.0) };
    arrest_pattern_t pat;
    arrest_sweep_t s;
    arrest_real_t d;
    arrest_real_t p;
    double p_bore;
    (void)state;
    arrest_pattern_model(&pat);
    /* P_ref is the sweep average at 1 m: boresight power = P(d) - mean(g) */
    p_bore = -40.0 - 20.0 * log10(6.0) - (double)arrest_pattern_mean(&pat);
    synth_sweep(&s, &pat, p_bore, -100.8, 0.0, NULL, NULL);
    assert_int_equal(arrest_distance_observe(&pl, &s, NULL, ARREST_R(0.0), &d, &p), ARREST_OK);
    assert_near(d, 6.0, 6.0 * 0.06); /* integer RSSI rounding: +-0.5 dB is +-6% at eta 2 */
    arrest_sweep_init(&s);
    assert_int_equal(arrest_distance_observe(&pl, &s, NULL, ARREST_R(0.0), &d, &p), ARREST_ERR_EMPTY);
    assert_near(d, 0.0, 0);
    pl.eta = ARREST_R(0.0);
    synth_sweep(&s, &pat, p_bore, 0.0, 0.0, NULL, NULL);
    assert_int_equal(arrest_distance_observe(&pl, &s, NULL, ARREST_R(0.0), &d, &p), ARREST_ERR_PARAM);
    assert_int_equal(arrest_distance_power(&s, &pat, (arrest_real_t)NAN, &p), ARREST_ERR_NONFINITE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_inverse),
        cmocka_unit_test(test_eta_initial),
        cmocka_unit_test(test_eta_pairwise),
        cmocka_unit_test(test_eta_pairwise_bounds),
        cmocka_unit_test(test_sweep_power),
        cmocka_unit_test(test_observe),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
