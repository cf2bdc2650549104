/*
 * The software-in-the-loop rig (docs/firmware.md, "Software in the loop"): the controller's
 * application logic (ports/mbed/controller/controller.c, unchanged) on simulated devices, the
 * simulated radio MCU (sim/sil_radio.c) on the other end of a 115200-baud serial line, and the
 * world (sim/sil_world.c). One millisecond per tick; faults are injected by the caller between
 * ticks.
 */
#ifndef ARREST_SIL_RIG_H
#define ARREST_SIL_RIG_H

#include <stdint.h>
#include <stdio.h>

#include "../simflash.h"
#include "controller.h"
#include "sil_radio.h"
#include "sil_world.h"

/** A byte queue of the serial line, drained at the line's rate. */
typedef struct {
    uint8_t buf[4096];
    size_t head;
    size_t len;
    size_t cap;       /**< capacity used (<= sizeof buf): the UART buffer's size */
    uint32_t drops;   /**< bytes that found it full */
    double credit;    /**< bytes the line may carry now */
} sil_fifo_t;

/** What one run measured. */
typedef struct {
    uint32_t decisions;
    uint32_t within;         /**< decisions with the true distance <= d_th */
    double d_sum, d_max;     /**< true distance at the decisions */
    uint32_t samples;        /**< every 100 ms of world time */
    uint32_t samples_within;
    uint32_t valid_sum;      /**< samples in the decided sweeps */
    uint32_t max_steps_ms;   /**< most antenna steps in one millisecond */
    uint32_t min_step_gap_ms;/**< shortest time between steps made in different ms */
    uint32_t last_step_ms;
    uint32_t motors_last_on_ms; /**< world time the motors last had a non-zero duty */
    uint32_t wdt_resets;
    double dist[4096];       /**< true distance at each decision */
    uint32_t n_valid[4096];  /**< samples of each decided sweep */
    uint32_t dec_ms[4096];   /**< world time of each decision */
} sil_stats_t;

typedef struct {
    sil_world_t world;
    sil_radio_t radio;
    ctl_t ctl;
    ctl_hal_t hal;
    ctl_settings_t set;
    arrest_move_calib_t cal;
    arrest_gains_t gains;
    arrest_pattern_t pattern;
    sil_fifo_t c2r;          /**< controller UART transmit buffer -> radio */
    sil_fifo_t r2c_line;     /**< radio writes -> the line */
    sil_fifo_t c_rx;         /**< controller UART receive buffer */
    double bytes_per_ms;
    uint32_t t_ms;           /**< world time */
    uint32_t boot_ms;        /**< the controller's last (re)boot */
    uint32_t beacon_ms;
    int pins[CTL_PIN_COUNT];
    uint16_t pwm[2];
    uint32_t steps_this_ms;
    int wdt_on;
    uint32_t wdt_timeout_ms;
    uint32_t wdt_kick_ms;
    uint32_t reboot_at;      /**< the controller runs again at this world time (0: running) */
    int hung;                /**< 1: the controller's loop does not run (a hang) */
    int line_cut;            /**< 1: the serial line carries nothing */
    double d_th_m;
    FILE *log;               /**< the controller's log lines (NULL: dropped) */
    uint32_t warnings;       /**< log lines starting "warning:" */
    simflash_t flash;            /**< the configuration flash area */
    sil_stats_t st;
} sil_rig_t;

/** The controller's settings of the SIL study: a fast chassis (docs/firmware.md). */
typedef struct {
    double vl_max_mps;   /**< Leader v_L^max (and the design's) */
    double vf_max_mps;   /**< the design's v_F^max */
    double cal_error;    /**< the chassis' true speeds are the calibration's x (1 + this) */
    uint32_t watchdog_ms;
    uint32_t scan_ms;    /**< the cycle's windows: one revolution ... */
    uint32_t rotate_ms;  /**< ... the rotation ... */
    uint32_t translate_ms; /**< ... and the translation; delta t is their sum */
    const char *env;     /**< channel preset ("open": line of sight) */
} sil_params_t;

/** @brief The chassis' top speed: v_F^max delta t driven within the translation window, m/s. */
double sil_chassis_speed(const sil_params_t *p);

/**
 * @brief Set up a run: world, radio, controller (booted at t = 0).
 * @return 0, or -1 (message on stderr)
 */
int sil_rig_init(sil_rig_t *g, const sil_params_t *p, uint64_t seed, emu_setup_t *leader,
                 synth_config_t *chan, synth_pattern_t *spat);

/** @brief A watchdog-style reset of the controller now (pins low, ctl_init() 20 ms later). */
void sil_rig_reset_controller(sil_rig_t *g);

/** @brief One millisecond of everything. */
void sil_rig_tick(sil_rig_t *g);

/** @brief Run until `decisions` decisions were made or `max_ms` passed. */
void sil_rig_run(sil_rig_t *g, uint32_t decisions, uint32_t max_ms);

/** @brief The motors' duties as the world sees them are both 0. */
int sil_rig_motors_off(const sil_rig_t *g);

#endif /* ARREST_SIL_RIG_H */
