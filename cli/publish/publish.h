/*
 * Publishing arrest-replay's per-sweep results over Cyclone DDS and LCM, and receiving them
 * (arrest-listen). The messages are defined once per middleware in msg/ (arrest.idl,
 * arrest_estimate.lcm, arrest_sweep.lcm) and generated at build time; docs/publishing.md lists
 * every field, the options and their defaults, the QoS and the network-safety rule.
 *
 *   publish.c      options, the middleware-neutral messages below and their conversion from and
 *                  to what arrest-replay prints (replay_row_t + arrest_tracker_result_t), the
 *                  publisher that fans one row out to every enabled middleware
 *   publish_dds.c  Cyclone DDS (compiled with ARREST_MW_DDS=1 against the library, or as a stub
 *                  that only says which package to install)
 *   publish_lcm.c  LCM, likewise (ARREST_MW_LCM=1)
 *
 * Host tools only: these files may allocate and print; src/ never includes them.
 */
#ifndef ARREST_CLI_PUBLISH_H
#define ARREST_CLI_PUBLISH_H

#include <stddef.h>
#include <stdint.h>

#include "arrest/arrest.h"
#include "replay_out.h"

/* ---- defaults (docs/publishing.md) ---- */
#define PUBLISH_DDS_DOMAIN_DEFAULT 0
#define PUBLISH_DDS_DOMAIN_MAX 232 /* Cyclone's port mapping: 7400 + 250 * domain < 65536 */
#define PUBLISH_DDS_TOPIC_DEFAULT "ArrestEstimate"
#define PUBLISH_DDS_SWEEP_TOPIC_DEFAULT "ArrestSweep"
#define PUBLISH_DDS_DEPTH_DEFAULT 10
#define PUBLISH_LCM_CHANNEL_DEFAULT "ARREST_ESTIMATE"
#define PUBLISH_LCM_SWEEP_CHANNEL_DEFAULT "ARREST_SWEEP"
#define PUBLISH_WAIT_TIMEOUT_DEFAULT 10.0
/* ROS 2 mode (--ros2): topics rt/[NS/]arrest/estimate and rt/[NS/]arrest/sweep, types of
 * msg/arrest_msgs.idl (ros2/arrest_msgs). --qos sensor: ROS 2's sensor-data profile. */
#define PUBLISH_ROS2_TOPIC "arrest/estimate"
#define PUBLISH_ROS2_SWEEP_TOPIC "arrest/sweep"
#define PUBLISH_ROS2_NS_MAX 120
#define PUBLISH_SENSOR_DEPTH 5
#define PUBLISH_TOPIC_MAX 256
/* MCAP recordings (--mcap, docs/mcap.md): topics and schema names */
#define PUBLISH_MCAP_ESTIMATE_TOPIC "/arrest/estimate"
#define PUBLISH_MCAP_SWEEP_TOPIC "/arrest/sweep"
#define PUBLISH_MCAP_ESTIMATE_SCHEMA "arrest_msgs/msg/Estimate"
#define PUBLISH_MCAP_SWEEP_SCHEMA "arrest_msgs/msg/Sweep"
/* Bins of the Sweep message: fixed by the message definitions (SWEEP_BINS in msg/). */
#define PUBLISH_BINS 200
/* Package names the error messages of a build without the middleware point at. */
#define PUBLISH_DDS_PACKAGES "cyclonedds-dev and cyclonedds-tools"
#define PUBLISH_LCM_PACKAGES "liblcm-dev, liblcm-bin and libglib2.0-dev"

/* ---- the messages, middleware-neutral: one field per message field, same names and units ---- */

/** Estimate: one decision period. Field documentation: msg/arrest.idl. */
typedef struct {
    int32_t robot_id;
    int64_t sweep_id;
    int64_t t_ns;
    double t_s;
    int32_t period;
    double d_obs_m, aoa_obs_deg, p_mean_dbm, d_e_m, v_rel_obs_mps;
    double d_prior_m, v_rel_prior_mps, theta_prior_deg;
    double d_post_m, v_rel_post_mps, theta_post_deg;
    double v_l_est_mps, v_rel_next_mps;
    double turn_deg, v_f_cmd_mps, duration_s;
    int32_t n_valid, n_clusters;
    double mean_cluster_deg, mean_gap_deg, contrast, margin;
    double aoa_basic_deg, aoa_cluster_deg, blend, cost_min, cost_mean;
    int32_t flags, obs_err, method, strategy;
    int32_t has_truth;
    double truth_d_m, truth_aoa_deg, truth_v_l_mps;
    double err_d_m, err_aoa_deg, err_v_l_mps;
} publish_estimate_t;

/** Sweep: one closed sweep, the tracker's input. Field documentation: msg/arrest.idl. */
typedef struct {
    int32_t robot_id;
    int64_t sweep_id;
    int64_t t_ns;
    double t_s, t_first_s;
    int32_t n_bins;
    double first_bin_deg, bin_step_deg;
    int32_t n_valid, n_samples;
    int32_t count[PUBLISH_BINS];
    int32_t rssi_sum_dbm[PUBLISH_BINS];
    double rssi_dbm[PUBLISH_BINS];
    double v_f_mps, turn_deg;
    int32_t obstacle;
    int32_t has_truth;
    double truth_d_m, truth_aoa_deg, truth_v_l_mps;
} publish_sweep_t;

/* Scalar fields of each message, for the back ends' field-by-field copies into the generated
 * types (same names there). Arrays of publish_sweep_t (count, rssi_sum_dbm, rssi_dbm) are copied
 * separately. */
#define PUBLISH_ESTIMATE_FIELDS(X) \
    X(robot_id) X(sweep_id) X(t_ns) X(t_s) X(period) X(d_obs_m) X(aoa_obs_deg) X(p_mean_dbm) \
    X(d_e_m) X(v_rel_obs_mps) X(d_prior_m) X(v_rel_prior_mps) X(theta_prior_deg) X(d_post_m) \
    X(v_rel_post_mps) X(theta_post_deg) X(v_l_est_mps) X(v_rel_next_mps) X(turn_deg) \
    X(v_f_cmd_mps) X(duration_s) X(n_valid) X(n_clusters) X(mean_cluster_deg) X(mean_gap_deg) \
    X(contrast) X(margin) X(aoa_basic_deg) X(aoa_cluster_deg) X(blend) X(cost_min) X(cost_mean) \
    X(flags) X(obs_err) X(method) X(strategy) X(has_truth) X(truth_d_m) X(truth_aoa_deg) \
    X(truth_v_l_mps) X(err_d_m) X(err_aoa_deg) X(err_v_l_mps)
#define PUBLISH_SWEEP_FIELDS(X) \
    X(robot_id) X(sweep_id) X(t_ns) X(t_s) X(t_first_s) X(n_bins) X(first_bin_deg) X(bin_step_deg) \
    X(n_valid) X(n_samples) X(v_f_mps) X(turn_deg) X(obstacle) X(has_truth) X(truth_d_m) \
    X(truth_aoa_deg) X(truth_v_l_mps)

/* ---- options, shared by arrest-replay (publisher) and arrest-listen (subscriber) ---- */

typedef struct {
    int dds;                       /* --publish dds / arrest-listen --dds */
    int lcm;                       /* --publish lcm / arrest-listen --lcm */
    int sweeps;                    /* --publish-sweeps / arrest-listen --sweeps */
    long robot_id;                 /* --robot-id (publisher: default 0; listener: -1 = all) */
    long dds_domain;               /* --dds-domain */
    const char *dds_topic;         /* --dds-topic (Estimate) */
    const char *dds_sweep_topic;   /* --dds-sweep-topic */
    long dds_depth;                /* --dds-depth: keep-last depth, 0 = keep all */
    int dds_transient_local;       /* --dds-transient-local */
    long wait_readers;             /* --wait-readers (publisher, DDS) */
    double wait_timeout;           /* --wait-timeout: bound of the reader and ack waits, s */
    double linger;                 /* --linger: keep the writers alive this long at the end, s */
    const char *lcm_url;           /* --lcm-url (NULL: LCM's default) */
    const char *lcm_channel;       /* --lcm-channel (Estimate) */
    const char *lcm_sweep_channel; /* --lcm-sweep-channel */
    const char *lcm_log;           /* --lcm-log FILE (publisher: write an LCM event log) */
    int ros2;                      /* --ros2: ROS 2 topics and types (implies DDS) */
    const char *ros2_ns;           /* --ros2-namespace NS (NULL: none) */
    int qos_sensor;                /* --qos sensor: best effort, keep-last 5 unless --dds-depth */
    const char *dds_security;      /* --dds-security DIR (docs/security.md), NULL: none */
    unsigned given;                /* PUBLISH_GIVEN_* bits: options given explicitly */
    const char *mcap;              /* --mcap FILE: record estimates and sweeps (publish_mcap.c) */
} publish_opts_t;

#define PUBLISH_GIVEN_TOPIC 1u
#define PUBLISH_GIVEN_DEPTH 2u

/* getopt_long codes of the shared options (kept clear of the tools' own codes). */
enum {
    PUBLISH_OPT_FIRST = 1000,
    PUBLISH_OPT_PUBLISH = PUBLISH_OPT_FIRST,
    PUBLISH_OPT_SWEEPS,
    PUBLISH_OPT_ROBOT,
    PUBLISH_OPT_DDS_DOMAIN,
    PUBLISH_OPT_DDS_TOPIC,
    PUBLISH_OPT_DDS_SWEEP_TOPIC,
    PUBLISH_OPT_DDS_DEPTH,
    PUBLISH_OPT_DDS_TL,
    PUBLISH_OPT_WAIT_READERS,
    PUBLISH_OPT_WAIT_TIMEOUT,
    PUBLISH_OPT_LINGER,
    PUBLISH_OPT_LCM_URL,
    PUBLISH_OPT_LCM_CHANNEL,
    PUBLISH_OPT_LCM_SWEEP_CHANNEL,
    PUBLISH_OPT_LCM_LOG,
    PUBLISH_OPT_ROS2,
    PUBLISH_OPT_ROS2_NS,
    PUBLISH_OPT_QOS,
    PUBLISH_OPT_DDS_SECURITY,
    PUBLISH_OPT_MCAP,
    PUBLISH_OPT_LAST = PUBLISH_OPT_MCAP
};

/* struct option entries of the DDS options arrest-replay and arrest-listen share beyond the
 * topic options: ROS 2 mode, QoS profile, DDS Security. */
#define PUBLISH_DDS_MODE_LONG_OPTIONS \
    { "ros2", no_argument, NULL, PUBLISH_OPT_ROS2 }, \
    { "ros2-namespace", required_argument, NULL, PUBLISH_OPT_ROS2_NS }, \
    { "qos", required_argument, NULL, PUBLISH_OPT_QOS }, \
    { "dds-security", required_argument, NULL, PUBLISH_OPT_DDS_SECURITY }

/* struct option entries of arrest-replay's publishing options, for its getopt_long table. */
#define PUBLISH_REPLAY_LONG_OPTIONS \
    { "publish", required_argument, NULL, PUBLISH_OPT_PUBLISH }, \
    { "publish-sweeps", no_argument, NULL, PUBLISH_OPT_SWEEPS }, \
    { "robot-id", required_argument, NULL, PUBLISH_OPT_ROBOT }, \
    { "dds-domain", required_argument, NULL, PUBLISH_OPT_DDS_DOMAIN }, \
    { "dds-topic", required_argument, NULL, PUBLISH_OPT_DDS_TOPIC }, \
    { "dds-sweep-topic", required_argument, NULL, PUBLISH_OPT_DDS_SWEEP_TOPIC }, \
    { "dds-depth", required_argument, NULL, PUBLISH_OPT_DDS_DEPTH }, \
    { "dds-transient-local", no_argument, NULL, PUBLISH_OPT_DDS_TL }, \
    { "wait-readers", required_argument, NULL, PUBLISH_OPT_WAIT_READERS }, \
    { "wait-timeout", required_argument, NULL, PUBLISH_OPT_WAIT_TIMEOUT }, \
    { "linger", required_argument, NULL, PUBLISH_OPT_LINGER }, \
    { "lcm-url", required_argument, NULL, PUBLISH_OPT_LCM_URL }, \
    { "lcm-channel", required_argument, NULL, PUBLISH_OPT_LCM_CHANNEL }, \
    { "lcm-sweep-channel", required_argument, NULL, PUBLISH_OPT_LCM_SWEEP_CHANNEL }, \
    { "lcm-log", required_argument, NULL, PUBLISH_OPT_LCM_LOG }, \
    { "mcap", required_argument, NULL, PUBLISH_OPT_MCAP }, \
    PUBLISH_DDS_MODE_LONG_OPTIONS

/** Defaults; listener != 0 gives the subscriber's (robot id -1 = all, depth 0 = keep all). */
void publish_opts_init(publish_opts_t *o, int listener);

/**
 * Handle one shared option. Returns 1 if code is not a publishing option, 0 when handled, -1 on
 * a bad argument (why: one line, no program name).
 */
int publish_opt(publish_opts_t *o, int code, const char *arg, char *why, size_t n);

/**
 * After parsing: check that the middlewares asked for are compiled in. Returns 0, or -1 with
 * why naming the packages to install (the caller exits 2, a usage error).
 */
int publish_opts_check(const publish_opts_t *o, char *why, size_t n);

/**
 * The DDS topic name of the Estimate (sweep = 0) or Sweep (sweep = 1) topic: --dds-topic /
 * --dds-sweep-topic, or in ROS 2 mode rt/[NS/]arrest/estimate|sweep. buf has
 * PUBLISH_TOPIC_MAX bytes.
 */
const char *publish_dds_topic(const publish_opts_t *o, int sweep, char *buf);

/** Help lines of the ROS 2, QoS and DDS Security options (both tools). */
void publish_help_dds_mode(FILE *fp);

/** arrest-replay's help section for the publishing options. */
void publish_help(FILE *fp);

/** "dds lcm", "dds", "lcm" or "none": what this build can speak. */
const char *publish_compiled(void);

/* ---- conversions ---- */

/** Fill the Estimate of a row arrest-replay printed (after replay_out_row(), which fills the
 *  error fields). */
void publish_estimate_from_row(publish_estimate_t *m, const replay_row_t *row, int32_t robot_id,
                               int32_t method, int32_t strategy);

/**
 * The inverse, for arrest-listen: rebuild the result and the row so that replay_out_row() prints
 * the same text as arrest-replay did (same build type: the reals were widened from
 * arrest_real_t and narrow back exactly). row->res points at res.
 */
void publish_estimate_to_row(const publish_estimate_t *m, arrest_tracker_result_t *res,
                             replay_row_t *row);

/** Fill the Sweep of a closed sweep; v_f_mps, turn_deg NaN when the trace has none. */
void publish_sweep_from(publish_sweep_t *m, const replay_row_t *row, const arrest_sweep_t *sw,
                        int32_t robot_id, double t_first_s, double v_f_mps, double turn_deg,
                        int obstacle);

/* ---- the publisher (arrest-replay) ---- */

typedef struct {
    publish_opts_t opt;
    int32_t method, strategy;
    void *dds;            /* publish_dds.c state, NULL when not publishing over DDS */
    void *lcm;            /* publish_lcm.c state (network and/or log file) */
    void *mcap;           /* publish_mcap.c state (--mcap) */
    unsigned long sent;   /* rows published */
    int failed;           /* a write failed (reported once per middleware) */
    int open;
    const char *prog;
} publisher_t;

/**
 * Open every middleware the options ask for and, over DDS, wait (bounded) for --wait-readers
 * matched readers. Nothing asked for: p stays closed and every call below is a no-op.
 * Returns 0, or -1 after printing why on stderr (exit 1).
 */
int publish_open(publisher_t *p, const publish_opts_t *o, int32_t method, int32_t strategy,
                 const char *prog);

/** Publish one printed row: its Sweep (with --publish-sweeps) then its Estimate. */
void publish_row(publisher_t *p, const replay_row_t *row, const arrest_sweep_t *sw,
                 double t_first_s, double v_f_mps, double turn_deg, int obstacle);

/**
 * Wait (bounded by --wait-timeout) until DDS readers acknowledged everything, linger, close.
 * Idempotent. Returns 0, or -1 if a write failed or acknowledgements timed out (exit 1).
 */
int publish_close(publisher_t *p);

/* ---- subscribers (arrest-listen) ---- */

/** Called per received message; return nonzero to stop (the count was reached). */
typedef struct {
    int (*on_estimate)(const publish_estimate_t *m, void *user);
    int (*on_sweep)(const publish_sweep_t *m, void *user);
    void *user;
} publish_sink_t;

/* ---- the middleware back ends (publish_dds.c, publish_lcm.c) ----
 * Each *_open returns NULL with a message in err on failure. The stubs' open fails with
 * "not built with ...". */

int publish_dds_available(void);
void *publish_dds_open(const publish_opts_t *o, char *err, size_t n);
/** Wait until at least `readers` readers matched each writer or timeout_s passed; returns the
 *  smallest matched count. */
long publish_dds_wait_readers(void *h, long readers, double timeout_s);
int publish_dds_estimate(void *h, const publish_estimate_t *m, char *err, size_t n);
int publish_dds_sweep(void *h, const publish_sweep_t *m, char *err, size_t n);
/** Wait for acknowledgements (bounded), linger, delete; returns 0 or -1 (err: what timed out). */
int publish_dds_close(void *h, double timeout_s, double linger_s, char *err, size_t n);

void *publish_dds_sub_open(const publish_opts_t *o, char *err, size_t n);
/** Wait up to timeout_s for data and hand it to the sink; returns messages handed over (>= 0),
 *  or -1 on error. Sets *stop when the sink asked to stop. */
long publish_dds_sub_poll(void *s, double timeout_s, const publish_sink_t *sink, int *stop,
                          char *err, size_t n);
void publish_dds_sub_close(void *s);

int publish_lcm_available(void);
/** Network publisher when o->lcm (URL o->lcm_url), event-log writer when o->lcm_log; both may
 *  be set. */
void *publish_lcm_open(const publish_opts_t *o, char *err, size_t n);
int publish_lcm_estimate(void *h, const publish_estimate_t *m, char *err, size_t n);
int publish_lcm_sweep(void *h, const publish_sweep_t *m, char *err, size_t n);
int publish_lcm_close(void *h, char *err, size_t n);

void *publish_lcm_sub_open(const publish_opts_t *o, char *err, size_t n);
long publish_lcm_sub_poll(void *s, double timeout_s, const publish_sink_t *sink, int *stop,
                          char *err, size_t n);
void publish_lcm_sub_close(void *s);
/** What the LCM subscriber received besides the messages it handed over. */
typedef struct {
    unsigned long datagrams;     /* datagrams received */
    unsigned long refused;       /* refused by the wire format checks (lcm_wire.h) */
    unsigned long incomplete;    /* fragmented messages abandoned before completion */
    unsigned long truncated;     /* datagrams longer than 64 KiB */
    unsigned long other_channel; /* whole messages on other channels (ignored) */
    unsigned long undecodable;   /* on our channel but not an arrest message (bad fingerprint,
                                    wrong length) */
} publish_lcm_rx_stats_t;
/** The counters of an LCM subscription (all 0 in a build without LCM). */
void publish_lcm_sub_stats(const void *s, publish_lcm_rx_stats_t *st);
/** Hand one datagram from sender to an LCM subscription as if received: a whole message on the
 *  channel goes to sink (*stop set as by publish_lcm_sub_poll). The fuzz target's entry; a
 *  subscription opened with lcm_url "-" has no socket. */
void publish_lcm_feed(void *s, uint64_t sender, const uint8_t *d, size_t n,
                      const publish_sink_t *sink, int *stop);
/** Decode the events of an LCM log file (lcm-logger's or --lcm-log's) on the Estimate channel
 *  (or, o->sweeps, the Sweep channel). Returns messages handed over, or -1 (err). */
long publish_lcm_log_read(const char *path, const publish_opts_t *o, const publish_sink_t *sink,
                          char *err, size_t n);

/* ---- MCAP recordings (publish_mcap.c, docs/mcap.md) ----
 * Channels PUBLISH_MCAP_ESTIMATE_TOPIC and PUBLISH_MCAP_SWEEP_TOPIC, JSON messages with a JSON
 * Schema each; log and publish times are the messages' t_ns. The file appears at close. */

/** Start a recording at path (library: the writer's name in the MCAP header). */
void *publish_mcap_open(const char *path, const char *library, char *err, size_t n);
int publish_mcap_estimate(void *h, const publish_estimate_t *m, char *err, size_t n);
int publish_mcap_sweep(void *h, const publish_sweep_t *m, char *err, size_t n);
/** Finish the file and move it into place; frees h. Returns 0 or -1 (err). */
int publish_mcap_close(void *h, char *err, size_t n);
/** Drop an unfinished recording (nothing appears at path). */
void publish_mcap_abort(void *h);

#endif /* ARREST_CLI_PUBLISH_H */
