/*
 * The channel of docs/channel-model.md ("Received power of one sample", steps 1-5), once: the
 * per-sweep state (NLOS chain, AR(1) shadowing, per-sweep ray phases), one Gilbert-Elliott
 * transition per antenna step, and the received power of one sample. arrest-synth's trace
 * generator (synth_run) and the closed-loop sweeps of arrest-emulate (synth_channel_sweep) both
 * use it, each with its own random streams; the environment presets are here too.
 */
#include <math.h>
#include <string.h>

#include "arrest/config.h"
#include "synth_model.h"
#include "synth_rng.h"

#define PI 3.14159265358979323846
#define NBINS ARREST_SWEEP_BINS

/* a unit phasor of uniformly random phase */
static void random_phasor(synth_rng_t *rng, double *re, double *im)
{
    double a = 2.0 * PI * synth_rng_uniform(rng);
    *re = cos(a);
    *im = sin(a);
}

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

void synth_channel_init_streams(synth_channel_t *ch, const synth_config_t *cfg,
                                const synth_pattern_t *pat, uint64_t seed, int s_nlos,
                                int s_shadow, int s_phase, int s_loss)
{
    memset(ch, 0, sizeof(*ch));
    ch->cfg = cfg;
    ch->pat = pat;
    synth_rng_seed(&ch->r_nlos, seed, (uint64_t)s_nlos);
    synth_rng_seed(&ch->r_shadow, seed, (uint64_t)s_shadow);
    synth_rng_seed(&ch->r_phase, seed, (uint64_t)s_phase);
    synth_rng_seed(&ch->r_loss, seed, (uint64_t)s_loss);
}

void synth_channel_init(synth_channel_t *ch, const synth_config_t *cfg, const synth_pattern_t *pat,
                        uint64_t seed)
{
    synth_channel_init_streams(ch, cfg, pat, seed, ST_CH_NLOS, ST_CH_SHADOW, ST_CH_PHASE,
                               ST_CH_LOSS);
}

int synth_channel_step_of_bin(const synth_channel_t *ch, int bin)
{
    int cw = (ch->k & 1) != 0;
    return cw ? (NBINS - bin) % NBINS : bin;
}

void synth_channel_begin_sweep(synth_channel_t *ch)
{
    const synth_config_t *cfg = ch->cfg;
    double u = synth_rng_uniform(&ch->r_nlos);
    double n = synth_rng_normal(&ch->r_shadow);
    int i;
    if (ch->k > 0) {
        if (!ch->nlos && u < cfg->nlos_enter) {
            ch->nlos = 1;
        } else if (ch->nlos && u < cfg->nlos_exit) {
            ch->nlos = 0;
        }
        ch->shadow_sweep = cfg->sweep_corr * ch->shadow_sweep +
                           sqrt(1.0 - cfg->sweep_corr * cfg->sweep_corr) * cfg->sweep_sigma_db * n;
    } else {
        ch->shadow_sweep = cfg->sweep_sigma_db * n;
    }
    for (i = 0; i < cfg->n_rays; i++) {
        if (!cfg->rays[i].per_sample) {
            random_phasor(&ch->r_phase, &ch->ray_re[i], &ch->ray_im[i]);
        }
    }
}

void synth_channel_ge_step(synth_channel_t *ch)
{
    const synth_config_t *cfg = ch->cfg;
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

/* step 2: the direct ray with the gain at its offset, the other rays added coherently; ps holds
 * this sample's phasors of the per-sample rays (in ray order), sw the sweep's of the others */
static double ray_power_db(const synth_channel_t *ch, int nlos, const double *sw, const double *ps,
                           double plos, double beta, double phi)
{
    const synth_config_t *cfg = ch->cfg;
    const synth_pattern_t *pat = ch->pat;
    double re, im = 0.0, pp;
    int i;
    if (cfg->n_rays == 0) {
        return plos - (nlos ? cfg->nlos_db : 0.0) + synth_pattern_gain(pat, beta - phi);
    }
    re = pow(10.0, (plos - (nlos ? cfg->nlos_db : 0.0) + synth_pattern_gain(pat, beta - phi)) /
                       20.0);
    for (i = 0; i < cfg->n_rays; i++) {
        const double *z = cfg->rays[i].per_sample ? ps : sw;
        double a = pow(10.0, (plos + cfg->rays[i].rel_db +
                              synth_pattern_gain(pat, beta + cfg->rays[i].angle_deg - phi)) /
                                 20.0);
        re += a * z[0];
        im += a * z[1];
        ps += cfg->rays[i].per_sample ? 2 : 0;
        sw += cfg->rays[i].per_sample ? 0 : 2;
    }
    pp = re * re + im * im;
    return pp > 1e-30 ? 10.0 * log10(pp) : -300.0;
}

/* The draws of one sample, in the layout of synth_channel_rec_len(): the shadowing
 * shadow_sweep + sigma N(0, 1), or NaN if the Gilbert-Elliott loss takes it (then nothing else
 * about it matters); the soft-edge uniform (if soft_db > 0); the per-sample ray phasors. */
static void draw_sample(synth_channel_t *ch, double *rec)
{
    const synth_config_t *cfg = ch->cfg;
    double nsh = synth_rng_normal(&ch->r_shadow);
    double u_soft = synth_rng_uniform(&ch->r_loss);
    double u_ge = synth_rng_uniform(&ch->r_loss);
    int i;
    *rec++ = u_ge < (ch->ge_bad ? cfg->ge_loss_bad : cfg->ge_loss_good)
                 ? NAN
                 : ch->shadow_sweep + cfg->sigma_db * nsh;
    if (cfg->soft_db > 0.0) {
        *rec++ = u_soft;
    }
    for (i = 0; i < cfg->n_rays; i++) {
        if (cfg->rays[i].per_sample) {
            random_phasor(&ch->r_phase, &rec[0], &rec[1]);
            rec += 2;
        }
    }
}

/* Doubles of one sample's draws (draw_sample) */
static size_t sample_len(const synth_config_t *cfg)
{
    size_t n = cfg->soft_db > 0.0 ? 2 : 1;
    int i;
    for (i = 0; i < cfg->n_rays; i++) {
        n += cfg->rays[i].per_sample ? 2 : 0;
    }
    return n;
}

/* One sample from its draws (draw_sample) and the sweep's (nlos, sw: the per-sweep phasors);
 * lp = 10 eta log10(max(d, d_min)), the path loss of its distance. */
static int sample_from_rec(const synth_channel_t *ch, int nlos, const double *sw,
                           const double *rec, double lp, double beta, double phi, int *rssi)
{
    const synth_config_t *cfg = ch->cfg;
    double noise = rec[0];
    double u_soft = cfg->soft_db > 0.0 ? rec[1] : 0.0;
    const double *ps = rec + (cfg->soft_db > 0.0 ? 2 : 1);
    /* step 1: path loss of the sweep average (eq. (6)) minus the pattern's mean gain: the power
     * at boresight; each ray then gets the gain at its own arrival offset */
    double plos = cfg->p_ref_dbm - lp - ch->pat->mean_db;
    double pw;
    double r;
    *rssi = 0;
    if (isnan(noise)) {
        return 0; /* the Gilbert-Elliott loss */
    }
    pw = ray_power_db(ch, nlos, sw, ps, plos, beta, phi);
    /* steps 3-5: shadowing, integer RSSI, sensitivity (soft edge), saturation */
    pw += noise;
    r = floor(pw + 0.5);
    if (r < (double)cfg->sens_dbm) {
        return 0;
    }
    if (cfg->soft_db > 0.0 && r < (double)cfg->sens_dbm + cfg->soft_db &&
        u_soft < ((double)cfg->sens_dbm + cfg->soft_db - r) / cfg->soft_db) {
        return 0;
    }
    if (r > (double)cfg->sat_dbm) {
        r = (double)cfg->sat_dbm;
    }
    *rssi = (int)r;
    return 1;
}

/* 10 eta log10(max(d, d_min)) */
static double path_loss_db(const synth_config_t *cfg, double d)
{
    double de = d < cfg->d_min_m ? cfg->d_min_m : d;
    return 10.0 * cfg->eta * log10(de);
}

/* The per-sweep ray phasors, in ray order, as synth_channel_draw_sweep() records them */
static size_t sweep_phasors(const synth_channel_t *ch, double *sw)
{
    size_t n = 0;
    int i;
    for (i = 0; i < ch->cfg->n_rays; i++) {
        if (!ch->cfg->rays[i].per_sample) {
            sw[n++] = ch->ray_re[i];
            sw[n++] = ch->ray_im[i];
        }
    }
    return n;
}

int synth_channel_sample(synth_channel_t *ch, double d, double beta, double phi, int *rssi)
{
    double rec[2 + 2 * SYNTH_MAX_RAYS];
    double sw[2 * SYNTH_MAX_RAYS];
    (void)sweep_phasors(ch, sw);
    draw_sample(ch, rec);
    return sample_from_rec(ch, ch->nlos, sw, rec, path_loss_db(ch->cfg, d), beta, phi, rssi);
}

size_t synth_channel_rec_len(const synth_config_t *cfg)
{
    size_t n = 1;
    int i;
    for (i = 0; i < cfg->n_rays; i++) {
        n += cfg->rays[i].per_sample ? 0 : 2;
    }
    return n + (size_t)NBINS * sample_len(cfg);
}

/* where a sweep record's samples start */
static size_t samples_at(const synth_config_t *cfg)
{
    return synth_channel_rec_len(cfg) - (size_t)NBINS * sample_len(cfg);
}

void synth_channel_draw_sweep(synth_channel_t *ch, double *rec)
{
    const synth_config_t *cfg = ch->cfg;
    size_t per = sample_len(cfg);
    int j;
    synth_channel_begin_sweep(ch);
    rec[0] = ch->nlos ? 1.0 : 0.0;
    (void)sweep_phasors(ch, rec + 1);
    rec += samples_at(cfg);
    for (j = 0; j < NBINS; j++) {
        synth_channel_ge_step(ch);
        draw_sample(ch, rec + (size_t)j * per);
    }
    ch->k++;
}

int synth_channel_sweep_rec(const synth_channel_t *ch, const double *rec, long k,
                            const double *d_m, const double *beta_deg, int *rssi,
                            unsigned char *valid)
{
    const synth_config_t *cfg = ch->cfg;
    size_t per = sample_len(cfg);
    int cw = (k & 1) != 0;
    int nlos = rec[0] != 0.0;
    const double *sw = rec + 1;
    const double *smp = rec + samples_at(cfg);
    double d_last = NAN;
    double lp = 0.0;
    int n_valid = 0;
    int j;
    for (j = 0; j < NBINS; j++) {
        int bin = cw ? (NBINS - j) % NBINS : j;
        double phi = -180.0 + (double)bin * (360.0 / (double)NBINS);
        int got;
        if (!(d_m[bin] == d_last)) { /* a snapshot has one distance: its path loss once */
            d_last = d_m[bin];
            lp = path_loss_db(cfg, d_last);
        }
        got = sample_from_rec(ch, nlos, sw, smp + (size_t)j * per, lp, beta_deg[bin], phi,
                              &rssi[bin]);
        valid[bin] = (unsigned char)got;
        n_valid += got;
    }
    return n_valid;
}

int synth_channel_sweep(synth_channel_t *ch, const double *d_m, const double *beta_deg, int *rssi,
                        unsigned char *valid)
{
    static double rec[SYNTH_CHANNEL_REC_MAX];
    long k = ch->k;
    synth_channel_draw_sweep(ch, rec);
    return synth_channel_sweep_rec(ch, rec, k, d_m, beta_deg, rssi, valid);
}
