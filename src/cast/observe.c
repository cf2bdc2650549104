/*
 * The tracker's observation side beyond the paper: motion during the scan, the innovation gate,
 * the Leader's velocity (docs/model.md, "Motion during the scan" and "Robust filter").
 */
#include "observe.h"

#include "../core/mathx.h"

/* Predicted distances below this count as it (the sweep's correction, the gate): m */
#define D_MIN_M ARREST_R(0.25)

arrest_real_t arrest_observe_prior_bearing(const arrest_tracker_t *trk)
{
    arrest_real_t turn_done = trk->turn_done_set ? trk->turn_done : trk->turn_cmd_prev;
    return arrest_wrap_rad(trk->theta_post_prev - turn_done);
}

/* The Leader's velocity estimate in the frame after the turn made. */
static void leader_velocity(const arrest_tracker_t *trk, arrest_real_t v[2])
{
    arrest_real_t turn_done = trk->turn_done_set ? trk->turn_done : trk->turn_cmd_prev;
    arrest_real_t c = RCOS(turn_done);
    arrest_real_t sn = RSIN(turn_done);
    v[0] = c * trk->vl_xy[0] + sn * trk->vl_xy[1];
    v[1] = -sn * trk->vl_xy[0] + c * trk->vl_xy[1];
}

void arrest_observe_motion(const arrest_tracker_t *trk, arrest_real_t v_f, arrest_motion_t *m)
{
    arrest_real_t alpha = arrest_observe_prior_bearing(trk);
    arrest_real_t v[2];
    leader_velocity(trk, v);
    m->x_m = trk->d_post_prev * RCOS(alpha);
    m->y_m = trk->d_post_prev * RSIN(alpha);
    m->vx_mps = v[0] - v_f;
    m->vy_mps = v[1];
    m->t0_s = -trk->cfg.dt_s;
}

arrest_err_t arrest_observe_rewrite(arrest_tracker_t *trk, arrest_sweep_t *sw,
                                    const arrest_sweep_timing_t *tm, arrest_real_t v_f,
                                    arrest_motion_t *m, arrest_tracker_result_t *res)
{
    const arrest_tracker_config_t *c = &trk->cfg;
    if (c->drop_codes) {
        uint16_t sat = 0;
        (void)arrest_motion_drop_codes(sw, c->rssi_floor_dbm, c->rssi_sat_dbm, &res->n_dropped,
                                       &sat);
        res->flags |= res->n_dropped > 0 ? ARREST_TRK_FLOOR : 0u;
        if (2u * (uint32_t)sat > (uint32_t)sw->n_valid) {
            res->flags |= ARREST_TRK_SATURATED;
            return ARREST_ERR_RANGE; /* the power is a lower bound only: no distance */
        }
    }
    if (c->motion_comp && tm != NULL && tm->step_s > ARREST_R(0.0) && trk->initialised &&
        c->strategy != ARREST_STRATEGY_BASELINE) {
        arrest_observe_motion(trk, v_f, m);
        res->t_obs_s = arrest_motion_mid_time(tm);
        if (arrest_motion_rewrite(sw, tm, m, c->pathloss.eta, res->t_obs_s, D_MIN_M,
                                  &trk->aoa_work, &res->n_moved) != ARREST_OK) {
            res->t_obs_s = ARREST_R(0.0);
            return ARREST_ERR_NONFINITE;
        }
        res->flags |= ARREST_TRK_COMPENSATED;
    }
    return ARREST_OK;
}

int arrest_observe_gate(const arrest_tracker_t *trk, const arrest_motion_t *m,
                        arrest_tracker_result_t *res)
{
    const arrest_tracker_config_t *c = &trk->cfg;
    arrest_real_t d_pred;
    arrest_real_t b_pred = ARREST_R(0.0);
    /* the prior's position is uncertain by the Leader's possible travel since the last used
     * observation; sigma of ln d from the power's, d = d_ref 10^((P_ref - P) / (10 eta)), once
     * for the observation and once for the estimate it is compared with (sqrt 2) */
    arrest_real_t s_m = c->v_l_max_mps * c->dt_s * (ARREST_R(1.0) + (arrest_real_t)trk->reject_run);
    arrest_real_t s_rho = ARREST_R(0.3256287) * c->sigma_p_db / c->pathloss.eta;
    if (c->sigma_aoa_deg > ARREST_R(0.0)) {
        arrest_motion_at(m, res->t_obs_s, &d_pred, &b_pred);
    } else {
        /* the distance only: no bearing to compute */
        arrest_real_t x = m->x_m + m->vx_mps * (res->t_obs_s - m->t0_s);
        arrest_real_t y = m->y_m + m->vy_mps * (res->t_obs_s - m->t0_s);
        d_pred = RSQRT(x * x + y * y);
    }
    res->nis = arrest_motion_nis(res->d_obs_m, arrest_deg2rad(res->aoa_obs_deg), d_pred, b_pred,
                                 s_rho, arrest_deg2rad(c->sigma_aoa_deg), s_m, D_MIN_M);
    if (res->nis >= ARREST_R(0.0) && res->nis <= c->gate_chi2) {
        return ARREST_OBSERVE_USE;
    }
    return trk->reject_run >= c->reinit_after ? ARREST_OBSERVE_REINIT : ARREST_OBSERVE_GATED;
}

void arrest_observe_use(arrest_tracker_t *trk, arrest_motion_t *m, arrest_real_t v_f, int reinit,
                        arrest_tracker_result_t *res)
{
    const arrest_tracker_config_t *c = &trk->cfg;
    arrest_real_t th = arrest_deg2rad(res->aoa_obs_deg);
    arrest_real_t ox = res->d_obs_m * RCOS(th);
    arrest_real_t oy = res->d_obs_m * RSIN(th);
    arrest_real_t v[2] = { ARREST_R(0.0), ARREST_R(0.0) };
    arrest_real_t x;
    arrest_real_t y;
    arrest_real_t a;
    if (!reinit) {
        /* eq. (M6): the Leader's displacement from its last estimate (at t0) to this observation
         * (at t_obs, seen from where the TrackBot then was), smoothed with gain 1/2, at most
         * v_L^max */
        arrest_real_t span = res->t_obs_s - m->t0_s;
        arrest_real_t n2;
        v[0] = m->vx_mps + v_f; /* the estimate m was made with (arrest_observe_motion) */
        v[1] = m->vy_mps;
        v[0] += ARREST_R(0.5) * ((ox + v_f * span - m->x_m) / span - v[0]);
        v[1] += ARREST_R(0.5) * ((oy - m->y_m) / span - v[1]);
        n2 = v[0] * v[0] + v[1] * v[1];
        if (n2 > c->v_l_max_mps * c->v_l_max_mps) {
            arrest_real_t k = c->v_l_max_mps / RSQRT(n2);
            v[0] *= k;
            v[1] *= k;
        }
    }
    trk->vl_xy[0] = v[0];
    trk->vl_xy[1] = v[1];
    if ((res->flags & ARREST_TRK_COMPENSATED) == 0) {
        return; /* made at the decision instant */
    }
    /* eq. (M4): from t_obs to the decision instant along the updated relative motion */
    x = ox - (v[0] - v_f) * res->t_obs_s;
    y = oy - v[1] * res->t_obs_s;
    a = arrest_wrap_deg(arrest_rad2deg(RATAN2(y, x)));
    res->d_obs_m = RSQRT(x * x + y * y);
    res->d_obs_m = res->d_obs_m < ARREST_R(0.01) ? ARREST_R(0.01) : res->d_obs_m;
    res->aoa_obs_deg = a >= ARREST_R(180.0) ? ARREST_R(-180.0) : a;
}

void arrest_observe_carry(arrest_tracker_t *trk)
{
    arrest_real_t v[2];
    leader_velocity(trk, v);
    trk->vl_xy[0] = v[0];
    trk->vl_xy[1] = v[1];
}
