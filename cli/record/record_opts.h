/*
 * arrest-record's options (docs/record.md): the input and its line settings, the outputs, the
 * tracker's settings for --track, --scan and --config. rec_parse_opts() fills opts_t or ends the
 * tool with a usage error (2).
 */
#ifndef ARREST_CLI_RECORD_OPTS_H
#define ARREST_CLI_RECORD_OPTS_H

#include <termios.h>

#include "arrest/arrest.h"

/* The command line, in the groups of --help; have_X: --X was given. */
typedef struct {
    /* input */
    const char *input; /* DEVICE, FILE or - */
    long baud;
    int have_baud;
    int no_ack;
    double duration;
    int have_duration;
    unsigned long max_frames;
    /* output */
    const char *output;
    int lqi;
    double stats_interval;
    int quiet;
    /* reception-time binning */
    long scan_ms;          /* --scan: revolution duration (0: records place themselves) */
    const char *step_log;  /* --step-log */
    /* stored configuration */
    int config, have_config; /* --config get|set: its index */
    const char *config_op; /* --config get|set */
    const char *config_arg; /* its KEY or KEY=VALUE */
    /* live tracking */
    int track;
    double eta, pref, d0;
    int have_eta, have_pref, have_d0;
    const char *pattern;
    arrest_aoa_config_t aoa;
    arrest_strategy_t strategy;
    int have_est_opt; /* --pattern, --method or --strategy */
    int jsonl;
    int have_format;
    const char *save;
} opts_t;

typedef struct {
    long baud;
    speed_t code;
} baud_t;

/* The supported rate b, or NULL. */
const baud_t *rec_find_baud(long b);

/* Parse the command line into o (help and version exit 0, a usage error exits 2). */
void rec_parse_opts(int argc, char **argv, opts_t *o);

#endif /* ARREST_CLI_RECORD_OPTS_H */
