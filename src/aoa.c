/*
 * Angle of arrival by pattern correlation: eq. (8) normalisation, eq. (9) basic, eq. (10)
 * clustering, eq. (11) weighted average. This is the straightforward floating-point
 * implementation, the reference any faster path is compared against.
 */
#include "arrest/aoa.h"

#include <string.h>

#include "mathx.h"

#define N ARREST_SWEEP_BINS
#define NC (ARREST_SWEEP_BINS / 2)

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
    s->best = best;
    s->cmin = c[best];
    s->cmean = acc / (arrest_real_t)N;
    s->contrast = clamp01((s->cmean > ARREST_R(0.0)) ? (s->cmean - s->cmin) / s->cmean : ARREST_R(0.0));
    if (have_runner && s->cmean > s->cmin) {
        arrest_real_t m = (runner - s->cmin) / (s->cmean - s->cmin);
        s->margin = (m > ARREST_R(1.0)) ? ARREST_R(1.0) : m;
    } else {
        s->margin = ARREST_R(0.0);
    }
    s->angle_deg = arrest_sweep_bin_angle(best);
    if (refine) {
        /* vertex of the parabola through the minimum and its two neighbours (on the circle) */
        arrest_real_t cm = c[(best + N - 1) % N];
        arrest_real_t c0 = c[best];
        arrest_real_t cp = c[(best + 1) % N];
        arrest_real_t den = cm - ARREST_R(2.0) * c0 + cp;
        if (den > ARREST_R(0.0)) {
            arrest_real_t off = ARREST_R(0.5) * (cm - cp) / den;
            if (off > ARREST_R(0.5)) {
                off = ARREST_R(0.5);
            }
            if (off < ARREST_R(-0.5)) {
                off = ARREST_R(-0.5);
            }
            s->angle_deg = arrest_wrap_deg(s->angle_deg + off * ARREST_R(ARREST_SWEEP_STEP_DEG));
        }
    }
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

    if (res == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(res, 0, sizeof(*res));
    memset(&s1, 0, sizeof(s1));
    memset(&s2, 0, sizeof(s2));
    if (sweep == NULL || pattern == NULL) {
        return ARREST_ERR_NULL;
    }
    if (cfg == NULL) {
        cfg = &def_cfg;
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

/* sum_{i<n} r[i] * g[-i]: the cross-correlation of a run of valid samples with the pattern read
 * backwards; unrolled by four (the compiler at -Os would not) */
static int64_t xcorr_down(const int16_t *r, const int16_t *g, int32_t n)
{
    int64_t x = 0;
    while (n >= 4) {
        x += (int32_t)r[0] * g[0];
        x += (int32_t)r[1] * g[-1];
        x += (int32_t)r[2] * g[-2];
        x += (int32_t)r[3] * g[-3];
        r += 4;
        g -= 4;
        n -= 4;
    }
    while (n-- > 0) {
        x += (int32_t)*r++ * *g--;
    }
    return x;
}

/* Bearing-dependent part of one cluster's cost for bearing bin b, in (1/256 dB)^2:
 * sum_k G_j^2 - 4 R_k G_j over the cluster, j = (b - k + N/2) mod N, from a window of the prefix sum
 * of G^2 and the cross-correlation. Adding 4 sum R^2 gives sum_k (2 R_k - G_j)^2 exactly. */
static int64_t cluster_cost(const arrest_pattern_t *p, const int16_t *r, int32_t len, int32_t j0)
{
    int64_t x;
    int64_t e;
    int32_t n1 = (len < j0 + 1) ? len : j0 + 1;
    /* samples i = 0..n1-1 meet pattern bins j0 down to j0-n1+1; the rest wrap to N-1 down */
    x = xcorr_down(r, &p->g_q[j0], n1);
    e = p->g2_prefix[j0 + 1] - p->g2_prefix[j0 + 1 - n1];
    if (n1 < len) {
        int32_t n2 = len - n1;
        x += xcorr_down(r + n1, &p->g_q[N - 1], n2);
        e += p->g2_prefix[N] - p->g2_prefix[N - n2];
    }
    /* R is in 1/128 dB, G in 1/256 dB: (2R - G)^2 = 4R^2 - 4RG + G^2 */
    return e - 4 * x;
}

/* Right shift that brings any cost of this sweep below 2^32 (bound: n * (2 Rmax + Gmax)^2). */
static uint32_t cost_shift(uint32_t n, int32_t rmax, const arrest_pattern_t *p)
{
    int32_t gmax = 0;
    uint32_t j;
    uint32_t s = 0;
    uint64_t bound;
    for (j = 0; j < N; j++) {
        int32_t g = -p->g_q[j];
        gmax = g > gmax ? g : gmax;
    }
    bound = (uint64_t)n * (uint64_t)(2 * rmax + gmax) * (uint64_t)(2 * rmax + gmax);
    while ((bound >> s) >= 0xFFFFFFFFull) {
        s++;
    }
    return s;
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
    int want_right;
} track_t;

static void track_init(track_t *t)
{
    memset(t, 0, sizeof(*t));
    t->best = INT64_MAX;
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
    t->sum += c;
}

static void track_end(track_t *t)
{
    if (t->arg == 0) {
        t->left = t->prev; /* cost at N - 1 */
    }
    if (t->want_right) {
        t->right = t->first; /* best at N - 1: its right neighbour is bin 0 */
    }
}

/* Quality figures of a tracked curve. `stored` (the curve >> shift) gives the runner-up for the
 * margin; unit converts a cost to dB^2 per unit weight. */
static void summarise_fast(const track_t *t, const uint32_t *stored, uint32_t shift, int refine,
                           arrest_real_t unit, curve_summary_t *s)
{
    uint32_t b;
    uint32_t runner = 0;
    int have_runner = 0;
    arrest_real_t cmin = (arrest_real_t)t->best;
    arrest_real_t cmean = (arrest_real_t)t->sum / (arrest_real_t)N;
    s->best = t->arg;
    s->cmin = cmin * unit;
    s->cmean = cmean * unit;
    s->contrast = clamp01((cmean > ARREST_R(0.0)) ? (cmean - cmin) / cmean : ARREST_R(0.0));
    s->margin = ARREST_R(0.0);
    if (stored != NULL) {
        for (b = 0; b < N; b++) {
            if (circ_dist(b, t->arg) > ARREST_AOA_MARGIN_BINS && (!have_runner || stored[b] < runner)) {
                runner = stored[b];
                have_runner = 1;
            }
        }
        if (have_runner && cmean > cmin) {
            arrest_real_t r = (arrest_real_t)((uint64_t)runner << shift);
            arrest_real_t m = (r - cmin) / (cmean - cmin);
            s->margin = (m > ARREST_R(1.0)) ? ARREST_R(1.0) : (m < ARREST_R(0.0) ? ARREST_R(0.0) : m);
        }
    }
    s->angle_deg = arrest_sweep_bin_angle(t->arg);
    if (refine) {
        arrest_real_t cm = (arrest_real_t)t->left;
        arrest_real_t cp = (arrest_real_t)t->right;
        arrest_real_t den = cm - ARREST_R(2.0) * cmin + cp;
        if (den > ARREST_R(0.0)) {
            arrest_real_t off = ARREST_R(0.5) * (cm - cp) / den;
            off = off > ARREST_R(0.5) ? ARREST_R(0.5) : off;
            off = off < ARREST_R(-0.5) ? ARREST_R(-0.5) : off;
            s->angle_deg = arrest_wrap_deg(s->angle_deg + off * ARREST_R(ARREST_SWEEP_STEP_DEG));
        }
    }
}

static int32_t q7_of(const arrest_sweep_t *sweep, uint32_t i)
{
    /* round(128 * sum / count), half away from zero */
    int32_t num = 256 * sweep->sum[i];
    int32_t den = 2 * (int32_t)sweep->count[i];
    return (num >= 0) ? (num + den / 2) / den : -((-num + den / 2) / den);
}

arrest_err_t arrest_aoa_estimate_ws(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                                    const arrest_aoa_config_t *cfg, arrest_aoa_work_t *work,
                                    arrest_aoa_result_t *res)
{
    uint16_t cl_start[NC]; /* per cluster: first bin */
    uint16_t cl_len[NC];   /* per cluster: length */
    int16_t *rp;           /* r' of the valid samples in cluster order, 1/128 dB */
    int32_t *w2;           /* per cluster: D / |Lambda| */
    int32_t qmax = INT32_MIN;
    int32_t rmax = 0;
    uint32_t ncl = 0;
    uint32_t nv;
    uint32_t k;
    uint32_t b;
    uint32_t c;
    uint32_t shift;
    uint32_t w2shift = 0;
    uint32_t shift2 = 0;
    int64_t wden = 1;
    int64_t const1 = 0; /* 4 sum R^2 */
    int64_t const2 = 0; /* sum over clusters of w2 * 4 sum R^2 */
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
    arrest_err_t err;

    if (res == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(res, 0, sizeof(*res));
    memset(&s1, 0, sizeof(s1));
    memset(&s2, 0, sizeof(s2));
    if (sweep == NULL || pattern == NULL) {
        return ARREST_ERR_NULL;
    }
    if (cfg == NULL) {
        cfg = &def_cfg;
    }
    if (cfg->metric == ARREST_METRIC_L1) {
        return arrest_aoa_estimate_ref(sweep, pattern, cfg, res);
    }
    if (work == NULL) {
        return ARREST_ERR_NULL;
    }
    if (!cfg_valid(cfg)) {
        return ARREST_ERR_PARAM;
    }
    rp = work->rp;
    w2 = work->w2;

    /* clusters on the circle, walked from a cluster start (as arrest_sweep_clusters) */
    nv = sweep->n_valid;
    if (nv > 0 && nv < N) {
        uint32_t start = 0;
        while (!(sweep->count[start] > 0 && sweep->count[(start + N - 1) % N] == 0)) {
            start++;
        }
        for (k = 0; k < N; k++) {
            uint32_t i = (start + k) % N;
            if (sweep->count[i] == 0) {
                continue;
            }
            if (sweep->count[(i + N - 1) % N] == 0) {
                cl_start[ncl] = (uint16_t)i;
                cl_len[ncl] = 0;
                ncl++;
            }
            cl_len[ncl - 1]++;
        }
    } else if (nv == N) {
        cl_start[0] = 0;
        cl_len[0] = N;
        ncl = 1;
    }
    res->n_valid = (uint16_t)nv;
    res->n_clusters = (uint16_t)ncl;
    lam = ncl ? (arrest_real_t)nv / (arrest_real_t)ncl : ARREST_R(0.0);
    mu = (ncl && nv < N) ? (arrest_real_t)(N - nv) / (arrest_real_t)ncl : ARREST_R(0.0);
    res->mean_cluster_deg = lam * step;
    res->mean_gap_deg = mu * step;
    err = check_sweep(sweep, &dummy);
    if (err != ARREST_OK) {
        return err;
    }

    /* eq. (11): theta^1 alone when lambda_a > mu_a (this includes a sweep without gaps) */
    need1 = cfg->method != ARREST_AOA_CLUSTER;
    need2 = cfg->method == ARREST_AOA_CLUSTER || (cfg->method == ARREST_AOA_WEIGHTED && !(lam > mu));
    if (need1 && need2) {
        a = lam / mu;
    }
    /* the curve whose figures are reported is stored for its runner-up */
    store2 = need2 && !(need1 && a >= ARREST_R(0.5));

    /* r' = r - max(r) (eq. (8)) in 1/128 dB, in cluster order */
    for (k = 0; k < N; k++) {
        if (sweep->count[k] > 0) {
            int32_t q = q7_of(sweep, k);
            qmax = q > qmax ? q : qmax;
        }
    }
    nv = 0;
    for (c = 0; c < ncl; c++) {
        int64_t sr2 = 0;
        for (k = 0; k < cl_len[c]; k++) {
            int32_t r = q7_of(sweep, (cl_start[c] + k) % N) - qmax;
            rp[nv++] = (int16_t)r;
            sr2 += (int64_t)r * r;
            rmax = -r > rmax ? -r : rmax;
        }
        const1 += 4 * sr2;
    }
    shift = cost_shift(nv, rmax, pattern);
    if (need2) {
        /* eq. (10)'s weights 1/|Lambda| as integers D/|Lambda| over a common denominator D: exact
         * when the least common multiple of the cluster lengths is small enough that every
         * weighted cost stays below 2^62 (the usual case); otherwise D = 2^20, each weight
         * rounded down and the costs shifted by w2shift first. */
        int64_t limit = (int64_t)1 << (62 - 32 - (shift > 29 ? 29 : shift));
        int64_t d = 1;
        for (c = 0; c < ncl && d <= limit; c++) {
            int64_t x = d;
            int64_t y = cl_len[c];
            while (y != 0) {
                int64_t t = x % y;
                x = y;
                y = t;
            }
            d = d / x * cl_len[c];
        }
        if (d <= limit) {
            wden = d;
        } else {
            wden = (int64_t)1 << 20;
            w2shift = shift > 10 ? shift - 10 : 0;
        }
        nv = 0;
        for (c = 0; c < ncl; c++) {
            int64_t sr2 = 0;
            for (k = 0; k < cl_len[c]; k++) {
                sr2 += (int64_t)rp[nv] * rp[nv];
                nv++;
            }
            w2[c] = (int32_t)(wden / cl_len[c]);
            const2 += ((4 * sr2) >> w2shift) * w2[c];
        }
        shift2 = shift - w2shift;
        while (((int64_t)1 << (shift2 - shift + w2shift)) < wden) {
            shift2++;
        }
    }

    track_init(&t1);
    track_init(&t2);
    if (!need2) {
        /* Basic curve only (a dense sweep, lambda_a > mu_a): the cross-correlation runs over the
         * pattern's band above its floor, the floor's share being floor * sum(R). The samples are
         * laid out by bin (0 where missing) in the workspace; sum G^2 comes per cluster from the
         * prefix sums as below. Same exact integers as the cluster loop. */
        int64_t sum_r = 0;
        for (k = 0; k < N; k++) {
            rp[k] = 0;
        }
        for (c = 0; c < ncl; c++) {
            for (k = 0; k < cl_len[c]; k++) {
                int32_t r = q7_of(sweep, (cl_start[c] + k) % N) - qmax;
                rp[(cl_start[c] + k) % N] = (int16_t)r;
                sum_r += r;
            }
        }
        for (b = 0; b < N; b++) {
            int64_t e = 0;
            int64_t x = (int64_t)pattern->floor_q * sum_r;
            int32_t len = pattern->band_len;
            /* band bin j = band_lo + i meets sample k = b - j + N/2, decreasing with i */
            int32_t k0 = (int32_t)((b + N + N / 2 - pattern->band_lo) % N);
            int32_t n1 = (len < k0 + 1) ? len : k0 + 1;
            x += xcorr_down(pattern->band_h, &rp[k0], n1);
            if (n1 < len) {
                x += xcorr_down(pattern->band_h + n1, &rp[N - 1], len - n1);
            }
            for (c = 0; c < ncl; c++) {
                int32_t j0 = (int32_t)((b + N + N / 2 - cl_start[c]) % N);
                int32_t l = cl_len[c];
                int32_t m1 = (l < j0 + 1) ? l : j0 + 1;
                e += pattern->g2_prefix[j0 + 1] - pattern->g2_prefix[j0 + 1 - m1];
                if (m1 < l) {
                    e += pattern->g2_prefix[N] - pattern->g2_prefix[N - (l - m1)];
                }
            }
            track_add(&t1, b, const1 + e - 4 * x);
            work->curve[b] = (uint32_t)((uint64_t)(const1 + e - 4 * x) >> shift);
        }
        b = N; /* the cluster loop below is skipped */
    } else {
        b = 0;
    }
    /* both costs for every bearing bin in one pass over the clusters (eq. (9), (10)) */
    for (; b < N; b++) {
        int64_t c1 = const1;
        int64_t c2 = const2;
        uint32_t off = 0;
        for (c = 0; c < ncl; c++) {
            int32_t j0 = (int32_t)((b + N + N / 2 - cl_start[c]) % N);
            int64_t cc = cluster_cost(pattern, &rp[off], cl_len[c], j0);
            off += cl_len[c];
            c1 += cc;
            if (need2) {
                c2 += (cc >> w2shift) * w2[c];
            }
        }
        track_add(&t1, b, c1);
        if (need2) {
            track_add(&t2, b, c2);
        }
        /* c2 <= cost * D / 2^w2shift < 2^(32 + shift + log2 D - w2shift): shift2 brings it to
         * 32 bits like shift does for c1 */
        work->curve[b] = store2 ? (uint32_t)((uint64_t)c2 >> shift2) : (uint32_t)((uint64_t)c1 >> shift);
    }
    track_end(&t1);
    track_end(&t2);

    {
        /* back to dB^2 per unit weight, as the reference reports (costs are in (1/256 dB)^2) */
        arrest_real_t unit = ARREST_R(1.0) / ARREST_R(65536.0);
        if (need1) {
            summarise_fast(&t1, store2 ? NULL : work->curve, shift, cfg->refine,
                           unit / (arrest_real_t)nv, &s1);
            res->basic_deg = s1.angle_deg;
        }
        if (need2) {
            /* t2 runs on c2 = cost * D / 2^w2shift */
            arrest_real_t u2 = unit * (arrest_real_t)((int64_t)1 << w2shift) / (arrest_real_t)wden /
                               (arrest_real_t)ncl;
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
