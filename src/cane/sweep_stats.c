/*
 * What the tools and the reference estimator ask of a sweep: a bin's value and the cluster
 * structure (Section V-B: runs of valid bins and of missing ones on the circle). In their own
 * module: the tracker's fast path walks the bins itself, so an estimator image does not carry
 * them.
 */
#include "arrest/sweep.h"

#include <string.h>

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
