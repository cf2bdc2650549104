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

typedef struct {
    double re; /* unit phasor of a ray's phase */
    double im;
} phasor_t;

static phasor_t random_phasor(synth_rng_t *rng)
{
    phasor_t ph;
    double a = 2.0 * PI * synth_rng_uniform(rng);
    ph.re = cos(a);
    ph.im = sin(a);
    return ph;
}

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

int synth_run(const synth_config_t *cfg, const synth_pattern_t *pat, FILE *outf, char *err,
              size_t errlen)
{
    static out_t out; /* 64 KiB buffer: static, not on the stack */
    synth_rng_t r_timing;
    synth_rng_t r_leader;
    synth_rng_t r_trackbot;
    synth_rng_t r_nlos;
    synth_rng_t r_shadow;
    synth_rng_t r_phase;
    synth_rng_t r_loss;
    char angle_str[NBINS][16];
    size_t angle_len[NBINS];
    double phi_deg[NBINS];
    char sweep_str[64];
    size_t sweep_len;
    agent_t l;
    agent_t f;
    long total = synth_total_sweeps(cfg);
    long k;
    int nlos = 0;
    int ge_bad = 0;
    int ge_started = 0;
    double shadow_sweep = 0.0;
    double dt = (double)cfg->dt_us * 1e-6;
    int64_t nb_us;
    phasor_t ray_ph[SYNTH_MAX_RAYS];
    int i;

    out.f = outf;
    out.pos = 0;
    out.failed = 0;
    memset(&l, 0, sizeof(l));
    memset(&f, 0, sizeof(f));

    synth_rng_seed(&r_timing, cfg->seed, ST_TIMING);
    synth_rng_seed(&r_leader, cfg->seed, ST_LEADER);
    synth_rng_seed(&r_trackbot, cfg->seed, ST_TRACKBOT);
    synth_rng_seed(&r_nlos, cfg->seed, ST_NLOS);
    synth_rng_seed(&r_shadow, cfg->seed, ST_SHADOW);
    synth_rng_seed(&r_phase, cfg->seed, ST_PHASE);
    synth_rng_seed(&r_loss, cfg->seed, ST_LOSS);

    /* bin angles: the printed label comes from the library (arrest_sweep_bin_angle), the physics
     * uses the exact double value; both must name the same bin */
    for (i = 0; i < NBINS; i++) {
        double lib = (double)arrest_sweep_bin_angle((uint32_t)i);
        uint16_t b = 0;
        char *e;
        phi_deg[i] = -180.0 + (double)i * (360.0 / (double)NBINS);
        if (fabs(lib - phi_deg[i]) > 1e-4 ||
            arrest_sweep_bin_of(arrest_sweep_bin_angle((uint32_t)i), &b) != ARREST_OK || b != i) {
            snprintf(err, errlen, "internal error: bin %d angle disagrees with the library", i);
            return -1;
        }
        if (3600 % NBINS == 0) {
            e = put_fixed(angle_str[i], llround(lib * 10.0), 1);
        } else {
            e = put_fixed(angle_str[i], llround(lib * 1000.0), 3);
        }
        angle_len[i] = (size_t)(e - angle_str[i]);
    }

    /* the first beacon: a random phase within one beacon period */
    nb_us = (int64_t)(synth_rng_uniform(&r_timing) * (double)cfg->beacon_us);

    if (fputs(SYNTH_HEADER "\n", outf) == EOF) {
        snprintf(err, errlen, "write error");
        return -1;
    }

    /* initial placement (tracking mode): the pair's midpoint at the area's centre */
    {
        double u_h = synth_rng_uniform(&r_leader);
        double u_v = synth_rng_uniform(&r_leader);
        double u_b = synth_rng_uniform(&r_trackbot);
        double dir = cfg->init_dir_deg * DEG;
        double bearing = cfg->init_bearing_random ? -180.0 + 360.0 * u_b : cfg->init_bearing_deg;
        f.x0 = -0.5 * cfg->init_dist_m * cos(dir);
        f.y0 = -0.5 * cfg->init_dist_m * sin(dir);
        l.x0 = -f.x0;
        l.y0 = -f.y0;
        set_heading(&f, cfg->init_dir_deg - bearing);
        set_heading(&l, cfg->leader_heading_random ? -180.0 + 360.0 * u_h
                                                   : cfg->leader_heading_deg);
        switch (cfg->leader.mode) {
        case SYNTH_MOVE_RANDOM:
            l.v = cfg->leader.speed_min_mps +
                  u_v * (cfg->leader.speed_mps - cfg->leader.speed_min_mps);
            break;
        case SYNTH_MOVE_STRAIGHT:
            l.v = cfg->leader.speed_mps;
            break;
        default:
            l.v = 0.0;
            break;
        }
    }

    for (k = 0; k < total && !(cfg->stop && *cfg->stop); k++) {
        int64_t t_k = (int64_t)k * cfg->dt_us;
        double turn = 0.0;
        double v_prev = 0.0;
        int obst_prev = 0;
        int cw = ((k & 1) != 0) != (cfg->first_cw != 0);
        int j;
        char *p;

        if (cfg->n_calib > 0) {
            /* calibration: both static; a new random bearing at each known distance */
            if (k % cfg->calib_sweeps == 0) {
                double d = cfg->calib_d_m[k / cfg->calib_sweeps];
                double u_h = synth_rng_uniform(&r_trackbot);
                double u_b = synth_rng_uniform(&r_trackbot);
                double a;
                f.x0 = 0.0;
                f.y0 = 0.0;
                set_heading(&f, -180.0 + 360.0 * u_h);
                a = (f.h_deg - 180.0 + 360.0 * u_b) * DEG;
                l.x0 = d * cos(a);
                l.y0 = d * sin(a);
            }
            l.v = 0.0;
            f.v = f.w = f.s_total = f.v_avg = 0.0;
            f.obstacle = 0;
        } else {
            if (k > 0) {
                /* end of period k-1 */
                double x;
                double y;
                leader_pos(&l, dt, &x, &y);
                l.x0 = x;
                l.y0 = y;
                trackbot_pos(&f, dt, &x, &y);
                f.x0 = x;
                f.y0 = y;
                v_prev = f.v_avg;
                obst_prev = f.obstacle;
                turn = turn_trackbot(cfg, &f, &l, &r_trackbot);
            }
            plan_leader(cfg, &l, &r_leader, k);
            drive_trackbot(cfg, &f, &l, &r_trackbot, k);
        }

        /* per-sweep channel state: NLOS chain, AR(1) shadowing, per-sweep ray phases */
        {
            double u = synth_rng_uniform(&r_nlos);
            double n = synth_rng_normal(&r_shadow);
            if (k > 0) {
                if (!nlos && u < cfg->nlos_enter) {
                    nlos = 1;
                } else if (nlos && u < cfg->nlos_exit) {
                    nlos = 0;
                }
                shadow_sweep = cfg->sweep_corr * shadow_sweep +
                               sqrt(1.0 - cfg->sweep_corr * cfg->sweep_corr) *
                                   cfg->sweep_sigma_db * n;
            } else {
                shadow_sweep = cfg->sweep_sigma_db * n;
            }
            for (i = 0; i < cfg->n_rays; i++) {
                if (!cfg->rays[i].per_sample) {
                    ray_ph[i] = random_phasor(&r_phase);
                }
            }
        }

        /* per-sweep columns: v_f_mps, turn_deg, obstacle */
        p = sweep_str;
        *p++ = ',';
        p = put_fixed(p, llround(v_prev * 1000.0), 3);
        *p++ = ',';
        p = put_fixed(p, angle_q(turn, 100), 2);
        *p++ = ',';
        *p++ = obst_prev ? '1' : '0';
        *p++ = ',';
        sweep_len = (size_t)(p - sweep_str);

        if (nb_us < t_k) {
            nb_us += (t_k - nb_us + cfg->beacon_us - 1) / cfg->beacon_us * cfg->beacon_us;
        }

        {
            double fx;
            double fy;
            double lx;
            double ly;
            double d;
            double beta;
            double dx;
            double dy;
            trackbot_pos(&f, 0.0, &fx, &fy);
            leader_pos(&l, 0.0, &lx, &ly);
            relative(&f, fx, fy, lx, ly, &d, &beta, &dx, &dy);
            if (check_frames(&f, fx, fy, lx, ly, d, beta) != 0) {
                snprintf(err, errlen,
                         "internal error: geometry disagrees with arrest_frame_to_local()");
                return -1;
            }
        }

        for (j = 0; j < NBINS; j++) {
            int64_t end_us = t_k + ((int64_t)(j + 1) * cfg->scan_us) / NBINS;
            int bin = cw ? (NBINS - j) % NBINS : j;
            /* Gilbert-Elliott chain: one transition per antenna step */
            {
                double u = synth_rng_uniform(&r_loss);
                if (!ge_started) {
                    ge_bad = u < synth_ge_stationary_bad(cfg);
                    ge_started = 1;
                    u = synth_rng_uniform(&r_loss);
                }
                if (!ge_bad && u < cfg->ge_p_gb) {
                    ge_bad = 1;
                } else if (ge_bad && u < cfg->ge_p_bg) {
                    ge_bad = 0;
                }
            }
            while (nb_us < end_us) {
                double tau = (double)(nb_us - t_k) * 1e-6;
                double fx;
                double fy;
                double lx;
                double ly;
                double d;
                double beta;
                double dx;
                double dy;
                double de;
                double plos;
                double pw;
                double nsh = synth_rng_normal(&r_shadow);
                double u_soft = synth_rng_uniform(&r_loss);
                double u_ge = synth_rng_uniform(&r_loss);
                double rssi;
                int lost = 0;

                trackbot_pos(&f, tau, &fx, &fy);
                leader_pos(&l, tau, &lx, &ly);
                relative(&f, fx, fy, lx, ly, &d, &beta, &dx, &dy);

                /* path loss of the sweep average (eq. (6)) minus the pattern's mean gain: the power
                 * at boresight; each ray then gets the gain at its own arrival offset */
                de = d < cfg->d_min_m ? cfg->d_min_m : d;
                plos = cfg->p_ref_dbm - 10.0 * cfg->eta * log10(de) - pat->mean_db;
                if (cfg->n_rays == 0) {
                    pw = plos - (nlos ? cfg->nlos_db : 0.0) +
                         synth_pattern_gain(pat, beta - phi_deg[bin]);
                } else {
                    double a0 = pow(10.0, (plos - (nlos ? cfg->nlos_db : 0.0) +
                                           synth_pattern_gain(pat, beta - phi_deg[bin])) / 20.0);
                    double re = a0;
                    double im = 0.0;
                    double pp;
                    for (i = 0; i < cfg->n_rays; i++) {
                        double a;
                        if (cfg->rays[i].per_sample) {
                            ray_ph[i] = random_phasor(&r_phase);
                        }
                        a = pow(10.0, (plos + cfg->rays[i].rel_db +
                                       synth_pattern_gain(pat, beta + cfg->rays[i].angle_deg -
                                                                   phi_deg[bin])) / 20.0);
                        re += a * ray_ph[i].re;
                        im += a * ray_ph[i].im;
                    }
                    pp = re * re + im * im;
                    pw = pp > 1e-30 ? 10.0 * log10(pp) : -300.0;
                }
                pw += shadow_sweep + cfg->sigma_db * nsh;
                rssi = floor(pw + 0.5);
                if (rssi < (double)cfg->sens_dbm) {
                    lost = 1;
                } else if (cfg->soft_db > 0.0 && rssi < (double)cfg->sens_dbm + cfg->soft_db &&
                           u_soft < ((double)cfg->sens_dbm + cfg->soft_db - rssi) / cfg->soft_db) {
                    lost = 1;
                }
                if (u_ge < (ge_bad ? cfg->ge_loss_bad : cfg->ge_loss_good)) {
                    lost = 1;
                }
                if (rssi > (double)cfg->sat_dbm) {
                    rssi = (double)cfg->sat_dbm;
                }
                if (!lost) {
                    double vlos = 0.0;
                    if (d > 0.0) {
                        vlos = l.v * (l.c * dx + l.s * dy) / d;
                    }
                    if (out.pos > sizeof(out.buf) - 256) {
                        out_flush(&out);
                    }
                    p = out.buf + out.pos;
                    /* t_s with 0.1 ms resolution */
                    p = put_fixed(p, (nb_us + 50) / 100, 4);
                    *p++ = ',';
                    p = put_int(p, k);
                    *p++ = ',';
                    memcpy(p, angle_str[bin], angle_len[bin]);
                    p += angle_len[bin];
                    *p++ = ',';
                    p = put_int(p, (long long)rssi);
                    memcpy(p, sweep_str, sweep_len);
                    p += sweep_len;
                    p = put_fixed(p, llround(d * 1000.0), 3);
                    *p++ = ',';
                    p = put_fixed(p, angle_q(beta, 100), 2);
                    *p++ = ',';
                    p = put_fixed(p, llround(vlos * 1000.0), 3);
                    *p++ = '\n';
                    out.pos = (size_t)(p - out.buf);
                }
                nb_us += cfg->beacon_us;
            }
        }
    }
    out_flush(&out);
    if (out.failed || fflush(outf) != 0 || ferror(outf)) {
        snprintf(err, errlen, "write error");
        return -1;
    }
    return 0;
}

/* ---- one sweep at a time, for closed-loop tools (synth_model.h, synth_channel_t) ------------- */

/* Streams of synth_channel_t, distinct from synth_run's ST_* so that the two never share draws. */
enum { ST_CH_NLOS = 101, ST_CH_SHADOW = 102, ST_CH_PHASE = 103, ST_CH_LOSS = 104 };

typedef struct {
    const char *name;
    double eta, sigma, sweep_sigma, sweep_corr;
    int n_rays;
    synth_ray_t rays[SYNTH_MAX_RAYS];
    double nlos_db, nlos_enter, nlos_exit;
    double ge_p_gb, ge_p_bg, ge_loss_good, ge_loss_bad;
} channel_preset_t;

/* The channel settings of arrest-synth's presets (cli/synth/arrest-synth.c, docs/channel-model.md,
 * "Environment presets"); every other channel option keeps arrest-synth's default. */
static const channel_preset_t channel_presets[] = {
    { "open", 2.0, 2.0, 0.7, 0.8, 2, { { -12.0, 140.0, 1 }, { -15.0, -90.0, 0 } },
      0.0, 0.0, 1.0, 0.005, 0.12, 0.01, 0.6 },
    { "hallway", 1.8, 2.5, 1.2, 0.9, 3,
      { { -5.0, 180.0, 0 }, { -8.0, 25.0, 1 }, { -8.0, -25.0, 1 } },
      10.0, 0.01, 0.2, 0.01, 0.08, 0.02, 0.8 },
    { "office", 3.0, 3.0, 2.0, 0.9, 3,
      { { -4.0, 70.0, 0 }, { -6.0, -110.0, 1 }, { -9.0, 160.0, 0 } },
      12.0, 0.04, 0.12, 0.03, 0.06, 0.05, 0.95 },
    { "home", 2.5, 2.5, 1.5, 0.9, 2, { { -6.0, 100.0, 0 }, { -8.0, -150.0, 1 } },
      8.0, 0.02, 0.25, 0.015, 0.07, 0.03, 0.85 },
};

int synth_channel_preset(const char *name, synth_config_t *cfg)
{
    size_t i;
    memset(cfg, 0, sizeof(*cfg));
    for (i = 0; i < sizeof(channel_presets) / sizeof(channel_presets[0]); i++) {
        const channel_preset_t *p = &channel_presets[i];
        int r;
        if (strcmp(p->name, name) != 0) {
            continue;
        }
        /* arrest-synth's defaults for the options the presets do not set */
        cfg->p_ref_dbm = -40.0;
        cfg->d_min_m = 0.1;
        cfg->sens_dbm = -97;
        cfg->sat_dbm = -10;
        cfg->soft_db = 0.0;
        cfg->eta = p->eta;
        cfg->sigma_db = p->sigma;
        cfg->sweep_sigma_db = p->sweep_sigma;
        cfg->sweep_corr = p->sweep_corr;
        cfg->n_rays = p->n_rays;
        for (r = 0; r < p->n_rays; r++) {
            cfg->rays[r] = p->rays[r];
        }
        cfg->nlos_db = p->nlos_db;
        cfg->nlos_enter = p->nlos_enter;
        cfg->nlos_exit = p->nlos_exit;
        cfg->ge_p_gb = p->ge_p_gb;
        cfg->ge_p_bg = p->ge_p_bg;
        cfg->ge_loss_good = p->ge_loss_good;
        cfg->ge_loss_bad = p->ge_loss_bad;
        return 0;
    }
    return -1;
}

void synth_channel_init(synth_channel_t *ch, const synth_config_t *cfg, const synth_pattern_t *pat,
                        uint64_t seed)
{
    memset(ch, 0, sizeof(*ch));
    ch->cfg = cfg;
    ch->pat = pat;
    synth_rng_seed(&ch->r_nlos, seed, ST_CH_NLOS);
    synth_rng_seed(&ch->r_shadow, seed, ST_CH_SHADOW);
    synth_rng_seed(&ch->r_phase, seed, ST_CH_PHASE);
    synth_rng_seed(&ch->r_loss, seed, ST_CH_LOSS);
}

int synth_channel_step_of_bin(const synth_channel_t *ch, int bin)
{
    int cw = (ch->k & 1) != 0;
    return cw ? (NBINS - bin) % NBINS : bin;
}

int synth_channel_sweep(synth_channel_t *ch, const double *d_m, const double *beta_deg, int *rssi,
                        unsigned char *valid)
{
    const synth_config_t *cfg = ch->cfg;
    const synth_pattern_t *pat = ch->pat;
    int cw = (ch->k & 1) != 0;
    int n_valid = 0;
    int i;
    int j;

    /* per-sweep state: NLOS chain, AR(1) shadowing, per-sweep ray phases (step 2, 3) */
    {
        double u = synth_rng_uniform(&ch->r_nlos);
        double n = synth_rng_normal(&ch->r_shadow);
        if (ch->k > 0) {
            if (!ch->nlos && u < cfg->nlos_enter) {
                ch->nlos = 1;
            } else if (ch->nlos && u < cfg->nlos_exit) {
                ch->nlos = 0;
            }
            ch->shadow_sweep = cfg->sweep_corr * ch->shadow_sweep +
                               sqrt(1.0 - cfg->sweep_corr * cfg->sweep_corr) *
                                   cfg->sweep_sigma_db * n;
        } else {
            ch->shadow_sweep = cfg->sweep_sigma_db * n;
        }
        for (i = 0; i < cfg->n_rays; i++) {
            if (!cfg->rays[i].per_sample) {
                phasor_t ph = random_phasor(&ch->r_phase);
                ch->ray_re[i] = ph.re;
                ch->ray_im[i] = ph.im;
            }
        }
    }

    for (j = 0; j < NBINS; j++) {
        int bin = cw ? (NBINS - j) % NBINS : j;
        double phi = -180.0 + (double)bin * (360.0 / (double)NBINS);
        double de = d_m[bin] < cfg->d_min_m ? cfg->d_min_m : d_m[bin];
        /* channel-model.md step 1: path loss of the sweep average minus the pattern's mean gain */
        double plos = cfg->p_ref_dbm - 10.0 * cfg->eta * log10(de) - pat->mean_db;
        double beta = beta_deg[bin];
        double nsh;
        double u_soft;
        double u_ge;
        double pw;
        double r;
        int lost = 0;
        /* step 5: one Gilbert-Elliott transition per antenna step */
        {
            double u = synth_rng_uniform(&ch->r_loss);
            if (!ch->ge_started) {
                ch->ge_bad = u < synth_ge_stationary_bad(cfg);
                ch->ge_started = 1;
                u = synth_rng_uniform(&ch->r_loss);
            }
            if (!ch->ge_bad && u < cfg->ge_p_gb) {
                ch->ge_bad = 1;
            } else if (ch->ge_bad && u < cfg->ge_p_bg) {
                ch->ge_bad = 0;
            }
        }
        nsh = synth_rng_normal(&ch->r_shadow);
        u_soft = synth_rng_uniform(&ch->r_loss);
        u_ge = synth_rng_uniform(&ch->r_loss);
        /* step 2: direct ray with the gain at its offset, rays added coherently */
        if (cfg->n_rays == 0) {
            pw = plos - (ch->nlos ? cfg->nlos_db : 0.0) + synth_pattern_gain(pat, beta - phi);
        } else {
            double re = pow(10.0, (plos - (ch->nlos ? cfg->nlos_db : 0.0) +
                                   synth_pattern_gain(pat, beta - phi)) / 20.0);
            double im = 0.0;
            double pp;
            for (i = 0; i < cfg->n_rays; i++) {
                double a;
                if (cfg->rays[i].per_sample) {
                    phasor_t ph = random_phasor(&ch->r_phase);
                    ch->ray_re[i] = ph.re;
                    ch->ray_im[i] = ph.im;
                }
                a = pow(10.0, (plos + cfg->rays[i].rel_db +
                               synth_pattern_gain(pat, beta + cfg->rays[i].angle_deg - phi)) /
                                  20.0);
                re += a * ch->ray_re[i];
                im += a * ch->ray_im[i];
            }
            pp = re * re + im * im;
            pw = pp > 1e-30 ? 10.0 * log10(pp) : -300.0;
        }
        /* steps 3-5: shadowing, integer RSSI, sensitivity, loss, saturation */
        pw += ch->shadow_sweep + cfg->sigma_db * nsh;
        r = floor(pw + 0.5);
        if (r < (double)cfg->sens_dbm) {
            lost = 1;
        } else if (cfg->soft_db > 0.0 && r < (double)cfg->sens_dbm + cfg->soft_db &&
                   u_soft < ((double)cfg->sens_dbm + cfg->soft_db - r) / cfg->soft_db) {
            lost = 1;
        }
        if (u_ge < (ch->ge_bad ? cfg->ge_loss_bad : cfg->ge_loss_good)) {
            lost = 1;
        }
        if (r > (double)cfg->sat_dbm) {
            r = (double)cfg->sat_dbm;
        }
        valid[bin] = (unsigned char)!lost;
        rssi[bin] = lost ? 0 : (int)r;
        n_valid += !lost;
    }
    ch->k++;
    return n_valid;
}
