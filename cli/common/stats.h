/*
 * The tools' one statistics engine: one percentile definition (nearest rank, stats_rank) over
 * two stores. stats_t is constant memory for unbounded streams (arrest-replay, arrest-record): a
 * fixed-resolution histogram per quantity gives the percentiles (to the stated resolution), the
 * exact maximum and the exact fractions within the paper's yardsticks (1 m, 40 degrees, 1 m/s).
 * stats_vec_t keeps every value, for bounded studies whose figures must be exact
 * (arrest-emulate).
 */
#ifndef ARREST_CLI_STATS_H
#define ARREST_CLI_STATS_H

#include <stddef.h>
#include <stdio.h>

#define STATS_BINS 20000

typedef struct {
    const char *name;     /* "distance" */
    const char *unit;     /* "m" */
    double resolution;    /* bin width */
    double yardstick;     /* "within" threshold */
    unsigned long n;
    unsigned long within;
    double max;
    double sum;
    unsigned long bins[STATS_BINS + 1]; /* last bin: overflow */
} stats_t;

void stats_init(stats_t *s, const char *name, const char *unit, double resolution, double yardstick);
void stats_add(stats_t *s, double abs_err);
/* Percentile p in [0, 100]: upper edge of the bin holding it (exact max for p = 100). */
double stats_percentile(const stats_t *s, double p);
/* Print one summary line to fp. */
void stats_print(const stats_t *s, FILE *fp);

/* The nearest rank of percentile p in [0, 100] among n >= 1 ordered values: ceil(p/100 n),
 * at least 1 and at most n (p = 0: the smallest, p = 100: the largest). */
size_t stats_rank(size_t n, double p);

/* Every value kept (a growing array on the heap; zero-initialise before use). */
typedef struct {
    double *v;
    size_t n;
    size_t cap;
} stats_vec_t;

/* Append x (or all of b): 0, or -1 when out of memory (the vector is unchanged). */
int stats_vec_push(stats_vec_t *a, double x);
int stats_vec_append(stats_vec_t *a, const stats_vec_t *b);
/* Ascending order, as stats_vec_pct needs it. */
void stats_vec_sort(stats_vec_t *a);
/* On a sorted vector: the nearest-rank percentile p; NAN when empty. */
double stats_vec_pct(const stats_vec_t *a, double p);
/* The mean and the fraction of values <= th (in insertion order); NAN when empty. */
double stats_vec_mean(const stats_vec_t *a);
double stats_vec_frac_le(const stats_vec_t *a, double th);
/* Empty it, keeping its memory; or free that memory. */
void stats_vec_clear(stats_vec_t *a);
void stats_vec_free(stats_vec_t *a);

#endif /* ARREST_CLI_STATS_H */
