/*
 * The LQG of Section IV-A: state S = [d, v_rel, theta] (m, m/s, rad), eq. (5)
 *   A = [[1, -dt, 0], [0, 1, 0], [0, 0, 1]],  B = [[0, -dt, 0], [0, 1, 0], [0, 0, -1]],  C = I,
 * steady-state predict/update of eq. (4) with a precomputed K and LQR U = -L S with a precomputed L.
 *
 * One period, in the order the tracker calls it:
 *   arrest_lqg_predict()  S^- = A S^ + B U                 (prior for period n)
 *   arrest_lqg_update()   S^  = S^- + K (O - C S^-)        (posterior), or keep S^- when no O
 *   arrest_lqg_rotate()   turn = theta^, theta^ = 0        (the rotation tweak of Section IV-A)
 *   arrest_lqg_control()  U = -L S^
 * sizeof(arrest_lqg_t) = 8 * sizeof(arrest_real_t) (32 bytes for float).
 *
 * Layer: CAST (uses core, CANE).
 */
#ifndef ARREST_LQG_H
#define ARREST_LQG_H

#include "arrest/gains.h"
#include "arrest/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Index of each state component. */
#define ARREST_S_D 0
#define ARREST_S_V 1
#define ARREST_S_THETA 2

/** LQG state. */
typedef struct {
    arrest_real_t x[3]; /**< current estimate S^ (after update/rotation) or prior S^- (after predict) */
    arrest_real_t u[3]; /**< last control U */
    arrest_real_t dt;   /**< delta t, s */
    arrest_real_t reserved;
} arrest_lqg_t;

/**
 * @brief Initialise with S^(0) = E(S(0)) (eq. (4)) and U = 0.
 * @param[out] lqg the state (zeroed on error)
 * @param[in]  dt  delta t, s, > 0
 * @param[in]  x0  initial state [d, v_rel, theta] (NULL: zero)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_NONFINITE, ARREST_ERR_PARAM (dt <= 0)
 */
arrest_err_t arrest_lqg_init(arrest_lqg_t *lqg, arrest_real_t dt, const arrest_real_t *x0);

/** @brief eq. (5): fill A and B for a given dt (C is the identity). @return ARREST_OK, ARREST_ERR_NULL */
arrest_err_t arrest_lqg_model(arrest_real_t dt, arrest_real_t A[3][3], arrest_real_t B[3][3]);

/** @brief Prior S^- = A S^ + B U, in place. @return ARREST_OK, ARREST_ERR_NULL */
arrest_err_t arrest_lqg_predict(arrest_lqg_t *lqg);

/**
 * @brief Posterior S^ = S^- + K (O - S^-), in place. The angle innovation is wrapped onto
 *        [-pi, pi) so that a bearing just across +-180 degrees is a small correction.
 * @param[in] obs O = [d^m, v_rel^m, theta^m] (m, m/s, rad)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_NONFINITE (state unchanged)
 */
arrest_err_t arrest_lqg_update(arrest_lqg_t *lqg, const arrest_gains_t *g, const arrest_real_t obs[3]);

/**
 * @brief Rotation tweak: return theta^ (wrapped onto [-pi, pi)) and set theta^ = 0.
 * @param[out] turn_rad the rotation the TrackBot must make, rad, counter-clockwise positive
 * @return ARREST_OK, ARREST_ERR_NULL
 */
arrest_err_t arrest_lqg_rotate(arrest_lqg_t *lqg, arrest_real_t *turn_rad);

/** @brief LQR U = -L S^, stored in lqg->u. @return ARREST_OK, ARREST_ERR_NULL */
arrest_err_t arrest_lqg_control(arrest_lqg_t *lqg, const arrest_gains_t *g);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_LQG_H */
