/*
 * arrest-listen: subscribe to what arrest-replay --publish sends (Cyclone DDS or LCM, or an LCM
 * event log) and print it: the Estimate messages as the same CSV (or JSON Lines) arrest-replay
 * writes on stdout, byte for byte for the same build type; with --sweeps the Sweep messages as a
 * trace that arrest-replay can replay. docs/publishing.md.
 * Exit codes: 0 count reached (or the log/--timeout ended after at least one message), 1 timeout
 * before the count, no message, or a runtime error, 2 usage error, 130 interrupted (SIGINT),
 * 143 terminated (SIGTERM), 141 (SIGPIPE) when the reader of stdout went away.
 */
#include <errno.h>
#include <getopt.h>
#include <stdint.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "arrest/arrest.h"
#include "cliopt.h"
#include "cliutil.h"
#include "csv.h"
#include "publish.h"
#include "replay_out.h"

#define PROG "arrest-listen"
static const char *const fmt_choices[] = { "csv", "jsonl", NULL };
#define usage_error(...) cli_usage_error(PROG, __VA_ARGS__)
#define MAX_ROBOTS 1024
/* Largest sweep id a trace may carry (traces/FORMAT.md; what the trace reader accepts). */
#define LISTEN_MAX_SWEEP_ID 2000000000LL


typedef struct {
    publish_opts_t mw;
    const char *log_read;
    int jsonl;
    long count;
    double timeout;
    int have_timeout;
    long end_sweep;
    int have_end_sweep;
} opts_t;

/* --robots: the ids expected, for the report (robots never heard of are named) */
static int32_t expected[MAX_ROBOTS];
static int n_expected;

static void parse_robots(const char *prog, const cli_opt_t *opt, const char *arg, void *base)
{
    char buf[32];
    const char *p = arg;
    (void)prog;
    (void)opt;
    (void)base;
    for (;;) {
        size_t len = strcspn(p, ",");
        long v;
        if (len == 0 || len >= sizeof(buf) || n_expected == MAX_ROBOTS) {
            usage_error("--robots: '%s' is not a list of at most %d robot ids", arg, MAX_ROBOTS);
        }
        memcpy(buf, p, len);
        buf[len] = '\0';
        if (csv_parse_long(buf, 0, 2147483647L, &v) != 0) {
            usage_error("--robots: '%s' is not a robot id (an integer >= 0)", buf);
        }
        expected[n_expected++] = (int32_t)v;
        if (p[len] == '\0') {
            break;
        }
        p += len + 1;
    }
}

/* the options shared with arrest-replay (cli/publish/publish.h), as this tool names them */
static const struct option publish_long[] = {
    { "sweeps", no_argument, NULL, PUBLISH_OPT_SWEEPS },
    { "robot-id", required_argument, NULL, PUBLISH_OPT_ROBOT },
    { "dds-domain", required_argument, NULL, PUBLISH_OPT_DDS_DOMAIN },
    { "dds-topic", required_argument, NULL, PUBLISH_OPT_DDS_TOPIC },
    { "dds-sweep-topic", required_argument, NULL, PUBLISH_OPT_DDS_SWEEP_TOPIC },
    { "dds-depth", required_argument, NULL, PUBLISH_OPT_DDS_DEPTH },
    { "dds-transient-local", no_argument, NULL, PUBLISH_OPT_DDS_TL },
    { "lcm-url", required_argument, NULL, PUBLISH_OPT_LCM_URL },
    { "lcm-channel", required_argument, NULL, PUBLISH_OPT_LCM_CHANNEL },
    { "lcm-sweep-channel", required_argument, NULL, PUBLISH_OPT_LCM_SWEEP_CHANNEL },
    PUBLISH_DDS_MODE_LONG_OPTIONS,
    { "mcap", required_argument, NULL, PUBLISH_OPT_MCAP },
    { NULL, 0, NULL, 0 }
};

static int parse_publish(void *base, int code, const char *arg, char *why, size_t n)
{
    return publish_opt(&((opts_t *)base)->mw, code, arg, why, n);
}

#define TO(f) CLI_TO(opts_t, f)

static const cli_opt_t options[] = {
    { .name = "dds", .type = CLI_FLAG, TO(mw.dds), .section = "Source (one of):",
      .help = "subscribe over Cyclone DDS" },
    { .name = "lcm", .type = CLI_FLAG, TO(mw.lcm), .help = "subscribe over LCM" },
    { .name = "lcm-log-read", .metavar = "FILE", .type = CLI_STRING, TO(log_read),
      .help = "decode an LCM event log (lcm-logger's, or arrest-replay --lcm-log's;\n"
              "- reads it from standard input)" },
    { .name = "count", .metavar = "N", .type = CLI_INT, TO(count), .min = 1, .max = 2000000000L,
      .section = "Selection (and --sweeps, --robot-id below):",
      .help = "stop after N messages (exit 0)" },
    { .name = "timeout", .metavar = "S", .type = CLI_REAL, TO(timeout),
      CLI_SEEN(opts_t, have_timeout), .lo_open = 1, .hi = CLI_NO_MAX,
      .help = "give up S seconds after start (exit 1 if --count was not reached, or no\n"
              "message came) [wait for ever]" },
    { .name = "format", .metavar = "F", .def = "csv", .type = CLI_CHOICE, .choices = fmt_choices,
      TO(jsonl), .section = "Output (and --mcap below):",
      .help = "csv | jsonl; the CSV header comes with the first message (it\n"
              "has the error columns when the publisher's trace had ground truth)" },
    { .name = "robots", .metavar = "LIST", .type = CLI_CALL, .call = parse_robots,
      .section = "Report:",
      .help = "robot ids expected (e.g. 0,1,2): the report names those never heard" },
    { .name = "end-sweep", .metavar = "ID", .type = CLI_INT, TO(end_sweep),
      CLI_SEEN(opts_t, have_end_sweep), .max = (long)LISTEN_MAX_SWEEP_ID,
      .help = "the last sweep id of every publisher's stream (known from its trace):\n"
              "the report counts the sweeps lost after a robot's last received one" },
    { .name = "help", .short_name = 'h', .type = CLI_HELP, .help = "this help" },
    { .name = "version", .short_name = 'V', .type = CLI_VERSION, .help = "version" },
    { .name = NULL }
};

static void help(void);

static void version(void)
{
    printf("%s (libarrest) %s, %s arrest_real_t, middleware: %s\n", PROG, ARREST_VERSION,
           ARREST_REAL_IS_DOUBLE ? "double" : "float", publish_compiled());
}

static const cli_tool_t tool = { .prog = PROG, .opts = options, .help = help,
                                  .version = version, .help_col = 22, .more = publish_long,
                                  .more_parse = parse_publish };

static void help(void)
{
    printf("Usage: %s --dds|--lcm|--lcm-log-read FILE [OPTIONS]\n"
"Receive what arrest-replay --publish sends and print it on stdout: Estimate messages as the same\n"
"CSV columns (or JSON Lines) arrest-replay writes, Sweep messages (--sweeps) as a trace.\n"
"Run it on loopback or in a private network namespace only (test/cli/netns.sh).\n"
"This build: middleware %s.\n"
"\n", PROG, publish_compiled());
    cli_opt_help(&tool, stdout);
    printf("Selection, shared with arrest-replay:\n"
"  --sweeps            the Sweep topic/channel instead of Estimate: print a trace\n"
"                      (t_s,sweep,angle_deg,rssi_dbm,v_f_mps,turn_deg,obstacle[,truth]) that\n"
"                      arrest-replay replays to the same estimates\n"
"  --robot-id ID       only this robot's messages (default: all; give it when several robots\n"
"                      publish, the output has no robot column)\n"
"DDS:\n"
"  --dds-domain N      domain (default %d)\n"
"  --dds-topic NAME    Estimate topic (default %s)\n"
"  --dds-sweep-topic NAME  Sweep topic (default %s)\n"
"  --dds-depth N       reader history keep-last N (default 0: keep all)\n"
"  --dds-transient-local  also receive the history of a transient-local writer (late joining)\n",
           PUBLISH_DDS_DOMAIN_DEFAULT, PUBLISH_DDS_TOPIC_DEFAULT, PUBLISH_DDS_SWEEP_TOPIC_DEFAULT);
    publish_help_dds_mode(stdout);
    printf("LCM:\n"
"  --lcm-url URL       LCM provider (default: $LCM_DEFAULT_URL, else LCM's own,\n"
"                      udpm://239.255.76.67:7667?ttl=0)\n"
"  --lcm-channel NAME  Estimate channel (default %s)\n"
"  --lcm-sweep-channel NAME  Sweep channel (default %s)\n"
"Output, shared with arrest-replay:\n"
"  --mcap FILE         also record the messages received to an MCAP file (docs/mcap.md)\n"
"\n"
"At exit, stderr gets one line per robot: messages received and losses (gaps in sweep ids; LCM\n"
"may drop datagrams, reliable DDS should not). Losses after a robot's last received sweep are\n"
"counted against --end-sweep; without it they cannot be (no message announces a stream's end),\n"
"nor can losses before its first received sweep: the report says so, names the --robots that\n"
"sent nothing, and with --count says how many of the N messages did not arrive.\n"
"Exit status: 0 count reached (or end of log / --timeout after at least one message), 1 timeout\n"
"before the count or no message, or a runtime error, 2 usage error, 130 interrupted (SIGINT),\n"
"143 terminated (SIGTERM); a closed stdout pipe ends it quietly with SIGPIPE's status.\n",
           PUBLISH_LCM_CHANNEL_DEFAULT, PUBLISH_LCM_SWEEP_CHANNEL_DEFAULT);
}

static void parse_opts(int argc, char **argv, opts_t *o)
{
    int sources;
    memset(o, 0, sizeof(*o));
    publish_opts_init(&o->mw, 1); /* the module's defaults for a listener */
    cli_opt_parse(&tool, argc, argv, o, NULL, NULL);
    sources = o->mw.dds + o->mw.lcm + (o->log_read != NULL);
    if (sources != 1) {
        usage_error(sources ? "give only one of --dds, --lcm, --lcm-log-read"
                            : "no source: give --dds, --lcm or --lcm-log-read FILE");
    }
    if (o->mw.ros2 && (o->mw.given & PUBLISH_GIVEN_TOPIC)) {
        usage_error("--ros2 names its topics itself: give --ros2-namespace, not --dds-topic or "
                    "--dds-sweep-topic");
    }
    if ((o->mw.qos_sensor || o->mw.dds_security != NULL) && !o->mw.dds) {
        usage_error("%s is a DDS option: give --dds (or --ros2)",
                    o->mw.qos_sensor ? "--qos" : "--dds-security");
    }
    if (o->mw.sweeps && o->jsonl) {
        usage_error("--sweeps writes a CSV trace; --format jsonl is for estimates");
    }
    if (o->mw.dds && !publish_dds_available()) {
        usage_error("--dds: this build has no Cyclone DDS; install %s and rebuild (make tools)",
                    PUBLISH_DDS_PACKAGES);
    }
    if ((o->mw.lcm || o->log_read != NULL) && !publish_lcm_available()) {
        usage_error("%s: this build has no LCM; install %s and rebuild (make tools)",
                    o->mw.lcm ? "--lcm" : "--lcm-log-read", PUBLISH_LCM_PACKAGES);
    }
}

/* ---- per-robot bookkeeping: messages, and losses seen as gaps in the sweep ids ---- */

typedef struct {
    int32_t id;
    unsigned long got;
    int64_t first, last;
    unsigned long lost, disorder;
} robot_t;

static robot_t robots[MAX_ROBOTS];
static int n_robots;
static int too_many_robots;

static void track(int32_t id, int64_t sweep)
{
    robot_t *r = NULL;
    int i;
    for (i = 0; i < n_robots; i++) {
        if (robots[i].id == id) {
            r = &robots[i];
            break;
        }
    }
    if (r == NULL) {
        if (n_robots == MAX_ROBOTS) {
            too_many_robots = 1;
            return;
        }
        r = &robots[n_robots++];
        memset(r, 0, sizeof(*r));
        r->id = id;
        r->first = sweep;
        r->last = sweep;
        r->got = 1;
        return;
    }
    r->got++;
    if (sweep > r->last) {
        /* the gap in uint64_t: ids far apart (corrupt messages) must not overflow (B10) */
        r->lost += (unsigned long)((uint64_t)sweep - (uint64_t)r->last - 1u);
        r->last = sweep;
    } else {
        r->disorder++; /* duplicate, reordered, or the publisher restarted */
    }
}

/* What the gaps cannot tell (reliability R3): losses at the start of a stream (and at its end
 * without --end-sweep), and robots that sent nothing; with --count, the messages that did not
 * arrive in all (if the publishers sent that many). */
static void report_unknown(const char *what, const opts_t *o, long n)
{
    int i, j;
    for (j = 0; j < n_expected; j++) {
        for (i = 0; i < n_robots && robots[i].id != expected[j]; i++) {
        }
        if (i == n_robots) {
            fprintf(stderr, "%s: robot %ld: no %s received (expected: --robots)\n", PROG,
                    (long)expected[j], what);
        }
    }
    if (n_robots > 0) {
        fprintf(stderr, "%s: not counted: %s lost before a robot's first%s received sweep (no "
                "message announces a stream's start%s)%s\n", PROG, what,
                !o->have_end_sweep ? " or after its last" : "",
                !o->have_end_sweep ? " or end; give --end-sweep" : "",
                n_expected == 0 ? "; robots that sent nothing are not known (give --robots)"
                                : "");
    }
    if (o->count > 0 && n < o->count) {
        fprintf(stderr, "%s: %ld of the --count %ld %s did not arrive (if the publishers sent "
                "%ld)\n", PROG, o->count - n, o->count, what, o->count);
    }
}

/* The sweeps after a robot's last received one, against --end-sweep; "" without it. */
static const char *tail_note(const robot_t *r, long end, char *buf, size_t cap)
{
    if (end < 0) {
        return "";
    }
    if (r->last > (int64_t)end) {
        snprintf(buf, cap, ", sweeps past --end-sweep %ld", end);
    } else {
        snprintf(buf, cap, ", %lld lost at the end (the stream ends at sweep %ld)",
                 (long long)((int64_t)end - r->last), end);
    }
    return buf;
}

static void report(const char *what, const opts_t *o, long n)
{
    int i;
    char tail[96];
    for (i = 0; i < n_robots; i++) {
        const robot_t *r = &robots[i];
        fprintf(stderr, "%s: robot %ld: %lu %s received (sweeps %lld..%lld), %lu lost (gaps in "
                "sweep ids)%s, %lu out of order\n", PROG, (long)r->id, r->got, what,
                (long long)r->first, (long long)r->last, r->lost,
                tail_note(r, o->have_end_sweep ? o->end_sweep : -1, tail, sizeof(tail)), r->disorder);
    }
    if (too_many_robots) {
        fprintf(stderr, "%s: more than %d robots: losses of the others not counted\n", PROG,
                MAX_ROBOTS);
    }
    report_unknown(what, o, n);
}

/* ---- sinks ---- */

typedef struct {
    const opts_t *o;
    replay_out_t out;
    int header_done;
    long n;
    int write_error;
    unsigned long malformed; /* Sweeps refused by sweep_refusal() */
    unsigned long disordered; /* Sweeps not after the last one written (trace order) */
    unsigned long refused;   /* Estimates refused by estimate_refusal() */
    int64_t last_sweep;      /* id and time of the last Sweep written */
    double last_t_s;
    void *mcap;              /* --mcap recording */
    int mcap_failed;
} listen_t;

/* --mcap: record a message as received; a failing recording is dropped (and exit is 1). */
static void record_mcap(listen_t *l, const publish_estimate_t *e, const publish_sweep_t *s)
{
    char err[512];
    if (l->mcap == NULL) {
        return;
    }
    if ((e != NULL ? publish_mcap_estimate(l->mcap, e, err, sizeof(err))
                   : publish_mcap_sweep(l->mcap, s, err, sizeof(err))) != 0) {
        fprintf(stderr, "%s: MCAP: %s; recording dropped\n", PROG, err);
        publish_mcap_abort(l->mcap);
        l->mcap = NULL;
        l->mcap_failed = 1;
    }
}


/* An Estimate worth printing: what arrest-replay can print. Every printed real finite (the
 * ground truth may be absent, NaN), the counts in their ranges (reliability R9). */
static const char *estimate_refusal(const publish_estimate_t *m)
{
    const double v[] = { m->t_s, m->d_obs_m, m->aoa_obs_deg, m->d_post_m, m->theta_post_deg,
                         m->v_rel_post_mps, m->v_l_est_mps, m->turn_deg, m->v_f_cmd_mps,
                         m->mean_cluster_deg, m->mean_gap_deg, m->contrast, m->margin };
    size_t i;
    for (i = 0; i < sizeof(v) / sizeof(v[0]); i++) {
        if (!isfinite(v[i])) {
            return "a value not finite";
        }
    }
    if (m->has_truth && (isinf(m->truth_d_m) || isinf(m->truth_aoa_deg) ||
                         isinf(m->truth_v_l_mps))) {
        return "ground truth infinite";
    }
    if (m->n_valid < 0 || m->n_valid > ARREST_SWEEP_BINS || m->n_clusters < 0 ||
        m->n_clusters > m->n_valid || m->period < 0 || m->sweep_id < 0 ||
        m->sweep_id > LISTEN_MAX_SWEEP_ID) {
        return "a count or id out of range";
    }
    return NULL;
}

static int on_estimate(const publish_estimate_t *m, void *user)
{
    listen_t *l = user;
    arrest_tracker_result_t res;
    replay_row_t row;
    if (l->o->mw.robot_id >= 0 && m->robot_id != l->o->mw.robot_id) {
        return 0;
    }
    if (estimate_refusal(m) != NULL) {
        l->refused++;
        return 0;
    }
    track(m->robot_id, m->sweep_id);
    record_mcap(l, m, NULL);
    publish_estimate_to_row(m, &res, &row);
    if (!l->header_done) {
        /* the publisher's trace decides whether there are error columns */
        replay_out_init(&l->out, stdout, l->o->jsonl, row.has_truth, 1);
        if (replay_out_header(&l->out) != 0) {
            l->write_error = 1;
            return 1;
        }
        l->header_done = 1;
    }
    if (!l->out.truth) {
        row.has_truth = 0;
    }
    if (replay_out_row(&l->out, &row) != 0) {
        l->write_error = 1;
        return 1;
    }
    l->n++;
    return l->o->count > 0 && l->n >= l->o->count;
}

static int put_opt(char *dst, size_t n, double v)
{
    return isnan(v) ? snprintf(dst, n, "%s", "") : snprintf(dst, n, "%.17g", v);
}

/* One Sweep as trace rows: count[k] rows per valid bin whose RSSI values sum to rssi_sum_dbm[k],
 * so that replaying them rebuilds the same sweep. The first row carries the sweep's first time,
 * the others its last; the ground truth (a sweep mean) is on the first row only. */
/* Rows one Sweep message may print: ten seconds of beacons at 2,000 per second, about the
 * most frames 802.15.4 (250 kbit/s) can carry; a revolution of the paper's antenna takes about
 * one second (200 beacons). A count beyond it would make one datagram print millions of rows
 * (reliability R2). */
#define LISTEN_MAX_SWEEP_SAMPLES 20000

static int opt_real(double v, double lo, double hi) /* NaN (absent) or finite in [lo, hi) */
{
    return isnan(v) || (v >= lo && v < hi);
}

/* A Sweep worth printing as trace rows that arrest-replay reads back (traces/FORMAT.md): the
 * layout of a 360-degree sweep of ARREST_SWEEP_BINS bins starting at -180 degrees, counts
 * within the bound of arrest_sweep_t and adding up to at most LISTEN_MAX_SWEEP_SAMPLES, RSSI
 * sums whose mean is in the radio's range (reliability B3, R2), finite times in order, a sweep
 * id in the trace's range, the per-sweep columns in their ranges (R4). Returns NULL, or what is
 * wrong. */
static const char *sweep_refusal(const publish_sweep_t *m)
{
    int32_t k;
    int64_t total = 0;
    if (m->n_bins != PUBLISH_BINS || m->n_bins != ARREST_SWEEP_BINS ||
        !(fabs(m->first_bin_deg - (double)arrest_sweep_bin_angle(0)) < 1e-6) ||
        !(fabs(m->bin_step_deg - ARREST_SWEEP_STEP_DEG) < 1e-9)) {
        return "bin layout";
    }
    for (k = 0; k < m->n_bins; k++) {
        int32_t c = m->count[k];
        if (c < 0 || c > 65535) {
            return "bin count";
        }
        if (c > 0 && ((int64_t)m->rssi_sum_dbm[k] < (int64_t)c * ARREST_RSSI_MIN_DBM ||
                      (int64_t)m->rssi_sum_dbm[k] > (int64_t)c * ARREST_RSSI_MAX_DBM)) {
            return "RSSI sum";
        }
        total += c;
    }
    if (total != m->n_samples) {
        return "sample count";
    }
    if (total > LISTEN_MAX_SWEEP_SAMPLES) {
        return "more samples than a sweep can hold";
    }
    if (!isfinite(m->t_s) || !isfinite(m->t_first_s) || m->t_first_s > m->t_s ||
        fabs(m->t_s) > 1e12) {
        return "times";
    }
    if (m->sweep_id < 0 || m->sweep_id > LISTEN_MAX_SWEEP_ID) {
        return "sweep id";
    }
    if (!opt_real(m->v_f_mps, -ARREST_V_LIMIT_MPS, ARREST_V_LIMIT_MPS) ||
        !opt_real(m->turn_deg, -180.0, 180.0) || m->obstacle < 0 || m->obstacle > 1 ||
        !opt_real(m->truth_d_m, 0.0, ARREST_D_LIMIT_M) ||
        !opt_real(m->truth_aoa_deg, -180.0, 180.0) ||
        !opt_real(m->truth_v_l_mps, -ARREST_V_LIMIT_MPS, ARREST_V_LIMIT_MPS)) {
        return "per-sweep values";
    }
    return NULL;
}

/* The trace format wants sweep ids and times non-decreasing: a Sweep that comes after a later
 * one (reordered, duplicated, a restarted publisher) cannot be appended. */
static int sweep_in_order(const listen_t *l, const publish_sweep_t *m)
{
    return !l->header_done || (m->sweep_id > l->last_sweep && m->t_first_s >= l->last_t_s);
}

static int on_sweep(const publish_sweep_t *m, void *user)
{
    listen_t *l = user;
    int truth = 0;
    int32_t k;
    int first = 1;
    char vf[40], turn[40];
    if (l->o->mw.robot_id >= 0 && m->robot_id != l->o->mw.robot_id) {
        return 0;
    }
    if (sweep_refusal(m) != NULL) {
        l->malformed++;
        return 0;
    }
    if (!sweep_in_order(l, m)) {
        l->disordered++;
        return 0;
    }
    track(m->robot_id, m->sweep_id);
    record_mcap(l, NULL, m);
    if (!l->header_done) {
        l->out.truth = m->has_truth != 0;
        if (printf("# arrest-trace 1 recorded by arrest-listen --sweeps\n"
                   "t_s,sweep,angle_deg,rssi_dbm,v_f_mps,turn_deg,obstacle%s\n",
                   l->out.truth ? ",true_d_m,true_aoa_deg,true_v_l_mps" : "") < 0) {
            l->write_error = 1;
            return 1;
        }
        l->header_done = 1;
    }
    truth = l->out.truth;
    put_opt(vf, sizeof(vf), m->v_f_mps);
    put_opt(turn, sizeof(turn), m->turn_deg);
    for (k = 0; k < m->n_bins && k < PUBLISH_BINS; k++) {
        int32_t c = m->count[k], j;
        int32_t q, rem;
        double angle = m->first_bin_deg + (double)k * m->bin_step_deg;
        if (c <= 0) {
            continue;
        }
        q = m->rssi_sum_dbm[k] / c;
        rem = m->rssi_sum_dbm[k] % c;
        if (rem < 0) {
            q -= 1;
            rem += c;
        }
        for (j = 0; j < c; j++) {
            char td[40] = "", ta[40] = "", tv[40] = "";
            int rc;
            if (truth && first) {
                put_opt(td, sizeof(td), m->truth_d_m);
                put_opt(ta, sizeof(ta), m->truth_aoa_deg);
                put_opt(tv, sizeof(tv), m->truth_v_l_mps);
            }
            rc = printf("%.17g,%lld,%.17g,%ld,%s,%s,%d", first ? m->t_first_s : m->t_s,
                        (long long)m->sweep_id, angle, (long)(j < rem ? q + 1 : q), vf, turn,
                        m->obstacle ? 1 : 0);
            if (rc >= 0 && truth) {
                rc = printf(",%s,%s,%s", td, ta, tv);
            }
            if (rc < 0 || putchar('\n') == EOF) {
                l->write_error = 1;
                return 1;
            }
            first = 0;
        }
    }
    if (fflush(stdout) != 0) {
        l->write_error = 1;
        return 1;
    }
    l->last_sweep = m->sweep_id;
    l->last_t_s = m->t_s;
    l->n++;
    return l->o->count > 0 && l->n >= l->o->count;
}

/* What the LCM receiver refused (hostile or corrupt datagrams never reach the decoders). */
static void report_lcm(const void *sub)
{
    publish_lcm_rx_stats_t st;
    publish_lcm_sub_stats(sub, &st);
    if (st.refused + st.incomplete + st.truncated + st.undecodable > 0) {
        fprintf(stderr, "%s: LCM: %lu datagrams: %lu refused (malformed LC02/LC03), %lu fragmented "
                "message(s) incomplete, %lu too long, %lu not an arrest message on the channel\n",
                PROG, st.datagrams, st.refused, st.incomplete, st.truncated, st.undecodable);
    }
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void say_listening(const opts_t *o)
{
    if (o->mw.dds) {
        char topic[PUBLISH_TOPIC_MAX];
        fprintf(stderr, "%s: listening on DDS domain %ld, topic %s (%s, %s%s%s)\n", PROG,
                o->mw.dds_domain, publish_dds_topic(&o->mw, o->mw.sweeps, topic),
                o->mw.qos_sensor ? "best effort" : "reliable",
                o->mw.dds_depth > 0 || o->mw.qos_sensor ? "keep-last" : "keep-all",
                o->mw.dds_transient_local ? ", transient-local" : "",
                o->mw.dds_security != NULL ? ", DDS Security" : "");
    } else {
        fprintf(stderr, "%s: listening on LCM %s, channel %s\n", PROG,
                o->mw.lcm_url != NULL ? o->mw.lcm_url : "(default URL)",
                o->mw.sweeps ? o->mw.lcm_sweep_channel : o->mw.lcm_channel);
    }
}

/* Poll the subscription in short slices, so that a signal or the deadline is noticed promptly,
 * until --count, --timeout or a signal; the exit status (*failed: a runtime error). */
static int listen_loop(listen_t *l, const opts_t *o, void *sub, const publish_sink_t *sink,
                       int *failed)
{
    char err[600];
    int stop = 0;
    int status = -1;
    double end = o->have_timeout ? now_s() + o->timeout : INFINITY;
    while (!stop && !cli_interrupted) {
        double left = end - now_s();
        double slice = left < 0.2 ? left : 0.2;
        long got;
        if (left <= 0) {
            status = o->count > 0 || l->n == 0 ? 1 : 0;
            break;
        }
        got = o->mw.dds ? publish_dds_sub_poll(sub, slice, sink, &stop, err, sizeof(err))
                        : publish_lcm_sub_poll(sub, slice, sink, &stop, err, sizeof(err));
        if (got < 0) {
            fprintf(stderr, "%s: %s: %s\n", PROG, o->mw.dds ? "DDS" : "LCM", err);
            *failed = 1;
            return 1;
        }
    }
    if (status < 0) {
        status = stop ? 0 : 128 + (int)cli_interrupted; /* the count was reached, or a signal */
    }
    if (status == 1 && !l->write_error && o->have_timeout && now_s() >= end) {
        fprintf(stderr, "%s: timeout after %g s: %ld message%s%s\n", PROG, o->timeout, l->n,
                l->n == 1 ? "" : "s", o->count > 0 ? " (fewer than --count)" : "");
    }
    return status;
}

/* Finish the output and the recording, report what was refused; the exit status. */
static int finish(listen_t *l, const opts_t *o, void *sub, int status, int failed)
{
    char err[600];
    if (l->write_error) {
        cli_write_error(PROG);
        status = 1;
    } else {
        if (!l->header_done && !o->mw.sweeps && !failed && replay_out_header(&l->out) != 0) {
            cli_write_error(PROG);
            status = 1;
        }
        if (replay_out_finish(&l->out) != 0) {
            cli_write_error(PROG);
            status = 1;
        }
    }
    if (l->mcap != NULL && publish_mcap_close(l->mcap, err, sizeof(err)) != 0) {
        fprintf(stderr, "%s: MCAP: %s\n", PROG, err);
        l->mcap_failed = 1;
    }
    if (l->mcap_failed) {
        status = 1;
    }
    report(o->mw.sweeps ? "sweeps" : "estimates", o, l->n);
    if (l->malformed > 0) {
        fprintf(stderr, "%s: %lu malformed Sweep message(s) ignored\n", PROG, l->malformed);
    }
    if (l->disordered > 0) {
        fprintf(stderr, "%s: %lu Sweep message(s) not after the last one written (reordered, "
                "duplicated or a restarted publisher) ignored: a trace's sweeps are in order\n",
                PROG, l->disordered);
    }
    if (l->refused > 0) {
        fprintf(stderr, "%s: %lu malformed Estimate message(s) ignored (values not finite or "
                "out of range)\n", PROG, l->refused);
    }
    if (sub != NULL && o->mw.lcm) {
        report_lcm(sub);
    }
    if (sub != NULL) {
        if (o->mw.dds) {
            publish_dds_sub_close(sub);
        } else {
            publish_lcm_sub_close(sub);
        }
    }
    return status;
}

int main(int argc, char **argv)
{
    static opts_t o;
    static listen_t l;
    publish_sink_t sink;
    void *sub;
    char err[600];
    int failed = 0; /* a runtime error: no header for an empty result */
    int status;

    parse_opts(argc, argv, &o);
    cli_catch_signals(); /* SIGINT/SIGTERM stop cleanly (130/143), a closed pipe quietly (141) */
    l.o = &o;
    replay_out_init(&l.out, stdout, o.jsonl, 0, 1);
    sink.on_estimate = on_estimate;
    sink.on_sweep = on_sweep;
    sink.user = &l;
    l.mcap = o.mw.mcap != NULL ? publish_mcap_open(o.mw.mcap, PROG, err, sizeof(err)) : NULL;
    if (o.mw.mcap != NULL && l.mcap == NULL) {
        fprintf(stderr, "%s: MCAP: %s\n", PROG, err);
        return 1;
    }
    if (o.log_read != NULL) {
        long got = publish_lcm_log_read(o.log_read, &o.mw, &sink, err, sizeof(err));
        if (got < 0) {
            fprintf(stderr, "%s: %s\n", PROG, err);
            failed = 1;
        }
        status = got < 0 || (o.count > 0 && l.n < o.count) ? 1 : 0;
        return cli_exit_status(finish(&l, &o, NULL, status, failed));
    }
    sub = o.mw.dds ? publish_dds_sub_open(&o.mw, err, sizeof(err))
                   : publish_lcm_sub_open(&o.mw, err, sizeof(err));
    if (sub == NULL) {
        fprintf(stderr, "%s: %s: %s\n", PROG, o.mw.dds ? "DDS" : "LCM", err);
        publish_mcap_abort(l.mcap);
        return 1;
    }
    say_listening(&o);
    status = listen_loop(&l, &o, sub, &sink, &failed);
    return cli_exit_status(finish(&l, &o, sub, status, failed));
}
