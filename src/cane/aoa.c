/*
 * Angle of arrival by pattern correlation: eq. (8) normalisation, eq. (9) basic, eq. (10)
 * clustering, eq. (11) weighted average. First the straightforward floating-point implementation,
 * the reference the fast path is compared against (arrest_aoa_estimate_ref, arrest_aoa_cost);
 * then the fast exact integer path (arrest_aoa_estimate_ws) with its two layouts, band and
 * samples, and the SSE2 variant of the sample layout (docs/model.md, "Angle of arrival").
 */
#include "arrest/aoa.h"

#include <stddef.h>
#include <string.h>

#include "../core/mathx.h"
#include "aoa_simd.h"

#define N ARREST_SWEEP_BINS
#define NC (ARREST_SWEEP_BINS / 2)
/* distinct cluster lengths of one sweep: NCLS lengths need 1 + 2 + ... + NCLS bins */
#if ARREST_SWEEP_BINS < 210
#define NCLS 20
#elif ARREST_SWEEP_BINS < 528
#define NCLS 32
#else
#error "NCLS in aoa.c must grow with ARREST_SWEEP_BINS"
#endif
/* a bin index or a cluster length in the smallest type that holds it (stack: the cluster table) */
#if ARREST_SWEEP_BINS <= 255
typedef uint8_t bin_t;
#else
typedef uint16_t bin_t;
#endif

/* Preconditions shared by the cost curve and the estimate. */
static arrest_err_t check_sweep(const arrest_sweep_t *sweep, arrest_real_t *max_dbm)
{
    arrest_real_t lo;
    arrest_err_t err;
    if (sweep->n_valid == 0) {
        return ARREST_ERR_EMPTY;
    }
    if (sweep->n_valid < ARREST_AOA_MIN_VALID) {
        return ARREST_ERR_TOO_FEW;
    }
    err = arrest_sweep_extrema(sweep, &lo, max_dbm);
    if (err != ARREST_OK) {
        return err;
    }
    if (!(*max_dbm > lo)) {
        return ARREST_ERR_FLAT;
    }
    return ARREST_OK;
}

/* Both cost curves in one pass over the valid samples: c1 with unit weights (eq. (9)), c2 with
 * weights 1/|Lambda| (eq. (10)); either may be NULL. Each is normalised by its weight sum.
 * Accumulated in double whatever arrest_real_t is, so that the reference's own rounding does not
 * decide near-ties (it is the yardstick of the fast path; speed is not its concern). */
static void cost_curves(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                        arrest_metric_t metric, const arrest_clusters_t *cl, arrest_real_t max_dbm,
                        arrest_real_t *c1, arrest_real_t *c2)
{
    uint32_t k;
    uint32_t b;
    double a1[N];
    double a2[N];
    double wsum1 = 0.0;
    double wsum2 = 0.0;
    for (b = 0; b < N; b++) {
        a1[b] = 0.0;
        a2[b] = 0.0;
    }
    for (k = 0; k < N; k++) {
        double rp;
        double w2;
        if (sweep->count[k] == 0) {
            continue;
        }
        /* eq. (8): r'_k = r_k - max(r_v) */
        rp = (double)sweep->sum[k] / (double)sweep->count[k] - (double)max_dbm;
        w2 = 1.0 / (double)cl->size[k];
        wsum1 += 1.0;
        wsum2 += w2;
        for (b = 0; b < N; b++) {
            /* pattern index of offset (beta_b - phi_k) = (b - k) * step: (b - k + N/2) mod N */
            double e = rp - (double)pattern->g_db[(b + N + N / 2 - k) % N];
            double d = (metric == ARREST_METRIC_L1) ? fabs(e) : e * e;
            a1[b] += d;
            a2[b] += w2 * d;
        }
    }
    for (b = 0; b < N; b++) {
        if (c1 != NULL) {
            c1[b] = (arrest_real_t)(a1[b] / wsum1);
        }
        if (c2 != NULL) {
            c2[b] = (arrest_real_t)(a2[b] / wsum2);
        }
    }
}

/* Summary of one cost curve: argmin (first minimum), mean, contrast, margin, refined angle. */
typedef struct {
    uint32_t best;
    arrest_real_t angle_deg;
    arrest_real_t cmin;
    arrest_real_t cmean;
    arrest_real_t contrast;
    arrest_real_t margin;
} curve_summary_t;

/* the rounded mean of a flat curve can fall a hair below its minimum (docs/reliability.md, B1) */
static arrest_real_t clamp01(arrest_real_t x)
{
    return x < ARREST_R(0.0) ? ARREST_R(0.0) : (x > ARREST_R(1.0) ? ARREST_R(1.0) : x);
}

static uint32_t circ_dist(uint32_t a, uint32_t b)
{
    uint32_t d = (a > b) ? a - b : b - a;
    return (d > N / 2) ? N - d : d;
}

/* A curve's contrast, margin and (refined) angle from its minimum at bin best, its mean, its
 * runner-up (when have_runner) and the minimum's two neighbours cm, cp, all in the curve's own
 * unit; shared by the reference and the fast path. */
static void figures(curve_summary_t *s, uint32_t best, arrest_real_t cmin, arrest_real_t cmean,
                    int have_runner, arrest_real_t runner, int refine, arrest_real_t cm,
                    arrest_real_t cp)
{
    s->best = best;
    s->contrast = clamp01((cmean > ARREST_R(0.0)) ? (cmean - cmin) / cmean : ARREST_R(0.0));
    s->margin = ARREST_R(0.0);
    if (have_runner && cmean > cmin) {
        s->margin = clamp01((runner - cmin) / (cmean - cmin));
    }
    s->angle_deg = arrest_sweep_bin_angle(best);
    if (refine) {
        /* vertex of the parabola through the minimum and its two neighbours (on the circle) */
        arrest_real_t den = cm - ARREST_R(2.0) * cmin + cp;
        if (den > ARREST_R(0.0)) {
            arrest_real_t off = ARREST_R(0.5) * (cm - cp) / den;
            off = off > ARREST_R(0.5) ? ARREST_R(0.5) : off;
            off = off < ARREST_R(-0.5) ? ARREST_R(-0.5) : off;
            s->angle_deg = arrest_wrap_deg(s->angle_deg + off * ARREST_R(ARREST_SWEEP_STEP_DEG));
        }
    }
}

static void summarise(const arrest_real_t *c, int refine, curve_summary_t *s)
{
    uint32_t b;
    uint32_t best = 0;
    arrest_real_t runner = ARREST_R(0.0);
    int have_runner = 0;
    arrest_real_t acc = ARREST_R(0.0);
    for (b = 0; b < N; b++) {
        acc += c[b];
        if (c[b] < c[best]) {
            best = b;
        }
    }
    for (b = 0; b < N; b++) {
        if (circ_dist(b, best) > ARREST_AOA_MARGIN_BINS && (!have_runner || c[b] < runner)) {
            runner = c[b];
            have_runner = 1;
        }
    }
    s->cmin = c[best];
    s->cmean = acc / (arrest_real_t)N;
    figures(s, best, s->cmin, s->cmean, have_runner, runner, refine, c[(best + N - 1) % N],
            c[(best + 1) % N]);
}

arrest_err_t arrest_aoa_cost(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                             arrest_metric_t metric, int clustered, arrest_real_t *cost)
{
    arrest_clusters_t cl;
    arrest_real_t mx = ARREST_R(0.0);
    arrest_err_t err;
    if (cost == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(cost, 0, N * sizeof(cost[0]));
    if (sweep == NULL || pattern == NULL) {
        return ARREST_ERR_NULL;
    }
    if (metric != ARREST_METRIC_L2SQ && metric != ARREST_METRIC_L1) {
        return ARREST_ERR_PARAM;
    }
    err = check_sweep(sweep, &mx);
    if (err != ARREST_OK) {
        return err;
    }
    (void)arrest_sweep_clusters(sweep, &cl);
    cost_curves(sweep, pattern, metric, &cl, mx, clustered ? NULL : cost, clustered ? cost : NULL);
    return ARREST_OK;
}

arrest_real_t arrest_aoa_blend_deg(arrest_real_t theta1_deg, arrest_real_t theta2_deg,
                                   arrest_real_t a)
{
    return arrest_wrap_deg(theta2_deg + a * arrest_wrap_deg(theta1_deg - theta2_deg));
}

static void fill_result(arrest_aoa_result_t *res, const curve_summary_t *s)
{
    res->cost_min = s->cmin;
    res->cost_mean = s->cmean;
    res->contrast = s->contrast;
    res->margin = s->margin;
}

static const arrest_aoa_config_t def_cfg = ARREST_AOA_CONFIG_INIT;

/* The estimators' common start: res cleared, NULL arguments refused, the default configuration */
static arrest_err_t begin(arrest_aoa_result_t *res, const arrest_sweep_t *sweep,
                          const arrest_pattern_t *pattern, const arrest_aoa_config_t **cfg)
{
    if (res == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(res, 0, sizeof(*res));
    if (sweep == NULL || pattern == NULL) {
        return ARREST_ERR_NULL;
    }
    if (*cfg == NULL) {
        *cfg = &def_cfg;
    }
    return ARREST_OK;
}

static int cfg_valid(const arrest_aoa_config_t *cfg)
{
    return (cfg->method == ARREST_AOA_BASIC || cfg->method == ARREST_AOA_CLUSTER ||
            cfg->method == ARREST_AOA_WEIGHTED) &&
           (cfg->metric == ARREST_METRIC_L2SQ || cfg->metric == ARREST_METRIC_L1);
}

/* eq. (11): the method's angle and figures from the two curves' summaries; a = lambda_a / mu_a */
static void finish(arrest_aoa_result_t *res, const arrest_aoa_config_t *cfg, int need1, int need2,
                   arrest_real_t a, const curve_summary_t *s1, const curve_summary_t *s2)
{
    if (cfg->method == ARREST_AOA_BASIC || (need1 && !need2)) {
        res->blend = ARREST_R(1.0);
        res->aoa_deg = s1->angle_deg;
        fill_result(res, s1);
    } else if (cfg->method == ARREST_AOA_CLUSTER) {
        res->blend = ARREST_R(0.0);
        res->aoa_deg = s2->angle_deg;
        fill_result(res, s2);
    } else {
        res->blend = a;
        res->aoa_deg = arrest_aoa_blend_deg(s1->angle_deg, s2->angle_deg, a);
        /* quality figures of the curve that carries more weight */
        fill_result(res, (a >= ARREST_R(0.5)) ? s1 : s2);
    }
}


arrest_err_t arrest_aoa_estimate_ref(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                                     const arrest_aoa_config_t *cfg, arrest_aoa_result_t *res)
{
    arrest_real_t c1[N];
    arrest_real_t c2[N];
    arrest_clusters_t cl;
    curve_summary_t s1;
    curve_summary_t s2;
    arrest_real_t mx = ARREST_R(0.0);
    arrest_real_t step = ARREST_R(ARREST_SWEEP_STEP_DEG);
    arrest_err_t err;
    int need1;
    int need2;

    memset(&s1, 0, sizeof(s1));
    memset(&s2, 0, sizeof(s2));
    err = begin(res, sweep, pattern, &cfg);
    if (err != ARREST_OK) {
        return err;
    }
    if (!cfg_valid(cfg)) {
        return ARREST_ERR_PARAM;
    }
    (void)arrest_sweep_clusters(sweep, &cl);
    res->n_valid = cl.n_valid;
    res->n_clusters = cl.n_clusters;
    res->mean_cluster_deg = cl.mean_cluster_bins * step;
    res->mean_gap_deg = cl.mean_gap_bins * step;
    err = check_sweep(sweep, &mx);
    if (err != ARREST_OK) {
        return err;
    }

    /* eq. (11): theta^1 alone when lambda_a > mu_a (this includes a sweep without gaps, mu_a = 0) */
    need1 = cfg->method != ARREST_AOA_CLUSTER;
    need2 = cfg->method == ARREST_AOA_CLUSTER ||
            (cfg->method == ARREST_AOA_WEIGHTED && !(cl.mean_cluster_bins > cl.mean_gap_bins));
    cost_curves(sweep, pattern, cfg->metric, &cl, mx, need1 ? c1 : NULL, need2 ? c2 : NULL);
    if (need1) {
        summarise(c1, cfg->refine, &s1);
        res->basic_deg = s1.angle_deg;
    }
    if (need2) {
        summarise(c2, cfg->refine, &s2);
        res->cluster_deg = s2.angle_deg;
    }
    /* when both are needed lambda_a <= mu_a, so mu_a > 0 and the ratio is in (0, 1] */
    finish(res, cfg, need1, need2,
           (need1 && need2) ? cl.mean_cluster_bins / cl.mean_gap_bins : ARREST_R(1.0), &s1, &s2);
    return ARREST_OK;
}

/* ---- the fast exact path ---- */

#if defined(__GNUC__)
#define AOA_NOINLINE __attribute__((noinline)) /* its own registers: inlined, it spills */
#else
#define AOA_NOINLINE
#endif

/* sum_{i<n} h[i] * r[i] for n a multiple of 8, in 32-bit partial sums of at most `chunk` terms (a
 * multiple of 8 chosen so that they cannot overflow; 0: 64-bit terms throughout). Written as the
 * plain loop that compilers vectorise where the target has SIMD (SSE2, NEON), unrolled by eight
 * by hand elsewhere (the compiler at -Os would not unroll). Define ARREST_NO_SIMD to take the
 * portable code everywhere (make test runs the unit tests so, to cover the Cortex-M3's paths). */
#if (defined(__SSE2__) || defined(__ARM_NEON) || defined(__ALTIVEC__)) && !defined(ARREST_NO_SIMD)
#define AOA_VECTOR_LOOP 1
#else
#define AOA_VECTOR_LOOP 0
#endif
static int64_t dot_band(const int16_t *h, const int16_t *r, uint32_t n, uint32_t chunk)
{
    int64_t x = 0;
    uint32_t i;
    if (chunk == 0) {
        for (i = 0; i < n; i++) {
            x += (int64_t)((int32_t)h[i] * r[i]);
        }
        return x;
    }
    while (n > 0) {
        uint32_t m = n < chunk ? n : chunk;
        int32_t s = 0;
#if AOA_VECTOR_LOOP
        for (i = 0; i < (m & ~7u); i++) {
            s += (int32_t)h[i] * r[i];
        }
#else
        for (i = 0; i < m; i += 8) {
            s += (int32_t)h[i] * r[i];
            s += (int32_t)h[i + 1] * r[i + 1];
            s += (int32_t)h[i + 2] * r[i + 2];
            s += (int32_t)h[i + 3] * r[i + 3];
            s += (int32_t)h[i + 4] * r[i + 4];
            s += (int32_t)h[i + 5] * r[i + 5];
            s += (int32_t)h[i + 6] * r[i + 6];
            s += (int32_t)h[i + 7] * r[i + 7];
        }
#endif
        x += s;
        h += m;
        r += m;
        n -= m;
    }
    return x;
}

/* One cost curve followed online: exact argmin, sum, and the minimum's two neighbours (for the
 * parabolic refinement), without storing the curve. */
typedef struct {
    int64_t best;
    int64_t left;
    int64_t right;
    int64_t first;
    int64_t prev;
    int64_t sum;
    uint32_t arg;
    uint32_t sum_shift; /* the sum adds c >> sum_shift, so that N costs <= bound cannot overflow */
    int want_right;
} track_t;

static void track_init(track_t *t, uint64_t bound)
{
    memset(t, 0, sizeof(*t));
    t->best = INT64_MAX;
    while ((bound >> t->sum_shift) > (uint64_t)INT64_MAX / N) {
        t->sum_shift++;
    }
}

static void track_add(track_t *t, uint32_t b, int64_t c)
{
    if (t->want_right) {
        t->right = c;
        t->want_right = 0;
    }
    if (b == 0) {
        t->first = c;
    }
    if (c < t->best) {
        t->best = c;
        t->arg = b;
        t->left = t->prev; /* for b = 0 fixed at the end */
        t->want_right = 1;
    }
    t->prev = c;
    t->sum += c >> t->sum_shift;
}

#if defined(__SSE2__) && !defined(ARREST_NO_SIMD) && ARREST_SWEEP_BINS % 8 == 0
/* the same as track_add() for b = 0 .. N-1 and track_end(), from a stored curve */
static void track_array(track_t *t, const uint64_t *a)
{
    uint32_t b;
    uint32_t arg = 0;
    uint64_t m[4];
    uint64_t best;
    int64_t sum = 0;
    uint32_t sh = t->sum_shift;
    /* four independent minima and one pass (N is a multiple of 8 here): no branch to mispredict,
     * no chain of dependent compares */
    m[0] = a[0];
    m[1] = a[1];
    m[2] = a[2];
    m[3] = a[3];
    for (b = 0; b < N; b += 4) {
        m[0] = a[b] < m[0] ? a[b] : m[0];
        m[1] = a[b + 1] < m[1] ? a[b + 1] : m[1];
        m[2] = a[b + 2] < m[2] ? a[b + 2] : m[2];
        m[3] = a[b + 3] < m[3] ? a[b + 3] : m[3];
        sum += (int64_t)((a[b] >> sh) + (a[b + 1] >> sh) + (a[b + 2] >> sh) + (a[b + 3] >> sh));
    }
    best = m[0] < m[1] ? m[0] : m[1];
    best = m[2] < best ? m[2] : best;
    best = m[3] < best ? m[3] : best;
    while (a[arg] != best) {
        arg++; /* the first minimum */
    }
    t->sum = sum;
    t->best = (int64_t)best;
    t->arg = arg;
    t->left = (int64_t)a[(arg + N - 1) % N];
    t->right = (int64_t)a[(arg + 1) % N];
    t->first = (int64_t)a[0];
    t->prev = (int64_t)a[N - 1];
    t->want_right = 0;
}
#endif

static void track_end(track_t *t)
{
    if (t->arg == 0) {
        t->left = t->prev; /* cost at N - 1 */
    }
    if (t->want_right) {
        t->right = t->first; /* best at N - 1: its right neighbour is bin 0 */
    }
}

#if ARREST_AOA_X86
static arrest_simd_t simd_level(void);
#endif

#if defined(__SSE2__) && !defined(ARREST_NO_SIMD) && ARREST_SWEEP_BINS % 8 == 0
/* track_array() and, unless curve is NULL, curve[b] = a[b] >> shift */
static void track_stored(track_t *t, const uint64_t *a, uint32_t shift, uint32_t *curve)
{
    uint32_t b;
#if ARREST_AOA_X86
    if (simd_level() >= ARREST_SIMD_AVX2) {
        uint64_t best;
        memset(t, 0, offsetof(track_t, arg));
        arrest_aoa_scan_avx2(a, t->sum_shift, shift, curve, &best, &t->arg, &t->sum);
        t->best = (int64_t)best;
        t->left = (int64_t)a[(t->arg + N - 1) % N];
        t->right = (int64_t)a[(t->arg + 1) % N];
        t->first = (int64_t)a[0];
        t->prev = (int64_t)a[N - 1];
        t->want_right = 0;
        return;
    }
#endif
    track_array(t, a);
    for (b = 0; b < N && curve != NULL; b++) {
        curve[b] = (uint32_t)(a[b] >> shift);
    }
}
#endif

/* Quality figures of a tracked curve. `stored` (the curve >> shift) gives the runner-up for the
 * margin; unit converts a cost to dB^2 per unit weight. */
static void summarise_fast(const track_t *t, const uint32_t *stored, uint32_t shift, int refine,
                           arrest_real_t unit, curve_summary_t *s)
{
    uint32_t b;
    uint32_t runner = UINT32_MAX;
    arrest_real_t cmin = (arrest_real_t)t->best;
    arrest_real_t cmean = (arrest_real_t)t->sum * (arrest_real_t)((int64_t)1 << t->sum_shift) /
                          (arrest_real_t)N;
    int have_runner = stored != NULL && N > 2 * ARREST_AOA_MARGIN_BINS + 1;
    if (have_runner) {
        /* the bins more than ARREST_AOA_MARGIN_BINS from the minimum: arg + M + 1 on, N - 2M - 1
         * of them round the circle */
        uint32_t n = N - 2 * ARREST_AOA_MARGIN_BINS - 1;
        for (b = (t->arg + ARREST_AOA_MARGIN_BINS + 1) % N; b < N && n > 0; b++, n--) {
            runner = stored[b] < runner ? stored[b] : runner;
        }
        for (b = 0; n > 0; b++, n--) {
            runner = stored[b] < runner ? stored[b] : runner;
        }
    }
    figures(s, t->arg, cmin, cmean, have_runner, (arrest_real_t)((uint64_t)runner << shift), refine,
            (arrest_real_t)t->left, (arrest_real_t)t->right);
    s->cmin = cmin * unit;
    s->cmean = cmean * unit;
}

static int32_t q7_of(const arrest_sweep_t *sweep, uint32_t i)
{
    /* round(128 * sum / count), half away from zero */
    int32_t num = 256 * sweep->sum[i];
    int32_t den = 2 * (int32_t)sweep->count[i];
    if (den == 2) {
        return 128 * sweep->sum[i]; /* one sample: no division */
    }
    return (num >= 0) ? (num + den / 2) / den : -((-num + den / 2) / den);
}

/* The costs of one bearing from the packed sample records. The records come in groups (clusters of
 * one length L_m, ascending); T_m, the running sum of (2 r' - g)^2 up to the end of group m, gives
 * eq. (9)'s cost c1 = T_M and eq. (10)'s c2 = sum_m w_m (T_m - T_(m-1)) = sum_m dw[m] T_m with
 * dw[m] = w_m - w_(m+1) >= 0 (w_(M+1) = 0), one multiply per group (skipped when dw is NULL).
 * A record is (-r') << 16 | offset with r' in 1/128 dB, and gb the pattern row of the bearing, so
 * e = gb[offset] + 2 (-r') = g - 2 r' in 1/256 dB, |e| < 2^16, e^2 < 2^31 (the L1 metric sums
 * |e| instead, in 1/256 dB). Unrolled by four with
 * each group's remainder entered in the middle of the loop (Duff's device): the compiler at -Os
 * would not unroll, and a remainder loop per group costs more than the group's samples when the
 * clusters are short. */
#define AOA_STEP(TERM)                                            \
    do {                                                          \
        uint32_t r_ = *p++;                                       \
        int32_t e_ = gb[r_ & 0xFFFFu] + (int32_t)(r_ >> 15);      \
        t += TERM(e_);                                            \
    } while (0)
#define AOA_SQ(e) ((int64_t)(e) * (e))
#define AOA_ABS(e) ((int64_t)((e) < 0 ? -(e) : (e)))

/* the function for one per-sample distance D(e): costs_at for e^2, costs_at_l1 for |e| */
#define AOA_COSTS_AT(NAME, TERM)                                                                  \
    static AOA_NOINLINE void NAME(const int16_t *gb, const uint32_t *rec, const uint16_t *cnt,     \
                                  const uint32_t *dw, uint32_t ncls, int64_t *c1, int64_t *c2)    \
    {                                                                                             \
        const uint32_t *p = rec;                                                                  \
        int64_t t = 0;                                                                            \
        uint64_t a2 = 0;                                                                          \
        uint32_t m;                                                                               \
        for (m = 0; m < ncls; m++) {                                                              \
            uint32_t n = cnt[m]; /* >= 1: a group is never empty */                               \
            uint32_t it = (n + 3u) / 4u;                                                          \
            switch (n & 3u) {                                                                     \
            case 0:                                                                               \
                do {                                                                              \
                    AOA_STEP(TERM);                                                               \
                    /* fall through */                                                            \
                case 3:                                                                           \
                    AOA_STEP(TERM);                                                               \
                    /* fall through */                                                            \
                case 2:                                                                           \
                    AOA_STEP(TERM);                                                               \
                    /* fall through */                                                            \
                case 1:                                                                           \
                    AOA_STEP(TERM);                                                               \
                } while (--it > 0);                                                               \
                break;                                                                            \
            default:                                                                              \
                break;                                                                            \
            }                                                                                     \
            if (dw != NULL) {                                                                     \
                a2 += (uint64_t)t * dw[m];                                                        \
            }                                                                                     \
        }                                                                                         \
        *c1 = t;                                                                                  \
        *c2 = (int64_t)a2;                                                                        \
    }

AOA_COSTS_AT(costs_at, AOA_SQ)
#undef AOA_COSTS_AT

/* the same for the L1 metric, |e| per term, not unrolled (a non-default option: small code) */
static void costs_at_l1(const int16_t *gb, const uint32_t *rec, const uint16_t *cnt,
                        const uint32_t *dw, uint32_t ncls, int64_t *c1, int64_t *c2)
{
    const uint32_t *p = rec;
    int64_t t = 0;
    uint64_t a2 = 0;
    uint32_t m;
    for (m = 0; m < ncls; m++) {
        uint32_t n = cnt[m];
        while (n-- > 0) {
            AOA_STEP(AOA_ABS);
        }
        if (dw != NULL) {
            a2 += (uint64_t)t * dw[m];
        }
    }
    *c1 = t;
    *c2 = (int64_t)a2;
}
#undef AOA_SQ
#undef AOA_ABS
#undef AOA_STEP

#if defined(__SSE2__) && !defined(ARREST_NO_SIMD) && ARREST_SWEEP_BINS % 8 == 0
#include <emmintrin.h>
#define AOA_SSE2 1
/* The sample path for all bearings at once on a host with SSE2, the same exact integers: records
 * in pairs, each pair's two rows of e = g + 2 (-r') (int16: the caller checks 2 rmax < 2^15)
 * interleaved so that one pmaddwd gives e0^2 + e1^2 for four bearings (two pairs per pass where
 * they allow); the 32-bit lanes (unsigned, < 2^32) are added for at most `per` pairs (so that
 * they cannot overflow), then into the 64-bit costs:
 * c1 += the lanes, c2 += w[m] * the lanes (w NULL: c2 stays 0). c1 and c2 (16-byte aligned)
 * receive the N costs. */
static void costs_all_sse2(const int16_t *gq, const uint32_t *rec, const uint16_t *cnt,
                           const uint32_t *w, uint32_t ncls, uint32_t per, uint64_t *c1,
                           uint64_t *c2)
{
    uint32_t tmp[N] __attribute__((aligned(16)));
    uint32_t m;
    uint32_t b;
    const uint32_t *p = rec;
    for (b = 0; b < N; b++) {
        c1[b] = 0;
        c2[b] = 0;
        tmp[b] = 0;
    }
    for (m = 0; m < ncls; m++) {
        uint32_t n = cnt[m];
        uint32_t done = 0;
        while (n > 0) {
            if (n >= 4 && done + 2 <= per) {
                /* two pairs in one pass: one read-modify-write of the lane sums */
                const int16_t *g0 = gq + (p[0] & 0xFFFFu);
                const int16_t *g1 = gq + (p[1] & 0xFFFFu);
                const int16_t *g2 = gq + (p[2] & 0xFFFFu);
                const int16_t *g3 = gq + (p[3] & 0xFFFFu);
                __m128i v0 = _mm_set1_epi16((int16_t)(p[0] >> 15));
                __m128i v1 = _mm_set1_epi16((int16_t)(p[1] >> 15));
                __m128i v2 = _mm_set1_epi16((int16_t)(p[2] >> 15));
                __m128i v3 = _mm_set1_epi16((int16_t)(p[3] >> 15));
                for (b = 0; b < N; b += 8) {
                    __m128i e0 = _mm_add_epi16(_mm_loadu_si128((const __m128i *)(const void *)(g0 + b)), v0);
                    __m128i e1 = _mm_add_epi16(_mm_loadu_si128((const __m128i *)(const void *)(g1 + b)), v1);
                    __m128i e2 = _mm_add_epi16(_mm_loadu_si128((const __m128i *)(const void *)(g2 + b)), v2);
                    __m128i e3 = _mm_add_epi16(_mm_loadu_si128((const __m128i *)(const void *)(g3 + b)), v3);
                    __m128i lo = _mm_unpacklo_epi16(e0, e1);
                    __m128i hi = _mm_unpackhi_epi16(e0, e1);
                    __m128i lo2 = _mm_unpacklo_epi16(e2, e3);
                    __m128i hi2 = _mm_unpackhi_epi16(e2, e3);
                    __m128i *t = (__m128i *)(void *)(tmp + b);
                    t[0] = _mm_add_epi32(t[0], _mm_add_epi32(_mm_madd_epi16(lo, lo), _mm_madd_epi16(lo2, lo2)));
                    t[1] = _mm_add_epi32(t[1], _mm_add_epi32(_mm_madd_epi16(hi, hi), _mm_madd_epi16(hi2, hi2)));
                }
                p += 4;
                n -= 4;
                done += 2;
            } else {
                uint32_t r0 = p[0];
                uint32_t r1 = n > 1 ? p[1] : 0;
                const int16_t *g0 = gq + (r0 & 0xFFFFu);
                const int16_t *g1 = gq + (r1 & 0xFFFFu);
                __m128i v0 = _mm_set1_epi16((int16_t)(r0 >> 15));
                __m128i v1 = _mm_set1_epi16((int16_t)(r1 >> 15));
                /* a lone last record pairs with a row of zeros */
                __m128i k1 = n > 1 ? _mm_set1_epi16(-1) : _mm_setzero_si128();
                for (b = 0; b < N; b += 8) {
                    __m128i e0 = _mm_add_epi16(_mm_loadu_si128((const __m128i *)(const void *)(g0 + b)), v0);
                    __m128i e1 = _mm_and_si128(
                        _mm_add_epi16(_mm_loadu_si128((const __m128i *)(const void *)(g1 + b)), v1), k1);
                    __m128i lo = _mm_unpacklo_epi16(e0, e1);
                    __m128i hi = _mm_unpackhi_epi16(e0, e1);
                    __m128i *t = (__m128i *)(void *)(tmp + b);
                    t[0] = _mm_add_epi32(t[0], _mm_madd_epi16(lo, lo));
                    t[1] = _mm_add_epi32(t[1], _mm_madd_epi16(hi, hi));
                }
                p += n > 1 ? 2 : 1;
                n -= n > 1 ? 2 : 1;
                done += 1;
            }
            if (done == per || n == 0) {
                /* c1 += tmp, c2 += w[m] tmp in 64-bit lanes (tmp < 2^32, w < 2^31) */
                __m128i wv = _mm_set1_epi32((int32_t)(w != NULL ? w[m] : 0));
                __m128i z = _mm_setzero_si128();
                for (b = 0; b < N; b += 4) {
                    __m128i t = _mm_load_si128((const __m128i *)(const void *)(tmp + b));
                    __m128i *d1 = (__m128i *)(void *)(c1 + b);
                    d1[0] = _mm_add_epi64(d1[0], _mm_unpacklo_epi32(t, z));
                    d1[1] = _mm_add_epi64(d1[1], _mm_unpackhi_epi32(t, z));
                    if (w != NULL) {
                        __m128i *d2 = (__m128i *)(void *)(c2 + b);
                        __m128i p02 = _mm_mul_epu32(t, wv);
                        __m128i p13 = _mm_mul_epu32(_mm_srli_epi64(t, 32), wv);
                        d2[0] = _mm_add_epi64(d2[0], _mm_unpacklo_epi64(p02, p13));
                        d2[1] = _mm_add_epi64(d2[1], _mm_unpackhi_epi64(p02, p13));
                    }
                    _mm_store_si128((__m128i *)(void *)(tmp + b), z);
                }
                done = 0;
            }
        }
    }
}
#else
#define AOA_SSE2 0
#endif

#if ARREST_AOA_X86
static arrest_simd_t simd_want = ARREST_SIMD_AUTO;

/* the implementation in effect: the one asked for, or the best the processor has */
static arrest_simd_t simd_level(void)
{
    arrest_simd_t best = ARREST_SIMD_SSE2;
    if (__builtin_cpu_supports("avx2")) {
        best = ARREST_SIMD_AVX2;
        if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw")) {
            best = ARREST_SIMD_AVX512;
        }
    }
    return (simd_want == ARREST_SIMD_AUTO || simd_want > best) ? best : simd_want;
}
#endif

#if ARREST_AOA_X86
#define AOA_LEVEL() simd_level()
/* a sweep without gaps whose bins have one sample each: the means with AVX2 */
#define AOA_MEANS_FAST(sw, q, lo, hi) \
    (simd_level() >= ARREST_SIMD_AVX2 && arrest_aoa_means_avx2((sw)->sum, (sw)->count, q, lo, hi))
#else
#define AOA_MEANS_FAST(sw, q, lo, hi) 0
#define AOA_LEVEL() ARREST_SIMD_SSE2 /* SSE2 without the GNU built-ins: compiled in, always taken */
#endif

arrest_simd_t arrest_aoa_simd(arrest_simd_t want)
{
#if ARREST_AOA_X86
    simd_want = want;
    return simd_level();
#else
    (void)want;
    return ARREST_SIMD_PORTABLE;
#endif
}

/* smallest right shift that brings every value <= bound below 2^32 */
static uint32_t shift_for(uint64_t bound)
{
    uint32_t s = 0;
    while ((bound >> s) >= 0xFFFFFFFFull) {
        s++;
    }
    return s;
}

/* eq. (10)'s weights 1/L for the cluster lengths L of the sweep as integers D / L over a common
 * denominator D: exact (D = the least common multiple of the lengths) when D * ncl * emax2 stays
 * below 2^62, so that no weighted cost can overflow (the usual case); otherwise D is the largest
 * power of two that keeps that bound and each weight is rounded down. */
static int64_t weight_den(const uint16_t *len_of, uint32_t ncls, uint32_t ncl, uint64_t emax2)
{
    uint64_t limit = ((uint64_t)1 << 62) / ((uint64_t)ncl * emax2);
    if (limit > ((uint64_t)1 << 31)) {
        limit = (uint64_t)1 << 31; /* the weights are 32-bit */
    }
    uint64_t d = 1;
    uint32_t m;
    for (m = 0; m < ncls && d <= limit; m++) {
        uint32_t x = (uint32_t)d; /* d <= limit <= 2^31 here */
        uint32_t y = len_of[m];
        while (y != 0) {
            uint32_t t = x % y;
            x = y;
            y = t;
        }
        d = d / x * len_of[m];
    }
    if (d <= limit) {
        return (int64_t)d;
    }
    d = 1;
    while (2 * d <= limit) {
        d *= 2;
    }
    return (int64_t)d;
}

arrest_err_t arrest_aoa_estimate_ws(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                                    const arrest_aoa_config_t *cfg, arrest_aoa_work_t *work,
                                    arrest_aoa_result_t *res)
{
    bin_t cl_start[NC];     /* per cluster: first bin */
    bin_t cl_len[NC];       /* per cluster: length */
    uint16_t cls_len[NCLS]; /* per group of equal cluster length: the length */
    uint16_t cls_cnt[NCLS]; /* per group: its samples */
    uint32_t cls_dw[NCLS];  /* per group: eq. (10)'s weight D / length less the next group's */
#if AOA_SSE2
    uint32_t cls_w[NCLS];   /* per group: eq. (10)'s weight D / length */
#endif
    int32_t *q7;
    int32_t qmax = INT32_MIN;
    int32_t qmin = INT32_MAX;
    int32_t rmax = 0;
    int32_t gmax = 0;
    uint32_t ncl = 0;
    uint32_t ncls = 0;
    uint32_t nv;
    uint32_t k;
    uint32_t b;
    uint32_t c;
    uint32_t shift;
    uint32_t shift2 = 0;
    uint64_t emax2;
    int64_t wden = 1;
    track_t t1;
    track_t t2;
    curve_summary_t s1;
    curve_summary_t s2;
    arrest_real_t step = ARREST_R(ARREST_SWEEP_STEP_DEG);
    arrest_real_t lam;
    arrest_real_t mu;
    arrest_real_t a = ARREST_R(1.0);
    arrest_real_t dummy;
    int need1;
    int need2;
    int store2;
    int l1;
    arrest_err_t err;

    memset(&s1, 0, sizeof(s1));
    memset(&s2, 0, sizeof(s2));
    err = begin(res, sweep, pattern, &cfg);
    if (err != ARREST_OK) {
        return err;
    }
    l1 = cfg->metric == ARREST_METRIC_L1;
    if (work == NULL) {
        return ARREST_ERR_NULL;
    }
    if (!cfg_valid(cfg)) {
        return ARREST_ERR_PARAM;
    }

    /* clusters on the circle, walked from a cluster start (as arrest_sweep_clusters) */
    nv = sweep->n_valid;
    /* the bins' means in 1/128 dB, kept in the curve's space until the costs overwrite them */
    q7 = (int32_t *)work->curve;
    if (nv == N) {
        if (!AOA_MEANS_FAST(sweep, q7, &qmin, &qmax)) {
            for (k = 0; k < N; k++) {
                int32_t q = q7_of(sweep, k);
                q7[k] = q;
                qmax = q > qmax ? q : qmax;
                qmin = q < qmin ? q : qmin;
            }
        }
        cl_start[0] = 0;
        cl_len[0] = (bin_t)N;
        ncl = 1;
    } else if (nv > 0) {
        uint32_t start = 0;
        uint32_t i;
        int prev_valid = 0; /* bin start - 1 is missing */
        while (start < N && !(sweep->count[start] > 0 && sweep->count[(start + N - 1) % N] == 0)) {
            start++;
        }
        i = start < N ? start : 0; /* (no cluster start: n_valid disagrees with the counts) */
        for (k = 0; k < N; k++) {
            int valid = sweep->count[i] > 0;
            if (valid) {
                int32_t q = q7_of(sweep, i);
                q7[i] = q;
                qmax = q > qmax ? q : qmax;
                qmin = q < qmin ? q : qmin;
                if (!prev_valid) {
                    cl_start[ncl] = (bin_t)i;
                    cl_len[ncl] = 0;
                    ncl++;
                }
                cl_len[ncl - 1]++;
            }
            prev_valid = valid;
            i = (i + 1 == N) ? 0 : i + 1;
        }
    }
    res->n_valid = (uint16_t)nv;
    res->n_clusters = (uint16_t)ncl;
    lam = ncl ? (arrest_real_t)nv / (arrest_real_t)ncl : ARREST_R(0.0);
    mu = (ncl && nv < N) ? (arrest_real_t)(N - nv) / (arrest_real_t)ncl : ARREST_R(0.0);
    res->mean_cluster_deg = lam * step;
    res->mean_gap_deg = mu * step;
    if (nv == 0) {
        return ARREST_ERR_EMPTY;
    }
    if (nv < ARREST_AOA_MIN_VALID) {
        return ARREST_ERR_TOO_FEW;
    }
    if (qmax == qmin) {
        /* equal on the 1/128 dB grid: flat unless the means differ by less than that, which
         * the floating-point check decides, as in the reference */
        err = check_sweep(sweep, &dummy);
        if (err != ARREST_OK) {
            return err;
        }
    }

    /* eq. (11): theta^1 alone when lambda_a > mu_a (this includes a sweep without gaps) */
    need1 = cfg->method != ARREST_AOA_CLUSTER;
    need2 = cfg->method == ARREST_AOA_CLUSTER || (cfg->method == ARREST_AOA_WEIGHTED && !(lam > mu));
    if (need1 && need2) {
        a = lam / mu;
    }
    /* the curve whose figures are reported is stored for its runner-up */
    store2 = need2 && !(need1 && a >= ARREST_R(0.5));

    /* r' = r - max(r) (eq. (8)) in 1/128 dB: r' >= -rmax; the pattern >= floor_q = -gmax */
    rmax = qmax - qmin;
    gmax = -(int32_t)pattern->floor_q;
    /* |2 r' - g| <= max(2 rmax, gmax): both are <= 0 */
    /* emax2: the largest term, e^2 (L2) or |e| (L1) */
    emax2 = (uint64_t)(2 * rmax > gmax ? 2 * rmax : gmax);
    emax2 = l1 ? emax2 : emax2 * emax2;
    shift = shift_for((uint64_t)nv * emax2);

    track_init(&t1, (uint64_t)nv * emax2);
    track_init(&t2, 0);
    if (!l1 && !need2 && 3 * (uint32_t)pattern->band_len + 12 * ncl < 5 * nv) {
        /* Basic curve only, dense sweep: the cross-correlation runs over the pattern's band above
         * its floor, the floor's share being floor * sum(R). The samples are laid out by bin (0
         * where missing); sum G^2 comes per cluster from windows of the prefix sum, and
         * 4 sum R^2 + sum G^2 - 4 sum R G = sum (2R - G)^2, the same exact integers as the sample
         * path (R in 1/128 dB, G in 1/256 dB). */
        int16_t *rr = work->s.rr;
        int64_t sum_r = 0;
        int64_t const1 = 0;
        uint32_t lenp = ((uint32_t)pattern->band_len + 7u) & ~7u;
        /* every product h * r' is in [-gmax * rmax, 0]: partial sums of `chunk` terms fit 32 bits */
        uint64_t maxprod = (uint64_t)gmax * (uint64_t)rmax;
        uint32_t chunk = (uint32_t)(((uint64_t)INT32_MAX / maxprod) & ~(uint64_t)7u);
        chunk = chunk > 0xFFFFu ? 0xFFF8u : chunk;
        b = 0;
#if ARREST_AOA_X86
        if (nv == N && chunk > 0 && rmax < 32768 && simd_level() >= ARREST_SIMD_AVX2) {
            /* every bearing's cost at once */
            uint64_t a1[N];
            arrest_aoa_band_full_avx2(pattern->band_h, lenp, pattern->floor_q,
                                      pattern->g2_prefix[N], q7, qmax,
                                      (uint32_t)(N + N / 2 - pattern->band_lo) % N, chunk,
                                      simd_level() >= ARREST_SIMD_AVX512, rr, a1);
            track_stored(&t1, a1, shift, work->curve);
            b = N; /* done */
        }
#endif
        for (k = 0; k < N && b == 0; k++) {
            int32_t r = (sweep->count[k] > 0) ? q7[k] - qmax : 0;
            sum_r += r;
            const1 += 4 * (int64_t)r * r;
        }
        for (k = 0; k < N && b == 0; k++) {
            uint32_t bin = N - 1 - k;
            rr[k] = (int16_t)((sweep->count[bin] > 0) ? q7[bin] - qmax : 0);
        }
        for (k = N; k < 2 * N + 8 && b == 0; k++) {
            rr[k] = rr[k - N];
        }
        for (; b < N; b++) {
            int64_t e = 0;
            /* band bin j = band_lo + i meets sample k0 - i, k0 = (b - band_lo + N/2) mod N, which
             * is rr[N - 1 - k0 + i] */
            uint32_t k0 = (b + N + N / 2 - pattern->band_lo) % N;
            int64_t x = (int64_t)pattern->floor_q * sum_r +
                        dot_band(pattern->band_h, &rr[N - 1 - k0], lenp, chunk);
            int64_t c1;
            /* a sweep without gaps meets every pattern bin whatever the bearing */
            if (nv == N) {
                e = pattern->g2_prefix[N];
            }
            for (c = 0; c < ncl && nv < N; c++) {
                int32_t j0 = (int32_t)((b + N + N / 2 - cl_start[c]) % N);
                int32_t l = cl_len[c];
                int32_t m1 = (l < j0 + 1) ? l : j0 + 1;
                e += pattern->g2_prefix[j0 + 1] - pattern->g2_prefix[j0 + 1 - m1];
                if (m1 < l) {
                    e += pattern->g2_prefix[N] - pattern->g2_prefix[N - (l - m1)];
                }
            }
            c1 = const1 + e - 4 * x;
            track_add(&t1, b, c1);
            work->curve[b] = (uint32_t)((uint64_t)c1 >> shift);
        }
    } else {
        /* The sample path: one record per valid sample, grouped by cluster length (ascending),
         * so that for every bearing the partial sums S_m of the groups give eq. (9)'s cost
         * sum_m S_m and eq. (10)'s cost D * sum_m S_m / L_m (costs_at, costs_all_sse2). */
        uint32_t *rec = work->s.rec;
        uint32_t prev = 0;
        uint32_t nrec = 0;
        uint32_t m;
        for (;;) {
            uint32_t len = 0xFFFFu;
            uint32_t cnt = 0;
            for (c = 0; c < ncl; c++) {
                len = (cl_len[c] > prev && cl_len[c] < len) ? cl_len[c] : len;
            }
            if (len == 0xFFFFu) {
                break;
            }
            for (c = 0; c < ncl; c++) {
                cnt += (cl_len[c] == len) ? len : 0u;
            }
            cls_len[ncls] = (uint16_t)len;
            cls_cnt[ncls] = (uint16_t)cnt;
            ncls++;
            prev = len;
        }
        for (m = 0; m < ncls; m++) {
            uint32_t len = cls_len[m];
            for (c = 0; c < ncl; c++) {
                if (cl_len[c] != len) {
                    continue;
                }
                uint32_t bin = cl_start[c];
                for (k = 0; k < len; k++) {
                    uint32_t rneg = (uint32_t)(qmax - q7[bin]);
                    /* pattern index of (beta_b - phi_bin) = b + (N/2 - bin) mod N */
                    uint32_t off = (bin <= N / 2) ? N / 2 - bin : N + N / 2 - bin;
                    rec[nrec++] = (rneg << 16) | off;
                    bin = (bin + 1 == N) ? 0 : bin + 1;
                }
            }
        }
        if (need2) {
            wden = weight_den(cls_len, ncls, ncl, emax2);
            for (m = 0; m < ncls; m++) {
                /* the weights fall with the length, also when rounded down */
                cls_dw[m] = (uint32_t)(wden / cls_len[m] - (m + 1 < ncls ? wden / cls_len[m + 1] : 0));
#if AOA_SSE2
                cls_w[m] = (uint32_t)(wden / cls_len[m]);
#endif
            }
            /* c2 <= sum over clusters of L * emax2 * D / L = ncl * D * emax2 */
            shift2 = shift_for((uint64_t)ncl * (uint64_t)wden * emax2);
            track_init(&t2, (uint64_t)ncl * (uint64_t)wden * emax2);
        }
#if AOA_SSE2
        if (!l1 && 2 * rmax < 32768 && AOA_LEVEL() >= ARREST_SIMD_SSE2) {
            uint64_t a1[N] __attribute__((aligned(16)));
            uint64_t a2[N] __attribute__((aligned(16)));
            /* pairs per 32-bit lane sum: each adds at most 2 emax2 */
            uint64_t per = (uint64_t)UINT32_MAX / (2 * emax2);
            per = per > 0xFFFFu ? 0xFFFFu : per;
#if ARREST_AOA_X86
            if (simd_level() >= ARREST_SIMD_AVX2) {
                arrest_aoa_samples_avx2(pattern->g_q, rec, cls_cnt, need2 ? cls_w : NULL, ncls,
                                        (uint32_t)per, a1, a2);
            } else
#endif
            {
                costs_all_sse2(pattern->g_q, rec, cls_cnt, need2 ? cls_w : NULL, ncls,
                               (uint32_t)per, a1, a2);
            }
            if (need1) {
                track_stored(&t1, a1, shift, store2 ? NULL : work->curve);
            }
            if (need2) {
                track_stored(&t2, a2, shift2, store2 ? work->curve : NULL);
            }
            b = N; /* done */
        } else {
            b = 0;
        }
#else
        b = 0;
#endif
        for (; b < N; b++) {
            int64_t c1;
            int64_t c2;
            if (l1) {
                costs_at_l1(&pattern->g_q[b], rec, cls_cnt, need2 ? cls_dw : NULL, ncls, &c1, &c2);
            } else {
                costs_at(&pattern->g_q[b], rec, cls_cnt, need2 ? cls_dw : NULL, ncls, &c1, &c2);
            }
            if (need1) {
                track_add(&t1, b, c1);
            }
            if (need2) {
                track_add(&t2, b, c2);
            }
            work->curve[b] = store2 ? (uint32_t)((uint64_t)c2 >> shift2) : (uint32_t)((uint64_t)c1 >> shift);
        }
    }
    track_end(&t1);
    track_end(&t2);

    {
        /* back to dB^2 (dB for L1) per unit weight, as the reference reports (costs are in
         * (1/256 dB)^2, 1/256 dB) */
        arrest_real_t unit = ARREST_R(1.0) / (l1 ? ARREST_R(256.0) : ARREST_R(65536.0));
        if (need1) {
            summarise_fast(&t1, store2 ? NULL : work->curve, shift, cfg->refine,
                           unit / (arrest_real_t)nv, &s1);
            res->basic_deg = s1.angle_deg;
        }
        if (need2) {
            /* t2 runs on c2 = D * sum_m S_m / L_m */
            arrest_real_t u2 = unit / (arrest_real_t)wden / (arrest_real_t)ncl;
            summarise_fast(&t2, store2 ? work->curve : NULL, shift2, cfg->refine, u2, &s2);
            res->cluster_deg = s2.angle_deg;
        }
    }
    finish(res, cfg, need1, need2, a, &s1, &s2);
    return ARREST_OK;
}

arrest_err_t arrest_aoa_estimate(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                                 const arrest_aoa_config_t *cfg, arrest_aoa_result_t *res)
{
    arrest_aoa_work_t work;
    return arrest_aoa_estimate_ws(sweep, pattern, cfg, &work, res);
}
