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
#include <signal.h>
#include <stdio.h>

#include "synth_pattern.h"
#include "synth_rng.h"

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
    /** set to nonzero (e.g. by a signal handler) to stop early; NULL: never */
    const volatile sig_atomic_t *stop;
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

/* ---- one sweep at a time, for closed-loop tools (arrest-emulate) ------------------- */

/**
 * The channel of docs/channel-model.md ("Received power of one sample", steps 1-5) as a generator
 * of whole sweeps for a geometry the caller supplies, period by period: the closed-loop emulator
 * moves the robots itself and asks for the sweep of each period. Per sweep: the NLOS chain, the
 * AR(1) per-sweep shadowing and the per-sweep ray phases advance once; per antenna step: one
 * Gilbert-Elliott transition and exactly one beacon (200 beacons per 200-step revolution), the
 * power of eq. (6) plus the pattern, coherent rays, per-sample shadowing, integer rounding,
 * sensitivity (soft edge), loss and saturation. Even sweeps turn counter-clockwise, odd ones
 * clockwise. The caller gives the geometry of each bin (a snapshot, or the robots' positions at
 * the time each bin is visited: synth_channel_step_of_bin()).
 *
 * Every process draws from its own stream (streams 101-104 of the seed, distinct from synth_run's),
 * and the number of draws per sweep is fixed whatever the geometry and the outcome, so two callers
 * with the same seed see the same channel randomness even if their geometries differ.
 * synth_run() uses the same channel code (sim/channel.c) with streams 4-7 of the seed.
 */
typedef struct {
    const synth_config_t *cfg; /**< channel fields used: p_ref_dbm ... ge_loss_bad */
    const synth_pattern_t *pat;
    synth_rng_t r_nlos;
    synth_rng_t r_shadow;
    synth_rng_t r_phase;
    synth_rng_t r_loss;
    long k;              /**< sweeps generated so far */
    int nlos;            /**< 1 while in an NLOS stretch */
    int ge_bad;          /**< Gilbert-Elliott state */
    int ge_started;
    double shadow_sweep; /**< the AR(1) per-sweep shadowing, dB */
    double ray_re[SYNTH_MAX_RAYS];
    double ray_im[SYNTH_MAX_RAYS];
} synth_channel_t;

/**
 * @brief The channel fields of a synth_config_t (P_ref, eta, d_min, shadowing, rays, NLOS, radio,
 *        Gilbert-Elliott) from arrest-synth's defaults and environment preset NAME ("open",
 *        "hallway", "office", "home"), the same values as `arrest-synth --env NAME` (the test of
 *        arrest-emulate compares them with the shipped traces' generator lines). Motion, timing and
 *        calibration fields are left zero.
 * @return 0, or -1 for an unknown name (cfg zeroed)
 */
int synth_channel_preset(const char *name, synth_config_t *cfg);

/** @brief Start a channel on seed `seed`; cfg and pat must outlive it. */
void synth_channel_init(synth_channel_t *ch, const synth_config_t *cfg, const synth_pattern_t *pat,
                        uint64_t seed);

/**
 * @brief Antenna step (0 .. ARREST_SWEEP_BINS-1, in time order) at which the next sweep visits
 *        bin `bin`: even sweeps turn counter-clockwise (step = bin), odd ones clockwise. A caller
 *        whose robots move during the revolution uses it to place each bin's geometry in time.
 */
int synth_channel_step_of_bin(const synth_channel_t *ch, int bin);

/**
 * @brief synth_channel_init() with the caller's stream numbers (synth_run: 4-7).
 */
void synth_channel_init_streams(synth_channel_t *ch, const synth_config_t *cfg,
                                const synth_pattern_t *pat, uint64_t seed, int s_nlos,
                                int s_shadow, int s_phase, int s_loss);

/** @brief Start a sweep: one NLOS transition, the AR(1) shadowing, the per-sweep ray phases
 *         (the first sweep, ch->k == 0, starts the shadowing from its stationary law). */
void synth_channel_begin_sweep(synth_channel_t *ch);

/** @brief One Gilbert-Elliott transition (one per antenna step). */
void synth_channel_ge_step(synth_channel_t *ch);

/**
 * @brief One sample at distance d (m), Leader bearing beta and antenna orientation phi (deg):
 *        exactly three draws plus the per-sample ray phases, whatever the outcome.
 * @param[out] rssi  the integer RSSI (0 when lost)
 * @return 1 if received, 0 if lost
 */
int synth_channel_sample(synth_channel_t *ch, double d, double beta, double phi, int *rssi);

/**
 * @brief The next sweep, for the geometry the caller gives per bin.
 * @param[in]  d_m       ARREST_SWEEP_BINS Leader distances, m, by bin (the same value in every
 *                       entry for a static snapshot)
 * @param[in]  beta_deg  ARREST_SWEEP_BINS Leader bearings in R_F, CCW degrees, by bin
 * @param[out] rssi      ARREST_SWEEP_BINS integer RSSI values, dBm, by bin (0 where lost)
 * @param[out] valid     ARREST_SWEEP_BINS flags: 1 received, 0 lost
 * @return the number of bins received
 */
int synth_channel_sweep(synth_channel_t *ch, const double *d_m, const double *beta_deg, int *rssi,
                        unsigned char *valid);

/** Doubles of the largest sweep record (synth_channel_rec_len()). */
#define SYNTH_CHANNEL_REC_MAX (1 + 2 * SYNTH_MAX_RAYS + ARREST_SWEEP_BINS * (2 + 2 * SYNTH_MAX_RAYS))

/**
 * @brief Doubles of one sweep's record of draws (synth_channel_draw_sweep()) for this channel.
 */
size_t synth_channel_rec_len(const synth_config_t *cfg);

/**
 * @brief Every draw of the next sweep, and the channel's state advanced past it, without any
 *        geometry: the draws do not depend on it (above), so a record serves every geometry of
 *        the same seed and sweep, e.g. every strategy of an emulation.
 * @param[out] rec  synth_channel_rec_len() doubles
 */
void synth_channel_draw_sweep(synth_channel_t *ch, double *rec);

/**
 * @brief Sweep number k from its record (synth_channel_draw_sweep()) for the geometry the caller
 *        gives: the same values as synth_channel_sweep() on the channel that drew the record
 *        (which is how synth_channel_sweep() works). ch gives the configuration and pattern only.
 */
int synth_channel_sweep_rec(const synth_channel_t *ch, const double *rec, long k,
                            const double *d_m, const double *beta_deg, int *rssi,
                            unsigned char *valid);

/** The column header row (without the line end). */
#define SYNTH_HEADER                                                                               \
    "t_s,sweep,angle_deg,rssi_dbm,v_f_mps,turn_deg,obstacle,true_d_m,true_aoa_deg,true_v_l_mps"

#endif /* SYNTH_MODEL_H */
