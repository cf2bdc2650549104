/*
 * The world of the software-in-the-loop test (docs/firmware.md, "Software in the loop"): the
 * emulator's Leader (its random path, emu_leader_plan()), a skid-steer chassis driven by the
 * motor duties the controller's L298N pins and PWM give, the antenna platform's stepper, and the
 * channel model of docs/channel-model.md sampled once per beacon at the true geometry and the
 * antenna's true angle. Time advances in whole milliseconds.
 *
 * Host only, double precision. Random streams of the seed: the Leader's path (1) and its initial
 * placement (2) as in arrest-emulate; the channel's own streams (101-104).
 */
#ifndef ARREST_SIM_SIL_WORLD_H
#define ARREST_SIM_SIL_WORLD_H

#include <stdint.h>

#include "emulate_sim.h"
#include "synth_model.h"
#include "synth_pattern.h"
#include "synth_rng.h"

/** The world's setting. */
typedef struct {
    const emu_setup_t *leader;   /**< Leader path fields (emu_leader_plan()) and init_dist_m */
    uint32_t leader_period_ms;   /**< the Leader replans its path this often */
    const synth_config_t *chan;  /**< channel model (a preset of synth_channel_preset()) */
    const synth_pattern_t *spat; /**< the antenna's true pattern */
    double v_full_mps;           /**< chassis: a side's ground speed at duty 1000 (linear) */
    double rot_full_dps;         /**< chassis: yaw rate with the sides at -1000 / +1000, deg/s */
    uint32_t sweep_ms;           /**< the channel's per-sweep processes advance this often */
} sil_world_config_t;

/** The world's state. */
typedef struct {
    sil_world_config_t cfg;
    synth_channel_t ch;
    synth_rng_t r_leader;
    synth_rng_t r_init;
    double lx, ly, lh_deg, lv;   /**< Leader: position (m), heading (deg), speed (m/s) */
    double fx, fy, fh_deg;       /**< TrackBot */
    int32_t twist;               /**< antenna steps from straight ahead, counter-clockwise + */
    int16_t duty[2];             /**< the motor duties the driver applies, left, right, permille */
    uint32_t t_ms;
    double odo_m;                /**< distance the chassis drove */
    uint32_t beacons;
    uint32_t received;
    uint32_t slip;               /**< the stepper misses this many more step pulses (a fault) */
} sil_world_t;

/** @brief Start: the TrackBot at the origin heading along x, the Leader init_dist_m away at a
 *         random bearing with a random heading and speed (arrest-emulate's placement). */
void sil_world_init(sil_world_t *w, const sil_world_config_t *cfg, uint64_t seed);

/** @brief One millisecond: the Leader's replanning, both robots' motion. */
void sil_world_tick(sil_world_t *w);

/** @brief One antenna step made by the stepper driver (dir: ARREST_DIR_CCW or ARREST_DIR_CW). */
void sil_world_step(sil_world_t *w, int dir);

/** @brief The platform's index sensor: 1 while the antenna points straight ahead. */
int sil_world_index(const sil_world_t *w);

/** @brief The Leader's distance (m) and bearing in the TrackBot's frame (deg, CCW). */
void sil_world_truth(const sil_world_t *w, double *d_m, double *beta_deg);

/**
 * @brief One beacon from the Leader at the antenna's current angle.
 * @param[out] rssi_dbm  its RSSI when received
 * @return 1 if received, 0 if lost
 */
int sil_world_beacon(sil_world_t *w, int *rssi_dbm);

#endif /* ARREST_SIM_SIL_WORLD_H */
