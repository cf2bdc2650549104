/*
 * arrest-emulate: one closed-loop run (docs/emulation.md, "The loop").
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emu_fastmath.h"
#include "emu_scan.h"
#include "emulate_sim.h"
#include "synth_rng.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define NB ARREST_SWEEP_BINS

/* Random streams of one run (seed = the run's seed). The channel model uses synth_channel_t's own
 * streams 101-104 of the same seed. */
enum { ST_LEADER = 1, ST_INIT = 2, ST_PICK = 3, ST_NOISE = 4, ST_CTRL = 5, ST_PHASE = 6 };

typedef struct {
    double x, y;   /* position in R_G, m */
    double h_deg;  /* heading in R_G */
    double v;      /* speed over the current period, m/s */
} agent_t;

void emu_leader_plan(const emu_setup_t *s, double *h_deg, double *v, synth_rng_t *rng)
{
    double u1 = synth_rng_uniform(rng);
    double u2 = synth_rng_uniform(rng);
    double u3 = synth_rng_uniform(rng);
    if (s->leader_static) {
        *v = 0.0;
        return;
    }
    if (s->leader == EMU_LEADER_STRAIGHT) {
        return;
    }
    if (u1 < s->leader_reverse_prob) {
        *h_deg = synth_wrap_deg(*h_deg + 180.0);
    } else if (u1 < s->leader_reverse_prob + s->leader_turn_prob) {
        *h_deg = synth_wrap_deg(*h_deg + (2.0 * u2 - 1.0) * s->leader_max_turn_deg);
        *v = s->vl_max_mps * (s->leader_speed_min_frac + u3 * (1.0 - s->leader_speed_min_frac));
    }
}

/* The Leader's heading and speed for the period that starts now (k >= 1). */
static void plan_leader(const emu_setup_t *s, agent_t *l, synth_rng_t *rng)
{
    emu_leader_plan(s, &l->h_deg, &l->v, rng);
}

/* --leader stopgo: phases of 10-30 s of the random path and stops of 5-20 s, from their own
 * stream (one draw per phase), so that the schedule depends on the seed only. */
typedef struct {
    long left;     /* periods left in this phase */
    int stopped;   /* 1: in a stop */
    double v_move; /* the speed to resume with */
} phase_t;

static long phase_len(const emu_setup_t *s, synth_rng_t *rng, double lo_s, double hi_s)
{
    double sec = lo_s + (hi_s - lo_s) * synth_rng_uniform(rng);
    long n = lround(sec / s->dt_s);
    return n < 1 ? 1 : n;
}

/* At the start of period n >= 1: the next phase when this one is over; the Leader's speed. */
static void plan_phase(const emu_setup_t *s, phase_t *ph, agent_t *l, synth_rng_t *rng)
{
    if (--ph->left > 0) {
        return;
    }
    ph->stopped = !ph->stopped;
    if (ph->stopped) {
        ph->v_move = l->v;
        ph->left = phase_len(s, rng, 5.0, 20.0);
    } else {
        l->v = ph->v_move;
        ph->left = phase_len(s, rng, 10.0, 30.0);
    }
}

/* The Leader in the TrackBot's frame R_F (inverse of eq. (1)), given the cosine and sine of the
 * TrackBot's heading. */
static void relative_xy(const agent_t *f, const agent_t *l, double c, double sn, double *xr,
                        double *yr)
{
    double dx = l->x - f->x;
    double dy = l->y - f->y;
    *xr = c * dx + sn * dy;
    *yr = -sn * dx + c * dy;
}

/* relative_xy() as distance and bearing */
static void relative_cs(const agent_t *f, const agent_t *l, double c, double sn, double *d,
                        double *beta_deg)
{
    double xr, yr;
    relative_xy(f, l, c, sn, &xr, &yr);
    *d = sqrt(xr * xr + yr * yr);
    *beta_deg = synth_wrap_deg(atan2(yr, xr) / DEG);
}

/* relative_cs() and the unit vector from the TrackBot to the Leader in R_G */
static void relative(const agent_t *f, const agent_t *l, double *d, double *beta_deg,
                     double *ux, double *uy)
{
    double dx = l->x - f->x;
    double dy = l->y - f->y;
    relative_cs(f, l, cos(f->h_deg * DEG), sin(f->h_deg * DEG), d, beta_deg);
    *ux = *d > 0.0 ? dx / *d : 0.0;
    *uy = *d > 0.0 ? dy / *d : 0.0;
}

/* Antenna step (time order) at which sweep n visits bin `bin`: even sweeps counter-clockwise,
 * odd ones clockwise, as arrest-synth and the prototype (synth_channel_step_of_bin()). */
static int step_of_bin(long n, int bin)
{
    return (n & 1) != 0 ? (NB - bin) % NB : bin;
}

/* The draws of one period's calibration sweep: a uniform (the sample) and a normal (the extra
 * noise) for every bin, in bin order, from their own streams. */
static void calib_draws(synth_rng_t *pick, synth_rng_t *noise, double *uz)
{
    int k;
    for (k = 0; k < NB; k++) {
        uz[2 * k] = synth_rng_uniform(pick);
        uz[2 * k + 1] = synth_rng_normal(noise);
    }
}



/* The nearest calibration distance to d, the first of equals: the index that a scan keeping the
 * first strictly smaller fabs(dist_m[i] - d) returns. The distances ascend and rounding is
 * monotone, so dist_m[i] - d does not decrease with i: with p the first distance >= d, the
 * nearest is p, or p - 1 and any run of equal differences just before it. *p_hint: the p of
 * the last call (a concurrent scan's distance moves little from step to step), checked, else
 * bisection; -1 at first. */
static int calib_nearest(const emu_calib_t *c, double d, int *p_hint)
{
    const double *a = c->dist_m;
    int lo = *p_hint;
    int hi = c->n_dist;
    int j;
    if (d != d) {
        return 0; /* NaN: no difference is smaller than the first */
    }
    if (!(lo >= 0 && lo <= hi && (lo == hi || a[lo] >= d) && (lo == 0 || a[lo - 1] < d))) {
        lo = 0;
        while (lo < hi) {
            int mid = (lo + hi) / 2;
            if (a[mid] >= d) {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        *p_hint = lo;
    }
    if (lo == 0) {
        return 0;
    }
    if (lo < c->n_dist && fabs(a[lo] - d) < fabs(a[lo - 1] - d)) {
        return lo;
    }
    for (j = lo - 1; j > 0 && fabs(a[j - 1] - d) == fabs(a[j] - d); j--) {
    }
    return j;
}

/* One bin of samples_staged() with libm's path loss (what the screened value gives), for a bin
 * whose floor it could not decide: the sample idx of cell. */
static void calib_bin_exact(const emu_setup_t *s, int cell, long idx, double ratio, double z,
                            int *rssi, unsigned char *valid)
{
    const emu_calib_t *c = s->calib;
    double lp = 10.0 * c->eta * log10(ratio);
    double r = (double)c->val[c->first[cell] + idx] - lp + sqrt(s->extra_noise_var_db2) * z + 0.5;
    r = emu_floor(r);
    *valid = 0;
    *rssi = 0;
    if (r < (double)s->sens_dbm) {
        return;
    }
    r = r > (double)s->sat_dbm ? (double)s->sat_dbm : r;
    *valid = 1;
    *rssi = (int)r;
}

/* Section VII-A: r^e = r^s - 10 eta log10(d / d_near) + N(0, sigma^2) for every antenna step, r^s a
 * random calibration sample (or lost slot) at the nearest measured distance and relative angle
 * (rb, emu_rel_bin()) of that bin's configuration; uz holds the two draws of every bin
 * (calib_draws()). In stages: the nearest distance and the ratio bin by bin (calib_nearest()
 * keeps its hint), the drawn sample of each bin, then the path loss (libm's for a snapshot's one
 * distance; emu_log10_approx() for a concurrent scan's distance per bin) and the floors of every
 * bin at once (sim/emu_scan.h), without a branch on the lost slots; a bin whose floor the
 * approximation does not decide is done again by calib_bin_exact(), with libm's log10(). */
static void samples_staged(const emu_setup_t *s, int snapshot, const double *d_m,
                           const int *rb, const double *uz, int *rssi, unsigned char *valid)
{
    static const int16_t none = 0;
    const emu_calib_t *c = s->calib;
    const int16_t *val = c->n_val > 0 ? c->val : &none;
    double ratio[NB];
    double lp[NB];
    int sv[NB];
    double z[NB];
    unsigned char ok[NB];
    unsigned char redo[NB];
    double d_last = NAN;
    double ratio_last = 1.0;
    int di = 0;
    int p_hint = -1;
    int k;
    for (k = 0; k < NB; k++) {
        int ce, o, v;
        long n, total, i;
        if (!(d_m[snapshot ? 0 : k] == d_last)) { /* a snapshot: d_m[0] only */
            double d = d_m[snapshot ? 0 : k];
            double de = d < 0.1 ? 0.1 : d;
            d_last = d;
            di = calib_nearest(c, d, &p_hint);
            ratio_last = de / c->dist_m[di];
        }
        ce = di * NB + rb[k];
        n = c->count[ce];
        total = n + (long)c->lost[ce];
        i = (long)(uz[2 * k] * (double)total);
        /* a lost slot (else) reads the first sample instead, then drops it: no branch, which
         * the lost slots, at random, would mispredict */
        o = (total != 0) & (i < n);
        v = val[(c->first[ce] + i) & -(long)o];
        ok[k] = (unsigned char)o;
        sv[k] = v & -o;
        z[k] = uz[2 * k + 1];
        ratio[k] = ratio_last;
    }
    if (snapshot || !(fabs(c->eta) <= 100.0)) {
        /* libm's path loss, once a distance: a snapshot's one distance, or an eta beyond the
         * approximation's bound (10 |eta| EMU_LOG10_ERR |log10| < 1e-9 dB needs |eta| <= 100) */
        for (k = 0; k < NB; k++) {
            lp[k] = k > 0 && ratio[k] == ratio[k - 1] ? lp[k - 1] : 10.0 * c->eta * log10(ratio[k]);
        }
    } else {
        emu_scan_pathloss(ratio, 10.0 * c->eta, lp);
    }
    if (emu_scan_floor(sv, ok, lp, z, sqrt(s->extra_noise_var_db2), (double)s->sens_dbm,
                       (double)s->sat_dbm, rssi, valid, redo) == 0) {
        return;
    }
    p_hint = -1;
    for (k = 0; k < NB; k++) {
        if (redo[k]) {
            /* the bin's cell and slot again (the same values) */
            int ce = calib_nearest(c, d_m[snapshot ? 0 : k], &p_hint) * NB + rb[k];
            long total = (long)c->count[ce] + (long)c->lost[ce];
            calib_bin_exact(s, ce, (long)(uz[2 * k] * (double)total), ratio[k], z[k], &rssi[k],
                            &valid[k]);
        }
    }
}

/* ---- the draws of a run, once for every setting and strategy of the same seed ------------- */

/* Doubles of one period's draws */
static size_t period_len(const emu_setup_t *s)
{
    return s->source == EMU_SRC_MODEL ? synth_channel_rec_len(s->chan) : (size_t)(2 * NB);
}

int emu_cache_init(emu_cache_t *c, int slots, size_t max_bytes)
{
    memset(c, 0, sizeof(*c));
    c->seed = calloc((size_t)(slots > 0 ? slots : 1), sizeof(*c->seed));
    c->rec = calloc((size_t)(slots > 0 ? slots : 1), sizeof(*c->rec));
    if (c->seed == NULL || c->rec == NULL) {
        emu_cache_free(c);
        return -1;
    }
    c->slots = slots;
    c->max_bytes = max_bytes;
    return 0;
}

void emu_cache_free(emu_cache_t *c)
{
    int i;
    for (i = 0; i < c->used; i++) {
        free(c->rec[i]);
    }
    free(c->seed);
    free(c->rec);
    memset(c, 0, sizeof(*c));
}

/* Every period's draws of seed `seed`, from the cache or drawn now into it; NULL when it is full
 * (the run then draws as it goes: the same values). */
static const double *cache_get(const emu_setup_t *s, uint64_t seed)
{
    emu_cache_t *c = s->cache;
    size_t per = period_len(s);
    size_t bytes = per * (size_t)s->periods * sizeof(double);
    synth_rng_t pick;
    synth_rng_t noise;
    synth_channel_t ch;
    double *rec;
    long n;
    int i;
    if (c == NULL || s->source == EMU_SRC_CTRL) {
        return NULL;
    }
    for (i = 0; i < c->used; i++) {
        if (c->seed[i] == seed) {
            return c->rec[i];
        }
    }
    if (c->used == c->slots || (c->periods != 0 && c->periods != s->periods) ||
        bytes > c->max_bytes - c->bytes || (rec = malloc(bytes)) == NULL) {
        return NULL;
    }
    synth_rng_seed(&pick, seed, ST_PICK);
    synth_rng_seed(&noise, seed, ST_NOISE);
    if (s->source == EMU_SRC_MODEL) {
        synth_channel_init(&ch, s->chan, s->spat, seed);
    }
    for (n = 0; n < s->periods; n++) {
        if (s->source == EMU_SRC_MODEL) {
            synth_channel_draw_sweep(&ch, rec + (size_t)n * per);
        } else {
            calib_draws(&pick, &noise, rec + (size_t)n * per);
        }
    }
    c->periods = s->periods;
    c->seed[c->used] = seed;
    c->rec[c->used++] = rec;
    c->bytes += bytes;
    return rec;
}

/* One closed-loop run's state: the tracker, the channel, the random streams, both robots. */
typedef struct {
    arrest_tracker_t trk;
    synth_channel_t ch;
    arrest_sweep_t sw;
    synth_rng_t r_leader;
    synth_rng_t r_init;
    synth_rng_t r_pick;
    synth_rng_t r_noise;
    synth_rng_t r_ctrl;
    synth_rng_t r_phase;
    phase_t ph;
    agent_t l;
    agent_t f;
    agent_t l0; /* the last period's start: positions, heading and speed of both robots */
    agent_t f0;
    double v_prev;
    double ang_sigma; /* the normal of the angle error with E|e| = ctrl_angle_err */
    emu_link_t lk;    /* the serial link (s->link.on) */
    const double *draws; /* every period's channel draws (cache_get()), or NULL: drawn in buf */
    double buf[SYNTH_CHANNEL_REC_MAX > 2 * NB ? SYNTH_CHANNEL_REC_MAX : 2 * NB];
} run_t;

/* The tracker, the streams, the channel; the start: TrackBot at the origin heading along x, the
 * Leader init_dist_m away at a random bearing, with a random heading and a random speed. */
static int run_start(const emu_setup_t *s, uint64_t seed, run_t *R, char *err, size_t errlen)
{
    arrest_err_t e = arrest_tracker_init(&R->trk, &s->tcfg, s->pattern);
    double u_b, u_h, u_v, b;
    if (e != ARREST_OK) {
        snprintf(err, errlen, "the tracker refused its configuration: %s", arrest_strerror(e));
        return -1;
    }
    synth_rng_seed(&R->r_leader, seed, ST_LEADER);
    synth_rng_seed(&R->r_init, seed, ST_INIT);
    synth_rng_seed(&R->r_pick, seed, ST_PICK);
    synth_rng_seed(&R->r_noise, seed, ST_NOISE);
    synth_rng_seed(&R->r_ctrl, seed, ST_CTRL);
    synth_rng_seed(&R->r_phase, seed, ST_PHASE);
    memset(&R->ph, 0, sizeof(R->ph));
    R->ph.left = phase_len(s, &R->r_phase, 10.0, 30.0);
    if (s->source == EMU_SRC_MODEL) {
        synth_channel_init(&R->ch, s->chan, s->spat, seed);
    }
    if (s->link.on) {
        emu_link_init(&R->lk, &s->link, seed);
    }
    R->draws = cache_get(s, seed);
    R->v_prev = 0.0;
    R->ang_sigma = s->ctrl_angle_err_deg * sqrt(PI / 2.0);
    u_b = synth_rng_uniform(&R->r_init);
    u_h = synth_rng_uniform(&R->r_init);
    u_v = synth_rng_uniform(&R->r_init);
    b = (-180.0 + 360.0 * u_b) * DEG;
    memset(&R->f, 0, sizeof(R->f));
    memset(&R->l, 0, sizeof(R->l));
    memset(&R->f0, 0, sizeof(R->f0));
    memset(&R->l0, 0, sizeof(R->l0));
    R->l.x = s->init_dist_m * cos(b);
    R->l.y = s->init_dist_m * sin(b);
    R->l.h_deg = -180.0 + 360.0 * u_h;
    R->l.v = s->leader_static ? 0.0
                              : s->vl_max_mps * (s->leader_speed_min_frac +
                                                 u_v * (1.0 - s->leader_speed_min_frac));
    return 0;
}

/* Section X-B: d^m = d - e_d, e_d ~ N(mean, sd^2); theta^m = theta + e_a, e_a ~ N(0, sigma^2)
 * with E|e_a| = the chosen mean absolute angle error. */
static arrest_err_t run_ctrl(const emu_setup_t *s, run_t *R, double d, double beta, int dark,
                             arrest_tracker_result_t *res)
{
    double zd = synth_rng_normal(&R->r_ctrl);
    double za = synth_rng_normal(&R->r_ctrl);
    double dm = d - (s->ctrl_dist_err_m + s->ctrl_dist_sd_m * zd);
    double am = synth_wrap_deg(beta + R->ang_sigma * za);
    arrest_real_t amr;
    if (dm < 0.01) {
        dm = 0.01; /* a distance observation is positive */
    }
    /* wrapped again in the library's real type: 179.99999999 would round to 180.0f, which the
     * library (rightly) refuses as outside [-180, 180) */
    amr = arrest_wrap_deg((arrest_real_t)am);
    if (amr >= ARREST_R(180.0)) {
        amr = ARREST_R(-180.0);
    }
    if (dark) {
        dm = NAN; /* nothing observed: the tracker predicts */
    }
    return arrest_tracker_step_obs(&R->trk, (arrest_real_t)dm, amr, (arrest_real_t)R->v_prev, 0,
                                   res);
}

/* run_geometry() of a concurrent scan for the calibration pool: the distances and the
 * relative-angle bins of every bin at once (sim/emu_scan.h). */
static void geometry_pool_moving(const emu_setup_t *s, const run_t *R, long n, double cf,
                                 double sf, double cl, double sl, double *dk, int *rb)
{
    emu_scan_geo_t g;
    g.f0x = R->f0.x;
    g.f0y = R->f0.y;
    g.f0v = R->f0.v;
    g.l0x = R->l0.x;
    g.l0y = R->l0.y;
    g.l0v = R->l0.v;
    g.cf = cf;
    g.sf = sf;
    g.cl = cl;
    g.sl = sl;
    g.dt_s = s->dt_s;
    g.odd = (n & 1) != 0;
    emu_scan_geometry(&g, dk, rb);
}

/* The geometry each bin of period n's sweep saw: the snapshot at t_n, or with a concurrent scan
 * the robots' positions when the antenna was at that bin during the last period. Distances dk
 * and, for the channel model, bearings bk; for the calibration pool the relative-angle bins rb
 * (emu_rel_bin()) instead of the bearings, and of a snapshot's one distance dk[0] only. */
static void run_geometry(const emu_setup_t *s, const run_t *R, long n, double d, double beta,
                         double *dk, double *bk, int *rb)
{
    int pool = s->source == EMU_SRC_CALIB;
    int moving = s->scan_concurrent && n > 0;
    /* the headings of the last period's straight segments: the same for every bin */
    double cf = moving ? cos(R->f0.h_deg * DEG) : 0.0;
    double sf = moving ? sin(R->f0.h_deg * DEG) : 0.0;
    double cl = moving ? cos(R->l0.h_deg * DEG) : 0.0;
    double sl = moving ? sin(R->l0.h_deg * DEG) : 0.0;
    int k;
    if (pool && moving) {
        geometry_pool_moving(s, R, n, cf, sf, cl, sl, dk, rb);
        return;
    }
    if (pool) {
        dk[0] = d; /* a snapshot's one distance (samples_staged() reads no other) */
        emu_rel_bins_snapshot(beta, rb);
        return;
    }
    for (k = 0; k < NB; k++) {
        if (moving) {
            /* bin k was visited at step j of the revolution that took the last period, while
             * both robots moved along their straight segments */
            double tau = ((double)step_of_bin(n, k) + 0.5) / (double)NB * s->dt_s;
            agent_t fa = R->f0;
            agent_t la = R->l0;
            fa.x += R->f0.v * tau * cf;
            fa.y += R->f0.v * tau * sf;
            la.x += R->l0.v * tau * cl;
            la.y += R->l0.v * tau * sl;
            relative_cs(&fa, &la, cf, sf, &dk[k], &bk[k]);
        } else {
            dk[k] = d;
            bk[k] = beta;
        }
    }
    if (pool && !moving) {
        emu_rel_bins_snapshot(beta, rb);
    }
}

/* The records of period n's revolution (the last period, [t_(n-1), t_n]) through the serial
 * link into the sweep (sim/link_delay.h). */
static void run_link(const emu_setup_t *s, run_t *R, long n, int dark, const int *rssi,
                     unsigned char *valid, emu_step_t *st)
{
    int bin_of[NB];
    int v[NB];
    int k;
    for (k = 0; k < NB; k++) {
        bin_of[step_of_bin(n, k)] = k;
        v[k] = rssi[k] < ARREST_RSSI_MIN_DBM ? ARREST_RSSI_MIN_DBM : rssi[k];
        v[k] = v[k] > ARREST_RSSI_MAX_DBM ? ARREST_RSSI_MAX_DBM : v[k];
        if (dark) {
            valid[k] = 0;
        }
    }
    emu_link_sweep(&R->lk, (double)(n - 1) * s->dt_s * 1000.0, s->dt_s * 1000.0, bin_of, valid, v,
                   &R->sw, &st->link);
}

/* One period's sweep from the channel (calibration pool or model) through the tracker. */
static arrest_err_t run_sweep(const emu_setup_t *s, run_t *R, long n, double d, double beta,
                              int dark, emu_step_t *st, arrest_tracker_result_t *res)
{
    int rssi[NB];
    unsigned char valid[NB];
    double dk[NB];
    double bk[NB];
    int rb[NB];
    const double *draws = R->draws != NULL ? R->draws + (size_t)n * period_len(s) : R->buf;
    run_geometry(s, R, n, d, beta, dk, bk, rb);
    if (R->draws == NULL) {
        if (s->source == EMU_SRC_CALIB) {
            calib_draws(&R->r_pick, &R->r_noise, R->buf);
        } else {
            synth_channel_draw_sweep(&R->ch, R->buf);
        }
    }
    if (s->source == EMU_SRC_CALIB) {
        samples_staged(s, !(s->scan_concurrent && n > 0), dk, rb, draws, rssi, valid);
    } else {
        (void)synth_channel_sweep_rec(&R->ch, draws, n, dk, bk, rssi, valid);
    }
    arrest_sweep_init(&R->sw);
    if (s->link.on) {
        run_link(s, R, n, dark, rssi, valid, st);
    }
    if (!dark && !s->link.on) {
        /* one sample per bin at most: what arrest_sweep_add_bin() would make of them, without
         * its checks per bin (the bins and the clamped values are in range) */
        int nv = emu_scan_fill(rssi, valid, ARREST_RSSI_MIN_DBM, ARREST_RSSI_MAX_DBM, R->sw.sum,
                               R->sw.count);
        R->sw.n_valid = (uint16_t)nv;
        R->sw.n_samples = (uint32_t)nv;
    }
    st->n_valid = R->sw.n_valid;
    if (s->scan_concurrent && n > 0) {
        /* what the controller knows of the scan: one revolution over the last period, in the
         * direction of step_of_bin() */
        arrest_sweep_timing_t tm;
        (void)arrest_motion_timing_revolution(&tm, (arrest_real_t)s->dt_s, ARREST_R(0.0), 0,
                                              (n & 1) != 0 ? -1 : 1);
        return arrest_tracker_step_timed(&R->trk, &R->sw, &tm, (arrest_real_t)R->v_prev, 0, res);
    }
    return arrest_tracker_step_timed(&R->trk, &R->sw, NULL, (arrest_real_t)R->v_prev, 0, res);
}

/* The truth of period n (before the tracker runs). */
static void run_truth(const run_t *R, const emu_setup_t *s, long n, int dark, double d,
                      double beta, double ux, double uy, emu_step_t *st)
{
    const agent_t *l = &R->l;
    memset(st, 0, sizeof(*st));
    st->period = n;
    st->t_s = (double)n * s->dt_s;
    st->leader_x = l->x;
    st->leader_y = l->y;
    st->leader_heading_deg = l->h_deg;
    st->leader_speed_mps = l->v;
    st->trackbot_x = R->f.x;
    st->trackbot_y = R->f.y;
    st->trackbot_heading_deg = R->f.h_deg;
    st->true_d_m = d;
    st->true_aoa_deg = beta;
    st->true_v_l_mps = l->v * (cos(l->h_deg * DEG) * ux + sin(l->h_deg * DEG) * uy);
    st->blackout = dark;
    st->leader_stopped = l->v == 0.0;
}

/* What the tracker made of period n, and its errors. */
static void run_result(const arrest_tracker_result_t *res, double d, double beta, emu_step_t *st)
{
    st->flags = res->flags;
    st->d_obs_m = (double)res->d_obs_m;
    st->aoa_obs_deg = (double)res->aoa_obs_deg;
    st->have_est = (res->flags & ARREST_TRK_NO_STATE) == 0;
    st->d_est_m = (double)res->x_post[0];
    st->aoa_est_deg = (double)res->x_post[2];
    st->v_l_est_mps = (double)res->v_l_est_mps;
    st->err_d_m = st->d_est_m - d;
    st->err_aoa_deg = synth_wrap_deg(st->aoa_est_deg - beta);
    st->err_v_l_mps = st->v_l_est_mps - st->true_v_l_mps;
    st->turn_deg = (double)res->turn_deg;
    st->v_f_cmd_mps = (double)res->v_f_cmd_mps;
    st->mode = res->mode;
    st->v_l_var = (double)res->v_l_var;
    st->blend_w = (double)res->blend_w;
}

/* PRICE: turn, then drive at the command (at most v_F^max) for the period, while the Leader
 * moves on its own straight segment. */
static void run_move(const emu_setup_t *s, run_t *R, const emu_step_t *st)
{
    double v = st->v_f_cmd_mps;
    agent_t *f = &R->f;
    agent_t *l = &R->l;
    v = v < -s->vf_max_mps ? -s->vf_max_mps : (v > s->vf_max_mps ? s->vf_max_mps : v);
    f->h_deg = synth_wrap_deg(f->h_deg + st->turn_deg);
    f->v = v;
    R->f0 = *f;
    R->l0 = *l;
    f->x += v * s->dt_s * cos(f->h_deg * DEG);
    f->y += v * s->dt_s * sin(f->h_deg * DEG);
    l->x += l->v * s->dt_s * cos(l->h_deg * DEG);
    l->y += l->v * s->dt_s * sin(l->h_deg * DEG);
    R->v_prev = v;
}

int emu_run(const emu_setup_t *s, uint64_t seed, emu_step_fn fn, void *user, char *err,
            size_t errlen)
{
    static run_t R;
    long n;

    if (run_start(s, seed, &R, err, errlen) != 0) {
        return -1;
    }
    for (n = 0; n < s->periods && !(s->stop && *s->stop); n++) {
        emu_step_t st;
        arrest_tracker_result_t res;
        double d, beta, ux, uy;
        arrest_err_t e;
        int rc;
        int dark = s->leader == EMU_LEADER_BLACKOUT &&
                   n % EMU_BLACKOUT_EVERY >= EMU_BLACKOUT_EVERY - EMU_BLACKOUT_LEN;
        /* 1. the Leader decides its motion for this period (it does not depend on the TrackBot) */
        if (n > 0 && s->leader == EMU_LEADER_STOPGO) {
            plan_phase(s, &R.ph, &R.l, &R.r_phase);
        }
        if (n > 0) {
            plan_leader(s, &R.l, &R.r_leader);
        }
        if (R.ph.stopped) {
            R.l.v = 0.0; /* plan_leader may have redrawn the speed for a turn in place */
        }
        /* 2. the scan: the sweep (or the external observation) of the configuration at t_n */
        relative(&R.f, &R.l, &d, &beta, &ux, &uy);
        run_truth(&R, s, n, dark, d, beta, ux, uy, &st);
        if (s->source == EMU_SRC_CTRL) {
            st.n_valid = -1;
            e = run_ctrl(s, &R, d, beta, dark, &res);
        } else {
            e = run_sweep(s, &R, n, d, beta, dark, &st, &res);
        }
        if (e != ARREST_OK) {
            snprintf(err, errlen, "tracker step failed at period %ld: %s", n, arrest_strerror(e));
            return -1;
        }
        run_result(&res, d, beta, &st);
        rc = fn(&st, user);
        if (rc != 0) {
            return rc;
        }
        /* 3. PRICE */
        run_move(s, &R, &st);
    }
    return 0;
}
