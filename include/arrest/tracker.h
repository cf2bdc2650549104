/*
 * The tracker: one call per decision period runs CANE (sweep -> distance and angle observations)
 * and CAST (speed observation, LQG, rotation tweak, LQR, strategic speed controller, Multipath
 * Angle Correction) and returns the command for PRICE, with every intermediate quantity.
 *
 * sizeof(arrest_tracker_t) is reported by `make sizes` (docs/model.md): 1952 bytes for float on
 * x86-64 (1932 on the Cortex-M3), of which 1616 are the AoA workspace.
 * The pattern is held by pointer and must outlive the tracker.
 *
 * Layer: CAST (uses core, CANE).
 */
#ifndef ARREST_TRACKER_H
#define ARREST_TRACKER_H

#include <stdint.h>

#include "arrest/aoa.h"
#include "arrest/distance.h"
#include "arrest/gains.h"
#include "arrest/lqg.h"
#include "arrest/motion.h"
#include "arrest/pattern.h"
#include "arrest/rng.h"
#include "arrest/speed.h"
#include "arrest/sweep.h"
#include "arrest/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Tracker configuration. Fill with arrest_tracker_config_default(), then adjust. */
typedef struct {
    arrest_strategy_t strategy;    /**< Optimistic, Pragmatic or Baseline */
    arrest_aoa_config_t aoa;       /**< AoA method (Baseline always uses the basic method) */
    arrest_pathloss_t pathloss;    /**< calibrated channel: P_ref, eta, d_ref */
    uint8_t compensate_distance;   /**< 1: pattern-compensated distance power (default 0) */
    uint8_t mpc_enable;            /**< 1: Multipath Angle Correction on (default 0) */
    uint8_t mpc_k;                 /**< trigger window k, periods, 1..ARREST_MPC_MAX_K (default 3) */
    uint8_t mpc_spacing;           /**< at least this many ordinary periods between two randomised
                                        ones (default 5) */
    arrest_real_t mpc_eps_m;       /**< "distance changes less than eps over k periods", m (default 0.2) */
    arrest_real_t dt_s;            /**< delta t of the state update, s, > 0 (must equal gains.dt_s
                                        for Optimistic and Pragmatic) */
    arrest_real_t v_f_max_mps;     /**< TrackBot's top speed, m/s, > 0 */
    arrest_gains_t gains;          /**< K and L (ignored by Baseline) */
    uint32_t seed;                 /**< seed of the Multipath Angle Correction's generator */
    /* Following behaviour, an extension beyond the paper (docs/model.md, "Following behaviour") */
    arrest_real_t standoff_m;      /**< stand-off distance d*, m, >= 0: the LQR regulates d - d*
                                        (default 1.0; the paper: 0) */
    uint8_t follow;                /**< 1: arrival and hold, turn discipline, lost-Leader mode and
                                        the filtered v_L^e (default 1; the paper: 0) */
    uint8_t lost_k1;               /**< misses before predict-only decays the speed (default 2) */
    uint8_t lost_k2;               /**< misses before the TrackBot stops (default 5) */
    uint8_t lost_k3;               /**< misses before it searches, rotating in place (default 10) */
    arrest_real_t lost_decay;      /**< speed factor per miss from k1 on, in [0, 0.5] (default 0.5) */
    arrest_real_t search_turn_deg; /**< rotation per period while searching, deg (default 60) */
    arrest_real_t hold_tol_m;      /**< hold when |d^ - d*| is within this, m (default 0.3) */
    arrest_real_t hold_band_deg;   /**< dead band: in hold, turn only beyond this bearing (default 20) */
    arrest_real_t static_on_mps;   /**< Leader judged static below this filtered speed (default 0.2) */
    arrest_real_t static_off_mps;  /**< ... and moving again above this one (default 0.4) */
    arrest_real_t poor_turn_deg;   /**< largest bearing correction one poor sweep may make (default 45) */
    arrest_real_t poor_contrast;   /**< a sweep is poor below this AoA contrast ... (default 0.2) */
    arrest_real_t poor_margin;     /**< ... or this AoA margin (default 0.1) */
    arrest_real_t vl_alpha;        /**< alpha of the Leader position/velocity filter (default 0.7) */
    arrest_real_t vl_beta;         /**< beta of that filter (default 0.409) */
    arrest_real_t vl_persist;      /**< fraction of the Leader's filtered velocity it keeps over the
                                        period ahead: v_L^e = vl_persist x the filtered one, in
                                        (0, 1] (default 0.8) */
    uint8_t stop_safe;             /**< 1: never drive closer than d* - hold_tol to where the Leader
                                        is now within one period (default 1) */
    uint8_t reverse;               /**< 1: the TrackBot may back away: holding more than hold_tol
                                        inside d*, it reverses to d*; the stop-safe limit then
                                        leaves out the observation's age (default 1) */
    /* Motion-aware sensing and the robust filter, extensions beyond the paper (docs/model.md,
     * "Motion during the scan" and "Robust filter"); the paper mode turns them off. */
    uint8_t motion_comp;           /**< 1: timed sweeps referred to one instant, observation moved
                                        to the decision instant (default 1) */
    uint8_t gate;                  /**< 1: innovation gate, predict-only and re-initialisation
                                        (default 1) */
    uint8_t drop_codes;            /**< 1: bins at the floor code dropped, mostly saturated sweeps
                                        give no distance (default 1) */
    uint8_t reinit_after;          /**< periods without a used observation after which a gated one
                                        re-initialises the state, >= 1 (default 3) */
    arrest_real_t gate_chi2;       /**< gate bound on the NIS: the chi^2 quantile of the gated
                                        components (default 10.828: P = 0.999, 1 component) */
    arrest_real_t sigma_p_db;      /**< std. dev. of a sweep's mean power, dB, > 0 (default 3) */
    arrest_real_t sigma_aoa_deg;   /**< std. dev. of the angle observation, deg, >= 0; 0: the
                                        bearing is not gated (default 0) */
    arrest_real_t v_l_max_mps;     /**< the design's v_L^max, m/s, > 0 (default: the gains') */
    arrest_real_t v_f_limit_x;     /**< own speeds beyond v_f_limit_x * v_F^max are refused, >= 1
                                        (default 2); 0: only beyond ARREST_V_LIMIT_MPS (paper) */
    int16_t rssi_floor_dbm;        /**< the radio's floor code, dBm (default ARREST_RSSI_MIN_DBM) */
    int16_t rssi_sat_dbm;          /**< readings at or above are saturated, dBm (default
                                        ARREST_RSSI_MAX_DBM) */
} arrest_tracker_config_t;

/** Following mode of a period (arrest_tracker_result_t::mode). */
typedef enum {
    ARREST_MODE_TRACK = 0,   /**< following on a usable observation (or fewer than k1 misses) */
    ARREST_MODE_HOLD = 1,    /**< arrived at a static Leader: stopped, turns beyond the dead band */
    ARREST_MODE_PREDICT = 2, /**< k1 or more misses: prediction only, decaying speed */
    ARREST_MODE_STOP = 3,    /**< k2 or more misses: stopped */
    ARREST_MODE_SEARCH = 4   /**< k3 or more misses: rotating in place until reacquired */
} arrest_mode_t;

/** Leader filter and lost-Leader counters of the following behaviour. */
typedef struct {
    arrest_real_t p[2];      /**< Leader position in R_F, m */
    arrest_real_t v[2];      /**< Leader velocity in R_F, m/s */
    arrest_real_t inn_var;   /**< running mean of the squared position innovation, m^2 per axis */
    arrest_real_t th_last;   /**< last observed bearing, carried into the current frame, rad */
    arrest_real_t d_hold;    /**< mean observed distance while holding, carried for the
                                  TrackBot's own travel, m */
    uint8_t n_hold;          /**< observations in d_hold (saturates) */
    uint8_t limited;         /**< 1: the last observed bearing was limited */
    uint8_t have;            /**< 0: no position yet */
    uint8_t is_static;       /**< 1: the Leader is judged static */
    uint8_t hold;            /**< 1: holding */
    uint8_t misses;          /**< consecutive periods without a usable observation (saturates) */
} arrest_follow_t;

/** Tracker state. Caller-owned; initialise with arrest_tracker_init(). */
typedef struct {
    arrest_tracker_config_t cfg;
    const arrest_pattern_t *pattern;
    arrest_lqg_t lqg;
    arrest_real_t v_l_est;                   /**< v_L^e for the period being driven */
    arrest_real_t d_post_prev;               /**< previous posterior distance d^e[n-1], m */
    arrest_real_t theta_post_prev;           /**< previous posterior bearing, before the rotation tweak, rad */
    arrest_real_t turn_cmd_prev;             /**< turn commanded last period, rad */
    arrest_real_t turn_done;                 /**< turn actually made, rad (arrest_tracker_set_turn) */
    uint8_t turn_done_set;                   /**< 1 if turn_done overrides turn_cmd_prev */
    arrest_real_t d_hist[ARREST_MPC_MAX_K];  /**< last posterior distances (Multipath Angle Correction) */
    uint32_t period;                         /**< periods stepped so far */
    uint8_t initialised;                     /**< 1 once a first observation set the state */
    uint8_t obstacle_run;                    /**< consecutive periods with the obstacle flag */
    uint8_t since_random;                    /**< periods since the last randomised one (saturates) */
    uint8_t hist_n;                          /**< valid entries of d_hist */
    uint8_t reject_run;                      /**< periods since the last used observation
                                                  (gate; saturates) */
    arrest_real_t vl_xy[2];                  /**< the Leader's velocity in R_F[n-1] before the
                                                  turn, m/s (motion_comp, gate) */
    arrest_motion_t motion;                  /**< this period's predicted relative motion
                                                  (motion_comp, gate) */
    arrest_rng_t rng;
    arrest_aoa_work_t aoa_work;              /**< workspace of the fast AoA estimator */
    arrest_follow_t follow;                  /**< following behaviour (cfg.follow) */
} arrest_tracker_t;

/** Result flags. */
#define ARREST_TRK_INIT 0x01u         /**< this period initialised the state from the observation */
#define ARREST_TRK_PREDICT_ONLY 0x02u /**< no usable observation: prediction only (see obs_err) */
#define ARREST_TRK_NO_STATE 0x04u     /**< no state yet (no observation ever): command is stop */
#define ARREST_TRK_EXTERNAL 0x08u     /**< the observation came from another sensing modality */
#define ARREST_TRK_CLAMP_LOW 0x10u    /**< speed command limited to 0 (backwards only in hold) */
#define ARREST_TRK_CLAMP_HIGH 0x20u   /**< speed command limited to v_F^max */
#define ARREST_TRK_RANDOMISED 0x40u   /**< Multipath Angle Correction chose a random heading */
#define ARREST_TRK_MODE_SHIFT 8       /**< bits 8-10 of the flags: the arrest_mode_t of the period, so
                                           that every output of the flags carries it */
#define ARREST_TRK_MODE_MASK 0x700u   /**< (flags & MASK) >> SHIFT is the mode */
#define ARREST_TRK_GATED 0x80u        /**< the observation (reported) failed the innovation gate and
                                           was not used: predict-only, obs_err stays ARREST_OK */
#define ARREST_TRK_REINIT 0x800u      /**< the state was re-initialised after gated periods */
#define ARREST_TRK_COMPENSATED 0x1000u /**< the sweep was referred to one instant (motion_comp) */
#define ARREST_TRK_FLOOR 0x2000u      /**< bins at the floor code were dropped (drop_codes) */
#define ARREST_TRK_SATURATED 0x4000u  /**< most bins saturated: no distance (drop_codes) */

/** Everything one period computed. Angles in degrees, counter-clockwise positive, in R_F[n]. */
typedef struct {
    uint32_t period;            /**< period index n (0 for the first call) */
    uint32_t flags;             /**< ARREST_TRK_* */
    arrest_err_t obs_err;       /**< ARREST_OK if an observation was made (used unless GATED) */
    arrest_aoa_result_t aoa;    /**< angle estimate and quality (sweep input only) */
    arrest_real_t p_mean_dbm;   /**< power used for the distance observation, dBm */
    arrest_real_t d_obs_m;      /**< d^m[n] */
    arrest_real_t aoa_obs_deg;  /**< theta^m[n] */
    arrest_real_t d_e_m;        /**< d^e[n] the speed observation used */
    arrest_speed_obs_t speed;   /**< v_rel^m[n], v_L^e[n+1] ... */
    arrest_real_t x_prior[3];   /**< S^-[n]: d (m), v_rel (m/s), theta (deg) */
    arrest_real_t x_post[3];    /**< S^[n] before the rotation tweak: d (m), v_rel (m/s), theta (deg) */
    arrest_real_t v_l_est_mps;  /**< v_L^e[n+1] */
    arrest_real_t v_rel_est_mps;/**< v_rel^e[n+1] = v_rel^e[n] + u_2 */
    arrest_real_t turn_deg;     /**< command: rotate the chassis by this, degrees */
    arrest_real_t v_f_cmd_mps;  /**< command: then drive forward at this speed, m/s, [0, v_F^max] */
    arrest_real_t duration_s;   /**< ... for this long (delta t), s */
    uint32_t mode;              /**< arrest_mode_t of this period (always ARREST_MODE_TRACK without
                                     cfg.follow) */
    arrest_real_t v_l_var;      /**< variance of the filtered v_L^e, (m/s)^2 (0 without cfg.follow) */
    arrest_real_t blend_w;      /**< Blended: weight of Pragmatic in [0, 1] (else 0 or 1) */
    arrest_real_t nis;          /**< normalised innovation squared of the gate (0 if not gated) */
    arrest_real_t t_obs_s;      /**< reference instant of the sweep, s before the decision (0:
                                     the decision instant) */
    uint16_t n_dropped;         /**< bins dropped at the floor code */
    uint16_t n_moved;           /**< bins the motion compensation moved */
} arrest_tracker_result_t;

/**
 * @brief Defaults for a strategy: the compiled-in gains, their design's dt and v_F^max, weighted
 *        AoA with sum of squares, plain distance, Multipath Angle Correction off (k 3, spacing 5,
 *        eps 0.2 m), seed 1, and placeholder channel parameters P_ref = -40 dBm, eta = 2,
 *        d_ref = 1 m that a user must calibrate (arrest_eta_initial / arrest_eta_pairwise).
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_PARAM (unknown strategy; cfg zeroed)
 */
arrest_err_t arrest_tracker_config_default(arrest_tracker_config_t *cfg, arrest_strategy_t strategy);

/**
 * @brief The paper's tracker: arrest_tracker_config_default() without the extensions beyond
 *        the paper: no following behaviour (stand-off 0, follow 0), no motion compensation, no
 *        innovation gate, no floor-code handling, and the library's wide limits
 *        (ARREST_V_LIMIT_MPS, ARREST_D_LIMIT_M). It reproduces the paper's equations exactly.
 * @return as arrest_tracker_config_default(); ARREST_ERR_PARAM for Blended (not in the paper)
 */
arrest_err_t arrest_tracker_config_paper(arrest_tracker_config_t *cfg, arrest_strategy_t strategy);

/**
 * @brief Initialise a tracker.
 * @param[out] trk     the tracker (zeroed on error)
 * @param[in]  cfg     configuration, copied
 * @param[in]  pattern the antenna pattern; must outlive the tracker
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_NONFINITE, ARREST_ERR_PARAM (dt or v_F^max <= 0,
 *         unknown strategy/method/metric, mpc_k outside 1..ARREST_MPC_MAX_K, gains designed for
 *         another dt, eta or d_ref <= 0)
 */
arrest_err_t arrest_tracker_init(arrest_tracker_t *trk, const arrest_tracker_config_t *cfg,
                                 const arrest_pattern_t *pattern);

/**
 * @brief One decision period from a closed sweep.
 * @param[in,out] trk      the tracker
 * @param[in]     sweep    the sweep of this period (NULL: no observation, predict only)
 * @param[in]     v_f_mps  the TrackBot's own speed over the last period, v_F[n], m/s (what it
 *                         actually drove: 0 if an obstacle stopped it); the prior uses it
 * @param[in]     obstacle 1 if the TrackBot hit an obstacle during the last period
 * @param[out]    res      the result
 * @return ARREST_OK (including predict-only periods: see res->flags and res->obs_err; a distance
 *         observation above ARREST_D_LIMIT_M makes the period predict-only with ARREST_ERR_RANGE);
 *         ARREST_ERR_NULL; ARREST_ERR_NONFINITE (v_f_mps not finite) or ARREST_ERR_RANGE
 *         (|v_f_mps| > ARREST_V_LIMIT_MPS): then the state is unchanged and res holds a stop
 *         command
 */
arrest_err_t arrest_tracker_step(arrest_tracker_t *trk, const arrest_sweep_t *sweep,
                                 arrest_real_t v_f_mps, int obstacle, arrest_tracker_result_t *res);

/**
 * @brief One decision period from a sweep that may be rewritten: as arrest_tracker_step(), and
 *        with cfg.drop_codes the bins at the floor code are removed from the sweep, with
 *        cfg.motion_comp and a timing the sweep is referred to its mid-time by the predicted motion
 *        of both robots (docs/model.md, "Motion during the scan") and the observation moved to the
 *        decision instant. The sweep holds the rewritten sweep afterwards.
 * @param[in] timing when each bin was sampled (NULL: at the decision instant, a snapshot)
 * @return as arrest_tracker_step(); ARREST_ERR_PARAM for an invalid timing
 */
arrest_err_t arrest_tracker_step_timed(arrest_tracker_t *trk, arrest_sweep_t *sweep,
                                       const arrest_sweep_timing_t *timing, arrest_real_t v_f_mps,
                                       int obstacle, arrest_tracker_result_t *res);

/**
 * @brief Tell the tracker the chassis rotation the TrackBot actually made after the last command,
 *        when it differs from the commanded turn (a replayed trace of a robot that did not follow
 *        this tracker, a turn cut short). Applies to the next step only. Without this call the
 *        tracker assumes the commanded turn was made.
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_NONFINITE
 */
arrest_err_t arrest_tracker_set_turn(arrest_tracker_t *trk, arrest_real_t turn_deg);

/**
 * @brief One decision period from an external (d, theta) observation (another sensing modality,
 *        Section X-B). An invalid observation (non-finite, d <= 0 or > ARREST_D_LIMIT_M, angle
 *        outside [-180, 180)) makes the period predict-only with res->obs_err set.
 * @return as arrest_tracker_step()
 */
arrest_err_t arrest_tracker_step_obs(arrest_tracker_t *trk, arrest_real_t d_m, arrest_real_t aoa_deg,
                                     arrest_real_t v_f_mps, int obstacle,
                                     arrest_tracker_result_t *res);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_TRACKER_H */
