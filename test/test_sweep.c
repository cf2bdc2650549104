/* Sweep binning, averaging, direction independence and clusters (Section V-B). */
#include "testutil.h"

static void test_bin_angles_roundtrip(void **state)
{
    uint32_t i;
    (void)state;
    for (i = 0; i < N; i++) {
        uint16_t b = 9999;
        arrest_real_t a = arrest_sweep_bin_angle(i);
        assert_int_equal(arrest_sweep_bin_of(a, &b), ARREST_OK);
        assert_int_equal(b, i);
        assert_near(a, -180.0 + i * STEP, 1e-4);
    }
    assert_near(arrest_sweep_bin_angle(N), -180.0, 0);
}

static void test_nearest_bin(void **state)
{
    uint16_t b;
    (void)state;
    assert_int_equal(arrest_sweep_bin_of(ARREST_R(0.8), &b), ARREST_OK);
    assert_int_equal(b, N / 2);
    assert_int_equal(arrest_sweep_bin_of(ARREST_R(1.0), &b), ARREST_OK);
    assert_int_equal(b, N / 2 + 1);
    /* just below 180 is nearest to -180 (bin 0) on the circle */
    assert_int_equal(arrest_sweep_bin_of(ARREST_R(179.5), &b), ARREST_OK);
    assert_int_equal(b, 0);
    assert_int_equal(arrest_sweep_bin_of(ARREST_R(-179.5), &b), ARREST_OK);
    assert_int_equal(b, 0);
}

static void test_bad_angles(void **state)
{
    uint16_t b = 7;
    arrest_sweep_t s;
    (void)state;
    arrest_sweep_init(&s);
    assert_int_equal(arrest_sweep_bin_of(ARREST_R(180.0), &b), ARREST_ERR_RANGE);
    assert_int_equal(b, 0);
    assert_int_equal(arrest_sweep_bin_of(ARREST_R(-180.001), &b), ARREST_ERR_RANGE);
    assert_int_equal(arrest_sweep_bin_of((arrest_real_t)NAN, &b), ARREST_ERR_NONFINITE);
    assert_int_equal(arrest_sweep_bin_of((arrest_real_t)INFINITY, &b), ARREST_ERR_NONFINITE);
    assert_int_equal(arrest_sweep_bin_of(ARREST_R(0.0), NULL), ARREST_ERR_NULL);
    assert_int_equal(arrest_sweep_add(&s, ARREST_R(200.0), -50), ARREST_ERR_RANGE);
    assert_int_equal(arrest_sweep_add(&s, (arrest_real_t)NAN, -50), ARREST_ERR_NONFINITE);
    assert_int_equal(arrest_sweep_add(&s, ARREST_R(0.0), ARREST_RSSI_MAX_DBM + 1), ARREST_ERR_RANGE);
    assert_int_equal(arrest_sweep_add(&s, ARREST_R(0.0), ARREST_RSSI_MIN_DBM - 1), ARREST_ERR_RANGE);
    assert_int_equal(arrest_sweep_add_bin(&s, N, -50), ARREST_ERR_RANGE);
    assert_int_equal(arrest_sweep_add(NULL, ARREST_R(0.0), -50), ARREST_ERR_NULL);
    /* nothing was added by the failed calls */
    assert_int_equal(s.n_valid, 0);
    assert_int_equal(s.n_samples, 0);
}

static void test_repeated_hits_average(void **state)
{
    arrest_sweep_t s;
    arrest_real_t v;
    (void)state;
    arrest_sweep_init(&s);
    assert_int_equal(arrest_sweep_add(&s, ARREST_R(10.8), -50), ARREST_OK);
    assert_int_equal(arrest_sweep_add(&s, ARREST_R(10.9), -53), ARREST_OK);
    assert_int_equal(arrest_sweep_add(&s, ARREST_R(10.7), -54), ARREST_OK);
    assert_int_equal(s.n_valid, 1);
    assert_int_equal(s.n_samples, 3);
    assert_int_equal(arrest_sweep_value(&s, N / 2 + 6, &v), ARREST_OK);
    assert_near(v, -157.0 / 3.0, 1e-5);
    assert_int_equal(arrest_sweep_value(&s, 0, &v), ARREST_ERR_EMPTY);
    assert_near(v, 0.0, 0);
    assert_int_equal(arrest_sweep_mean(&s, &v), ARREST_OK);
    assert_near(v, -157.0 / 3.0, 1e-5);
}

static void test_overflow(void **state)
{
    arrest_sweep_t s;
    uint32_t i;
    (void)state;
    arrest_sweep_init(&s);
    for (i = 0; i < UINT16_MAX; i++) {
        assert_int_equal(arrest_sweep_add_bin(&s, 3, -40), ARREST_OK);
    }
    assert_int_equal(arrest_sweep_add_bin(&s, 3, -40), ARREST_ERR_OVERFLOW);
    assert_int_equal(s.count[3], UINT16_MAX);
}

static void test_cw_ccw_same_sweep(void **state)
{
    /* the prototype alternates clockwise and anticlockwise revolutions; the order of samples must
     * not matter */
    arrest_sweep_t cw;
    arrest_sweep_t ccw;
    trng_t r = { 42 };
    int16_t rssi[N];
    uint32_t k;
    (void)state;
    for (k = 0; k < N; k++) {
        rssi[k] = (int16_t)(-90 + (int)(trng_next(&r) % 50));
    }
    arrest_sweep_init(&cw);
    arrest_sweep_init(&ccw);
    for (k = 0; k < N; k++) {
        if (k % 7 != 3) {
            assert_int_equal(arrest_sweep_add(&ccw, arrest_sweep_bin_angle(k), rssi[k]), ARREST_OK);
        }
    }
    for (k = N; k-- > 0;) {
        if (k % 7 != 3) {
            assert_int_equal(arrest_sweep_add(&cw, arrest_sweep_bin_angle(k), rssi[k]), ARREST_OK);
        }
    }
    assert_memory_equal(&cw, &ccw, sizeof(cw));
}

static void set_bins(arrest_sweep_t *s, const char *pattern_of_runs)
{
    /* pattern string: one char per bin for the first strlen bins, '#' valid, '.' missing;
     * remaining bins missing */
    uint32_t k;
    arrest_sweep_init(s);
    for (k = 0; pattern_of_runs[k] != '\0' && k < N; k++) {
        if (pattern_of_runs[k] == '#') {
            arrest_sweep_add_bin(s, (uint16_t)k, -60);
        }
    }
}

static void test_clusters_basic(void **state)
{
    arrest_sweep_t s;
    arrest_clusters_t cl;
    (void)state;
    set_bins(&s, ".###..##.#");
    assert_int_equal(arrest_sweep_clusters(&s, &cl), ARREST_OK);
    assert_int_equal(cl.n_valid, 6);
    assert_int_equal(cl.n_missing, N - 6);
    assert_int_equal(cl.n_clusters, 3);
    assert_int_equal(cl.n_gaps, 3);
    assert_int_equal(cl.size[1], 3);
    assert_int_equal(cl.size[3], 3);
    assert_int_equal(cl.size[6], 2);
    assert_int_equal(cl.size[9], 1);
    assert_int_equal(cl.size[0], 0);
    assert_int_equal(cl.max_cluster, 3);
    assert_int_equal(cl.max_gap, N - 10 + 1);
    assert_near(cl.mean_cluster_bins, 2.0, 1e-6);
    assert_near(cl.mean_gap_bins, (N - 6) / 3.0, 1e-4);
}

static void test_cluster_wraps(void **state)
{
    /* bins N-3..N-1 and 0..1 are valid: one cluster of 5 across +-180 degrees */
    arrest_sweep_t s;
    arrest_clusters_t cl;
    (void)state;
    arrest_sweep_init(&s);
    arrest_sweep_add_bin(&s, N - 3, -60);
    arrest_sweep_add_bin(&s, N - 2, -60);
    arrest_sweep_add_bin(&s, N - 1, -60);
    arrest_sweep_add_bin(&s, 0, -60);
    arrest_sweep_add_bin(&s, 1, -60);
    arrest_sweep_add_bin(&s, 50, -60);
    assert_int_equal(arrest_sweep_clusters(&s, &cl), ARREST_OK);
    assert_int_equal(cl.n_clusters, 2);
    assert_int_equal(cl.n_gaps, 2);
    assert_int_equal(cl.size[N - 3], 5);
    assert_int_equal(cl.size[0], 5);
    assert_int_equal(cl.size[1], 5);
    assert_int_equal(cl.size[50], 1);
    assert_int_equal(cl.max_gap, N - 5 - 1 - 48);
}

static void test_cluster_weights_sum_to_one(void **state)
{
    /* eq. (10): w_k = 1/|Lambda(k)| sums to 1 over each cluster, so to n_clusters over the sweep */
    trng_t r = { 7 };
    int trial;
    (void)state;
    for (trial = 0; trial < 200; trial++) {
        arrest_sweep_t s;
        arrest_clusters_t cl;
        uint8_t keep[N];
        uint32_t k;
        double total = 0.0;
        burst_mask(keep, 1.0 + trng_uniform(&r) * 20.0, 1.0 + trng_uniform(&r) * 20.0, &r);
        arrest_sweep_init(&s);
        for (k = 0; k < N; k++) {
            if (keep[k]) {
                arrest_sweep_add_bin(&s, (uint16_t)k, -60);
            }
        }
        assert_int_equal(arrest_sweep_clusters(&s, &cl), ARREST_OK);
        for (k = 0; k < N; k++) {
            if (keep[k]) {
                assert_true(cl.size[k] > 0);
                total += 1.0 / cl.size[k];
            } else {
                assert_int_equal(cl.size[k], 0);
            }
        }
        assert_near(total, cl.n_clusters, 1e-9);
        if (cl.n_valid > 0 && cl.n_valid < N) {
            assert_int_equal(cl.n_clusters, cl.n_gaps);
        }
    }
}

static void test_clusters_empty_and_full(void **state)
{
    arrest_sweep_t s;
    arrest_clusters_t cl;
    uint32_t k;
    (void)state;
    arrest_sweep_init(&s);
    assert_int_equal(arrest_sweep_clusters(&s, &cl), ARREST_OK);
    assert_int_equal(cl.n_clusters, 0);
    assert_int_equal(cl.n_gaps, 0);
    assert_near(cl.mean_cluster_bins, 0.0, 0);
    for (k = 0; k < N; k++) {
        arrest_sweep_add_bin(&s, (uint16_t)k, -60);
    }
    assert_int_equal(arrest_sweep_clusters(&s, &cl), ARREST_OK);
    assert_int_equal(cl.n_clusters, 1);
    assert_int_equal(cl.n_gaps, 0);
    assert_int_equal(cl.size[17], N);
    assert_near(cl.mean_gap_bins, 0.0, 0);
    assert_int_equal(arrest_sweep_clusters(NULL, &cl), ARREST_ERR_NULL);
}

/* arrest_sweep_mean() is the floating-point sum, in bin order, of sum / count over the valid bins
 * divided by their number, bit for bit, whatever its inner shortcuts (the integer sum of the
 * doubled means of one- and two-sample bins; each other quotient by an integer division): against
 * the plain expression, on random sweeps with one or more samples per bin and sums up to beyond
 * the shortcut's limit (and anything in the sums of empty bins), and each quotient of a one-bin
 * sweep. */
static trng_t xs_rng = { 2463534242u };
static uint32_t xs(void)
{
    return (uint32_t)(trng_next(&xs_rng) >> 32);
}

static arrest_real_t plain_mean(const arrest_sweep_t *s)
{
    arrest_real_t acc = ARREST_R(0.0);
    uint32_t i;
    for (i = 0; i < ARREST_SWEEP_BINS; i++) {
        if (s->count[i] > 0) {
            acc += (arrest_real_t)s->sum[i] / (arrest_real_t)s->count[i];
        }
    }
    return acc / (arrest_real_t)s->n_valid;
}

static void test_mean_is_the_float_sum(void **state)
{
    static arrest_sweep_t s;
    const int32_t lim = (int32_t)(((int32_t)1 << 24) / ARREST_SWEEP_BINS);
    uint32_t n;
    uint32_t i;
    (void)state;
    for (n = 0; n < 3000; n++) {
        /* one sample a bin; 1..4; any count; sums near the limits; 1..2 near the limits */
        uint32_t kind = n % 5;
        arrest_real_t got;
        memset(&s, 0, sizeof(s));
        for (i = 0; i < ARREST_SWEEP_BINS; i++) {
            uint32_t c = (xs() % 3 == 0) ? 0u
                         : kind == 0 ? 1u
                         : kind == 1 ? 1u + xs() % 4u
                         : kind == 4 ? 1u + xs() % 2u
                                     : 1u + xs() % (kind == 2 ? 65535u : 7u);
            int32_t v;
            if (c == 0) {
                /* an empty bin's sum counts for nothing, whatever it holds */
                s.sum[i] = n % 2 ? (int32_t)xs() : 0;
                continue;
            }
            v = kind == 3 ? (int32_t)(xs() % (uint32_t)(2 * lim + 11)) - lim - 5
                : kind == 4 ? (int32_t)(xs() % (uint32_t)(lim + 11)) - lim / 2 - 5
                            : -(int32_t)(xs() % (100u * c));
            s.sum[i] = v;
            s.count[i] = (uint16_t)c;
            s.n_valid++;
        }
        if (s.n_valid == 0) {
            continue;
        }
        assert_int_equal(arrest_sweep_mean(&s, &got), ARREST_OK);
        assert_true(got == plain_mean(&s));
    }
    /* one valid bin: each quotient on its own (the integer quotient's range is every count and
     * 0 < |sum| < 2^24): every divisor below 64 with small sums, with sums of every magnitude
     * up to 2^24, random large divisors with sums near the shortcut's limit and with sums of
     * every magnitude */
    for (n = 0; n < 804000; n++) {
        arrest_real_t got;
        uint32_t c = n < 400000 ? 1u + n % 63u : 1u + xs() % 65535u;
        int32_t v = n < 200000   ? (int32_t)(n / 63u) - 1588
                    : n < 400000 || (n >= 600000 && n < 800000)
                        ? (int32_t)(xs() >> (xs() % 32u)) % (1 << 24) * ((xs() & 1u) ? 1 : -1)
                    : n < 600000 ? (int32_t)(xs() % (uint32_t)(2 * lim + 11)) - lim - 5
                                 /* sums beside 2^24 and 2^25, where a sum stops being a float */
                                 : ((1 << (24 + (int32_t)(n % 2u))) - 8 + (int32_t)(n % 17u)) *
                                       ((n / 2u) % 2u ? 1 : -1);
        memset(&s, 0, sizeof(s));
        s.sum[n % ARREST_SWEEP_BINS] = v;
        s.count[n % ARREST_SWEEP_BINS] = (uint16_t)c;
        s.n_valid = 1;
        assert_int_equal(arrest_sweep_mean(&s, &got), ARREST_OK);
        assert_true(got == (arrest_real_t)v / (arrest_real_t)c);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bin_angles_roundtrip),
        cmocka_unit_test(test_nearest_bin),
        cmocka_unit_test(test_bad_angles),
        cmocka_unit_test(test_repeated_hits_average),
        cmocka_unit_test(test_overflow),
        cmocka_unit_test(test_cw_ccw_same_sweep),
        cmocka_unit_test(test_clusters_basic),
        cmocka_unit_test(test_cluster_wraps),
        cmocka_unit_test(test_cluster_weights_sum_to_one),
        cmocka_unit_test(test_clusters_empty_and_full),
        cmocka_unit_test(test_mean_is_the_float_sum),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
