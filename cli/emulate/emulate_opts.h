/*
 * arrest-emulate's options: the settings grid, the channel, the Leader, the outputs
 * (docs/emulation.md). emu_parse_opts() fills opts_t or ends the tool with a usage error (2).
 */
#ifndef ARREST_CLI_EMULATE_OPTS_H
#define ARREST_CLI_EMULATE_OPTS_H

#include <stdint.h>

#include "emulate_sim.h"

#define MAX_VALUES 10000
#define N_STRAT 4

/* the --env presets (the names of arrest_strategy_t: cli_strategy_names of cliutil.h) */
extern const char *const emu_env_names[4];

/* A value or a range LO:HI:STEP, expanded. */
typedef struct {
    const char *text;
    double v[MAX_VALUES];
    int n;
} range_t;

typedef struct {
    int strategies[N_STRAT];
    int n_strategies;
    emu_leader_t leader;
    double standoff;
    int have_standoff;
    int paper;
    emu_source_t source;
    int ctrl;
    const char *env;
    const char *calib;
    const char *pattern;
    double extra_var;
    int sens_dbm;
    int sat_dbm;
    range_t vl;
    range_t ratio;
    range_t vf;
    int have_vf;
    int have_ratio;
    range_t cd;
    range_t ca;
    int have_cd, have_ca;
    double ctrl_sd;
    int have_ctrl_sd;
    double dt;
    double d_th;
    long periods;
    long runs;
    uint64_t seed;
    double init_dist;
    int leader_static;
    double l_min_frac;
    double l_turn_p;
    double l_max_turn;
    double l_rev_p;
    int csv;
    const char *steps;
    const char *cdf;
    int timing;
    int jobs;       /* -j: worker processes */
    int scan_mode; /* concurrent, snapshot */
    int scan_concurrent;
    int print_channel;
    int pool;
    emu_link_config_t link;
    int have_binby;
    int have_clock_err;
} opts_t;

/* Parse the command line into o (help and version exit 0, a usage error exits 2). */
void emu_parse_opts(int argc, char **argv, opts_t *o);

#endif /* ARREST_CLI_EMULATE_OPTS_H */
