/*
 * Sweep binning, mean and extremes (Section V-B; per-bin values and the clusters: sweep_stats.c).
 */
#include "arrest/sweep.h"

#include <string.h>

#include "../core/mathx.h"

arrest_err_t arrest_sweep_init(arrest_sweep_t *sweep)
{
    if (sweep == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(sweep, 0, sizeof(*sweep));
    return ARREST_OK;
}

arrest_err_t arrest_sweep_bin_of(arrest_real_t angle_deg, uint16_t *bin)
{
    if (bin == NULL) {
        return ARREST_ERR_NULL;
    }
    *bin = 0;
    if (!arrest_isfinite(angle_deg)) {
        return ARREST_ERR_NONFINITE;
    }
    if (angle_deg < ARREST_R(-180.0) || angle_deg >= ARREST_R(180.0)) {
        return ARREST_ERR_RANGE;
    }
    {
        /* nearest bin; the +0.5 makes exact bin angles robust to rounding of the step */
        arrest_real_t x = (angle_deg + ARREST_R(180.0)) / ARREST_R(ARREST_SWEEP_STEP_DEG);
        /* x + 0.5 > 0: the conversion's truncation is the floor (no libm call per sample) */
        int32_t i = (int32_t)(x + ARREST_R(0.5));
        if (i >= ARREST_SWEEP_BINS) {
            i -= ARREST_SWEEP_BINS;
        }
        if (i < 0) {
            i = 0;
        }
        *bin = (uint16_t)i;
    }
    return ARREST_OK;
}

arrest_real_t arrest_sweep_bin_angle(uint32_t bin)
{
    int32_t i = (int32_t)(bin % (uint32_t)ARREST_SWEEP_BINS);
    /* (360 i - 180 N) / N: an exact integer numerator and one correctly rounded division, so the
     * result is the real type's nearest value to the true angle, without double arithmetic */
    return (arrest_real_t)(360 * i - 180 * ARREST_SWEEP_BINS) / (arrest_real_t)ARREST_SWEEP_BINS;
}

arrest_err_t arrest_sweep_add_bin(arrest_sweep_t *sweep, uint16_t bin, int16_t rssi_dbm)
{
    if (sweep == NULL) {
        return ARREST_ERR_NULL;
    }
    if (bin >= ARREST_SWEEP_BINS || rssi_dbm < ARREST_RSSI_MIN_DBM || rssi_dbm > ARREST_RSSI_MAX_DBM) {
        return ARREST_ERR_RANGE;
    }
    if (sweep->count[bin] == UINT16_MAX || sweep->n_samples == UINT32_MAX) {
        return ARREST_ERR_OVERFLOW;
    }
    if (sweep->count[bin] == 0) {
        sweep->n_valid++;
    }
    sweep->count[bin]++;
    sweep->sum[bin] += rssi_dbm;
    sweep->n_samples++;
    return ARREST_OK;
}

arrest_err_t arrest_sweep_add(arrest_sweep_t *sweep, arrest_real_t angle_deg, int16_t rssi_dbm)
{
    uint16_t bin;
    arrest_err_t err;
    if (sweep == NULL) {
        return ARREST_ERR_NULL;
    }
    err = arrest_sweep_bin_of(angle_deg, &bin);
    if (err != ARREST_OK) {
        return err;
    }
    return arrest_sweep_add_bin(sweep, bin, rssi_dbm);
}

/* The sum over the bins of sum[i] / count[i] when every valid bin holds one or two samples and
 * |sum[i]| <= 2^23 / ARREST_SWEEP_BINS (the usual sweeps): every mean is then a multiple of 1/2,
 * every partial sum of them one of magnitude at most 2^23, which arrest_real_t represents
 * exactly, so the floating-point sum in any order is half the integer sum of the doubled means:
 * one conversion instead of two conversions, a division and an addition per bin (about 120
 * instructions per bin on a core without an FPU). Returns 0 (acc untouched) otherwise. */
static int sum_small(const arrest_sweep_t *sweep, arrest_real_t *acc)
{
    const int32_t lim = (int32_t)(((int32_t)1 << 23) / ARREST_SWEEP_BINS);
    int32_t t = 0;
    uint32_t i;
    for (i = 0; i < ARREST_SWEEP_BINS; i++) {
        int32_t v = sweep->sum[i];
        uint16_t n = sweep->count[i];
        if (n == 0) {
            continue;
        }
        if (n > 2 || v > lim || v < -lim) {
            return 0;
        }
        t += n == 1 ? 2 * v : v;
    }
    *acc = (arrest_real_t)t * ARREST_R(0.5);
    return 1;
}

arrest_err_t arrest_sweep_mean(const arrest_sweep_t *sweep, arrest_real_t *mean_dbm)
{
    uint32_t i;
    arrest_real_t acc = ARREST_R(0.0);
    if (sweep == NULL || mean_dbm == NULL) {
        return ARREST_ERR_NULL;
    }
    *mean_dbm = ARREST_R(0.0);
    if (sweep->n_valid == 0) {
        return ARREST_ERR_EMPTY;
    }
    if (!sum_small(sweep, &acc)) {
        for (i = 0; i < ARREST_SWEEP_BINS; i++) {
            if (sweep->count[i] == 1) {
                acc += (arrest_real_t)sweep->sum[i]; /* x / 1 = x exactly */
            } else if (sweep->count[i] > 0) {
                acc += (arrest_real_t)sweep->sum[i] / (arrest_real_t)sweep->count[i];
            }
        }
    }
    *mean_dbm = acc / (arrest_real_t)sweep->n_valid;
    return ARREST_OK;
}

arrest_err_t arrest_sweep_extrema(const arrest_sweep_t *sweep, arrest_real_t *min_dbm,
                                  arrest_real_t *max_dbm)
{
    uint32_t i;
    int first = 1;
    arrest_real_t lo = ARREST_R(0.0);
    arrest_real_t hi = ARREST_R(0.0);
    if (sweep == NULL || min_dbm == NULL || max_dbm == NULL) {
        return ARREST_ERR_NULL;
    }
    *min_dbm = ARREST_R(0.0);
    *max_dbm = ARREST_R(0.0);
    if (sweep->n_valid == 0) {
        return ARREST_ERR_EMPTY;
    }
    for (i = 0; i < ARREST_SWEEP_BINS; i++) {
        if (sweep->count[i] > 0) {
            arrest_real_t v = (arrest_real_t)sweep->sum[i] / (arrest_real_t)sweep->count[i];
            if (first || v < lo) {
                lo = v;
            }
            if (first || v > hi) {
                hi = v;
            }
            first = 0;
        }
    }
    *min_dbm = lo;
    *max_dbm = hi;
    return ARREST_OK;
}
