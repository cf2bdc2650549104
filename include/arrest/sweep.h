/*
 * One 360-degree RSSI sweep (Section V-B, eq. (8)): ARREST_SWEEP_BINS antenna orientations over
 * [-180, 180) degrees, bin i at orientation -180 + i * ARREST_SWEEP_STEP_DEG, counter-clockwise
 * positive in the TrackBot frame R_F. A bin with no sample is "missing": the indicator I_{r'_k}
 * of eq. (9) is (count[k] > 0). Repeated hits of one bin are averaged.
 *
 * sizeof(arrest_sweep_t) = 6 * ARREST_SWEEP_BINS + 8 bytes (1208 at 200 bins).
 *
 * Layer: CANE (uses core).
 */
#ifndef ARREST_SWEEP_H
#define ARREST_SWEEP_H

#include <stdint.h>

#include "arrest/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** One sweep. Caller-owned; initialise with arrest_sweep_init() or ARREST_SWEEP_INIT. */
typedef struct {
    int32_t sum[ARREST_SWEEP_BINS];    /**< sum of the RSSI samples of each bin, dBm */
    uint16_t count[ARREST_SWEEP_BINS]; /**< samples in each bin; 0 = missing */
    uint16_t n_valid;                  /**< bins with count > 0 */
    uint16_t reserved;                 /**< padding, always 0 */
    uint32_t n_samples;                /**< samples added in all */
} arrest_sweep_t;

/** Static initialiser of an empty sweep. */
#define ARREST_SWEEP_INIT { { 0 }, { 0 }, 0, 0, 0 }

/**
 * Clusters and gaps of a sweep (Definition "Angular Cluster", Section V-B): maximal runs of
 * contiguous valid bins, taken on the circle, so that a run crossing +-180 degrees is one cluster.
 * sizeof = 2 * ARREST_SWEEP_BINS + 12 + 2 * sizeof(arrest_real_t).
 */
typedef struct {
    uint16_t size[ARREST_SWEEP_BINS]; /**< size |Lambda| of the cluster holding each valid bin; 0 for missing bins */
    uint16_t n_valid;                 /**< valid bins */
    uint16_t n_missing;               /**< missing bins */
    uint16_t n_clusters;              /**< clusters (0 for an empty sweep, 1 for a full one) */
    uint16_t n_gaps;                  /**< gaps = runs of missing bins (0 for a full sweep) */
    uint16_t max_cluster;             /**< largest cluster, bins */
    uint16_t max_gap;                 /**< largest gap, bins */
    arrest_real_t mean_cluster_bins;  /**< lambda_a of eq. (11), bins (0 if no cluster) */
    arrest_real_t mean_gap_bins;      /**< mu_a of eq. (11), bins (0 if no gap) */
} arrest_clusters_t;

/** @brief Make a sweep empty. @return ARREST_OK or ARREST_ERR_NULL. */
arrest_err_t arrest_sweep_init(arrest_sweep_t *sweep);

/**
 * @brief Bin of an antenna orientation: the nearest bin, with 180 - step/2 and above going to
 *        bin 0 (-180 degrees).
 * @param[in]  angle_deg antenna orientation, degrees, in [-180, 180)
 * @param[out] bin       bin index 0 .. ARREST_SWEEP_BINS-1 (set to 0 on error)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_NONFINITE, ARREST_ERR_RANGE (angle outside [-180, 180))
 */
arrest_err_t arrest_sweep_bin_of(arrest_real_t angle_deg, uint16_t *bin);

/** @brief Orientation of bin i, degrees: -180 + i * step. i is taken modulo ARREST_SWEEP_BINS. */
arrest_real_t arrest_sweep_bin_angle(uint32_t bin);

/**
 * @brief Add one received beacon's RSSI at an antenna orientation.
 * @param[in,out] sweep     the sweep
 * @param[in]     angle_deg antenna orientation in R_F, degrees, [-180, 180); the nearest bin gets it
 * @param[in]     rssi_dbm  RSSI as the radio reports it, dBm, within [ARREST_RSSI_MIN_DBM, ARREST_RSSI_MAX_DBM]
 * @return ARREST_OK; ARREST_ERR_NULL; ARREST_ERR_NONFINITE; ARREST_ERR_RANGE (angle or RSSI);
 *         ARREST_ERR_OVERFLOW (65535 samples in one bin). On error the sweep is unchanged.
 */
arrest_err_t arrest_sweep_add(arrest_sweep_t *sweep, arrest_real_t angle_deg, int16_t rssi_dbm);

/**
 * @brief Add one RSSI sample to bin number `bin` (a stepper's step index).
 * @return as arrest_sweep_add(); ARREST_ERR_RANGE when bin >= ARREST_SWEEP_BINS.
 */
arrest_err_t arrest_sweep_add_bin(arrest_sweep_t *sweep, uint16_t bin, int16_t rssi_dbm);

/** @brief 1 if bin holds at least one sample, 0 if missing or out of range or sweep NULL. */
int arrest_sweep_valid(const arrest_sweep_t *sweep, uint16_t bin);

/**
 * @brief Average RSSI of one bin (the mean of its repeated hits), dBm.
 * @param[out] rssi_dbm the average; 0 when the bin is missing
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_RANGE (bin), ARREST_ERR_EMPTY (bin missing)
 */
arrest_err_t arrest_sweep_value(const arrest_sweep_t *sweep, uint16_t bin, arrest_real_t *rssi_dbm);

/**
 * @brief Mean over the valid bins of each bin's average RSSI, dBm: avg{r_v[n]} of Section V-A.
 * @param[out] mean_dbm the mean; 0 on error
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_EMPTY
 */
arrest_err_t arrest_sweep_mean(const arrest_sweep_t *sweep, arrest_real_t *mean_dbm);

/**
 * @brief Largest and smallest bin average, dBm (max{r_v} of eq. (8)).
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_EMPTY (both outputs 0)
 */
arrest_err_t arrest_sweep_extrema(const arrest_sweep_t *sweep, arrest_real_t *min_dbm,
                                  arrest_real_t *max_dbm);

/**
 * @brief Clusters and gaps of the sweep, on the circle.
 * @param[in]  sweep the sweep
 * @param[out] cl    cluster sizes per bin and the summary figures; all zero for an empty sweep
 * @return ARREST_OK, ARREST_ERR_NULL
 */
arrest_err_t arrest_sweep_clusters(const arrest_sweep_t *sweep, arrest_clusters_t *cl);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_SWEEP_H */
