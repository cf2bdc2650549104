/*
 * arrest-pattern's outputs: the pattern file, the validation summary (stderr), the --report JSON
 * and the --plot gnuplot script, every file written to a temporary name and renamed into place.
 */
#ifndef ARREST_CLI_PATTERN_OUT_H
#define ARREST_CLI_PATTERN_OUT_H

#include <stdio.h>

#include "pattern_learn.h"

/** What was learnt, for every output. */
typedef struct {
    const plearn_set_t *set;
    const double *g;              /**< PLEARN_N gains, dB */
    const unsigned char *covered; /**< PLEARN_N flags */
    const plearn_loo_t *loo;
    const char *const *files;     /**< the calibration files */
    int nfiles;
    int unknown_bearing;          /**< 1: --bearing unknown */
    double coverage_pct;          /**< offsets estimated, not interpolated, % */
    double resid_db;              /**< RMS residual over every sample */
} pout_t;

/** A writer of one output into an open stream: 0, or -1 on a write error. */
typedef int (*pout_writer_t)(FILE *f, const void *ctx);

/**
 * @brief Write PATH ("-": standard output) through `fn`: a regular file via a temporary file in
 *        the same directory and rename(), anything else (a device, a fifo) directly.
 * @return 0, or -1 with a message on stderr (no partial file left)
 */
int pout_atomic(const char *prog, const char *path, pout_writer_t fn, const void *ctx);

/** @brief The pattern file (traces/FORMAT.md) with its comment header; ctx is a pout_t. */
int pout_pattern(FILE *f, const void *ctx);

/** @brief The JSON report; ctx is a pout_t. */
int pout_report(FILE *f, const void *ctx);

/** @brief The validation summary, on f (stderr). */
void pout_summary(FILE *f, const char *prog, const pout_t *o);

/**
 * @brief Polar plot of the pattern over the sample cloud (y - c_r against the offset): a gnuplot
 *        script PATH.gp, then gnuplot draws PATH (.png: pngcairo, otherwise svg).
 * @return 0, or 1 with a message on stderr
 */
int pout_plot(const char *prog, const char *path, const pout_t *o);

#endif /* ARREST_CLI_PATTERN_OUT_H */
