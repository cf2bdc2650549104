/*
 * arrest-replay: replay a CSV RSSI trace through the ARREST tracker and write, per sweep, what the
 * TrackBot would have estimated and commanded (and, with ground truth, how wrong it was).
 * Trace format: traces/FORMAT.md. Exit codes: 0 success, 1 bad data or I/O error, 2 usage error.
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "arrest/arrest.h"
#include "arrest/dare.h"
#include "dare_text.h"
#include "cliutil.h"
#include "csv.h"
#include "patternfile.h"
#include "publish.h" /* publishing */
#include "replay_out.h"
#include "stats.h"
#include "trace.h"

#define PROG "arrest-replay"
static const char *const fmt_choices[] = { "csv", "jsonl", NULL };
#define REPLAY_PI 3.14159265358979323846
#define usage_error(...) cli_usage_error(PROG, __VA_ARGS__)
#define CALIB_MAX_SWEEPS 4096


static void help(void)
{
    arrest_gains_t g;
    arrest_gains_builtin(ARREST_STRATEGY_OPTIMISTIC, &g);
    printf("Usage: %s [OPTIONS] TRACE.csv|-\n"
"Replay an RSSI trace (traces/FORMAT.md) through the ARREST estimator and controller and write,\n"
"for every sweep, the observations, the LQG estimate and the command, as CSV (default) or JSON\n"
"Lines on stdout. With ground truth in the trace, error columns are added.\n"
"\n"
"Calibration (one of):\n"
"  --calib FILE        calibration trace (sweeps at known distances, true_d_m column): eta and\n"
"                      P_ref by the pairwise method of Section VII-A\n"
"  --d0 M --pref DBM   initial distance and sweep-average power at 1 m: eta from the first\n"
"                      sweep by eq. (7)\n"
"  --eta E --pref DBM  give the channel directly\n"
"Estimator:\n"
"  --pattern FILE      antenna gain pattern angle_deg,gain_db (default: built-in model of a 5 dBi,\n"
"                      70 degree HPBW panel)\n"
"  --method M          basic | cluster | weighted (default weighted), Section V-B\n"
"  --metric M          l2 (sum of squares, default) | l1\n"
"  --refine            parabolic sub-bin refinement of the correlation minimum\n"
"  --compensate        pattern-compensated distance power (docs/model.md)\n"
"Controller:\n"
"  --strategy S        optimistic | pragmatic | baseline | blended (default blended;\n"
"                      pragmatic with --paper)\n"
"  --standoff M        stand-off distance d*, m: the LQR regulates d - d* (default 1)\n"
"  --paper             the paper's tracker: no stand-off, no following behaviour (hold, turn\n"
"                      discipline, lost-Leader mode, filtered v_L^e), no innovation gate, no\n"
"                      floor-code handling, wide plausibility limits (docs/model.md)\n"
"  --dt S              decision period of the state update, s (default %g, the built-in design)\n"
"  --vl-max M/S        Leader's top speed, m/s (default %g)\n"
"  --vf-max M/S        TrackBot's top speed, m/s (default 1.8 x --vl-max)\n"
"                      Giving any of --dt/--vl-max/--vf-max solves the Riccati equations at\n"
"                      start-up; otherwise the compiled-in %s gains are used.\n"
"  --mpc               enable Multipath Angle Correction (Section IX-E); --seed N seeds it\n"
"  --no-turns          the TrackBot does not rotate its chassis (a standing or hand-carried\n"
"                      antenna): every period's turn is 0. Without it, a trace with no turn_deg\n"
"                      column is replayed as if every commanded turn was made (warned)\n"
"Output:\n"
"  --format F          csv (default) | jsonl\n"
"  --truth             print an error summary (P50/P90/P99/max, within 1 m / 40 deg / 1 m/s)\n"
"                      to stderr; needs ground-truth columns\n"
"  --rate X            pace by the trace's timestamps: 1 real time, 2 twice as fast, 0 as fast\n"
"                      as possible (default 0)\n"
"  --loop              start again at the end of the file (not with stdin); Ctrl-C stops\n"
"  --start S           skip sweeps that begin earlier than S seconds after the first row\n"
"  --duration S        stop after sweeps beginning more than S seconds after --start\n"
"  --progress          progress on stderr (default when stderr is a terminal)\n"
"  --plot-sweep N      draw sweep N (polar: RSSI against the fitted, shifted pattern) with\n"
"                      gnuplot to --plot-out FILE (.svg or .png; default sweep-N.svg) and stop\n"
"  -h, --help          this help;  -V, --version  version\n",
           PROG, (double)g.dt_s, (double)g.v_l_max_mps, arrest_gains_builtin_design());
    publish_help(stdout); /* publishing */
    printf("\n"
"Output columns: %s\n"
"  (+ %s with ground truth)\n"
"Exit status: 0 success, 1 bad input data or I/O error (FILE:LINE: message), 2 usage error.\n",
           replay_columns(), replay_truth_columns());
    exit(0);
}

typedef struct {
    const char *trace;
    const char *pattern;
    const char *calib;
    double d0, pref, eta;
    int have_d0, have_pref, have_eta;
    arrest_aoa_config_t aoa;
    int compensate;
    arrest_strategy_t strategy;
    double dt, vl, vf;
    int have_dt, have_vl, have_vf, have_strategy;
    int mpc;
    int paper;
    double standoff;
    int have_standoff;
    unsigned long seed;
    int jsonl;
    int truth;
    double rate;
    int loop;
    double start, duration;
    int have_duration;
    int progress;
    long plot_sweep;
    const char *plot_out;
    int no_turns;
    publish_opts_t pub; /* publishing */
} opts_t;


enum { O_D0 = 256, O_PREF, O_ETA, O_CALIB, O_METHOD, O_METRIC, O_REFINE, O_COMP, O_STRATEGY,
       O_DT, O_VL, O_VF, O_MPC, O_SEED, O_FORMAT, O_TRUTH, O_RATE, O_LOOP, O_START, O_DURATION,
       O_PROGRESS, O_PLOT, O_PLOTOUT, O_PATTERN, O_NOTURNS, O_PAPER, O_STANDOFF };

/* One option c (its argument optarg) into o; argv for the message of an unknown one. */
static void parse_one(opts_t *o, int c, char **argv)
{
    char why[300];
    switch (c) {
    case 'h':
        help();
        break;
    case 'V':
        printf("%s (libarrest) %s, %s arrest_real_t, %d bins\n", PROG, ARREST_VERSION,
               ARREST_REAL_IS_DOUBLE ? "double" : "float", ARREST_SWEEP_BINS);
        exit(0);
    case O_PATTERN: o->pattern = optarg; break;
    case O_CALIB: o->calib = optarg; break;
    case O_D0:
        o->d0 = cli_real_opt(PROG, "d0", optarg, 0.0, 1, CLI_NO_MAX);
        o->have_d0 = 1;
        break;
    case O_PREF:
        o->pref = cli_real_opt(PROG, "pref", optarg, -1e9, 0, CLI_NO_MAX);
        o->have_pref = 1;
        break;
    case O_ETA:
        o->eta = cli_real_opt(PROG, "eta", optarg, 0.0, 1, CLI_NO_MAX);
        o->have_eta = 1;
        break;
    case O_METHOD:
        o->aoa.method = cli_parse_method(PROG, optarg);
        break;
    case O_METRIC:
        if (strcmp(optarg, "l2") == 0) {
            o->aoa.metric = ARREST_METRIC_L2SQ;
        } else if (strcmp(optarg, "l1") == 0) {
            o->aoa.metric = ARREST_METRIC_L1;
        } else {
            usage_error("--metric: '%s' is not l2 or l1", optarg);
        }
        break;
    case O_REFINE: o->aoa.refine = 1; break;
    case O_COMP: o->compensate = 1; break;
    case O_STRATEGY:
        o->strategy = cli_parse_strategy(PROG, optarg);
        o->have_strategy = 1;
        break;
    case O_DT:
        o->dt = cli_real_opt(PROG, "dt", optarg, 0.0, 1, CLI_NO_MAX);
        o->have_dt = 1;
        break;
    case O_VL:
        o->vl = cli_real_opt(PROG, "vl-max", optarg, 0.0, 1, CLI_NO_MAX);
        o->have_vl = 1;
        break;
    case O_VF:
        o->vf = cli_real_opt(PROG, "vf-max", optarg, 0.0, 1, CLI_NO_MAX);
        o->have_vf = 1;
        break;
    case O_MPC: o->mpc = 1; break;
    case O_PAPER: o->paper = 1; break;
    case O_STANDOFF:
        o->standoff = cli_real_opt(PROG, "standoff", optarg, 0.0, 0, ARREST_D_LIMIT_M);
        o->have_standoff = 1;
        break;
    case O_SEED:
        o->seed = (unsigned long)cli_int_opt(PROG, "seed", optarg, 0, 2147483647L);
        break;
    case O_FORMAT:
        o->jsonl = cli_choice(PROG, "format", optarg, fmt_choices);
        break;
    case O_TRUTH: o->truth = 1; break;
    case O_RATE:
        /* 0: no pacing; else at least a thousandth of real time (1/rate stays a time) */
        o->rate = cli_real_opt(PROG, "rate", optarg, 0.0, 0, 1e6);
        if (o->rate > 0 && o->rate < 1e-3) {
            usage_error("--rate: %s is neither 0 nor in [0.001, 1e6]", optarg);
        }
        break;
    case O_LOOP: o->loop = 1; break;
    case O_START: o->start = cli_real_opt(PROG, "start", optarg, 0.0, 0, CLI_NO_MAX); break;
    case O_DURATION:
        o->duration = cli_real_opt(PROG, "duration", optarg, 0.0, 1, CLI_NO_MAX);
        o->have_duration = 1;
        break;
    case O_PROGRESS: o->progress = 1; break;
    case O_PLOT: o->plot_sweep = cli_int_opt(PROG, "plot-sweep", optarg, 0, 2000000000L); break;
    case O_PLOTOUT: o->plot_out = optarg; break;
    case O_NOTURNS: o->no_turns = 1; break;
    case '?':
    default:
        /* ---- publishing: options of cli/publish/publish.h ---- */
        if (c != '?') {
            int prc = publish_opt(&o->pub, c, optarg, why, sizeof(why));
            if (prc < 0) {
                usage_error("%s", why);
            }
            if (prc == 0) {
                break;
            }
        }
        /* ---- end publishing ---- */
        if (optopt != 0) {
            usage_error("option '-%c' is unknown or needs an argument", optopt);
        }
        usage_error("option '%s' is unknown or needs an argument", argv[optind - 1]);
    }
}

static void parse_opts(int argc, char **argv, opts_t *o)
{
    static const struct option lo[] = {
        { "pattern", required_argument, NULL, O_PATTERN }, { "d0", required_argument, NULL, O_D0 },
        { "pref", required_argument, NULL, O_PREF },       { "eta", required_argument, NULL, O_ETA },
        { "calib", required_argument, NULL, O_CALIB },     { "method", required_argument, NULL, O_METHOD },
        { "metric", required_argument, NULL, O_METRIC },   { "refine", no_argument, NULL, O_REFINE },
        { "compensate", no_argument, NULL, O_COMP },       { "strategy", required_argument, NULL, O_STRATEGY },
        { "dt", required_argument, NULL, O_DT },           { "vl-max", required_argument, NULL, O_VL },
        { "vf-max", required_argument, NULL, O_VF },       { "mpc", no_argument, NULL, O_MPC },
        { "seed", required_argument, NULL, O_SEED },       { "format", required_argument, NULL, O_FORMAT },
        { "truth", no_argument, NULL, O_TRUTH },           { "rate", required_argument, NULL, O_RATE },
        { "loop", no_argument, NULL, O_LOOP },             { "start", required_argument, NULL, O_START },
        { "duration", required_argument, NULL, O_DURATION }, { "progress", no_argument, NULL, O_PROGRESS },
        { "plot-sweep", required_argument, NULL, O_PLOT }, { "plot-out", required_argument, NULL, O_PLOTOUT },
        { "no-turns", no_argument, NULL, O_NOTURNS },
        { "paper", no_argument, NULL, O_PAPER },           { "standoff", required_argument, NULL, O_STANDOFF },
        { "help", no_argument, NULL, 'h' },                { "version", no_argument, NULL, 'V' },
        PUBLISH_REPLAY_LONG_OPTIONS, /* publishing */
        { NULL, 0, NULL, 0 }
    };
    static const arrest_aoa_config_t aoa = ARREST_AOA_CONFIG_INIT;
    char why[300];
    int c;
    memset(o, 0, sizeof(*o));
    publish_opts_init(&o->pub, 0); /* publishing */
    o->aoa = aoa;
    o->strategy = ARREST_STRATEGY_BLENDED;
    o->plot_sweep = -1;
    o->seed = 1;
    o->progress = isatty(STDERR_FILENO);
    opterr = 0;
    while ((c = getopt_long(argc, argv, "hV", lo, NULL)) != -1) {
        parse_one(o, c, argv);
    }
    if (optind != argc - 1) {
        usage_error(optind >= argc ? "missing TRACE argument" : "more than one TRACE argument");
    }
    o->trace = argv[optind];
    if (o->paper && !o->have_strategy) {
        o->strategy = ARREST_STRATEGY_PRAGMATIC; /* the paper's default; Blended is not in it */
    }
    if (o->calib == NULL && !(o->have_pref && (o->have_d0 || o->have_eta))) {
        usage_error("no calibration: give --calib FILE, --d0 M --pref DBM, or --eta E --pref DBM");
    }
    if (o->calib != NULL && (o->have_d0 || o->have_eta)) {
        usage_error("--calib excludes --d0 and --eta");
    }
    if (o->have_d0 && o->have_eta) {
        usage_error("--d0 and --eta exclude each other");
    }
    if (o->have_d0 && o->d0 <= ARREST_D_REF_M) {
        usage_error("--d0 %g must exceed the reference distance %g m (eq. (7))", o->d0, ARREST_D_REF_M);
    }
    if (o->loop && strcmp(o->trace, "-") == 0) {
        usage_error("--loop needs a file, not stdin");
    }
    if (o->plot_out != NULL && o->plot_sweep < 0) {
        usage_error("--plot-out needs --plot-sweep");
    }
    if (publish_opts_check(&o->pub, why, sizeof(why)) != 0) { /* publishing */
        usage_error("%s", why);
    }
}

/* ---- calibration file: per sweep mean power and known distance -> pairwise eta ---- */

static int load_calibration(const char *path, double *eta, double *pref, int *pairs, int *nsweeps)
{
    static trace_reader_t tr;
    static trace_sweep_t sw;
    static arrest_real_t dist[CALIB_MAX_SWEEPS];
    static arrest_real_t pw[CALIB_MAX_SWEEPS];
    uint32_t n = 0;
    int rc = 0;
    arrest_real_t e_out;
    arrest_real_t p_out;
    arrest_err_t e;

    if (trace_open(&tr, path, stderr, PROG) != 0) {
        goto fail;
    }
    if (tr.c.td < 0) {
        csv_fail(&tr.r, "a calibration trace needs the column true_d_m (traces/FORMAT.md)");
        goto fail;
    }
    while ((rc = trace_next_sweep(&tr, &sw)) == 1) {
        arrest_real_t m;
        if (sw.n_d != sw.rows) {
            csv_fail(&tr.r, "sweep %ld: true_d_m missing on %lu of its rows", sw.id, sw.rows - sw.n_d);
            goto fail;
        }
        if (trace_sweep_true_d(&sw) <= 0.0) {
            csv_fail(&tr.r, "sweep %ld: true_d_m must be > 0", sw.id);
            goto fail;
        }
        if (n == CALIB_MAX_SWEEPS) {
            csv_fail(&tr.r, "more than %d calibration sweeps", CALIB_MAX_SWEEPS);
            goto fail;
        }
        arrest_sweep_mean(&sw.sw, &m);
        pw[n] = m;
        dist[n] = (arrest_real_t)trace_sweep_true_d(&sw);
        n++;
    }
    if (rc < 0) {
        goto fail;
    }
    e = arrest_eta_pairwise(dist, pw, n, ARREST_R(ARREST_D_REF_M), &e_out, &p_out);
    if (e < 0) {
        snprintf(tr.r.err, sizeof(tr.r.err), "%s: cannot calibrate from %u sweeps: %s (need "
                 "sweeps at two or more distances at least %g %% apart, with power falling with "
                 "distance, and an eta of at most %g)", path, n, arrest_strerror(e),
                 100.0 * (ARREST_CALIB_MIN_D_RATIO - 1.0), ARREST_ETA_MAX);
        goto fail;
    }
    *eta = (double)e_out;
    *pref = (double)p_out;
    *pairs = (int)e;
    *nsweeps = (int)n;
    trace_close(&tr);
    return 0;
fail:
    fprintf(stderr, "%s: %s\n", PROG, tr.r.err);
    trace_close(&tr);
    return -1;
}

/* ---- the replay ---- */

/* 2: the --duration window is over; SIGINT/SIGTERM set cli_interrupted (cliutil.h) */
static volatile sig_atomic_t stop_requested;
#define STOPPED (stop_requested || cli_interrupted)

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void sleep_s(double s)
{
    struct timespec ts;
    if (s <= 0) {
        return;
    }
    ts.tv_sec = (time_t)s;
    ts.tv_nsec = (long)((s - (double)ts.tv_sec) * 1e9);
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR && !STOPPED) {
    }
}

/* Everything one replay holds: the inputs, the tracker, the output and the running counters. */
typedef struct {
    opts_t o;
    arrest_pattern_t pattern;
    trace_reader_t tr;
    trace_sweep_t acc;
    arrest_tracker_t trk;
    arrest_tracker_config_t cfg;
    stats_t st_d, st_a, st_v;
    publisher_t pub;
    replay_out_t out;
    char err[CSV_MAX_LINE + 300];
    double eta, pref;
    int calibrated;
    double t_origin;        /* trace time of this pass's first sweep */
    int have_origin;
    double loop_t_offset;   /* --loop: the continuous timeline over passes */
    long loop_sweep_offset;
    long max_sweep_seen;
    double max_t_seen;
    double wall0, trace0;   /* --rate pacing */
    int have_pace;
    double next_progress;
    unsigned long rows, sweeps_out;
    long file_size;
    double last_cmd_v;
    int has_truth;
    int status;
} replay_t;

/* What a pass over the trace, or one sweep of it, ends with. */
enum { R_NEXT, R_STOP, R_AGAIN, R_DONE, R_WRITE_ERROR, R_FATAL };

/* Pattern and path-loss calibration (file, --eta/--pref, or eq. (7) on the first sweep). */
static int load_inputs(replay_t *r)
{
    if (r->o.pattern != NULL) {
        if (patternfile_load(r->o.pattern, &r->pattern, r->err, sizeof(r->err)) != 0) {
            fprintf(stderr, "%s: %s\n", PROG, r->err);
            return 1;
        }
    } else {
        arrest_pattern_model(&r->pattern);
    }
    if (r->o.calib != NULL) {
        int pairs, ns;
        if (load_calibration(r->o.calib, &r->eta, &r->pref, &pairs, &ns) != 0) {
            return 1;
        }
        fprintf(stderr, "%s: calibration %s: eta %.4f, P_ref %.2f dBm (%d sweeps, %d pairs)\n", PROG,
                r->o.calib, r->eta, r->pref, ns, pairs);
        if ((long)ns * (ns - 1) / 2 > pairs) {
            fprintf(stderr, "%s: calibration %s: %ld of %ld pairs skipped (distances less than "
                    "%g %% apart carry no information on eta)\n", PROG, r->o.calib,
                    (long)ns * (ns - 1) / 2 - pairs, (long)ns * (ns - 1) / 2,
                    100.0 * (ARREST_CALIB_MIN_D_RATIO - 1.0));
        }
        r->calibrated = 1;
    } else if (r->o.have_eta) {
        r->eta = r->o.eta;
        r->pref = r->o.pref;
        r->calibrated = 1;
    } else {
        r->pref = r->o.pref; /* eta from the first sweep, eq. (7) */
    }
    return 0;
}

/* Gains solved now for --dt/--vl-max/--vf-max (the compiled-in ones are for the shipped design). */
static void design_gains(arrest_tracker_config_t *cfg, const opts_t *o)
{
    double dt = o->have_dt ? o->dt : (double)cfg->dt_s;
    double vl = o->have_vl ? o->vl : (double)cfg->gains.v_l_max_mps;
    double vf = o->have_vf ? o->vf : 1.8 * vl;
    double K[3][3], L[3][3];
    static arrest_dare_lqg_t design;
    arrest_err_t e;
    int i, j;
    cfg->dt_s = (arrest_real_t)dt;
    cfg->v_f_max_mps = (arrest_real_t)vf;
    cfg->v_l_max_mps = (arrest_real_t)vl;
    if (o->strategy == ARREST_STRATEGY_BASELINE) {
        return;
    }
    e = arrest_dare_arrest_gains(o->strategy == ARREST_STRATEGY_OPTIMISTIC ? ARREST_DARE_OPTIMISTIC
                                                                          : ARREST_DARE_PRAGMATIC,
                                 dt, vl, vf, K, L, &design);
    if (e != ARREST_OK) {
        char why[512];
        dare_fault_text(&design.fault, why, sizeof(why));
        usage_error("cannot design gains for dt %g, v_L^max %g, v_F^max %g: %s", dt, vl, vf, why);
    }
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            cfg->gains.K[i][j] = (arrest_real_t)K[i][j];
            cfg->gains.L[i][j] = (arrest_real_t)L[i][j];
        }
    }
    cfg->gains.dt_s = (arrest_real_t)dt;
    cfg->gains.v_l_max_mps = (arrest_real_t)vl;
    cfg->gains.v_f_max_mps = (arrest_real_t)vf;
}

/* The controller configuration; exits with a usage error when the library refuses it. */
static void setup_tracker(replay_t *r)
{
    arrest_tracker_config_t *cfg = &r->cfg;
    arrest_err_t e;
    if (r->o.paper && r->o.strategy == ARREST_STRATEGY_BLENDED) {
        usage_error("--paper: the blended strategy is not in the paper");
    }
    if (r->o.paper) {
        arrest_tracker_config_paper(cfg, r->o.strategy);
    } else {
        arrest_tracker_config_default(cfg, r->o.strategy);
    }
    if (r->o.have_standoff) {
        cfg->standoff_m = (arrest_real_t)r->o.standoff;
    }
    cfg->aoa = r->o.aoa;
    cfg->compensate_distance = (uint8_t)r->o.compensate;
    cfg->mpc_enable = (uint8_t)r->o.mpc;
    cfg->seed = (uint32_t)r->o.seed;
    if (r->o.have_dt || r->o.have_vl || r->o.have_vf) {
        design_gains(cfg, &r->o);
    }
    cfg->pathloss.p_ref_dbm = (arrest_real_t)r->pref;
    cfg->pathloss.eta = (arrest_real_t)(r->calibrated ? r->eta : 2.0);
    cfg->pathloss.d_ref_m = ARREST_R(ARREST_D_REF_M);
    e = arrest_tracker_init(&r->trk, cfg, &r->pattern);
    if (e != ARREST_OK) {
        usage_error("invalid controller configuration: %s", arrest_strerror(e));
    }
}

/* eta by eq. (7) from the first sweep, when no calibration was given. */
static int calibrate_first(replay_t *r)
{
    arrest_real_t m;
    arrest_real_t et;
    if (arrest_sweep_mean(&r->acc.sw, &m) != ARREST_OK ||
        arrest_eta_initial((arrest_real_t)r->pref, m, (arrest_real_t)r->o.d0,
                           ARREST_R(ARREST_D_REF_M), &et) != ARREST_OK) {
        fprintf(stderr, "%s: %s: sweep %ld: cannot estimate eta by eq. (7) from the first "
                "sweep (d0 %g m, P_ref %g dBm): %s\n", PROG, r->tr.r.name, r->acc.id, r->o.d0,
                r->pref, r->acc.sw.n_valid ? "power not below P_ref" : "no samples");
        return 1;
    }
    r->trk.cfg.pathloss.eta = et;
    r->calibrated = 1;
    fprintf(stderr, "%s: eta %.4f from the first sweep (eq. (7))\n", PROG, (double)et);
    return 0;
}

static void show_progress(replay_t *r)
{
    double tn = now_s();
    if (tn >= r->next_progress) {
        long pos = r->tr.r.fp != stdin ? csv_tell(&r->tr.r) : -1;
        if (r->file_size > 0 && pos >= 0) {
            fprintf(stderr, "\r%s: %lu sweeps, %lu rows, %.1f%%   ", PROG, r->sweeps_out, r->rows,
                    100.0 * (double)pos / (double)r->file_size);
        } else {
            fprintf(stderr, "\r%s: %lu sweeps, %lu rows   ", PROG, r->sweeps_out, r->rows);
        }
        r->next_progress = tn + 0.5;
    }
}

/* The output row of one period: print it (paced with --rate), publish it, score it. */
static int emit_row(replay_t *r, const arrest_tracker_result_t *res)
{
    trace_sweep_t *acc = &r->acc;
    replay_row_t row;
    memset(&row, 0, sizeof(row));
    row.sweep = acc->id + r->loop_sweep_offset;
    row.t_s = acc->t_last + r->loop_t_offset;
    row.res = res;
    row.has_truth = r->has_truth;
    row.truth_d = trace_sweep_true_d(acc);
    row.truth_aoa = trace_sweep_true_aoa(acc);
    row.truth_vl = trace_sweep_true_vl(acc);
    if (r->o.rate > 0) {
        if (!r->have_pace) {
            r->wall0 = now_s();
            r->trace0 = row.t_s;
            r->have_pace = 1;
        }
        sleep_s((row.t_s - r->trace0) / r->o.rate - (now_s() - r->wall0));
    }
    if (replay_out_row(&r->out, &row) != 0) {
        return R_WRITE_ERROR;
    }
    /* publishing: the row just printed, and its sweep */
    publish_row(&r->pub, &row, &acc->sw, acc->t_first + r->loop_t_offset,
                acc->has_vf ? acc->vf : NAN, acc->has_turn ? acc->turn : NAN, acc->obstacle);
    r->sweeps_out++;
    if (r->o.truth && r->has_truth) {
        if (acc->n_d) {
            stats_add(&r->st_d, row.err_d);
        }
        if (acc->n_a) {
            stats_add(&r->st_a, row.err_aoa);
        }
        if (acc->n_v) {
            stats_add(&r->st_v, row.err_vl);
        }
    }
    if (r->o.progress) {
        show_progress(r);
    }
    return R_NEXT;
}

/* One decision period; the window is on the continuous timeline of all loops. */
static int replay_sweep(replay_t *r)
{
    trace_sweep_t *acc = &r->acc;
    arrest_tracker_result_t res;
    double vf = acc->has_vf ? acc->vf : r->last_cmd_v;
    double rel;
    arrest_err_t e;
    if (!r->have_origin) {
        r->t_origin = acc->t_first;
        r->have_origin = 1;
    }
    if (acc->id > r->max_sweep_seen) {
        r->max_sweep_seen = acc->id;
    }
    if (acc->t_first > r->max_t_seen) {
        r->max_t_seen = acc->t_first; /* the next pass starts one period after the last sweep */
    }
    r->rows = r->tr.rows;
    rel = r->loop_t_offset + acc->t_first - r->t_origin;
    if (r->o.plot_sweep < 0) {
        if (r->o.have_duration && rel >= r->o.start + r->o.duration - 1e-9) {
            stop_requested = 2; /* the window is over: stop, as if the trace ended */
            return R_STOP;
        }
        if (rel < r->o.start - 1e-9) {
            return R_NEXT;
        }
    }
    if (!r->calibrated && calibrate_first(r) != 0) {
        r->status = 1;
        return R_DONE;
    }
    /* the trace reader bounds turn_deg to [-180, 180): a refusal here is a bug, not ignored */
    /* --no-turns: the chassis never rotates, whatever was commanded */
    if ((r->o.no_turns || acc->has_turn) &&
        (e = arrest_tracker_set_turn(&r->trk, r->o.no_turns ? ARREST_R(0.0) :
                                                              (arrest_real_t)acc->turn)) != ARREST_OK) {
        fprintf(stderr, "%s: %s: sweep %ld: turn_deg %g refused: %s\n", PROG, r->tr.r.name,
                acc->id, acc->turn, arrest_strerror(e));
        r->status = 1;
        return R_DONE;
    }
    /* a trace's sweeps carry no sample times: no motion compensation; the sweep is rewritten
     * only by the floor-code handling (not in the paper mode) */
    e = arrest_tracker_step_timed(&r->trk, &acc->sw, NULL, (arrest_real_t)vf, acc->obstacle, &res);
    if (e != ARREST_OK) {
        fprintf(stderr, "%s: %s: sweep %ld: tracker refused the period: %s\n", PROG, r->tr.r.name,
                acc->id, arrest_strerror(e));
        r->status = 1;
        return R_DONE;
    }
    r->last_cmd_v = (double)res.v_f_cmd_mps;
    if (r->o.plot_sweep >= 0) {
        if (acc->id == r->o.plot_sweep) {
            r->status = replay_plot_sweep(&acc->sw, &r->pattern, &res, trace_sweep_true_aoa(acc),
                                          r->o.plot_out, acc->id, PROG);
            return R_DONE;
        }
        return R_NEXT;
    }
    return emit_row(r, &res);
}

/* One pass over the trace: R_AGAIN when --loop asks for another, else R_DONE (r->status),
 * R_WRITE_ERROR or R_FATAL (the trace cannot be opened). */
static int replay_pass(replay_t *r)
{
    int first = r->sweeps_out == 0 && r->loop_sweep_offset == 0;
    int rc = 0;
    int k = R_NEXT;
    if (trace_open(&r->tr, r->o.trace, first ? stderr : NULL, PROG) != 0) {
        fprintf(stderr, "%s: %s\n", PROG, r->tr.r.err);
        return R_FATAL;
    }
    if (r->tr.r.fp != stdin) {
        struct stat sb;
        if (fstat(fileno(r->tr.r.fp), &sb) == 0 && S_ISREG(sb.st_mode)) {
            r->file_size = (long)sb.st_size;
        }
    }
    r->has_truth = r->tr.has_truth;
    if (first && r->tr.c.turn < 0 && !r->o.no_turns) {
        fprintf(stderr, "%s: %s: warning: no turn_deg column: every commanded turn is taken as made "
                "(give --no-turns if the TrackBot does not rotate its chassis)\n", PROG, r->tr.r.name);
    }
    if (first) {
        replay_out_init(&r->out, stdout, r->o.jsonl, r->has_truth, r->o.rate > 0);
        if (r->o.plot_sweep < 0 && replay_out_header(&r->out) != 0) {
            return R_WRITE_ERROR;
        }
    }
    while (!STOPPED && (rc = trace_next_sweep(&r->tr, &r->acc)) == 1) {
        k = replay_sweep(r);
        if (k != R_NEXT) {
            break;
        }
    }
    if (k == R_DONE || k == R_WRITE_ERROR) {
        return k;
    }
    if (k == R_NEXT && rc < 0 && !STOPPED) {
        fprintf(stderr, "%s: %s\n", PROG, r->tr.r.err);
        r->status = 1;
        return R_DONE;
    }
    r->rows = r->tr.rows;
    if (r->o.plot_sweep >= 0) {
        fprintf(stderr, "%s: %s: no sweep %ld in the trace\n", PROG, r->tr.r.name, r->o.plot_sweep);
        r->status = 1;
        return R_DONE;
    }
    if (r->o.loop && !STOPPED) {
        trace_close(&r->tr);
        r->loop_sweep_offset += r->max_sweep_seen + 1;
        r->loop_t_offset += r->max_t_seen - r->t_origin + (double)r->cfg.dt_s;
        r->have_origin = 0;
        r->max_sweep_seen = 0;
        r->max_t_seen = 0;
        return R_AGAIN;
    }
    return R_DONE;
}

static int write_error(replay_t *r)
{
    cli_write_error(PROG); /* quiet for a closed pipe, which ends with SIGPIPE's status */
    trace_close(&r->tr);
    publish_close(&r->pub);
    return cli_exit_status(1);
}

/* The end: flush, the --truth summary, close the publishers; the exit status. */
static int finish(replay_t *r)
{
    if (replay_out_finish(&r->out) != 0) {
        return write_error(r);
    }
    if (r->o.progress) {
        fprintf(stderr, "\r%s: %lu sweeps, %lu rows, done%s\n", PROG, r->sweeps_out, r->rows,
                cli_interrupted ? " (interrupted)" : "");
    }
    if (r->o.truth && r->o.plot_sweep < 0) {
        if (!r->has_truth) {
            fprintf(stderr, "%s: --truth: the trace has no ground-truth columns\n", PROG);
        } else {
            fprintf(stderr, "%s: errors over %lu sweeps (absolute; percentiles to 0.001 m, 0.01 deg, "
                    "0.001 m/s):\n", PROG, r->sweeps_out);
            stats_print(&r->st_d, stderr);
            stats_print(&r->st_a, stderr);
            stats_print(&r->st_v, stderr);
        }
    }
    trace_close(&r->tr);
    /* publishing: wait for acknowledgements (bounded), linger, close */
    if (publish_close(&r->pub) != 0 && r->status == 0) {
        r->status = 1;
    }
    return cli_exit_status(r->status); /* 130 after SIGINT, 143 after SIGTERM */
}

int main(int argc, char **argv)
{
    static replay_t r;
    int k;

    r.file_size = -1;
    parse_opts(argc, argv, &r.o);
    cli_catch_signals();
    if (load_inputs(&r) != 0) {
        return 1;
    }
    setup_tracker(&r);
    if (r.o.plot_sweep < 0 &&
        publish_open(&r.pub, &r.o.pub, (int32_t)r.cfg.aoa.method, (int32_t)r.cfg.strategy,
                     PROG) != 0) {
        return 1;
    }
    stats_init(&r.st_d, "distance", "m", 0.001, 1.0);
    stats_init(&r.st_a, "angle", "deg", 0.01, 40.0);
    stats_init(&r.st_v, "speed", "m/s", 0.001, 1.0);
    do {
        k = replay_pass(&r);
    } while (k == R_AGAIN);
    if (k == R_FATAL) {
        return 1;
    }
    if (k == R_WRITE_ERROR) {
        return write_error(&r);
    }
    return finish(&r);
}
