/*
 * Publishing options, the middleware-neutral messages and the publisher that hands each row
 * arrest-replay prints to every enabled middleware (publish.h, docs/publishing.md).
 * No middleware header is included here: publish_dds.c and publish_lcm.c own those.
 */
#include "publish.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "cliutil.h"

void publish_opts_init(publish_opts_t *o, int listener)
{
    memset(o, 0, sizeof(*o));
    o->robot_id = listener ? -1 : 0;
    o->dds_domain = PUBLISH_DDS_DOMAIN_DEFAULT;
    o->dds_topic = PUBLISH_DDS_TOPIC_DEFAULT;
    o->dds_sweep_topic = PUBLISH_DDS_SWEEP_TOPIC_DEFAULT;
    o->dds_depth = listener ? 0 : PUBLISH_DDS_DEPTH_DEFAULT;
    o->wait_timeout = PUBLISH_WAIT_TIMEOUT_DEFAULT;
    o->lcm_channel = PUBLISH_LCM_CHANNEL_DEFAULT;
    o->lcm_sweep_channel = PUBLISH_LCM_SWEEP_CHANNEL_DEFAULT;
}

/* DDS topic names: letters, digits and '_' (no '/', which DDS forbids); LCM channels any
 * printable text without spaces. */
static int name_arg(const char *name, const char *arg, int dds, char *why, size_t n)
{
    const char *s;
    if (arg[0] == '\0' || strlen(arg) > 200) {
        snprintf(why, n, "--%s: the name must have 1 to 200 characters", name);
        return -1;
    }
    for (s = arg; *s != '\0'; s++) {
        int c = (unsigned char)*s;
        int alnum = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
        int okc = dds ? (alnum || c == '_') : (c > ' ' && c < 127);
        if (!okc) {
            snprintf(why, n, "--%s: '%s': %s", name, arg,
                     dds ? "a DDS topic name takes letters, digits and '_' only"
                         : "an LCM channel takes printable characters without spaces");
            return -1;
        }
    }
    return 0;
}

/* ROS 2 namespace: names of letters, digits and '_' (not starting with a digit) joined by '/',
 * an optional leading '/', no empty name, no trailing '/' (ROS 2's rules for a namespace). */
static int ros2_ns_arg(publish_opts_t *o, const char *arg, char *why, size_t n)
{
    const char *s = arg[0] == '/' ? arg + 1 : arg;
    int start = 1;
    if (*s == '\0' || strlen(s) > PUBLISH_ROS2_NS_MAX) {
        snprintf(why, n, "--ros2-namespace: '%s': 1 to %d characters", arg, PUBLISH_ROS2_NS_MAX);
        return -1;
    }
    o->ros2_ns = s;
    for (; *s != '\0'; s++) {
        int c = (unsigned char)*s;
        int alpha = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
        int ok = c == '/' ? !start && s[1] != '\0' : alpha || (!start && c >= '0' && c <= '9');
        if (!ok) {
            snprintf(why, n, "--ros2-namespace: '%s': names of letters, digits and '_' (not "
                     "starting with a digit) separated by single '/'", arg);
            return -1;
        }
        start = c == '/';
    }
    o->ros2 = 1;
    o->dds = 1;
    return 0;
}

static int qos_arg(publish_opts_t *o, const char *arg, char *why, size_t n)
{
    if (strcmp(arg, "sensor") == 0 || strcmp(arg, "default") == 0) {
        o->qos_sensor = arg[0] == 's';
        return 0;
    }
    snprintf(why, n, "--qos: '%s' is not default or sensor", arg);
    return -1;
}

const char *publish_dds_topic(const publish_opts_t *o, int sweep, char *buf)
{
    if (!o->ros2) {
        snprintf(buf, PUBLISH_TOPIC_MAX, "%s", sweep ? o->dds_sweep_topic : o->dds_topic);
    } else {
        snprintf(buf, PUBLISH_TOPIC_MAX, "rt/%s%s%s", o->ros2_ns != NULL ? o->ros2_ns : "",
                 o->ros2_ns != NULL ? "/" : "", sweep ? PUBLISH_ROS2_SWEEP_TOPIC
                                                      : PUBLISH_ROS2_TOPIC);
    }
    return buf;
}

static int publish_list(publish_opts_t *o, const char *arg, char *why, size_t n)
{
    char buf[64];
    char *tok, *save = NULL;
    if (strlen(arg) >= sizeof(buf)) {
        snprintf(why, n, "--publish: '%s' is not a list of dds, lcm", arg);
        return -1;
    }
    strcpy(buf, arg);
    for (tok = strtok_r(buf, ",", &save); tok != NULL; tok = strtok_r(NULL, ",", &save)) {
        if (strcmp(tok, "dds") == 0) {
            o->dds = 1;
        } else if (strcmp(tok, "lcm") == 0) {
            o->lcm = 1;
        } else {
            snprintf(why, n, "--publish: '%s' is not dds or lcm", tok);
            return -1;
        }
    }
    if (!o->dds && !o->lcm) {
        snprintf(why, n, "--publish: '%s' names no middleware (dds, lcm)", arg);
        return -1;
    }
    return 0;
}

/* A file or directory name: not empty. */
static int path_arg(const char *name, const char *arg, const char **dst, char *why, size_t n)
{
    if (arg[0] == '\0') {
        snprintf(why, n, "--%s: empty name", name);
        return -1;
    }
    *dst = arg;
    return 0;
}

int publish_opt(publish_opts_t *o, int code, const char *arg, char *why, size_t n)
{
    double v;
    switch (code) {
    case PUBLISH_OPT_PUBLISH: return publish_list(o, arg, why, n);
    case PUBLISH_OPT_SWEEPS: o->sweeps = 1; return 0;
    case PUBLISH_OPT_ROBOT:
        return cli_check_int("robot-id", arg, 0, 2147483647L, &o->robot_id, why, n);
    case PUBLISH_OPT_DDS_DOMAIN:
        return cli_check_int("dds-domain", arg, 0, PUBLISH_DDS_DOMAIN_MAX, &o->dds_domain, why, n);
    case PUBLISH_OPT_ROS2: o->ros2 = 1; o->dds = 1; return 0;
    case PUBLISH_OPT_ROS2_NS: return ros2_ns_arg(o, arg, why, n);
    case PUBLISH_OPT_QOS: return qos_arg(o, arg, why, n);
    case PUBLISH_OPT_DDS_SECURITY: return path_arg("dds-security", arg, &o->dds_security, why, n);
    case PUBLISH_OPT_DDS_TOPIC:
        o->given |= PUBLISH_GIVEN_TOPIC;
        o->dds_topic = arg;
        return name_arg("dds-topic", arg, 1, why, n);
    case PUBLISH_OPT_DDS_SWEEP_TOPIC:
        o->given |= PUBLISH_GIVEN_TOPIC;
        o->dds_sweep_topic = arg;
        return name_arg("dds-sweep-topic", arg, 1, why, n);
    case PUBLISH_OPT_DDS_DEPTH:
        o->given |= PUBLISH_GIVEN_DEPTH;
        return cli_check_int("dds-depth", arg, 0, 1000000L, &o->dds_depth, why, n);
    case PUBLISH_OPT_DDS_TL: o->dds_transient_local = 1; return 0;
    case PUBLISH_OPT_WAIT_READERS:
        return cli_check_int("wait-readers", arg, 0, 1000000L, &o->wait_readers, why, n);
    case PUBLISH_OPT_WAIT_TIMEOUT:
        if (cli_check_real("wait-timeout", arg, 0.0, 0, 86400.0, &v, why, n) != 0) {
            return -1;
        }
        o->wait_timeout = v;
        return 0;
    case PUBLISH_OPT_LINGER:
        if (cli_check_real("linger", arg, 0.0, 0, 86400.0, &v, why, n) != 0) {
            return -1;
        }
        o->linger = v;
        return 0;
    case PUBLISH_OPT_LCM_URL:
        if (arg[0] == '\0') {
            snprintf(why, n, "--lcm-url: empty URL");
            return -1;
        }
        o->lcm_url = arg;
        return 0;
    case PUBLISH_OPT_LCM_CHANNEL:
        o->lcm_channel = arg;
        return name_arg("lcm-channel", arg, 0, why, n);
    case PUBLISH_OPT_LCM_SWEEP_CHANNEL:
        o->lcm_sweep_channel = arg;
        return name_arg("lcm-sweep-channel", arg, 0, why, n);
    case PUBLISH_OPT_LCM_LOG: return path_arg("lcm-log", arg, &o->lcm_log, why, n);
    case PUBLISH_OPT_MCAP: return path_arg("mcap", arg, &o->mcap, why, n);
    default:
        return 1;
    }
}

int publish_opts_check(const publish_opts_t *o, char *why, size_t n)
{
    if (o->dds && !publish_dds_available()) {
        snprintf(why, n, "DDS: this build has no Cyclone DDS; install %s and rebuild (make tools)",
                 PUBLISH_DDS_PACKAGES);
        return -1;
    }
    if ((o->lcm || o->lcm_log != NULL) && !publish_lcm_available()) {
        snprintf(why, n, "LCM: this build has no LCM; install %s and rebuild (make tools)",
                 PUBLISH_LCM_PACKAGES);
        return -1;
    }
    if (o->sweeps && !o->dds && !o->lcm && o->lcm_log == NULL) {
        snprintf(why, n, "--publish-sweeps needs --publish dds|lcm or --lcm-log FILE");
        return -1;
    }
    if (o->ros2 && (o->given & PUBLISH_GIVEN_TOPIC)) {
        snprintf(why, n, "--ros2 names its topics itself: give --ros2-namespace, not --dds-topic "
                 "or --dds-sweep-topic");
        return -1;
    }
    if ((o->qos_sensor || o->dds_security != NULL) && !o->dds) {
        snprintf(why, n, "%s is a DDS option: give --publish dds (or --ros2)",
                 o->qos_sensor ? "--qos" : "--dds-security");
        return -1;
    }
    if (o->dds && o->sweeps && strcmp(o->dds_topic, o->dds_sweep_topic) == 0) {
        snprintf(why, n, "--dds-topic and --dds-sweep-topic must differ (two types)");
        return -1;
    }
    if ((o->lcm || o->lcm_log != NULL) && o->sweeps &&
        strcmp(o->lcm_channel, o->lcm_sweep_channel) == 0) {
        snprintf(why, n, "--lcm-channel and --lcm-sweep-channel must differ (two types)");
        return -1;
    }
    if (o->sweeps && ARREST_SWEEP_BINS != PUBLISH_BINS) {
        snprintf(why, n, "--publish-sweeps: the Sweep message has %d bins, this build %d",
                 PUBLISH_BINS, ARREST_SWEEP_BINS);
        return -1;
    }
    return 0;
}

const char *publish_compiled(void)
{
    int d = publish_dds_available(), l = publish_lcm_available();
    return d && l ? "dds lcm" : d ? "dds" : l ? "lcm" : "none";
}

void publish_help(FILE *fp)
{
    fprintf(fp,
"Publishing (docs/publishing.md; this build: %s). Run it on loopback or in a private network\n"
"namespace only (test/cli/netns.sh): DDS and LCM at their defaults multicast on the real network.\n"
"  --publish M[,M]     publish every row over M = dds | lcm (repeatable); stdout is unchanged\n"
"  --publish-sweeps    also publish each closed sweep (the tracker's input)\n"
"  --robot-id ID       robot id in every message, the DDS key (default 0)\n"
"  --dds-domain N      DDS domain (default %d)\n"
"  --dds-topic NAME    Estimate topic (default %s)\n"
"  --dds-sweep-topic NAME  Sweep topic (default %s)\n"
"  --dds-depth N       reliable, keep-last N per robot (default %d); 0: keep all (a lagging\n"
"                      reader then slows the replay down instead of missing samples)\n"
"  --dds-transient-local  keep the last N samples for late-joining readers (with --linger)\n"
"  --wait-readers N    before sending, wait for N matched DDS readers (default 0), then 0.25 s\n"
"  --wait-timeout S    bound of that wait and of the final wait for acknowledgements (default %g)\n"
"  --linger S          keep the writers alive S seconds after the last row (default 0)\n"
"  --lcm-url URL       LCM provider (default: $LCM_DEFAULT_URL, else LCM's own,\n"
"                      udpm://239.255.76.67:7667?ttl=0)\n"
"  --lcm-channel NAME  Estimate channel (default %s)\n"
"  --lcm-sweep-channel NAME  Sweep channel (default %s)\n"
"  --lcm-log FILE      also write the messages to an LCM event log (lcm-logplayer plays it)\n"
"  --mcap FILE         also record every estimate and sweep to an MCAP file (Foxglove,\n"
"                      docs/mcap.md): channels %s and %s, JSON\n",
            publish_compiled(), PUBLISH_DDS_DOMAIN_DEFAULT, PUBLISH_DDS_TOPIC_DEFAULT,
            PUBLISH_DDS_SWEEP_TOPIC_DEFAULT, PUBLISH_DDS_DEPTH_DEFAULT,
            PUBLISH_WAIT_TIMEOUT_DEFAULT, PUBLISH_LCM_CHANNEL_DEFAULT,
            PUBLISH_LCM_SWEEP_CHANNEL_DEFAULT, PUBLISH_MCAP_ESTIMATE_TOPIC, PUBLISH_MCAP_SWEEP_TOPIC);
    publish_help_dds_mode(fp);
}

void publish_help_dds_mode(FILE *fp)
{
    fprintf(fp,
"  --ros2              ROS 2 mode (implies DDS): topics rt/[NS/]arrest/estimate and\n"
"                      rt/[NS/]arrest/sweep, types arrest_msgs::msg::dds_::Estimate_ / Sweep_\n"
"                      (ros2/arrest_msgs), unkeyed: robot_id is a field, every robot shares one\n"
"                      topic; ROS 2's default QoS (reliable, volatile, keep-last 10)\n"
"  --ros2-namespace NS  node namespace: rt/NS/arrest/... (implies --ros2)\n"
"  --qos P             default | sensor (ROS 2's sensor-data profile: best effort, keep-last\n"
"                      %d unless --dds-depth; a reliable reader does not match it)\n"
"  --dds-security DIR  DDS Security (authentication, access control, encryption) with the\n"
"                      files of DIR as scripts/dds-pki.sh makes them (docs/security.md)\n",
            PUBLISH_SENSOR_DEPTH);
}

/* ---- conversions ---- */

static int64_t to_ns(double t_s)
{
    double ns = floor(t_s * 1e9 + 0.5);
    if (!(ns > -9.2e18 && ns < 9.2e18)) {
        return 0;
    }
    return (int64_t)ns;
}

/* The fields both messages begin with (publish.h): the robot, the sweep and its time */
#define STAMP(m, robot, row)                                                                 \
    ((m)->robot_id = (robot), (m)->sweep_id = (int64_t)(row)->sweep, (m)->t_s = (row)->t_s,   \
     (m)->t_ns = to_ns((row)->t_s))

/* The Estimate fields that carry a tracker result's real fields: one table for both directions */
typedef struct {
    size_t msg; /* offset of a double in publish_estimate_t */
    size_t res; /* offset of an arrest_real_t in arrest_tracker_result_t */
} real_field_t;

#define REAL_FIELD(m, r) { offsetof(publish_estimate_t, m), offsetof(arrest_tracker_result_t, r) }
static const real_field_t real_fields[] = {
    REAL_FIELD(d_obs_m, d_obs_m),
    REAL_FIELD(aoa_obs_deg, aoa_obs_deg),
    REAL_FIELD(p_mean_dbm, p_mean_dbm),
    REAL_FIELD(d_e_m, d_e_m),
    REAL_FIELD(v_rel_obs_mps, speed.v_rel_mps),
    REAL_FIELD(d_prior_m, x_prior[0]),
    REAL_FIELD(v_rel_prior_mps, x_prior[1]),
    REAL_FIELD(theta_prior_deg, x_prior[2]),
    REAL_FIELD(d_post_m, x_post[0]),
    REAL_FIELD(v_rel_post_mps, x_post[1]),
    REAL_FIELD(theta_post_deg, x_post[2]),
    REAL_FIELD(v_l_est_mps, v_l_est_mps),
    REAL_FIELD(v_rel_next_mps, v_rel_est_mps),
    REAL_FIELD(turn_deg, turn_deg),
    REAL_FIELD(v_f_cmd_mps, v_f_cmd_mps),
    REAL_FIELD(duration_s, duration_s),
    REAL_FIELD(mean_cluster_deg, aoa.mean_cluster_deg),
    REAL_FIELD(mean_gap_deg, aoa.mean_gap_deg),
    REAL_FIELD(contrast, aoa.contrast),
    REAL_FIELD(margin, aoa.margin),
    REAL_FIELD(aoa_basic_deg, aoa.basic_deg),
    REAL_FIELD(aoa_cluster_deg, aoa.cluster_deg),
    REAL_FIELD(blend, aoa.blend),
    REAL_FIELD(cost_min, aoa.cost_min),
    REAL_FIELD(cost_mean, aoa.cost_mean),
};
#undef REAL_FIELD
#define N_REAL_FIELDS (sizeof(real_fields) / sizeof(real_fields[0]))

void publish_estimate_from_row(publish_estimate_t *m, const replay_row_t *row, int32_t robot_id,
                               int32_t method, int32_t strategy)
{
    const arrest_tracker_result_t *r = row->res;
    size_t i;
    memset(m, 0, sizeof(*m));
    STAMP(m, robot_id, row);
    m->period = (int32_t)r->period;
    for (i = 0; i < N_REAL_FIELDS; i++) {
        *(double *)(void *)((char *)m + real_fields[i].msg) =
            (double)*(const arrest_real_t *)(const void *)((const char *)r + real_fields[i].res);
    }
    m->n_valid = (int32_t)r->aoa.n_valid;
    m->n_clusters = (int32_t)r->aoa.n_clusters;
    m->flags = (int32_t)r->flags;
    m->obs_err = (int32_t)r->obs_err;
    m->method = method;
    m->strategy = strategy;
    m->has_truth = row->has_truth ? 1 : 0;
    m->truth_d_m = row->has_truth ? row->truth_d : NAN;
    m->truth_aoa_deg = row->has_truth ? row->truth_aoa : NAN;
    m->truth_v_l_mps = row->has_truth ? row->truth_vl : NAN;
    m->err_d_m = row->has_truth ? row->err_d : NAN;
    m->err_aoa_deg = row->has_truth ? row->err_aoa : NAN;
    m->err_v_l_mps = row->has_truth ? row->err_vl : NAN;
}

void publish_estimate_to_row(const publish_estimate_t *m, arrest_tracker_result_t *res,
                             replay_row_t *row)
{
    size_t i;
    memset(res, 0, sizeof(*res));
    memset(row, 0, sizeof(*row));
    res->period = (uint32_t)m->period;
    res->flags = (uint32_t)m->flags;
    res->obs_err = (arrest_err_t)m->obs_err;
    res->aoa.aoa_deg = (arrest_real_t)m->aoa_obs_deg;
    for (i = 0; i < N_REAL_FIELDS; i++) {
        *(arrest_real_t *)(void *)((char *)res + real_fields[i].res) =
            (arrest_real_t)*(const double *)(const void *)((const char *)m + real_fields[i].msg);
    }
    res->aoa.n_valid = (uint16_t)m->n_valid;
    res->aoa.n_clusters = (uint16_t)m->n_clusters;
    res->speed.v_l_next_mps = (arrest_real_t)m->v_l_est_mps;
    row->sweep = (long)m->sweep_id;
    row->t_s = m->t_s;
    row->res = res;
    row->has_truth = m->has_truth != 0;
    /* replay_out_row() recomputes the errors from these, exactly as arrest-replay did */
    row->truth_d = m->has_truth ? m->truth_d_m : NAN;
    row->truth_aoa = m->has_truth ? m->truth_aoa_deg : NAN;
    row->truth_vl = m->has_truth ? m->truth_v_l_mps : NAN;
}

void publish_sweep_from(publish_sweep_t *m, const replay_row_t *row, const arrest_sweep_t *sw,
                        int32_t robot_id, double t_first_s, double v_f_mps, double turn_deg,
                        int obstacle)
{
    uint32_t k;
    memset(m, 0, sizeof(*m));
    STAMP(m, robot_id, row);
    m->t_first_s = t_first_s;
    m->n_bins = PUBLISH_BINS;
    m->first_bin_deg = (double)arrest_sweep_bin_angle(0);
    m->bin_step_deg = ARREST_SWEEP_STEP_DEG;
    m->n_valid = (int32_t)sw->n_valid;
    m->n_samples = (int32_t)sw->n_samples;
    for (k = 0; k < PUBLISH_BINS; k++) {
        if (k < ARREST_SWEEP_BINS && sw->count[k] > 0) {
            m->count[k] = (int32_t)sw->count[k];
            m->rssi_sum_dbm[k] = sw->sum[k];
            m->rssi_dbm[k] = (double)sw->sum[k] / (double)sw->count[k];
        } else {
            m->rssi_dbm[k] = NAN;
        }
    }
    m->v_f_mps = v_f_mps;
    m->turn_deg = turn_deg;
    m->obstacle = obstacle ? 1 : 0;
    m->has_truth = row->has_truth ? 1 : 0;
    m->truth_d_m = row->has_truth ? row->truth_d : NAN;
    m->truth_aoa_deg = row->has_truth ? row->truth_aoa : NAN;
    m->truth_v_l_mps = row->has_truth ? row->truth_vl : NAN;
}

/* ---- the publisher ---- */

int publish_open(publisher_t *p, const publish_opts_t *o, int32_t method, int32_t strategy,
                 const char *prog)
{
    char err[512];
    memset(p, 0, sizeof(*p));
    p->opt = *o;
    p->prog = prog;
    /* Baseline always correlates with the basic method (arrest/tracker.h) */
    p->method = strategy == ARREST_STRATEGY_BASELINE ? (int32_t)ARREST_AOA_BASIC : method;
    p->strategy = strategy;
    if (!o->dds && !o->lcm && o->lcm_log == NULL && o->mcap == NULL) {
        return 0;
    }
    p->open = 1;
    if (o->mcap != NULL) {
        p->mcap = publish_mcap_open(o->mcap, prog, err, sizeof(err));
        if (p->mcap == NULL) {
            fprintf(stderr, "%s: MCAP: %s\n", prog, err);
            publish_close(p);
            return -1;
        }
    }
    if (o->dds) {
        p->dds = publish_dds_open(o, err, sizeof(err));
        if (p->dds == NULL) {
            fprintf(stderr, "%s: DDS: %s\n", prog, err);
            publish_close(p);
            return -1;
        }
    }
    if (o->lcm || o->lcm_log != NULL) {
        p->lcm = publish_lcm_open(o, err, sizeof(err));
        if (p->lcm == NULL) {
            fprintf(stderr, "%s: LCM: %s\n", prog, err);
            publish_close(p);
            return -1;
        }
    }
    if (p->dds != NULL && o->wait_readers > 0) {
        long got = publish_dds_wait_readers(p->dds, o->wait_readers, o->wait_timeout);
        if (got < o->wait_readers) {
            fprintf(stderr, "%s: DDS: warning: %ld of %ld readers matched (--wait-timeout %g s); "
                    "publishing anyway\n", prog, got, o->wait_readers, o->wait_timeout);
        }
    }
    return 0;
}

void publish_row(publisher_t *p, const replay_row_t *row, const arrest_sweep_t *sw,
                 double t_first_s, double v_f_mps, double turn_deg, int obstacle)
{
    static publish_sweep_t ms;
    publish_estimate_t me;
    char err[512];
    int32_t id = (int32_t)p->opt.robot_id;
    if (!p->open) {
        return;
    }
    if (p->opt.sweeps || p->mcap != NULL) {
        publish_sweep_from(&ms, row, sw, id, t_first_s, v_f_mps, turn_deg, obstacle);
    }
    publish_estimate_from_row(&me, row, id, p->method, p->strategy);
    /* A middleware that fails once is dropped: a blocked DDS writer would stall every row. */
    if (p->dds != NULL) {
        if ((p->opt.sweeps && publish_dds_sweep(p->dds, &ms, err, sizeof(err)) != 0) ||
            publish_dds_estimate(p->dds, &me, err, sizeof(err)) != 0) {
            fprintf(stderr, "%s: DDS: sweep %ld: %s; stopped publishing over DDS\n", p->prog,
                    row->sweep, err);
            publish_dds_close(p->dds, 0.0, 0.0, err, sizeof(err));
            p->dds = NULL;
            p->failed = 1;
        }
    }
    if (p->lcm != NULL) {
        if ((p->opt.sweeps && publish_lcm_sweep(p->lcm, &ms, err, sizeof(err)) != 0) ||
            publish_lcm_estimate(p->lcm, &me, err, sizeof(err)) != 0) {
            fprintf(stderr, "%s: LCM: sweep %ld: %s; stopped publishing over LCM\n", p->prog,
                    row->sweep, err);
            publish_lcm_close(p->lcm, err, sizeof(err));
            p->lcm = NULL;
            p->failed = 1;
        }
    }
    if (p->mcap != NULL && (publish_mcap_sweep(p->mcap, &ms, err, sizeof(err)) != 0 ||
                            publish_mcap_estimate(p->mcap, &me, err, sizeof(err)) != 0)) {
        fprintf(stderr, "%s: MCAP: sweep %ld: %s; recording dropped\n", p->prog, row->sweep, err);
        publish_mcap_abort(p->mcap);
        p->mcap = NULL;
        p->failed = 1;
    }
    p->sent++;
}

int publish_close(publisher_t *p)
{
    char err[512];
    int rc = p->failed ? -1 : 0;
    if (!p->open) {
        return 0;
    }
    if (p->dds != NULL) {
        if (publish_dds_close(p->dds, p->opt.wait_timeout, p->opt.linger, err, sizeof(err)) != 0) {
            fprintf(stderr, "%s: DDS: %s\n", p->prog, err);
            rc = -1;
        }
        p->dds = NULL;
    }
    if (p->lcm != NULL) {
        if (publish_lcm_close(p->lcm, err, sizeof(err)) != 0) {
            fprintf(stderr, "%s: LCM: %s\n", p->prog, err);
            rc = -1;
        }
        p->lcm = NULL;
    }
    if (p->mcap != NULL) {
        if (publish_mcap_close(p->mcap, err, sizeof(err)) != 0) {
            fprintf(stderr, "%s: MCAP: %s\n", p->prog, err);
            rc = -1;
        }
        p->mcap = NULL;
    }
    p->open = 0;
    return rc;
}
