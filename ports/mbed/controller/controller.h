/*
 * ARREST TrackBot controller: the application logic, apart from any SDK.
 *
 * The controller's main loop (link, decision cycle, ranging sweeps, reports, LEDs, watchdog)
 * is written against the small hardware interface below (serial port, PWM, GPIO, clock and
 * delays, sonar reading, watchdog, flash, log line). main.cpp fills it with mbed OS drivers;
 * the software-in-the-loop test (test/sil/, docs/firmware.md "Software in the loop") fills it
 * with simulated devices and builds this file for the host, unchanged.
 *
 * Plain C99, no heap; the caller owns the state (ctl_t, ~9 KB: docs/firmware.md).
 */
#ifndef ARREST_CONTROLLER_H
#define ARREST_CONTROLLER_H

#include <stddef.h>
#include <stdint.h>

#include "arrest/arrest.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Digital outputs of the controller board (pins.h on the LPC1768). */
typedef enum {
    CTL_PIN_STEP = 0,      /**< EasyDriver STEP */
    CTL_PIN_DIR = 1,       /**< EasyDriver DIR */
    CTL_PIN_STEPPER_EN_N = 2,
    CTL_PIN_L_IN1 = 3,     /**< L298N, left side */
    CTL_PIN_L_IN2 = 4,
    CTL_PIN_R_IN3 = 5,     /**< L298N, right side */
    CTL_PIN_R_IN4 = 6,
    CTL_PIN_LED_HEARTBEAT = 7,
    CTL_PIN_LED_RSSI = 8,
    CTL_PIN_LED_MOTORS = 9,
    CTL_PIN_LED_OBSTACLE = 10,
    CTL_PIN_COUNT = 11
} ctl_pin_t;

/** PWM channels: the L298N enables. */
#define CTL_PWM_LEFT 0
#define CTL_PWM_RIGHT 1

/** The hardware the logic needs. Every callback is required unless marked optional. */
typedef struct {
    void *user;
    uint32_t (*now_ms)(void *user);               /**< ms since boot, wrapping at 2^32 */
    void (*delay_us)(void *user, uint32_t us);    /**< short busy delay (pin timing, <= 10 us) */
    /** bytes received from the radio MCU, without waiting: at most cap, 0 if none */
    size_t (*serial_read)(void *user, uint8_t *buf, size_t cap);
    /** queue bytes for the radio MCU; ARREST_ERR_STATE if they did not all fit */
    arrest_err_t (*serial_write)(void *user, const uint8_t *data, size_t len);
    void (*pwm_write)(void *user, int channel, uint16_t permille); /**< duty, 0..1000 */
    void (*gpio_write)(void *user, ctl_pin_t pin, int level);
    /** the sonar's last echo width, us, and its age, ms; ARREST_ERR_TIMEOUT if none yet */
    arrest_err_t (*sonar_read)(void *user, uint32_t *width_us, uint32_t *age_ms);
    void (*watchdog_start)(void *user, uint32_t timeout_ms); /**< optional */
    void (*watchdog_kick)(void *user);                       /**< optional (with start) */
    void (*log)(void *user, const char *line);   /**< one line, no newline; optional */
    /** the configuration flash area (2 x ARREST_STORE_SLOT bytes, arrest/store.h); optional */
    arrest_err_t (*flash_read)(void *user, uint32_t offset, uint8_t *buf, size_t len);
    arrest_err_t (*flash_write)(void *user, uint32_t offset, const uint8_t *data, size_t len);
    /** log lines the port dropped (its bounded console buffer was full); optional */
    uint32_t (*log_dropped)(void *user);
    /** the antenna platform's index sensor, 1 at the mark (straight ahead); optional */
    int (*index_read)(void *user);
    /** bytes from the radio MCU the port lost (its receive buffer was full); optional */
    uint32_t (*rx_overruns)(void *user);
} ctl_hal_t;

/** One drop counter in STATUS every this many ms (docs/firmware.md, "Counters in STATUS"). */
#define CTL_COUNTER_MS 100u

/** What a build or a test chooses. ctl_settings_default() gives the prototype's values. */
typedef struct {
    arrest_strategy_t strategy;
    float p_ref_dbm;          /**< path loss: sweep-average RSSI at 1 m, dBm */
    float eta;                /**< path-loss exponent */
    int stepper_invert;       /**< 1: DIR low means counter-clockwise */
    uint32_t sonar_period_ms; /**< HC-SR04 trigger period (a reading older than 3 is stale) */
    uint32_t ranging_every;   /**< a ranging sweep after every N decisions (0: never) */
    uint32_t watchdog_ms;     /**< hardware watchdog timeout (0: none) */
    int report;               /**< 1: a log line per decision */
    arrest_cycle_config_t cycle;
    const arrest_move_calib_t *calib; /**< NULL: arrest_move_calib_default() */
    /** gains of another design (dt, v_L^max, v_F^max with them); NULL: the compiled-in ones */
    const arrest_gains_t *gains;
    /** a measured antenna pattern (NULL: the model, or the compiled-in header) */
    const arrest_pattern_t *pattern;
    /** the link's boot nonce: must differ between boots (arrest/link.h) */
    uint32_t boot_nonce;
} ctl_settings_t;

/** The controller. Caller-owned (static); initialise with ctl_init(). */
typedef struct {
    const ctl_hal_t *hal;
    ctl_settings_t set;
    arrest_platform_t plat;
    arrest_link_t link;
    arrest_antenna_t antenna;
    arrest_pattern_t pattern;
    arrest_tracker_t tracker;
    arrest_cycle_t cycle;
    arrest_ranging_sweep_t ranging;
    const char *fail_what;    /**< the init step that failed (NULL: none) */
    arrest_err_t fail_err;
    uint8_t ranging_pending;
    uint8_t ranging_active;
    uint8_t led_rssi;
    uint8_t led_heartbeat;
    uint32_t t_beat_ms;
    uint32_t decisions;
    uint32_t records_in;
    uint32_t records_refused;
    uint32_t bad_msgs;
    uint32_t link_drops;
    uint32_t radio_restarts;  /**< STATUS "started" from the radio MCU after the first */
    uint32_t radio_hellos;
    arrest_store_t store;     /**< the stored configuration in force */
    uint32_t store_gen;       /**< its generation (0: none stored) */
    arrest_err_t store_err;   /**< how loading it went (arrest_store_load()) */
    arrest_msg_t config_answer; /**< a CONFIG answer the busy link did not take yet */
    uint8_t config_pending;
    uint32_t config_requests; /**< CONFIG get/set requests served */
    arrest_counter_report_t counters; /**< the drop counters, in STATUS to the radio MCU */
} ctl_t;

/** @brief The prototype's settings (the values of ports/mbed/controller/mbed_app.json). */
void ctl_settings_default(ctl_settings_t *s);

/**
 * @brief Bring the controller up: motors off, the stored configuration (a valid record overrides
 *        the settings' path loss, strategy, stand-off and stepper direction; a corrupt one is
 *        ignored with a warning on the log), pattern, tracker, link, antenna, cycle, ranging;
 *        then the first scan and the watchdog. On failure the motors stay off, c->fail_what
 *        names the step and the caller stays in ctl_fail_tick() (never returns to the loop).
 * @return ARREST_OK or the failing step's code
 */
arrest_err_t ctl_init(ctl_t *c, const ctl_hal_t *hal, const ctl_settings_t *set);

/**
 * @brief One pass of the main loop: watchdog kick, serial input, link timer, cycle or ranging
 *        sweep, a counter report (one STATUS every CTL_COUNTER_MS), heartbeat LED. Call it every millisecond (one antenna step slot is >= 5 ms).
 * @return 1 when a decision was made in this pass, else 0
 */
int ctl_step(ctl_t *c);

/** @brief The safe state after a failed init: motors off, the obstacle LED blinking at 2.5 Hz
 *         (call it every 200 ms). */
void ctl_fail_tick(ctl_t *c);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_CONTROLLER_H */
