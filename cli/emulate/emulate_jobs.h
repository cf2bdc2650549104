/*
 * arrest-emulate -j N: the settings of a grid shared out to N worker processes, their outputs put
 * back in the grid's order. Item i (a setting and strategy) goes to worker i mod N; each worker
 * writes every item's output streams (rows, --steps, --cdf, the pooled statistics) into its own
 * temporary files; the parent copies item after item from them, so the result is byte for byte
 * what one process writes (the items do not depend on each other: same seeds, same draws).
 */
#ifndef ARREST_CLI_EMULATE_JOBS_H
#define ARREST_CLI_EMULATE_JOBS_H

#include <stdio.h>

#define EMU_JOB_STREAMS 4

/**
 * Run item i of the grid into the streams (EMU_JOB_STREAMS files; write nothing to a stream the
 * caller gives no destination): 0, or nonzero to stop the worker (it has reported why on stderr).
 * *periods receives the periods the item emulated.
 */
typedef int (*emu_job_fn)(void *ctx, long item, FILE *const *streams, long *periods);

/**
 * @brief Run items 0 .. n_items - 1 on `jobs` worker processes (fork), then copy each item's
 *        output of stream k to dst[k] (NULL: not used) in item order.
 * @param[out] periods  the sum of the items' periods
 * @return 0; 1 if a worker failed or could not start (then the items before the first missing
 *         one are written, each whole); 2 if only interrupted (SIGINT/SIGTERM), likewise
 */
int emu_jobs_run(int jobs, long n_items, emu_job_fn fn, void *ctx, FILE *const *dst,
                 long *periods);

#endif /* ARREST_CLI_EMULATE_JOBS_H */
