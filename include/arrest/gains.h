/*
 * LQG gains: the steady-state Kalman gain K (a-posteriori form) and the LQR gain L of eq. (4).
 * They are solved offline (cli/arrest-gains, docs/gains.md) and compiled in; the firmware never
 * solves a Riccati equation. Host tools may fill an arrest_gains_t from the dare module at start-up.
 *
 * Layer: CAST (uses core, CANE).
 */
#ifndef ARREST_GAINS_H
#define ARREST_GAINS_H

#include "arrest/speed.h"
#include "arrest/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Gains of one design. sizeof = 18 * sizeof(arrest_real_t) + 16 (88 bytes for float). */
typedef struct {
    arrest_real_t K[3][3];          /**< Kalman gain, S^ = S^- + K (O - C S^-) */
    arrest_real_t L[3][3];          /**< LQR gain, U = -L S^ */
    arrest_real_t dt_s;             /**< design decision period, s */
    arrest_real_t v_l_max_mps;      /**< design v_L^max, m/s */
    arrest_real_t v_f_max_mps;      /**< design v_F^max, m/s */
    arrest_strategy_t strategy;     /**< design strategy (Optimistic or Pragmatic) */
} arrest_gains_t;

/**
 * @brief The compiled-in gains for a strategy (design chosen at build time by GAINS_DESIGN).
 * @param[in]  strategy ARREST_STRATEGY_OPTIMISTIC or ARREST_STRATEGY_PRAGMATIC
 * @param[out] g        the gains (all 0 on error)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_PARAM (Baseline has no gains)
 */
arrest_err_t arrest_gains_builtin(arrest_strategy_t strategy, arrest_gains_t *g);

/** @brief Name of the compiled-in design ("emulation" or "prototype"). */
const char *arrest_gains_builtin_design(void);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_GAINS_H */
