/*
 * The loops that take selects on cores that predict branches (ARREST_PREDICTED_BRANCHES, mathx.h)
 * against the loops that skip empty bins, which cores without prediction (Cortex-M3) run: the
 * same sweep means, floor codes and motion-compensated sweeps, bit for bit, on random sweeps with
 * empty bins at random, random motions and timings in both directions. The other code is
 * src/cane/sweep.c and src/cane/motion.c compiled here once more with the switch at 0 and the
 * public names prefixed ref_. And the AVX2 means and clusters of sweeps with gaps and several
 * samples a bin against the portable code's arithmetic.
 */
#include "testutil.h"

#include "arrest/arrest.h"
#include "../src/cane/aoa_simd.h"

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
        /* kind 3: 1, 2, 4 or 8 samples a bin (the Cortex-M3's integer mean takes them) */
        uint32_t n = kind == 0   ? 1u
                     : kind == 1 ? 1u + draw(2)
                     : kind == 2 ? 1u + draw(9)
                                 : 1u << draw(4);
        uint32_t i;
        if (draw(100) < loss && !(kind == 3 && loss % 3 == 0)) {
            continue;
        }
        for (i = 0; i < n; i++) {
            /* one sweep in five of either sign (the means' sum then changes sign too) */
            int v = loss % 5 == 0 ? -60 + (int)draw(121) : -100 + (int)draw(95);
            (void)arrest_sweep_add_bin(s, (uint16_t)k, (int16_t)v);
        }
        if (kind == 3 && loss % 3 == 0) {
            /* one in three of kind 3 with sums set beyond any RSSI, every bin valid: the
             * integer mean's bound decides */
            s->sum[k] = (int32_t)s->count[k] * (16000 + (int32_t)draw(16000)) +
                        (int32_t)draw(s->count[k] + 1u);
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
        draw_sweep(&a, n % 4);
        if (n % 4 == 0) {
            for (k = 0; k < ARREST_SWEEP_BINS; k++) {
                a.sum[k] = a.count[k] == 0 ? (int32_t)draw(1000u) - 500 : a.sum[k];
            }
        }
        if (n % 7 == 0) {
            /* a caller's sweep with one sum far beyond any RSSI (no overflow on either path) */
            k = draw(ARREST_SWEEP_BINS);
            a.sum[k] = a.count[k] != 0 ? (int32_t)(draw(2u) ? 1 : -1) * (1 << 30) : a.sum[k];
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
        uint32_t k;
        draw_sweep(&a, n % 4);
        for (k = 0; k < ARREST_SWEEP_BINS && n % 4 == 0; k++) {
            /* an empty bin's sum must not count */
            a.sum[k] = a.count[k] == 0 ? (int32_t)draw(1000u) - 500 : a.sum[k];
        }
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

#if ARREST_AOA_X86
/* arrest_aoa_clusters_avx2() against the bins' means and the circular walk of the portable code,
 * on sweeps with gaps whose bins hold one or many samples (the counts of a motion-compensated
 * sweep, and counts of 256 k with odd sums: means halfway between two 1/128 dB steps) */
static void test_clusters_avx2(void **state)
{
    static const uint16_t counts[] = { 1, 1, 1, 2, 3, 256, 512, 768, 1000, 65535 };
    static arrest_sweep_t sw;
    uint32_t n;
    long differ = 0;
    long ties = 0;
    (void)state;
    if (arrest_aoa_simd(ARREST_SIMD_AUTO) < ARREST_SIMD_AVX2) {
        skip();
    }
    for (n = 0; n < 20000; n++) {
        int32_t q7[ARREST_SWEEP_BINS];
        int32_t want[ARREST_SWEEP_BINS];
        bin_t st[ARREST_SWEEP_BINS], ln[ARREST_SWEEP_BINS];
        uint32_t wst[ARREST_SWEEP_BINS], wln[ARREST_SWEEP_BINS];
        int32_t qmin = 0, qmax = 0, wmin = INT32_MAX, wmax = INT32_MIN;
        uint32_t ncl = 0, wn = 0, k, start;
        uint32_t loss = 5 + draw(80);
        memset(&sw, 0, sizeof(sw));
        for (k = 0; k < ARREST_SWEEP_BINS; k++) {
            if (draw(100) < loss) {
                continue;
            }
            sw.count[k] = counts[draw(sizeof(counts) / sizeof(counts[0]))];
            sw.sum[k] = (int32_t)sw.count[k] * (-100 + (int32_t)draw(60)) + (int32_t)draw(64) - 32;
            sw.n_valid++;
        }
        if (sw.n_valid == 0 || sw.n_valid == ARREST_SWEEP_BINS) {
            continue;
        }
        for (k = 0; k < ARREST_SWEEP_BINS; k++) {
            int32_t num = 256 * sw.sum[k];
            int32_t den = 2 * (int32_t)sw.count[k];
            if (sw.count[k] == 0) {
                continue;
            }
            want[k] = num >= 0 ? (num + den / 2) / den : -((-num + den / 2) / den);
            ties += den > 2 && num % den != 0 && (2 * (num % den)) % den == 0;
            wmin = want[k] < wmin ? want[k] : wmin;
            wmax = want[k] > wmax ? want[k] : wmax;
        }
        /* the walk: from the first bin that starts a cluster, around the circle */
        for (start = 0; start < ARREST_SWEEP_BINS; start++) {
            if (sw.count[start] > 0 &&
                sw.count[(start + ARREST_SWEEP_BINS - 1) % ARREST_SWEEP_BINS] == 0) {
                break;
            }
        }
        for (k = 0; k < ARREST_SWEEP_BINS; k++) {
            uint32_t i = (start + k) % ARREST_SWEEP_BINS;
            uint32_t p = (i + ARREST_SWEEP_BINS - 1) % ARREST_SWEEP_BINS;
            if (sw.count[i] > 0 && (k == 0 || sw.count[p] == 0)) {
                wst[wn] = i;
                wln[wn++] = 0;
            }
            if (sw.count[i] > 0) {
                wln[wn - 1]++;
            }
        }
        if (!arrest_aoa_clusters_avx2(sw.sum, sw.count, q7, &qmin, &qmax, st, ln, &ncl)) {
            differ++;
            continue;
        }
        differ += qmin != wmin || qmax != wmax || ncl != wn;
        for (k = 0; k < ARREST_SWEEP_BINS; k++) {
            differ += sw.count[k] > 0 && q7[k] != want[k];
        }
        /* the same clusters, in the order of their starts from bin 0 */
        for (k = 0; k < wn && ncl == wn; k++) {
            uint32_t j;
            int found = 0;
            for (j = 0; j < ncl; j++) {
                found |= st[j] == wst[k] && ln[j] == wln[k];
            }
            differ += !found;
        }
        for (k = 0; k + 1 < ncl; k++) {
            differ += st[k] >= st[k + 1];
        }
    }
    print_message("AVX2 means and clusters: %ld differences in 20000 sweeps (%ld means halfway)\n",
                  differ, ties);
    assert_true(ties > 0);
    assert_int_equal(differ, 0);
}
#endif

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mean_and_codes),
        cmocka_unit_test(test_rewrite),
#if ARREST_AOA_X86
        cmocka_unit_test(test_clusters_avx2),
#endif
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
