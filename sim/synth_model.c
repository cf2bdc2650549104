/*
 * arrest-synth's generator: geometry, motion, channel, loss, and the row writer.
 * The equations are those of docs/channel-model.md; the section numbers below refer to it.
 */
#include "synth_model.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "arrest/frames.h"
#include "arrest/sweep.h"
#include "synth_rng.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define NBINS ARREST_SWEEP_BINS

/* One random stream per process (channel-model.md, "Random numbers"). */
enum {
    ST_TIMING = 1,
    ST_LEADER = 2,
    ST_TRACKBOT = 3,
    ST_NLOS = 4,
    ST_SHADOW = 5,
    ST_PHASE = 6,
    ST_LOSS = 7
};

double synth_ge_stationary_bad(const synth_config_t *cfg)
{
    double s = cfg->ge_p_gb + cfg->ge_p_bg;
    return s > 0.0 ? cfg->ge_p_gb / s : 0.0;
}

double synth_ge_stationary_loss(const synth_config_t *cfg)
{
    double pb = synth_ge_stationary_bad(cfg);
    return (1.0 - pb) * cfg->ge_loss_good + pb * cfg->ge_loss_bad;
}

long synth_total_sweeps(const synth_config_t *cfg)
{
    return cfg->n_calib > 0 ? (long)cfg->n_calib * cfg->calib_sweeps : cfg->sweeps;
}

/* ---- output ------------------------------------------------------------------------------- */

typedef struct {
    FILE *f;
    char buf[1 << 16];
    size_t pos;
    int failed;
} out_t;

static void out_flush(out_t *o)
{
    if (o->pos > 0 && fwrite(o->buf, 1, o->pos, o->f) != o->pos) {
        o->failed = 1;
    }
    o->pos = 0;
}

static char *put_uint(char *p, unsigned long long v)
{
    char tmp[24];
    int n = 0;
    do {
        tmp[n++] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v > 0);
    while (n > 0) {
        *p++ = tmp[--n];
    }
    return p;
}

static char *put_int(char *p, long long v)
{
    if (v < 0) {
        *p++ = '-';
        return put_uint(p, (unsigned long long)(-(v + 1)) + 1u);
    }
    return put_uint(p, (unsigned long long)v);
}

/* q / 10^dec with exactly dec decimals; no "-0.000" since q is an integer. */
static char *put_fixed(char *p, long long q, int dec)
{
    unsigned long long a;
    unsigned long long scale = 1;
    unsigned long long fp;
    int i;
    for (i = 0; i < dec; i++) {
        scale *= 10u;
    }
    if (q < 0) {
        *p++ = '-';
        a = (unsigned long long)(-(q + 1)) + 1u;
    } else {
        a = (unsigned long long)q;
    }
    p = put_uint(p, a / scale);
    if (dec > 0) {
        *p++ = '.';
        fp = a % scale;
        for (i = dec - 1; i >= 0; i--) {
            p[i] = (char)('0' + (int)(fp % 10u));
            fp /= 10u;
        }
        p += dec;
    }
    return p;
}

/* An angle in degrees as q / 10^dec, wrapped after rounding so that it stays in [-180, 180). */
static long long angle_q(double deg, long long scale)
{
    long long q = llround(synth_wrap_deg(deg) * (double)scale);
    if (q >= 180 * scale) {
        q -= 360 * scale;
    }
    if (q < -180 * scale) {
        q += 360 * scale;
    }
    return q;
}

/* ---- motion (channel-model.md, "Motion") ---------------------------------------------------- */

typedef struct {
    double x0;      /* position at the start of the current period, m (R_G) */
    double y0;
    double h_deg;   /* heading in R_G, degrees */
    double c;       /* cos, sin of the heading */
    double s;
    double v;       /* Leader: speed; TrackBot: commanded speed (its average over an unobstructed
                       period) */
    double w;       /* TrackBot: wheel speed while driving, m/s */
    double t_on_s;  /* TrackBot: time into the period at which the chassis starts driving, s */
    double s_total; /* TrackBot: distance driven in the period, m */
    double v_avg;   /* TrackBot: s_total / dt, printed as v_f_mps on the next sweep */
    int obstacle;   /* TrackBot: stopped by a wall or an obstacle in this period */
} agent_t;

static void set_heading(agent_t *a, double h_deg)
{
    a->h_deg = synth_wrap_deg(h_deg);
    a->c = cos(a->h_deg * DEG);
    a->s = sin(a->h_deg * DEG);
}

static void leader_pos(const agent_t *l, double tau_s, double *x, double *y)
{
    *x = l->x0 + l->v * tau_s * l->c;
    *y = l->y0 + l->v * tau_s * l->s;
}

static void trackbot_pos(const agent_t *f, double tau_s, double *x, double *y)
{
    double run = tau_s - f->t_on_s;
    double d = run > 0.0 ? f->w * run : 0.0;
    if (d > f->s_total) {
        d = f->s_total;
    }
    *x = f->x0 + d * f->c;
    *y = f->y0 + d * f->s;
}

/* Distance from (x, y) along the heading to the area shrunk by the wall margin (>= 0). */
static double wall_distance(const synth_config_t *cfg, double x, double y, double c, double s)
{
    double xmax = 0.5 * cfg->area_x_m - SYNTH_WALL_MARGIN_M;
    double ymax = 0.5 * cfg->area_y_m - SYNTH_WALL_MARGIN_M;
    double best = HUGE_VAL;
    if (c > 1e-12) {
        best = (xmax - x) / c;
    } else if (c < -1e-12) {
        best = (-xmax - x) / c;
    }
    if (s > 1e-12) {
        double t = (ymax - y) / s;
        best = t < best ? t : best;
    } else if (s < -1e-12) {
        double t = (-ymax - y) / s;
        best = t < best ? t : best;
    }
    return best > 0.0 ? best : 0.0;
}

/* Leader's heading and speed for the period starting now: random changes, then reflection at the
 * area's edges (pre-emptive, so that the straight segment of the period stays inside). */
static void plan_leader(const synth_config_t *cfg, agent_t *l, synth_rng_t *rng, long k)
{
    const synth_agent_t *p = &cfg->leader;
    double dt = (double)cfg->dt_us * 1e-6;
    double u1 = synth_rng_uniform(rng);
    double u2 = synth_rng_uniform(rng);
    double u3 = synth_rng_uniform(rng);
    double xmax = 0.5 * cfg->area_x_m - SYNTH_WALL_MARGIN_M;
    double ymax = 0.5 * cfg->area_y_m - SYNTH_WALL_MARGIN_M;
    double ex;
    double ey;
    if (p->mode == SYNTH_MOVE_STATIC) {
        l->v = 0.0;
        return;
    }
    if (p->mode == SYNTH_MOVE_RANDOM && k > 0) {
        if (u1 < p->reverse_prob) {
            set_heading(l, l->h_deg + 180.0);
        } else if (u1 < p->reverse_prob + p->turn_prob) {
            set_heading(l, l->h_deg + (2.0 * u2 - 1.0) * p->max_turn_deg);
            l->v = p->speed_min_mps + u3 * (p->speed_mps - p->speed_min_mps);
        }
    }
    ex = l->x0 + l->v * dt * l->c;
    ey = l->y0 + l->v * dt * l->s;
    if (ex > xmax || ex < -xmax) {
        set_heading(l, 180.0 - l->h_deg);
    }
    if (ey > ymax || ey < -ymax) {
        set_heading(l, -l->h_deg);
    }
}

/* Quantise a turn to the printed 0.01 degree, in [-180, 180). */
static double quantise_turn(double deg)
{
    return (double)angle_q(deg, 100) / 100.0;
}

/* True bearing (degrees) and distance of the Leader in R_F of a TrackBot at (fx, fy, heading). */
static void relative(const agent_t *f, double fx, double fy, double lx, double ly, double *d,
                     double *beta_deg, double *dx, double *dy)
{
    /* inverse of eq. (1): X_rel = R(-theta_rot) (X_L - X_F) */
    double ddx = lx - fx;
    double ddy = ly - fy;
    double xr = f->c * ddx + f->s * ddy;
    double yr = -f->s * ddx + f->c * ddy;
    *d = sqrt(xr * xr + yr * yr);
    *beta_deg = synth_wrap_deg(atan2(yr, xr) / DEG);
    *dx = ddx;
    *dy = ddy;
}

/* TrackBot's turn at the start of period k (k >= 1), applied to its heading; returns it. */
static double turn_trackbot(const synth_config_t *cfg, agent_t *f, const agent_t *l,
                            synth_rng_t *rng)
{
    const synth_agent_t *p = &cfg->trackbot;
    double u1 = synth_rng_uniform(rng);
    double u2 = synth_rng_uniform(rng);
    double n1 = synth_rng_normal(rng);
    double turn = 0.0;
    switch (p->mode) {
    case SYNTH_MOVE_STATIC:
        break;
    case SYNTH_MOVE_STRAIGHT:
        if (f->obstacle) {
            turn = 180.0;
        }
        break;
    case SYNTH_MOVE_RANDOM:
        if (f->obstacle) {
            turn = 180.0 + (2.0 * u2 - 1.0) * 45.0;
        } else if (u1 < p->reverse_prob) {
            turn = 180.0;
        } else if (u1 < p->reverse_prob + p->turn_prob) {
            turn = (2.0 * u2 - 1.0) * p->max_turn_deg;
        }
        break;
    case SYNTH_MOVE_FOLLOW: {
        double d;
        double beta;
        double dx;
        double dy;
        relative(f, f->x0, f->y0, l->x0, l->y0, &d, &beta, &dx, &dy);
        turn = beta + cfg->follow_noise_deg * n1;
        break;
    }
    }
    turn = quantise_turn(turn);
    set_heading(f, f->h_deg + turn);
    return turn;
}

/* TrackBot's drive over period k: commanded speed, walls, random obstacles. */
static void drive_trackbot(const synth_config_t *cfg, agent_t *f, const agent_t *l,
                           synth_rng_t *rng, long k)
{
    const synth_agent_t *p = &cfg->trackbot;
    double dt = (double)cfg->dt_us * 1e-6;
    double scan = (double)cfg->scan_us * 1e-6;
    double u3 = synth_rng_uniform(rng);
    double u4 = synth_rng_uniform(rng);
    double v = 0.0;
    double plan;
    double wall;
    switch (p->mode) {
    case SYNTH_MOVE_STATIC:
        v = 0.0;
        break;
    case SYNTH_MOVE_STRAIGHT:
    case SYNTH_MOVE_RANDOM:
        v = p->speed_mps;
        break;
    case SYNTH_MOVE_FOLLOW:
        if (k > 0) {
            double d;
            double beta;
            double dx;
            double dy;
            relative(f, f->x0, f->y0, l->x0, l->y0, &d, &beta, &dx, &dy);
            v = (d - cfg->follow_dist_m) / dt;
            v = v < 0.0 ? 0.0 : (v > p->speed_mps ? p->speed_mps : v);
        }
        break;
    }
    v = (double)llround(v * 1000.0) / 1000.0; /* the printed resolution, mm/s */
    f->v = v;
    f->obstacle = 0;
    f->v_avg = v;
    plan = v * dt;
    f->s_total = plan;
    if (cfg->drive_after_scan) {
        f->t_on_s = scan;
        f->w = v * dt / (dt - scan);
    } else {
        f->t_on_s = 0.0;
        f->w = v;
    }
    if (v <= 0.0) {
        return;
    }
    wall = wall_distance(cfg, f->x0, f->y0, f->c, f->s);
    if (plan > wall) {
        f->s_total = wall;
        f->obstacle = 1;
    }
    if (u3 < cfg->obstacle_prob) {
        double stop = u4 * plan;
        if (stop < f->s_total) {
            f->s_total = stop;
        }
        f->obstacle = 1;
    }
    if (f->obstacle) {
        f->v_avg = floor(f->s_total / dt * 1000.0) / 1000.0;
        f->s_total = f->v_avg * dt;
    }
}

/* ---- the generator ------------------------------------------------------------------------- */

/* Check, once per sweep, that our double-precision geometry agrees with the library's frames
 * (eq. (1)), so that the trace's conventions are the library's. */
static int check_frames(const agent_t *f, double fx, double fy, double lx, double ly, double d,
                        double beta_deg)
{
    arrest_pose_t pose;
    arrest_real_t xr;
    arrest_real_t yr;
    arrest_real_t dl;
    arrest_real_t th;
    pose.x = (arrest_real_t)fx;
    pose.y = (arrest_real_t)fy;
    pose.theta_rot = (arrest_real_t)(f->h_deg * DEG);
    /* tolerances: a few ulps of the library's real type at the coordinates' magnitude */
    double eps = ARREST_REAL_IS_DOUBLE ? 1e-13 : 1e-6;
    double scale = 1.0 + fabs(fx) + fabs(fy) + fabs(lx) + fabs(ly);
    arrest_frame_to_local(&pose, (arrest_real_t)lx, (arrest_real_t)ly, &xr, &yr);
    arrest_frame_polar(xr, yr, &dl, &th);
    if (fabs((double)dl - d) > 1e-4 + 10.0 * eps * scale) {
        return -1;
    }
    if (d >= 0.5 &&
        fabs(synth_wrap_deg((double)th / DEG - beta_deg)) > 0.01 + 10.0 * eps * scale / d / DEG) {
        return -1;
    }
    return 0;
}

/* The trace generator's state: streams, the two robots, the channel, the bin labels. */
typedef struct {
    const synth_config_t *cfg;
    synth_rng_t r_timing;
    synth_rng_t r_leader;
    synth_rng_t r_trackbot;
    synth_channel_t ch;
    char angle_str[NBINS][16];
    size_t angle_len[NBINS];
    double phi_deg[NBINS];
    char sweep_str[64];
    size_t sweep_len;
    agent_t l;
    agent_t f;
    int64_t nb_us; /* the next beacon */
} gen_t;

/* Bin angles: the printed label comes from the library (arrest_sweep_bin_angle), the physics
 * uses the exact double value; both must name the same bin. */
static int gen_labels(gen_t *g, char *err, size_t errlen)
{
    int i;
    for (i = 0; i < NBINS; i++) {
        double lib = (double)arrest_sweep_bin_angle((uint32_t)i);
        uint16_t b = 0;
        char *e;
        g->phi_deg[i] = -180.0 + (double)i * (360.0 / (double)NBINS);
        if (fabs(lib - g->phi_deg[i]) > 1e-4 ||
            arrest_sweep_bin_of(arrest_sweep_bin_angle((uint32_t)i), &b) != ARREST_OK || b != i) {
            snprintf(err, errlen, "internal error: bin %d angle disagrees with the library", i);
            return -1;
        }
        if (3600 % NBINS == 0) {
            e = put_fixed(g->angle_str[i], llround(lib * 10.0), 1);
        } else {
            e = put_fixed(g->angle_str[i], llround(lib * 1000.0), 3);
        }
        g->angle_len[i] = (size_t)(e - g->angle_str[i]);
    }
    return 0;
}

/* Initial placement (tracking mode): the pair's midpoint at the area's centre. */
static void gen_place(gen_t *g)
{
    const synth_config_t *cfg = g->cfg;
    double u_h = synth_rng_uniform(&g->r_leader);
    double u_v = synth_rng_uniform(&g->r_leader);
    double u_b = synth_rng_uniform(&g->r_trackbot);
    double dir = cfg->init_dir_deg * DEG;
    double bearing = cfg->init_bearing_random ? -180.0 + 360.0 * u_b : cfg->init_bearing_deg;
    agent_t *f = &g->f;
    agent_t *l = &g->l;
    f->x0 = -0.5 * cfg->init_dist_m * cos(dir);
    f->y0 = -0.5 * cfg->init_dist_m * sin(dir);
    l->x0 = -f->x0;
    l->y0 = -f->y0;
    set_heading(f, cfg->init_dir_deg - bearing);
    set_heading(l, cfg->leader_heading_random ? -180.0 + 360.0 * u_h : cfg->leader_heading_deg);
    switch (cfg->leader.mode) {
    case SYNTH_MOVE_RANDOM:
        l->v = cfg->leader.speed_min_mps + u_v * (cfg->leader.speed_mps - cfg->leader.speed_min_mps);
        break;
    case SYNTH_MOVE_STRAIGHT:
        l->v = cfg->leader.speed_mps;
        break;
    default:
        l->v = 0.0;
        break;
    }
}

/* The robots at the start of sweep k; the previous period's speed, turn and obstacle flag. */
static void gen_move(gen_t *g, long k, double *turn, double *v_prev, int *obst_prev)
{
    const synth_config_t *cfg = g->cfg;
    double dt = (double)cfg->dt_us * 1e-6;
    agent_t *f = &g->f;
    agent_t *l = &g->l;
    if (cfg->n_calib > 0) {
        /* calibration: both static; a new random bearing at each known distance */
        if (k % cfg->calib_sweeps == 0) {
            double d = cfg->calib_d_m[k / cfg->calib_sweeps];
            double u_h = synth_rng_uniform(&g->r_trackbot);
            double u_b = synth_rng_uniform(&g->r_trackbot);
            double a;
            f->x0 = 0.0;
            f->y0 = 0.0;
            set_heading(f, -180.0 + 360.0 * u_h);
            a = (f->h_deg - 180.0 + 360.0 * u_b) * DEG;
            l->x0 = d * cos(a);
            l->y0 = d * sin(a);
        }
        l->v = 0.0;
        f->v = f->w = f->s_total = f->v_avg = 0.0;
        f->obstacle = 0;
        return;
    }
    if (k > 0) {
        /* end of period k-1 */
        double x;
        double y;
        leader_pos(l, dt, &x, &y);
        l->x0 = x;
        l->y0 = y;
        trackbot_pos(f, dt, &x, &y);
        f->x0 = x;
        f->y0 = y;
        *v_prev = f->v_avg;
        *obst_prev = f->obstacle;
        *turn = turn_trackbot(cfg, f, l, &g->r_trackbot);
    }
    plan_leader(cfg, l, &g->r_leader, k);
    drive_trackbot(cfg, f, l, &g->r_trackbot, k);
}

/* One received beacon as a trace row. */
static void gen_row(gen_t *g, out_t *out, long k, int bin, int rssi, double d, double beta,
                    double vlos)
{
    char *p;
    if (out->pos > sizeof(out->buf) - 256) {
        out_flush(out);
    }
    p = out->buf + out->pos;
    p = put_fixed(p, (g->nb_us + 50) / 100, 4); /* t_s with 0.1 ms resolution */
    *p++ = ',';
    p = put_int(p, k);
    *p++ = ',';
    memcpy(p, g->angle_str[bin], g->angle_len[bin]);
    p += g->angle_len[bin];
    *p++ = ',';
    p = put_int(p, (long long)rssi);
    memcpy(p, g->sweep_str, g->sweep_len);
    p += g->sweep_len;
    p = put_fixed(p, llround(d * 1000.0), 3);
    *p++ = ',';
    p = put_fixed(p, angle_q(beta, 100), 2);
    *p++ = ',';
    p = put_fixed(p, llround(vlos * 1000.0), 3);
    *p++ = '\n';
    out->pos = (size_t)(p - out->buf);
}

/* Every beacon heard while the antenna is at step j of sweep k (t_k its start). */
static void gen_step(gen_t *g, out_t *out, long k, int64_t t_k, int j, int cw)
{
    const synth_config_t *cfg = g->cfg;
    int64_t end_us = t_k + ((int64_t)(j + 1) * cfg->scan_us) / NBINS;
    int bin = cw ? (NBINS - j) % NBINS : j;
    synth_channel_ge_step(&g->ch); /* one Gilbert-Elliott transition per antenna step */
    while (g->nb_us < end_us) {
        double tau = (double)(g->nb_us - t_k) * 1e-6;
        double fx, fy, lx, ly, d, beta, dx, dy;
        int rssi;
        trackbot_pos(&g->f, tau, &fx, &fy);
        leader_pos(&g->l, tau, &lx, &ly);
        relative(&g->f, fx, fy, lx, ly, &d, &beta, &dx, &dy);
        if (synth_channel_sample(&g->ch, d, beta, g->phi_deg[bin], &rssi)) {
            double vlos = d > 0.0 ? g->l.v * (g->l.c * dx + g->l.s * dy) / d : 0.0;
            gen_row(g, out, k, bin, rssi, d, beta, vlos);
        }
        g->nb_us += cfg->beacon_us;
    }
}

/* Sweep k: motion, per-sweep channel state and columns, then every antenna step. */
static int gen_sweep(gen_t *g, out_t *out, long k, char *err, size_t errlen)
{
    const synth_config_t *cfg = g->cfg;
    int64_t t_k = (int64_t)k * cfg->dt_us;
    double turn = 0.0;
    double v_prev = 0.0;
    int obst_prev = 0;
    int cw = ((k & 1) != 0) != (cfg->first_cw != 0);
    double fx, fy, lx, ly, d, beta, dx, dy;
    int j;
    char *p;
    gen_move(g, k, &turn, &v_prev, &obst_prev);
    g->ch.k = k;
    synth_channel_begin_sweep(&g->ch); /* NLOS chain, AR(1) shadowing, per-sweep ray phases */
    /* per-sweep columns: v_f_mps, turn_deg, obstacle */
    p = g->sweep_str;
    *p++ = ',';
    p = put_fixed(p, llround(v_prev * 1000.0), 3);
    *p++ = ',';
    p = put_fixed(p, angle_q(turn, 100), 2);
    *p++ = ',';
    *p++ = obst_prev ? '1' : '0';
    *p++ = ',';
    g->sweep_len = (size_t)(p - g->sweep_str);
    if (g->nb_us < t_k) {
        g->nb_us += (t_k - g->nb_us + cfg->beacon_us - 1) / cfg->beacon_us * cfg->beacon_us;
    }
    trackbot_pos(&g->f, 0.0, &fx, &fy);
    leader_pos(&g->l, 0.0, &lx, &ly);
    relative(&g->f, fx, fy, lx, ly, &d, &beta, &dx, &dy);
    if (check_frames(&g->f, fx, fy, lx, ly, d, beta) != 0) {
        snprintf(err, errlen, "internal error: geometry disagrees with arrest_frame_to_local()");
        return -1;
    }
    for (j = 0; j < NBINS; j++) {
        gen_step(g, out, k, t_k, j, cw);
    }
    return 0;
}

int synth_run(const synth_config_t *cfg, const synth_pattern_t *pat, FILE *outf, char *err,
              size_t errlen)
{
    static out_t out; /* 64 KiB buffer: static, not on the stack */
    static gen_t g;
    long total = synth_total_sweeps(cfg);
    long k;

    memset(&g, 0, sizeof(g));
    g.cfg = cfg;
    out.f = outf;
    out.pos = 0;
    out.failed = 0;
    synth_rng_seed(&g.r_timing, cfg->seed, ST_TIMING);
    synth_rng_seed(&g.r_leader, cfg->seed, ST_LEADER);
    synth_rng_seed(&g.r_trackbot, cfg->seed, ST_TRACKBOT);
    synth_channel_init_streams(&g.ch, cfg, pat, cfg->seed, ST_NLOS, ST_SHADOW, ST_PHASE, ST_LOSS);
    if (gen_labels(&g, err, errlen) != 0) {
        return -1;
    }
    /* the first beacon: a random phase within one beacon period */
    g.nb_us = (int64_t)(synth_rng_uniform(&g.r_timing) * (double)cfg->beacon_us);
    if (fputs(SYNTH_HEADER "\n", outf) == EOF) {
        snprintf(err, errlen, "write error");
        return -1;
    }
    gen_place(&g);
    for (k = 0; k < total && !(cfg->stop && *cfg->stop); k++) {
        if (gen_sweep(&g, &out, k, err, errlen) != 0) {
            return -1;
        }
    }
    out_flush(&out);
    if (out.failed || fflush(outf) != 0 || ferror(outf)) {
        snprintf(err, errlen, "write error");
        return -1;
    }
    return 0;
}
