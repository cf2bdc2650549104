/*
 * Following behaviour (docs/model.md, "Following behaviour"): an extension beyond the paper.
 */
#include "follow.h"

#include <string.h>

#include "../core/mathx.h"

/* Radial uncertainty added to the Leader's reach when limiting the bearing, m */
#define FOLLOW_REACH_SLACK_M ARREST_R(0.5)

void arrest_follow_start(arrest_follow_t *f, arrest_real_t d_m, arrest_real_t th_rad)
{
    uint8_t misses = f->misses;
    memset(f, 0, sizeof(*f));
    f->p[0] = d_m * RCOS(th_rad);
    f->p[1] = d_m * RSIN(th_rad);
    f->have = 1;
    f->misses = misses;
}

void arrest_follow_predict(arrest_follow_t *f, arrest_real_t turn_rad, arrest_real_t v_f,
                           arrest_real_t dt)
{
    arrest_real_t c = RCOS(turn_rad);
    arrest_real_t s = RSIN(turn_rad);
    arrest_real_t x = f->p[0] + f->v[0] * dt;
    arrest_real_t y = f->p[1] + f->v[1] * dt;
    arrest_real_t vx = f->v[0];
    arrest_real_t vy = f->v[1];
    if (!f->have) {
        return;
    }
    /* into the new frame: rotate by -turn, then the TrackBot's own travel along its new x */
    f->p[0] = c * x + s * y - v_f * dt;
    f->p[1] = -s * x + c * y;
    f->v[0] = c * vx + s * vy;
    f->v[1] = -s * vx + c * vy;
    f->th_last = arrest_wrap_rad(f->th_last - turn_rad);
    f->d_hold -= v_f * dt; /* in hold it drives only straight, towards or away */
}

void arrest_follow_update(arrest_follow_t *f, const arrest_tracker_config_t *c, arrest_real_t d_m,
                          arrest_real_t th_rad)
{
    arrest_real_t ix;
    arrest_real_t iy;
    if (!f->have) {
        arrest_follow_start(f, d_m, th_rad);
        return;
    }
    ix = d_m * RCOS(th_rad) - f->p[0];
    iy = d_m * RSIN(th_rad) - f->p[1];
    f->p[0] += c->vl_alpha * ix;
    f->p[1] += c->vl_alpha * iy;
    f->v[0] += c->vl_beta / c->dt_s * ix;
    f->v[1] += c->vl_beta / c->dt_s * iy;
    /* running mean (1/8) of the squared innovation per axis */
    f->inn_var += ARREST_R(0.125) * (ARREST_R(0.5) * (ix * ix + iy * iy) - f->inn_var);
    if (f->hold) {
        /* a static Leader and a still TrackBot: every sweep sees the same distance */
        f->n_hold = f->n_hold < UINT8_MAX ? (uint8_t)(f->n_hold + 1u) : f->n_hold;
        f->d_hold += (d_m - f->d_hold) / (arrest_real_t)f->n_hold;
    }
}

void arrest_follow_vl(const arrest_follow_t *f, const arrest_tracker_config_t *c,
                      arrest_real_t *v_los, arrest_real_t *var)
{
    arrest_real_t r = RSQRT(f->p[0] * f->p[0] + f->p[1] * f->p[1]);
    arrest_real_t a = c->vl_alpha;
    arrest_real_t b = c->vl_beta;
    /* measurement variance from the innovation's, S = sigma^2 / (1 - alpha), and the steady-state
     * velocity variance of the alpha-beta filter, beta (2 alpha - beta) / (2 (1 - alpha)) sigma^2
     * / dt^2 (Kalata), which with S gives beta (2 alpha - beta) / 2 * S / dt^2 */
    *var = b * (ARREST_R(2.0) * a - b) * ARREST_R(0.5) * f->inn_var / (c->dt_s * c->dt_s);
    *v_los = r > ARREST_R(1e-3) ? (f->v[0] * f->p[0] + f->v[1] * f->p[1]) / r : ARREST_R(0.0);
}

arrest_real_t arrest_follow_bearing(arrest_follow_t *f, const arrest_tracker_config_t *c,
                                    const arrest_aoa_result_t *aoa, arrest_real_t th_obs,
                                    arrest_real_t th_prior, arrest_real_t d_prior)
{
    arrest_real_t poor = arrest_deg2rad(c->poor_turn_deg);
    int agree = f->limited && RFABS(arrest_wrap_rad(th_obs - f->th_last)) < poor;
    arrest_real_t lim = ARREST_PI;
    arrest_real_t reach = c->gains.v_l_max_mps * c->dt_s + FOLLOW_REACH_SLACK_M;
    arrest_real_t inn = arrest_wrap_rad(th_obs - th_prior);
    if (d_prior > reach && RFABS(inn) > reach / d_prior) {
        /* the Leader moved at most v_L^max dt since the prior: it is within that reach of it,
         * asin(reach / d) >= reach / d (so nothing to limit below that) */
        arrest_real_t s = reach / d_prior;
        lim = RATAN2(s, RSQRT(ARREST_R(1.0) - s * s));
    }
    if (aoa != NULL && (aoa->contrast < c->poor_contrast || aoa->margin < c->poor_margin)) {
        lim = poor < lim ? poor : lim;
    }
    f->th_last = th_obs;
    f->limited = !agree && RFABS(inn) > lim;
    if (!f->limited) {
        return th_obs;
    }
    return arrest_wrap_rad(th_prior + (inn > ARREST_R(0.0) ? lim : -lim));
}

arrest_real_t arrest_follow_weight(const arrest_follow_t *f, const arrest_tracker_config_t *c)
{
    arrest_real_t sp2 = f->v[0] * f->v[0] + f->v[1] * f->v[1];
    arrest_real_t v_los;
    arrest_real_t var;
    if (!f->have) {
        return ARREST_R(0.0);
    }
    /* z = |v^| / sigma_v (sigma_v per axis), the Leader speed's significance: 0 up to z = 1, 1
     * from z = 2 (docs/model.md, "Blended strategy") */
    arrest_follow_vl(f, c, &v_los, &var);
    /* below 1 mm/s no speed is significant, however small the noise (a noise-free sweep's
     * innovations vanish, and with them var) */
    var = var > ARREST_R(1e-6) ? var : ARREST_R(1e-6);
    if (sp2 <= var) {
        return ARREST_R(0.0);
    }
    if (sp2 >= ARREST_R(4.0) * var) {
        return ARREST_R(1.0);
    }
    return RSQRT(sp2 / var) - ARREST_R(1.0);
}

void arrest_follow_count(arrest_follow_t *f, const arrest_tracker_config_t *c, int obs_ok)
{
    arrest_real_t sp2 = f->v[0] * f->v[0] + f->v[1] * f->v[1];
    if (obs_ok) {
        f->misses = 0;
    } else if (f->misses < UINT8_MAX) {
        f->misses++;
    }
    if (!f->have) {
        return;
    }
    if (f->is_static) {
        f->is_static = sp2 <= c->static_off_mps * c->static_off_mps;
    } else {
        f->is_static = sp2 < c->static_on_mps * c->static_on_mps;
    }
}

uint32_t arrest_follow_command(arrest_follow_t *f, const arrest_tracker_config_t *c,
                               arrest_real_t d_post, arrest_real_t th_post, arrest_real_t lead_m,
                               arrest_real_t *turn_rad, arrest_real_t *v)
{
    arrest_real_t err = d_post - c->standoff_m;
    uint32_t i;
    if (f->misses >= c->lost_k3) {
        *turn_rad = arrest_deg2rad(c->search_turn_deg);
        *v = ARREST_R(0.0);
        return ARREST_MODE_SEARCH;
    }
    if (f->misses >= c->lost_k2) {
        *turn_rad = ARREST_R(0.0);
        *v = ARREST_R(0.0);
        return ARREST_MODE_STOP;
    }
    if (f->misses >= c->lost_k1) {
        /* decay^(misses - k1 + 1): with decay <= 1/2 the travel while lost stays below k1 periods
         * at v_F^max (docs/model.md) */
        for (i = c->lost_k1; i <= f->misses; i++) {
            *v *= c->lost_decay;
        }
        return ARREST_MODE_PREDICT;
    }
    /* arrival and hold, with hysteresis: closer than d* + tol at a static Leader; leave when the
     * Leader moves or is more than twice the tolerance beyond d*; in hold the distance is the
     * mean of the sweeps since it began */
    if (f->hold) {
        err = f->n_hold > 0 ? f->d_hold - c->standoff_m : err;
        f->hold = f->is_static && err <= ARREST_R(2.0) * c->hold_tol_m;
    } else {
        f->hold = f->is_static && err <= c->hold_tol_m;
    }
    if (!f->hold) {
        f->n_hold = 0;
        f->d_hold = ARREST_R(0.0);
        if (c->stop_safe) {
            /* stop-safe: were the Leader to have stopped when last observed (lead_m before the
             * decision instant's estimate, at most d* / 2), the TrackBot would still end the
             * period no closer than d* - tol / 2 to it */
            arrest_real_t lead = c->reverse ? ARREST_R(0.0)
                                 : lead_m < ARREST_R(0.5) * c->standoff_m
                                     ? lead_m : ARREST_R(0.5) * c->standoff_m;
            arrest_real_t cap = (err - lead + ARREST_R(0.5) * c->hold_tol_m) / c->dt_s;
            cap = cap > ARREST_R(0.0) ? cap : ARREST_R(0.0);
            *v = *v < cap ? *v : cap;
        }
        return ARREST_MODE_TRACK;
    }
    /* more than tol inside d* (the Leader stopped nearer than the estimate said): back away to
     * d*, straight, when the TrackBot may reverse; otherwise stand */
    *v = ARREST_R(0.0);
    if (c->reverse && err < -c->hold_tol_m) {
        *v = err / c->dt_s > -c->v_f_max_mps ? err / c->dt_s : -c->v_f_max_mps;
    }
    *turn_rad = RFABS(th_post) > arrest_deg2rad(c->hold_band_deg) ? th_post : ARREST_R(0.0);
    return ARREST_MODE_HOLD;
}
