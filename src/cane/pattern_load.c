/*
 * Measured antenna patterns onto the sweep bins: a table of ARREST_SWEEP_BINS gains, or any
 * angle/gain table resampled (in their own module: an estimator with the model pattern does not
 * carry them).
 */
#include "arrest/pattern.h"

#include <string.h>

#include "arrest/sweep.h"
#include "../core/mathx.h"

arrest_err_t arrest_pattern_set(arrest_pattern_t *p, const arrest_real_t *g_db, uint32_t n)
{
    uint32_t j;
    if (p == NULL || g_db == NULL) {
        if (p != NULL) {
            memset(p, 0, sizeof(*p));
        }
        return ARREST_ERR_NULL;
    }
    memset(p, 0, sizeof(*p));
    if (n != ARREST_SWEEP_BINS) {
        return ARREST_ERR_PARAM;
    }
    for (j = 0; j < n; j++) {
        if (!arrest_isfinite(g_db[j])) {
            return ARREST_ERR_NONFINITE;
        }
    }
    for (j = 0; j < n; j++) {
        p->g_db[j] = g_db[j];
    }
    return arrest_pattern_prepare(p);
}

arrest_err_t arrest_pattern_resample(arrest_pattern_t *p, const arrest_real_t *angle_deg,
                                     const arrest_real_t *gain_db, uint32_t n)
{
    uint32_t i;
    uint32_t j;
    if (p == NULL || angle_deg == NULL || gain_db == NULL) {
        if (p != NULL) {
            memset(p, 0, sizeof(*p));
        }
        return ARREST_ERR_NULL;
    }
    memset(p, 0, sizeof(*p));
    if (n < 2) {
        return ARREST_ERR_PARAM;
    }
    for (i = 0; i < n; i++) {
        if (!arrest_isfinite(angle_deg[i]) || !arrest_isfinite(gain_db[i])) {
            return ARREST_ERR_NONFINITE;
        }
        if (angle_deg[i] < ARREST_R(-180.0) || angle_deg[i] > ARREST_R(180.0)) {
            return ARREST_ERR_RANGE;
        }
        if (i > 0 && !(angle_deg[i] > angle_deg[i - 1])) {
            return ARREST_ERR_PARAM;
        }
    }
    for (j = 0; j < ARREST_SWEEP_BINS; j++) {
        /* target offset in [-180, 180); find the bracketing pair on the circle */
        arrest_real_t x = arrest_sweep_bin_angle(j);
        arrest_real_t x0;
        arrest_real_t x1;
        arrest_real_t y0;
        arrest_real_t y1;
        uint32_t k = 0;
        while (k < n && angle_deg[k] <= x) {
            k++;
        }
        if (k == 0 || k == n) {
            /* between the last point and the first one, across +-180 */
            x0 = angle_deg[n - 1];
            y0 = gain_db[n - 1];
            x1 = angle_deg[0] + ARREST_R(360.0);
            y1 = gain_db[0];
            if (k == 0) {
                x += ARREST_R(360.0);
            }
        } else {
            x0 = angle_deg[k - 1];
            y0 = gain_db[k - 1];
            x1 = angle_deg[k];
            y1 = gain_db[k];
        }
        if (x1 - x0 <= ARREST_R(0.0)) {
            p->g_db[j] = y0; /* the first and last point coincide on the circle (-180 and 180) */
        } else {
            p->g_db[j] = y0 + (y1 - y0) * (x - x0) / (x1 - x0);
        }
    }
    return arrest_pattern_prepare(p);
}
