/*
 * The statistics engine: nearest-rank percentiles of a histogram (the --truth summaries) or of
 * an exact sample (the emulator's figures).
 */
#include "stats.h"

#include <math.h>
#include <stdlib.h>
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
    need = (unsigned long)stats_rank((size_t)s->n, p);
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

size_t stats_rank(size_t n, double p)
{
    size_t k = (size_t)ceil(p / 100.0 * (double)n);
    return k < 1 ? 1 : (k > n ? n : k);
}

int stats_vec_push(stats_vec_t *a, double x)
{
    if (a->n == a->cap) {
        size_t nc = a->cap ? 2 * a->cap : 4096;
        double *q = realloc(a->v, nc * sizeof(double));
        if (q == NULL) {
            return -1;
        }
        a->v = q;
        a->cap = nc;
    }
    a->v[a->n++] = x;
    return 0;
}

int stats_vec_append(stats_vec_t *a, const stats_vec_t *b)
{
    size_t i;
    for (i = 0; i < b->n; i++) {
        if (stats_vec_push(a, b->v[i]) != 0) {
            return -1;
        }
    }
    return 0;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a;
    double y = *(const double *)b;
    return (x > y) - (x < y);
}

void stats_vec_sort(stats_vec_t *a)
{
    if (a->n > 0) {
        qsort(a->v, a->n, sizeof(double), cmp_double);
    }
}

double stats_vec_pct(const stats_vec_t *a, double p)
{
    return a->n == 0 ? NAN : a->v[stats_rank(a->n, p) - 1];
}

double stats_vec_mean(const stats_vec_t *a)
{
    double s = 0.0;
    size_t i;
    if (a->n == 0) {
        return NAN;
    }
    for (i = 0; i < a->n; i++) {
        s += a->v[i];
    }
    return s / (double)a->n;
}

double stats_vec_frac_le(const stats_vec_t *a, double th)
{
    size_t i;
    size_t k = 0;
    if (a->n == 0) {
        return NAN;
    }
    for (i = 0; i < a->n; i++) {
        k += a->v[i] <= th;
    }
    return (double)k / (double)a->n;
}

void stats_vec_clear(stats_vec_t *a)
{
    a->n = 0;
}

void stats_vec_free(stats_vec_t *a)
{
    free(a->v);
    a->v = NULL;
    a->n = a->cap = 0;
}
