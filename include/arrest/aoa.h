/*
 * Angle of arrival by pattern correlation (Section V-B, eq. (8)-(11)).
 *
 * Convention (docs/model.md, "AoA sign"): the sweep bin k is the antenna orientation phi_k in R_F
 * and the pattern g is indexed by the source's offset from boresight, counter-clockwise. A Leader at
 * bearing beta gives r'_k ~ g(beta - phi_k). The estimate is the bearing
 *     beta^ = argmin_beta  sum_k w_k * D(r'_k - g(beta - phi_k)) * I_k ,   beta on the bins,
 * where r'_k = r_k - max(r) (eq. (8)), I_k the valid-sample indicator, w_k = 1 (eq. (9)) or
 * 1/|Lambda(k)| (eq. (10)), and D(x) = x^2 (default: the text's "L2 distance") or |x|.
 * The paper's shift theta in g_(k+theta) is -beta when g is indexed by orientation relative to the
 * source; we return the bearing directly.
 *
 * Layer: CANE (uses core).
 */
#ifndef ARREST_AOA_H
#define ARREST_AOA_H

#include <stdint.h>

#include "arrest/pattern.h"
#include "arrest/sweep.h"
#include "arrest/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Correlation method of Section V-B. */
typedef enum {
    ARREST_AOA_BASIC = 0,    /**< eq. (9): all valid samples weigh 1 */
    ARREST_AOA_CLUSTER = 1,  /**< eq. (10): each cluster weighs 1 in all */
    ARREST_AOA_WEIGHTED = 2  /**< eq. (11): blend of the two by lambda_a / mu_a (default) */
} arrest_aoa_method_t;

/** Per-sample distance of eq. (9)-(10). */
typedef enum {
    ARREST_METRIC_L2SQ = 0,  /**< (r' - g)^2: sum of squares (default) */
    ARREST_METRIC_L1 = 1     /**< |r' - g|: the formula's literal ||.||_2 of a scalar */
} arrest_metric_t;

/** AoA configuration. */
typedef struct {
    arrest_aoa_method_t method; /**< default ARREST_AOA_WEIGHTED */
    arrest_metric_t metric;     /**< default ARREST_METRIC_L2SQ */
    uint8_t refine;             /**< 1: parabolic sub-bin refinement of each minimum (default 0) */
} arrest_aoa_config_t;

/** Default configuration: weighted average, sum of squares, no refinement. */
#define ARREST_AOA_CONFIG_INIT { ARREST_AOA_WEIGHTED, ARREST_METRIC_L2SQ, 0 }

/** An angle estimate with the quality figures a user can act on. */
typedef struct {
    arrest_real_t aoa_deg;          /**< the estimate: Leader bearing in R_F, degrees, [-180, 180) */
    arrest_real_t basic_deg;        /**< theta_m^1 of eq. (11) (basic), when computed, else 0 */
    arrest_real_t cluster_deg;      /**< theta_m^2 of eq. (11) (clustering), when computed, else 0 */
    arrest_real_t blend;            /**< weight of theta_m^1 in the result: 1 basic, 0 cluster, lambda_a/mu_a */
    uint16_t n_valid;               /**< valid samples */
    uint16_t n_clusters;            /**< clusters (wrap-around counted once) */
    arrest_real_t mean_cluster_deg; /**< lambda_a, degrees */
    arrest_real_t mean_gap_deg;     /**< mu_a, degrees (0 when no gap) */
    arrest_real_t cost_min;         /**< cost at the minimum (per unit weight; dB^2 or dB) */
    arrest_real_t cost_mean;        /**< mean cost over all candidate angles (same unit) */
    arrest_real_t contrast;         /**< (mean - min) / mean, in [0, 1]: 0 = flat cost, no information */
    arrest_real_t margin;           /**< (runner-up - min) / (mean - min), in [0, 1], runner-up = best
                                         candidate more than ARREST_AOA_MARGIN_BINS bins from the
                                         minimum: near 0 = two competing directions (multipath) */
} arrest_aoa_result_t;

/**
 * @brief Cost curve of eq. (9) or (10) for every candidate bearing (for plots and for tests).
 * @param[in]  sweep    the sweep (>= ARREST_AOA_MIN_VALID valid, not all equal)
 * @param[in]  pattern  the normalised gain pattern
 * @param[in]  metric   per-sample distance
 * @param[in]  clustered 0: weights 1 (eq. (9)); 1: weights 1/|Lambda| (eq. (10))
 * @param[out] cost     ARREST_SWEEP_BINS costs, cost[b] for bearing arrest_sweep_bin_angle(b),
 *                      divided by the sum of weights (all 0 on error)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_PARAM (metric), ARREST_ERR_EMPTY,
 *         ARREST_ERR_TOO_FEW, ARREST_ERR_FLAT
 */
arrest_err_t arrest_aoa_cost(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                             arrest_metric_t metric, int clustered, arrest_real_t *cost);

/**
 * Workspace of the fast estimator: the reported method's cost curve scaled to 32 bits (for the
 * margin's runner-up; the argmin, the other figures and the refinement use exact 64-bit costs
 * followed as they are computed) and the samples, either laid out by bin (the band correlation of
 * a dense sweep) or as one packed record per valid sample (the sample correlation).
 * sizeof = 8 * ARREST_SWEEP_BINS + 16 (1616 bytes at 200 bins). The tracker carries one.
 */
typedef struct {
    uint32_t curve[ARREST_SWEEP_BINS]; /**< cost curve >> shift */
    union {
        int16_t rr[2 * ARREST_SWEEP_BINS + 8]; /**< band path: r' by bin, 1/128 dB, 0 where
                                                    missing, backwards and periodic:
                                                    rr[t] = r'[(N - 1 - t) mod N] */
        uint32_t rec[ARREST_SWEEP_BINS]; /**< sample path: (-r' in 1/128 dB) << 16 | pattern
                                              offset, grouped by cluster length */
    } s;                                 /**< the samples, in the layout of the path taken */
} arrest_aoa_work_t;

/** Implementations of the fast path's correlations (all compute the same integers). */
typedef enum {
    ARREST_SIMD_AUTO = 0, /**< the best this build and processor support (the default) */
    ARREST_SIMD_PORTABLE, /**< portable C, the code of targets without SIMD */
    ARREST_SIMD_SSE2,     /**< x86-64 SSE2 */
    ARREST_SIMD_AVX2,     /**< x86-64 AVX2, where the processor has it */
    ARREST_SIMD_AVX512    /**< x86-64 AVX-512BW, where the processor has it */
} arrest_simd_t;

/**
 * @brief Choose the implementation of arrest_aoa_estimate_ws()'s correlations (for tests and
 * benchmarks; estimates do not depend on it). Process-wide and not thread-safe: call it before
 * estimating from several threads.
 *
 * @param want the implementation wanted; ARREST_SIMD_AUTO restores the default
 * @return the implementation now in effect: want, or the best one below it that this build and
 *         processor have (ARREST_SIMD_PORTABLE on targets without x86 SIMD or with ARREST_NO_SIMD)
 */
arrest_simd_t arrest_aoa_simd(arrest_simd_t want);

/**
 * @brief Estimate the angle of arrival of a sweep: the fast exact path.
 *
 * Integer arithmetic throughout the correlation: RSSI in 1/128 dB, the pattern on its 1/256 dB grid,
 * every cost an exact 64-bit sum of squares (2 r' - g)^2 in (1/256 dB)^2. Two layouts, chosen per
 * sweep by their cost: a dense sweep (basic curve only) correlates over the pattern's band above
 * its floor (sum r'^2 + sum g^2 - 2 sum r' g, the g^2 part from prefix sums per cluster); any other
 * sweep sums (2 r' - g)^2 over one packed record per valid sample, the samples grouped by cluster
 * length so that eq. (9)'s and eq. (10)'s costs come from the same partial sums (eq. (10) weighs
 * the group of length L by D / L); the L1 metric sums |2 r' - g| over the same records. Same
 * argmin as arrest_aoa_estimate_ref() (test_aoa_fast); figures agree to float precision. One
 * exception, L1 only: when a bin's mean (repeated hits) is not on the 1/128 dB grid, the estimate
 * minimises the cost of the rounded means, and may then be another bin whose reference cost is
 * within 1/64 dB of the minimum (L1 costs often tie). Stack: 696 bytes at 200 bins (Cortex-M3,
 * -Os); on x86-64 hosts, about 8 KB more for the all-bearings-at-once arrays of the SSE2, AVX2
 * and AVX-512 paths (arrest_aoa_simd()).
 *
 * @param[in]  sweep   the sweep
 * @param[in]  pattern the antenna's normalised gain pattern (built by the pattern functions)
 * @param[in]  cfg     method, metric, refinement (NULL: ARREST_AOA_CONFIG_INIT)
 * @param[out] work    caller-owned workspace
 * @param[out] res     the estimate and quality figures (all 0 on error, except the sample and
 *                     cluster counts, which are filled whenever sweep is not NULL)
 * @return ARREST_OK, ARREST_ERR_NULL (work NULL included), ARREST_ERR_PARAM (method or metric),
 *         ARREST_ERR_EMPTY (no valid sample, or an n_valid that counts samples no bin holds),
 *         ARREST_ERR_TOO_FEW (fewer than ARREST_AOA_MIN_VALID), ARREST_ERR_FLAT (all samples equal)
 */
arrest_err_t arrest_aoa_estimate_ws(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                                    const arrest_aoa_config_t *cfg, arrest_aoa_work_t *work,
                                    arrest_aoa_result_t *res);

/**
 * @brief The straightforward floating-point implementation of eq. (8)-(11), kept as the reference
 *        the fast path is tested against (N * N_valid float terms per curve).
 * @return as arrest_aoa_estimate()
 */
arrest_err_t arrest_aoa_estimate_ref(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                                     const arrest_aoa_config_t *cfg, arrest_aoa_result_t *res);

/**
 * @brief Estimate the angle of arrival of a sweep (arrest_aoa_estimate_ws() with a workspace on
 *        the stack).
 * @param[in]  sweep   the sweep
 * @param[in]  pattern the antenna's normalised gain pattern
 * @param[in]  cfg     method, metric, refinement (NULL: ARREST_AOA_CONFIG_INIT)
 * @param[out] res     the estimate and quality figures (all 0 on error, except the sample and
 *                     cluster counts, which are filled whenever sweep is not NULL)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_PARAM (method or metric), ARREST_ERR_EMPTY
 *         (no valid sample), ARREST_ERR_TOO_FEW (fewer than ARREST_AOA_MIN_VALID),
 *         ARREST_ERR_FLAT (all samples equal)
 */
arrest_err_t arrest_aoa_estimate(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                                 const arrest_aoa_config_t *cfg, arrest_aoa_result_t *res);

/**
 * @brief Weighted average on the circle, the fix of eq. (11): theta2 + a * wrap(theta1 - theta2),
 *        i.e. the point a of the way from theta2 to theta1 along the shorter arc. Equals the
 *        paper's a*theta1 + (1-a)*theta2 whenever |theta1 - theta2| <= 180; angles near +-180
 *        never average to 0.
 * @return the blended angle in [-180, 180), degrees
 */
arrest_real_t arrest_aoa_blend_deg(arrest_real_t theta1_deg, arrest_real_t theta2_deg,
                                   arrest_real_t a);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_AOA_H */
