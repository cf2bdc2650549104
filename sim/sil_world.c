/*
 * The software-in-the-loop world (sil_world.h).
 */
#include <math.h>
#include <string.h>

#include "sil_world.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

/* arrest-emulate's streams for the Leader's path and the initial placement */
enum { ST_LEADER = 1, ST_INIT = 2 };

void sil_world_init(sil_world_t *w, const sil_world_config_t *cfg, uint64_t seed)
{
    const emu_setup_t *s = cfg->leader;
    double u_b, u_h, u_v, b;
    memset(w, 0, sizeof(*w));
    w->cfg = *cfg;
    synth_rng_seed(&w->r_leader, seed, ST_LEADER);
    synth_rng_seed(&w->r_init, seed, ST_INIT);
    synth_channel_init(&w->ch, cfg->chan, cfg->spat, seed);
    u_b = synth_rng_uniform(&w->r_init);
    u_h = synth_rng_uniform(&w->r_init);
    u_v = synth_rng_uniform(&w->r_init);
    b = (-180.0 + 360.0 * u_b) * DEG;
    w->lx = s->init_dist_m * cos(b);
    w->ly = s->init_dist_m * sin(b);
    w->lh_deg = -180.0 + 360.0 * u_h;
    w->lv = s->leader_static ? 0.0
                             : s->vl_max_mps * (s->leader_speed_min_frac +
                                                u_v * (1.0 - s->leader_speed_min_frac));
    synth_channel_begin_sweep(&w->ch);
    w->ch.k++;
}

/* A side's ground speed at a duty: linear up to v_full at 1000. */
static double side_speed(const sil_world_t *w, int16_t duty)
{
    return w->cfg.v_full_mps * (double)duty / (double)ARREST_DUTY_FULL;
}

void sil_world_tick(sil_world_t *w)
{
    const double dt = 0.001;
    double v;
    double yaw;
    w->t_ms++;
    if (w->cfg.leader_period_ms > 0u && w->t_ms % w->cfg.leader_period_ms == 0u) {
        emu_leader_plan(w->cfg.leader, &w->lh_deg, &w->lv, &w->r_leader);
    }
    if (w->cfg.sweep_ms > 0u && w->t_ms % w->cfg.sweep_ms == 0u) {
        synth_channel_begin_sweep(&w->ch);
        w->ch.k++;
    }
    w->lx += w->lv * dt * cos(w->lh_deg * DEG);
    w->ly += w->lv * dt * sin(w->lh_deg * DEG);
    /* skid steering: forward speed the mean of the sides, yaw rate their difference */
    v = 0.5 * (side_speed(w, w->duty[0]) + side_speed(w, w->duty[1]));
    yaw = w->cfg.rot_full_dps * (double)(w->duty[1] - w->duty[0]) / (2.0 * ARREST_DUTY_FULL);
    w->fh_deg = synth_wrap_deg(w->fh_deg + yaw * dt);
    w->fx += v * dt * cos(w->fh_deg * DEG);
    w->fy += v * dt * sin(w->fh_deg * DEG);
    w->odo_m += fabs(v) * dt;
}

void sil_world_step(sil_world_t *w, int dir)
{
    if (w->slip > 0u) {
        w->slip--; /* the motor did not follow this pulse */
        return;
    }
    w->twist += dir == ARREST_DIR_CCW ? 1 : -1;
}

int sil_world_index(const sil_world_t *w)
{
    return w->twist % ARREST_SWEEP_BINS == 0;
}

void sil_world_truth(const sil_world_t *w, double *d_m, double *beta_deg)
{
    double c = cos(w->fh_deg * DEG);
    double sn = sin(w->fh_deg * DEG);
    double dx = w->lx - w->fx;
    double dy = w->ly - w->fy;
    double xr = c * dx + sn * dy;
    double yr = -sn * dx + c * dy;
    *d_m = sqrt(xr * xr + yr * yr);
    *beta_deg = synth_wrap_deg(atan2(yr, xr) / DEG);
}

int sil_world_beacon(sil_world_t *w, int *rssi_dbm)
{
    double d;
    double beta;
    double phi = synth_wrap_deg((double)w->twist * (360.0 / (double)ARREST_SWEEP_BINS));
    int got;
    sil_world_truth(w, &d, &beta);
    synth_channel_ge_step(&w->ch);
    got = synth_channel_sample(&w->ch, d, beta, phi, rssi_dbm);
    w->beacons++;
    w->received += (uint32_t)got;
    return got;
}
