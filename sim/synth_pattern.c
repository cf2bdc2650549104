/*
 * Antenna pattern tables for arrest-synth.
 */
#include "synth_pattern.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "arrest/pattern.h"
#include "arrest/sweep.h"

double synth_wrap_deg_fmod(double x)
{
    double w = fmod(x + 180.0, 360.0);
    if (w < 0.0) {
        w += 360.0;
    }
    if (w >= 360.0) {
        w -= 360.0;
    }
    return w - 180.0;
}

void synth_pattern_free(synth_pattern_t *p)
{
    free(p->angle_deg);
    free(p->gain_db);
    p->angle_deg = NULL;
    p->gain_db = NULL;
    p->n = 0;
    p->mean_db = 0.0;
}

/* Normalise to a 0 dB maximum and compute the mean over the sweep's bin offsets. */
static void finish(synth_pattern_t *p)
{
    size_t i;
    double mx = p->gain_db[0];
    double acc = 0.0;
    for (i = 1; i < p->n; i++) {
        if (p->gain_db[i] > mx) {
            mx = p->gain_db[i];
        }
    }
    for (i = 0; i < p->n; i++) {
        p->gain_db[i] -= mx;
    }
    for (i = 0; i < (size_t)ARREST_SWEEP_BINS; i++) {
        acc += synth_pattern_gain(p, -180.0 + (double)i * (360.0 / (double)ARREST_SWEEP_BINS));
    }
    p->mean_db = acc / (double)ARREST_SWEEP_BINS;
}

int synth_pattern_model(synth_pattern_t *p)
{
    size_t i;
    p->n = 361;
    p->angle_deg = malloc(p->n * sizeof(double));
    p->gain_db = malloc(p->n * sizeof(double));
    if (p->angle_deg == NULL || p->gain_db == NULL) {
        synth_pattern_free(p);
        return -1;
    }
    for (i = 0; i < p->n; i++) {
        double a = -180.0 + (double)i;
        double g = (double)arrest_pattern_model_gain((arrest_real_t)a);
        p->angle_deg[i] = a;
        p->gain_db[i] = (double)llround(g * 1000.0) / 1000.0;
    }
    finish(p);
    return 0;
}

static void set_err(char *err, size_t errlen, const char *path, unsigned long line, const char *msg)
{
    if (line > 0) {
        snprintf(err, errlen, "%s:%lu: %s", path, line, msg);
    } else {
        snprintf(err, errlen, "%s: %s", path, msg);
    }
}

/* Strip the line end and surrounding blanks in place; returns the trimmed start. */
static char *trim(char *s)
{
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == '\r' || s[n - 1] == ' ' || s[n - 1] == '\t')) {
        s[--n] = '\0';
    }
    while (*s == ' ' || *s == '\t') {
        s++;
    }
    return s;
}

/* A finite number filling the whole field (locale: the program never calls setlocale, so "C"). */
static int parse_field(const char *s, const char *end, double *v)
{
    char buf[64];
    char *stop;
    size_t n = (size_t)(end - s);
    while (n > 0 && (*s == ' ' || *s == '\t')) {
        s++;
        n--;
    }
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t')) {
        n--;
    }
    if (n == 0 || n >= sizeof(buf)) {
        return -1;
    }
    memcpy(buf, s, n);
    buf[n] = '\0';
    errno = 0;
    *v = strtod(buf, &stop);
    if (*stop != '\0' || errno == ERANGE || !isfinite(*v)) {
        return -1;
    }
    return 0;
}

int synth_pattern_load(synth_pattern_t *p, const char *path, char *err, size_t errlen)
{
    FILE *f = fopen(path, "r");
    char line[512];
    unsigned long lineno = 0;
    int have_header = 0;
    size_t cap = 0;
    p->angle_deg = NULL;
    p->gain_db = NULL;
    p->n = 0;
    if (f == NULL) {
        char msg[300];
        snprintf(msg, sizeof(msg), "cannot open pattern file: %s", strerror(errno));
        set_err(err, errlen, path, 0, msg);
        return -1;
    }
    while (fgets(line, sizeof(line), f) != NULL) {
        char *s;
        char *comma;
        double a;
        double g;
        lineno++;
        if (strchr(line, '\n') == NULL && !feof(f)) {
            set_err(err, errlen, path, lineno, "line too long");
            goto fail;
        }
        s = trim(line);
        if (*s == '#') {
            continue;
        }
        if (!have_header) {
            if (strcmp(s, "angle_deg,gain_db") != 0) {
                set_err(err, errlen, path, lineno, "expected the header 'angle_deg,gain_db'");
                goto fail;
            }
            have_header = 1;
            continue;
        }
        if (*s == '\0') {
            continue;
        }
        comma = strchr(s, ',');
        if (comma == NULL || strchr(comma + 1, ',') != NULL) {
            set_err(err, errlen, path, lineno, "expected two fields 'angle_deg,gain_db'");
            goto fail;
        }
        if (parse_field(s, comma, &a) != 0) {
            set_err(err, errlen, path, lineno, "angle_deg is not a finite number");
            goto fail;
        }
        if (parse_field(comma + 1, comma + 1 + strlen(comma + 1), &g) != 0) {
            set_err(err, errlen, path, lineno, "gain_db is not a finite number");
            goto fail;
        }
        if (a < -180.0 || a > 180.0) {
            set_err(err, errlen, path, lineno, "angle_deg outside [-180, 180]");
            goto fail;
        }
        if (p->n > 0 && !(a > p->angle_deg[p->n - 1])) {
            set_err(err, errlen, path, lineno, "angle_deg not strictly increasing");
            goto fail;
        }
        if (p->n == cap) {
            size_t ncap = cap == 0 ? 512 : 2 * cap;
            double *na = realloc(p->angle_deg, ncap * sizeof(double));
            double *ng;
            if (na == NULL) {
                set_err(err, errlen, path, lineno, "out of memory");
                goto fail;
            }
            p->angle_deg = na;
            ng = realloc(p->gain_db, ncap * sizeof(double));
            if (ng == NULL) {
                set_err(err, errlen, path, lineno, "out of memory");
                goto fail;
            }
            p->gain_db = ng;
            cap = ncap;
        }
        p->angle_deg[p->n] = a;
        p->gain_db[p->n] = g;
        p->n++;
    }
    if (ferror(f)) {
        set_err(err, errlen, path, lineno, strerror(errno)); /* e.g. "Is a directory" */
        goto fail;
    }
    if (!have_header) {
        set_err(err, errlen, path, lineno, "no header 'angle_deg,gain_db'");
        goto fail;
    }
    if (p->n < 2) {
        set_err(err, errlen, path, lineno, "fewer than two pattern points");
        goto fail;
    }
    fclose(f);
    finish(p);
    return 0;
fail:
    fclose(f);
    synth_pattern_free(p);
    return -1;
}

/* The largest k < n - 1 with a[k] <= x, for a[0] <= x < a[n - 1] (a strictly increasing): the
 * answer is unique, so it does not depend on how it is found. First the guess of an even grid
 * (the built-in model's 1 degree), checked and moved by at most two points; bisection on the
 * rest when the grid is uneven. */
static size_t pattern_segment(const double *a, size_t n, double x)
{
    double g = (x - a[0]) / (a[n - 1] - a[0]) * (double)(n - 1);
    size_t lo = 0;
    size_t hi = n - 1;
    if (g >= 0.0 && g < (double)(n - 1)) {
        size_t k = (size_t)g;
        int moves;
        for (moves = 0; moves < 2 && k + 1 < n - 1 && a[k + 1] <= x; moves++) {
            k++;
        }
        for (moves = 0; moves < 2 && k > 0 && a[k] > x; moves++) {
            k--;
        }
        if (a[k] <= x && (k + 1 == n - 1 || a[k + 1] > x)) {
            return k;
        }
    }
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (a[mid] <= x) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return lo;
}

double synth_pattern_gain(const synth_pattern_t *p, double offset_deg)
{
    double x = synth_wrap_deg(offset_deg);
    const double *a = p->angle_deg;
    size_t n = p->n;
    double x0;
    double x1;
    double y0;
    double y1;
    if (x < a[0] || x >= a[n - 1]) {
        /* across +-180: from the last point to the first one plus a turn */
        x0 = a[n - 1];
        y0 = p->gain_db[n - 1];
        x1 = a[0] + 360.0;
        y1 = p->gain_db[0];
        if (x < a[0]) {
            x += 360.0;
        }
    } else {
        size_t lo = pattern_segment(a, n, x);
        x0 = a[lo];
        y0 = p->gain_db[lo];
        x1 = a[lo + 1];
        y1 = p->gain_db[lo + 1];
    }
    if (x1 - x0 <= 0.0) {
        return y0; /* points at -180 and 180 coincide on the circle */
    }
    return y0 + (y1 - y0) * (x - x0) / (x1 - x0);
}

int synth_pattern_write(const synth_pattern_t *p, FILE *f)
{
    size_t i;
    if (fputs("angle_deg,gain_db\n", f) == EOF) {
        return -1;
    }
    for (i = 0; i < p->n; i++) {
        long long q = llround(p->gain_db[i] * 1000.0);
        long long aq = llround(p->angle_deg[i] * 1000.0);
        long long qa = q < 0 ? -q : q;
        long long aa = aq < 0 ? -aq : aq;
        int rc;
        if (aa % 1000 == 0) {
            rc = fprintf(f, "%s%lld,", aq < 0 ? "-" : "", aa / 1000);
        } else {
            rc = fprintf(f, "%s%lld.%03lld,", aq < 0 ? "-" : "", aa / 1000, aa % 1000);
        }
        if (rc < 0 || fprintf(f, "%s%lld.%03lld\n", q < 0 ? "-" : "", qa / 1000, qa % 1000) < 0) {
            return -1;
        }
    }
    return 0;
}
