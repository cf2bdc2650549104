/*
 * arrest-emulate's concurrent-scan stages (sim/emu_scan.h): the geometry, the path loss and the
 * floors of a revolution's bins, by the AVX2 code (where the CPU has it) and by the portable
 * loops, against the per-bin computation they replace: the robots' positions at each bin's step,
 * relative_xy(), sqrt and emu_rel_bin_xy(); emu_log10_approx(); emu_floor(); the sweep's sums and
 * counts as the emulator filled them bin by bin. Random revolutions,
 * robots that meet, bearings placed on the rounding steps, sums on integers.
 */
#include "testutil.h"

#include "emu_fastmath.h"
#include "emu_scan.h"
#include "synth_rng.h"

#define NBINS ARREST_SWEEP_BINS
#define PI_D 3.14159265358979323846

/* the per-bin computation of a concurrent scan's geometry (run_geometry() before the stages) */
static void geometry_ref(const emu_scan_geo_t *g, double *dk, int *rb)
{
    int k;
    for (k = 0; k < NBINS; k++) {
        int j = g->odd ? (NBINS - k) % NBINS : k;
        double tau = ((double)j + 0.5) / (double)NBINS * g->dt_s;
        double fx = g->f0x;
        double fy = g->f0y;
        double lx = g->l0x;
        double ly = g->l0y;
        double dx, dy, xr, yr;
        fx += g->f0v * tau * g->cf;
        fy += g->f0v * tau * g->sf;
        lx += g->l0v * tau * g->cl;
        ly += g->l0v * tau * g->sl;
        dx = lx - fx;
        dy = ly - fy;
        xr = g->cf * dx + g->sf * dy;
        yr = -g->sf * dx + g->cf * dy;
        dk[k] = sqrt(xr * xr + yr * yr);
        rb[k] = emu_rel_bin_xy(yr, xr, k);
    }
}

/* a revolution: random, or one whose bin `on` sees the Leader on a rounding step */
static void draw_geo(synth_rng_t *r, int kind, emu_scan_geo_t *g)
{
    double hf = 2.0 * PI_D * synth_rng_uniform(r);
    double hl = 2.0 * PI_D * synth_rng_uniform(r);
    double d = pow(10.0, -2.0 + 3.0 * synth_rng_uniform(r));
    double a = 2.0 * PI_D * synth_rng_uniform(r);
    memset(g, 0, sizeof(*g));
    g->cf = cos(hf);
    g->sf = sin(hf);
    g->cl = cos(hl);
    g->sl = sin(hl);
    g->dt_s = 0.5 + synth_rng_uniform(r);
    g->odd = synth_rng_uniform(r) < 0.5;
    g->f0x = 10.0 * (synth_rng_uniform(r) - 0.5);
    g->f0y = 10.0 * (synth_rng_uniform(r) - 0.5);
    g->f0v = 3.0 * synth_rng_uniform(r);
    g->l0v = 5.0 * synth_rng_uniform(r);
    if (kind == 1) {
        /* standing robots, the Leader on bin on's rounding step, give or take a few ulps */
        int on = (int)(synth_rng_uniform(r) * NBINS);
        int j = (int)(synth_rng_uniform(r) * NBINS);
        double step = 360.0 / (double)NBINS;
        double rel = (-180.0 + ((double)j + 0.5) * step + (double)on * step) * (PI_D / 180.0);
        rel += (synth_rng_uniform(r) - 0.5) * 1e-14;
        a = hf + rel;
        g->f0v = 0.0;
        g->l0v = 0.0;
    }
    g->l0x = g->f0x + d * cos(a);
    g->l0y = g->f0y + d * sin(a);
    if (kind == 2) {
        /* they meet at the middle of the revolution: one bin at distance 0 (NaN bearing) */
        double tm = ((double)(NBINS / 2) + 0.5) / (double)NBINS * g->dt_s;
        g->l0v = 0.0;
        g->odd = 0;
        g->l0x = g->f0x + g->f0v * tm * g->cf;
        g->l0y = g->f0y + g->f0v * tm * g->sf;
    }
}

static void test_geometry(void **state)
{
    synth_rng_t r;
    long i;
    long wrong[2] = { 0, 0 };
    int pass;
    (void)state;
    synth_rng_seed(&r, 20261218, 11);
    for (i = 0; i < 30000; i++) {
        emu_scan_geo_t g;
        double dk0[NBINS], dk[NBINS];
        int rb0[NBINS], rb[NBINS];
        int k;
        draw_geo(&r, (int)(i % 3), &g);
        geometry_ref(&g, dk0, rb0);
        for (pass = 0; pass < 2; pass++) {
            emu_scan_select(pass == 0);
            emu_scan_geometry(&g, dk, rb);
            for (k = 0; k < NBINS; k++) {
                int same_d = memcmp(&dk[k], &dk0[k], sizeof(double)) == 0;
                wrong[pass] += !same_d || rb[k] != rb0[k];
            }
        }
    }
    print_message("geometry: %ld (portable) and %ld (%s) of 6e6 bins differ from the per-bin "
                  "computation\n",
                  wrong[0], wrong[1], emu_scan_simd() ? "AVX2" : "portable again, no AVX2 here");
    assert_int_equal(wrong[0], 0);
    assert_int_equal(wrong[1], 0);
}

static void test_pathloss(void **state)
{
    synth_rng_t r;
    long i;
    long wrong[2] = { 0, 0 };
    int pass;
    (void)state;
    synth_rng_seed(&r, 20261218, 12);
    for (i = 0; i < 20000; i++) {
        double ratio[NBINS], lp[NBINS];
        double eta10 = 10.0 * (0.5 + 4.0 * synth_rng_uniform(&r));
        int k;
        for (k = 0; k < NBINS; k++) {
            ratio[k] = pow(10.0, -4.0 + 8.0 * synth_rng_uniform(&r));
        }
        /* exactly 1, powers of two, the fold at sqrt 2, and what has no logarithm */
        ratio[0] = 1.0;
        ratio[1] = 0.25;
        ratio[2] = 1.4142135623730951;
        ratio[3] = nextafter(1.4142135623730951, 2.0);
        ratio[4] = i % 2 ? 0.0 : -1.0;
        ratio[5] = i % 2 ? NAN : INFINITY;
        ratio[6] = 1e-310;
        for (pass = 0; pass < 2; pass++) {
            emu_scan_select(pass == 0);
            emu_scan_pathloss(ratio, eta10, lp);
            for (k = 0; k < NBINS; k++) {
                double ref = eta10 * emu_log10_approx(ratio[k]);
                wrong[pass] += isnan(ref) ? !isnan(lp[k]) : memcmp(&ref, &lp[k], sizeof(ref)) != 0;
            }
        }
    }
    print_message("path loss: %ld and %ld of 4e6 bins differ from emu_log10_approx()\n", wrong[0],
                  wrong[1]);
    assert_int_equal(wrong[0], 0);
    assert_int_equal(wrong[1], 0);
}

static void test_floor(void **state)
{
    synth_rng_t r;
    long i;
    long wrong[2] = { 0, 0 };
    long redo_seen = 0;
    int pass;
    (void)state;
    synth_rng_seed(&r, 20261218, 13);
    for (i = 0; i < 20000; i++) {
        int sv[NBINS], rssi[2][NBINS];
        unsigned char ok[NBINS], valid[2][NBINS], redo[2][NBINS];
        double lp[NBINS], z[NBINS];
        double sigma = i % 50 == 0 ? 1e12 : 2.0 * synth_rng_uniform(&r);
        double sens = -97.0, sat = -10.0;
        int k;
        for (k = 0; k < NBINS; k++) {
            sv[k] = -100 + (int)(95.0 * synth_rng_uniform(&r));
            ok[k] = synth_rng_uniform(&r) < 0.8;
            z[k] = synth_rng_normal(&r);
            lp[k] = 40.0 * (synth_rng_uniform(&r) - 0.3);
            if (k % 5 == 0) {
                /* a sum within a hair of an integer: the floor is not certain */
                lp[k] = (double)sv[k] + sigma * z[k] + 0.5 - (double)(-60 + k % 7) +
                        (synth_rng_uniform(&r) - 0.5) * 4e-6;
            }
        }
        for (pass = 0; pass < 2; pass++) {
            int nredo = 0;
            int got;
            emu_scan_select(pass == 0);
            got = emu_scan_floor(sv, ok, lp, z, sigma, sens, sat, rssi[pass], valid[pass],
                                 redo[pass]);
            for (k = 0; k < NBINS; k++) {
                nredo += redo[pass][k];
            }
            wrong[pass] += got != nredo;
            for (k = 0; k < NBINS; k++) {
                double s = (double)sv[k] - lp[k] + sigma * z[k] + 0.5;
                double fl = emu_floor(s);
                double f = s - fl;
                int sure = fabs(s) < 1e9 && f >= EMU_FLOOR_MARGIN && f <= 1.0 - EMU_FLOOR_MARGIN;
                int v = ok[k] && !(fl < sens);
                int want_redo = ok[k] && !sure;
                wrong[pass] += redo[pass][k] != want_redo;
                if (!want_redo) {
                    wrong[pass] += valid[pass][k] != v ||
                                   rssi[pass][k] != (v ? (int)(fl > sat ? sat : fl) : 0);
                }
                redo_seen += pass == 0 && want_redo;
            }
        }
        wrong[1] += memcmp(rssi[0], rssi[1], sizeof(rssi[0])) != 0 ||
                    memcmp(valid[0], valid[1], sizeof(valid[0])) != 0;
    }
    print_message("floors: %ld and %ld of 4e6 bins differ from emu_floor() (%ld not certain)\n",
                  wrong[0], wrong[1], redo_seen);
    assert_true(redo_seen > 0);
    assert_int_equal(wrong[0], 0);
    assert_int_equal(wrong[1], 0);
}

static void test_fill(void **state)
{
    synth_rng_t r;
    long i;
    long wrong[2] = { 0, 0 };
    int pass;
    (void)state;
    synth_rng_seed(&r, 20261218, 14);
    for (i = 0; i < 20000; i++) {
        int rssi[NBINS];
        unsigned char valid[NBINS];
        int32_t sum[NBINS];
        uint16_t count[NBINS];
        int lo = -128 + (int)(20.0 * synth_rng_uniform(&r));
        int hi = 127 - (int)(20.0 * synth_rng_uniform(&r));
        int k;
        for (k = 0; k < NBINS; k++) {
            rssi[k] = -200 + (int)(400.0 * synth_rng_uniform(&r));
            valid[k] = synth_rng_uniform(&r) < 0.7;
        }
        for (pass = 0; pass < 2; pass++) {
            int nv = 0;
            int got;
            emu_scan_select(pass == 0);
            memset(sum, 0x55, sizeof(sum));
            memset(count, 0x55, sizeof(count));
            got = emu_scan_fill(rssi, valid, lo, hi, sum, count);
            for (k = 0; k < NBINS; k++) {
                int v = rssi[k] < lo ? lo : (rssi[k] > hi ? hi : rssi[k]);
                wrong[pass] += sum[k] != (valid[k] ? v : 0) || count[k] != valid[k];
                nv += valid[k];
            }
            wrong[pass] += got != nv;
        }
    }
    print_message("sums and counts: %ld and %ld of 4e6 bins differ\n", wrong[0], wrong[1]);
    assert_int_equal(wrong[0], 0);
    assert_int_equal(wrong[1], 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_geometry),
        cmocka_unit_test(test_pathloss),
        cmocka_unit_test(test_floor),
        cmocka_unit_test(test_fill),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
