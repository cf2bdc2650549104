/*
 * The reference implementation of the angle of arrival: eq. (8)-(11) in floating point, straight
 * from the paper (arrest_aoa_cost, arrest_aoa_estimate_ref). It is the yardstick the fast path
 * (aoa_fast.c) is tested against on every vector; speed is not its concern.
 */
#include "arrest/aoa.h"

#include <stddef.h>
#include <string.h>

#include "../core/mathx.h"
#include "aoa_priv.h"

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

static uint32_t circ_dist(uint32_t a, uint32_t b)
{
    uint32_t d = (a > b) ? a - b : b - a;
    return (d > N / 2) ? N - d : d;
}

/* Summary of one cost curve: argmin (first minimum), mean, contrast, margin, refined angle. */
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
    arrest_aoa_figures(s, best, s->cmin, s->cmean, have_runner, runner, refine,
                       c[(best + N - 1) % N], c[(best + 1) % N]);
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
    err = arrest_aoa_check_sweep(sweep, &mx);
    if (err != ARREST_OK) {
        return err;
    }
    (void)arrest_sweep_clusters(sweep, &cl);
    cost_curves(sweep, pattern, metric, &cl, mx, clustered ? NULL : cost, clustered ? cost : NULL);
    return ARREST_OK;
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
    err = arrest_aoa_begin(res, sweep, pattern, &cfg);
    if (err != ARREST_OK) {
        return err;
    }
    if (!arrest_aoa_cfg_valid(cfg)) {
        return ARREST_ERR_PARAM;
    }
    (void)arrest_sweep_clusters(sweep, &cl);
    res->n_valid = cl.n_valid;
    res->n_clusters = cl.n_clusters;
    res->mean_cluster_deg = cl.mean_cluster_bins * step;
    res->mean_gap_deg = cl.mean_gap_bins * step;
    err = arrest_aoa_check_sweep(sweep, &mx);
    if (err != ARREST_OK) {
        return err;
    }

    /* eq. (11): theta^1 alone when lambda_a > mu_a (this includes a sweep without gaps,
     * mu_a = 0) */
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
    arrest_aoa_finish(res, cfg, need1, need2,
           (need1 && need2) ? cl.mean_cluster_bins / cl.mean_gap_bins : ARREST_R(1.0), &s1, &s2);
    return ARREST_OK;
}
