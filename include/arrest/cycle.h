/*
 * PRICE on the prototype: the decision cycle of Section VIII-A, which scans, decides and drives
 * the movement translator (arrest/move.h) every period.
 *
 * Decision cycle: every period (6 s on the prototype) the TrackBot
 *   1. scans: one antenna revolution collecting RSSI (scan_ms, 2 s), the chassis standing still;
 *   2. decides: arrest_tracker_step() on the closed sweep;
 *   3. rotates the chassis by the commanded turn (a window of rotate_ms, 2 s);
 *   4. translates forward (a window of translate_ms, 2 s), stopping at once when the front
 *      ultrasonic range drops below obstacle_mm (10 cm).
 * The state update uses delta t = dt_s = 4 s, the time the chassis moves (rotation + translation);
 * the tracker's configured dt_s must equal it. The phases are anchored to the period's start, so a
 * late poll shortens a motor pulse rather than shifting later periods.
 *
 * Options (override with -D):
 *   ARREST_CYCLE_SCAN_MS     default scan window, ms (2000)
 *   ARREST_CYCLE_ROTATE_MS   default rotation window, ms (2000)
 *   ARREST_CYCLE_TRANSLATE_MS default translation window, ms (2000)
 *   ARREST_CYCLE_HEARTBEAT_MS default TIME_REQ probe period, ms (100)
 *
 * Record times and link supervision (beyond the paper, docs/firmware.md): every heartbeat_ms the
 * cycle sends a TIME_REQ probe through `send`; the radio MCU answers with TIME_RESP, which
 * arrest_cycle_message() feeds to the clock estimator (arrest/clock.h). RSSI records are then
 * binned at the antenna's angle when the radio heard them (arrest_scan_record_at()), not when
 * they arrive; without a clock estimate, at the current angle as before. Once the radio has
 * answered a probe, link_timeout_ms without any message from it stops the motors (duty 0) for
 * the rest of the period, and no motor pulse starts until it is heard again (link_stops counts
 * it).
 * Fail-safe (beyond the paper): a poll more than overrun_ms after the previous one stops a running
 * pulse (overruns counts it); with ramp_permille_per_ms a pulse ramps its duty up, while a stop or
 * a change of direction goes through duty 0 at once. The pulse's on-time is booked as driven
 * (the ramp costs ~ duty / (2 ramp) ms of full-duty motion per pulse).
 *
 * Needs platform callbacks clock_ms, motors_pwm (ultrasonic_mm optional: without it there is no
 * obstacle stop) and the scan's stepper callbacks.
 * sizeof(arrest_cycle_t): docs/firmware.md (it holds the sweep, 1208 bytes, the scan with its
 * angle history, 488 bytes, and the last tracker result). Stack (Cortex-M3, -Os):
 * arrest_cycle_poll() needs 64 bytes more than arrest_tracker_step(), plus the callbacks.
 *
 * Layer: firmware (uses core, CANE, CAST, the other firmware modules and the platform callbacks).
 */
#ifndef ARREST_CYCLE_H
#define ARREST_CYCLE_H

#include <stdint.h>

#include "arrest/clock.h"
#include "arrest/move.h"
#include "arrest/platform.h"
#include "arrest/proto.h"
#include "arrest/scan.h"
#include "arrest/sweep.h"
#include "arrest/tracker.h"
#include "arrest/types.h"

#ifndef ARREST_CYCLE_SCAN_MS
#define ARREST_CYCLE_SCAN_MS 2000
#endif
#ifndef ARREST_CYCLE_ROTATE_MS
#define ARREST_CYCLE_ROTATE_MS 2000
#endif
#ifndef ARREST_CYCLE_TRANSLATE_MS
#define ARREST_CYCLE_TRANSLATE_MS 2000
#endif
#ifndef ARREST_CYCLE_HEARTBEAT_MS
#define ARREST_CYCLE_HEARTBEAT_MS 100
#endif

#ifdef __cplusplus
extern "C" {
#endif

/** Decision cycle timing. */
typedef struct arrest_cycle_config {
    uint32_t scan_ms;      /**< RSSI scan (one antenna revolution), 1..600000 */
    uint32_t rotate_ms;    /**< chassis rotation window */
    uint32_t translate_ms; /**< chassis translation window, >= 1 */
    arrest_real_t dt_s;    /**< delta t of the state update, s, > 0 (4 on the prototype) */
    uint32_t heartbeat_ms; /**< TIME_REQ probe period, ms, 0..1000 (0: no probes, no link
                                supervision; default ARREST_CYCLE_HEARTBEAT_MS) */
    uint32_t link_timeout_ms; /**< motors stop once this long passed without a message from the
                                   radio MCU, ms (0: never; default 3 heartbeats, 300 ms: the
                                   stop comes at most 300 ms after the last message); armed by
                                   the first TIME_RESP */
    uint32_t grace_ms;     /**< wait after the revolution's last step for records still queued
                                on the link before deciding, ms, < rotate_ms (default 0) */
    uint32_t overrun_ms;   /**< a poll later than this after the previous one stops a running
                                motor pulse (the loop overran), ms (0: never; default 50) */
    uint32_t ramp_permille_per_ms; /**< motor duty slew: a pulse ramps up at this rate; stops and
                                        reversals go to 0 at once (0: no ramp; default 0) */
    uint32_t max_step_hz;  /**< the scan's step-rate limit (arrest_scan_config_t; default 0) */
    uint16_t ramp_start_hz; /**< the scan's acceleration ramp: start-stop rate, steps/s (0: none;
                                 arrest_scan_config_t) */
    uint16_t ramp_accel;    /**< ... its acceleration, steps/s^2 (0: none) */
} arrest_cycle_config_t;

#define ARREST_CYCLE_CONFIG_INIT                                                                  \
    { ARREST_CYCLE_SCAN_MS, ARREST_CYCLE_ROTATE_MS, ARREST_CYCLE_TRANSLATE_MS, ARREST_R(4.0),      \
      ARREST_CYCLE_HEARTBEAT_MS, 3u * ARREST_CYCLE_HEARTBEAT_MS, 0u, 50u, 0u, 0u, 0u, 0u }

/** Decision cycle phases. */
typedef enum {
    ARREST_CYCLE_IDLE = 0,
    ARREST_CYCLE_SCAN = 1,
    ARREST_CYCLE_ROTATE = 2,
    ARREST_CYCLE_TRANSLATE = 3
} arrest_cycle_phase_t;

/** The decision cycle. Caller-owned; initialise with arrest_cycle_init(). */
typedef struct {
    arrest_cycle_config_t cfg;
    arrest_move_calib_t cal;
    const arrest_platform_t *plat;
    arrest_tracker_t *trk;
    arrest_proto_send_t send;      /**< optional: SWEEP_START / SWEEP_STOP to the radio MCU */
    void *send_user;
    arrest_scan_t scan;
    arrest_sweep_t sweep;          /**< the sweep of the current / last scan */
    arrest_tracker_result_t res;   /**< the last decision */
    arrest_move_plan_t plan;       /**< its motor plan */
    uint32_t t_period_ms;          /**< start of the current period */
    uint32_t t_motor_ms;           /**< when the motors were switched on */
    uint32_t rot_driven_ms;        /**< rotation actually driven in this period */
    uint32_t fwd_driven_ms;        /**< translation actually driven in this period */
    uint32_t periods;              /**< decisions made */
    uint32_t obstacle_stops;       /**< translations stopped by the ultrasonic sensor */
    arrest_real_t v_f_mps;         /**< speed over the last period: the next step's v_F[n] */
    uint8_t phase;                 /**< arrest_cycle_phase_t */
    uint8_t motors_on;
    uint8_t obstacle;              /**< the last translation met an obstacle */
    uint8_t link_lost;             /**< 1 while the radio MCU is silent beyond link_timeout_ms */
    arrest_clock_t clock;          /**< the radio MCU's clock */
    arrest_msg_t pending;          /**< a SWEEP_START/STOP the link refused: sent again */
    uint32_t t_heard_ms;           /**< last message from the radio MCU */
    uint32_t t_probe_ms;           /**< last probe handed to the link */
    uint32_t t_close_ms;           /**< the scan's last step */
    uint32_t link_stops;           /**< motor stops for link silence */
    uint32_t untimed;              /**< records binned by arrival (no clock estimate) */
    uint32_t overruns;             /**< motor pulses stopped by a late poll */
    uint32_t t_poll_ms;            /**< the previous poll */
    uint32_t t_ramp_ms;            /**< the previous duty update of a ramp */
    int16_t target[2];             /**< commanded duties, left and right, permille */
    int16_t applied[2];            /**< duties given to the driver (ramped towards target) */
    uint8_t have_pending;
    uint8_t probed;                /**< a probe was sent */
    uint8_t polled;                /**< t_poll_ms is set */
    uint8_t reserved2;
} arrest_cycle_t;

/**
 * @brief Initialise the decision cycle.
 * @param[out] c    the cycle (zeroed on error)
 * @param[in]  cfg  timing (NULL: ARREST_CYCLE_CONFIG_INIT), copied
 * @param[in]  cal  motor calibration (NULL: arrest_move_calib_default()), copied
 * @param[in]  ant  the antenna (its platform is the cycle's: clock_ms, motors_pwm, stepper)
 * @param[in]  trk  an initialised tracker whose dt_s equals cfg->dt_s; must outlive the cycle
 * @param[in]  send optional sender of SWEEP_START / SWEEP_STOP (NULL: none)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_NONFINITE, ARREST_ERR_PARAM (timing, calibration,
 *         dt_s differs from the tracker's)
 */
arrest_err_t arrest_cycle_init(arrest_cycle_t *c, const arrest_cycle_config_t *cfg,
                               const arrest_move_calib_t *cal, arrest_antenna_t *ant,
                               arrest_tracker_t *trk, arrest_proto_send_t send, void *send_user);

/**
 * @brief Begin the first period now (scan).
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_STATE (running)
 */
arrest_err_t arrest_cycle_start(arrest_cycle_t *c);

/**
 * @brief Run the cycle: steps, phase changes, motor pulses, obstacle checks. Call it at least
 *        once per antenna step slot (scan_ms / ARREST_SWEEP_BINS).
 * @return 1 when a decision was made during this call (c->res and c->plan are new); ARREST_OK;
 *         ARREST_ERR_NULL
 */
arrest_err_t arrest_cycle_poll(arrest_cycle_t *c);

/**
 * @brief An RSSI record from the radio MCU, binned during the scan phase only (the revolution and
 *        its grace_ms): at the angle of its reception time when the clock estimate is valid
 *        (arrest_scan_record_at()), else at the current angle (arrest_scan_record(), counted in
 *        untimed). Counts as hearing the radio.
 * @return as arrest_scan_record_at() / arrest_scan_record(); ARREST_ERR_STATE outside the scan
 */
arrest_err_t arrest_cycle_rssi(arrest_cycle_t *c, const arrest_msg_rssi_t *rec);

/**
 * @brief Any message from the radio MCU: RSSI to arrest_cycle_rssi(), TIME_RESP to the clock
 *        estimator; the others are only heard (the caller handles them).
 * @return as arrest_cycle_rssi() for RSSI, as arrest_clock_answer() for TIME_RESP, else ARREST_OK;
 *         ARREST_ERR_NULL
 */
arrest_err_t arrest_cycle_message(arrest_cycle_t *c, const arrest_msg_t *msg);

/** @brief Stop: motors off, scan aborted, phase idle. @return ARREST_OK, ARREST_ERR_NULL */
arrest_err_t arrest_cycle_stop(arrest_cycle_t *c);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_CYCLE_H */
