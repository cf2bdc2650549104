/* eq. (1) and theta_rel. */
#include "testutil.h"

static void test_roundtrip(void **state)
{
    trng_t r = { 3 };
    int i;
    (void)state;
    for (i = 0; i < 1000; i++) {
        arrest_pose_t f;
        arrest_real_t x, y, xr, yr, xb, yb;
        f.x = (arrest_real_t)(trng_uniform(&r) * 20 - 10);
        f.y = (arrest_real_t)(trng_uniform(&r) * 20 - 10);
        f.theta_rot = (arrest_real_t)(trng_uniform(&r) * 12 - 6);
        xr = (arrest_real_t)(trng_uniform(&r) * 10 - 5);
        yr = (arrest_real_t)(trng_uniform(&r) * 10 - 5);
        arrest_frame_to_global(&f, xr, yr, &x, &y);
        arrest_frame_to_local(&f, x, y, &xb, &yb);
        assert_near(xb, xr, 1e-4);
        assert_near(yb, yr, 1e-4);
    }
}

static void test_known(void **state)
{
    /* a TrackBot at (1, 2) facing +y (theta_rot = 90 deg): a Leader 3 m ahead is at (1, 5) */
    arrest_pose_t f = { ARREST_R(1.0), ARREST_R(2.0), ARREST_R(1.5707963267948966) };
    arrest_real_t x, y, d, th;
    (void)state;
    arrest_frame_to_global(&f, ARREST_R(3.0), ARREST_R(0.0), &x, &y);
    assert_near(x, 1.0, 1e-5);
    assert_near(y, 5.0, 1e-5);
    /* a point to the left of the robot (global -x side) has a positive bearing */
    arrest_frame_to_local(&f, ARREST_R(-1.0), ARREST_R(2.0), &x, &y);
    arrest_frame_polar(x, y, &d, &th);
    assert_near(d, 2.0, 1e-5);
    assert_near(th, 1.5707963267948966, 1e-5);
    /* atan2 keeps the quadrant: behind-left is near +180, behind-right near -180 */
    arrest_frame_polar(ARREST_R(-1.0), ARREST_R(0.01), &d, &th);
    assert_true(th > ARREST_R(3.1));
    arrest_frame_polar(ARREST_R(-1.0), ARREST_R(-0.01), &d, &th);
    assert_true(th < ARREST_R(-3.1));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_roundtrip),
        cmocka_unit_test(test_known),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
