/*
 * Angle of arrival by pattern correlation: eq. (8) normalisation, eq. (9) basic, eq. (10)
 * clustering, eq. (11) weighted average. This is the straightforward floating-point
 * implementation, the reference any faster path is compared against.
 */
#include "arrest/aoa.h"

#include <string.h>

#include "mathx.h"

#define N ARREST_SWEEP_BINS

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
 * weights 1/|Lambda| (eq. (10)); either may be NULL. Each is normalised by its weight sum. */
static void cost_curves(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                        arrest_metric_t metric, const arrest_clusters_t *cl, arrest_real_t max_dbm,
                        arrest_real_t *c1, arrest_real_t *c2)
{
    uint32_t k;
    uint32_t b;
    arrest_real_t wsum1 = ARREST_R(0.0);
    arrest_real_t wsum2 = ARREST_R(0.0);
    if (c1 != NULL) {
        memset(c1, 0, N * sizeof(c1[0]));
    }
    if (c2 != NULL) {
        memset(c2, 0, N * sizeof(c2[0]));
    }
    for (k = 0; k < N; k++) {
        arrest_real_t rp;
        arrest_real_t w2;
        if (sweep->count[k] == 0) {
            continue;
        }
        /* eq. (8): r'_k = r_k - max(r_v) */
        rp = (arrest_real_t)sweep->sum[k] / (arrest_real_t)sweep->count[k] - max_dbm;
        w2 = ARREST_R(1.0) / (arrest_real_t)cl->size[k];
        wsum1 += ARREST_R(1.0);
        wsum2 += w2;
        for (b = 0; b < N; b++) {
            /* pattern index of offset (beta_b - phi_k) = (b - k) * step: (b - k + N/2) mod N */
            arrest_real_t e = rp - pattern->g_db[(b + N + N / 2 - k) % N];
            arrest_real_t d = (metric == ARREST_METRIC_L1) ? RFABS(e) : e * e;
            if (c1 != NULL) {
                c1[b] += d;
            }
            if (c2 != NULL) {
                c2[b] += w2 * d;
            }
        }
    }
    for (b = 0; b < N; b++) {
        if (c1 != NULL) {
            c1[b] /= wsum1;
        }
        if (c2 != NULL) {
            c2[b] /= wsum2;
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
    double acc = 0.0;
    for (b = 0; b < N; b++) {
        acc += (double)c[b];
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
    s->cmean = (arrest_real_t)(acc / (double)N);
    s->contrast = (s->cmean > ARREST_R(0.0)) ? (s->cmean - s->cmin) / s->cmean : ARREST_R(0.0);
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

arrest_err_t arrest_aoa_estimate(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                                 const arrest_aoa_config_t *cfg, arrest_aoa_result_t *res)
{
    static const arrest_aoa_config_t def = ARREST_AOA_CONFIG_INIT;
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
    if (sweep == NULL || pattern == NULL) {
        return ARREST_ERR_NULL;
    }
    if (cfg == NULL) {
        cfg = &def;
    }
    if ((cfg->method != ARREST_AOA_BASIC && cfg->method != ARREST_AOA_CLUSTER &&
         cfg->method != ARREST_AOA_WEIGHTED) ||
        (cfg->metric != ARREST_METRIC_L2SQ && cfg->metric != ARREST_METRIC_L1)) {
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
    if (cfg->method == ARREST_AOA_BASIC || (need1 && !need2)) {
        res->blend = ARREST_R(1.0);
        res->aoa_deg = s1.angle_deg;
        fill_result(res, &s1);
    } else if (cfg->method == ARREST_AOA_CLUSTER) {
        res->blend = ARREST_R(0.0);
        res->aoa_deg = s2.angle_deg;
        fill_result(res, &s2);
    } else {
        /* lambda_a <= mu_a, so mu_a > 0 and the ratio is in (0, 1] */
        arrest_real_t a = cl.mean_cluster_bins / cl.mean_gap_bins;
        res->blend = a;
        res->aoa_deg = arrest_aoa_blend_deg(s1.angle_deg, s2.angle_deg, a);
        /* quality figures of the curve that carries more weight */
        fill_result(res, (a >= ARREST_R(0.5)) ? &s1 : &s2);
    }
    return ARREST_OK;
}
