/* Error strings and angle wrapping. */
#include "testutil.h"

static void test_strerror_all_named(void **state)
{
    arrest_err_t e;
    (void)state;
    for (e = ARREST_ERR_STATE; e <= ARREST_OK; e++) {
        const char *s = arrest_strerror(e);
        assert_non_null(s);
        assert_true(strncmp(s, "ARREST_", 7) == 0);
    }
    assert_string_equal(arrest_strerror(-999), "unknown error");
    assert_string_equal(arrest_strerror(5), "unknown error");
}

static void test_wrap_deg(void **state)
{
    (void)state;
    assert_near(arrest_wrap_deg(ARREST_R(180.0)), -180.0, 0);
    assert_near(arrest_wrap_deg(ARREST_R(-180.0)), -180.0, 0);
    assert_near(arrest_wrap_deg(ARREST_R(0.0)), 0.0, 0);
    assert_near(arrest_wrap_deg(ARREST_R(540.0)), -180.0, 0);
    assert_near(arrest_wrap_deg(ARREST_R(-190.0)), 170.0, 1e-4);
    assert_near(arrest_wrap_deg(ARREST_R(359.0)), -1.0, 1e-4);
    assert_near(arrest_wrap_deg(ARREST_R(-721.5)), -1.5, 1e-4);
    /* always inside [-180, 180) */
    {
        double a;
        for (a = -1000.0; a < 1000.0; a += 0.37) {
            arrest_real_t w = arrest_wrap_deg((arrest_real_t)a);
            assert_true(w >= ARREST_R(-180.0) && w < ARREST_R(180.0));
            assert_near(angdiff((double)w, a), 0.0, 1e-3);
        }
    }
}

static void test_wrap_rad(void **state)
{
    (void)state;
    assert_near(arrest_wrap_rad(ARREST_PI), -ARREST_PI, 1e-6);
    assert_near(arrest_wrap_rad(ARREST_R(7.0)), 7.0 - 2.0 * 3.14159265358979, 1e-5);
    assert_near(arrest_rad2deg(arrest_deg2rad(ARREST_R(37.5))), 37.5, 1e-4);
}

static void test_isfinite(void **state)
{
    (void)state;
    assert_true(arrest_isfinite(ARREST_R(1.0)));
    assert_false(arrest_isfinite((arrest_real_t)NAN));
    assert_false(arrest_isfinite((arrest_real_t)INFINITY));
    assert_false(arrest_isfinite((arrest_real_t)-INFINITY));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_strerror_all_named),
        cmocka_unit_test(test_wrap_deg),
        cmocka_unit_test(test_wrap_rad),
        cmocka_unit_test(test_isfinite),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
