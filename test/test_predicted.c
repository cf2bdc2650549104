/*
 * The loops that take selects on cores that predict branches (ARREST_PREDICTED_BRANCHES, mathx.h)
 * against the loops that skip empty bins, which cores without prediction (Cortex-M3) run: the
 * same sweep means, floor codes and motion-compensated sweeps, bit for bit, on random sweeps with
 * empty bins at random, random motions and timings in both directions. The other code is
 * src/cane/sweep.c and src/cane/motion.c compiled here once more with the switch at 0 and the
 * public names prefixed ref_.
 */
#include "testutil.h"

#include "arrest/arrest.h"

#define ARREST_PREDICTED_BRANCHES 0
#define arrest_sweep_add ref_sweep_add
#define arrest_sweep_add_bin ref_sweep_add_bin
#define arrest_sweep_bin_angle ref_sweep_bin_angle
#define arrest_sweep_bin_of ref_sweep_bin_of
#define arrest_sweep_extrema ref_sweep_extrema
#define arrest_sweep_init ref_sweep_init
#define arrest_sweep_mean ref_sweep_mean
#define arrest_motion_at ref_motion_at
#define arrest_motion_drop_codes ref_motion_drop_codes
#define arrest_motion_mid_time ref_motion_mid_time
#define arrest_motion_nis ref_motion_nis
#define arrest_motion_rewrite ref_motion_rewrite
#include "../src/cane/sweep.c"
#include "../src/cane/motion.c"
#undef arrest_sweep_add
#undef arrest_sweep_add_bin
#undef arrest_sweep_bin_angle
#undef arrest_sweep_bin_of
#undef arrest_sweep_extrema
#undef arrest_sweep_init
#undef arrest_sweep_mean
#undef arrest_motion_at
#undef arrest_motion_drop_codes
#undef arrest_motion_mid_time
#undef arrest_motion_nis
#undef arrest_motion_rewrite

static trng_t rng = { 20261218u };

static uint32_t draw(uint32_t n)
{
    return (uint32_t)((trng_next(&rng) >> 32) % n);
}

static double unit(void)
{
    return (double)(trng_next(&rng) >> 11) * (1.0 / 9007199254740992.0);
}

/* a sweep of random samples, a random share of the bins empty (some with garbage sums) */
static void draw_sweep(arrest_sweep_t *s, uint32_t kind)
{
    uint32_t loss = draw(100);
    uint32_t k;
    arrest_sweep_init(s);
    for (k = 0; k < ARREST_SWEEP_BINS; k++) {
        uint32_t n = kind == 0 ? 1u : kind == 1 ? 1u + draw(2) : 1u + draw(9);
        uint32_t i;
        if (draw(100) < loss) {
            continue;
        }
        for (i = 0; i < n; i++) {
            (void)arrest_sweep_add_bin(s, (uint16_t)k, (int16_t)(-100 + (int)draw(95)));
        }
    }
}

static void test_mean_and_codes(void **state)
{
    static arrest_sweep_t a, b;
    uint32_t n, k;
    long differ = 0;
    (void)state;
    for (n = 0; n < 20000; n++) {
        arrest_real_t ma, mb;
        uint16_t da, db, sa, sb;
        arrest_err_t ea, eb;
        int16_t floor_dbm = (int16_t)(-100 + (int)draw(40));
        int16_t sat_dbm = (int16_t)(-40 + (int)draw(35));
        draw_sweep(&a, n % 3);
        if (n % 4 == 0) {
            for (k = 0; k < ARREST_SWEEP_BINS; k++) {
                a.sum[k] = a.count[k] == 0 ? (int32_t)draw(1000u) - 500 : a.sum[k];
            }
        }
        b = a;
        ea = arrest_sweep_mean(&a, &ma);
        eb = ref_sweep_mean(&b, &mb);
        differ += ea != eb || memcmp(&ma, &mb, sizeof(ma)) != 0;
        ea = arrest_motion_drop_codes(&a, floor_dbm, sat_dbm, &da, &sa);
        eb = ref_motion_drop_codes(&b, floor_dbm, sat_dbm, &db, &sb);
        differ += ea != eb || da != db || sa != sb || memcmp(&a, &b, sizeof(a)) != 0;
    }
    print_message("means and floor codes: %ld of 20000 sweeps differ\n", differ);
    assert_int_equal(differ, 0);
}

static void test_rewrite(void **state)
{
    static arrest_sweep_t a, b;
    static arrest_aoa_work_t wa, wb;
    uint32_t n;
    long differ = 0;
    long moved = 0;
    (void)state;
    for (n = 0; n < 20000; n++) {
        arrest_sweep_timing_t tm;
        arrest_motion_t m;
        uint16_t na = 0, nb = 0;
        arrest_err_t ea, eb;
        arrest_real_t eta = (arrest_real_t)(1.0 + 3.0 * unit());
        arrest_real_t t_ref = (arrest_real_t)unit();
        draw_sweep(&a, n % 3);
        b = a;
        memset(&tm, 0, sizeof(tm));
        tm.t_first_s = (arrest_real_t)(unit() - 0.5);
        tm.step_s = (arrest_real_t)((0.5 + unit()) / ARREST_SWEEP_BINS);
        tm.first_bin = (uint16_t)draw(ARREST_SWEEP_BINS);
        tm.dir = draw(2) ? 1 : -1;
        memset(&m, 0, sizeof(m));
        /* a Leader 0.2 .. 6 m away that may pass close by: bins move by up to half a turn */
        m.x_m = (arrest_real_t)(0.2 + 6.0 * unit());
        m.y_m = (arrest_real_t)(6.0 * (unit() - 0.5));
        m.vx_mps = (arrest_real_t)(8.0 * (unit() - 0.5));
        m.vy_mps = (arrest_real_t)(8.0 * (unit() - 0.5));
        m.t0_s = (arrest_real_t)(unit() - 0.5);
        ea = arrest_motion_rewrite(&a, &tm, &m, eta, t_ref, ARREST_R(0.3), &wa, &na);
        eb = ref_motion_rewrite(&b, &tm, &m, eta, t_ref, ARREST_R(0.3), &wb, &nb);
        differ += ea != ARREST_OK || eb != ARREST_OK || na != nb || memcmp(&a, &b, sizeof(a)) != 0;
        moved += na;
    }
    print_message("motion compensation: %ld of 20000 sweeps differ (%ld bins moved)\n", differ,
                  moved);
    assert_true(moved > 0);
    assert_int_equal(differ, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mean_and_codes),
        cmocka_unit_test(test_rewrite),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
