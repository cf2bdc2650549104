/* LQG model, predict/update/rotate/control, and the compiled-in gains. */
#include "testutil.h"

static void test_model_eq5(void **state)
{
    arrest_real_t A[3][3], B[3][3];
    (void)state;
    arrest_lqg_model(ARREST_R(4.0), A, B);
    assert_near(A[0][0], 1, 0);
    assert_near(A[0][1], -4, 0);
    assert_near(A[1][1], 1, 0);
    assert_near(A[2][2], 1, 0);
    assert_near(A[1][0] + A[2][0] + A[0][2] + A[1][2] + A[2][1], 0, 0);
    assert_near(B[0][1], -4, 0);
    assert_near(B[1][1], 1, 0);
    assert_near(B[2][2], -1, 0);
    assert_near(B[0][0] + B[1][0] + B[2][0], 0, 0); /* u_1 has no effect */
}

static void test_predict_is_AS_plus_BU(void **state)
{
    arrest_lqg_t q;
    arrest_real_t A[3][3], B[3][3];
    arrest_real_t x0[3] = { ARREST_R(5.0), ARREST_R(0.3), ARREST_R(0.2) };
    double want[3];
    int i, j;
    (void)state;
    assert_int_equal(arrest_lqg_init(&q, ARREST_R(2.0), x0), ARREST_OK);
    q.u[0] = ARREST_R(9.0);
    q.u[1] = ARREST_R(0.1);
    q.u[2] = ARREST_R(0.05);
    arrest_lqg_model(ARREST_R(2.0), A, B);
    for (i = 0; i < 3; i++) {
        want[i] = 0;
        for (j = 0; j < 3; j++) {
            want[i] += (double)A[i][j] * (double)q.x[j] + (double)B[i][j] * (double)q.u[j];
        }
    }
    arrest_lqg_predict(&q);
    for (i = 0; i < 3; i++) {
        assert_near(q.x[i], want[i], 1e-5);
    }
}

static void test_update_rotate_control(void **state)
{
    arrest_lqg_t q;
    arrest_gains_t g;
    arrest_real_t x0[3] = { ARREST_R(5.0), ARREST_R(0.5), ARREST_R(3.0) };
    arrest_real_t obs[3] = { ARREST_R(6.0), ARREST_R(0.2), ARREST_R(-3.0) };
    arrest_real_t turn;
    double inn[3];
    double want[3];
    int i, j;
    (void)state;
    arrest_gains_builtin(ARREST_STRATEGY_PRAGMATIC, &g);
    arrest_lqg_init(&q, g.dt_s, x0);
    inn[0] = 1.0;
    inn[1] = -0.3;
    inn[2] = -6.0 + 2 * 3.14159265358979323846; /* wrapped: -3 is 0.283 rad past +3 */
    for (i = 0; i < 3; i++) {
        want[i] = (double)x0[i];
        for (j = 0; j < 3; j++) {
            want[i] += (double)g.K[i][j] * inn[j];
        }
    }
    want[2] = wrap180(want[2] * 180.0 / 3.14159265358979323846);
    assert_int_equal(arrest_lqg_update(&q, &g, obs), ARREST_OK);
    assert_near(q.x[0], want[0], 1e-5);
    assert_near(q.x[1], want[1], 1e-5);
    assert_near(arrest_rad2deg(q.x[2]), want[2], 1e-3);
    assert_int_equal(arrest_lqg_rotate(&q, &turn), ARREST_OK);
    assert_near(arrest_rad2deg(turn), want[2], 1e-3);
    assert_near(q.x[2], 0.0, 0);
    assert_int_equal(arrest_lqg_control(&q, &g), ARREST_OK);
    for (i = 0; i < 3; i++) {
        double u = 0;
        for (j = 0; j < 3; j++) {
            u -= (double)g.L[i][j] * (double)q.x[j];
        }
        assert_near(q.u[i], u, 1e-5);
    }
    /* a non-finite observation leaves the state untouched */
    {
        arrest_lqg_t before = q;
        obs[1] = (arrest_real_t)NAN;
        assert_int_equal(arrest_lqg_update(&q, &g, obs), ARREST_ERR_NONFINITE);
        assert_memory_equal(&before, &q, sizeof(q));
    }
}

/* Closed forms of the theta row (a = 1, b = -1, c = 1, q = 1): control and filter DAREs give
 * X = (1 + sqrt(1 + 4 r)) / 2 ... with r = 1 the golden ratio, so L_33 = -1/phi and K_33 = 1/phi for
 * Optimistic (Sigma_WW theta = 1); Pragmatic (Sigma_WW theta = 0.1): P = (1 + sqrt(1.4)) / 2,
 * K_33 = P / (P + 0.1). L's first column and row are zero (u_1 has no effect). */
static void test_builtin_gains_closed_forms(void **state)
{
    arrest_gains_t g;
    double phi = (1.0 + sqrt(5.0)) / 2.0;
    double pp = (1.0 + sqrt(1.4)) / 2.0;
    int j;
    (void)state;
    assert_int_equal(arrest_gains_builtin(ARREST_STRATEGY_OPTIMISTIC, &g), ARREST_OK);
    assert_near(g.K[2][2], 1.0 / phi, 1e-6);
    assert_near(g.L[2][2], -1.0 / phi, 1e-6);
    for (j = 0; j < 3; j++) {
        assert_near(g.L[0][j], 0.0, 1e-9);
    }
    assert_near(g.K[0][2] + g.K[2][0] + g.K[1][2] + g.K[2][1], 0.0, 1e-9);
    assert_int_equal(arrest_gains_builtin(ARREST_STRATEGY_PRAGMATIC, &g), ARREST_OK);
    assert_near(g.K[2][2], pp / (pp + 0.1), 1e-6);
    assert_near(g.L[2][2], -1.0 / phi, 1e-6);
    assert_true(g.dt_s > 0 && g.v_f_max_mps > 0 && g.v_l_max_mps > 0);
    assert_int_equal(arrest_gains_builtin(ARREST_STRATEGY_BASELINE, &g), ARREST_ERR_PARAM);
    assert_near(g.K[2][2], 0.0, 0);
    assert_non_null(arrest_gains_builtin_design());
}

static void test_init_bad(void **state)
{
    arrest_lqg_t q;
    arrest_real_t x0[3] = { ARREST_R(1.0), (arrest_real_t)NAN, ARREST_R(0.0) };
    (void)state;
    assert_int_equal(arrest_lqg_init(&q, ARREST_R(0.0), NULL), ARREST_ERR_PARAM);
    assert_int_equal(arrest_lqg_init(&q, ARREST_R(-1.0), NULL), ARREST_ERR_PARAM);
    assert_int_equal(arrest_lqg_init(&q, (arrest_real_t)NAN, NULL), ARREST_ERR_NONFINITE);
    assert_int_equal(arrest_lqg_init(&q, ARREST_R(1.0), x0), ARREST_ERR_NONFINITE);
    assert_int_equal(arrest_lqg_init(NULL, ARREST_R(1.0), NULL), ARREST_ERR_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_model_eq5),
        cmocka_unit_test(test_predict_is_AS_plus_BU),
        cmocka_unit_test(test_update_rotate_control),
        cmocka_unit_test(test_builtin_gains_closed_forms),
        cmocka_unit_test(test_init_bad),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
