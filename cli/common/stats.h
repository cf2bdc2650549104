/*
 * Error statistics in constant memory: a fixed-resolution histogram per quantity gives the
 * percentiles (to the stated resolution), the exact maximum and the exact fractions within the
 * paper's yardsticks (1 m, 40 degrees, 1 m/s).
 */
#ifndef ARREST_CLI_STATS_H
#define ARREST_CLI_STATS_H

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

#endif /* ARREST_CLI_STATS_H */
