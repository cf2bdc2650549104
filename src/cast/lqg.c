/*
 * LQG predict/update/control of eq. (4)-(5) with precomputed gains.
 */
#include "arrest/lqg.h"

#include <string.h>

arrest_err_t arrest_lqg_init(arrest_lqg_t *lqg, arrest_real_t dt, const arrest_real_t *x0)
{
    uint32_t i;
    if (lqg == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(lqg, 0, sizeof(*lqg));
    if (!arrest_isfinite(dt)) {
        return ARREST_ERR_NONFINITE;
    }
    if (dt <= ARREST_R(0.0)) {
        return ARREST_ERR_PARAM;
    }
    if (x0 != NULL) {
        for (i = 0; i < 3; i++) {
            if (!arrest_isfinite(x0[i])) {
                return ARREST_ERR_NONFINITE;
            }
        }
        for (i = 0; i < 3; i++) {
            lqg->x[i] = x0[i];
        }
    }
    lqg->dt = dt;
    return ARREST_OK;
}

arrest_err_t arrest_lqg_predict(arrest_lqg_t *lqg)
{
    arrest_real_t d;
    arrest_real_t v;
    arrest_real_t th;
    if (lqg == NULL) {
        return ARREST_ERR_NULL;
    }
    /* A S + B U with the sparsity of eq. (5) written out; u_1 has no effect (B's first column is 0) */
    d = lqg->x[0] - lqg->dt * lqg->x[1] - lqg->dt * lqg->u[1];
    v = lqg->x[1] + lqg->u[1];
    th = lqg->x[2] - lqg->u[2];
    lqg->x[0] = d;
    lqg->x[1] = v;
    lqg->x[2] = arrest_wrap_rad(th);
    return ARREST_OK;
}

arrest_err_t arrest_lqg_update(arrest_lqg_t *lqg, const arrest_gains_t *g, const arrest_real_t obs[3])
{
    arrest_real_t inn[3];
    arrest_real_t nx[3];
    uint32_t i;
    uint32_t j;
    if (lqg == NULL || g == NULL || obs == NULL) {
        return ARREST_ERR_NULL;
    }
    for (i = 0; i < 3; i++) {
        if (!arrest_isfinite(obs[i])) {
            return ARREST_ERR_NONFINITE;
        }
    }
    inn[0] = obs[0] - lqg->x[0];
    inn[1] = obs[1] - lqg->x[1];
    inn[2] = arrest_wrap_rad(obs[2] - lqg->x[2]);
    for (i = 0; i < 3; i++) {
        nx[i] = lqg->x[i];
        for (j = 0; j < 3; j++) {
            nx[i] += g->K[i][j] * inn[j];
        }
    }
    for (i = 0; i < 3; i++) {
        if (!arrest_isfinite(nx[i])) {
            return ARREST_ERR_NONFINITE;
        }
    }
    lqg->x[0] = nx[0];
    lqg->x[1] = nx[1];
    lqg->x[2] = arrest_wrap_rad(nx[2]);
    return ARREST_OK;
}

arrest_err_t arrest_lqg_rotate(arrest_lqg_t *lqg, arrest_real_t *turn_rad)
{
    if (lqg == NULL || turn_rad == NULL) {
        return ARREST_ERR_NULL;
    }
    *turn_rad = arrest_wrap_rad(lqg->x[2]);
    lqg->x[2] = ARREST_R(0.0);
    return ARREST_OK;
}

arrest_err_t arrest_lqg_control(arrest_lqg_t *lqg, const arrest_gains_t *g)
{
    uint32_t i;
    uint32_t j;
    if (lqg == NULL || g == NULL) {
        return ARREST_ERR_NULL;
    }
    for (i = 0; i < 3; i++) {
        lqg->u[i] = ARREST_R(0.0);
        for (j = 0; j < 3; j++) {
            lqg->u[i] -= g->L[i][j] * lqg->x[j];
        }
    }
    return ARREST_OK;
}
