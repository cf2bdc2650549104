/*
 * Motion-aware sensing (an extension beyond the paper, docs/model.md "Motion during the scan"):
 * when each bin of a sweep was sampled, the predicted relative motion of the Leader over the
 * revolution, the sweep referred to one instant, and the innovation gate of the robust filter.
 *
 * Layer: CANE (uses core).
 */
#ifndef ARREST_MOTION_H
#define ARREST_MOTION_H

#include <stdint.h>

#include "arrest/aoa.h"
#include "arrest/sweep.h"
#include "arrest/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** When each bin was sampled: one revolution at a constant rate, one step per bin. */
typedef struct {
    arrest_real_t t_first_s; /**< time of the first step's sample, relative to the decision
                                  instant, s (<= 0: the sweep precedes the decision) */
    arrest_real_t step_s;    /**< time between two steps, s (>= 0; 0: a snapshot) */
    uint16_t first_bin;      /**< bin of the first step, 0..ARREST_SWEEP_BINS-1 */
    int8_t dir;              /**< +1: bins ascending (counter-clockwise), -1: descending */
    uint8_t reserved;        /**< always 0 */
} arrest_sweep_timing_t;

/** A straight-line relative motion: the Leader at (x, y) in R_F at t0, moving at (vx, vy) in R_F
 *  relative to the TrackBot (the Leader's velocity minus the TrackBot's). */
typedef struct {
    arrest_real_t x_m;    /**< Leader position at t0 in R_F, m */
    arrest_real_t y_m;    /**< ... */
    arrest_real_t vx_mps; /**< relative velocity in R_F, m/s */
    arrest_real_t vy_mps; /**< ... */
    arrest_real_t t0_s;   /**< time of (x, y), relative to the decision instant, s */
} arrest_motion_t;

/**
 * @brief Timing of one revolution of duration_s that ends at end_s (relative to the decision
 *        instant), starting at first_bin in direction dir; each step's sample is taken at the
 *        middle of its dwell.
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_NONFINITE, ARREST_ERR_PARAM (duration < 0,
 *         first_bin out of range, dir not +1 or -1)
 */
arrest_err_t arrest_motion_timing_revolution(arrest_sweep_timing_t *tm, arrest_real_t duration_s,
                                             arrest_real_t end_s, uint16_t first_bin, int dir);

/** @brief Sample time of bin `bin` (taken modulo ARREST_SWEEP_BINS), s, relative to the decision
 *         instant. tm must be valid (arrest_motion_timing_revolution()). */
arrest_real_t arrest_motion_bin_time(const arrest_sweep_timing_t *tm, uint32_t bin);

/** @brief Mid-time of the revolution, s: the reference instant of a rewritten sweep. */
arrest_real_t arrest_motion_mid_time(const arrest_sweep_timing_t *tm);

/** @brief Position of the Leader under m at time t_s: distance (m) and bearing (rad, in R_F). */
void arrest_motion_at(const arrest_motion_t *m, arrest_real_t t_s, arrest_real_t *d_m,
                      arrest_real_t *bearing_rad);

/**
 * @brief Refer a sweep to one instant, in place: every bin's samples are moved by the predicted
 *        bearing change between their sample time and t_ref_s (eq. (M2) of docs/model.md) and
 *        their power corrected by the predicted path-loss change 10 eta log10(D_k / D_ref)
 *        (eq. (M3)), rounded to whole dB per sample. Predicted distances below d_min_m count as
 *        d_min_m. Bins that several samples land in average them; bins none lands in are missing.
 * @param[in,out] sweep   the sweep; on error it is unchanged
 * @param[in]     tm      when each bin was sampled
 * @param[in]     m       the predicted relative motion
 * @param[in]     eta     path-loss exponent, > 0
 * @param[in]     t_ref_s the reference instant
 * @param[in]     d_min_m smallest distance of the correction, > 0
 * @param[out]    scratch workspace (any content; overwritten)
 * @param[out]    moved   bins whose samples changed bin (may be NULL)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_NONFINITE, ARREST_ERR_PARAM
 */
arrest_err_t arrest_motion_rewrite(arrest_sweep_t *sweep, const arrest_sweep_timing_t *tm,
                                   const arrest_motion_t *m, arrest_real_t eta,
                                   arrest_real_t t_ref_s, arrest_real_t d_min_m,
                                   arrest_aoa_work_t *scratch, uint16_t *moved);

/**
 * @brief Remove the bins whose mean reads the radio's floor code (<= floor_dbm), in place.
 * @param[out] dropped bins removed (may be NULL)
 * @param[out] saturated valid bins left whose mean is >= sat_dbm (may be NULL)
 * @return ARREST_OK, ARREST_ERR_NULL
 */
arrest_err_t arrest_motion_drop_codes(arrest_sweep_t *sweep, int16_t floor_dbm, int16_t sat_dbm,
                                      uint16_t *dropped, uint16_t *saturated);

/**
 * @brief Normalised innovation squared of a (distance, bearing) observation against its
 *        prediction, eq. (M5) of docs/model.md: nu_d = ln(d_obs / d_pred), nu_theta = the
 *        wrapped bearing difference, with variances sigma_rho^2 + (s / d_pred)^2 and
 *        sigma_theta^2 + (s / d_pred)^2, s the prior's position uncertainty. With
 *        sigma_theta = 0 the bearing is not gated: the distance term alone (1 degree of freedom).
 * @param[in] sigma_rho   log-distance standard deviation of the observation, > 0
 * @param[in] sigma_theta bearing standard deviation of the observation, rad, >= 0
 * @param[in] s_m         position uncertainty of the prediction, m, >= 0
 * @param[in] d_min_m     predictions below d_min_m count as d_min_m, > 0
 * @return the NIS (>= 0), or a negative value if an argument is invalid
 */
arrest_real_t arrest_motion_nis(arrest_real_t d_obs_m, arrest_real_t th_obs_rad,
                                arrest_real_t d_pred_m, arrest_real_t th_pred_rad,
                                arrest_real_t sigma_rho, arrest_real_t sigma_theta,
                                arrest_real_t s_m, arrest_real_t d_min_m);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_MOTION_H */
