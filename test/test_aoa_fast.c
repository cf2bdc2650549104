/* The fast exact AoA path against the floating-point reference: the same argmin (so the same
 * estimate, bit for bit) on every vector, quality figures within float precision. One stated
 * exception: with the L1 metric and bins whose means are not on the fast path's 1/128 dB grid
 * (repeated hits averaging to, say, -50.333 dB), the fast path minimises the cost of the rounded
 * means; L1 costs tie often, so its bin may differ, but only for a bin whose reference cost is
 * within 1/64 dB of the minimum (each rounding moves |2 r' - g| by at most 1/128 dB). And exact ties
 * (same_or_tie below) may be broken differently by the reference's rounding. */
#include "testutil.h"

static const arrest_aoa_method_t methods[3] = { ARREST_AOA_BASIC, ARREST_AOA_CLUSTER,
                                                ARREST_AOA_WEIGHTED };
static unsigned long compared;
static unsigned long l1_rounded;
static unsigned long l1_other_bin;

/* every valid bin's mean is on the 1/128 dB grid */
static int on_grid(const arrest_sweep_t *s)
{
    uint32_t k;
    for (k = 0; k < N; k++) {
        if (s->count[k] > 0 && (128 * (int32_t)s->sum[k]) % (int32_t)s->count[k] != 0) {
            return 0;
        }
    }
    return 1;
}

static unsigned long ties;

/* The bins are the same, or the two bins tie exactly: the fast path's exact integers pick the first
 * of tied bins, the reference's double sums (weights 1/|Lambda| rounded) can make either look
 * smaller by an ulp. Only the double build meets this (the float build's curve rounds the noise
 * away), on L1 costs of full sweeps. A tie here: reference costs equal to 1e-12 relative. */
static int same_or_tie(const arrest_sweep_t *s, const arrest_pattern_t *p, arrest_metric_t metric,
                       int clustered, arrest_real_t ref_deg, arrest_real_t fast_deg)
{
    arrest_real_t c[N];
    uint32_t br = (uint32_t)lround(((double)ref_deg + 180.0) / STEP) % N;
    uint32_t bf = (uint32_t)lround(((double)fast_deg + 180.0) / STEP) % N;
    double tol;
    if (ref_deg == fast_deg) {
        return 1;
    }
    assert_int_equal(arrest_aoa_cost(s, p, metric, clustered, c), ARREST_OK);
    tol = 1e-12 * fabs((double)c[br]) + 1e-15;
    assert_true(fabs((double)c[bf] - (double)c[br]) <= tol);
    ties++;
    return 0;
}

/* the L1 exception above: the fast bin's reference cost is within 1/64 dB of the minimum */
static void check_l1_near(const arrest_sweep_t *s, const arrest_pattern_t *p, int clustered,
                          arrest_real_t fast_deg, arrest_real_t ref_deg)
{
    arrest_real_t c[N];
    arrest_real_t lo;
    uint32_t bf = (uint32_t)lround(((double)fast_deg + 180.0) / STEP) % N;
    uint32_t k;
    assert_int_equal(arrest_aoa_cost(s, p, ARREST_METRIC_L1, clustered, c), ARREST_OK);
    lo = c[0];
    for (k = 1; k < N; k++) {
        lo = c[k] < lo ? c[k] : lo;
    }
    assert_true((double)c[bf] <= (double)lo + 1.0 / 64.0 + 1e-5);
    if (fast_deg != ref_deg) {
        l1_other_bin++;
    }
}

static unsigned long path_checked[ARREST_SIMD_AVX512 + 1];

/* Every implementation of the correlations this build and processor have gives the portable
 * code's result, bit for bit (they compute the same integers); the default one is left in effect. */
static void same_on_every_path(const arrest_sweep_t *s, const arrest_pattern_t *p,
                               const arrest_aoa_config_t *cfg, arrest_err_t e0,
                               const arrest_aoa_result_t *r0)
{
    int level;
    for (level = ARREST_SIMD_PORTABLE; level <= ARREST_SIMD_AVX512; level++) {
        arrest_aoa_result_t r;
        arrest_aoa_work_t w;
        if (arrest_aoa_simd((arrest_simd_t)level) != (arrest_simd_t)level) {
            continue; /* not in this build or on this processor */
        }
        memset(&r, 0xA5, sizeof(r));
        assert_int_equal(arrest_aoa_estimate_ws(s, p, cfg, &w, &r), e0);
        assert_memory_equal(&r, r0, sizeof(r));
        path_checked[level]++;
    }
    arrest_aoa_simd(ARREST_SIMD_AUTO);
}

static void compare(const arrest_sweep_t *s, const arrest_pattern_t *p, int refine)
{
    int m;
    for (m = 0; m < 6; m++) {
        arrest_aoa_config_t cfg = ARREST_AOA_CONFIG_INIT;
        arrest_aoa_result_t a;
        arrest_aoa_result_t b;
        arrest_aoa_work_t w;
        arrest_err_t ea;
        arrest_err_t eb;
        int same = 1;
        cfg.method = methods[m % 3];
        cfg.metric = m < 3 ? ARREST_METRIC_L2SQ : ARREST_METRIC_L1;
        cfg.refine = (uint8_t)refine;
        ea = arrest_aoa_estimate_ref(s, p, &cfg, &a);
        eb = arrest_aoa_estimate_ws(s, p, &cfg, &w, &b);
        same_on_every_path(s, p, &cfg, eb, &b);
        assert_int_equal(ea, eb);
        assert_int_equal(a.n_valid, b.n_valid);
        assert_int_equal(a.n_clusters, b.n_clusters);
        assert_near(a.mean_cluster_deg, b.mean_cluster_deg, 1e-4);
        assert_near(a.mean_gap_deg, b.mean_gap_deg, 1e-4);
        if (ea != ARREST_OK) {
            continue;
        }
        if (cfg.metric == ARREST_METRIC_L1 && !on_grid(s)) {
            l1_rounded++;
            if (!refine) {
                if (cfg.method != ARREST_AOA_CLUSTER) {
                    check_l1_near(s, p, 0, b.basic_deg, a.basic_deg);
                }
                if (cfg.method != ARREST_AOA_BASIC && b.blend < ARREST_R(1.0)) {
                    check_l1_near(s, p, 1, b.cluster_deg, a.cluster_deg);
                }
            }
            assert_near(a.cost_min, b.cost_min, 1.0 / 64.0 + 1e-4 * (double)a.cost_mean);
            assert_near(a.cost_mean, b.cost_mean, 1.0 / 64.0 + 1e-4 * (double)a.cost_mean);
            compared++;
            continue;
        }
        if (!refine) {
            /* the same bins, hence bit-identical angles (or an exact tie, see same_or_tie) */
            same = same_or_tie(s, p, cfg.metric, 0, a.basic_deg, b.basic_deg);
            same &= same_or_tie(s, p, cfg.metric, 1, a.cluster_deg, b.cluster_deg);
            if (same) {
                assert_true(a.aoa_deg == b.aoa_deg);
            }
        } else {
            assert_near(angdiff((double)a.aoa_deg, (double)b.aoa_deg), 0.0, 0.01);
        }
        /* regression (reliability B1): a flat cost curve rounded its contrast below 0 */
        assert_true(a.contrast >= ARREST_R(0.0) && a.contrast <= ARREST_R(1.0));
        assert_true(b.contrast >= ARREST_R(0.0) && b.contrast <= ARREST_R(1.0));
        assert_near(a.blend, b.blend, 1e-6);
        assert_near(a.cost_min, b.cost_min, 1e-4 * (double)a.cost_mean + 1e-6);
        assert_near(a.cost_mean, b.cost_mean, 1e-4 * (double)a.cost_mean + 1e-6);
        assert_near(a.contrast, b.contrast, 1e-4);
        if (same) {
            /* (the runner-up is taken away from the minimum: another of tied bins moves it) */
            assert_near(a.margin, b.margin, 1e-3);
        }
        compared++;
    }
}

static void test_noise_free_all_bins(void **state)
{
    arrest_pattern_t p;
    uint32_t b;
    int which;
    (void)state;
    for (which = 0; which < 2; which++) {
        if (which == 0) {
            test_pattern_asym(&p);
        } else {
            arrest_pattern_model(&p);
        }
        for (b = 0; b < N; b++) {
            arrest_sweep_t s;
            synth_sweep(&s, &p, -50.0, (double)arrest_sweep_bin_angle(b), 0.0, NULL, NULL);
            compare(&s, &p, 0);
        }
    }
}

static void test_noisy_sparse_vectors(void **state)
{
    arrest_pattern_t p;
    trng_t r = { 31337 };
    int t;
    (void)state;
    arrest_pattern_model(&p);
    for (t = 0; t < 3000; t++) {
        arrest_sweep_t s;
        uint8_t keep[N];
        double beta = -180.0 + 360.0 * trng_uniform(&r);
        double lc = 1.0 + 20.0 * trng_uniform(&r);
        double lg = 1.0 + 20.0 * trng_uniform(&r);
        if (t % 5 == 0) {
            memset(keep, 1, sizeof(keep));
        } else {
            burst_mask(keep, lc, lg, &r);
        }
        synth_sweep(&s, &p, -40.0 - 40.0 * trng_uniform(&r), beta, 3.0 * trng_uniform(&r), keep, &r);
        compare(&s, &p, t % 7 == 0);
    }
}

/* repeated hits (averages that are not integers), saturation and floor values, extreme spans */
/* A sweep whose n_valid counts samples its bins do not hold (a caller's struct written by hand
 * or corrupted): refused on every path, not estimated (the sample path's loops need a cluster) */
static void test_inconsistent_sweep(void **state)
{
    arrest_pattern_t p;
    arrest_sweep_t s;
    arrest_aoa_work_t w;
    arrest_aoa_result_t r;
    arrest_aoa_config_t cfg = ARREST_AOA_CONFIG_INIT;
    int level;
    (void)state;
    test_pattern_asym(&p);
    arrest_sweep_init(&s);
    s.n_valid = 12;
    for (level = ARREST_SIMD_PORTABLE; level <= ARREST_SIMD_AVX512; level++) {
        if (arrest_aoa_simd((arrest_simd_t)level) != (arrest_simd_t)level) {
            continue;
        }
        cfg.method = ARREST_AOA_WEIGHTED;
        assert_int_equal(arrest_aoa_estimate_ws(&s, &p, &cfg, &w, &r), ARREST_ERR_EMPTY);
        cfg.method = ARREST_AOA_CLUSTER;
        assert_int_equal(arrest_aoa_estimate_ws(&s, &p, &cfg, &w, &r), ARREST_ERR_EMPTY);
    }
    arrest_aoa_simd(ARREST_SIMD_AUTO);
}

static void test_repeated_and_extreme(void **state)
{
    arrest_pattern_t p;
    trng_t r = { 4 };
    int t;
    (void)state;
    test_pattern_asym(&p);
    for (t = 0; t < 500; t++) {
        arrest_sweep_t s;
        uint32_t k;
        arrest_sweep_init(&s);
        for (k = 0; k < N; k++) {
            int h;
            int hits = (int)(trng_next(&r) % 4);
            for (h = 0; h < hits; h++) {
                int v = -60 + (int)(trng_next(&r) % 30);
                if (t % 10 == 0) {
                    v = (trng_next(&r) % 2) ? ARREST_RSSI_MIN_DBM : ARREST_RSSI_MAX_DBM;
                }
                arrest_sweep_add_bin(&s, (uint16_t)k, (int16_t)v);
            }
        }
        compare(&s, &p, 0);
    }
}

/* patterns whose floor band differs: no plateau at all (the band is the whole circle but one bin),
 * a single notch, a plateau that wraps across the array's end, a narrow lobe (its band a tenth of
 * the circle: the band layout then suits sweeps of two short clusters, more missing bins than
 * the band path's layout holds), and a flat pattern */
static void test_band_shapes(void **state)
{
    trng_t r = { 77 };
    int shape;
    (void)state;
    for (shape = 0; shape < 5; shape++) {
        arrest_pattern_t p;
        arrest_real_t g[N];
        uint32_t j;
        int t;
        for (j = 0; j < N; j++) {
            double x = -180.0 + (double)j * STEP;
            switch (shape) {
            case 0: g[j] = (arrest_real_t)(-10.0 + 10.0 * cos(x * 3.14159265358979 / 180.0) + 0.001 * j); break;
            case 1: g[j] = (arrest_real_t)(j == 37 ? -12.0 : 0.0); break;
            case 2: g[j] = (arrest_real_t)(fabs(x) < 50.0 ? -fabs(x) / 5.0 : -10.0); break;
            case 3: g[j] = (arrest_real_t)(fabs(x) < 18.0 ? -fabs(x) / 2.0 : -9.0); break;
            default: g[j] = ARREST_R(-3.0); break;
            }
        }
        if (shape == 4) {
            /* a flat pattern is refused: it has no angle information */
            assert_int_equal(arrest_pattern_set(&p, g, N), ARREST_ERR_FLAT);
            continue;
        }
        assert_int_equal(arrest_pattern_set(&p, g, N), ARREST_OK);
        for (t = 0; t < 200; t++) {
            arrest_sweep_t s;
            uint8_t keep[N];
            if (shape == 3) {
                /* two clusters of 8..27 bins */
                uint32_t c;
                memset(keep, 0, sizeof(keep));
                for (c = 0; c < 2; c++) {
                    uint32_t at = (uint32_t)(trng_uniform(&r) * N) % N;
                    uint32_t len = 8 + (uint32_t)(trng_uniform(&r) * 20.0);
                    for (j = 0; j < len; j++) {
                        keep[(at + j) % N] = 1;
                    }
                }
            } else if (t % 2 == 0) {
                memset(keep, 1, sizeof(keep));
            } else {
                burst_mask(keep, 10.0, 3.0, &r);
            }
            synth_sweep(&s, &p, -50.0, -180.0 + 360.0 * trng_uniform(&r), 2.0, keep, &r);
            compare(&s, &p, 0);
        }
    }
}

static void test_all_patterns_of_few_samples(void **state)
{
    /* 2 and 3 samples everywhere: tiny clusters, flat sweeps, errors */
    arrest_pattern_t p;
    uint32_t a;
    (void)state;
    arrest_pattern_model(&p);
    for (a = 0; a < N; a += 3) {
        uint32_t b;
        for (b = a + 1; b < N; b += 7) {
            arrest_sweep_t s;
            arrest_sweep_init(&s);
            arrest_sweep_add_bin(&s, (uint16_t)a, -50);
            arrest_sweep_add_bin(&s, (uint16_t)b, (int16_t)(-50 - (int)(b % 3)));
            compare(&s, &p, 0);
        }
    }
    print_message("compared %lu estimates; exact ties broken otherwise by the reference: %lu; L1 "
                  "on off-grid means: %lu, of which %lu in another bin within 1/64 dB of the "
                  "minimum\n", compared, ties, l1_rounded, l1_other_bin);
    print_message("bit-identical on every path: portable %lu, SSE2 %lu, AVX2 %lu, AVX-512 %lu "
                  "(0: not in this build or processor)\n", path_checked[ARREST_SIMD_PORTABLE],
                  path_checked[ARREST_SIMD_SSE2], path_checked[ARREST_SIMD_AVX2],
                  path_checked[ARREST_SIMD_AVX512]);
    /* the default build on an x86-64 host has at least the portable and SSE2 paths */
    assert_true(path_checked[ARREST_SIMD_PORTABLE] > 0);
}

/* The fast path's arithmetic regimes, each checked against the reference: a pattern 120 dB deep
 * and sweeps spanning the whole RSSI range, where the band correlation's 32-bit partial sums
 * would overflow (it takes 64-bit terms), or hold only a block or two (it splits); and clusters of
 * coprime lengths whose least common multiple (5.4e9) exceeds the 32-bit weights, where eq. (10)'s
 * weights D / L are rounded down over a power-of-two D. */
static void test_arithmetic_regimes(void **state)
{
    static const int lens[9] = { 23, 19, 17, 16, 13, 11, 9, 7, 5 }; /* 120 samples */
    arrest_pattern_t p;
    arrest_real_t g[N];
    trng_t r = { 2024 };
    uint32_t j;
    int t;
    (void)state;
    for (j = 0; j < N; j++) {
        double x = -180.0 + (double)j * STEP;
        g[j] = (arrest_real_t)(fabs(x) < 60.0 ? -fabs(x) / 2.0 : -120.0);
    }
    assert_int_equal(arrest_pattern_set(&p, g, N), ARREST_OK);
    /* the regimes exist: the deepest gain times the widest sweep overflows 8 32-bit terms */
    assert_true((double)-p.floor_q * 147.0 * 128.0 > (double)INT32_MAX / 8.0);
    for (t = 0; t < 300; t++) {
        arrest_sweep_t s;
        uint32_t k;
        int span = (t % 3 == 0) ? 147 : (t % 3 == 1 ? 60 : 25); /* dB */
        int coprime = t % 2;
        uint32_t pos = 0;
        int c = 0;
        int left = lens[0];
        int in_gap = 0;
        arrest_sweep_init(&s);
        for (k = 0; k < N; k++) {
            int v = ARREST_RSSI_MAX_DBM - (int)(trng_next(&r) % (uint32_t)(span + 1));
            if (coprime) {
                /* clusters of the lengths above separated by gaps of 8 or 9 bins */
                if (left == 0) {
                    in_gap = !in_gap;
                    left = in_gap ? 8 + (int)(pos % 2u) : (c + 1 < 9 ? lens[++c] : 0);
                    pos++;
                }
                left--;
                if (in_gap || left < 0) {
                    continue;
                }
            }
            arrest_sweep_add_bin(&s, (uint16_t)k, (int16_t)v);
        }
        if (coprime) {
            arrest_clusters_t cl;
            assert_int_equal(arrest_sweep_clusters(&s, &cl), ARREST_OK);
            assert_int_equal(cl.n_clusters, 9);
            assert_int_equal(cl.n_valid, 120);
        }
        compare(&s, &p, t % 5 == 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_noise_free_all_bins),
        cmocka_unit_test(test_noisy_sparse_vectors),
        cmocka_unit_test(test_inconsistent_sweep),
        cmocka_unit_test(test_repeated_and_extreme),
        cmocka_unit_test(test_band_shapes),
        cmocka_unit_test(test_all_patterns_of_few_samples),
        cmocka_unit_test(test_arithmetic_regimes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
