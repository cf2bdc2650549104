/*
 * Where the antenna points (Section VI-A): the stepper's position in sweep bins and its net
 * rotation since start-up ("twist"). Shared by the RSSI scan (arrest/scan.h) and the ranging
 * sweep (arrest/ranging.h), which turn the same platform: each revolution, of either module,
 * turns the way that unwinds the twist (arrest_antenna_next_dir), so the wires to the platform
 * never wind up.
 *
 * Needs platform callbacks stepper_dir, stepper_step. sizeof(arrest_antenna_t) = 16 bytes.
 *
 * Layer: firmware (uses core, CANE's sweep size and the platform callbacks).
 */
#ifndef ARREST_ANTENNA_H
#define ARREST_ANTENNA_H

#include <stdint.h>

#include "arrest/platform.h"
#include "arrest/sweep.h"
#include "arrest/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Where the antenna points. Caller-owned; initialise with arrest_antenna_init(). */
typedef struct {
    const arrest_platform_t *plat;
    int32_t twist;   /**< net steps since init, counter-clockwise positive */
    uint32_t steps;  /**< steps made in all */
    uint16_t bin;    /**< current orientation, sweep bin 0..ARREST_SWEEP_BINS-1 */
    int8_t dir;      /**< direction last given to the driver (0 before the first step) */
    uint8_t index_level;   /**< the index sensor's level after the last step */
    uint16_t index_bin;    /**< the bin at which the index mark lies (ARREST_ANTENNA_NO_INDEX) */
    uint8_t index_tol;     /**< sightings within this many bins of it are on position */
    uint8_t index_drift;   /**< 1 while the last sighting was off position (steps were lost) */
    int16_t index_offset;  /**< the last sighting's bin minus index_bin, -N/2 .. N/2-1 */
    uint16_t reserved;
    uint32_t index_seen;   /**< sightings (rising edges of the sensor after a step) */
    uint32_t index_drifts; /**< ... off position */
} arrest_antenna_t;

/** No index sensor (arrest_antenna_set_index()). */
#define ARREST_ANTENNA_NO_INDEX 0xFFFFu

/**
 * @brief Initialise the antenna tracker.
 * @param[out] ant      the tracker (zeroed on error)
 * @param[in]  plat     platform with stepper_dir and stepper_step; must outlive ant
 * @param[in]  home_bin the bin the antenna points at now (ARREST_SWEEP_BINS / 2: 0 degrees,
 *                      straight ahead in R_F)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_RANGE (home_bin)
 */
arrest_err_t arrest_antenna_init(arrest_antenna_t *ant, const arrest_platform_t *plat,
                                 uint16_t home_bin);

/**
 * @brief Turn the antenna by n steps in one direction (sets DIR only when it changes).
 * @param[in] dir ARREST_DIR_CCW (bin up) or ARREST_DIR_CW (bin down)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_PARAM (dir)
 */
arrest_err_t arrest_antenna_step(arrest_antenna_t *ant, int dir, uint32_t n);

/**
 * @brief Use the platform's index (home) sensor: after every step its level is read; on a rising
 *        edge the antenna's bin is compared with the mark's bin, and a sighting more than tol bins
 *        off sets index_drift (the stepper lost or gained steps; the angle reference has
 *        drifted) until a sighting on position clears it. The bins are not corrected.
 * @param[in] bin  the mark's bin, 0..ARREST_SWEEP_BINS-1, or ARREST_ANTENNA_NO_INDEX (off)
 * @return ARREST_OK, ARREST_ERR_NULL (no index_read callback for a bin), ARREST_ERR_RANGE (bin)
 */
arrest_err_t arrest_antenna_set_index(arrest_antenna_t *ant, uint16_t bin, uint8_t tol);

/**
 * @brief The direction the next revolution should turn: the one that unwinds the twist;
 *        `preferred` when there is none.
 * @return ARREST_DIR_CW or ARREST_DIR_CCW
 */
int arrest_antenna_next_dir(const arrest_antenna_t *ant, int preferred);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_ANTENNA_H */
