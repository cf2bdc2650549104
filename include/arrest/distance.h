/*
 * Distance observations from the log-distance path-loss model (Section V-A, eq. (6), (7)) and the
 * pairwise calibration of eta (Section VII-A).
 *
 * Powers are in dBm, distances in metres. P_ref is the *average received power over a sweep* at
 * d_ref (the text's "average received power at reference distance"), which is also what eq. (6)
 * is applied to: the plain distance observation uses the sweep mean, so no antenna gain enters.
 *
 * Layer: CANE (uses core).
 */
#ifndef ARREST_DISTANCE_H
#define ARREST_DISTANCE_H

#include <stdint.h>

#include "arrest/pattern.h"
#include "arrest/sweep.h"
#include "arrest/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Channel parameters of eq. (6). */
typedef struct {
    arrest_real_t p_ref_dbm; /**< P_r^ref: sweep-average received power at d_ref, dBm */
    arrest_real_t eta;       /**< path-loss exponent, > 0 */
    arrest_real_t d_ref_m;   /**< reference distance, m (the paper: 1 m) */
} arrest_pathloss_t;

/** Reference distance the paper uses, m. */
#define ARREST_D_REF_M 1.0

/**
 * @brief eq. (6) inverted: d = d_ref * 10^((P_ref - P) / (10 eta)).
 * @param[in]  pl    channel parameters (eta > 0, d_ref > 0, all finite)
 * @param[in]  p_dbm received (sweep-average) power, dBm
 * @param[out] d_m   distance, m (0 on error)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_NONFINITE, ARREST_ERR_PARAM (eta or d_ref <= 0)
 */
arrest_err_t arrest_pathloss_distance(const arrest_pathloss_t *pl, arrest_real_t p_dbm,
                                      arrest_real_t *d_m);

/**
 * @brief eq. (6) forward, without shadowing: P = P_ref - 10 eta log10(d / d_ref).
 * @param[out] p_dbm power, dBm (0 on error)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_NONFINITE, ARREST_ERR_PARAM (eta, d_ref or d <= 0)
 */
arrest_err_t arrest_pathloss_power(const arrest_pathloss_t *pl, arrest_real_t d_m,
                                   arrest_real_t *p_dbm);

/**
 * @brief eq. (7): eta = (P_ref - P(0)) / (10 log10(d(0) / d_ref)) from the initial sweep at a known
 *        distance d(0).
 * @param[in]  p_ref_dbm  P_r^ref at d_ref, dBm
 * @param[in]  p0_dbm     sweep-average power of the initial sweep r_v(0), dBm
 * @param[in]  d0_m       known initial distance, m; must exceed d_ref
 * @param[in]  d_ref_m    reference distance, m, > 0
 * @param[out] eta        the estimate (0 on error)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_NONFINITE, ARREST_ERR_PARAM (d_ref <= 0),
 *         ARREST_ERR_CALIB (d0 <= d_ref, or the estimate is not positive: P(0) >= P_ref)
 */
arrest_err_t arrest_eta_initial(arrest_real_t p_ref_dbm, arrest_real_t p0_dbm, arrest_real_t d0_m,
                                arrest_real_t d_ref_m, arrest_real_t *eta);

/**
 * @brief Section VII-A: eta as the average of the pairwise estimates
 *        eta_ij = (P_i - P_j) / (10 log10(d_j / d_i)) over all pairs of calibration sweeps at
 *        distinct distances, and P_ref as the mean of P_i + 10 eta log10(d_i / d_ref). Two
 *        sweeps whose distances differ by less than ARREST_CALIB_MIN_D_RATIO form no pair.
 * @param[in]  d_m      n known distances, m, in (0, ARREST_D_LIMIT_M] (repeats allowed: equal
 *                      or nearly equal distances form no pair)
 * @param[in]  p_dbm    n sweep-average powers, dBm
 * @param[in]  n        number of calibration sweeps
 * @param[in]  d_ref_m  reference distance, m, > 0
 * @param[out] eta      pairwise-average eta (0 on error)
 * @param[out] p_ref_dbm fitted P_ref (may be NULL)
 * @return number of pairs used (> 0) on success; ARREST_ERR_NULL, ARREST_ERR_NONFINITE,
 *         ARREST_ERR_PARAM (d <= 0, d > ARREST_D_LIMIT_M or d_ref <= 0), ARREST_ERR_CALIB (no
 *         two distances ARREST_CALIB_MIN_D_RATIO apart, or eta not in (0, ARREST_ETA_MAX])
 */
arrest_err_t arrest_eta_pairwise(const arrest_real_t *d_m, const arrest_real_t *p_dbm, uint32_t n,
                                 arrest_real_t d_ref_m, arrest_real_t *eta,
                                 arrest_real_t *p_ref_dbm);

/**
 * @brief Sweep-average power used for the distance observation.
 *
 * Plain (pattern == NULL, the paper's method): the mean of the valid bins' RSSI.
 * Pattern-compensated (pattern != NULL; an option of ours, off by default): each valid bin k is
 * corrected by the gain towards the Leader, r_k - g(aoa - phi_k), which estimates the power at
 * boresight; the pattern's mean gain is added back so that the result estimates the average of a
 * *full* sweep and compares with the same P_ref. This removes the bias of the plain mean when the
 * missing samples are unevenly spread (e.g. only the main lobe was lost).
 * @param[in]  sweep   the sweep
 * @param[in]  pattern NULL for the plain mean
 * @param[in]  aoa_deg estimated Leader bearing in R_F, degrees (ignored when pattern is NULL)
 * @param[out] p_dbm   the power (0 on error)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_EMPTY, ARREST_ERR_NONFINITE (aoa)
 */
arrest_err_t arrest_distance_power(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                                   arrest_real_t aoa_deg, arrest_real_t *p_dbm);

/**
 * @brief Distance observation d^m[n] of a sweep: arrest_distance_power() then
 *        arrest_pathloss_distance().
 * @param[out] d_m   distance, m (0 on error)
 * @param[out] p_dbm the power used (may be NULL)
 * @return as the two functions it calls
 */
arrest_err_t arrest_distance_observe(const arrest_pathloss_t *pl, const arrest_sweep_t *sweep,
                                     const arrest_pattern_t *pattern, arrest_real_t aoa_deg,
                                     arrest_real_t *d_m, arrest_real_t *p_dbm);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_DISTANCE_H */
