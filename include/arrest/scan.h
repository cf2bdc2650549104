/*
 * RSSI scan sequencing (Section VI-A): the antenna platform turns once through the
 * ARREST_SWEEP_BINS stepper steps (360 / ARREST_SWEEP_BINS degrees each; 1.8 degrees on the
 * prototype's Nema 17) while the radio MCU reports the RSSI of each beacon it receives; each
 * record is binned by the step the antenna is at into an arrest_sweep_t for the tracker.
 * Consecutive revolutions alternate between counter-clockwise and clockwise, which keeps the
 * wires to the platform from twisting and cancels the stepper's drift.
 *
 * The antenna's position is an arrest_antenna_t (arrest/antenna.h), shared with the ranging
 * sweep (arrest/ranging.h), which turns the same platform: each revolution, of either module,
 * turns the way that unwinds the twist.
 *
 * A revolution of duration T (2 s on the prototype) has ARREST_SWEEP_BINS dwell slots of
 * T / ARREST_SWEEP_BINS: slot k lasts from t0 + k T / N to t0 + (k + 1) T / N with the antenna at
 * start + dir * k; one step ends each slot, the N-th brings the antenna back to where it started
 * and closes the sweep. Every bin is visited once. arrest_scan_poll() must be called at least once
 * per slot (every 10 ms on the prototype) for records to land in the right bin; a late call
 * makes all the steps that are due at once.
 *
 * Options (override with -D):
 *   ARREST_SCAN_DURATION_MS  default duration of one revolution, ms (default 2000, Section VI-A)
 *
 * Needs platform callbacks clock_ms, stepper_dir, stepper_step.
 * Binning by reception time (arrest_scan_bin_at(), arrest_scan_record_at()): the scan keeps the
 * time of every step of the revolution (the angle history), so a record heard at controller time
 * t lands in the bin the antenna pointed at, at t, however late the record arrives over the link.
 * Records carry the radio MCU's clock; arrest/clock.h converts it to controller time.
 *
 * sizeof(arrest_scan_t) = 2 * ARREST_SWEEP_BINS + ARREST_SWEEP_BINS / 8 +
 * 60 bytes, rounded up to 4 (488 at 200 bins, 32-bit MCU).
 * Stack (Cortex-M3, -Os): at most 40 bytes (arrest_scan_poll), plus the stepper callbacks.
 *
 * Layer: firmware (uses core, CANE, CAST and the platform callbacks).
 */
#ifndef ARREST_SCAN_H
#define ARREST_SCAN_H

#include <stdint.h>

#include "arrest/antenna.h"
#include "arrest/platform.h"
#include "arrest/proto.h"
#include "arrest/sweep.h"
#include "arrest/types.h"

#ifndef ARREST_SCAN_DURATION_MS
#define ARREST_SCAN_DURATION_MS 2000
#endif

#ifdef __cplusplus
extern "C" {
#endif

/** Scan configuration. */
typedef struct {
    uint32_t duration_ms; /**< one revolution, ms, 1..600000 (default ARREST_SCAN_DURATION_MS) */
    int8_t first_dir;     /**< direction of the first revolution (default ARREST_DIR_CCW) */
    uint8_t reserved[3];
    uint32_t max_step_hz; /**< step-rate limit, steps/s, 0..10000 (0: none, the steps due are made
                               at once): at most one step per poll, 1 / max_step_hz after the
                               last (so no faster than the poll rate). Above the motor's
                               start-stop (pull-in) rate steps need the ramp below */
    uint16_t ramp_start_hz; /**< acceleration ramp (with max_step_hz): the motor's start-stop
                                 rate, steps/s, 1..10000 (0: no ramp). A step more than
                                 1 / ramp_start_hz after the previous one starts from rest */
    uint16_t ramp_accel;    /**< the ramp's acceleration, steps/s^2 (0: no ramp): step j of a
                                 run from rest, with d steps after it before the motor may stop,
                                 comes no sooner than 1 / min(max_step_hz, sqrt(v0^2 + 2 a j),
                                 sqrt(v0^2 + 2 a d)) after the previous one (docs/firmware.md) */
} arrest_scan_config_t;

#define ARREST_SCAN_CONFIG_INIT { ARREST_SCAN_DURATION_MS, ARREST_DIR_CCW, { 0, 0, 0 }, 0u, 0u, 0u }

/** Scan states. */
typedef enum {
    ARREST_SCAN_IDLE = 0,    /**< never started, or aborted */
    ARREST_SCAN_RUNNING = 1, /**< turning; records are binned */
    ARREST_SCAN_DONE = 2     /**< the sweep is closed and ready for arrest_tracker_step() */
} arrest_scan_state_t;

/** A scan. Caller-owned; initialise with arrest_scan_init(). */
typedef struct {
    arrest_scan_config_t cfg;
    arrest_antenna_t *ant;
    arrest_sweep_t *sweep;   /**< the sweep being filled (caller-owned) */
    uint32_t t0_ms;          /**< start of the revolution */
    uint32_t revolutions;    /**< revolutions completed */
    uint32_t records;        /**< records binned in this sweep */
    uint32_t rejected;       /**< records refused in this sweep (wrong state, id, range) */
    uint16_t slot;           /**< current dwell slot, 0..ARREST_SWEEP_BINS (N = closed) */
    uint16_t sweep_id;       /**< id of the current / last sweep, 1..65535 (SWEEP_START, RSSI) */
    int8_t dir;              /**< direction of the current revolution */
    uint8_t state;           /**< arrest_scan_state_t */
    uint16_t start_bin;      /**< the antenna's bin when the revolution began */
    uint32_t timed;          /**< records of this sweep binned by their reception time */
    uint32_t outside;        /**< ... refused: heard before the revolution or after its end */
    uint32_t t_step_ms;      /**< when the last step was made */
    uint32_t skipped;        /**< bins of this sweep the antenna passed late, without their dwell
                                  (max_step_hz set): marked missing, their records refused */
    uint32_t skipped_total;  /**< bins marked missing since arrest_scan_init() */
    uint16_t run;            /**< steps made since the motor last started from rest (ramp) */
    /** 1 bit per bin: skipped in this revolution */
    uint8_t skip[(ARREST_SWEEP_BINS + 7) / 8];
    /** angle history: when each step of this revolution was made, ms after t0_ms (saturates at
     *  65535: revolutions longer than 65.5 s cannot bin by time) */
    uint16_t step_ms[ARREST_SWEEP_BINS];
} arrest_scan_t;

/**
 * @brief Initialise a scan.
 * @param[out] scan the scan (zeroed on error)
 * @param[in]  cfg  configuration (NULL: ARREST_SCAN_CONFIG_INIT), copied
 * @param[in]  ant  the antenna (its platform needs clock_ms too); must outlive the scan
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_PARAM (duration, first_dir)
 */
arrest_err_t arrest_scan_init(arrest_scan_t *scan, const arrest_scan_config_t *cfg,
                              arrest_antenna_t *ant);

/**
 * @brief Start a revolution now: empty the sweep, choose the direction (arrest_antenna_next_dir),
 *        take a new sweep id.
 * @param[in,out] sweep the sweep to fill; must stay valid until the scan is done or aborted
 * @param[out]    start the SWEEP_START message for the radio MCU (may be NULL)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_STATE (a revolution is running)
 */
arrest_err_t arrest_scan_start(arrest_scan_t *scan, arrest_sweep_t *sweep, arrest_msg_t *start);

/**
 * @brief Make the steps that are due.
 * @return 1 when this call closed the sweep (state becomes ARREST_SCAN_DONE); ARREST_OK (0)
 *         otherwise; ARREST_ERR_NULL
 */
arrest_err_t arrest_scan_poll(arrest_scan_t *scan);

/**
 * @brief Bin one RSSI sample at the antenna's current orientation.
 * @return as arrest_sweep_add_bin(); ARREST_ERR_STATE when no revolution is running.
 *         Refused samples are counted in scan->rejected.
 */
arrest_err_t arrest_scan_rssi(arrest_scan_t *scan, int16_t rssi_dbm);

/**
 * @brief Bin one RSSI record: at rec->index when it carries ARREST_RSSI_INDEX_IS_STEP, else at the
 *        antenna's current orientation.
 *        A record tagged with another sweep's id (a late one) is refused; id 0 means untagged.
 * @return as arrest_scan_rssi(); ARREST_ERR_STATE also for a record of another sweep id;
 *         ARREST_ERR_RANGE for a step index >= ARREST_SWEEP_BINS
 */
arrest_err_t arrest_scan_record(arrest_scan_t *scan, const arrest_msg_rssi_t *rec);

/**
 * @brief The bin the antenna pointed at, at controller time t_ms, from the angle history of the
 *        current (running) or last (done) revolution: the start bin moved by the steps made at or
 *        before t_ms. (record time) -> bin.
 * @param[out] bin the bin (0 on error)
 *        While the revolution runs, a time after now (a clock estimate's error) gives the
 *        current bin.
 * @return ARREST_OK; ARREST_ERR_NULL; ARREST_ERR_STATE (no revolution, or aborted; or longer than
 *         65.5 s); ARREST_ERR_RANGE (t_ms before the revolution began, or after its last step
 *         when done)
 */
arrest_err_t arrest_scan_bin_at(const arrest_scan_t *scan, uint32_t t_ms, uint16_t *bin);

/**
 * @brief Bin one RSSI record at the bin of its reception time t_ms (controller clock, e.g. from
 *        arrest_clock_to_local()): arrest_scan_bin_at(). Accepted while the revolution runs and
 *        after it closed (until the next arrest_scan_start()), so that records still in the
 *        link's queue at the close land in the sweep they belong to; the caller decides how long
 *        it waits before using the sweep. Records tagged with a sweep id other than this sweep's
 *        or the one before (the radio had not yet seen SWEEP_START) are refused; id 0 is
 *        untagged. A record with ARREST_RSSI_INDEX_IS_STEP goes by its index as in
 *        arrest_scan_record().
 * @return as arrest_sweep_add_bin(); ARREST_ERR_STATE (idle, or another sweep's id);
 *         ARREST_ERR_RANGE (heard outside the revolution: counted in scan->outside). Refused
 *         records are counted in scan->rejected.
 */
arrest_err_t arrest_scan_record_at(arrest_scan_t *scan, const arrest_msg_rssi_t *rec,
                                   uint32_t t_ms);

/**
 * @brief Stop a running revolution where it is (the antenna stays; the next revolution starts
 *        from there and unwinds). The partial sweep is left as it is.
 * @param[out] stop the SWEEP_STOP message (reason abort) for the radio MCU (may be NULL)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_STATE (not running)
 */
arrest_err_t arrest_scan_abort(arrest_scan_t *scan, arrest_msg_t *stop);

/**
 * @brief The SWEEP_STOP message (reason done) of the last closed sweep.
 * @return ARREST_OK, ARREST_ERR_NULL
 */
arrest_err_t arrest_scan_stop_msg(const arrest_scan_t *scan, arrest_msg_t *stop);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_SCAN_H */
