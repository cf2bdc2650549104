/*
 * arrest-emulate's screened approximations (sim/emu_fastmath.h): the error bounds that the
 * emulator's margins assume, measured against libm, and the screened bins and the snapshot's bins
 * against the direct computation with libm, on random geometry and on bearings placed on the
 * rounding steps.
 */
#include "testutil.h"

#include "emu_fastmath.h"
#include "synth_rng.h"

#define NBINS ARREST_SWEEP_BINS
#define PI_D 3.14159265358979323846

/* a scale spread over 10^-3 .. 10^3 */
static double draw_scale(synth_rng_t *r)
{
    return pow(10.0, -3.0 + 6.0 * synth_rng_uniform(r));
}

static void test_atan2_bound(void **state)
{
    synth_rng_t r;
    double worst = 0.0;
    long i;
    (void)state;
    synth_rng_seed(&r, 20261218, 1);
    for (i = 0; i < 2000000; i++) {
        double s = draw_scale(&r);
        double x = s * (2.0 * synth_rng_uniform(&r) - 1.0);
        double y = s * (2.0 * synth_rng_uniform(&r) - 1.0);
        double e = fabs(emu_atan2_approx(y, x) - atan2(y, x));
        worst = e > worst ? e : worst;
    }
    /* the axes and diagonals, where the octant logic switches */
    assert_true(fabs(emu_atan2_approx(0.0, 1.0)) <= EMU_ATAN2_ERR);
    assert_true(fabs(emu_atan2_approx(1.0, 0.0) - PI_D / 2.0) <= EMU_ATAN2_ERR);
    assert_true(fabs(emu_atan2_approx(-1.0, -1.0) + 3.0 * PI_D / 4.0) <= EMU_ATAN2_ERR);
    assert_true(fabs(emu_atan2_approx(1.0, -1e-300) - PI_D / 2.0) <= EMU_ATAN2_ERR);
    assert_true(isnan(emu_atan2_approx(0.0, 0.0)));
    print_message("atan2: max error %.3g rad over 2e6 points (bound %.3g)\n", worst,
                  EMU_ATAN2_ERR);
    assert_true(worst <= EMU_ATAN2_ERR);
}

static void test_log10_bound(void **state)
{
    synth_rng_t r;
    double worst = 0.0;
    long i;
    (void)state;
    synth_rng_seed(&r, 20261218, 2);
    for (i = 0; i < 2000000; i++) {
        double y = pow(10.0, -6.0 + 12.0 * synth_rng_uniform(&r));
        double ex = log10(y);
        double e = fabs(emu_log10_approx(y) - ex) / (fabs(ex) > 1.0 ? fabs(ex) : 1.0);
        worst = e > worst ? e : worst;
    }
    assert_true(fabs(emu_log10_approx(1.0)) <= EMU_LOG10_ERR);
    assert_true(fabs(emu_log10_approx(1.4142135623730951) - log10(1.4142135623730951)) <=
                EMU_LOG10_ERR);
    assert_true(isnan(emu_log10_approx(0.0)));
    assert_true(isnan(emu_log10_approx(-1.0)));
    assert_true(isnan(emu_log10_approx(INFINITY)));
    assert_true(isnan(emu_log10_approx(NAN)));
    print_message("log10: max relative error %.3g over 2e6 points (bound %.3g)\n", worst,
                  EMU_LOG10_ERR);
    assert_true(worst <= EMU_LOG10_ERR);
}

/* the bin with libm's bearing, as the emulator computed it before the screen */
static int bin_libm(double yr, double xr, int k)
{
    double q;
    return emu_rel_bin(synth_wrap_deg(atan2(yr, xr) / (PI_D / 180.0)), k, &q);
}

static void test_rel_bin_xy(void **state)
{
    synth_rng_t r;
    long i;
    long wrong = 0;
    long near_step = 0;
    (void)state;
    synth_rng_seed(&r, 20261218, 3);
    for (i = 0; i < 1000000; i++) {
        double s = draw_scale(&r);
        int k = (int)(synth_rng_uniform(&r) * NBINS);
        double a;
        double x, y;
        if (i % 2 == 0) {
            a = 2.0 * PI_D * synth_rng_uniform(&r);
        } else {
            /* on a rounding step of bin k's relative angle, give or take a few ulps */
            int j = (int)(synth_rng_uniform(&r) * NBINS);
            double step = 360.0 / (double)NBINS;
            a = (-180.0 + ((double)j + 0.5) * step + (double)k * step) * (PI_D / 180.0);
            a += (synth_rng_uniform(&r) - 0.5) * 1e-14;
            near_step++;
        }
        x = s * cos(a);
        y = s * sin(a);
        wrong += emu_rel_bin_xy(y, x, k) != bin_libm(y, x, k);
    }
    assert_int_equal(emu_rel_bin_xy(0.0, 0.0, 7), bin_libm(0.0, 0.0, 7));
    assert_int_equal(emu_rel_bin_xy(-0.0, -1.0, 3), bin_libm(-0.0, -1.0, 3));
    print_message("screened bins: %ld of 1e6 differ (%ld placed on a step)\n", wrong, near_step);
    assert_int_equal(wrong, 0);
}

static void test_snapshot_bins(void **state)
{
    synth_rng_t r;
    long i;
    long wrong = 0;
    (void)state;
    synth_rng_seed(&r, 20261218, 4);
    for (i = 0; i < 40000; i++) {
        int rb[NBINS];
        double beta;
        int k;
        if (i % 2 == 0) {
            beta = -180.0 + 360.0 * synth_rng_uniform(&r);
        } else {
            int j = (int)(synth_rng_uniform(&r) * NBINS);
            beta = -180.0 + ((double)j + 0.5) * (360.0 / (double)NBINS);
            beta += (synth_rng_uniform(&r) - 0.5) * 1e-12 * (double)(i % 7);
            beta = synth_wrap_deg(beta);
        }
        emu_rel_bins_snapshot(beta, rb);
        for (k = 0; k < NBINS; k++) {
            double q;
            wrong += rb[k] != emu_rel_bin(beta, k, &q);
        }
    }
    print_message("snapshot bins: %ld of 8e6 differ\n", wrong);
    assert_int_equal(wrong, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_atan2_bound),
        cmocka_unit_test(test_log10_bound),
        cmocka_unit_test(test_rel_bin_xy),
        cmocka_unit_test(test_snapshot_bins),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
