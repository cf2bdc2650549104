/*
 * The per-sweep output of arrest-replay (CSV or JSON Lines), shared with arrest-listen so that
 * both print the same columns, and the --plot-sweep picture.
 */
#ifndef ARREST_CLI_REPLAY_OUT_H
#define ARREST_CLI_REPLAY_OUT_H

#include <stdio.h>

#include "arrest/arrest.h"

typedef struct {
    long sweep;
    double t_s;
    const arrest_tracker_result_t *res;
    int has_truth;
    double truth_d, truth_aoa, truth_vl; /* NaN where the trace has none */
    double err_d, err_aoa, err_vl;       /* filled by replay_out_row() */
} replay_row_t;

typedef struct {
    FILE *fp;
    int jsonl;
    int truth;
    int flush_each;
    char buf[2048];
} replay_out_t;

const char *replay_columns(void);
const char *replay_truth_columns(void);
void replay_out_init(replay_out_t *o, FILE *fp, int jsonl, int truth, int flush_each);
/* Each returns 0, or -1 on a write error (errno set). */
int replay_out_header(replay_out_t *o);
int replay_out_row(replay_out_t *o, replay_row_t *row);
int replay_out_finish(replay_out_t *o);

/* Draw one sweep against the fitted, shifted pattern (polar) with gnuplot to OUT (.svg or .png;
 * NULL: sweep-N.svg). true_aoa_deg NaN when unknown. Returns the exit status (0 or 1). */
int replay_plot_sweep(const arrest_sweep_t *sw, const arrest_pattern_t *pat,
                      const arrest_tracker_result_t *res, double true_aoa_deg, const char *out,
                      long sweep, const char *prog);

#endif /* ARREST_CLI_REPLAY_OUT_H */
