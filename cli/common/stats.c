/*
 * Histogram percentiles for the --truth summaries.
 */
#include "stats.h"

#include <math.h>
#include <string.h>

void stats_init(stats_t *s, const char *name, const char *unit, double resolution, double yardstick)
{
    memset(s, 0, sizeof(*s));
    s->name = name;
    s->unit = unit;
    s->resolution = resolution;
    s->yardstick = yardstick;
}

void stats_add(stats_t *s, double e)
{
    double b;
    e = fabs(e);
    if (!isfinite(e)) {
        return;
    }
    b = floor(e / s->resolution);
    s->bins[b >= STATS_BINS ? STATS_BINS : (unsigned long)b]++;
    s->n++;
    s->sum += e;
    if (e <= s->yardstick) {
        s->within++;
    }
    if (e > s->max) {
        s->max = e;
    }
}

double stats_percentile(const stats_t *s, double p)
{
    unsigned long need;
    unsigned long acc = 0;
    unsigned long i;
    if (s->n == 0) {
        return 0.0;
    }
    if (p >= 100.0) {
        return s->max;
    }
    need = (unsigned long)ceil(p / 100.0 * (double)s->n);
    if (need < 1) {
        need = 1;
    }
    for (i = 0; i <= STATS_BINS; i++) {
        acc += s->bins[i];
        if (acc >= need) {
            double edge = (double)(i + 1) * s->resolution;
            return (i == STATS_BINS || edge > s->max) ? s->max : edge;
        }
    }
    return s->max;
}

void stats_print(const stats_t *s, FILE *fp)
{
    if (s->n == 0) {
        fprintf(fp, "  %-9s no ground truth\n", s->name);
        return;
    }
    fprintf(fp, "  %-9s n %lu  P50 %.3f  P90 %.3f  P99 %.3f  max %.3f %s  within %g %s: %.1f%%\n",
            s->name, s->n, stats_percentile(s, 50), stats_percentile(s, 90), stats_percentile(s, 99),
            s->max, s->unit, s->yardstick, s->unit, 100.0 * (double)s->within / (double)s->n);
}
