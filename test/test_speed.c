/* Speed observations, eq. (12) and (13), against values computed by hand (Python's math module,
 * the expressions of the paper typed independently: see the comment at each value). */
#include "testutil.h"

#if ARREST_REAL_IS_DOUBLE
#define TOL 1e-12
#else
#define TOL 2e-6
#endif

static void test_optimistic(void **state)
{
    arrest_speed_obs_t o;
    (void)state;
    /* 0.8 - (5 - 4.5 cos 0.3) / 1 */
    assert_int_equal(arrest_speed_optimistic(ARREST_R(5.0), ARREST_R(0.3), ARREST_R(4.5), ARREST_R(0.8),
                                             ARREST_R(1.0), &o), ARREST_OK);
    assert_near(o.v_rel_mps, 0.09901420106522729, TOL);
    assert_near(o.v_l_next_mps, 0.0, 0);
    /* static Leader straight ahead, TrackBot closed 1 m in 2 s as predicted: observation = prior */
    assert_int_equal(arrest_speed_optimistic(ARREST_R(4.0), ARREST_R(0.0), ARREST_R(4.0), ARREST_R(0.5),
                                             ARREST_R(2.0), &o), ARREST_OK);
    assert_near(o.v_rel_mps, 0.5, TOL);
}

static void test_pragmatic(void **state)
{
    arrest_speed_obs_t o;
    (void)state;
    /* v1 = 5 cos .3 - 3, v2 = 5 sin .3, vL = hypot / 2, thv = atan2(v2, v1) - .3 */
    assert_int_equal(arrest_speed_pragmatic(ARREST_R(5.0), ARREST_R(0.3), ARREST_R(3.0), ARREST_R(1.0),
                                            ARREST_R(2.0), &o), ARREST_OK);
    assert_near(o.v_l_mps, 1.1554117584471584, TOL);
    assert_near(o.theta_v_rad, 0.39375168909444164, TOL);
    assert_near(o.v_l_next_mps, 1.066995266311591, TOL);
    assert_near(o.v_rel_mps, -0.06699526631159092, TOL);
    /* third quadrant: atan2 keeps it (arctan(v2/v1) would not) */
    assert_int_equal(arrest_speed_pragmatic(ARREST_R(2.0), ARREST_R(-2.5), ARREST_R(1.0), ARREST_R(0.2),
                                            ARREST_R(1.0), &o), ARREST_OK);
    assert_near(o.v_l_mps, 2.8643628370350944, TOL);
    assert_near(o.theta_v_rad, -0.21048811589820327, TOL);
    assert_near(o.v_l_next_mps, 2.8011436155469336, TOL);
    assert_near(o.v_rel_mps, -2.6011436155469334, TOL);
}

static void test_pragmatic_geometry(void **state)
{
    arrest_speed_obs_t o;
    (void)state;
    /* Leader walks away along the line of sight at 0.5 m/s, TrackBot static */
    arrest_speed_pragmatic(ARREST_R(4.5), ARREST_R(0.0), ARREST_R(4.0), ARREST_R(0.0), ARREST_R(1.0), &o);
    assert_near(o.v_l_next_mps, 0.5, TOL);
    assert_near(o.v_rel_mps, -0.5, TOL);
    /* Leader crosses perpendicular to the line of sight: its radial speed is small */
    arrest_speed_pragmatic((arrest_real_t)hypot(4.0, 1.0), (arrest_real_t)atan2(1.0, 4.0), ARREST_R(4.0),
                           ARREST_R(0.0), ARREST_R(1.0), &o);
    assert_near(o.v_l_mps, 1.0, 1e-5);
    assert_near(o.v_l_next_mps, 1.0 * sin(atan2(1.0, 4.0)), 1e-5);
    /* no displacement: atan2(0, 0) = 0, speed 0, no NaN */
    arrest_speed_pragmatic(ARREST_R(3.0), ARREST_R(0.0), ARREST_R(3.0), ARREST_R(0.4), ARREST_R(1.0), &o);
    assert_near(o.v_l_mps, 0.0, 0);
    assert_near(o.v_rel_mps, 0.4, TOL);
    /* the xy form with y_e = 0 is eq. (13) */
    {
        arrest_speed_obs_t a;
        arrest_speed_obs_t b;
        arrest_speed_pragmatic(ARREST_R(5.0), ARREST_R(0.3), ARREST_R(3.0), ARREST_R(1.0), ARREST_R(2.0), &a);
        arrest_speed_pragmatic_xy(ARREST_R(5.0), ARREST_R(0.3), ARREST_R(3.0), ARREST_R(0.0), ARREST_R(1.0),
                                  ARREST_R(2.0), &b);
        assert_memory_equal(&a, &b, sizeof(a));
    }
}

static void test_bad_input(void **state)
{
    arrest_speed_obs_t o;
    (void)state;
    assert_int_equal(arrest_speed_optimistic(ARREST_R(1.0), ARREST_R(0.0), ARREST_R(1.0), ARREST_R(0.0),
                                             ARREST_R(0.0), &o), ARREST_ERR_PARAM);
    assert_int_equal(arrest_speed_pragmatic(ARREST_R(1.0), ARREST_R(0.0), ARREST_R(1.0), ARREST_R(0.0),
                                            ARREST_R(-1.0), &o), ARREST_ERR_PARAM);
    assert_int_equal(arrest_speed_pragmatic((arrest_real_t)NAN, ARREST_R(0.0), ARREST_R(1.0), ARREST_R(0.0),
                                            ARREST_R(1.0), &o), ARREST_ERR_NONFINITE);
    assert_near(o.v_rel_mps, 0.0, 0);
    assert_int_equal(arrest_speed_optimistic(ARREST_R(1.0), (arrest_real_t)INFINITY, ARREST_R(1.0),
                                             ARREST_R(0.0), ARREST_R(1.0), &o), ARREST_ERR_NONFINITE);
    assert_int_equal(arrest_speed_optimistic(ARREST_R(1.0), ARREST_R(0.0), ARREST_R(1.0), ARREST_R(0.0),
                                             ARREST_R(1.0), NULL), ARREST_ERR_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_optimistic),
        cmocka_unit_test(test_pragmatic),
        cmocka_unit_test(test_pragmatic_geometry),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
