/*
 * Speed observations: eq. (12) Optimistic, eq. (13) Pragmatic.
 */
#include "arrest/speed.h"

#include <string.h>

#include "../core/mathx.h"

static arrest_err_t check(arrest_real_t a, arrest_real_t b, arrest_real_t c, arrest_real_t d,
                          arrest_real_t dt, arrest_speed_obs_t *out)
{
    if (out == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(out, 0, sizeof(*out));
    if (!arrest_isfinite(a) || !arrest_isfinite(b) || !arrest_isfinite(c) || !arrest_isfinite(d) ||
        !arrest_isfinite(dt)) {
        return ARREST_ERR_NONFINITE;
    }
    if (dt <= ARREST_R(0.0)) {
        return ARREST_ERR_PARAM;
    }
    return ARREST_OK;
}

arrest_err_t arrest_speed_optimistic(arrest_real_t d_m, arrest_real_t theta_rad, arrest_real_t d_e,
                                     arrest_real_t v_rel_e, arrest_real_t dt,
                                     arrest_speed_obs_t *out)
{
    arrest_err_t err = check(d_m, theta_rad, d_e, v_rel_e, dt, out);
    if (err != ARREST_OK) {
        return err;
    }
    out->v_rel_mps = v_rel_e - (d_m - d_e * RCOS(theta_rad)) / dt;
    out->v_l_next_mps = ARREST_R(0.0);
    return ARREST_OK;
}

arrest_err_t arrest_speed_pragmatic_xy(arrest_real_t d_m, arrest_real_t theta_rad, arrest_real_t x_e,
                                       arrest_real_t y_e, arrest_real_t v_f, arrest_real_t dt,
                                       arrest_speed_obs_t *out)
{
    arrest_real_t v1;
    arrest_real_t v2;
    arrest_real_t v_l;
    arrest_real_t theta_v;
    arrest_real_t v_lm;
    arrest_err_t err = check(d_m, theta_rad, x_e, v_f, dt, out);
    if (err != ARREST_OK) {
        return err;
    }
    if (!arrest_isfinite(y_e)) {
        return ARREST_ERR_NONFINITE;
    }
    /* Leader displacement over the period, in the TrackBot's current frame */
    v1 = d_m * RCOS(theta_rad) - x_e;
    v2 = d_m * RSIN(theta_rad) - y_e;
    v_l = RSQRT(v1 * v1 + v2 * v2) / dt;
    /* atan2, not arctan(v2/v1): keeps the quadrant and is defined for v1 = 0 (atan2(0,0) = 0) */
    theta_v = RATAN2(v2, v1) - theta_rad;
    v_lm = v_l * RCOS(theta_v);
    out->v_l_mps = v_l;
    out->theta_v_rad = theta_v;
    out->v_l_next_mps = v_lm;
    out->v_rel_mps = v_f - v_lm;
    return ARREST_OK;
}

