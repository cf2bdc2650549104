/*
 * One decision period: CANE -> CAST -> command (Sections IV-A, V, VII-B, IX-E).
 */
#include "arrest/tracker.h"

#include <stddef.h>
#include <string.h>

#include "../core/mathx.h"
#include "observe.h"
#include "follow.h"
#include "extensions.h"

static int strategy_known(arrest_strategy_t s)
{
    return s == ARREST_STRATEGY_OPTIMISTIC || s == ARREST_STRATEGY_PRAGMATIC ||
           s == ARREST_STRATEGY_BASELINE || s == ARREST_STRATEGY_BLENDED;
}

/* docs/model.md, "Following behaviour": the defaults and why. The real ones lie contiguously
 * from lost_decay to vl_persist (checked below), so one copy sets them (the estimator's flash). */
static const arrest_real_t follow_real_defaults[] = {
    ARREST_R(0.5),   /* lost_decay */
    ARREST_R(60.0),  /* search_turn_deg */
    ARREST_R(0.3),   /* hold_tol_m */
    ARREST_R(20.0),  /* hold_band_deg */
    ARREST_R(0.2),   /* static_on_mps */
    ARREST_R(0.4),   /* static_off_mps */
    ARREST_R(45.0),  /* poor_turn_deg */
    ARREST_R(0.2),   /* poor_contrast */
    ARREST_R(0.1),   /* poor_margin */
    ARREST_R(0.7),   /* vl_alpha */
    ARREST_R(0.409), /* vl_beta: Kalata's optimal pair, 2 (2 - alpha) - 4 sqrt(1 - alpha) */
    ARREST_R(0.8)    /* vl_persist */
};
typedef char follow_defaults_contiguous[(offsetof(arrest_tracker_config_t, vl_persist) -
                                         offsetof(arrest_tracker_config_t, lost_decay) ==
                                         sizeof(follow_real_defaults) - sizeof(arrest_real_t))
                                            ? 1 : -1];

static void follow_defaults(arrest_tracker_config_t *cfg)
{
    cfg->lost_k1 = 2;
    cfg->lost_k2 = 5;
    cfg->lost_k3 = 10;
    memcpy(&cfg->lost_decay, follow_real_defaults, sizeof(follow_real_defaults));
    cfg->stop_safe = 1;
    cfg->reverse = 1;
}

/* The configuration's real parameters that must be finite, by offset (one loop, not one call
 * site each: the estimator's flash budget) */
#define CFG_OFF(m) (uint16_t)offsetof(arrest_tracker_config_t, m)
static const uint16_t finite_off[] = {
    CFG_OFF(dt_s), CFG_OFF(v_f_max_mps), CFG_OFF(mpc_eps_m), CFG_OFF(pathloss.p_ref_dbm),
    CFG_OFF(pathloss.eta), CFG_OFF(pathloss.d_ref_m), CFG_OFF(gate_chi2), CFG_OFF(sigma_p_db),
    CFG_OFF(sigma_aoa_deg), CFG_OFF(v_l_max_mps), CFG_OFF(v_f_limit_x), CFG_OFF(standoff_m),
    CFG_OFF(lost_decay), CFG_OFF(search_turn_deg), CFG_OFF(hold_tol_m), CFG_OFF(hold_band_deg),
    CFG_OFF(static_on_mps), CFG_OFF(static_off_mps), CFG_OFF(poor_turn_deg),
    CFG_OFF(poor_contrast), CFG_OFF(poor_margin), CFG_OFF(vl_alpha), CFG_OFF(vl_beta),
    CFG_OFF(vl_persist)
};

static int config_finite(const arrest_tracker_config_t *c)
{
    uint32_t i;
    for (i = 0; i < sizeof(finite_off) / sizeof(finite_off[0]); i++) {
        if (!arrest_isfinite(*(const arrest_real_t *)(const void *)((const char *)c +
                                                                    finite_off[i]))) {
            return 0;
        }
    }
    return 1;
}

/* The following behaviour's parameters in their ranges (finite: config_finite). */
static arrest_err_t follow_check(const arrest_tracker_config_t *c)
{
    if (c->standoff_m < ARREST_R(0.0) || c->standoff_m > ARREST_R(ARREST_D_LIMIT_M)) {
        return ARREST_ERR_PARAM;
    }
    if (!c->follow) {
        return ARREST_OK;
    }
    if (c->lost_k1 < 1 || c->lost_k2 < c->lost_k1 || c->lost_k3 < c->lost_k2 ||
        c->lost_decay < ARREST_R(0.0) || c->lost_decay > ARREST_R(0.5) ||
        RFABS(c->search_turn_deg) > ARREST_R(180.0) || c->hold_tol_m < ARREST_R(0.0) ||
        c->hold_band_deg < ARREST_R(0.0) || c->hold_band_deg > ARREST_R(180.0) ||
        c->static_on_mps < ARREST_R(0.0) || c->static_off_mps < c->static_on_mps ||
        c->poor_turn_deg <= ARREST_R(0.0) || c->poor_turn_deg > ARREST_R(180.0) ||
        !(c->vl_alpha > ARREST_R(0.0) && c->vl_alpha < ARREST_R(1.0)) ||
        !(c->vl_beta > ARREST_R(0.0) && c->vl_beta < ARREST_R(2.0) * c->vl_alpha) ||
        !(c->vl_persist > ARREST_R(0.0) && c->vl_persist <= ARREST_R(1.0))) {
        return ARREST_ERR_PARAM;
    }
    return ARREST_OK;
}

arrest_err_t arrest_tracker_config_default(arrest_tracker_config_t *cfg, arrest_strategy_t strategy)
{
    static const arrest_aoa_config_t aoa = ARREST_AOA_CONFIG_INIT;
    arrest_gains_t g;
    arrest_err_t err;
    if (cfg == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(cfg, 0, sizeof(*cfg));
    if (!strategy_known(strategy)) {
        return ARREST_ERR_PARAM;
    }
    /* Baseline needs no gains; it still takes the design's dt and v_F^max. Blended runs with the
     * Pragmatic design (docs/model.md, "Blended strategy") */
    err = arrest_gains_builtin(strategy == ARREST_STRATEGY_BASELINE ? ARREST_STRATEGY_OPTIMISTIC
                              : strategy == ARREST_STRATEGY_BLENDED ? ARREST_STRATEGY_PRAGMATIC
                                                                    : strategy,
                               &g);
    if (err != ARREST_OK) {
        return err;
    }
    cfg->strategy = strategy;
    cfg->aoa = aoa;
    cfg->pathloss.p_ref_dbm = ARREST_R(-40.0);
    cfg->pathloss.eta = ARREST_R(2.0);
    cfg->pathloss.d_ref_m = ARREST_R(ARREST_D_REF_M);
    cfg->compensate_distance = 0;
    cfg->mpc_enable = 0;
    cfg->mpc_k = 3;
    cfg->mpc_spacing = 5;
    cfg->mpc_eps_m = ARREST_R(0.2);
    cfg->dt_s = g.dt_s;
    cfg->v_f_max_mps = g.v_f_max_mps;
    cfg->gains = g;
    cfg->seed = 1u;
    follow_defaults(cfg);
    arrest_tracker_extensions(cfg, 1);
    cfg->reinit_after = 3;
    cfg->gate_chi2 = ARREST_R(10.828); /* chi^2 quantile 0.999, 1 degree of freedom */
    cfg->sigma_p_db = ARREST_R(3.0);
    cfg->sigma_aoa_deg = ARREST_R(0.0); /* the bearing is not gated (docs/model.md) */
    cfg->v_l_max_mps = g.v_l_max_mps;
    cfg->rssi_floor_dbm = ARREST_RSSI_MIN_DBM;
    cfg->rssi_sat_dbm = ARREST_RSSI_MAX_DBM;
    return ARREST_OK;
}

arrest_err_t arrest_tracker_init(arrest_tracker_t *trk, const arrest_tracker_config_t *cfg,
                                 const arrest_pattern_t *pattern)
{
    const arrest_tracker_config_t *c = cfg;
    arrest_err_t err;
    uint32_t i;
    uint32_t j;
    if (trk == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(trk, 0, sizeof(*trk));
    if (cfg == NULL || pattern == NULL) {
        return ARREST_ERR_NULL;
    }
    if (!config_finite(c)) {
        return ARREST_ERR_NONFINITE;
    }
    if ((c->v_f_limit_x != ARREST_R(0.0) && !(c->v_f_limit_x >= ARREST_R(1.0))) ||
        (c->gate && (!(c->gate_chi2 > ARREST_R(0.0)) || !(c->sigma_p_db > ARREST_R(0.0)) ||
                     !(c->sigma_aoa_deg >= ARREST_R(0.0)) || !(c->v_l_max_mps > ARREST_R(0.0)) ||
                     c->reinit_after < 1))) {
        return ARREST_ERR_PARAM;
    }
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            if (!arrest_isfinite(c->gains.K[i][j]) || !arrest_isfinite(c->gains.L[i][j])) {
                return ARREST_ERR_NONFINITE;
            }
        }
    }
    if (c->dt_s <= ARREST_R(0.0) || c->v_f_max_mps <= ARREST_R(0.0) ||
        c->pathloss.eta <= ARREST_R(0.0) || c->pathloss.d_ref_m <= ARREST_R(0.0) ||
        c->mpc_eps_m < ARREST_R(0.0) || c->mpc_k < 1 || c->mpc_k > ARREST_MPC_MAX_K) {
        return ARREST_ERR_PARAM;
    }
    if (!strategy_known(c->strategy)) {
        return ARREST_ERR_PARAM;
    }
    err = follow_check(c);
    if (err != ARREST_OK) {
        return err;
    }
    if ((c->aoa.method != ARREST_AOA_BASIC && c->aoa.method != ARREST_AOA_CLUSTER &&
         c->aoa.method != ARREST_AOA_WEIGHTED) ||
        (c->aoa.metric != ARREST_METRIC_L2SQ && c->aoa.metric != ARREST_METRIC_L1)) {
        return ARREST_ERR_PARAM;
    }
    /* K and L depend on dt through A and B: gains of another design would be silently wrong */
    if (c->strategy != ARREST_STRATEGY_BASELINE &&
        RFABS(c->gains.dt_s - c->dt_s) > ARREST_R(1e-5) * c->dt_s) {
        return ARREST_ERR_PARAM;
    }
    trk->cfg = *c;
    trk->pattern = pattern;
    trk->since_random = UINT8_MAX;
    arrest_rng_seed(&trk->rng, c->seed);
    return arrest_lqg_init(&trk->lqg, c->dt_s, NULL);
}

/* CANE: observations from a sweep. Returns ARREST_OK or the reason there is none. */
static arrest_err_t observe_sweep(arrest_tracker_t *trk, const arrest_sweep_t *sweep,
                                  arrest_tracker_result_t *res)
{
    arrest_aoa_config_t acfg = trk->cfg.aoa;
    arrest_err_t err;
    if (sweep == NULL) {
        return ARREST_ERR_EMPTY;
    }
    if (trk->cfg.strategy == ARREST_STRATEGY_BASELINE) {
        acfg.method = ARREST_AOA_BASIC; /* Section VII-B: basic correlation only */
    }
    err = arrest_aoa_estimate_ws(sweep, trk->pattern, &acfg, &trk->aoa_work, &res->aoa);
    if (err != ARREST_OK) {
        return err;
    }
    err = arrest_distance_observe(&trk->cfg.pathloss, sweep,
                                  trk->cfg.compensate_distance ? trk->pattern : NULL,
                                  res->aoa.aoa_deg, &res->d_obs_m, &res->p_mean_dbm);
    if (err != ARREST_OK) {
        return err;
    }
    if (!(res->d_obs_m <= ARREST_R(ARREST_D_LIMIT_M))) {
        return ARREST_ERR_RANGE; /* e.g. an absurd calibration: not a distance to act on */
    }
    res->aoa_obs_deg = res->aoa.aoa_deg;
    return ARREST_OK;
}

static arrest_real_t clamp_speed(const arrest_tracker_t *trk, arrest_real_t v, uint32_t *flags)
{
    if (v < ARREST_R(0.0)) {
        *flags |= ARREST_TRK_CLAMP_LOW;
        return ARREST_R(0.0);
    }
    if (v > trk->cfg.v_f_max_mps) {
        *flags |= ARREST_TRK_CLAMP_HIGH;
        return trk->cfg.v_f_max_mps;
    }
    return v;
}

/* Section IX-E, Multipath Angle Correction: after k consecutive obstacle periods, or k periods over
 * which the estimated distance moved less than eps, turn to a uniformly random heading for one
 * period, with at least mpc_spacing ordinary periods between two randomised ones. */
static void multipath_correction(arrest_tracker_t *trk, int obstacle, arrest_tracker_result_t *res)
{
    const arrest_tracker_config_t *c = &trk->cfg;
    uint32_t i;
    int stuck = 0;
    if (!obstacle) {
        trk->obstacle_run = 0;
    } else if (trk->obstacle_run < UINT8_MAX) {
        trk->obstacle_run++;
    }
    if (trk->since_random < UINT8_MAX) {
        trk->since_random++;
    }
    /* history of the last k posterior distances, newest last */
    if (trk->hist_n == c->mpc_k) {
        for (i = 1; i < c->mpc_k; i++) {
            trk->d_hist[i - 1] = trk->d_hist[i];
        }
        trk->hist_n--;
    }
    trk->d_hist[trk->hist_n++] = trk->lqg.x[ARREST_S_D];
    if (trk->hist_n == c->mpc_k && c->mpc_k > 1) {
        arrest_real_t lo = trk->d_hist[0];
        arrest_real_t hi = trk->d_hist[0];
        for (i = 1; i < c->mpc_k; i++) {
            lo = (trk->d_hist[i] < lo) ? trk->d_hist[i] : lo;
            hi = (trk->d_hist[i] > hi) ? trk->d_hist[i] : hi;
        }
        stuck = (hi - lo) < c->mpc_eps_m;
    }
    if ((trk->obstacle_run >= c->mpc_k || stuck) && trk->since_random > c->mpc_spacing) {
        arrest_real_t turn = arrest_rng_uniform(&trk->rng) * ARREST_R(360.0) - ARREST_R(180.0);
        res->turn_deg = turn;
        res->flags |= ARREST_TRK_RANDOMISED;
        /* the next prior puts the Leader at theta^ - turn from the new heading (step_lqg) */
        trk->since_random = 0;
        trk->obstacle_run = 0;
        trk->hist_n = 0;
    }
}

static void result_state(arrest_real_t *dst, const arrest_real_t *x)
{
    dst[0] = x[0];
    dst[1] = x[1];
    dst[2] = arrest_rad2deg(x[2]);
}

/* CAST for the Baseline of Section VII-B: no filter, turn to the observation, v = min(v_F^max, d/dt). */
static void step_baseline(arrest_tracker_t *trk, arrest_err_t obs_err, arrest_tracker_result_t *res)
{
    if (obs_err != ARREST_OK) {
        res->flags |= ARREST_TRK_PREDICT_ONLY | (trk->initialised ? 0u : ARREST_TRK_NO_STATE);
        return; /* stop: no estimate to act on */
    }
    if (!trk->initialised) {
        res->flags |= ARREST_TRK_INIT;
        trk->initialised = 1;
    }
    trk->lqg.x[ARREST_S_D] = res->d_obs_m;
    trk->lqg.x[ARREST_S_V] = ARREST_R(0.0);
    trk->lqg.x[ARREST_S_THETA] = arrest_deg2rad(res->aoa_obs_deg);
    result_state(res->x_prior, trk->lqg.x);
    result_state(res->x_post, trk->lqg.x);
    res->turn_deg = res->aoa_obs_deg;
    trk->lqg.x[ARREST_S_THETA] = ARREST_R(0.0);
    trk->turn_cmd_prev = arrest_deg2rad(res->turn_deg);
    res->v_f_cmd_mps =
        clamp_speed(trk, (res->d_obs_m - trk->cfg.standoff_m) / trk->cfg.dt_s, &res->flags);
    res->v_rel_est_mps = res->v_f_cmd_mps;
}

/* The speed observation of eq. (12) or (13) (both, weighted by w, for Blended) and v_L^e[n+1]. */
static void observe_speed(arrest_tracker_t *trk, arrest_real_t th, arrest_real_t alpha,
                          arrest_real_t v_f, arrest_tracker_result_t *res)
{
    const arrest_tracker_config_t *c = &trk->cfg;
    arrest_speed_obs_t opt;
    arrest_real_t w = c->strategy == ARREST_STRATEGY_PRAGMATIC ? ARREST_R(1.0) : ARREST_R(0.0);
    if (c->strategy == ARREST_STRATEGY_BLENDED) {
        w = arrest_follow_weight(&trk->follow, c);
    }
    res->blend_w = w;
    if (c->strategy != ARREST_STRATEGY_PRAGMATIC) {
        /* eq. (12) with d^e[n], v_rel^e[n] the LQG prior for period n */
        res->d_e_m = trk->lqg.x[ARREST_S_D];
        (void)arrest_speed_optimistic(res->d_obs_m, th, res->d_e_m, trk->lqg.x[ARREST_S_V],
                                      c->dt_s, &opt);
        res->speed = opt;
    }
    if (c->strategy != ARREST_STRATEGY_OPTIMISTIC) {
        /* eq. (13) with d^e[n] = the Leader's last estimated position seen from where the
         * TrackBot now is: it turned to face it, then drove v_F[n] * dt towards it */
        res->d_e_m = trk->d_post_prev * RCOS(alpha) - c->dt_s * v_f;
        (void)arrest_speed_pragmatic_xy(res->d_obs_m, th, res->d_e_m,
                                        trk->d_post_prev * RSIN(alpha), v_f, c->dt_s, &res->speed);
    }
    if (c->strategy == ARREST_STRATEGY_BLENDED) {
        res->speed.v_rel_mps = opt.v_rel_mps + w * (res->speed.v_rel_mps - opt.v_rel_mps);
        res->speed.v_l_next_mps *= w;
    }
}

/* The first observation, or the first after the Leader was lost for k2 periods or more:
 * S^ = (d^m, 0, theta^m), v_L^e = 0 */
static void start_state(arrest_tracker_t *trk, arrest_tracker_result_t *res)
{
    arrest_real_t x0[3];
    x0[0] = res->d_obs_m;
    x0[1] = ARREST_R(0.0);
    x0[2] = arrest_deg2rad(res->aoa_obs_deg);
    (void)arrest_lqg_init(&trk->lqg, trk->cfg.dt_s, x0);
    trk->v_l_est = ARREST_R(0.0);
    trk->initialised = 1;
    trk->reject_run = 0;
    trk->vl_xy[0] = ARREST_R(0.0);
    trk->vl_xy[1] = ARREST_R(0.0);
    res->flags |= ARREST_TRK_INIT;
    result_state(res->x_prior, trk->lqg.x);
    if (trk->cfg.follow) {
        arrest_follow_start(&trk->follow, x0[0], x0[2]);
    }
}

/* Prior and posterior of a period after the first. */
static void estimate(arrest_tracker_t *trk, arrest_err_t obs_err, arrest_real_t v_f,
                     arrest_tracker_result_t *res)
{
    const arrest_tracker_config_t *c = &trk->cfg;
    arrest_lqg_t *q = &trk->lqg;
    /* The prior from the motion actually made: after turning, the last estimate lies at
     * alpha = theta^[n-1] - turn from the heading (0 when the commanded turn was made), and
     * the TrackBot drove v_F[n] along it. With the command executed this is exactly
     * S^- = A S^ + B U of eq. (4); docs/model.md, "Prior". */
    arrest_real_t turn_done = trk->turn_done_set ? trk->turn_done : trk->turn_cmd_prev;
    arrest_real_t alpha = arrest_wrap_rad(trk->theta_post_prev - turn_done);
    arrest_real_t v_along = v_f * RCOS(alpha);
    arrest_real_t obs[3];
    q->x[ARREST_S_THETA] = alpha;
    q->u[ARREST_S_THETA] = ARREST_R(0.0);
    q->u[ARREST_S_V] = v_along - trk->v_l_est - q->x[ARREST_S_V];
    (void)arrest_lqg_predict(q);
    result_state(res->x_prior, q->x);
    if (c->follow) {
        arrest_follow_predict(&trk->follow, turn_done, v_f, c->dt_s);
    }
    if (obs_err != ARREST_OK) {
        res->flags |= ARREST_TRK_PREDICT_ONLY;
        return;
    }
    obs[2] = arrest_deg2rad(res->aoa_obs_deg);
    if (c->follow) {
        const arrest_aoa_result_t *aoa = (res->flags & ARREST_TRK_EXTERNAL) ? NULL : &res->aoa;
        obs[2] = arrest_follow_bearing(&trk->follow, c, aoa, obs[2], q->x[ARREST_S_THETA],
                                       q->x[ARREST_S_D]);
        arrest_follow_update(&trk->follow, c, res->d_obs_m, obs[2]);
    }
    observe_speed(trk, obs[2], alpha, v_f, res);
    obs[0] = res->d_obs_m;
    obs[1] = res->speed.v_rel_mps;
    if (arrest_lqg_update(q, &c->gains, obs) != ARREST_OK) {
        res->flags |= ARREST_TRK_PREDICT_ONLY;
        res->obs_err = ARREST_ERR_NONFINITE;
        return;
    }
    trk->v_l_est = res->speed.v_l_next_mps;
    if (c->gate) {
        /* plausibility: no Leader faster than the design's v_L^max */
        arrest_real_t vl = trk->v_l_est;
        vl = vl > c->v_l_max_mps ? c->v_l_max_mps : vl;
        trk->v_l_est = vl < -c->v_l_max_mps ? -c->v_l_max_mps : vl;
    }
    if (c->follow && c->strategy != ARREST_STRATEGY_OPTIMISTIC) {
        /* the filtered v_L^e replaces the raw one of eq. (13) (Blended: weighted) */
        arrest_real_t v_los;
        arrest_follow_vl(&trk->follow, c, &v_los, &res->v_l_var);
        /* the velocity of the period ahead: a manoeuvring Leader keeps vl_persist of it */
        v_los *= c->vl_persist;
        trk->v_l_est = c->strategy == ARREST_STRATEGY_BLENDED ? res->blend_w * v_los : v_los;
    }
}

/* Periods since the last used observation (the gate's widening and its re-initialisation). */
static void gate_count(arrest_tracker_t *trk, const arrest_tracker_result_t *res)
{
    if ((res->flags & ARREST_TRK_PREDICT_ONLY) == 0) {
        trk->reject_run = 0;
    } else if (trk->reject_run < UINT8_MAX) {
        trk->reject_run++;
    }
}

/* CAST for Optimistic, Pragmatic and Blended. verdict: arrest_observe_gate()'s
 * (ARREST_OBSERVE_USE when the gate is off). */
static void step_lqg(arrest_tracker_t *trk, arrest_err_t obs_err, int verdict, arrest_real_t v_f,
                     arrest_tracker_result_t *res)
{
    const arrest_tracker_config_t *c = &trk->cfg;
    arrest_lqg_t *q = &trk->lqg;
    arrest_real_t turn;
    arrest_real_t v_cmd;
    int restart = c->follow && trk->follow.misses >= c->lost_k2;

    if (!trk->initialised || (restart && obs_err == ARREST_OK)) {
        if (obs_err != ARREST_OK) {
            res->flags |= ARREST_TRK_PREDICT_ONLY | ARREST_TRK_NO_STATE;
            return;
        }
        start_state(trk, res);
    } else if (verdict == ARREST_OBSERVE_REINIT) {
        /* reinit_after periods without a used observation: the prior is no longer trusted */
        start_state(trk, res);
        res->flags |= ARREST_TRK_REINIT;
    } else if (verdict == ARREST_OBSERVE_GATED) {
        res->flags |= ARREST_TRK_GATED;
        estimate(trk, ARREST_ERR_RANGE, v_f, res);
    } else {
        estimate(trk, obs_err, v_f, res);
    }
    if (c->gate) {
        gate_count(trk, res);
    }
    if (c->follow) {
        arrest_follow_count(&trk->follow, c, (res->flags & ARREST_TRK_PREDICT_ONLY) == 0);
    }
    result_state(res->x_post, q->x);
    trk->d_post_prev = q->x[ARREST_S_D];
    trk->theta_post_prev = q->x[ARREST_S_THETA];

    /* rotation tweak (Section IV-A): turn by theta^, set theta^ = 0, then the LQR on d - d* */
    (void)arrest_lqg_rotate(q, &turn);
    q->x[ARREST_S_D] -= c->standoff_m;
    (void)arrest_lqg_control(q, &c->gains);
    q->x[ARREST_S_D] += c->standoff_m;

    /* strategic speed controller: v_F[n+1] = v_L^e[n+1] + v_rel^e[n+1], v_rel^e[n+1] = v_rel^e + u_2 */
    res->v_l_est_mps = trk->v_l_est;
    res->v_rel_est_mps = q->x[ARREST_S_V] + q->u[ARREST_S_V];
    v_cmd = clamp_speed(trk, trk->v_l_est + res->v_rel_est_mps, &res->flags);
    if (c->follow) {
        /* an observation of t_obs < 0 (mid-scan) was carried to now at the Leader's present
         * velocity, v_L^e / vl_persist: the Leader is that much nearer if it stopped then */
        arrest_real_t lead = trk->v_l_est > ARREST_R(0.0) && res->t_obs_s < ARREST_R(0.0)
                                 ? -trk->v_l_est / c->vl_persist * res->t_obs_s : ARREST_R(0.0);
        res->mode = arrest_follow_command(&trk->follow, c, trk->d_post_prev, trk->theta_post_prev,
                                          lead, &turn, &v_cmd);
        res->flags |= res->mode << ARREST_TRK_MODE_SHIFT;
        /* the bearing left after the turn actually commanded */
        q->x[ARREST_S_THETA] = arrest_wrap_rad(trk->theta_post_prev - turn);
    }
    if (res->flags & (ARREST_TRK_CLAMP_LOW | ARREST_TRK_CLAMP_HIGH) || res->mode != 0) {
        /* the robot will move at v_cmd, not at the unconstrained speed; the next prior uses the
         * speed it reports (step_lqg), here we report the relative speed it will have */
        res->v_rel_est_mps = v_cmd - trk->v_l_est;
    }
    trk->turn_cmd_prev = turn;
    res->turn_deg = arrest_rad2deg(turn);
    res->v_f_cmd_mps = v_cmd;
}

/* The observation of this period: external, from a sweep, or from a sweep the extensions
 * rewrite (m: the predicted motion they used). */
static arrest_err_t observe(arrest_tracker_t *trk, int external, const arrest_sweep_t *sweep,
                            arrest_sweep_t *wsweep, const arrest_sweep_timing_t *tm,
                            arrest_real_t d_m, arrest_real_t aoa_deg, arrest_real_t v_f,
                            arrest_motion_t *m, arrest_tracker_result_t *res)
{
    arrest_err_t err;
    if (external) {
        res->flags |= ARREST_TRK_EXTERNAL;
        if (!arrest_isfinite(d_m) || !arrest_isfinite(aoa_deg)) {
            return ARREST_ERR_NONFINITE;
        }
        if (d_m <= ARREST_R(0.0) || d_m > ARREST_R(ARREST_D_LIMIT_M) ||
            aoa_deg < ARREST_R(-180.0) || aoa_deg >= ARREST_R(180.0)) {
            return ARREST_ERR_RANGE;
        }
        res->d_obs_m = d_m;
        res->aoa_obs_deg = aoa_deg;
        return ARREST_OK;
    }
    if (wsweep == NULL) {
        return observe_sweep(trk, sweep, res);
    }
    err = arrest_observe_rewrite(trk, wsweep, tm, v_f, m, res);
    return err == ARREST_OK ? observe_sweep(trk, wsweep, res) : err;
}

/* The gate's verdict on a usable observation and, when it is used, the Leader's velocity and the
 * observation at the decision instant (extensions beyond the paper; paper mode: USE, nothing). */
static int extension_verdict(arrest_tracker_t *trk, arrest_err_t obs_err, arrest_real_t v_f,
                             arrest_motion_t *m, arrest_tracker_result_t *res)
{
    const arrest_tracker_config_t *c = &trk->cfg;
    int verdict = ARREST_OBSERVE_USE;
    if ((!c->gate && !c->motion_comp) || !trk->initialised ||
        c->strategy == ARREST_STRATEGY_BASELINE) {
        return verdict;
    }
    if (obs_err != ARREST_OK) {
        arrest_observe_carry(trk);
        return verdict;
    }
    if ((res->flags & ARREST_TRK_COMPENSATED) == 0) {
        arrest_observe_motion(trk, v_f, m); /* the observation is of the decision instant */
    }
    if (c->gate) {
        verdict = arrest_observe_gate(trk, m, res);
    }
    if (verdict == ARREST_OBSERVE_GATED) {
        arrest_observe_carry(trk);
    } else {
        arrest_observe_use(trk, m, v_f, verdict == ARREST_OBSERVE_REINIT, res);
    }
    return verdict;
}

static arrest_err_t step(arrest_tracker_t *trk, int external, const arrest_sweep_t *sweep,
                         arrest_sweep_t *wsweep, const arrest_sweep_timing_t *tm,
                         arrest_real_t d_m, arrest_real_t aoa_deg, arrest_real_t v_f, int obstacle,
                         arrest_tracker_result_t *res)
{
    arrest_err_t obs_err;
    arrest_motion_t *m;
    int verdict;
    if (res == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(res, 0, sizeof(*res));
    if (trk == NULL) {
        return ARREST_ERR_NULL;
    }
    res->period = trk->period;
    res->duration_s = trk->cfg.dt_s;
    if (!arrest_isfinite(v_f) || RFABS(v_f) > ARREST_R(ARREST_V_LIMIT_MPS) ||
        (trk->cfg.v_f_limit_x > ARREST_R(0.0) &&
         RFABS(v_f) > trk->cfg.v_f_limit_x * trk->cfg.v_f_max_mps)) {
        /* not a speed: refuse the period rather than let it overflow the state */
        res->flags = ARREST_TRK_PREDICT_ONLY;
        res->obs_err = arrest_isfinite(v_f) ? ARREST_ERR_RANGE : ARREST_ERR_NONFINITE;
        return res->obs_err;
    }
    m = &trk->motion; /* in the tracker, not on the stack: the AoA's chain is the deepest */
    memset(m, 0, sizeof(*m));
    obs_err = observe(trk, external, sweep, wsweep, tm, d_m, aoa_deg, v_f, m, res);
    if (obs_err != ARREST_OK) {
        /* no observation: report zeros, not half-computed figures */
        res->d_obs_m = ARREST_R(0.0);
        res->aoa_obs_deg = ARREST_R(0.0);
        res->p_mean_dbm = ARREST_R(0.0);
    }
    res->obs_err = obs_err;
    verdict = extension_verdict(trk, obs_err, v_f, m, res);
    if (trk->cfg.strategy == ARREST_STRATEGY_BASELINE) {
        step_baseline(trk, obs_err, res);
    } else {
        step_lqg(trk, obs_err, verdict, v_f, res);
    }
    trk->turn_done_set = 0;
    if (trk->cfg.mpc_enable && trk->initialised) {
        multipath_correction(trk, obstacle, res);
        if (res->flags & ARREST_TRK_RANDOMISED) {
            trk->turn_cmd_prev = arrest_deg2rad(res->turn_deg);
        }
    }
    trk->period++;
    return ARREST_OK;
}

arrest_err_t arrest_tracker_step(arrest_tracker_t *trk, const arrest_sweep_t *sweep,
                                 arrest_real_t v_f_mps, int obstacle, arrest_tracker_result_t *res)
{
    return step(trk, 0, sweep, NULL, NULL, ARREST_R(0.0), ARREST_R(0.0), v_f_mps, obstacle, res);
}

arrest_err_t arrest_tracker_step_timed(arrest_tracker_t *trk, arrest_sweep_t *sweep,
                                       const arrest_sweep_timing_t *timing, arrest_real_t v_f_mps,
                                       int obstacle, arrest_tracker_result_t *res)
{
    if (timing != NULL && (timing->first_bin >= ARREST_SWEEP_BINS ||
                           (timing->dir != 1 && timing->dir != -1) ||
                           !arrest_isfinite(timing->t_first_s) ||
                           !arrest_isfinite(timing->step_s) || timing->step_s < ARREST_R(0.0))) {
        if (res != NULL) {
            memset(res, 0, sizeof(*res));
        }
        return ARREST_ERR_PARAM;
    }
    if (sweep == NULL) {
        return step(trk, 0, NULL, NULL, NULL, ARREST_R(0.0), ARREST_R(0.0), v_f_mps, obstacle,
                    res);
    }
    return step(trk, 0, NULL, sweep, timing, ARREST_R(0.0), ARREST_R(0.0), v_f_mps, obstacle,
                res);
}

arrest_err_t arrest_tracker_step_obs(arrest_tracker_t *trk, arrest_real_t d_m, arrest_real_t aoa_deg,
                                     arrest_real_t v_f_mps, int obstacle,
                                     arrest_tracker_result_t *res)
{
    return step(trk, 1, NULL, NULL, NULL, d_m, aoa_deg, v_f_mps, obstacle, res);
}

arrest_err_t arrest_tracker_set_turn(arrest_tracker_t *trk, arrest_real_t turn_deg)
{
    if (trk == NULL) {
        return ARREST_ERR_NULL;
    }
    if (!arrest_isfinite(turn_deg)) {
        return ARREST_ERR_NONFINITE;
    }
    trk->turn_done = arrest_wrap_rad(arrest_deg2rad(turn_deg));
    trk->turn_done_set = 1;
    return ARREST_OK;
}
