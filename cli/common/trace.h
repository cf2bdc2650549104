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
    unsigned bin1;          /* the bin of angle_deg plus 1 when known (trace.c); 0 not known */
    int has_sincos;         /* aoa_sin, aoa_cos hold sin and cos of true_aoa (trace.c) */
    double aoa_sin, aoa_cos;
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

/** A field's text seen on an earlier row and what it gave (trace.c): angle_deg and true_aoa_deg
 * take a few values again and again, though rarely the row before's. */
typedef struct {
    uint64_t w;       /* the text, zero-padded */
    uint32_t len;     /* 1..7; 0: nothing kept */
    uint32_t bin1;    /* angle_deg: the bin plus 1, 0 when the library refuses the angle */
    double v;
    double s, c;      /* true_aoa_deg: sin and cos of v degrees */
} trace_text_memo_t;

/** The fields from v_f_mps to true_d_m of the standard column order, as last parsed (trace.c). */
typedef struct {
    uint64_t w[4];    /* the bytes, commas included, zero-padded */
    uint64_t mask[4];
    size_t len;       /* 1..32; 0: nothing kept */
    double vf, turn, obstacle;
    int has_vf, has_turn, has_obstacle;
} trace_span_memo_t;

/** t_s as last parsed, for the next row's (trace.c): its text up to the fraction's digits. */
typedef struct {
    uint64_t w[2];    /* the sign, the integer digits and the point, zero-padded */
    uint64_t mask[2];
    uint64_t p;       /* the integer digits' value times 10^frac */
    uint32_t len;     /* of that text, 2..16; 0: nothing kept */
    uint32_t frac;    /* digits after the point, 1..7 */
    int neg;
} trace_ts_memo_t;

/** sin and cos of a true_aoa_deg value (trace.c). */
typedef struct {
    uint64_t key;     /* the bits of the value XOR TRACE_SINCOS_EMPTY: 0 (a NaN's bits) is empty */
    double s, c;
} trace_sincos_t;

/** A NaN's bits: never those of a value (true_aoa_deg is finite). */
#define TRACE_SINCOS_EMPTY 0x7FF8DEADBEEF0001ull
/** Slots of the sin/cos table: one per hundredth of a degree over [-180, 180). */
#define TRACE_SINCOS_SLOTS 36000

/** Entries of the angle_deg and true_aoa_deg memo tables: 2^bits each. */
#define TRACE_ANGLE_BITS 9
#define TRACE_AOA_BITS 11

typedef struct {
    trace_cols_t c;
    trace_field_memo_t memo[11];        /* by kind of field (trace.c) */
    unsigned char kind[CSV_MAX_FIELDS + 1]; /* what field i of a row is (trace.c), from the header */
    trace_span_memo_t span;
    trace_ts_memo_t ts;
    trace_text_memo_t angles[1u << TRACE_ANGLE_BITS]; /* direct-mapped by a hash of the text */
    trace_text_memo_t aoas[1u << TRACE_AOA_BITS];
    trace_sincos_t sincos[TRACE_SINCOS_SLOTS];
    double prev_t;
    long prev_sweep;
    int has_truth;          /* any of true_d_m, true_aoa_deg, true_v_l_mps */
    int std;                /* a column order with straight-line code (trace.c: TRACE_STD_...) */
    int general_only;       /* tests: 1 reads every line by the general path (set after open) */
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
