/*
 * TDoA ranging with the LeaderBot (Section IX-B): distance and angle from the time difference of
 * arrival of an RF packet and an ultrasound ping, over a sweep of the antenna platform in 18
 * degree steps.
 *
 * Two state machines, one on each MCU of the TrackBot:
 *
 * - The exchange (radio MCU, the TrackBot's OpenMote; steps 3-7 of Section IX-B): on a RANGE_REQ
 *   message it sends a REQ packet to the Leader's RangeMote; on the RDY answer it arms the
 *   capture of the RF packet and the ultrasound ping and sends GO; the RangeMote then sends
 *   exactly one RF packet and one 42 kHz ping. TDoA = t(ultrasound) - t(RF), both captured by the
 *   port in microseconds. No RDY within rdy_timeout_ms: REQ again, up to max_retries times. No
 *   ping within ping_timeout_ms of GO: the exchange fails with TDoA 0 (the prototype's "returns
 *   0 to the mbed"). The outcome goes back as a RANGE_RESULT message. The radio MCU also applies
 *   the RADIO_CFG messages (channel 25 for ranging, 26 for tracking) through the platform.
 *
 * - The sweep (controller MCU, steps 1-2 and 8-9): switch the radio to the ranging channel, then
 *   for each of `orientations` antenna orientations (20: 18 degrees apart) send RANGE_REQ, wait
 *   for the RANGE_RESULT, turn to the next orientation; at the end turn back to the start and
 *   switch the radio back to the tracking channel. NO_PING is an answer (no path at this
 *   orientation: the TDoA exists only towards the line of sight or a reflection). A momentary
 *   failure (no RDY, busy, ultrasound before RF, a lost result: timeout) or an outlier (a distance
 *   outside [d_min_m, d_max_m]) makes it ask again at the same orientation, up to max_retries
 *   times; then that orientation has no valid measurement.
 *   The result: the orientation with the smallest valid TDoA is the Leader's bearing (the direct
 *   path is the shortest; reflections only come later), and its distance
 *       d = c_sound * (TDoA - latency),
 *   with `latency` the calibrated delay between the RangeMote's RF packet and its ping plus the
 *   detection delays (arrest_ranging_calibrate()). RF travel time is neglected (3 ns per metre).
 *
 * Options (override with -D):
 *   ARREST_RANGING_MAX_ORIENT  most orientations a sweep may have (default 20, the prototype's 18
 *                              degree steps); also the default number
 *
 * Needs platform callbacks: exchange clock_ms, radio_send, radio_channel, radio_power;
 * sweep clock_ms and the antenna's stepper_dir, stepper_step.
 * sizeof(arrest_ranging_exchange_t) = 56 bytes; sizeof(arrest_ranging_sweep_t) =
 * 7 * ARREST_RANGING_MAX_ORIENT + 76 bytes (216 for float, 256 for double, 32-bit MCU).
 * Stack (Cortex-M3, -Os): at most 80 bytes (arrest_ranging_sweep_poll), plus the callbacks.
 *
 * Layer: firmware (uses core, CANE, CAST and the platform callbacks).
 */
#ifndef ARREST_RANGING_H
#define ARREST_RANGING_H

#include <stddef.h>
#include <stdint.h>

#include "arrest/platform.h"
#include "arrest/proto.h"
#include "arrest/scan.h"
#include "arrest/types.h"

#ifndef ARREST_RANGING_MAX_ORIENT
#define ARREST_RANGING_MAX_ORIENT 20
#endif

#if ARREST_RANGING_MAX_ORIENT < 1 || ARREST_RANGING_MAX_ORIENT > ARREST_SWEEP_BINS
#error "ARREST_RANGING_MAX_ORIENT must be within 1..ARREST_SWEEP_BINS"
#endif

#ifdef __cplusplus
extern "C" {
#endif

/** 802.15.4 channel of the beacons (tracking mode). */
#define ARREST_CHANNEL_TRACKING 26u
/** 802.15.4 channel of ranging and remote control. */
#define ARREST_CHANNEL_RANGING 25u
/** Transmit power of the prototype's motes, dBm. */
#define ARREST_RADIO_POWER_DBM 7
/** Speed of sound in air at 20 degrees C, m/s. */
#define ARREST_SPEED_OF_SOUND_MPS 343.2

/** Over-the-air packet types of the exchange: [type, session] (2 bytes). */
#define ARREST_RANGE_PKT_REQ 0x51u /**< TrackBot -> RangeMote: prepare for ranging */
#define ARREST_RANGE_PKT_RDY 0x52u /**< RangeMote -> TrackBot: ready */
#define ARREST_RANGE_PKT_GO 0x53u  /**< TrackBot -> RangeMote: send the RF packet and the ping */
#define ARREST_RANGE_PKT_LEN 2u

/* ---------------------------------------------------------------- exchange (radio MCU) */

/** Exchange configuration. */
typedef struct {
    uint16_t rdy_timeout_ms;  /**< wait for RDY after each REQ (default 20) */
    uint16_t ping_timeout_ms; /**< wait for RF and ultrasound after GO (default 60: 20 m of
                                   sound) */
    uint8_t max_retries;      /**< REQ retransmissions (default 3) */
} arrest_ranging_exchange_config_t;

#define ARREST_RANGING_EXCHANGE_CONFIG_INIT { 20, 60, 3 }

/** Exchange states. */
typedef enum {
    ARREST_XCHG_IDLE = 0,
    ARREST_XCHG_WAIT_RDY = 1,  /**< REQ sent */
    ARREST_XCHG_WAIT_PING = 2, /**< GO sent, capture armed */
    ARREST_XCHG_REPORT = 3     /**< finished; the RANGE_RESULT is waiting to be sent */
} arrest_ranging_exchange_state_t;

/** The radio MCU's exchange. Caller-owned; initialise with arrest_ranging_exchange_init(). */
typedef struct {
    arrest_ranging_exchange_config_t cfg;
    const arrest_platform_t *plat;
    arrest_proto_send_t send; /**< RANGE_RESULT to the controller */
    void *send_user;
    arrest_msg_range_result_t result; /**< the outcome of the last exchange */
    uint32_t t_ms;            /**< when the current wait began */
    uint32_t t_rf_us;         /**< RF capture */
    uint32_t t_us_us;         /**< ultrasound capture */
    uint32_t exchanges;       /**< exchanges finished */
    uint32_t req_retries;     /**< REQs sent again */
    uint8_t state;            /**< arrest_ranging_exchange_state_t */
    uint8_t session;          /**< session number of the packets (increments per exchange) */
    uint8_t tries;            /**< REQ retransmissions in this exchange */
    uint8_t have;             /**< bit 0: RF captured, bit 1: ultrasound captured */
    uint16_t budget_ms;       /**< ping timeout of this exchange */
    uint16_t reserved;
} arrest_ranging_exchange_t;

/**
 * @brief Initialise the radio MCU's exchange.
 * @param[in] cfg  NULL: ARREST_RANGING_EXCHANGE_CONFIG_INIT
 * @param[in] plat clock_ms, radio_send, radio_channel, radio_power
 * @param[in] send sends the RANGE_RESULT to the controller
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_PARAM (a zero timeout)
 */
arrest_err_t arrest_ranging_exchange_init(arrest_ranging_exchange_t *x,
                                          const arrest_ranging_exchange_config_t *cfg,
                                          const arrest_platform_t *plat, arrest_proto_send_t send,
                                          void *send_user);

/**
 * @brief Handle a message from the controller: RADIO_CFG (applied through the platform) or
 *        RANGE_REQ (starts an exchange; answered RANGE_BUSY while one runs). Other ids are
 *        ignored.
 * @return ARREST_OK; ARREST_ERR_NULL; ARREST_ERR_RANGE (channel); the platform's error
 */
arrest_err_t arrest_ranging_exchange_handle(arrest_ranging_exchange_t *x, const arrest_msg_t *msg);

/**
 * @brief A radio packet arrived on the ranging channel (an RDY is acted upon, anything else
 *        ignored).
 * @return ARREST_OK, ARREST_ERR_NULL
 */
arrest_err_t arrest_ranging_exchange_radio(arrest_ranging_exchange_t *x, const uint8_t *pkt,
                                           size_t len);

/** @brief The RangeMote's RF packet was captured at t_us (port's microsecond timer). */
arrest_err_t arrest_ranging_exchange_rf(arrest_ranging_exchange_t *x, uint32_t t_us);

/** @brief The ultrasound ping was detected at t_us (same timer). */
arrest_err_t arrest_ranging_exchange_ultrasound(arrest_ranging_exchange_t *x, uint32_t t_us);

/**
 * @brief Run timeouts and retries; send the RANGE_RESULT when finished (again on the next poll
 *        while the send callback fails).
 * @return 1 when a RANGE_RESULT was sent during this call; ARREST_OK; ARREST_ERR_NULL
 */
arrest_err_t arrest_ranging_exchange_poll(arrest_ranging_exchange_t *x);

/* ---------------------------------------------------------------- sweep (controller MCU) */

/** Ranging sweep configuration. */
typedef struct {
    uint8_t orientations;        /**< 1..ARREST_RANGING_MAX_ORIENT (default 20: 18 degrees) */
    uint8_t max_retries;         /**< requests again per orientation (default 2) */
    uint16_t result_timeout_ms;  /**< wait for a RANGE_RESULT (default 400: more than the
                                      exchange's worst case, 4 x 20 + 100 ms) */
    uint16_t settle_ms;          /**< after turning, before the request (default 50) */
    uint16_t xchg_timeout_ms;    /**< timeout_ms put in RANGE_REQ: ping wait after GO (default
                                      100; 10 m of sound take 29 ms) */
    int8_t first_dir;            /**< direction when there is no twist (default ARREST_DIR_CCW) */
    int8_t power_dbm;            /**< radio power in the RADIO_CFG messages (default 7) */
    uint8_t channel_ranging;     /**< default ARREST_CHANNEL_RANGING */
    uint8_t channel_tracking;    /**< default ARREST_CHANNEL_TRACKING */
    arrest_real_t c_sound_mps;   /**< speed of sound, > 0 (default ARREST_SPEED_OF_SOUND_MPS) */
    arrest_real_t latency_us;    /**< calibrated latency subtracted from the TDoA (default 0) */
    arrest_real_t d_min_m;       /**< smallest plausible distance (default 0.05) */
    arrest_real_t d_max_m;       /**< largest plausible distance (default 10: the sonar's reach) */
    /** the antenna's moves between orientations: a trapezoidal step profile, one step per poll
     *  at most, from move_start_hz (the motor's start-stop rate) up to move_max_hz at
     *  move_accel steps/s^2 and down again (defaults 200, 400, 2000: a Nema 17 at the antenna
     *  platform's light load; set them from the motor's pull-in curve). move_max_hz 0: each
     *  move in one burst (the earlier behaviour) */
    uint16_t move_start_hz;
    uint16_t move_max_hz;
    uint16_t move_accel;
    uint16_t reserved;
} arrest_ranging_config_t;

/** Ranging sweep states. */
typedef enum {
    ARREST_RSWEEP_IDLE = 0,
    ARREST_RSWEEP_CFG = 1,      /**< sending RADIO_CFG (ranging channel) */
    ARREST_RSWEEP_REQUEST = 2,  /**< sending RANGE_REQ */
    ARREST_RSWEEP_WAIT = 3,     /**< waiting for RANGE_RESULT */
    ARREST_RSWEEP_SETTLE = 4,   /**< turned, settling */
    ARREST_RSWEEP_RESTORE = 5,  /**< sending RADIO_CFG (tracking channel) */
    ARREST_RSWEEP_DONE = 6,     /**< result ready */
    ARREST_RSWEEP_MOVE = 7      /**< turning to the next orientation, step by step */
} arrest_ranging_sweep_state_t;

/** Outcome of a ranging sweep. */
typedef struct {
    arrest_err_t err;          /**< ARREST_OK, or ARREST_ERR_EMPTY when no orientation was valid */
    arrest_real_t distance_m;  /**< c * (TDoA_min - latency) */
    arrest_real_t angle_deg;   /**< orientation of the smallest valid TDoA in R_F, [-180, 180) */
    uint32_t tdoa_min_us;      /**< the smallest valid TDoA */
    uint8_t best;              /**< its orientation index */
    uint8_t n_valid;           /**< orientations with a valid measurement */
    uint16_t retries;          /**< requests made again (failures, lost results, outliers) */
    uint16_t outliers;         /**< results refused as implausible */
    uint16_t reserved;
} arrest_ranging_result_t;

/** The controller's ranging sweep. Caller-owned; initialise with arrest_ranging_sweep_init(). */
typedef struct {
    arrest_ranging_config_t cfg;
    arrest_antenna_t *ant;
    arrest_proto_send_t send; /**< RADIO_CFG and RANGE_REQ to the radio MCU */
    void *send_user;
    uint32_t t_ms;            /**< when the current wait began */
    uint32_t tdoa_us[ARREST_RANGING_MAX_ORIENT]; /**< per orientation (0: no valid measurement) */
    uint16_t bin[ARREST_RANGING_MAX_ORIENT];     /**< antenna bin of each orientation */
    uint8_t valid[ARREST_RANGING_MAX_ORIENT];    /**< 1: tdoa_us[k] is a valid measurement */
    arrest_ranging_result_t result;
    uint16_t req_id;          /**< id of the outstanding request */
    uint16_t start_bin;       /**< antenna bin at the start */
    uint8_t k;                /**< current orientation */
    uint8_t tries;            /**< requests made again at it */
    uint8_t state;            /**< arrest_ranging_sweep_state_t */
    int8_t dir;               /**< direction of this sweep */
    uint16_t move_n;          /**< steps of the current move */
    uint16_t move_i;          /**< ... made */
    uint32_t t_step_ms;       /**< when its last step was made */
} arrest_ranging_sweep_t;

/** @brief The defaults listed in arrest_ranging_config_t. @return ARREST_OK, ARREST_ERR_NULL */
arrest_err_t arrest_ranging_config_default(arrest_ranging_config_t *cfg);

/**
 * @brief Distance of a TDoA: d = c_sound * (tdoa_us - latency_us) * 1e-6.
 * @param[out] d_m the distance (computed even when implausible; 0 on other errors)
 * @return ARREST_OK; ARREST_ERR_NULL; ARREST_ERR_PARAM (c_sound <= 0 or non-finite);
 *         ARREST_ERR_RANGE (outside [d_min_m, d_max_m]: an outlier)
 */
arrest_err_t arrest_ranging_distance(const arrest_ranging_config_t *cfg, uint32_t tdoa_us,
                                     arrest_real_t *d_m);

/**
 * @brief Calibrate the latency from n measurements at known distances:
 *        latency = mean(tdoa_i - d_i / c_sound * 1e6), us.
 * @return n (> 0) on success; ARREST_ERR_NULL; ARREST_ERR_PARAM (n 0, c_sound <= 0);
 *         ARREST_ERR_NONFINITE (a distance); latency 0 on error
 */
arrest_err_t arrest_ranging_calibrate(const arrest_real_t *d_m, const uint32_t *tdoa_us,
                                      uint32_t n, arrest_real_t c_sound_mps,
                                      arrest_real_t *latency_us);

/**
 * @brief Initialise the controller's ranging sweep.
 * @param[in] cfg  NULL: arrest_ranging_config_default()
 * @param[in] ant  the antenna platform (shared with the scan); its platform needs clock_ms
 * @param[in] send sends RADIO_CFG and RANGE_REQ to the radio MCU
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_PARAM (orientations, c_sound, distance window),
 *         ARREST_ERR_NONFINITE
 */
arrest_err_t arrest_ranging_sweep_init(arrest_ranging_sweep_t *rs,
                                       const arrest_ranging_config_t *cfg, arrest_antenna_t *ant,
                                       arrest_proto_send_t send, void *send_user);

/**
 * @brief Start a sweep (the robot must stand still).
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_STATE (running)
 */
arrest_err_t arrest_ranging_sweep_start(arrest_ranging_sweep_t *rs);

/**
 * @brief A RANGE_RESULT arrived from the radio MCU (results of other request ids are ignored).
 * @return ARREST_OK, ARREST_ERR_NULL
 */
arrest_err_t arrest_ranging_sweep_result(arrest_ranging_sweep_t *rs,
                                         const arrest_msg_range_result_t *r);

/**
 * @brief Run the sweep: send what is due, time out, turn.
 * @return 1 when the sweep finished during this call (rs->result filled, state DONE);
 *         ARREST_OK; ARREST_ERR_NULL
 */
arrest_err_t arrest_ranging_sweep_poll(arrest_ranging_sweep_t *rs);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_RANGING_H */
