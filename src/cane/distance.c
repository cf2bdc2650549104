/*
 * Distance observations: eq. (6) and the mean power (the model's inverse and the calibration of
 * eq. (7): calib.c).
 */
#include "arrest/distance.h"

#include "../core/mathx.h"
#include "distance_priv.h"

arrest_err_t arrest_pathloss_check(const arrest_pathloss_t *pl)
{
    if (!arrest_isfinite(pl->p_ref_dbm) || !arrest_isfinite(pl->eta) ||
        !arrest_isfinite(pl->d_ref_m)) {
        return ARREST_ERR_NONFINITE;
    }
    if (pl->eta <= ARREST_R(0.0) || pl->d_ref_m <= ARREST_R(0.0)) {
        return ARREST_ERR_PARAM;
    }
    return ARREST_OK;
}

arrest_err_t arrest_pathloss_distance(const arrest_pathloss_t *pl, arrest_real_t p_dbm,
                                      arrest_real_t *d_m)
{
    arrest_err_t err;
    if (pl == NULL || d_m == NULL) {
        return ARREST_ERR_NULL;
    }
    *d_m = ARREST_R(0.0);
    err = arrest_pathloss_check(pl);
    if (err != ARREST_OK) {
        return err;
    }
    if (!arrest_isfinite(p_dbm)) {
        return ARREST_ERR_NONFINITE;
    }
    *d_m = pl->d_ref_m * RPOW(ARREST_R(10.0), (pl->p_ref_dbm - p_dbm) / (ARREST_R(10.0) * pl->eta));
    return ARREST_OK;
}

arrest_err_t arrest_distance_power(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                                   arrest_real_t aoa_deg, arrest_real_t *p_dbm)
{
    uint32_t k;
    arrest_real_t acc = ARREST_R(0.0);
    if (sweep == NULL || p_dbm == NULL) {
        return ARREST_ERR_NULL;
    }
    *p_dbm = ARREST_R(0.0);
    if (pattern == NULL) {
        return arrest_sweep_mean(sweep, p_dbm);
    }
    if (sweep->n_valid == 0) {
        return ARREST_ERR_EMPTY;
    }
    if (!arrest_isfinite(aoa_deg)) {
        return ARREST_ERR_NONFINITE;
    }
    for (k = 0; k < ARREST_SWEEP_BINS; k++) {
        if (sweep->count[k] > 0) {
            arrest_real_t r = (arrest_real_t)sweep->sum[k] / (arrest_real_t)sweep->count[k];
            /* the Leader is at offset (aoa - phi_k) from the antenna's boresight at bin k */
            acc += r - arrest_pattern_gain(pattern, aoa_deg - arrest_sweep_bin_angle(k));
        }
    }
    *p_dbm = acc / (arrest_real_t)sweep->n_valid + arrest_pattern_mean(pattern);
    return ARREST_OK;
}

arrest_err_t arrest_distance_observe(const arrest_pathloss_t *pl, const arrest_sweep_t *sweep,
                                     const arrest_pattern_t *pattern, arrest_real_t aoa_deg,
                                     arrest_real_t *d_m, arrest_real_t *p_dbm)
{
    arrest_real_t p;
    arrest_err_t err;
    if (d_m == NULL) {
        return ARREST_ERR_NULL;
    }
    *d_m = ARREST_R(0.0);
    if (p_dbm != NULL) {
        *p_dbm = ARREST_R(0.0);
    }
    if (pl == NULL) {
        return ARREST_ERR_NULL;
    }
    err = arrest_distance_power(sweep, pattern, aoa_deg, &p);
    if (err != ARREST_OK) {
        return err;
    }
    if (p_dbm != NULL) {
        *p_dbm = p;
    }
    return arrest_pathloss_distance(pl, p, d_m);
}
