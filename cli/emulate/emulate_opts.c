/*
 * arrest-emulate: its options (emulate_opts.h).
 */
#include "emulate_opts.h"

#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arrest/arrest.h"
#include "cliopt.h"
#include "cliutil.h"
#include "csv.h"
#include "emulate_jobs.h"
#include "synth_model.h"

#define PROG "arrest-emulate"
#define usage_error(...) cli_usage_error(PROG, __VA_ARGS__)
static const char *const fmt_choices[] = { "json", "csv", NULL };
static const char *const scan_choices[] = { "concurrent", "snapshot", NULL };
static const char *const channel_choices[] = { "calib", "model", NULL };
static const char *const binby_choices[] = { "reception", "arrival", NULL };
static const char *const leader_names[] = { "random", "stopgo", "straight", "blackout", NULL };
const char *const emu_env_names[4] = { "open", "hallway", "office", "home" };
#define strategy_names cli_strategy_names
#define env_names emu_env_names

/* ---- options --------------------------------------------------------------------------------- */


/* V or LO:HI:STEP (STEP > 0, HI >= LO) into the range_t of row o; every value must lie in the
 * row's range. */
static void parse_range(const char *prog, const cli_opt_t *o, const char *arg, void *base)
{
    range_t *r = (range_t *)((char *)base + o->off);
    const char *opt = o->name;
    const char *c1 = strchr(arg, ':');
    double lo = o->lo;
    double hi = o->hi;
    int lo_open = o->lo_open;
    r->text = arg;
    r->n = 0;
    if (c1 == NULL) {
        r->v[0] = cli_opt_real(prog, o, arg);
        r->n = 1;
        return;
    }
    {
        char buf[3][64];
        const char *c2 = strchr(c1 + 1, ':');
        double a;
        double b;
        double st;
        double count;
        long i;
        long m;
        size_t l0 = (size_t)(c1 - arg);
        size_t l1;
        size_t l2;
        if (c2 == NULL || strchr(c2 + 1, ':') != NULL) {
            usage_error("--%s: '%s' is not a value or a range LO:HI:STEP", opt, arg);
        }
        l1 = (size_t)(c2 - c1 - 1);
        l2 = strlen(c2 + 1);
        if (l0 == 0 || l1 == 0 || l2 == 0 || l0 >= 64 || l1 >= 64 || l2 >= 64) {
            usage_error("--%s: '%s' is not a range LO:HI:STEP", opt, arg);
        }
        memcpy(buf[0], arg, l0);
        buf[0][l0] = '\0';
        memcpy(buf[1], c1 + 1, l1);
        buf[1][l1] = '\0';
        memcpy(buf[2], c2 + 1, l2);
        buf[2][l2] = '\0';
        if (csv_parse_double(buf[0], &a) != 0 || csv_parse_double(buf[1], &b) != 0 ||
            csv_parse_double(buf[2], &st) != 0) {
            usage_error("--%s: '%s' is not a range LO:HI:STEP of finite numbers", opt, arg);
        }
        if (!(st > 0.0)) {
            usage_error("--%s: range '%s': STEP must be > 0", opt, arg);
        }
        if (b < a) {
            usage_error("--%s: range '%s' is empty (HI < LO)", opt, arg);
        }
        count = floor((b - a) / st + 1e-9) + 1.0;
        if (count > (double)MAX_VALUES) {
            usage_error("--%s: range '%s' has more than %d values", opt, arg, MAX_VALUES);
        }
        m = (long)count;
        for (i = 0; i < m; i++) {
            /* by multiplication, rounded to 1e-9: 1:3:0.1 gives 1.7, not 1.7000000002 */
            double v = a + (double)i * st;
            v = round(v * 1e9) / 1e9;
            if ((lo_open ? !(v > lo) : !(v >= lo)) || v > hi) {
                usage_error("--%s: range '%s' holds %g, out of range (must be %s %g and <= %g)",
                            opt, arg, v, lo_open ? ">" : ">=", lo, hi);
            }
            r->v[r->n++] = v;
        }
    }
}

static void help(void);
static void version(void)
{
    printf(PROG " (libarrest) %s, %s arrest_real_t, %d bins\n", ARREST_VERSION,
           ARREST_REAL_IS_DOUBLE ? "double" : "float", ARREST_SWEEP_BINS);
}

static void parse_strategies(const char *prog, const cli_opt_t *opt, const char *arg, void *base)
{
    opts_t *o = base;
    char buf[128];
    (void)prog;
    (void)opt;
    char *tok;
    char *save = NULL;
    if (strlen(arg) >= sizeof(buf)) {
        usage_error("--strategy: '%s' is too long", arg);
    }
    strcpy(buf, arg);
    o->n_strategies = 0;
    for (tok = strtok_r(buf, ",", &save); tok != NULL; tok = strtok_r(NULL, ",", &save)) {
        int k;
        int found = -1;
        if (strcmp(tok, "all") == 0) {
            for (k = 0; k < N_STRAT; k++) {
                o->strategies[k] = k;
            }
            o->n_strategies = N_STRAT;
            continue;
        }
        for (k = 0; k < N_STRAT; k++) {
            if (strcmp(tok, strategy_names[k]) == 0) {
                found = k;
            }
        }
        if (found < 0) {
            usage_error("--strategy: '%s' is not optimistic, pragmatic, baseline, blended or all",
                        tok);
        }
        for (k = 0; k < o->n_strategies; k++) {
            if (o->strategies[k] == found) {
                found = -1;
            }
        }
        if (found >= 0) {
            if (o->n_strategies == N_STRAT) {
                usage_error("--strategy: '%s' lists a strategy twice", arg);
            }
            o->strategies[o->n_strategies++] = found;
        }
    }
    if (o->n_strategies == 0) {
        usage_error("--strategy: '%s' names no strategy", arg);
    }
}


/* what each choice of --channel, --scan, --bin-by and --leader means, in their order */
static const char *const channel_help[] = {
    "the Section VII-A interpolation of calibration samples",
    "arrest-synth's channel model (docs/channel-model.md)"
};
static const char *const scan_help[] = {
    "the sweep used at t_n was taken over the last period\n"
    "while both robots moved (Section IV: the TrackBot scans for\n"
    "the next decision while it executes the current one)",
    "every sample of the sweep sees the geometry at t_n"
};
static const char *const binby_help[] = {
    "the step of its reception time",
    "the step current when it arrives (the paper's prototype)"
};
static const char *const leader_help[] = {
    "the random path below",
    "the random path for 10-30 s, then a stop of 5-20 s,\n"
    "repeatedly",
    "the first heading and speed for ever",
    "the random path, no beacon received in periods 50-59\n"
    "of every 60"
};

#define TO(f) CLI_TO(opts_t, f)
#define SEEN(f) CLI_SEEN(opts_t, f)

/* The options, in the order of --help. */
static const cli_opt_t options[] = {
    { .name = "strategy", .short_name = 's', .metavar = "LIST", .def = "all",
      .section = "Strategies and settings (VALUE or a range LO:HI:STEP; every combination is run):",
      .help = "optimistic, pragmatic, baseline, blended, or all, comma-separated;\n"
              "blended weighs the first two by the confidence of the filtered\n"
              "Leader speed and runs with the Pragmatic gains",
      .type = CLI_CALL, .call = parse_strategies },
    { .name = "standoff", .metavar = "M", .type = CLI_REAL, TO(standoff), SEEN(have_standoff),
      .hi = ARREST_D_LIMIT_M,
      .help = "stand-off distance d*, m: the LQR regulates d - d* [1; --paper: 0]" },
    { .name = "paper", .type = CLI_FLAG, TO(paper),
      .help = "the paper's tracker: no stand-off, no following behaviour (hold,\n"
              "turn discipline, lost-Leader mode, filtered v_L^e), no motion\n"
              "compensation, no innovation gate, no floor-code handling" },
    { .name = "vl-max", .metavar = "V|RANGE", .def = "1", .type = CLI_CALL, .call = parse_range,
      TO(vl), .lo_open = 1, .hi = 1000.0, .help = "v_L^max: the Leader's top speed, m/s, > 0" },
    { .name = "vf-ratio", .metavar = "R|RANGE", .def = "1.8", .type = CLI_CALL,
      .call = parse_range, TO(ratio), SEEN(have_ratio), .lo_open = 1, .hi = 1000.0,
      .help = "v_F^max = R x v_L^max, R > 0" },
    { .name = "vf-max", .metavar = "V|RANGE", .type = CLI_CALL, .call = parse_range, TO(vf),
      SEEN(have_vf), .lo_open = 1, .hi = 1000.0,
      .help = "v_F^max, m/s, > 0 (instead of --vf-ratio)" },
    { .name = "dt", .metavar = "S", .def = "1", .type = CLI_REAL, TO(dt), .lo_open = 1,
      .hi = 3600.0,
      .help = "delta t: decision period and state-update step, s, > 0\n"
              "Gains are solved at start-up for every (dt, v_L^max, v_F^max)\n"
              "(arrest_dare_arrest_gains); Pragmatic needs v_F^max > v_L^max and is\n"
              "reported as infeasible otherwise." },
    { .name = "channel", .metavar = "C", .def = "calib", .section = "Observations (one of):",
      .type = CLI_CHOICE, .choices = channel_choices, .choice_help = channel_help, TO(source),
      .help = "where the sweeps come from" },
    { .name = "env", .metavar = "NAME", .def = "open", .type = CLI_STRING, TO(env),
      .help = "open, hallway, office, home: the environment of the default\n"
              "calibration trace and of the channel model preset" },
    { .name = "calib", .metavar = "FILE", .type = CLI_STRING, TO(calib),
      .help = "calibration trace (sweeps at known distances, traces/FORMAT.md):\n"
              "the sample pool (calib) and the tracker's eta and P_ref (pairwise,\n"
              "Section VII-A) [traces/ENV-calib.csv]" },
    { .name = "extra-noise-var", .metavar = "DB2", .def = "2", .type = CLI_REAL, TO(extra_var),
      .hi = 1000.0, .help = "variance of the noise added to each calibration sample, dB^2" },
    { .name = "sensitivity-dbm", .metavar = "DBM", .def = "-97", .type = CLI_INT, TO(sens_dbm),
      .min = ARREST_RSSI_MIN_DBM, .max = ARREST_RSSI_MAX_DBM,
      .help = "calib channel: interpolated samples below are lost" },
    { .name = "saturation-dbm", .metavar = "DBM", .def = "-10", .type = CLI_INT, TO(sat_dbm),
      .min = ARREST_RSSI_MIN_DBM, .max = ARREST_RSSI_MAX_DBM,
      .help = "calib channel: interpolated samples above read as it" },
    { .name = "pattern", .metavar = "FILE", .type = CLI_STRING, TO(pattern),
      .help = "antenna gain pattern angle_deg,gain_db, for the tracker and the\n"
              "channel model [built-in model: 5 dBi, 70 deg HPBW]" },
    { .name = "scan", .metavar = "MODE", .def = "snapshot", .type = CLI_CHOICE,
      .choices = scan_choices, .choice_help = scan_help, TO(scan_mode),
      .help = "the geometry the sweep of a decision sees" },
    { .name = "link-loss", .metavar = "P", .type = CLI_REAL, TO(link.loss), SEEN(link.on),
      .hi = 0.9,
      .help = "model the serial link between the radio MCU and the controller\n"
              "(docs/emulation.md): each record waits in the radio's 32-record\n"
              "queue and crosses the stop-and-wait link (2.4 ms a record, a lost\n"
              "try retransmitted after 50 ms, dropped after 5), P = probability\n"
              "that a try is lost, in [0, 0.9] [no link model]" },
    { .name = "bin-by", .metavar = "B", .def = "reception", .type = CLI_CHOICE,
      .choices = binby_choices, .choice_help = binby_help, TO(link.by_arrival), SEEN(have_binby),
      .help = "with --link-loss: the antenna step a record is binned at" },
    { .name = "clock-err-ms", .metavar = "E", .def = "2", .type = CLI_REAL,
      TO(link.clock_err_ms), SEEN(have_clock_err), .hi = 1000.0,
      .help = "with --bin-by reception: the clock estimate's error, uniform in\n"
              "[-E, E] ms, drawn once per revolution, >= 0" },
    { .name = "ctrl-dist-err", .metavar = "M|RANGE", .def = "0", .type = CLI_CALL,
      .call = parse_range, TO(cd), SEEN(have_cd), .lo = -1000.0, .hi = 1000.0,
      .help = "controlled-error mode (Section X-B) instead of sweeps: mean\n"
              "distance error d - d^m, m (> 0: the distance is under-estimated)" },
    { .name = "ctrl-dist-sd", .metavar = "M", .type = CLI_REAL, TO(ctrl_sd), SEEN(have_ctrl_sd),
      .hi = 1000.0, .help = "standard deviation of the distance error, m, >= 0 [|mean|]" },
    { .name = "ctrl-angle-err", .metavar = "DEG|RANGE", .def = "0", .type = CLI_CALL,
      .call = parse_range, TO(ca), SEEN(have_ca), .hi = 180.0,
      .help = "controlled-error mode: mean absolute angle error, deg,\n"
              "in [0, 180]; errors ~ N(0, (DEG sqrt(pi/2))^2)" },
    { .name = "periods", .metavar = "N", .def = "1000", .type = CLI_INT, TO(periods),
      .section = "Leader path and runs:", .min = 1, .max = 10000000L,
      .help = "periods per run" },
    { .name = "runs", .metavar = "N", .def = "1", .type = CLI_INT, TO(runs), .min = 1,
      .max = 100000L, .help = "independent runs (seeds SEED, SEED+1, ...) per setting" },
    { .name = "seed", .metavar = "N", .def = "1", .type = CLI_INT, TO(seed), .max = 2000000000L,
      .help = "first seed, unsigned integer" },
    { .name = "init-dist-m", .metavar = "M", .def = "3", .type = CLI_REAL, TO(init_dist),
      .lo_open = 1, .hi = 10000.0, .help = "initial distance, m, > 0 (random bearing)" },
    { .name = "leader-static", .type = CLI_FLAG, TO(leader_static),
      .help = "the Leader never moves (gains still use --vl-max)" },
    { .name = "leader", .metavar = "S", .def = "random", .type = CLI_CHOICE,
      .choices = leader_names, .choice_help = leader_help, TO(leader),
      .help = "the Leader's path" },
    { .name = "leader-turn-prob", .metavar = "P", .def = "0.3", .type = CLI_REAL, TO(l_turn_p),
      .hi = 1.0, .help = "per-period probability of a random turn" },
    { .name = "leader-max-turn-deg", .metavar = "DEG", .def = "90", .type = CLI_REAL,
      TO(l_max_turn), .hi = 180.0, .help = "turns uniform in [-DEG, DEG], [0, 180]" },
    { .name = "leader-reverse-prob", .metavar = "P", .def = "0.05", .type = CLI_REAL,
      TO(l_rev_p), .hi = 1.0, .help = "per-period probability of a full reversal" },
    { .name = "leader-speed-min-frac", .metavar = "F", .def = "0.5", .type = CLI_REAL,
      TO(l_min_frac), .hi = 1.0,
      .help = "speeds uniform in [F, 1] x v_L^max, redrawn at each turn" },
    { .name = "d-th", .metavar = "M", .def = "5", .type = CLI_REAL, TO(d_th), .lo_open = 1,
      .hi = 1e6, .section = "Output:", .help = "D_th of P(d <= D_th), m, > 0" },
    { .name = "format", .metavar = "F", .def = "json", .type = CLI_CHOICE, .choices = fmt_choices,
      TO(csv), .help = "json (JSON Lines) | csv" },
    { .name = "pool", .type = CLI_FLAG, TO(pool),
      .help = "one row per strategy, pooled over every setting of the sweep (the\n"
              "setting fields are null; infeasible settings are left out)" },
    { .name = "steps", .metavar = "FILE", .type = CLI_STRING, TO(steps),
      .help = "every period as CSV: truth, estimates, errors, commands" },
    { .name = "cdf", .metavar = "FILE", .type = CLI_STRING, TO(cdf),
      .help = "quantiles 0, 0.5, ..., 100 % of the distance and the absolute errors" },
    { .name = "time", .type = CLI_FLAG, TO(timing),
      .help = "elapsed time and periods per second on stderr" },
    { .name = "jobs", .short_name = 'j', .metavar = "N", .def = "1", .type = CLI_INT, TO(jobs),
      .min = 1, .max = 256,
      .help = "run the settings on N processes, the output byte for byte that of\n"
              "one process" },
    { .name = "print-channel", .type = CLI_FLAG, TO(print_channel),
      .help = "print the channel model's parameters for --env, in arrest-synth's\n"
              "option syntax, and exit" },
    { .name = "help", .short_name = 'h', .type = CLI_HELP, .help = "this help" },
    { .name = "version", .short_name = 'V', .type = CLI_VERSION, .help = "version" },
    { .name = NULL }
};

static const cli_tool_t tool = { .prog = PROG, .opts = options, .help = help,
                                  .version = version, .help_col = 26 };

static void help(void)
{
    printf(
"Usage: " PROG " [OPTION]...\n"
"Closed-loop Leader/TrackBot emulation of Section VII of the ARREST paper: a Leader on a random\n"
"path, a TrackBot driven by libarrest's tracker on sweeps synthesised for the true geometry\n"
"each period. One JSON object per setting and strategy on stdout (JSON Lines), or CSV rows.\n"
"Same seed => same Leader paths and same channel randomness for every strategy and setting.\n"
"\n");
    cli_opt_help(&tool, stdout);
    printf(
"\n"
"Summary fields: P(d <= D_th) over all periods; distance mean, P50/P90/P99/max and mean final\n"
"distance; absolute errors of the posterior distance, the posterior bearing and v_L^e against the\n"
"truth (P50/P90/P99/max, fractions within 1 m (and 1.5 m), 40 deg, 1 m/s); the fractions of\n"
"periods without a usable observation and with the speed command limited to v_F^max.\n"
"Following figures: standoff_m; stopped (Leader stopped: settle_periods_p90 and, from settling\n"
"on, within_0.3m_frac, v_cmd_zero_frac, turn_gt45_frac), moving (turn_gt90_frac,\n"
"turn_gt90_ahead_frac = those with the Leader truly within 90 deg ahead,\n"
"dist_err_standoff_mean_m = mean |d - d*|), blackout (events, reacquired_within_5_frac,\n"
"max_drift_m), each null when not applicable. Optimistic's speed error is \"n/a\": it\n"
"assumes a static Leader and estimates no speed.\n"
"Environment: ARREST_EMU_PORTABLE (any value): the calibration pool's sweeps by the portable\n"
"loops instead of AVX2 (the same results, slower).\n"
"docs/emulation.md.\n"
"Exit status: 0 success, 1 runtime error (FILE:LINE: message), 2 usage error.\n");
}

/* The checks and conversions that need every option. */
static void opts_finish(opts_t *o)
{
    int i;
    int ok = 0;
    for (i = 0; i < 4; i++) {
        ok |= strcmp(o->env, env_names[i]) == 0;
    }
    if (!ok) {
        usage_error("--env: unknown environment '%s' (open, hallway, office, home)", o->env);
    }
    o->scan_concurrent = o->scan_mode == 0;
    if (o->have_vf && o->have_ratio) {
        usage_error("--vf-max and --vf-ratio exclude each other");
    }
    if (o->l_turn_p + o->l_rev_p > 1.0) {
        usage_error("--leader-turn-prob plus --leader-reverse-prob exceeds 1");
    }
    for (i = 0; o->paper && i < o->n_strategies; i++) {
        if (o->strategies[i] == ARREST_STRATEGY_BLENDED) {
            usage_error("--paper: the blended strategy is not in the paper");
        }
    }
    if ((o->have_binby || o->have_clock_err) && !o->link.on) {
        usage_error("--bin-by and --clock-err-ms need --link-loss");
    }
    if (o->have_clock_err && o->link.by_arrival) {
        usage_error("--clock-err-ms: arrival-time binning uses no clock estimate");
    }
    if (o->sat_dbm < o->sens_dbm) {
        usage_error("--saturation-dbm must not be below --sensitivity-dbm");
    }
    o->ctrl = o->have_cd || o->have_ca || o->have_ctrl_sd;
    if (o->link.on && o->ctrl) {
        usage_error("--link-loss: controlled-error observations have no records");
    }
    if (o->calib == NULL) {
        static char path[64];
        snprintf(path, sizeof(path), "traces/%s-calib.csv", o->env);
        o->calib = path;
    }
}

void emu_parse_opts(int argc, char **argv, opts_t *o)
{
    memset(o, 0, sizeof(*o));
    cli_opt_parse(&tool, argc, argv, o, NULL, NULL);
    opts_finish(o);
}
