/*
 * Sweep binning and angular clusters (Section V-B).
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

int arrest_sweep_valid(const arrest_sweep_t *sweep, uint16_t bin)
{
    if (sweep == NULL || bin >= ARREST_SWEEP_BINS) {
        return 0;
    }
    return sweep->count[bin] > 0;
}

arrest_err_t arrest_sweep_value(const arrest_sweep_t *sweep, uint16_t bin, arrest_real_t *rssi_dbm)
{
    if (sweep == NULL || rssi_dbm == NULL) {
        return ARREST_ERR_NULL;
    }
    *rssi_dbm = ARREST_R(0.0);
    if (bin >= ARREST_SWEEP_BINS) {
        return ARREST_ERR_RANGE;
    }
    if (sweep->count[bin] == 0) {
        return ARREST_ERR_EMPTY;
    }
    *rssi_dbm = (arrest_real_t)sweep->sum[bin] / (arrest_real_t)sweep->count[bin];
    return ARREST_OK;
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
    for (i = 0; i < ARREST_SWEEP_BINS; i++) {
        if (sweep->count[i] > 0) {
            acc += (arrest_real_t)sweep->sum[i] / (arrest_real_t)sweep->count[i];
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

arrest_err_t arrest_sweep_clusters(const arrest_sweep_t *sweep, arrest_clusters_t *cl)
{
    uint32_t i;
    uint32_t start;
    uint32_t n = ARREST_SWEEP_BINS;
    if (sweep == NULL || cl == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(cl, 0, sizeof(*cl));
    for (i = 0; i < n; i++) {
        if (sweep->count[i] > 0) {
            cl->n_valid++;
        }
    }
    cl->n_missing = (uint16_t)(n - cl->n_valid);
    if (cl->n_valid == 0) {
        return ARREST_OK;
    }
    if (cl->n_missing == 0) {
        for (i = 0; i < n; i++) {
            cl->size[i] = (uint16_t)n;
        }
        cl->n_clusters = 1;
        cl->max_cluster = (uint16_t)n;
        cl->mean_cluster_bins = (arrest_real_t)n;
        return ARREST_OK;
    }
    /* Start the walk at the first bin of a cluster (valid, with a missing bin before it), so
     * that every run is seen whole, including one that wraps across +-180 degrees (bin n-1 is
     * next to bin 0). One exists because 0 < n_valid < n. */
    start = 0;
    while (!(sweep->count[start] > 0 && sweep->count[(start + n - 1) % n] == 0)) {
        start++;
    }
    i = 0;
    while (i < n) {
        uint32_t k = (start + i) % n;
        uint32_t len = 0;
        int valid = sweep->count[k] > 0;
        while (i + len < n && ((sweep->count[(start + i + len) % n] > 0) == valid)) {
            len++;
        }
        if (valid) {
            uint32_t j;
            for (j = 0; j < len; j++) {
                cl->size[(start + i + j) % n] = (uint16_t)len;
            }
            cl->n_clusters++;
            if (len > cl->max_cluster) {
                cl->max_cluster = (uint16_t)len;
            }
        } else {
            cl->n_gaps++;
            if (len > cl->max_gap) {
                cl->max_gap = (uint16_t)len;
            }
        }
        i += len;
    }
    cl->mean_cluster_bins = (arrest_real_t)cl->n_valid / (arrest_real_t)cl->n_clusters;
    cl->mean_gap_bins = (arrest_real_t)cl->n_missing / (arrest_real_t)cl->n_gaps;
    return ARREST_OK;
}
