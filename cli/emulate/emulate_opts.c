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
#include "cliutil.h"
#include "csv.h"
#include "emulate_jobs.h"
#include "synth_model.h"

#define PROG "arrest-emulate"
#define usage_error(...) cli_usage_error(PROG, __VA_ARGS__)
static const char *const fmt_choices[] = { "json", "csv", NULL };
static const char *const scan_choices[] = { "concurrent", "snapshot", NULL };
static const char *const binby_choices[] = { "reception", "arrival", NULL };
const char *const emu_strategy_names[N_STRAT] = { "optimistic", "pragmatic", "baseline",
                                                   "blended" };
static const char *const leader_names[] = { "random", "stopgo", "straight", "blackout" };
const char *const emu_env_names[4] = { "open", "hallway", "office", "home" };
#define strategy_names emu_strategy_names
#define env_names emu_env_names

/* ---- options --------------------------------------------------------------------------------- */


/* V or LO:HI:STEP (STEP > 0, HI >= LO); every value must satisfy v > lo (lo_open) or v >= lo. */
static void parse_range(const char *opt, const char *arg, range_t *r, double lo, int lo_open,
                        double hi)
{
    const char *c1 = strchr(arg, ':');
    r->text = arg;
    r->n = 0;
    if (c1 == NULL) {
        r->v[0] = cli_real_opt(PROG, opt, arg, lo, lo_open, hi);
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

static void help(void)
{
    printf(
"Usage: " PROG " [OPTION]...\n"
"Closed-loop Leader/TrackBot emulation of Section VII of the ARREST paper: a Leader on a random\n"
"path, a TrackBot driven by libarrest's tracker on sweeps synthesised for the true geometry\n"
"each period. One JSON object per setting and strategy on stdout (JSON Lines), or CSV rows.\n"
"Same seed => same Leader paths and same channel randomness for every strategy and setting.\n"
"\n"
"Strategies and settings (VALUE or a range LO:HI:STEP; every combination is run):\n"
"  -s, --strategy LIST     optimistic, pragmatic, baseline, blended, or all, comma-separated\n"
"                          [all]; blended weighs the first two by the confidence of the\n"
"                          filtered Leader speed and runs with the Pragmatic gains\n"
"      --standoff M        stand-off distance d*, m: the LQR regulates d - d* [1; --paper: 0]\n"
"      --paper             the paper's tracker: no stand-off, no following behaviour (hold,\n"
"                          turn discipline, lost-Leader mode, filtered v_L^e), no motion\n"
"                          compensation, no innovation gate, no floor-code handling\n"
"      --vl-max V|RANGE    v_L^max: the Leader's top speed, m/s, > 0 [1]\n"
"      --vf-ratio R|RANGE  v_F^max = R x v_L^max, R > 0 [1.8]\n"
"      --vf-max V|RANGE    v_F^max, m/s, > 0 (instead of --vf-ratio)\n"
"      --dt S              delta t: decision period and state-update step, s, > 0 [1]\n"
"                          Gains are solved at start-up for every (dt, v_L^max, v_F^max)\n"
"                          (arrest_dare_arrest_gains); Pragmatic needs v_F^max > v_L^max and is\n"
"                          reported as infeasible otherwise.\n"
"Observations (one of):\n"
"      --channel C         calib: the Section VII-A interpolation of calibration samples;\n"
"                          model: arrest-synth's channel model (docs/channel-model.md) [calib]\n"
"      --env NAME          open, hallway, office, home: the environment of the default\n"
"                          calibration trace and of the channel model preset [open]\n"
"      --calib FILE        calibration trace (sweeps at known distances, traces/FORMAT.md):\n"
"                          the sample pool (calib) and the tracker's eta and P_ref (pairwise,\n"
"                          Section VII-A) [traces/ENV-calib.csv]\n"
"      --extra-noise-var DB2  variance of the noise added to each calibration sample, dB^2 [2]\n"
"      --sensitivity-dbm DBM  calib channel: interpolated samples below are lost [-97]\n"
"      --saturation-dbm DBM   calib channel: interpolated samples above read as it [-10]\n"
"      --pattern FILE      antenna gain pattern angle_deg,gain_db, for the tracker and the\n"
"                          channel model [built-in model: 5 dBi, 70 deg HPBW]\n"
"      --scan MODE         concurrent: the sweep used at t_n was taken over the last period\n"
"                          while both robots moved (Section IV: the TrackBot scans for the next\n"
"                          decision while it executes the current one); snapshot: every sample\n"
"                          of the sweep sees the geometry at t_n [snapshot]\n"
"      --link-loss P       model the serial link between the radio MCU and the controller\n"
"                          (docs/emulation.md): each record waits in the radio's 32-record\n"
"                          queue and crosses the stop-and-wait link (2.4 ms a record, a lost\n"
"                          try retransmitted after 50 ms, dropped after 5), P = probability\n"
"                          that a try is lost, in [0, 0.9] [no link model]\n"
"      --bin-by B          with --link-loss: reception: the controller bins each record at the\n"
"                          antenna step of its reception time; arrival: at the step current\n"
"                          when it arrives (the paper's prototype) [reception]\n"
"      --clock-err-ms E    with --bin-by reception: the clock estimate's error, uniform in\n"
"                          [-E, E] ms, drawn once per revolution, >= 0 [2]\n"
"      --ctrl-dist-err M|RANGE  controlled-error mode (Section X-B) instead of sweeps: mean\n"
"                          distance error d - d^m, m (> 0: the distance is under-estimated) [0]\n"
"      --ctrl-dist-sd M    standard deviation of the distance error, m, >= 0 [|mean|]\n"
"      --ctrl-angle-err DEG|RANGE  controlled-error mode: mean absolute angle error, deg,\n"
"                          in [0, 180]; errors ~ N(0, (DEG sqrt(pi/2))^2) [0]\n"
"Leader path and runs:\n"
"      --periods N         periods per run [1000]\n"
"      --runs N            independent runs (seeds SEED, SEED+1, ...) per setting [1]\n"
"      --seed N            first seed, unsigned integer [1]\n"
"      --init-dist-m M     initial distance, m, > 0 (random bearing) [3]\n"
"      --leader-static     the Leader never moves (gains still use --vl-max)\n"
"      --leader S          random: the random path below; stopgo: the random path for 10-30 s,\n"
"                          then a stop of 5-20 s, repeatedly; straight: the first heading and\n"
"                          speed for ever; blackout: the random path, no beacon received in\n"
"                          periods 50-59 of every 60 [random]\n"
"      --leader-turn-prob P     per-period probability of a random turn [0.3]\n"
"      --leader-max-turn-deg DEG  turns uniform in [-DEG, DEG], [0, 180] [90]\n"
"      --leader-reverse-prob P  per-period probability of a full reversal [0.05]\n"
"      --leader-speed-min-frac F  speeds uniform in [F, 1] x v_L^max, redrawn at each turn [0.5]\n"
"Output:\n"
"      --d-th M            D_th of P(d <= D_th), m, > 0 [5]\n"
"      --format F          json (JSON Lines) | csv [json]\n"
"      --pool              one row per strategy, pooled over every setting of the sweep (the\n"
"                          setting fields are null; infeasible settings are left out)\n"
"      --steps FILE        every period as CSV: truth, estimates, errors, commands\n"
"      --cdf FILE          quantiles 0, 0.5, ..., 100 %% of the distance and the absolute errors\n"
"      --time              elapsed time and periods per second on stderr\n"
"  -j, --jobs N            run the settings on N processes, the output byte for byte that of\n"
"                          one process [1]\n"
"      --print-channel     print the channel model's parameters for --env, in arrest-synth's\n"
"                          option syntax, and exit\n"
"  -h, --help              this help\n"
"  -V, --version           version\n"
"\n"
"Summary fields: P(d <= D_th) over all periods; distance mean, P50/P90/P99/max and mean final\n"
"distance; absolute errors of the posterior distance, the posterior bearing and v_L^e against the\n"
"truth (P50/P90/P99/max, fractions within 1 m (and 1.5 m), 40 deg, 1 m/s); the fractions of\n"
"periods without a usable observation and with the speed command limited to v_F^max.\n"
"Following figures: standoff_m; stopped (Leader stopped: settle_periods_p90 and, from settling\n"
"on, within_0.3m_frac, v_cmd_zero_frac, turn_gt45_frac), moving (turn_gt90_frac,\n"
"dist_err_standoff_mean_m = mean |d - d*|), blackout (events, reacquired_within_5_frac,\n"
"max_drift_m), each null when not applicable. Optimistic's speed error is \"n/a\": it\n"
"assumes a static Leader and estimates no speed.\n"
"docs/emulation.md.\n"
"Exit status: 0 success, 1 runtime error (FILE:LINE: message), 2 usage error.\n");
    exit(0);
}

static void parse_strategies(const char *arg, opts_t *o)
{
    char buf[128];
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

static emu_leader_t parse_leader(const char *arg)
{
    int i;
    for (i = 0; i < 4; i++) {
        if (strcmp(arg, leader_names[i]) == 0) {
            return (emu_leader_t)i;
        }
    }
    usage_error("--leader: '%s' is not random, stopgo, straight or blackout", arg);
    return EMU_LEADER_RANDOM;
}

enum {
    O_VL = 256, O_RATIO, O_VF, O_DT, O_CHANNEL, O_ENV, O_CALIB, O_EXTRA, O_SENS, O_SAT,
    O_PATTERN, O_CD, O_CDSD, O_CA, O_PERIODS, O_RUNS, O_SEED, O_INIT, O_LSTATIC, O_LTURN,
    O_LMAXTURN, O_LREV, O_LMIN, O_DTH, O_FORMAT, O_STEPS, O_CDF, O_TIME, O_SCAN, O_PRINTCH,
    O_POOL, O_LEADER, O_STANDOFF, O_PAPER, O_LINKLOSS, O_BINBY, O_CLOCKERR, O_JOBS
};

/* Option arguments read after every option is known (ranges, choices that depend on others). */
typedef struct {
    const char *channel, *cd, *ca, *vl, *ratio, *vf;
} raw_opts_t;

static void opts_defaults(opts_t *o, raw_opts_t *raw)
{
    int i;
    memset(o, 0, sizeof(*o));
    o->n_strategies = N_STRAT;
    for (i = 0; i < N_STRAT; i++) {
        o->strategies[i] = i;
    }
    o->standoff = -1.0; /* the configuration's */
    o->env = "open";
    o->extra_var = 2.0;
    o->sens_dbm = -97;
    o->sat_dbm = -10;
    o->dt = 1.0;
    o->d_th = 5.0;
    o->periods = 1000;
    o->runs = 1;
    o->seed = 1;
    o->init_dist = 3.0;
    o->l_min_frac = 0.5;
    o->l_turn_p = 0.3;
    o->l_max_turn = 90.0;
    o->l_rev_p = 0.05;
    o->scan_concurrent = 0;
    o->link.clock_err_ms = 2.0;

    raw->channel = "calib";
    raw->cd = NULL;
    raw->ca = NULL;
    raw->vl = "1";
    raw->ratio = "1.8";
    raw->vf = NULL;
}

/* One option of getopt_long. */
static void parse_one(int c, const char *arg, opts_t *o, raw_opts_t *raw)
{
    switch (c) {
    case 'h':
        help();
        break;
    case 'V':
        printf(PROG " (libarrest) %s, %s arrest_real_t, %d bins\n", ARREST_VERSION,
               ARREST_REAL_IS_DOUBLE ? "double" : "float", ARREST_SWEEP_BINS);
        exit(0);
    case 's':
        parse_strategies(arg, o);
        break;
    case O_VL: raw->vl = arg; break;
    case O_RATIO: raw->ratio = arg; o->have_ratio = 1; break;
    case O_VF: raw->vf = arg; o->have_vf = 1; break;
    case O_DT: o->dt = cli_real_opt(PROG, "dt", arg, 0.0, 1, 3600.0); break;
    case O_CHANNEL: raw->channel = arg; break;
    case O_ENV: o->env = arg; break;
    case O_CALIB: o->calib = arg; break;
    case O_EXTRA: o->extra_var = cli_real_opt(PROG, "extra-noise-var", arg, 0.0, 0, 1000.0); break;
    case O_SENS:
        o->sens_dbm = (int)cli_int_opt(PROG, "sensitivity-dbm", arg, ARREST_RSSI_MIN_DBM,
                                  ARREST_RSSI_MAX_DBM);
        break;
    case O_SAT:
        o->sat_dbm = (int)cli_int_opt(PROG, "saturation-dbm", arg, ARREST_RSSI_MIN_DBM,
                                 ARREST_RSSI_MAX_DBM);
        break;
    case O_PATTERN: o->pattern = arg; break;
    case O_CD: raw->cd = arg; break;
    case O_CDSD:
        o->ctrl_sd = cli_real_opt(PROG, "ctrl-dist-sd", arg, 0.0, 0, 1000.0);
        o->have_ctrl_sd = 1;
        break;
    case O_CA: raw->ca = arg; break;
    case O_PERIODS: o->periods = cli_int_opt(PROG, "periods", arg, 1, 10000000L); break;
    case O_RUNS: o->runs = cli_int_opt(PROG, "runs", arg, 1, 100000L); break;
    case O_SEED: {
        long s = cli_int_opt(PROG, "seed", arg, 0, 2000000000L);
        o->seed = (uint64_t)s;
        break;
    }
    case O_INIT: o->init_dist = cli_real_opt(PROG, "init-dist-m", arg, 0.0, 1, 10000.0); break;
    case O_LSTATIC: o->leader_static = 1; break;
    case O_LTURN: o->l_turn_p = cli_real_opt(PROG, "leader-turn-prob", arg, 0.0, 0, 1.0); break;
    case O_LMAXTURN:
        o->l_max_turn = cli_real_opt(PROG, "leader-max-turn-deg", arg, 0.0, 0, 180.0);
        break;
    case O_LREV: o->l_rev_p = cli_real_opt(PROG, "leader-reverse-prob", arg, 0.0, 0, 1.0); break;
    case O_LMIN:
        o->l_min_frac = cli_real_opt(PROG, "leader-speed-min-frac", arg, 0.0, 0, 1.0);
        break;
    case O_DTH: o->d_th = cli_real_opt(PROG, "d-th", arg, 0.0, 1, 1e6); break;
    case O_FORMAT:
        o->csv = cli_choice(PROG, "format", arg, fmt_choices);
        break;
    case O_STEPS: o->steps = arg; break;
    case O_CDF: o->cdf = arg; break;
    case O_TIME: o->timing = 1; break;
    case 'j':
    case O_JOBS: o->jobs = (int)cli_int_opt(PROG, "jobs", arg, 1, 256); break;
    case O_PRINTCH: o->print_channel = 1; break;
    case O_POOL: o->pool = 1; break;
    case O_STANDOFF:
        o->standoff = cli_real_opt(PROG, "standoff", arg, 0.0, 0, ARREST_D_LIMIT_M);
        break;
    case O_PAPER: o->paper = 1; break;
    case O_LEADER: o->leader = parse_leader(arg); break;
    case O_SCAN:
        o->scan_concurrent = cli_choice(PROG, "scan", arg, scan_choices) == 0;
        break;
    case O_LINKLOSS:
        o->link.loss = cli_real_opt(PROG, "link-loss", arg, 0.0, 0, 0.9);
        o->link.on = 1;
        break;
    case O_BINBY:
        o->link.by_arrival = cli_choice(PROG, "bin-by", arg, binby_choices) == 1;
        o->have_binby = 1;
        break;
    case O_CLOCKERR:
        o->link.clock_err_ms = cli_real_opt(PROG, "clock-err-ms", arg, 0.0, 0, 1000.0);
        o->have_clock_err = 1;
        break;
    default:
        usage_error("option '%s' is unknown or needs an argument", arg != NULL ? arg : "?");
    }
}

/* The checks and conversions that need every option. */
static void opts_finish(opts_t *o, const raw_opts_t *raw)
{
    int i;
    {
        int ok = 0;
        for (i = 0; i < 4; i++) {
            ok |= strcmp(o->env, env_names[i]) == 0;
        }
        if (!ok) {
            usage_error("--env: unknown environment '%s' (open, hallway, office, home)", o->env);
        }
    }
    if (strcmp(raw->channel, "calib") == 0) {
        o->source = EMU_SRC_CALIB;
    } else if (strcmp(raw->channel, "model") == 0) {
        o->source = EMU_SRC_MODEL;
    } else {
        usage_error("--channel: '%s' is not calib or model", raw->channel);
    }
    if (o->have_vf && o->have_ratio) {
        usage_error("--vf-max and --vf-ratio exclude each other");
    }
    parse_range("vl-max", raw->vl, &o->vl, 0.0, 1, 1000.0);
    if (o->have_vf) {
        parse_range("vf-max", raw->vf, &o->vf, 0.0, 1, 1000.0);
    } else {
        parse_range("vf-ratio", raw->ratio, &o->ratio, 0.0, 1, 1000.0);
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
    if (raw->cd != NULL || raw->ca != NULL || o->have_ctrl_sd) {
        o->ctrl = 1;
        parse_range("ctrl-dist-err", raw->cd != NULL ? raw->cd : "0", &o->cd, -1000.0, 0, 1000.0);
        parse_range("ctrl-angle-err", raw->ca != NULL ? raw->ca : "0", &o->ca, 0.0, 0, 180.0);
    } else {
        o->cd.n = 1;
        o->ca.n = 1;
    }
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
    static const struct option lo[] = {
        { "strategy", required_argument, NULL, 's' },
        { "vl-max", required_argument, NULL, O_VL },
        { "vf-ratio", required_argument, NULL, O_RATIO },
        { "vf-max", required_argument, NULL, O_VF },
        { "dt", required_argument, NULL, O_DT },
        { "channel", required_argument, NULL, O_CHANNEL },
        { "env", required_argument, NULL, O_ENV },
        { "calib", required_argument, NULL, O_CALIB },
        { "extra-noise-var", required_argument, NULL, O_EXTRA },
        { "sensitivity-dbm", required_argument, NULL, O_SENS },
        { "saturation-dbm", required_argument, NULL, O_SAT },
        { "pattern", required_argument, NULL, O_PATTERN },
        { "ctrl-dist-err", required_argument, NULL, O_CD },
        { "ctrl-dist-sd", required_argument, NULL, O_CDSD },
        { "ctrl-angle-err", required_argument, NULL, O_CA },
        { "periods", required_argument, NULL, O_PERIODS },
        { "runs", required_argument, NULL, O_RUNS },
        { "seed", required_argument, NULL, O_SEED },
        { "init-dist-m", required_argument, NULL, O_INIT },
        { "leader-static", no_argument, NULL, O_LSTATIC },
        { "leader-turn-prob", required_argument, NULL, O_LTURN },
        { "leader-max-turn-deg", required_argument, NULL, O_LMAXTURN },
        { "leader-reverse-prob", required_argument, NULL, O_LREV },
        { "leader-speed-min-frac", required_argument, NULL, O_LMIN },
        { "d-th", required_argument, NULL, O_DTH },
        { "format", required_argument, NULL, O_FORMAT },
        { "steps", required_argument, NULL, O_STEPS },
        { "cdf", required_argument, NULL, O_CDF },
        { "time", no_argument, NULL, O_TIME },
        { "jobs", required_argument, NULL, O_JOBS },
        { "scan", required_argument, NULL, O_SCAN },
        { "print-channel", no_argument, NULL, O_PRINTCH },
        { "pool", no_argument, NULL, O_POOL },
        { "leader", required_argument, NULL, O_LEADER },
        { "standoff", required_argument, NULL, O_STANDOFF },
        { "paper", no_argument, NULL, O_PAPER },
        { "link-loss", required_argument, NULL, O_LINKLOSS },
        { "bin-by", required_argument, NULL, O_BINBY },
        { "clock-err-ms", required_argument, NULL, O_CLOCKERR },
        { "help", no_argument, NULL, 'h' },
        { "version", no_argument, NULL, 'V' },
        { NULL, 0, NULL, 0 }
    };
    raw_opts_t raw;
    int c;

    opts_defaults(o, &raw);
    opterr = 0;
    while ((c = getopt_long(argc, argv, "s:j:hV", lo, NULL)) != -1) {
        if (c == '?') {
            if (optopt != 0 && optopt < 256) {
                usage_error("option '-%c' is unknown or needs an argument", optopt);
            }
            usage_error("option '%s' is unknown or needs an argument", argv[optind - 1]);
        }
        parse_one(c, optarg, o, &raw);
    }
    if (optind < argc) {
        usage_error("unexpected argument '%s'", argv[optind]);
    }
    opts_finish(o, &raw);
}

