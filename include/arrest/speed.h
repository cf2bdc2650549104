/*
 * Speed observations of the Strategic Speed Controller (Section V-C, eq. (12), (13)).
 *
 * Sign conventions (docs/model.md): v_rel > 0 means the TrackBot is closing in on the Leader
 * (eq. (5): d[n+1] = d[n] - dt * v_rel[n] - dt * u_2[n]); theta is the Leader's bearing in R_F in
 * radians, counter-clockwise positive; v_L^m is the Leader's speed component along the line of sight,
 * positive when it moves away from the TrackBot.
 *
 * Layer: CAST (uses core, CANE).
 */
#ifndef ARREST_SPEED_H
#define ARREST_SPEED_H

#include "arrest/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Speed strategy of the tracker. */
typedef enum {
    ARREST_STRATEGY_OPTIMISTIC = 0, /**< eq. (12): the Leader is assumed static */
    ARREST_STRATEGY_PRAGMATIC = 1,  /**< eq. (13): the Leader keeps its observed speed */
    ARREST_STRATEGY_BASELINE = 2,   /**< Section VII-B: basic correlation, no filter, v = min(v_F^max, d/dt) */
    ARREST_STRATEGY_BLENDED = 3     /**< extension (Section XI): Optimistic and Pragmatic weighted by
                                         the confidence of the filtered Leader speed */
} arrest_strategy_t;

/** One speed observation. */
typedef struct {
    arrest_real_t v_rel_mps;    /**< v_rel^m[n], m/s */
    arrest_real_t v_l_next_mps; /**< v_L^e[n+1], m/s (0 for Optimistic) */
    arrest_real_t v_l_mps;      /**< Pragmatic: |Leader displacement| / dt, m/s (0 for Optimistic) */
    arrest_real_t theta_v_rad;  /**< Pragmatic: theta_v[n], Leader's heading relative to the line of sight */
} arrest_speed_obs_t;

/**
 * @brief eq. (12), Optimistic: v_rel^m = v_rel^e - (d^m - d^e cos(theta^m)) / dt; v_L^e[n+1] = 0.
 * @param[in]  d_m       distance observation d^m[n], m
 * @param[in]  theta_rad angle observation theta^m[n], rad
 * @param[in]  d_e       d^e[n]: the LQG prior prediction of the distance for period n, m
 * @param[in]  v_rel_e   v_rel^e[n]: the LQG prior prediction of the relative speed, m/s
 * @param[in]  dt        decision period, s, > 0
 * @param[out] out       the observation (all 0 on error)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_NONFINITE, ARREST_ERR_PARAM (dt <= 0)
 */
arrest_err_t arrest_speed_optimistic(arrest_real_t d_m, arrest_real_t theta_rad, arrest_real_t d_e,
                                     arrest_real_t v_rel_e, arrest_real_t dt,
                                     arrest_speed_obs_t *out);

/**
 * @brief eq. (13), Pragmatic: v1 = d^m cos(theta^m) - d^e, v2 = d^m sin(theta^m),
 *        v_L = sqrt(v1^2 + v2^2) / dt, theta_v = atan2(v2, v1) - theta^m,
 *        v_L^e[n+1] = v_L^m = v_L cos(theta_v), v_rel^m = v_F[n] - v_L^m.
 * @param[in]  d_m       distance observation d^m[n], m
 * @param[in]  theta_rad angle observation theta^m[n], rad
 * @param[in]  d_e       d^e[n]: where the Leader was last estimated to be, on the TrackBot's
 *                       current x axis (the previous posterior distance minus the TrackBot's own
 *                       travel, docs/model.md), m; may be negative after an overshoot
 * @param[in]  v_f       v_F[n]: the TrackBot's own speed over the last period, m/s
 * @param[in]  dt        decision period, s, > 0
 * @param[out] out       the observation (all 0 on error)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_NONFINITE, ARREST_ERR_PARAM (dt <= 0)
 */
arrest_err_t arrest_speed_pragmatic(arrest_real_t d_m, arrest_real_t theta_rad, arrest_real_t d_e,
                                    arrest_real_t v_f, arrest_real_t dt, arrest_speed_obs_t *out);

/**
 * @brief eq. (13) for a Leader reference point off the x axis: v1 = d^m cos(theta^m) - x_e,
 *        v2 = d^m sin(theta^m) - y_e, then as arrest_speed_pragmatic(). With y_e = 0 this is
 *        eq. (13) exactly; y_e != 0 arises only when the TrackBot's last turn differed from the
 *        command (replayed traces, randomised moves), see docs/model.md.
 * @return as arrest_speed_pragmatic()
 */
arrest_err_t arrest_speed_pragmatic_xy(arrest_real_t d_m, arrest_real_t theta_rad, arrest_real_t x_e,
                                       arrest_real_t y_e, arrest_real_t v_f, arrest_real_t dt,
                                       arrest_speed_obs_t *out);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_SPEED_H */
