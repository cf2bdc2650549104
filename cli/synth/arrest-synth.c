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
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arrest/arrest.h"
#include "arrest/sweep.h"
#include "cliopt.h"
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

static const char *const revs[] = { "ccw", "cw", NULL };
static const char *const drives[] = { "continuous", "after-scan", NULL };
static const char *const lmodes[] = { "static", "straight", "random", NULL };
static const char *const fmodes[] = { "static", "straight", "random", "follow", NULL };

/* What the command line gives: the configuration (the model options that are one field of it;
 * build_config() does the rest), every option's value as text (echoed into the trace's first
 * line), and the other options. */
typedef struct {
    synth_config_t cfg;
    const char *text[N_OPTS];
    const char *env;
    const char *output;
    int dump;
} args_t;

#define TO(f) CLI_TO(args_t, f)
#define CFG(f) CLI_TO(args_t, cfg.f)

static void help(void);
static void print_version(void);

/* The options, in the order of --help: the model options first. */
static const cli_opt_t opts[N_OPTS + 1] = {
    [O_SEED] = { .name = "seed", .short_name = 's', .metavar = "N", .def = "1", .type = CLI_INT,
      CFG(seed), .max = LONG_MAX,
      .section = "Every option takes a value (--name VALUE or --name=VALUE):",
      .help = "random seed, unsigned 64-bit integer" },
    [O_SWEEPS] = { .name = "sweeps", .short_name = 'n', .metavar = "N", .def = "300",
      .type = CLI_INT, CFG(sweeps), .min = 1, .max = 10000000L,
      .help = "tracking mode: number of sweeps (decision periods)" },
    [O_DT] = { .name = "dt-s", .metavar = "S", .def = "1", .type = CLI_REAL, .lo_open = 1,
      .hi = 3600.0, .help = "decision period: time between the starts of two sweeps, s" },
    [O_SCAN] = { .name = "scan-s", .metavar = "S", .def = "1", .type = CLI_REAL, .lo_open = 1,
      .hi = 3600.0, .help = "duration of one 360-degree antenna revolution, s (<= dt)" },
    [O_BEACON] = { .name = "beacon-hz", .metavar = "HZ", .def = "200", .type = CLI_REAL,
      .lo_open = 1, .hi = 1e6, .help = "Leader's beacon rate, 1/s (period rounded to 1 us)" },
    [O_FIRST_REV] = { .name = "first-rev", .metavar = "ccw|cw", .def = "ccw", .type = CLI_CHOICE,
      CFG(first_cw), .choices = revs, .help = "direction of the first revolution; they alternate" },
    [O_DRIVE] = { .name = "drive", .metavar = "continuous|after-scan", .def = "continuous",
      .type = CLI_CHOICE, CFG(drive_after_scan), .choices = drives,
      .help = "the chassis drives during the whole period,\n"
              "or only after the scan" },
    [O_PATTERN] = { .name = "pattern", .metavar = "FILE", .def = "model", .type = CLI_STRING,
      .help = "antenna gain pattern file (angle_deg,gain_db), or 'model': the built-in\n"
              "5 dBi / 70 deg HPBW model at 1 deg" },
    [O_PREF] = { .name = "p-ref-dbm", .metavar = "DBM", .def = "-40", .type = CLI_REAL,
      CFG(p_ref_dbm), .lo = -200.0, .hi = 100.0,
      .help = "P_ref: sweep-average received power at 1 m, dBm" },
    [O_ETA] = { .name = "eta", .metavar = "X", .def = "2", .type = CLI_REAL, CFG(eta), .lo_open = 1,
      .hi = 10.0, .help = "path-loss exponent (> 0)" },
    [O_DMIN] = { .name = "d-min-m", .metavar = "M", .def = "0.1", .type = CLI_REAL, CFG(d_min_m),
      .lo_open = 1, .hi = 100.0, .help = "smaller distances count as this in the path loss, m" },
    [O_SIGMA] = { .name = "sigma-db", .metavar = "DB", .def = "2", .type = CLI_REAL, CFG(sigma_db),
      .hi = 50.0, .help = "per-sample log-normal shadowing std, dB" },
    [O_SWEEP_SIGMA] = { .name = "sweep-sigma-db", .metavar = "DB", .def = "0", .type = CLI_REAL,
      CFG(sweep_sigma_db), .hi = 50.0, .help = "per-sweep shadowing std (AR(1) over sweeps), dB" },
    [O_SWEEP_CORR] = { .name = "sweep-corr", .metavar = "RHO", .def = "0.9", .type = CLI_REAL,
      CFG(sweep_corr), .hi = 1.0, .help = "AR(1) coefficient of the per-sweep shadowing, [0,1]" },
    [O_RAYS] = { .name = "rays", .metavar = "LIST", .def = "none", .type = CLI_STRING,
      .help = "multipath rays 'REL_DB:ANGLE_DEG[:sample|sweep],...', at most 8, or\n"
              "'none': power relative to the direct ray, dB; arrival offset from the\n"
              "Leader's bearing, CCW deg; random phase redrawn every sample or\n"
              "every sweep (default sweep)" },
    [O_NLOS_DB] = { .name = "nlos-db", .metavar = "DB", .def = "0", .type = CLI_REAL, CFG(nlos_db),
      .hi = 100.0, .help = "attenuation of the direct ray in NLOS stretches, dB" },
    [O_NLOS_ENTER] = { .name = "nlos-enter", .metavar = "P", .def = "0", .type = CLI_REAL,
      CFG(nlos_enter), .hi = 1.0, .help = "per-sweep probability of entering NLOS" },
    [O_NLOS_EXIT] = { .name = "nlos-exit", .metavar = "P", .def = "1", .type = CLI_REAL,
      CFG(nlos_exit), .hi = 1.0, .help = "per-sweep probability of leaving NLOS" },
    [O_SENS] = { .name = "sensitivity-dbm", .metavar = "DBM", .def = "-97", .type = CLI_INT,
      CFG(sens_dbm), .min = ARREST_RSSI_MIN_DBM, .max = ARREST_RSSI_MAX_DBM,
      .help = "radio sensitivity: lower RSSI is lost, integer dBm" },
    [O_SOFT] = { .name = "soft-db", .metavar = "DB", .def = "0", .type = CLI_REAL, CFG(soft_db),
      .hi = 50.0,
      .help = "soft sensitivity edge: loss falls linearly from 1 at the sensitivity to 0\n"
              "this many dB above it (0: hard edge)" },
    [O_SAT] = { .name = "saturation-dbm", .metavar = "DBM", .def = "-10", .type = CLI_INT,
      CFG(sat_dbm), .min = ARREST_RSSI_MIN_DBM, .max = ARREST_RSSI_MAX_DBM,
      .help = "radio saturation: higher RSSI reads as it, integer dBm" },
    [O_GE_PGB] = { .name = "ge-p-gb", .metavar = "P", .def = "0", .type = CLI_REAL, CFG(ge_p_gb),
      .hi = 1.0, .help = "Gilbert-Elliott loss: P(good -> bad) per antenna step" },
    [O_GE_PBG] = { .name = "ge-p-bg", .metavar = "P", .def = "1", .type = CLI_REAL, CFG(ge_p_bg),
      .hi = 1.0, .help = "Gilbert-Elliott loss: P(bad -> good) per antenna step" },
    [O_GE_LG] = { .name = "ge-loss-good", .metavar = "P", .def = "0", .type = CLI_REAL,
      CFG(ge_loss_good), .hi = 1.0, .help = "loss probability of a beacon in the good state" },
    [O_GE_LB] = { .name = "ge-loss-bad", .metavar = "P", .def = "1", .type = CLI_REAL,
      CFG(ge_loss_bad), .hi = 1.0, .help = "loss probability of a beacon in the bad state" },
    [O_AREA_X] = { .name = "area-x-m", .metavar = "M", .def = "20", .type = CLI_REAL, CFG(area_x_m),
      .lo_open = 1, .hi = 10000.0,
      .help = "area (centred on the origin of R_G): width along x, m" },
    [O_AREA_Y] = { .name = "area-y-m", .metavar = "M", .def = "20", .type = CLI_REAL, CFG(area_y_m),
      .lo_open = 1, .hi = 10000.0, .help = "area: height along y, m" },
    [O_INIT_DIST] = { .name = "init-dist-m", .metavar = "M", .def = "3", .type = CLI_REAL,
      CFG(init_dist_m), .lo_open = 1, .hi = 10000.0,
      .help = "initial TrackBot-Leader distance, m" },
    [O_INIT_DIR] = { .name = "init-dir-deg", .metavar = "DEG", .def = "0", .type = CLI_REAL,
      CFG(init_dir_deg), .lo = -1e6, .hi = 1e6,
      .help = "initial direction TrackBot -> Leader in R_G, CCW deg\n"
              "(their midpoint at the centre)" },
    [O_INIT_BEARING] = { .name = "init-bearing-deg", .metavar = "DEG|random", .def = "random",
      .type = CLI_STRING, .lo = -1e6, .hi = 1e6,
      .help = "initial Leader bearing in the TrackBot frame, CCW deg" },
    [O_L_MODE] = { .name = "leader-mode", .metavar = "static|straight|random", .def = "random",
      .type = CLI_CHOICE, CFG(leader.mode), .choices = lmodes, .help = "Leader motion" },
    [O_L_HEADING] = { .name = "leader-heading-deg", .metavar = "DEG|random", .def = "random",
      .type = CLI_STRING, .lo = -1e6, .hi = 1e6, .help = "Leader's initial heading in R_G, deg" },
    [O_L_SPEED] = { .name = "leader-speed-mps", .metavar = "V", .def = "0.3", .type = CLI_REAL,
      CFG(leader.speed_mps), .hi = 100.0, .help = "Leader speed (random mode: maximum), m/s" },
    [O_L_SPEED_MIN] = { .name = "leader-speed-min-mps", .metavar = "V", .def = "0.3",
      .type = CLI_REAL, CFG(leader.speed_min_mps), .hi = 100.0,
      .help = "random mode: speeds drawn uniformly in [min, speed], m/s" },
    [O_L_TURN_P] = { .name = "leader-turn-prob", .metavar = "P", .def = "0.2", .type = CLI_REAL,
      CFG(leader.turn_prob), .hi = 1.0, .help = "per-period probability of a random turn" },
    [O_L_MAX_TURN] = { .name = "leader-max-turn-deg", .metavar = "DEG", .def = "90",
      .type = CLI_REAL, CFG(leader.max_turn_deg), .hi = 180.0,
      .help = "random turns uniform in [-max, max], deg" },
    [O_L_REV_P] = { .name = "leader-reverse-prob", .metavar = "P", .def = "0.02", .type = CLI_REAL,
      CFG(leader.reverse_prob), .hi = 1.0, .help = "per-period probability of a full reversal" },
    [O_F_MODE] = { .name = "trackbot-mode", .metavar = "static|straight|random|follow",
      .def = "static", .type = CLI_CHOICE, CFG(trackbot.mode), .choices = fmodes,
      .help = "TrackBot's scripted motion (follow: oracle pursuit on the true geometry,\n"
              "not the ARREST controller)" },
    [O_F_SPEED] = { .name = "trackbot-speed-mps", .metavar = "V", .def = "0.5", .type = CLI_REAL,
      CFG(trackbot.speed_mps), .hi = 100.0, .help = "TrackBot speed (follow: maximum), m/s" },
    [O_F_TURN_P] = { .name = "trackbot-turn-prob", .metavar = "P", .def = "0.2", .type = CLI_REAL,
      CFG(trackbot.turn_prob), .hi = 1.0, .help = "random mode: per-period probability of a turn" },
    [O_F_MAX_TURN] = { .name = "trackbot-max-turn-deg", .metavar = "DEG", .def = "90",
      .type = CLI_REAL, CFG(trackbot.max_turn_deg), .hi = 180.0,
      .help = "random mode: turns uniform in [-max, max]" },
    [O_F_REV_P] = { .name = "trackbot-reverse-prob", .metavar = "P", .def = "0.02",
      .type = CLI_REAL, CFG(trackbot.reverse_prob), .hi = 1.0,
      .help = "random mode: probability of a reversal" },
    [O_FOLLOW_DIST] = { .name = "follow-dist-m", .metavar = "M", .def = "1.5", .type = CLI_REAL,
      CFG(follow_dist_m), .hi = 10000.0,
      .help = "follow mode: distance the TrackBot closes to, m" },
    [O_FOLLOW_NOISE] = { .name = "follow-turn-noise-deg", .metavar = "DEG", .def = "0",
      .type = CLI_REAL, CFG(follow_noise_deg), .hi = 180.0,
      .help = "follow mode: std of the turn error, deg" },
    [O_OBSTACLE_P] = { .name = "obstacle-prob", .metavar = "P", .def = "0", .type = CLI_REAL,
      CFG(obstacle_prob), .hi = 1.0,
      .help = "per-period probability that an obstacle stops the moving TrackBot" },
    [O_CALIB] = { .name = "calib", .metavar = "D1,D2,...", .def = "none", .type = CLI_STRING,
      .help = "calibration mode: static pair, calib-sweeps sweeps at each distance (m),\n"
              "random bearing per distance; 'none': tracking mode" },
    [O_CALIB_SWEEPS] = { .name = "calib-sweeps", .metavar = "K", .def = "5", .type = CLI_INT,
      CFG(calib_sweeps), .min = 1, .max = 1000000L,
      .help = "calibration mode: sweeps per distance" },
    [O_ENV] = { .name = "env", .metavar = "NAME", .type = CLI_STRING, TO(env),
      .section = "\nOther options:",
      .help = "environment preset (open, hallway, office, home), applied\n"
              "before the other options" },
    [O_OUTPUT] = { .name = "output", .short_name = 'o', .metavar = "FILE", .type = CLI_STRING,
      TO(output), .help = "write the trace to FILE instead of standard output" },
    [O_DUMP_PATTERN] = { .name = "dump-pattern", .type = CLI_FLAG, TO(dump),
      .help = "write the pattern (see --pattern) in the pattern file format, exit" },
    [O_HELP] = { .name = "help", .short_name = 'h', .type = CLI_HELP, .help = "this help, exit" },
    [O_VERSION] = { .name = "version", .short_name = 'V', .type = CLI_VERSION,
      .help = "version, exit" },
    [N_OPTS] = { .name = NULL },
};

static const cli_tool_t tool = { .prog = PROG, .opts = opts, .help = help,
                                  .version = print_version, .help_col = 26 };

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

static args_t args;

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

/* The preset's values, for every model option the command line does not give. */
static void apply_preset(const char *name, const unsigned char *given)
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
                if (!given[o]) {
                    args.text[o] = eq + 1;
                    cli_opt_set(PROG, &opts[o], eq + 1, &args);
                }
            }
            return;
        }
    }
    usage_error("unknown environment '%s' (open, hallway, office, home)", name);
}

/* A model option's value as a real, checked against its row's range. */
static double num(int o)
{
    return cli_opt_real(PROG, &opts[o], args.text[o]);
}

/* "random" or a finite angle */
static int angle_or_random(int o, double *deg)
{
    if (strcmp(args.text[o], "random") == 0) {
        *deg = 0.0;
        return 1;
    }
    *deg = num(o);
    return 0;
}

static double parse_number_token(const char *s, size_t n, int o)
{
    char buf[64];
    double v;
    if (n == 0 || n >= sizeof(buf)) {
        usage_error("invalid list '%s' for --%s", args.text[o], opts[o].name);
    }
    memcpy(buf, s, n);
    buf[n] = '\0';
    if (csv_parse_double(buf, &v) != 0) {
        usage_error("invalid number in '%s' for --%s", args.text[o], opts[o].name);
    }
    return v;
}

/* The items of the comma-separated list of option o ("none": no item), at most max of them
 * ("more than WHAT"): their starts and ends. */
static int split_list(int o, const char **start, const char **end, int max, const char *what)
{
    const char *s = args.text[o];
    int n = 0;
    if (strcmp(s, "none") == 0) {
        return 0;
    }
    for (;;) {
        const char *e = strchr(s, ',');
        if (n == max) {
            usage_error("more than %s in '%s' for --%s", what, args.text[o], opts[o].name);
        }
        start[n] = s;
        end[n] = e != NULL ? e : s + strlen(s);
        n++;
        if (e == NULL) {
            return n;
        }
        s = e + 1;
    }
}

/* One ray REL_DB:ANGLE_DEG[:sample|sweep] between s and end. */
static void parse_ray(const char *s, const char *end, synth_ray_t *r)
{
    const char *c1 = memchr(s, ':', (size_t)(end - s));
    const char *c2;
    size_t n;
    if (c1 == NULL) {
        usage_error("ray without ':ANGLE_DEG' in '%s' for --%s", args.text[O_RAYS],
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
                        args.text[O_RAYS], opts[O_RAYS].name);
        }
    }
    if (r->rel_db < -100.0 || r->rel_db > 30.0 || fabs(r->angle_deg) > 1e6) {
        usage_error("ray out of range (REL_DB in [-100, 30]) in '%s' for --%s", args.text[O_RAYS],
                    opts[O_RAYS].name);
    }
}

static void parse_rays(synth_config_t *c)
{
    const char *start[SYNTH_MAX_RAYS];
    const char *end[SYNTH_MAX_RAYS];
    int i;
    c->n_rays = split_list(O_RAYS, start, end, SYNTH_MAX_RAYS, "8 rays");
    for (i = 0; i < c->n_rays; i++) {
        parse_ray(start[i], end[i], &c->rays[i]);
    }
}

static void parse_calib(synth_config_t *c)
{
    const char *start[SYNTH_MAX_CALIB];
    const char *end[SYNTH_MAX_CALIB];
    int i;
    c->n_calib = split_list(O_CALIB, start, end, SYNTH_MAX_CALIB, "64 distances");
    for (i = 0; i < c->n_calib; i++) {
        double d = parse_number_token(start[i], (size_t)(end[i] - start[i]), O_CALIB);
        if (!(d > 0.0) || d > 10000.0) {
            usage_error("calibration distances must be within (0, 10000] m: '%s' for --%s",
                        args.text[O_CALIB], opts[O_CALIB].name);
        }
        c->calib_d_m[i] = d;
    }
}

/* The turn and reversal probabilities of an agent add up to at most 1. */
static void check_agent(const synth_agent_t *a, int turn_p, int rev_p)
{
    if (a->turn_prob + a->reverse_prob > 1.0) {
        usage_error("--%s plus --%s exceeds 1", opts[turn_p].name, opts[rev_p].name);
    }
}

/* The configuration, from the model options parsed into c: the conversions (periods to us, the
 * lists, the angles that may be random) and the checks that involve several options; usage
 * errors exit 2. */
static void build_config(synth_config_t *c)
{
    double dt = num(O_DT);
    c->dt_us = (int64_t)llround(dt * 1e6);
    c->scan_us = (int64_t)llround(num(O_SCAN) * 1e6);
    c->beacon_us = (int64_t)llround(1e6 / num(O_BEACON));
    if (c->dt_us < 1 || c->scan_us < 1 || c->beacon_us < 1) {
        usage_error("--%s, --%s and 1/--beacon-hz must be at least 1 us", opts[O_DT].name,
                    opts[O_SCAN].name);
    }
    if (c->scan_us > c->dt_us) {
        usage_error("--%s must not exceed --%s", opts[O_SCAN].name, opts[O_DT].name);
    }
    if (c->drive_after_scan && c->scan_us >= c->dt_us) {
        usage_error("--drive after-scan needs --%s < --%s", opts[O_SCAN].name, opts[O_DT].name);
    }
    parse_rays(c);
    if (c->sat_dbm < c->sens_dbm) {
        usage_error("--%s must not be below --%s", opts[O_SAT].name, opts[O_SENS].name);
    }
    c->init_bearing_random = angle_or_random(O_INIT_BEARING, &c->init_bearing_deg);
    c->leader_heading_random = angle_or_random(O_L_HEADING, &c->leader_heading_deg);
    check_agent(&c->leader, O_L_TURN_P, O_L_REV_P);
    if (c->leader.speed_min_mps > c->leader.speed_mps) {
        usage_error("--%s must not exceed --%s", opts[O_L_SPEED_MIN].name, opts[O_L_SPEED].name);
    }
    check_agent(&c->trackbot, O_F_TURN_P, O_F_REV_P);
    parse_calib(c);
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
        if (args.text[i][0] == '\0') {
            usage_error("empty value for --%s", opts[i].name);
        }
        for (s = args.text[i]; *s != '\0'; s++) {
            if (strchr(" \t\n\r\"'\\$`;&|<>()*?[]{}#~", *s) != NULL) {
                usage_error("value '%s' for --%s has blanks or shell characters", args.text[i],
                            opts[i].name);
            }
        }
    }
}

static void help(void)
{
    size_t p;
    printf("Usage: " PROG " [OPTION]...\n"
           "Write a synthetic ARREST RSSI trace (format \"arrest-trace 1\", traces/FORMAT.md) to\n"
           "standard output, from the seedable channel and motion model of docs/channel-model.md:\n"
           "path loss with the antenna pattern, log-normal shadowing, coherent multipath rays,\n"
           "NLOS stretches, Gilbert-Elliott bursty loss, sensitivity and saturation, integer dBm.\n"
           "The output is synthetic, not measured; the same options give the same bytes.\n"
           "Calibration spins for arrest-pattern: " PROG " --spin [OPTIONS] (--spin --help).\n\n");
    cli_opt_help(&tool, stdout);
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
        p += (size_t)snprintf(buf + p, n - p, " --%s %s", opts[i].name, args.text[i]);
    }
    if (p >= n) {
        usage_error("the option values are too long for the trace's first line (%lu bytes)",
                    (unsigned long)n);
    }
}

static void print_version(void)
{
    printf(PROG " (libarrest) %s\ntrace format: arrest-trace 1\n", ARREST_VERSION);
}

/* The command line; a preset (--env) fills the model options it does not give. */
static void parse_args(int argc, char **argv)
{
    unsigned char given[N_OPTS];
    memset(given, 0, sizeof(given));
    cli_opt_parse(&tool, argc, argv, &args, given, args.text);
    if (args.env != NULL) {
        apply_preset(args.env, given);
    }
}

/* --dump-pattern: the pattern in the trace pattern format. */
static int dump_pattern(synth_pattern_t *pat, FILE *out)
{
    int model = strcmp(args.text[O_PATTERN], "model") == 0;
    int rc = fprintf(out,
                     "# antenna gain pattern (arrest-trace 1 pattern format): %s%s\n"
                     "# generator=\"" PROG " --dump-pattern --pattern %s\"\n",
                     model ? "libarrest's built-in model, arrest_pattern_model_gain(), "
                             "at 1 deg, rounded to 0.001 dB (a model of the data sheet, not a "
                             "measurement)"
                           : "normalised to a 0 dB maximum, from ",
                     model ? "" : args.text[O_PATTERN], args.text[O_PATTERN]) < 0;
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
    synth_config_t *cfg = &args.cfg;
    synth_pattern_t pat;
    char err[600];
    FILE *out = stdout;

    if (argc > 1 && strcmp(argv[1], "--spin") == 0) {
        return synth_spin_main(argc - 1, argv + 1); /* calibration spins: their own options */
    }
    parse_args(argc, argv);
    check_echoable();
    build_config(cfg);
    cfg->stop = &cli_interrupted;
    if (strcmp(args.text[O_PATTERN], "model") == 0) {
        if (synth_pattern_model(&pat) != 0) {
            fprintf(stderr, PROG ": out of memory\n");
            return 1;
        }
    } else if (synth_pattern_load(&pat, args.text[O_PATTERN], err, sizeof(err)) != 0) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    if (args.output != NULL && strcmp(args.output, "-") != 0) {
        out = fopen(args.output, "w");
        if (out == NULL) {
            fprintf(stderr, PROG ": %s: cannot open for writing: %s\n", args.output,
                    strerror(errno));
            synth_pattern_free(&pat);
            return 1;
        }
    }
    if (args.dump) {
        return dump_pattern(&pat, out);
    }
    if (write_header(out, &args, cfg, &pat) != 0) {
        return 1;
    }
    cli_catch_signals();
    if (synth_run(cfg, &pat, out, err, sizeof(err)) != 0) {
        if (!cli_epipe()) { /* a closed pipe: quiet, SIGPIPE's status */
            fprintf(stderr, PROG ": %s: %s\n", err, strerror(errno));
        }
        synth_pattern_free(&pat);
        return cli_exit_status(1);
    }
    synth_pattern_free(&pat);
    if (out != stdout && fclose(out) != 0) {
        fprintf(stderr, PROG ": %s: write error: %s\n", args.output, strerror(errno));
        return 1;
    }
    if (cli_interrupted) {
        fprintf(stderr, PROG ": interrupted; the trace ends after a complete sweep\n");
        return cli_exit_status(0); /* 130 after SIGINT, 143 after SIGTERM */
    }
    return 0;
}
