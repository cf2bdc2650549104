/*
 * arrest-emulate's closed loop (docs/emulation.md): the calibration pool of Section VII-A, the
 * Leader's random path, the three observation sources (calibration samples, channel model,
 * controlled errors) and one emulated run of the tracker.
 *
 * The simulation is computed in double precision whatever the library's real type; the library
 * sees its own arrest_real_t at the API. Random numbers come from arrest-synth's xoshiro256**
 * (sim/synth_rng.h), one stream per process, each with a fixed number of draws per period, so that
 * the same seed gives the same Leader path and the same channel randomness to every strategy.
 */
#ifndef ARREST_CLI_EMULATE_SIM_H
#define ARREST_CLI_EMULATE_SIM_H

#include <stddef.h>
#include <signal.h>
#include <stdint.h>

#include "arrest/arrest.h"
#include "link_delay.h"
#include "synth_model.h"
#include "synth_pattern.h"
#include "synth_rng.h"

#define EMU_MAX_DIST 64

/* ---- Section VII-A: RSSI samples by (measured distance, relative angle) ---------------------- */

/**
 * The calibration pool. A calibration trace holds sweeps at known distances (true_d_m) with the
 * Leader at some bearing; each received sample is filed under its distance and its *relative
 * angle*, the Leader's offset from the antenna's boresight, beta - phi, on the bin grid
 * (beta from true_aoa_deg, or estimated per sweep by the basic correlation when the column is
 * absent). A bin of a sweep that received nothing is a "lost slot" of that relative angle, so that
 * drawing from the pool reproduces the measured loss rate as well as the RSSI spread.
 */
typedef struct {
    int n_dist;                    /* distinct calibration distances, ascending */
    double dist_m[EMU_MAX_DIST];
    int sweeps_at[EMU_MAX_DIST];   /* sweeps at each distance */
    int *count;                    /* [n_dist * BINS] samples of (distance, relative-angle bin) */
    int *lost;                     /* [n_dist * BINS] lost slots */
    long *first;                   /* [n_dist * BINS] index of the first sample in val */
    int16_t *val;                  /* the samples, dBm, grouped by (distance, bin), file order */
    long n_val;
    int n_sweeps;
    double eta;                    /* Section VII-A: mean of the pairwise eta_ij */
    double p_ref_dbm;              /* fitted P_ref at 1 m */
    int pairs;
    int aoa_from_truth;            /* 1: true_aoa_deg was present; 0: bearings were estimated */
} emu_calib_t;

/**
 * @brief Read a calibration trace (traces/FORMAT.md): the pool, and eta and P_ref by
 *        arrest_eta_pairwise() over the sweeps' mean powers (the paper's method).
 * @param[in]  pattern  used only to estimate bearings when true_aoa_deg is absent
 * @param[out] err      "FILE:LINE: message" or "FILE: message"
 * @return 0, or -1 (err set, c empty)
 */
int emu_calib_load(emu_calib_t *c, const char *path, const arrest_pattern_t *pattern, char *err,
                   size_t errlen);
void emu_calib_free(emu_calib_t *c);

/* ---- one emulation run ----------------------------------------------------------------------- */

typedef enum {
    EMU_SRC_CALIB = 0, /* Section VII-A interpolation of calibration samples */
    EMU_SRC_MODEL = 1, /* arrest-synth's channel model, one sweep per period */
    EMU_SRC_CTRL = 2   /* Section X-B: (d, theta) observations with controlled errors */
} emu_source_t;

/* The Leader's scenario (docs/emulation.md, "Leader scenarios"). */
typedef enum {
    EMU_LEADER_RANDOM = 0,  /* the random path */
    EMU_LEADER_STOPGO = 1,  /* the random path for 10-30 s, then a stop of 5-20 s, repeatedly */
    EMU_LEADER_STRAIGHT = 2,/* its first heading and speed, never changed */
    EMU_LEADER_BLACKOUT = 3 /* the random path; no beacon received in periods 50-59 of every 60 */
} emu_leader_t;

#define EMU_BLACKOUT_EVERY 60
#define EMU_BLACKOUT_LEN 10

/**
 * The channel draws of runs (every period's calibration picks and noise, or the channel model's
 * sweep records), kept by seed: they do not depend on the geometry, hence not on the strategy or
 * the setting, so every setting of the same seed reuses them instead of drawing them again. A run
 * whose draws do not fit (slots or bytes) draws them as it goes: the same values.
 */
typedef struct {
    int slots;        /* seeds it may hold */
    int used;
    uint64_t *seed;   /* [slots] */
    double **rec;     /* [slots] every period's draws of that seed */
    long periods;     /* periods of every record */
    size_t bytes;
    size_t max_bytes;
} emu_cache_t;

/** @brief An empty cache of up to `slots` seeds and `max_bytes` of draws. @return 0, -1 (no memory) */
int emu_cache_init(emu_cache_t *c, int slots, size_t max_bytes);
/** @brief Free the cache's memory. */
void emu_cache_free(emu_cache_t *c);

typedef struct {
    /* the setting */
    arrest_strategy_t strategy;
    double dt_s;
    double vl_max_mps;
    double vf_max_mps;
    long periods;
    int scan_concurrent;          /* 1: the sweep of period n is taken while both robots move over
                                     [t_(n-1), t_n]; 0: a snapshot of the geometry at t_n */
    /* the Leader (docs/emulation.md, "Leader path") */
    double init_dist_m;
    int leader_static;
    double leader_speed_min_frac; /* speeds uniform in [frac, 1] x v_L^max */
    double leader_turn_prob;
    double leader_max_turn_deg;
    double leader_reverse_prob;
    emu_leader_t leader;
    /* the observations */
    emu_source_t source;
    const emu_calib_t *calib;     /* EMU_SRC_CALIB */
    double extra_noise_var_db2;   /* sigma^2 of the extra noise (the paper: 2) */
    int sens_dbm;                 /* samples below are lost */
    int sat_dbm;                  /* samples above read as it */
    const synth_config_t *chan;   /* EMU_SRC_MODEL */
    const synth_pattern_t *spat;  /* EMU_SRC_MODEL */
    double ctrl_dist_err_m;       /* EMU_SRC_CTRL: mean of d - d^m */
    double ctrl_dist_sd_m;        /* EMU_SRC_CTRL: its standard deviation */
    double ctrl_angle_err_deg;    /* EMU_SRC_CTRL: mean |theta^m - theta| */
    emu_link_config_t link;       /* the serial link's delay (link.on 0: records are binned
                                     where they were heard, no delay, no loss) */
    /* the tracker */
    arrest_tracker_config_t tcfg;
    const arrest_pattern_t *pattern;
    /** the draws of earlier runs with the same periods and channel; NULL: none */
    emu_cache_t *cache;
    /** set to nonzero (e.g. by a signal handler) to stop early; NULL: never */
    const volatile sig_atomic_t *stop;
} emu_setup_t;

/**
 * @brief The Leader's heading and speed for the period that starts now (docs/emulation.md,
 *        "Leader path"): three uniform draws whatever is decided, so that the path depends on the
 *        seed only. Uses vl_max_mps, leader_static, leader (straight keeps both),
 *        leader_reverse_prob, leader_turn_prob, leader_max_turn_deg, leader_speed_min_frac.
 */
void emu_leader_plan(const emu_setup_t *s, double *h_deg, double *v, synth_rng_t *rng);

/** What one period did: the truth at the scan, the tracker's view, the command. */
typedef struct {
    long period;
    double t_s;
    double leader_x, leader_y, leader_heading_deg, leader_speed_mps;
    double trackbot_x, trackbot_y, trackbot_heading_deg;
    double true_d_m;     /* distance at the scan */
    double true_aoa_deg; /* Leader bearing in R_F at the scan */
    double true_v_l_mps; /* Leader velocity over the coming period along the line of sight */
    int n_valid;         /* samples in the sweep (-1: controlled-error observation) */
    double d_obs_m, aoa_obs_deg;
    double d_est_m, aoa_est_deg, v_l_est_mps; /* posterior (before the rotation tweak) */
    int have_est;        /* 0 while the tracker has no state */
    double err_d_m, err_aoa_deg, err_v_l_mps;
    double turn_deg, v_f_cmd_mps;
    uint32_t flags;
    uint32_t mode;       /* arrest_mode_t */
    int blackout;        /* 1: no beacon was received this period (--leader blackout) */
    int leader_stopped;  /* 1: the Leader stands still this period (--leader stopgo, static) */
    double v_l_var;      /* variance of the filtered v_L^e */
    double blend_w;      /* Blended: weight of Pragmatic */
    emu_link_stats_t link; /* what the serial link did to this period's records (--link-loss) */
} emu_step_t;

typedef int (*emu_step_fn)(const emu_step_t *st, void *user);

/**
 * @brief Run one emulation with seed `seed`, calling fn for every period.
 * @return 0; -1 if the tracker refused its configuration (err set); or fn's non-zero return
 */
int emu_run(const emu_setup_t *s, uint64_t seed, emu_step_fn fn, void *user, char *err,
            size_t errlen);

#endif /* ARREST_CLI_EMULATE_SIM_H */
