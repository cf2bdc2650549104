/*
 * arrest-synth's channel and motion model (docs/channel-model.md): the configuration and the
 * generator that streams trace rows (traces/FORMAT.md, "arrest-trace 1").
 *
 * Everything is computed in double precision, independently of the library's real type; times are
 * integer microseconds. The generator keeps O(1) state and writes each row as it is made.
 */
#ifndef SYNTH_MODEL_H
#define SYNTH_MODEL_H

#include <stdint.h>
#include <stdio.h>

#include "synth_pattern.h"

#define SYNTH_MAX_RAYS 8
#define SYNTH_MAX_CALIB 64

/** How an agent (Leader or TrackBot) moves. */
typedef enum {
    SYNTH_MOVE_STATIC = 0,   /**< never moves */
    SYNTH_MOVE_STRAIGHT = 1, /**< constant heading and speed; reflected (Leader) or reversed
                                  (TrackBot, after hitting the wall) at the area's edge */
    SYNTH_MOVE_RANDOM = 2,   /**< random turns and full reversals at period boundaries */
    SYNTH_MOVE_FOLLOW = 3    /**< TrackBot only: an oracle pursuit on the true geometry (not the
                                  ARREST controller): turn to the true bearing, drive to close in */
} synth_move_t;

/** One multipath ray, relative to the direct ray. */
typedef struct {
    double rel_db;    /**< power relative to the unobstructed direct ray, dB */
    double angle_deg; /**< arrival direction: offset from the Leader's true bearing, CCW, degrees */
    int per_sample;   /**< 1: new random phase every sample; 0: every sweep */
} synth_ray_t;

/** Motion parameters of one agent. */
typedef struct {
    synth_move_t mode;
    double speed_mps;     /**< speed (random mode: maximum), m/s */
    double speed_min_mps; /**< Leader, random mode: speeds are drawn uniformly in [min, speed] */
    double turn_prob;     /**< probability of a random turn at a period boundary */
    double max_turn_deg;  /**< random turns are uniform in [-max, max], degrees */
    double reverse_prob;  /**< probability of a full reversal (180 degrees) at a period boundary */
} synth_agent_t;

typedef struct {
    uint64_t seed;
    /* timing */
    long sweeps;          /**< tracking mode: number of sweeps */
    int64_t dt_us;        /**< decision period, us */
    int64_t scan_us;      /**< duration of one antenna revolution, us (<= dt_us) */
    int64_t beacon_us;    /**< beacon period, us */
    int first_cw;         /**< 1: the first revolution is clockwise */
    int drive_after_scan; /**< 1: the chassis stands still during the scan and drives afterwards */
    /* channel */
    double p_ref_dbm;      /**< sweep-average received power at 1 m, dBm */
    double eta;            /**< path-loss exponent */
    double d_min_m;        /**< distances below this are taken as this in the path loss, m */
    double sigma_db;       /**< per-sample log-normal shadowing, dB */
    double sweep_sigma_db; /**< per-sweep shadowing (AR(1) over sweeps), dB */
    double sweep_corr;     /**< AR(1) coefficient of the per-sweep shadowing, [0, 1] */
    synth_ray_t rays[SYNTH_MAX_RAYS];
    int n_rays;
    double nlos_db;    /**< attenuation of the direct ray while in NLOS, dB */
    double nlos_enter; /**< per-sweep probability LOS -> NLOS */
    double nlos_exit;  /**< per-sweep probability NLOS -> LOS */
    /* radio */
    int sens_dbm; /**< sensitivity: integer RSSI below it is lost */
    int sat_dbm;  /**< saturation: RSSI above it reads as it */
    double soft_db; /**< width of the soft sensitivity edge, dB (0: hard) */
    /* Gilbert-Elliott loss, per antenna step */
    double ge_p_gb;
    double ge_p_bg;
    double ge_loss_good;
    double ge_loss_bad;
    /* geometry and motion */
    double area_x_m;
    double area_y_m;
    double init_dist_m;
    double init_dir_deg;     /**< global direction TrackBot -> Leader at t = 0 */
    double init_bearing_deg; /**< bearing of the Leader in R_F at t = 0 */
    int init_bearing_random;
    double leader_heading_deg; /**< Leader's heading in R_G at t = 0 */
    int leader_heading_random;
    synth_agent_t leader;
    synth_agent_t trackbot;
    double follow_dist_m;
    double follow_noise_deg;
    double obstacle_prob;
    /* calibration */
    double calib_d_m[SYNTH_MAX_CALIB];
    int n_calib; /**< 0: tracking mode */
    long calib_sweeps;
} synth_config_t;

/** Margin kept between an agent and the area's edge, m. */
#define SYNTH_WALL_MARGIN_M 0.2

/** @brief Stationary loss probability of the Gilbert-Elliott chain (without sensitivity losses). */
double synth_ge_stationary_loss(const synth_config_t *cfg);

/** @brief Stationary probability of the bad state. */
double synth_ge_stationary_bad(const synth_config_t *cfg);

/** @brief Number of sweeps the configuration produces. */
long synth_total_sweeps(const synth_config_t *cfg);

/**
 * @brief Write the header row and every sample row.
 * @param[out] err message on failure
 * @return 0, or -1 on an output error or an internal consistency failure (err set)
 */
int synth_run(const synth_config_t *cfg, const synth_pattern_t *pat, FILE *out, char *err,
              size_t errlen);

/** The column header row (without the line end). */
#define SYNTH_HEADER                                                                               \
    "t_s,sweep,angle_deg,rssi_dbm,v_f_mps,turn_deg,obstacle,true_d_m,true_aoa_deg,true_v_l_mps"

#endif /* SYNTH_MODEL_H */
