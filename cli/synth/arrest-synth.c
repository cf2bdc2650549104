/*
 * arrest-synth: synthetic RSSI traces in the "arrest-trace 1" format (traces/FORMAT.md) from a
 * documented, seedable channel and motion model (docs/channel-model.md).
 *
 *   arrest-synth [OPTION]...            a trace on standard output (or -o FILE)
 *   arrest-synth --dump-pattern         the antenna pattern in the pattern file format
 *   arrest-synth --spin [OPTION]...     calibration spins for arrest-pattern (synth_spin.c)
 *
 * Every model parameter is an option; all of them, with their values, are echoed into the trace's
 * first line, so the trace can be remade exactly. The output depends only on the options: the same
 * seed gives the same bytes on every machine, in the float and the double build of the library.
 *
 * Exit status: 0 success, 1 runtime error (unreadable pattern file, write error), 2 usage error.
 */
#include <errno.h>
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arrest/arrest.h"
#include "arrest/sweep.h"
#include "cliutil.h"
#include "csv.h"
#include "synth_model.h"
#include "synth_pattern.h"
#include "synth_spin.h"

#define PROG "arrest-synth"
#define usage_error(...) cli_usage_error(PROG, __VA_ARGS__)

/* ---- the options ----------------------------------------------------------------------------- */

enum {
    O_SEED,
    O_SWEEPS,
    O_DT,
    O_SCAN,
    O_BEACON,
    O_FIRST_REV,
    O_DRIVE,
    O_PATTERN,
    O_PREF,
    O_ETA,
    O_DMIN,
    O_SIGMA,
    O_SWEEP_SIGMA,
    O_SWEEP_CORR,
    O_RAYS,
    O_NLOS_DB,
    O_NLOS_ENTER,
    O_NLOS_EXIT,
    O_SENS,
    O_SOFT,
    O_SAT,
    O_GE_PGB,
    O_GE_PBG,
    O_GE_LG,
    O_GE_LB,
    O_AREA_X,
    O_AREA_Y,
    O_INIT_DIST,
    O_INIT_DIR,
    O_INIT_BEARING,
    O_L_MODE,
    O_L_HEADING,
    O_L_SPEED,
    O_L_SPEED_MIN,
    O_L_TURN_P,
    O_L_MAX_TURN,
    O_L_REV_P,
    O_F_MODE,
    O_F_SPEED,
    O_F_TURN_P,
    O_F_MAX_TURN,
    O_F_REV_P,
    O_FOLLOW_DIST,
    O_FOLLOW_NOISE,
    O_OBSTACLE_P,
    O_CALIB,
    O_CALIB_SWEEPS,
    N_MODEL_OPTS, /* the options above are model parameters, echoed into the first line */
    O_ENV = N_MODEL_OPTS,
    O_OUTPUT,
    O_DUMP_PATTERN,
    O_HELP,
    O_VERSION,
    N_OPTS
};

typedef struct {
    const char *name;
    const char *def; /* default value (model options) */
    const char *arg; /* argument name in --help */
    const char *help;
} opt_desc_t;

static const opt_desc_t opts[N_OPTS] = {
    [O_SEED] = { "seed", "1", "N", "random seed, unsigned 64-bit integer" },
    [O_SWEEPS] = { "sweeps", "300", "N", "tracking mode: number of sweeps (decision periods)" },
    [O_DT] = { "dt-s", "1", "S", "decision period: time between the starts of two sweeps, s" },
    [O_SCAN] = { "scan-s", "1", "S", "duration of one 360-degree antenna revolution, s (<= dt)" },
    [O_BEACON] = { "beacon-hz", "200", "HZ", "Leader's beacon rate, 1/s (period rounded to 1 us)" },
    [O_FIRST_REV] = { "first-rev", "ccw", "ccw|cw",
                      "direction of the first revolution; they alternate" },
    [O_DRIVE] = { "drive", "continuous", "continuous|after-scan",
                  "the chassis drives during the whole period,\nor only after the scan" },
    [O_PATTERN] = { "pattern", "model", "FILE",
                    "antenna gain pattern file (angle_deg,gain_db), or 'model': the built-in\n"
                    "5 dBi / 70 deg HPBW model at 1 deg" },
    [O_PREF] = { "p-ref-dbm", "-40", "DBM", "P_ref: sweep-average received power at 1 m, dBm" },
    [O_ETA] = { "eta", "2", "X", "path-loss exponent (> 0)" },
    [O_DMIN] = { "d-min-m", "0.1", "M", "smaller distances count as this in the path loss, m" },
    [O_SIGMA] = { "sigma-db", "2", "DB", "per-sample log-normal shadowing std, dB" },
    [O_SWEEP_SIGMA] = { "sweep-sigma-db", "0", "DB",
                        "per-sweep shadowing std (AR(1) over sweeps), dB" },
    [O_SWEEP_CORR] = { "sweep-corr", "0.9", "RHO",
      "AR(1) coefficient of the per-sweep shadowing, [0,1]" },
    [O_RAYS] = { "rays", "none", "LIST",
                 "multipath rays 'REL_DB:ANGLE_DEG[:sample|sweep],...', at most 8, or\n"
                 "'none': power relative to the direct ray, dB; arrival offset from the\n"
                 "Leader's bearing, CCW deg; random phase redrawn every sample or\n"
                 "every sweep (default sweep)" },
    [O_NLOS_DB] = { "nlos-db", "0", "DB", "attenuation of the direct ray in NLOS stretches, dB" },
    [O_NLOS_ENTER] = { "nlos-enter", "0", "P", "per-sweep probability of entering NLOS" },
    [O_NLOS_EXIT] = { "nlos-exit", "1", "P", "per-sweep probability of leaving NLOS" },
    [O_SENS] = { "sensitivity-dbm", "-97", "DBM",
      "radio sensitivity: lower RSSI is lost, integer dBm" },
    [O_SOFT] = { "soft-db", "0", "DB",
                 "soft sensitivity edge: loss falls linearly from 1 at the sensitivity to 0\n"
                 "this many dB above it (0: hard edge)" },
    [O_SAT] = { "saturation-dbm", "-10", "DBM",
      "radio saturation: higher RSSI reads as it, integer dBm" },
    [O_GE_PGB] = { "ge-p-gb", "0", "P", "Gilbert-Elliott loss: P(good -> bad) per antenna step" },
    [O_GE_PBG] = { "ge-p-bg", "1", "P", "Gilbert-Elliott loss: P(bad -> good) per antenna step" },
    [O_GE_LG] = { "ge-loss-good", "0", "P", "loss probability of a beacon in the good state" },
    [O_GE_LB] = { "ge-loss-bad", "1", "P", "loss probability of a beacon in the bad state" },
    [O_AREA_X] = { "area-x-m", "20", "M", "area (centred on the origin of R_G): width along x, m" },
    [O_AREA_Y] = { "area-y-m", "20", "M", "area: height along y, m" },
    [O_INIT_DIST] = { "init-dist-m", "3", "M", "initial TrackBot-Leader distance, m" },
    [O_INIT_DIR] = { "init-dir-deg", "0", "DEG",
                     "initial direction TrackBot -> Leader in R_G, CCW deg\n"
                     "(their midpoint at the centre)" },
    [O_INIT_BEARING] = { "init-bearing-deg", "random", "DEG|random",
                         "initial Leader bearing in the TrackBot frame, CCW deg" },
    [O_L_MODE] = { "leader-mode", "random", "static|straight|random", "Leader motion" },
    [O_L_HEADING] = { "leader-heading-deg", "random", "DEG|random",
      "Leader's initial heading in R_G, deg" },
    [O_L_SPEED] = { "leader-speed-mps", "0.3", "V", "Leader speed (random mode: maximum), m/s" },
    [O_L_SPEED_MIN] = { "leader-speed-min-mps", "0.3", "V",
                        "random mode: speeds drawn uniformly in [min, speed], m/s" },
    [O_L_TURN_P] = { "leader-turn-prob", "0.2", "P", "per-period probability of a random turn" },
    [O_L_MAX_TURN] = { "leader-max-turn-deg", "90", "DEG",
      "random turns uniform in [-max, max], deg" },
    [O_L_REV_P] = { "leader-reverse-prob", "0.02", "P",
      "per-period probability of a full reversal" },
    [O_F_MODE] = { "trackbot-mode", "static", "static|straight|random|follow",
                   "TrackBot's scripted motion (follow: oracle pursuit on the true geometry,\n"
                   "not the ARREST controller)" },
    [O_F_SPEED] = { "trackbot-speed-mps", "0.5", "V", "TrackBot speed (follow: maximum), m/s" },
    [O_F_TURN_P] = { "trackbot-turn-prob", "0.2", "P",
      "random mode: per-period probability of a turn" },
    [O_F_MAX_TURN] = { "trackbot-max-turn-deg", "90", "DEG",
      "random mode: turns uniform in [-max, max]" },
    [O_F_REV_P] = { "trackbot-reverse-prob", "0.02", "P",
      "random mode: probability of a reversal" },
    [O_FOLLOW_DIST] = { "follow-dist-m", "1.5", "M",
      "follow mode: distance the TrackBot closes to, m" },
    [O_FOLLOW_NOISE] = { "follow-turn-noise-deg", "0", "DEG",
      "follow mode: std of the turn error, deg" },
    [O_OBSTACLE_P] = { "obstacle-prob", "0", "P",
                       "per-period probability that an obstacle stops the moving TrackBot" },
    [O_CALIB] = { "calib", "none", "D1,D2,...",
                  "calibration mode: static pair, calib-sweeps sweeps at each distance (m),\n"
                  "random bearing per distance; 'none': tracking mode" },
    [O_CALIB_SWEEPS] = { "calib-sweeps", "5", "K", "calibration mode: sweeps per distance" },
    [O_ENV] = { "env", NULL, "NAME", "environment preset (open, hallway, office, home), applied\n"
                                     "before the other options" },
    [O_OUTPUT] = { "output", NULL, "FILE", "write the trace to FILE instead of standard output" },
    [O_DUMP_PATTERN] = { "dump-pattern", NULL, NULL,
                         "write the pattern (see --pattern) in the pattern file format, exit" },
    [O_HELP] = { "help", NULL, NULL, "this help, exit" },
    [O_VERSION] = { "version", NULL, NULL, "version, exit" },
};

/* ---- environment presets (docs/channel-model.md, "Environment presets") --------------------- */

typedef struct {
    const char *name;
    const char *what;
    const char *const *settings; /* "option=value", NULL-terminated */
} preset_t;

static const char *const preset_open[] = {
    "eta=2.0", "sigma-db=2.0", "sweep-sigma-db=0.7", "sweep-corr=0.8",
    "rays=-12:140:sample,-15:-90:sweep", "nlos-db=0", "nlos-enter=0", "nlos-exit=1",
    "ge-p-gb=0.005", "ge-p-bg=0.12", "ge-loss-good=0.01", "ge-loss-bad=0.6",
    "area-x-m=30", "area-y-m=30", "init-dist-m=3",
    "leader-mode=random", "leader-speed-mps=0.5", "leader-speed-min-mps=0.2",
    "leader-turn-prob=0.2", "leader-max-turn-deg=90", "leader-reverse-prob=0.02",
    "trackbot-mode=follow", "trackbot-speed-mps=0.9", "follow-dist-m=1.5",
    "follow-turn-noise-deg=10", "obstacle-prob=0", NULL
};
static const char *const preset_hallway[] = {
    "eta=1.8", "sigma-db=2.5", "sweep-sigma-db=1.2", "sweep-corr=0.9",
    "rays=-5:180:sweep,-8:25:sample,-8:-25:sample", "nlos-db=10", "nlos-enter=0.01",
    "nlos-exit=0.2", "ge-p-gb=0.01", "ge-p-bg=0.08", "ge-loss-good=0.02", "ge-loss-bad=0.8",
    "area-x-m=60", "area-y-m=4", "init-dist-m=3", "init-dir-deg=0",
    "leader-mode=random", "leader-heading-deg=0", "leader-speed-mps=0.5",
    "leader-speed-min-mps=0.3", "leader-turn-prob=0.1", "leader-max-turn-deg=20",
    "leader-reverse-prob=0.03", "trackbot-mode=follow", "trackbot-speed-mps=0.9",
    "follow-dist-m=1.5", "follow-turn-noise-deg=10", "obstacle-prob=0.02", NULL
};
static const char *const preset_office[] = {
    "eta=3.0", "sigma-db=3.0", "sweep-sigma-db=2.0", "sweep-corr=0.9",
    "rays=-4:70:sweep,-6:-110:sample,-9:160:sweep", "nlos-db=12", "nlos-enter=0.04",
    "nlos-exit=0.12", "ge-p-gb=0.03", "ge-p-bg=0.06", "ge-loss-good=0.05", "ge-loss-bad=0.95",
    "area-x-m=15", "area-y-m=10", "init-dist-m=3",
    "leader-mode=random", "leader-speed-mps=0.3", "leader-speed-min-mps=0.1",
    "leader-turn-prob=0.3", "leader-max-turn-deg=120", "leader-reverse-prob=0.05",
    "trackbot-mode=follow", "trackbot-speed-mps=0.55", "follow-dist-m=1.5",
    "follow-turn-noise-deg=15", "obstacle-prob=0.05", NULL
};
static const char *const preset_home[] = {
    "eta=2.5", "sigma-db=2.5", "sweep-sigma-db=1.5", "sweep-corr=0.9",
    "rays=-6:100:sweep,-8:-150:sample", "nlos-db=8", "nlos-enter=0.02", "nlos-exit=0.25",
    "ge-p-gb=0.015", "ge-p-bg=0.07", "ge-loss-good=0.03", "ge-loss-bad=0.85",
    "area-x-m=8", "area-y-m=6", "init-dist-m=2.5",
    "leader-mode=random", "leader-speed-mps=0.3", "leader-speed-min-mps=0",
    "leader-turn-prob=0.3", "leader-max-turn-deg=120", "leader-reverse-prob=0.05",
    "trackbot-mode=random", "trackbot-speed-mps=0.3", "trackbot-turn-prob=0.3",
    "trackbot-max-turn-deg=90", "trackbot-reverse-prob=0.05", "obstacle-prob=0.1", NULL
};

static const preset_t presets[] = {
    { "open", "open ground floor (~30 m x 30 m, pillars), line of sight", preset_open },
    { "hallway", "long hallway (60 m x 4 m stretch), waveguiding, reflections along the axis",
      preset_hallway },
    { "office", "cluttered office (15 m x 10 m), NLOS stretches, strong multipath, severe loss",
      preset_office },
    { "home", "home-like rooms (8 m x 6 m), furniture, obstacles, TrackBot on a random path",
      preset_home },
};
#define N_PRESETS (sizeof(presets) / sizeof(presets[0]))

/* ---- helpers --------------------------------------------------------------------------------- */

static const char *val[N_MODEL_OPTS];

static int find_opt(const char *name, size_t len)
{
    int i;
    for (i = 0; i < N_MODEL_OPTS; i++) {
        if (strlen(opts[i].name) == len && strncmp(opts[i].name, name, len) == 0) {
            return i;
        }
    }
    return -1;
}

static void apply_preset(const char *name)
{
    size_t i;
    for (i = 0; i < N_PRESETS; i++) {
        if (strcmp(presets[i].name, name) == 0) {
            const char *const *s;
            for (s = presets[i].settings; *s != NULL; s++) {
                const char *eq = strchr(*s, '=');
                int o = find_opt(*s, (size_t)(eq - *s));
                if (o < 0) {
                    fprintf(stderr, PROG ": internal error: preset option %s\n", *s);
                    exit(1);
                }
                val[o] = eq + 1;
            }
            return;
        }
    }
    usage_error("unknown environment '%s' (open, hallway, office, home)", name);
}

static double num(int o, double lo, double hi)
{
    return cli_real_opt(PROG, opts[o].name, val[o], lo, 0, hi);
}

/* A number that must be strictly positive (and at most hi). */
static double pos(int o, double hi)
{
    return cli_real_opt(PROG, opts[o].name, val[o], 0.0, 1, hi);
}

static long integer(int o, long lo, long hi)
{
    return cli_int_opt(PROG, opts[o].name, val[o], lo, hi);
}

static int choice(int o, const char *const *names)
{
    int i;
    for (i = 0; names[i] != NULL; i++) {
        if (strcmp(val[o], names[i]) == 0) {
            return i;
        }
    }
    usage_error("invalid value '%s' for --%s", val[o], opts[o].name);
    return -1;
}

/* "random" or a finite angle */
static int angle_or_random(int o, double *deg)
{
    if (strcmp(val[o], "random") == 0) {
        *deg = 0.0;
        return 1;
    }
    *deg = num(o, -1e6, 1e6);
    return 0;
}

static double parse_number_token(const char *s, size_t n, int o)
{
    char buf[64];
    double v;
    if (n == 0 || n >= sizeof(buf)) {
        usage_error("invalid list '%s' for --%s", val[o], opts[o].name);
    }
    memcpy(buf, s, n);
    buf[n] = '\0';
    if (csv_parse_double(buf, &v) != 0) {
        usage_error("invalid number in '%s' for --%s", val[o], opts[o].name);
    }
    return v;
}

static void parse_rays(synth_config_t *c)
{
    const char *s = val[O_RAYS];
    c->n_rays = 0;
    if (strcmp(s, "none") == 0) {
        return;
    }
    for (;;) {
        const char *end = strchr(s, ',');
        const char *c1;
        const char *c2;
        size_t n;
        synth_ray_t *r;
        if (end == NULL) {
            end = s + strlen(s);
        }
        if (c->n_rays == SYNTH_MAX_RAYS) {
            usage_error("more than 8 rays in '%s' for --%s", val[O_RAYS], opts[O_RAYS].name);
        }
        r = &c->rays[c->n_rays];
        c1 = memchr(s, ':', (size_t)(end - s));
        if (c1 == NULL) {
            usage_error("ray without ':ANGLE_DEG' in '%s' for --%s", val[O_RAYS],
                        opts[O_RAYS].name);
        }
        c2 = memchr(c1 + 1, ':', (size_t)(end - c1 - 1));
        r->rel_db = parse_number_token(s, (size_t)(c1 - s), O_RAYS);
        n = (size_t)((c2 != NULL ? c2 : end) - c1 - 1);
        r->angle_deg = parse_number_token(c1 + 1, n, O_RAYS);
        r->per_sample = 0;
        if (c2 != NULL) {
            size_t m = (size_t)(end - c2 - 1);
            if (m == 6 && strncmp(c2 + 1, "sample", 6) == 0) {
                r->per_sample = 1;
            } else if (!(m == 5 && strncmp(c2 + 1, "sweep", 5) == 0)) {
                usage_error("ray phase mode must be 'sample' or 'sweep' in '%s' for --%s",
                            val[O_RAYS], opts[O_RAYS].name);
            }
        }
        if (r->rel_db < -100.0 || r->rel_db > 30.0 || fabs(r->angle_deg) > 1e6) {
            usage_error("ray out of range (REL_DB in [-100, 30]) in '%s' for --%s", val[O_RAYS],
                        opts[O_RAYS].name);
        }
        c->n_rays++;
        if (*end == '\0') {
            break;
        }
        s = end + 1;
    }
}

static void parse_calib(synth_config_t *c)
{
    const char *s = val[O_CALIB];
    c->n_calib = 0;
    if (strcmp(s, "none") == 0) {
        return;
    }
    for (;;) {
        const char *end = strchr(s, ',');
        double d;
        if (end == NULL) {
            end = s + strlen(s);
        }
        if (c->n_calib == SYNTH_MAX_CALIB) {
            usage_error("more than 64 distances in '%s' for --%s", val[O_CALIB],
                        opts[O_CALIB].name);
        }
        d = parse_number_token(s, (size_t)(end - s), O_CALIB);
        if (!(d > 0.0) || d > 10000.0) {
            usage_error("calibration distances must be within (0, 10000] m: '%s' for --%s",
                        val[O_CALIB], opts[O_CALIB].name);
        }
        c->calib_d_m[c->n_calib++] = d;
        if (*end == '\0') {
            break;
        }
        s = end + 1;
    }
}

static void parse_agent(synth_agent_t *a, int mode, int speed, int turn_p, int max_turn, int rev_p,
                        const char *const *modes)
{
    a->mode = (synth_move_t)choice(mode, modes);
    a->speed_mps = num(speed, 0.0, 100.0);
    a->turn_prob = num(turn_p, 0.0, 1.0);
    a->max_turn_deg = num(max_turn, 0.0, 180.0);
    a->reverse_prob = num(rev_p, 0.0, 1.0);
    if (a->turn_prob + a->reverse_prob > 1.0) {
        usage_error("--%s plus --%s exceeds 1", opts[turn_p].name, opts[rev_p].name);
    }
}

/* Every model option to a validated configuration; usage errors exit 2. */
static void build_config(synth_config_t *c)
{
    static const char *const revs[] = { "ccw", "cw", NULL };
    static const char *const drives[] = { "continuous", "after-scan", NULL };
    static const char *const lmodes[] = { "static", "straight", "random", NULL };
    static const char *const fmodes[] = { "static", "straight", "random", "follow", NULL };
    double dt;
    double scan;
    double hz;
    memset(c, 0, sizeof(*c));

    c->seed = (uint64_t)integer(O_SEED, 0, LONG_MAX);
    c->sweeps = integer(O_SWEEPS, 1, 10000000L);
    dt = pos(O_DT, 3600.0);
    scan = pos(O_SCAN, 3600.0);
    hz = pos(O_BEACON, 1e6);
    c->dt_us = (int64_t)llround(dt * 1e6);
    c->scan_us = (int64_t)llround(scan * 1e6);
    c->beacon_us = (int64_t)llround(1e6 / hz);
    if (c->dt_us < 1 || c->scan_us < 1 || c->beacon_us < 1) {
        usage_error("--%s, --%s and 1/--beacon-hz must be at least 1 us", opts[O_DT].name,
                    opts[O_SCAN].name);
    }
    if (c->scan_us > c->dt_us) {
        usage_error("--%s must not exceed --%s", opts[O_SCAN].name, opts[O_DT].name);
    }
    c->first_cw = choice(O_FIRST_REV, revs);
    c->drive_after_scan = choice(O_DRIVE, drives);
    if (c->drive_after_scan && c->scan_us >= c->dt_us) {
        usage_error("--drive after-scan needs --%s < --%s", opts[O_SCAN].name, opts[O_DT].name);
    }

    c->p_ref_dbm = num(O_PREF, -200.0, 100.0);
    c->eta = pos(O_ETA, 10.0);
    c->d_min_m = pos(O_DMIN, 100.0);
    c->sigma_db = num(O_SIGMA, 0.0, 50.0);
    c->sweep_sigma_db = num(O_SWEEP_SIGMA, 0.0, 50.0);
    c->sweep_corr = num(O_SWEEP_CORR, 0.0, 1.0);
    parse_rays(c);
    c->nlos_db = num(O_NLOS_DB, 0.0, 100.0);
    c->nlos_enter = num(O_NLOS_ENTER, 0.0, 1.0);
    c->nlos_exit = num(O_NLOS_EXIT, 0.0, 1.0);

    c->sens_dbm = (int)integer(O_SENS, ARREST_RSSI_MIN_DBM, ARREST_RSSI_MAX_DBM);
    c->sat_dbm = (int)integer(O_SAT, ARREST_RSSI_MIN_DBM, ARREST_RSSI_MAX_DBM);
    if (c->sat_dbm < c->sens_dbm) {
        usage_error("--%s must not be below --%s", opts[O_SAT].name, opts[O_SENS].name);
    }
    c->soft_db = num(O_SOFT, 0.0, 50.0);

    c->ge_p_gb = num(O_GE_PGB, 0.0, 1.0);
    c->ge_p_bg = num(O_GE_PBG, 0.0, 1.0);
    c->ge_loss_good = num(O_GE_LG, 0.0, 1.0);
    c->ge_loss_bad = num(O_GE_LB, 0.0, 1.0);

    c->area_x_m = pos(O_AREA_X, 10000.0);
    c->area_y_m = pos(O_AREA_Y, 10000.0);
    c->init_dist_m = pos(O_INIT_DIST, 10000.0);
    c->init_dir_deg = num(O_INIT_DIR, -1e6, 1e6);
    c->init_bearing_random = angle_or_random(O_INIT_BEARING, &c->init_bearing_deg);
    c->leader_heading_random = angle_or_random(O_L_HEADING, &c->leader_heading_deg);
    parse_agent(&c->leader, O_L_MODE, O_L_SPEED, O_L_TURN_P, O_L_MAX_TURN, O_L_REV_P, lmodes);
    c->leader.speed_min_mps = num(O_L_SPEED_MIN, 0.0, 100.0);
    if (c->leader.speed_min_mps > c->leader.speed_mps) {
        usage_error("--%s must not exceed --%s", opts[O_L_SPEED_MIN].name, opts[O_L_SPEED].name);
    }
    parse_agent(&c->trackbot, O_F_MODE, O_F_SPEED, O_F_TURN_P, O_F_MAX_TURN, O_F_REV_P, fmodes);
    c->follow_dist_m = num(O_FOLLOW_DIST, 0.0, 10000.0);
    c->follow_noise_deg = num(O_FOLLOW_NOISE, 0.0, 180.0);
    c->obstacle_prob = num(O_OBSTACLE_P, 0.0, 1.0);

    parse_calib(c);
    c->calib_sweeps = integer(O_CALIB_SWEEPS, 1, 1000000L);
    if ((double)c->n_calib * (double)c->calib_sweeps > 10000000.0) {
        usage_error("more than 10000000 calibration sweeps (--%s x --%s)", opts[O_CALIB].name,
                    opts[O_CALIB_SWEEPS].name);
    }

    if (c->n_calib == 0) {
        /* the pair starts inside the area, and one period's straight segment of the Leader fits
         * in half the area, so that reflecting its heading keeps it inside */
        double hx = 0.5 * c->area_x_m - SYNTH_WALL_MARGIN_M;
        double hy = 0.5 * c->area_y_m - SYNTH_WALL_MARGIN_M;
        double dir = c->init_dir_deg * 3.14159265358979323846 / 180.0;
        double ex = 0.5 * c->init_dist_m * fabs(cos(dir));
        double ey = 0.5 * c->init_dist_m * fabs(sin(dir));
        double step = c->leader.speed_mps * dt;
        if (hx <= 0.0 || hy <= 0.0) {
            usage_error("the area is smaller than twice the wall margin (0.2 m)");
        }
        if (ex > hx || ey > hy) {
            usage_error("--%s: the initial positions lie outside the area (--%s)",
                        opts[O_INIT_DIST].name, "area-x-m/--area-y-m");
        }
        if (c->leader.mode != SYNTH_MOVE_STATIC && step > (hx < hy ? hx : hy)) {
            usage_error("--%s x --%s exceeds half the area (minus margins)", opts[O_L_SPEED].name,
                        opts[O_DT].name);
        }
    }
}

/* Values are echoed as given; they must survive a shell's word splitting unquoted. */
static void check_echoable(void)
{
    int i;
    for (i = 0; i < N_MODEL_OPTS; i++) {
        const char *s;
        if (val[i][0] == '\0') {
            usage_error("empty value for --%s", opts[i].name);
        }
        for (s = val[i]; *s != '\0'; s++) {
            if (strchr(" \t\n\r\"'\\$`;&|<>()*?[]{}#~", *s) != NULL) {
                usage_error("value '%s' for --%s has blanks or shell characters", val[i],
                            opts[i].name);
            }
        }
    }
}

/* Help text, its continuation lines indented under the first. */
static void put_indented(const char *s)
{
    for (; *s != '\0'; s++) {
        putchar(*s);
        if (*s == '\n') {
            printf("%26s", "");
        }
    }
}

static void help(void)
{
    int i;
    size_t p;
    printf("Usage: " PROG " [OPTION]...\n"
           "Write a synthetic ARREST RSSI trace (format \"arrest-trace 1\", traces/FORMAT.md) to\n"
           "standard output, from the seedable channel and motion model of docs/channel-model.md:\n"
           "path loss with the antenna pattern, log-normal shadowing, coherent multipath rays,\n"
           "NLOS stretches, Gilbert-Elliott bursty loss, sensitivity and saturation, integer dBm.\n"
           "The output is synthetic, not measured; the same options give the same bytes.\n"
           "Calibration spins for arrest-pattern: " PROG " --spin [OPTIONS] (--spin --help).\n\n"
           "Every option takes a value (--name VALUE or --name=VALUE):\n");
    for (i = 0; i < N_OPTS; i++) {
        char left[64];
        if (opts[i].arg != NULL) {
            snprintf(left, sizeof(left), "  --%s %s", opts[i].name, opts[i].arg);
        } else {
            snprintf(left, sizeof(left), "  --%s", opts[i].name);
        }
        if (i == O_OUTPUT) {
            snprintf(left, sizeof(left), "  -o, --%s %s", opts[i].name, opts[i].arg);
        } else if (i == O_HELP) {
            snprintf(left, sizeof(left), "  -h, --help");
        } else if (i == O_VERSION) {
            snprintf(left, sizeof(left), "  -V, --version");
        } else if (i == O_SEED) {
            snprintf(left, sizeof(left), "  -s, --%s %s", opts[i].name, opts[i].arg);
        } else if (i == O_SWEEPS) {
            snprintf(left, sizeof(left), "  -n, --%s %s", opts[i].name, opts[i].arg);
        }
        if (i == N_MODEL_OPTS) {
            printf("\nOther options:\n");
        }
        fputs(left, stdout);
        p = strlen(left);
        if (p < 26) {
            printf("%*s", (int)(26 - p), "");
        } else {
            printf("\n%26s", "");
        }
        put_indented(opts[i].help);
        if (i < N_MODEL_OPTS) {
            printf(" [%s]", opts[i].def);
        }
        putchar('\n');
    }
    printf("\nEnvironment presets (--env; explicit options override them):\n");
    for (p = 0; p < N_PRESETS; p++) {
        const char *const *s;
        size_t col = 10;
        printf("  %-8s %s:\n          ", presets[p].name, presets[p].what);
        for (s = presets[p].settings; *s != NULL; s++) {
            if (col + 3 + strlen(*s) > 96) {
                printf("\n          ");
                col = 10;
            }
            printf(" --%s", *s);
            col += 3 + strlen(*s);
        }
        putchar('\n');
    }
    printf("\nThe trace's first line echoes every model option with its value (not --env or\n"
           "--output), so running that command again remakes the trace exactly.\n"
           "Exit status: 0 success, 1 runtime error (FILE:LINE: message), 2 usage error.\n");
}

/* The generator command: every model option with its value, in the table's order. Kept short
 * enough for the readers' line limit (cli/common/csv.h: 4096 bytes). */
static void build_echo(char *buf, size_t n)
{
    int i;
    size_t p = (size_t)snprintf(buf, n, PROG);
    for (i = 0; i < N_MODEL_OPTS && p < n; i++) {
        p += (size_t)snprintf(buf + p, n - p, " --%s %s", opts[i].name, val[i]);
    }
    if (p >= n) {
        usage_error("the option values are too long for the trace's first line (%lu bytes)",
                    (unsigned long)n);
    }
}

/* What the command line asks beyond the model values (val[]). */
typedef struct {
    const char *env;
    const char *output;
    int dump;
} args_t;

static void print_version(void)
{
    printf(PROG " (libarrest) %s\ntrace format: arrest-trace 1\n", ARREST_VERSION);
    exit(0);
}

/* Two passes: the preset first, so that explicit options override it wherever they stand. */
static void parse_args(int argc, char **argv, args_t *g)
{
    static struct option longopts[N_OPTS + 1];
    int i;
    int c;
    memset(g, 0, sizeof(*g));
    for (i = 0; i < N_OPTS; i++) {
        longopts[i].name = opts[i].name;
        longopts[i].has_arg = opts[i].arg != NULL ? required_argument : no_argument;
        longopts[i].flag = NULL;
        longopts[i].val = 1000 + i;
    }
    for (i = 0; i < N_MODEL_OPTS; i++) {
        val[i] = opts[i].def;
    }
    opterr = 0;
    while ((c = getopt_long(argc, argv, "+s:n:o:hV", longopts, NULL)) != -1) {
        if (c == 1000 + O_ENV) {
            g->env = optarg;
        }
    }
    if (g->env != NULL) {
        apply_preset(g->env);
    }
#ifdef __GLIBC__
    optind = 0; /* glibc: a full re-initialisation */
#else
    optind = 1;
#endif
    while ((c = getopt_long(argc, argv, "+s:n:o:hV", longopts, NULL)) != -1) {
        int o = c - 1000;
        if (c == 's') {
            val[O_SEED] = optarg;
        } else if (c == 'n') {
            val[O_SWEEPS] = optarg;
        } else if (c == 'o' || o == O_OUTPUT) {
            g->output = optarg;
        } else if (c == 'h' || o == O_HELP) {
            help();
            exit(0);
        } else if (c == 'V' || o == O_VERSION) {
            print_version();
        } else if (c == '?') { /* getopt's own message would carry argv[0], the build path */
            if (optopt != 0 && optopt < 1000) {
                usage_error("option '-%c' is unknown or needs an argument", optopt);
            }
            usage_error("option '%s' is unknown or needs an argument", argv[optind - 1]);
        } else if (o >= 0 && o < N_MODEL_OPTS) {
            val[o] = optarg;
        } else if (o == O_DUMP_PATTERN) {
            g->dump = 1;
        }
    }
    if (optind < argc) {
        usage_error("unexpected argument '%s'", argv[optind]);
    }
}

/* --dump-pattern: the pattern in the trace pattern format. */
static int dump_pattern(synth_pattern_t *pat, FILE *out)
{
    int model = strcmp(val[O_PATTERN], "model") == 0;
    int rc = fprintf(out,
                     "# antenna gain pattern (arrest-trace 1 pattern format): %s%s\n"
                     "# generator=\"" PROG " --dump-pattern --pattern %s\"\n",
                     model ? "libarrest's built-in model, arrest_pattern_model_gain(), "
                             "at 1 deg, rounded to 0.001 dB (a model of the data sheet, not a "
                             "measurement)"
                           : "normalised to a 0 dB maximum, from ",
                     model ? "" : val[O_PATTERN], val[O_PATTERN]) < 0;
    rc = rc || synth_pattern_write(pat, out) != 0;
    synth_pattern_free(pat);
    if (rc || fflush(out) != 0 || ferror(out) || (out != stdout && fclose(out) != 0)) {
        fprintf(stderr, PROG ": write error\n");
        return 1;
    }
    return 0;
}

/* The trace's comment header: generator line, synthetic label, model summary, units. */
static int write_header(FILE *out, const args_t *g, const synth_config_t *cfg,
                        const synth_pattern_t *pat)
{
    static char echo[3800];
    long total = synth_total_sweeps(cfg);
    double pb = synth_ge_stationary_bad(cfg);
    int rc;
    build_echo(echo, sizeof(echo));
    rc = fprintf(out, "# arrest-trace 1 synthetic generator=\"%s\"\n", echo) < 0;
    rc = rc || fprintf(out,
                       "# synthetic data from the channel model of docs/channel-model.md, "
                       "not a measurement\n") < 0;
    if (g->env != NULL) {
        rc = rc || fprintf(out, "# environment preset: %s (expanded in the generator line)\n",
                           g->env) < 0;
    }
    rc = rc || fprintf(out,
                       "# model: %s, %d steps/rev, %ld sweeps, pattern mean gain over the bins "
                       "%.3f dB, Gilbert-Elliott stationary bad-state share %.4f, loss %.4f\n",
                       cfg->n_calib > 0 ? "calibration" : "tracking", ARREST_SWEEP_BINS, total,
                       pat->mean_db, pb, synth_ge_stationary_loss(cfg)) < 0;
    rc = rc || fprintf(out,
                       "# units: t_s s, sweep id, angle_deg deg (antenna orientation in the "
                       "TrackBot frame, CCW), rssi_dbm dBm, v_f_mps m/s, turn_deg deg CCW, "
                       "obstacle 0/1, true_d_m m, true_aoa_deg deg CCW, true_v_l_mps m/s "
                       "(+ = away)\n") < 0;
    if (rc) {
        fprintf(stderr, PROG ": write error\n");
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    args_t g;
    synth_config_t cfg;
    synth_pattern_t pat;
    char err[600];
    FILE *out = stdout;

    if (argc > 1 && strcmp(argv[1], "--spin") == 0) {
        return synth_spin_main(argc - 1, argv + 1); /* calibration spins: their own options */
    }
    parse_args(argc, argv, &g);
    check_echoable();
    build_config(&cfg);
    cfg.stop = &cli_interrupted;
    if (strcmp(val[O_PATTERN], "model") == 0) {
        if (synth_pattern_model(&pat) != 0) {
            fprintf(stderr, PROG ": out of memory\n");
            return 1;
        }
    } else if (synth_pattern_load(&pat, val[O_PATTERN], err, sizeof(err)) != 0) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    if (g.output != NULL && strcmp(g.output, "-") != 0) {
        out = fopen(g.output, "w");
        if (out == NULL) {
            fprintf(stderr, PROG ": %s: cannot open for writing: %s\n", g.output, strerror(errno));
            synth_pattern_free(&pat);
            return 1;
        }
    }
    if (g.dump) {
        return dump_pattern(&pat, out);
    }
    if (write_header(out, &g, &cfg, &pat) != 0) {
        return 1;
    }
    cli_catch_signals();
    if (synth_run(&cfg, &pat, out, err, sizeof(err)) != 0) {
        if (!cli_epipe()) { /* a closed pipe: quiet, SIGPIPE's status */
            fprintf(stderr, PROG ": %s: %s\n", err, strerror(errno));
        }
        synth_pattern_free(&pat);
        return cli_exit_status(1);
    }
    synth_pattern_free(&pat);
    if (out != stdout && fclose(out) != 0) {
        fprintf(stderr, PROG ": %s: write error: %s\n", g.output, strerror(errno));
        return 1;
    }
    if (cli_interrupted) {
        fprintf(stderr, PROG ": interrupted; the trace ends after a complete sweep\n");
        return cli_exit_status(0); /* 130 after SIGINT, 143 after SIGTERM */
    }
    return 0;
}
