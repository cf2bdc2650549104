/* Gain patterns: normalisation, the built-in model, resampling, interpolation, bad input. */
#include "testutil.h"

/* patterns live on a 1/256 dB grid (pattern.h): comparisons allow half a grid step */
#define GRID (0.5 / ARREST_PATTERN_Q + 1e-6)

static void test_model(void **state)
{
    arrest_pattern_t p;
    uint32_t j;
    arrest_real_t mx = ARREST_R(-1000.0);
    (void)state;
    assert_int_equal(arrest_pattern_model(&p), ARREST_OK);
    for (j = 0; j < N; j++) {
        mx = p.g_db[j] > mx ? p.g_db[j] : mx;
        assert_true(p.g_db[j] >= ARREST_R(-ARREST_PATTERN_MODEL_FTB_DB));
    }
    assert_near(mx, 0.0, 0);
    assert_near(p.g_db[N / 2], 0.0, 0); /* boresight */
    /* half power at +-HPBW/2 */
    assert_near(arrest_pattern_model_gain(ARREST_R(35.0)), -3.0, 1e-5);
    assert_near(arrest_pattern_model_gain(ARREST_R(-35.0)), -3.0, 1e-5);
    assert_near(arrest_pattern_model_gain(ARREST_R(180.0)), -ARREST_PATTERN_MODEL_FTB_DB, 1e-6);
    /* symmetric model */
    for (j = 1; j < N / 2; j++) {
        assert_near(p.g_db[N / 2 + j], p.g_db[N / 2 - j], 1e-5);
    }
}

static void test_set_normalises(void **state)
{
    arrest_pattern_t p;
    arrest_real_t g[N];
    uint32_t j;
    (void)state;
    for (j = 0; j < N; j++) {
        g[j] = (arrest_real_t)(5.0 + 0.01 * j); /* dBi, peak at the last bin */
    }
    assert_int_equal(arrest_pattern_set(&p, g, N), ARREST_OK);
    assert_near(p.g_db[N - 1], 0.0, 0);
    assert_near(p.g_db[0], -0.01 * (N - 1), GRID);
    assert_int_equal(arrest_pattern_set(&p, g, N - 1), ARREST_ERR_PARAM);
    g[4] = (arrest_real_t)NAN;
    assert_int_equal(arrest_pattern_set(&p, g, N), ARREST_ERR_NONFINITE);
    assert_near(p.g_db[4], 0.0, 0); /* defined state on error */
    assert_int_equal(arrest_pattern_set(&p, NULL, N), ARREST_ERR_NULL);
}

static void test_resample(void **state)
{
    /* a coarse asymmetric pattern given every 10 degrees, linear in angle on each side */
    arrest_real_t a[37];
    arrest_real_t g[37];
    arrest_pattern_t p;
    uint32_t i;
    uint32_t j;
    (void)state;
    for (i = 0; i < 37; i++) {
        a[i] = (arrest_real_t)(-180.0 + 10.0 * i);
        g[i] = (arrest_real_t)(a[i] >= 0 ? -a[i] / 10.0 : a[i] / 20.0); /* peak 0 at boresight */
    }
    assert_int_equal(arrest_pattern_resample(&p, a, g, 37), ARREST_OK);
    for (j = 0; j < N; j++) {
        double x = (double)arrest_sweep_bin_angle(j);
        double want = x >= 0 ? -x / 10.0 : x / 20.0;
        assert_near(p.g_db[j], want, GRID);
    }
    /* interpolation between bins */
    assert_near(arrest_pattern_gain(&p, ARREST_R(0.9)), -0.09, GRID);
    assert_near(arrest_pattern_gain(&p, ARREST_R(-0.9)), -0.045, GRID);
    assert_near(arrest_pattern_gain(&p, ARREST_R(360.9)), -0.09, GRID);
}

static void test_resample_wraps(void **state)
{
    /* points that do not reach +-180: the gap across the back is interpolated on the circle */
    arrest_real_t a[3] = { ARREST_R(-90.0), ARREST_R(0.0), ARREST_R(90.0) };
    arrest_real_t g[3] = { ARREST_R(-10.0), ARREST_R(0.0), ARREST_R(-20.0) };
    arrest_pattern_t p;
    (void)state;
    assert_int_equal(arrest_pattern_resample(&p, a, g, 3), ARREST_OK);
    /* halfway between 90 (-20) and 270 = -90 (-10) is 180: -15 */
    assert_near(p.g_db[0], -15.0, 1e-4);
    assert_near(arrest_pattern_gain(&p, ARREST_R(135.0)), -17.5, 1e-3);
}

static void test_resample_bad(void **state)
{
    arrest_real_t a[3] = { ARREST_R(0.0), ARREST_R(0.0), ARREST_R(10.0) };
    arrest_real_t g[3] = { ARREST_R(0.0), ARREST_R(-1.0), ARREST_R(-2.0) };
    arrest_pattern_t p;
    (void)state;
    assert_int_equal(arrest_pattern_resample(&p, a, g, 3), ARREST_ERR_PARAM);
    assert_int_equal(arrest_pattern_resample(&p, a, g, 1), ARREST_ERR_PARAM);
    a[1] = ARREST_R(181.0);
    assert_int_equal(arrest_pattern_resample(&p, a, g, 3), ARREST_ERR_RANGE);
    a[1] = (arrest_real_t)NAN;
    assert_int_equal(arrest_pattern_resample(&p, a, g, 3), ARREST_ERR_NONFINITE);
    assert_int_equal(arrest_pattern_resample(&p, NULL, g, 3), ARREST_ERR_NULL);
    assert_near(arrest_pattern_gain(NULL, ARREST_R(0.0)), 0.0, 0);
    assert_near(arrest_pattern_mean(NULL), 0.0, 0);
}

static void test_grid_and_tables(void **state)
{
    /* every gain is a multiple of 1/256 dB, the integer tables match it, the floor clips */
    arrest_pattern_t p;
    arrest_real_t g[N];
    uint32_t j;
    int64_t acc = 0;
    (void)state;
    for (j = 0; j < N; j++) {
        g[j] = (arrest_real_t)(-0.37 * j);
    }
    assert_int_equal(arrest_pattern_set(&p, g, N), ARREST_OK);
    for (j = 0; j < N; j++) {
        double want = -0.37 * j;
        if (want < -ARREST_PATTERN_FLOOR_DB) {
            want = -ARREST_PATTERN_FLOOR_DB;
        }
        assert_near(p.g_db[j], want, GRID);
        assert_true((double)p.g_db[j] * ARREST_PATTERN_Q == (double)p.g_q[j]);
        assert_true(p.g2_prefix[j] == acc);
        acc += (int64_t)p.g_q[j] * p.g_q[j];
    }
    assert_true(p.g2_prefix[N] == acc);
    p.g_db[3] = (arrest_real_t)NAN;
    assert_int_equal(arrest_pattern_prepare(&p), ARREST_ERR_NONFINITE);
    assert_int_equal(arrest_pattern_prepare(NULL), ARREST_ERR_NULL);
}

static void test_mean(void **state)
{
    arrest_pattern_t p;
    arrest_real_t g[N];
    uint32_t j;
    (void)state;
    for (j = 0; j < N; j++) {
        g[j] = (arrest_real_t)((j % 2) ? -10.0 : 0.0);
    }
    arrest_pattern_set(&p, g, N);
    assert_near(arrest_pattern_mean(&p), -5.0, 1e-5);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_model),
        cmocka_unit_test(test_set_normalises),
        cmocka_unit_test(test_resample),
        cmocka_unit_test(test_resample_wraps),
        cmocka_unit_test(test_resample_bad),
        cmocka_unit_test(test_grid_and_tables),
        cmocka_unit_test(test_mean),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
