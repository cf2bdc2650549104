/*
 * Reader of the trace format (traces/FORMAT.md, "arrest-trace 1"): the header mapped to the known
 * columns, every row validated (each failure a "FILE:LINE: what is wrong" message), and rows
 * grouped into sweeps. Streaming, constant memory. Shared by arrest-replay, the calibration loader
 * and the fuzz targets.
 */
#ifndef ARREST_CLI_TRACE_H
#define ARREST_CLI_TRACE_H

#include <stdint.h>
#include <stdio.h>

#include "arrest/arrest.h"
#include "csv.h"

/** Column indices of the known columns, -1 when absent. */
typedef struct {
    int t, sweep, angle, rssi, vf, turn, obstacle, td, ta, tv;
    int max_index;
} trace_cols_t;

/** One validated row. Optional fields are absent when their column is missing or empty. */
typedef struct {
    double t_s;
    long sweep;
    double angle_deg;
    long rssi_dbm;
    int has_vf, has_turn, has_obstacle, has_d, has_aoa, has_vl;
    double vf, turn, true_d, true_aoa, true_vl;
    int obstacle;
} trace_row_t;

/** One sweep: the binned samples, the per-sweep columns of its first row, the mean truth. */
typedef struct {
    long id;
    arrest_sweep_t sw;
    double t_first, t_last;
    int has_vf, has_turn;
    double vf, turn;
    int obstacle;
    unsigned long rows;
    double sum_d, sum_s, sum_c, sum_v;
    unsigned long n_d, n_a, n_v;
} trace_sweep_t;

/** A field's text and value as last parsed (trace.c: a row repeats most of its sweep's fields). */
typedef struct {
    uint64_t w[2];    /* the bytes, zero-padded */
    uint64_t mask[2]; /* 0xFF over the first len bytes */
    size_t len;       /* 1..15; 0: nothing kept */
    double v;
    long l;
} trace_field_memo_t;

typedef struct {
    trace_cols_t c;
    trace_field_memo_t memo[11];        /* by kind of field (trace.c) */
    unsigned char kind[CSV_MAX_FIELDS + 1]; /* what field i of a row is (trace.c), from the header */
    double prev_t;
    long prev_sweep;
    int has_truth;          /* any of true_d_m, true_aoa_deg, true_v_l_mps */
    unsigned long rows;     /* data rows read */
    trace_row_t pending;    /* first row of the next sweep, read ahead */
    int have_pending;
    int eof;
    csv_reader_t r;         /* last: it ends with the read block */
} trace_reader_t;

/* Open PATH ("-" = stdin) and read its header. Unknown columns are reported once on `warn` (NULL:
 * silently ignored) as "PROG: FILE:LINE: warning: ...". Returns 0 or -1 with t->r.err set. */
int trace_open(trace_reader_t *t, const char *path, FILE *warn, const char *prog);
void trace_close(trace_reader_t *t);

/* Next validated row: 1 row, 0 end of file, -1 error (t->r.err). */
int trace_next_row(trace_reader_t *t, trace_row_t *row);

/* Next complete sweep: 1 sweep, 0 end of file, -1 error (t->r.err; the sweep being read is lost,
 * every sweep returned before it was complete). */
int trace_next_sweep(trace_reader_t *t, trace_sweep_t *s);

/* Mean true values of a sweep; NaN where the trace has none. */
double trace_sweep_true_d(const trace_sweep_t *s);
double trace_sweep_true_aoa(const trace_sweep_t *s);
double trace_sweep_true_vl(const trace_sweep_t *s);

#endif /* ARREST_CLI_TRACE_H */
