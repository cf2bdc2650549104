/*
 * Path-loss calibration: the power the model gives at a distance, the path-loss exponent of eq. (7)
 * and the pairwise eta of Section VII-A (in their own module: the tracker never calls them, so an
 * estimator image does not carry them).
 */
#include "arrest/distance.h"

#include "../core/mathx.h"
#include "distance_priv.h"

arrest_err_t arrest_pathloss_power(const arrest_pathloss_t *pl, arrest_real_t d_m,
                                   arrest_real_t *p_dbm)
{
    arrest_err_t err;
    if (pl == NULL || p_dbm == NULL) {
        return ARREST_ERR_NULL;
    }
    *p_dbm = ARREST_R(0.0);
    err = arrest_pathloss_check(pl);
    if (err != ARREST_OK) {
        return err;
    }
    if (!arrest_isfinite(d_m)) {
        return ARREST_ERR_NONFINITE;
    }
    if (d_m <= ARREST_R(0.0)) {
        return ARREST_ERR_PARAM;
    }
    *p_dbm = pl->p_ref_dbm - ARREST_R(10.0) * pl->eta * RLOG10(d_m / pl->d_ref_m);
    return ARREST_OK;
}

arrest_err_t arrest_eta_initial(arrest_real_t p_ref_dbm, arrest_real_t p0_dbm, arrest_real_t d0_m,
                                arrest_real_t d_ref_m, arrest_real_t *eta)
{
    arrest_real_t e;
    if (eta == NULL) {
        return ARREST_ERR_NULL;
    }
    *eta = ARREST_R(0.0);
    if (!arrest_isfinite(p_ref_dbm) || !arrest_isfinite(p0_dbm) || !arrest_isfinite(d0_m) ||
        !arrest_isfinite(d_ref_m)) {
        return ARREST_ERR_NONFINITE;
    }
    if (d_ref_m <= ARREST_R(0.0)) {
        return ARREST_ERR_PARAM;
    }
    if (d0_m <= d_ref_m) {
        return ARREST_ERR_CALIB; /* log10(d0/d_ref) <= 0: eq. (7) divides by zero or flips sign */
    }
    e = (p_ref_dbm - p0_dbm) / (ARREST_R(10.0) * RLOG10(d0_m / d_ref_m));
    if (!(e > ARREST_R(0.0)) || !arrest_isfinite(e)) {
        return ARREST_ERR_CALIB;
    }
    *eta = e;
    return ARREST_OK;
}

arrest_err_t arrest_eta_pairwise(const arrest_real_t *d_m, const arrest_real_t *p_dbm, uint32_t n,
                                 arrest_real_t d_ref_m, arrest_real_t *eta,
                                 arrest_real_t *p_ref_dbm)
{
    uint32_t i;
    uint32_t j;
    int32_t pairs = 0;
    arrest_real_t acc = ARREST_R(0.0);
    arrest_real_t e;
    arrest_real_t pr = ARREST_R(0.0);
    const arrest_real_t min_lr = RLOG10(ARREST_R(ARREST_CALIB_MIN_D_RATIO));
    if (eta != NULL) {
        *eta = ARREST_R(0.0);
    }
    if (p_ref_dbm != NULL) {
        *p_ref_dbm = ARREST_R(0.0);
    }
    if (d_m == NULL || p_dbm == NULL || eta == NULL) {
        return ARREST_ERR_NULL;
    }
    if (!arrest_isfinite(d_ref_m)) {
        return ARREST_ERR_NONFINITE;
    }
    if (d_ref_m <= ARREST_R(0.0)) {
        return ARREST_ERR_PARAM;
    }
    for (i = 0; i < n; i++) {
        if (!arrest_isfinite(d_m[i]) || !arrest_isfinite(p_dbm[i])) {
            return ARREST_ERR_NONFINITE;
        }
        if (d_m[i] <= ARREST_R(0.0) || d_m[i] > ARREST_R(ARREST_D_LIMIT_M)) {
            return ARREST_ERR_PARAM;
        }
    }
    for (i = 0; i < n; i++) {
        for (j = i + 1; j < n; j++) {
            /* eq. (7) with d_i in place of d_ref and P_i in place of P_ref */
            arrest_real_t lr = RLOG10(d_m[j] / d_m[i]);
            if (RFABS(lr) < min_lr) {
                continue; /* (nearly) the same distance: no information about eta */
            }
            acc += (p_dbm[i] - p_dbm[j]) / (ARREST_R(10.0) * lr);
            pairs++;
            if (pairs == INT32_MAX) {
                return ARREST_ERR_OVERFLOW;
            }
        }
    }
    if (pairs == 0) {
        return ARREST_ERR_CALIB;
    }
    e = acc / (arrest_real_t)pairs;
    if (!(e > ARREST_R(0.0)) || e > ARREST_R(ARREST_ETA_MAX)) {
        return ARREST_ERR_CALIB;
    }
    for (i = 0; i < n; i++) {
        pr += p_dbm[i] + ARREST_R(10.0) * e * RLOG10(d_m[i] / d_ref_m);
    }
    *eta = e;
    if (p_ref_dbm != NULL) {
        *p_ref_dbm = pr / (arrest_real_t)n;
    }
    return pairs;
}
