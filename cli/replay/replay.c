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
#include "cliopt.h"
#include "cliutil.h"
#include "csv.h"
#include "patternfile.h"
#include "publish.h" /* publishing */
#include "replay_out.h"
#include "stats.h"
#include "trace.h"
#include "trace_par.h"

#define PROG "arrest-replay"
static const char *const fmt_choices[] = { "csv", "jsonl", NULL };
#define REPLAY_PI 3.14159265358979323846
#define usage_error(...) cli_usage_error(PROG, __VA_ARGS__)
#define CALIB_MAX_SWEEPS 4096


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
    int have_plot;
    const char *plot_out;
    int no_turns;
    long threads;
    publish_opts_t pub; /* publishing */
} opts_t;

static const char *const metric_choices[] = { "l2", "l1", NULL }; /* arrest_aoa_metric_t */

/* --rate: 0 (no pacing) or at least a thousandth of real time (1/rate stays a time) */
static void parse_rate(const char *prog, const cli_opt_t *opt, const char *arg, void *base)
{
    opts_t *o = base;
    o->rate = cli_opt_real(prog, opt, arg);
    if (o->rate > 0 && o->rate < 1e-3) {
        usage_error("--rate: %s is neither 0 nor in [0.001, 1e6]", arg);
    }
}

/* the publishing options (cli/publish/publish.h) */
static int parse_publish(void *base, int code, const char *arg, char *why, size_t n)
{
    return publish_opt(&((opts_t *)base)->pub, code, arg, why, n);
}

static const struct option publish_long[] = { PUBLISH_REPLAY_LONG_OPTIONS, { NULL, 0, NULL, 0 } };

#define TO(f) CLI_TO(opts_t, f)
#define SEEN(f) CLI_SEEN(opts_t, f)
/* a real > 0 */
#define POSITIVE .type = CLI_REAL, .lo_open = 1, .hi = CLI_NO_MAX

static const cli_opt_t options[] = {
    { .name = "calib", .metavar = "FILE", .type = CLI_STRING, TO(calib),
      .section = "Calibration (one of --calib, --d0 with --pref, --eta with --pref):",
      .help = "calibration trace (sweeps at known distances, true_d_m column): eta and\n"
              "P_ref by the pairwise method of Section VII-A" },
    { .name = "d0", .metavar = "M", POSITIVE, TO(d0), SEEN(have_d0),
      .help = "initial distance, m: eta from the first sweep by eq. (7)" },
    { .name = "pref", .metavar = "DBM", .type = CLI_REAL, TO(pref), SEEN(have_pref), .lo = -1e9,
      .hi = CLI_NO_MAX, .help = "sweep-average received power at 1 m, dBm" },
    { .name = "eta", .metavar = "E", POSITIVE, TO(eta), SEEN(have_eta),
      .help = "the path-loss exponent: give the channel directly" },
    { .name = "pattern", .metavar = "FILE", .type = CLI_STRING, TO(pattern),
      .section = "Estimator:",
      .help = "antenna gain pattern angle_deg,gain_db [built-in model of a 5 dBi,\n"
              "70 degree HPBW panel]" },
    { .name = "method", .metavar = "M", .def = "weighted", .type = CLI_CHOICE,
      .choices = cli_method_names, TO(aoa.method),
      .help = "basic | cluster | weighted, Section V-B" },
    { .name = "metric", .metavar = "M", .def = "l2", .type = CLI_CHOICE, .choices = metric_choices,
      TO(aoa.metric), .help = "l2 (sum of squares) | l1" },
    { .name = "refine", .type = CLI_FLAG, TO(aoa.refine),
      .help = "parabolic sub-bin refinement of the correlation minimum" },
    { .name = "compensate", .type = CLI_FLAG, TO(compensate),
      .help = "pattern-compensated distance power (docs/model.md)" },
    { .name = "strategy", .metavar = "S", .def = "blended", .type = CLI_CHOICE,
      .choices = cli_strategy_names, TO(strategy), SEEN(have_strategy), .section = "Controller:",
      .help = "optimistic | pragmatic | baseline | blended\n(pragmatic with --paper)" },
    { .name = "standoff", .metavar = "M", .type = CLI_REAL, TO(standoff), SEEN(have_standoff),
      .hi = ARREST_D_LIMIT_M,
      .help = "stand-off distance d*, m: the LQR regulates d - d* [1; --paper: 0]" },
    { .name = "paper", .type = CLI_FLAG, TO(paper),
      .help = "the paper's tracker: no stand-off, no following behaviour (hold, turn\n"
              "discipline, lost-Leader mode, filtered v_L^e), no innovation gate, no\n"
              "floor-code handling, wide plausibility limits (docs/model.md)" },
    { .name = "dt", .metavar = "S", POSITIVE, TO(dt), SEEN(have_dt),
      .help = "decision period of the state update, s [the compiled-in design's]" },
    { .name = "vl-max", .metavar = "M/S", POSITIVE, TO(vl), SEEN(have_vl),
      .help = "Leader's top speed, m/s [the compiled-in design's]" },
    { .name = "vf-max", .metavar = "M/S", POSITIVE, TO(vf), SEEN(have_vf),
      .help = "TrackBot's top speed, m/s [1.8 x --vl-max]\n"
              "Giving any of --dt/--vl-max/--vf-max solves the Riccati equations at\n"
              "start-up; otherwise the compiled-in gains are used (below)." },
    { .name = "mpc", .type = CLI_FLAG, TO(mpc),
      .help = "enable Multipath Angle Correction (Section IX-E); --seed N seeds it" },
    { .name = "seed", .metavar = "N", .def = "1", .type = CLI_INT, TO(seed), .max = 2147483647L,
      .help = "the seed of --mpc" },
    { .name = "no-turns", .type = CLI_FLAG, TO(no_turns),
      .help = "the TrackBot does not rotate its chassis (a standing or hand-carried\n"
              "antenna): every period's turn is 0. Without it, a trace with no turn_deg\n"
              "column is replayed as if every commanded turn was made (warned)" },
    { .name = "format", .metavar = "F", .def = "csv", .type = CLI_CHOICE, .choices = fmt_choices,
      TO(jsonl), .section = "Output:", .help = "csv | jsonl" },
    { .name = "truth", .type = CLI_FLAG, TO(truth),
      .help = "print an error summary (P50/P90/P99/max, within 1 m / 40 deg / 1 m/s)\n"
              "to stderr; needs ground-truth columns" },
    { .name = "rate", .metavar = "X", .def = "0", .type = CLI_CALL, .call = parse_rate,
      .hi = 1e6,
      .help = "pace by the trace's timestamps: 1 real time, 2 twice as fast, 0 as fast\n"
              "as possible" },
    { .name = "loop", .type = CLI_FLAG, TO(loop),
      .help = "start again at the end of the file (not with stdin); Ctrl-C stops" },
    { .name = "start", .metavar = "S", .def = "0", .type = CLI_REAL, TO(start), .hi = CLI_NO_MAX,
      .help = "skip sweeps that begin earlier than S seconds after the first row" },
    { .name = "duration", .metavar = "S", POSITIVE, TO(duration), SEEN(have_duration),
      .help = "stop after sweeps beginning more than S seconds after --start" },
    { .name = "progress", .type = CLI_FLAG, TO(progress),
      .help = "progress on stderr [on when stderr is a terminal]" },
    { .name = "threads", .metavar = "N", .def = "2", .type = CLI_INT, TO(threads), .max = 8,
      .help = "threads that read a trace file of 8 MB or more, part by part, while\n"
              "the estimator runs; the output is the same with any N. 0: one thread" },
    { .name = "plot-sweep", .metavar = "N", .type = CLI_INT, TO(plot_sweep), SEEN(have_plot),
      .max = 2000000000L,
      .help = "draw sweep N (polar: RSSI against the fitted, shifted pattern) with\n"
              "gnuplot to --plot-out FILE and stop" },
    { .name = "plot-out", .metavar = "FILE", .type = CLI_STRING, TO(plot_out),
      .help = "the plot of --plot-sweep, .svg or .png [sweep-N.svg]" },
    { .name = "help", .short_name = 'h', .type = CLI_HELP, .help = "this help" },
    { .name = "version", .short_name = 'V', .type = CLI_VERSION, .help = "version" },
    { .name = NULL }
};

static void help(void);

static void version(void)
{
    printf("%s (libarrest) %s, %s arrest_real_t, %d bins\n", PROG, ARREST_VERSION,
           ARREST_REAL_IS_DOUBLE ? "double" : "float", ARREST_SWEEP_BINS);
}

static const cli_tool_t tool = { .prog = PROG, .opts = options, .help = help,
                                  .version = version, .help_col = 22, .operands = 1,
                                  .more = publish_long, .more_parse = parse_publish };

static void help(void)
{
    arrest_gains_t g;
    arrest_gains_builtin(ARREST_STRATEGY_OPTIMISTIC, &g);
    printf("Usage: %s [OPTIONS] TRACE.csv|-\n"
"Replay an RSSI trace (traces/FORMAT.md) through the ARREST estimator and controller and write,\n"
"for every sweep, the observations, the LQG estimate and the command, as CSV (default) or JSON\n"
"Lines on stdout. With ground truth in the trace, error columns are added.\n"
"\n", PROG);
    cli_opt_help(&tool, stdout);
    printf("The compiled-in gains: the %s design, dt %g s, v_L^max %g m/s.\n",
           arrest_gains_builtin_design(), (double)g.dt_s, (double)g.v_l_max_mps);
    publish_help(stdout); /* publishing */
    printf("\n"
"Output columns: %s\n"
"  (+ %s with ground truth)\n"
"Exit status: 0 success, 1 bad input data or I/O error (FILE:LINE: message), 2 usage error.\n",
           replay_columns(), replay_truth_columns());
}

static void parse_opts(int argc, char **argv, opts_t *o)
{
    static const arrest_aoa_config_t aoa = ARREST_AOA_CONFIG_INIT;
    char why[300];
    int first; /* the first operand */
    memset(o, 0, sizeof(*o));
    publish_opts_init(&o->pub, 0); /* publishing: the module's defaults */
    o->aoa = aoa;                  /* the library's settings; three options set some of them */
    o->progress = isatty(STDERR_FILENO);
    first = cli_opt_parse(&tool, argc, argv, o, NULL, NULL);
    if (first != argc - 1) {
        usage_error(first >= argc ? "missing TRACE argument" : "more than one TRACE argument");
    }
    o->trace = argv[first];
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
    if (o->plot_out != NULL && !o->have_plot) {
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
    trace_par_t par;        /* --threads: the trace read in parts (trace_par.h) */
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
        long pos = r->tr.r.fp != stdin ? trace_par_tell(&r->par) : -1;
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
    if (!r->o.have_plot) {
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
    if (r->o.have_plot) {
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
        if (!r->o.have_plot && replay_out_header(&r->out) != 0) {
            return R_WRITE_ERROR;
        }
    }
    /* not for --plot-sweep and --duration, which stop inside the trace: the reader's count of
     * rows (--progress) is then that of the rows read ahead */
    (void)trace_par_start(&r->par, &r->tr,
                          r->o.have_plot || r->o.have_duration ? 0 : (int)r->o.threads,
                          TRACE_PAR_MIN_FILE);
    while (!STOPPED && (rc = trace_par_next_sweep(&r->par, &r->acc)) == 1) {
        k = replay_sweep(r);
        if (k != R_NEXT) {
            break;
        }
    }
    trace_par_stop(&r->par);
    if (k == R_DONE || k == R_WRITE_ERROR) {
        return k;
    }
    if (k == R_NEXT && rc < 0 && !STOPPED) {
        fprintf(stderr, "%s: %s\n", PROG, r->tr.r.err);
        r->status = 1;
        return R_DONE;
    }
    r->rows = r->tr.rows;
    if (r->o.have_plot) {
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
    if (r->o.truth && !r->o.have_plot) {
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
    if (!r.o.have_plot &&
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
