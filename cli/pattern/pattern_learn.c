/*
 * arrest-pattern's numerics (pattern_learn.h, docs/pattern.md).
 */
#include "pattern_learn.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Offsets are binned at 1/PL_SUB degree before smoothing (at most 1/(2 PL_SUB) degree moved). */
#define PL_SUB 4
#define PL_NB (PLEARN_N * PL_SUB)
#define PL_MAX_ITER 40
#define PL_TOL_DB 1e-4
#define PL_ALIGN_ALL 10

double plearn_wrap(double x)
{
    double y;
    if (x >= -180.0 && x < 180.0) {
        return x;
    }
    y = fmod(x + 180.0, 360.0);
    if (y < 0) {
        y += 360.0;
    }
    y -= 180.0;
    return y >= 180.0 ? -180.0 : y;
}

double plearn_gain(const double *g, double off_deg)
{
    double x = plearn_wrap(off_deg) + 180.0;
    int k = (int)floor(x);
    double f = x - (double)k;
    k %= PLEARN_N;
    return g[k] * (1.0 - f) + g[(k + 1) % PLEARN_N] * f;
}

static int sub_bin(double off_deg)
{
    int b = (int)floor((plearn_wrap(off_deg) + 180.0) * PL_SUB + 0.5);
    return b % PL_NB;
}

/* Linear interpolation on the circle over the points not covered. -1 when none is covered. */
static int fill_gaps(double *g, const unsigned char *cov)
{
    int k;
    int first = -1;
    for (k = 0; k < PLEARN_N; k++) {
        if (cov[k]) {
            first = k;
            break;
        }
    }
    if (first < 0) {
        return -1;
    }
    for (k = 0; k < PLEARN_N; k++) {
        int a = (first + k) % PLEARN_N;
        int b;
        int len;
        int j;
        if (!cov[a] || cov[(a + 1) % PLEARN_N]) {
            continue;
        }
        for (len = 2; !cov[(a + len) % PLEARN_N]; len++) {
        }
        b = (a + len) % PLEARN_N;
        for (j = 1; j < len; j++) {
            double f = (double)j / (double)len;
            g[(a + j) % PLEARN_N] = g[a] * (1.0 - f) + g[b] * f;
        }
    }
    return 0;
}

/* One smoothing pass: g from y - level over the samples in use (use[rev] != 0). The binned sums
 * are laid out with `half` bins of the circle repeated on either side, so that the kernel runs
 * over a plain array. */
static int smooth_once(const plearn_set_t *set, const unsigned char *use, const double *level,
                       double *g, unsigned char *cov)
{
    static double sum[PL_NB + PL_NB];
    static double cnt[PL_NB + PL_NB];
    static double w[PL_NB];
    static double seen[PL_NB + PL_NB + 1];
    double sigma = set->smooth_deg / 2.354820045;
    int half = (int)ceil(1.5 * set->smooth_deg * PL_SUB);
    int near = (int)floor(0.5 * set->smooth_deg * PL_SUB);
    size_t i;
    int k;
    int d;
    if (half > PL_NB / 2) {
        half = PL_NB / 2;
    }
    near = near < 1 ? 1 : (near > half ? half : near);
    memset(sum, 0, sizeof(sum));
    memset(cnt, 0, sizeof(cnt));
    for (i = 0; i < set->ns; i++) {
        const plearn_sample_t *s = &set->s[i];
        if (use[s->rev]) {
            int b = sub_bin(s->off_deg) + half;
            sum[b] += s->rssi_dbm - level[s->rev];
            cnt[b] += 1.0;
        }
    }
    for (d = 0; d < half; d++) { /* the wrap-around copies */
        sum[d] = sum[PL_NB + d];
        cnt[d] = cnt[PL_NB + d];
        sum[PL_NB + half + d] = sum[half + d];
        cnt[PL_NB + half + d] = cnt[half + d];
    }
    seen[0] = 0;
    for (d = 0; d < PL_NB + 2 * half; d++) {
        seen[d + 1] = seen[d] + cnt[d];
    }
    for (d = 0; d <= half; d++) {
        double x = (double)d / PL_SUB / sigma;
        w[d] = exp(-0.5 * x * x);
    }
    for (k = 0; k < PLEARN_N; k++) {
        const double *sc = &sum[k * PL_SUB + half];
        const double *cc = &cnt[k * PL_SUB + half];
        int c = k * PL_SUB + half;
        double s0 = w[0] * cc[0], s1 = 0, s2 = 0, t0 = w[0] * sc[0], t1 = 0;
        double det;
        for (d = 1; d <= half; d++) {
            double x = (double)d / PL_SUB;
            s0 += w[d] * (cc[d] + cc[-d]);
            s1 += w[d] * x * (cc[d] - cc[-d]);
            s2 += w[d] * x * x * (cc[d] + cc[-d]);
            t0 += w[d] * (sc[d] + sc[-d]);
            t1 += w[d] * x * (sc[d] - sc[-d]);
        }
        cov[k] = (unsigned char)(seen[c + near + 1] - seen[c - near] > 0 && s0 > 0);
        /* local linear fit (unbiased where the sample density changes across the kernel: gap
         * edges, the turning points of alternating revolutions); local mean if degenerate */
        det = s0 * s2 - s1 * s1;
        if (!cov[k]) {
            g[k] = 0.0;
        } else if (det > 1e-6 * s0 * s2) {
            g[k] = (s2 * t0 - s1 * t1) / det;
        } else {
            g[k] = t0 / s0;
        }
    }
    return fill_gaps(g, cov);
}

static int fit_mask(const plearn_set_t *set, const unsigned char *use, double *g, double *level,
                    unsigned char *covered)
{
    unsigned char cov[PLEARN_N];
    size_t r;
    int it;
    double mx;
    int k;
    for (r = 0; r < set->nrev; r++) {
        if (use[r] && !isfinite(level[r])) {
            const plearn_rev_t *v = &set->rev[r];
            double s = 0;
            size_t i;
            for (i = v->first; i < v->first + v->n; i++) {
                s += set->s[i].rssi_dbm;
            }
            level[r] = v->n ? s / (double)v->n : 0.0;
        }
    }
    for (it = 0; it < PL_MAX_ITER; it++) {
        double lo = 1e300;
        double hi = -1e300;
        if (smooth_once(set, use, level, g, cov) != 0) {
            return -1;
        }
        for (r = 0; r < set->nrev; r++) {
            const plearn_rev_t *v = &set->rev[r];
            double s = 0;
            size_t i;
            if (!use[r] || v->n == 0) {
                continue;
            }
            for (i = v->first; i < v->first + v->n; i++) {
                s += set->s[i].rssi_dbm - plearn_gain(g, set->s[i].off_deg);
            }
            s /= (double)v->n;
            lo = s - level[r] < lo ? s - level[r] : lo;
            hi = s - level[r] > hi ? s - level[r] : hi;
            level[r] = s;
        }
        /* converged when the levels move together: a common shift is shared with g (the
         * normalisation below removes it) */
        if (hi - lo < PL_TOL_DB) {
            break;
        }
    }
    mx = g[0];
    for (k = 1; k < PLEARN_N; k++) {
        mx = g[k] > mx ? g[k] : mx;
    }
    for (k = 0; k < PLEARN_N; k++) {
        g[k] -= mx;
    }
    for (r = 0; r < set->nrev; r++) {
        if (use[r]) {
            level[r] += mx;
        }
    }
    if (covered != NULL) {
        memcpy(covered, cov, sizeof(cov));
    }
    return 0;
}

int plearn_fit(const plearn_set_t *set, long skip, double *g, double *level, unsigned char *covered)
{
    unsigned char *use = calloc(set->nrev + 1, 1);
    double *lv = level != NULL ? level : malloc((set->nrev + 1) * sizeof(double));
    size_t r;
    int rc = -1;
    if (use != NULL && lv != NULL) {
        for (r = 0; r < set->nrev; r++) {
            use[r] = (unsigned char)((long)r != skip && set->rev[r].n > 0);
            if (level == NULL) {
                lv[r] = NAN;
            }
        }
        rc = fit_mask(set, use, g, lv, covered);
    }
    free(use);
    if (level == NULL) {
        free(lv);
    }
    return rc;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a;
    double y = *(const double *)b;
    return (x > y) - (x < y);
}

void plearn_spans(plearn_set_t *set)
{
    size_t r;
    size_t mx = 0;
    double *tmp;
    for (r = 0; r < set->nrev; r++) {
        mx = set->rev[r].n > mx ? set->rev[r].n : mx;
    }
    tmp = malloc((mx + 1) * sizeof(double));
    if (tmp == NULL) {
        return;
    }
    for (r = 0; r < set->nrev; r++) {
        plearn_rev_t *v = &set->rev[r];
        double gap;
        size_t i;
        for (i = 0; i < v->n; i++) {
            tmp[i] = plearn_wrap(set->s[v->first + i].off_deg);
        }
        qsort(tmp, v->n, sizeof(double), cmp_double);
        gap = v->n ? tmp[0] + 360.0 - tmp[v->n - 1] : 360.0;
        for (i = 1; i < v->n; i++) {
            gap = tmp[i] - tmp[i - 1] > gap ? tmp[i] - tmp[i - 1] : gap;
        }
        v->span_deg = 360.0 - gap;
    }
    free(tmp);
}

void plearn_residuals(plearn_set_t *set, const double *g)
{
    size_t r;
    for (r = 0; r < set->nrev; r++) {
        plearn_rev_t *v = &set->rev[r];
        double s = 0;
        double s2 = 0;
        size_t i;
        for (i = v->first; i < v->first + v->n; i++) {
            double d = set->s[i].rssi_dbm - plearn_gain(g, set->s[i].off_deg);
            s += d;
            s2 += d * d;
        }
        if (v->n > 0) {
            double m = s / (double)v->n;
            double var = s2 / (double)v->n - m * m;
            v->level_db = m;
            v->resid_db = sqrt(var > 0 ? var : 0);
        }
    }
}

arrest_err_t plearn_to_pattern(const double *g, arrest_pattern_t *p)
{
    arrest_real_t ang[PLEARN_N];
    arrest_real_t gain[PLEARN_N];
    int k;
    for (k = 0; k < PLEARN_N; k++) {
        ang[k] = (arrest_real_t)(-180 + k);
        gain[k] = (arrest_real_t)g[k];
    }
    return arrest_pattern_resample(p, ang, gain, PLEARN_N);
}

int plearn_rev_error(const plearn_set_t *set, size_t r, const arrest_pattern_t *p, double *err)
{
    const plearn_rev_t *v = &set->rev[r];
    arrest_sweep_t sw;
    arrest_aoa_result_t res;
    size_t i;
    arrest_sweep_init(&sw);
    for (i = v->first; i < v->first + v->n; i++) {
        arrest_real_t phi = (arrest_real_t)plearn_wrap(v->bearing_deg - set->s[i].off_deg);
        if (phi >= ARREST_R(180.0)) {
            phi = ARREST_R(-180.0);
        }
        (void)arrest_sweep_add(&sw, phi, (int16_t)lround(set->s[i].rssi_dbm));
    }
    if (arrest_aoa_estimate(&sw, p, NULL, &res) != ARREST_OK) {
        return -1;
    }
    *err = plearn_wrap((double)res.aoa_deg - v->bearing_deg);
    return 0;
}

static void loo_summary(const plearn_set_t *set, plearn_loo_t *sum)
{
    double *a = malloc((set->nrev + 1) * sizeof(double));
    size_t r;
    memset(sum, 0, sizeof(*sum));
    if (a == NULL) {
        return;
    }
    for (r = 0; r < set->nrev; r++) {
        if (set->rev[r].loo_ok) {
            a[sum->n++] = fabs(set->rev[r].loo_err_deg);
            sum->mean_signed += set->rev[r].loo_err_deg;
        } else {
            sum->failed++;
        }
    }
    if (sum->n > 0) {
        size_t i;
        size_t k;
        qsort(a, sum->n, sizeof(double), cmp_double);
        for (i = 0; i < sum->n; i++) {
            sum->mean_abs += a[i];
        }
        sum->mean_abs /= (double)sum->n;
        sum->mean_signed /= (double)sum->n;
        k = (size_t)ceil(0.9 * (double)sum->n); /* nearest rank */
        sum->p90_abs = a[k > 0 ? k - 1 : 0];
        sum->max_abs = a[sum->n - 1];
    }
    free(a);
}

void plearn_loo(plearn_set_t *set, plearn_loo_t *sum)
{
    double g[PLEARN_N];
    double *lv = malloc((set->nrev + 1) * sizeof(double));
    size_t r;
    static arrest_pattern_t p;
    for (r = 0; r < set->nrev; r++) {
        plearn_rev_t *v = &set->rev[r];
        size_t q;
        v->loo_ok = 0;
        if (lv == NULL || set->nrev < 2) {
            continue;
        }
        for (q = 0; q < set->nrev; q++) {
            lv[q] = set->rev[q].level_db; /* warm start from the fit of all */
        }
        if (plearn_fit(set, (long)r, g, lv, NULL) != 0 || plearn_to_pattern(g, &p) != ARREST_OK) {
            continue;
        }
        v->loo_ok = plearn_rev_error(set, r, &p, &v->loo_err_deg) == 0;
    }
    free(lv);
    loo_summary(set, sum);
}

/* Sum of squares of y - c - g(o + rot) over revolution r, c fitted. */
static double rev_sse(const plearn_set_t *set, size_t r, const double *g, double rot)
{
    const plearn_rev_t *v = &set->rev[r];
    double s = 0;
    double s2 = 0;
    size_t i;
    for (i = v->first; i < v->first + v->n; i++) {
        double d = set->s[i].rssi_dbm - plearn_gain(g, set->s[i].off_deg + rot);
        s += d;
        s2 += d * d;
    }
    return v->n ? s2 - s * s / (double)v->n : 0.0;
}

/* Minimum of a periodic curve c[0..359] (index = rotation + 180), refined by a parabola. */
static double curve_min(const double *c, double *best)
{
    int k;
    int m = 0;
    double a;
    double b;
    double d;
    double den;
    for (k = 1; k < PLEARN_N; k++) {
        m = c[k] < c[m] ? k : m;
    }
    a = c[(m + PLEARN_N - 1) % PLEARN_N];
    b = c[m];
    d = c[(m + 1) % PLEARN_N];
    den = a - 2.0 * b + d;
    *best = b;
    if (den > 0) {
        double x = 0.5 * (a - d) / den;
        *best = b - 0.25 * (a - d) * x;
        return plearn_wrap((double)m - 180.0 + x);
    }
    return (double)m - 180.0;
}

static void set_offsets(plearn_set_t *set)
{
    size_t i;
    for (i = 0; i < set->ns; i++) {
        plearn_sample_t *s = &set->s[i];
        s->beta_deg = set->rev[s->rev].bearing_deg;
        s->off_deg = plearn_wrap(s->beta_deg - s->phi_deg);
    }
}

/* Each revolution's rotation against the pattern of the others while they are few (a revolution
 * weighs 1/nrev in the pattern of all: against it, a small set would stay where it started), of
 * all (g) from PL_ALIGN_ALL revolutions on; then every rotation relative to revolution r0's. */
static void align_to(plearn_set_t *set, const double *g, size_t r0)
{
    double c[PLEARN_N];
    double go[PLEARN_N];
    double *rot = malloc((set->nrev + 1) * sizeof(double));
    double base;
    double best;
    size_t r;
    int k;
    if (rot == NULL) {
        return;
    }
    for (r = 0; r < set->nrev; r++) {
        const double *gr = g;
        if (set->nrev > 1 && set->nrev < PL_ALIGN_ALL &&
            plearn_fit(set, (long)r, go, NULL, NULL) == 0) {
            gr = go;
        }
        for (k = 0; k < PLEARN_N; k++) {
            c[k] = rev_sse(set, r, gr, (double)(k - 180));
        }
        rot[r] = curve_min(c, &best);
    }
    for (r = 0; r < set->nrev; r++) { /* all at once: each was fitted against the same offsets */
        set->rev[r].bearing_deg = plearn_wrap(set->rev[r].bearing_deg + rot[r]);
    }
    base = set->rev[r0].bearing_deg;
    for (r = 0; r < set->nrev; r++) {
        set->rev[r].bearing_deg = plearn_wrap(set->rev[r].bearing_deg - base);
    }
    set_offsets(set);
    free(rot);
}

void plearn_align(plearn_set_t *set)
{
    double g[PLEARN_N];
    double c[PLEARN_N];
    double best;
    unsigned char *use = calloc(set->nrev + 1, 1);
    double *lv = malloc((set->nrev + 1) * sizeof(double));
    size_t r;
    size_t r0 = 0;
    int it;
    int k;
    if (use == NULL || lv == NULL) {
        free(use);
        free(lv);
        return;
    }
    for (r = 0; r < set->nrev; r++) {
        set->rev[r].bearing_deg = 0;
        r0 = set->rev[r].n > set->rev[r0].n ? r : r0;
    }
    set_offsets(set);
    for (it = 0; it < 4; it++) {
        for (r = 0; r < set->nrev; r++) {
            use[r] = (unsigned char)(it > 0 ? set->rev[r].n > 0 : r == r0);
            lv[r] = NAN;
        }
        if (fit_mask(set, use, g, lv, NULL) != 0) {
            break;
        }
        align_to(set, g, r0);
    }
    if (plearn_fit(set, -1, g, NULL, NULL) == 0) {
        /* the maximum of the learnt pattern, refined, becomes offset 0: -g's minimum */
        for (k = 0; k < PLEARN_N; k++) {
            c[k] = -g[k];
        }
        best = curve_min(c, &c[0]);
        for (r = 0; r < set->nrev; r++) {
            set->rev[r].bearing_deg = plearn_wrap(set->rev[r].bearing_deg - best);
        }
        set_offsets(set);
    }
    free(use);
    free(lv);
}

double plearn_choose_smooth(plearn_set_t *set, const double *cand, int nc)
{
    double g[PLEARN_N];
    unsigned char *use = calloc(set->nrev + 1, 1);
    double *lv = malloc((set->nrev + 1) * sizeof(double));
    size_t folds = set->nrev < PLEARN_CV_FOLDS ? set->nrev : PLEARN_CV_FOLDS;
    double best = cand[0];
    double best_sse = INFINITY;
    int c;
    for (c = 0; c < nc && use != NULL && lv != NULL && folds >= 2; c++) {
        double sse = 0;
        size_t f;
        size_t r;
        set->smooth_deg = cand[c];
        for (f = 0; f < folds; f++) {
            for (r = 0; r < set->nrev; r++) {
                use[r] = (unsigned char)(r % folds != f && set->rev[r].n > 0);
                lv[r] = NAN;
            }
            if (fit_mask(set, use, g, lv, NULL) != 0) {
                sse = INFINITY;
                break;
            }
            for (r = f; r < set->nrev; r += folds) {
                sse += rev_sse(set, r, g, 0.0);
            }
        }
        if (sse < best_sse) {
            best_sse = sse;
            best = cand[c];
        }
    }
    set->smooth_deg = best;
    free(use);
    free(lv);
    return best;
}

void plearn_fit_quality(const plearn_set_t *set, const double *g, plearn_fitq_t *q)
{
    double c[PLEARN_N];
    size_t r;
    int k;
    double best;
    for (k = 0; k < PLEARN_N; k++) {
        c[k] = 0;
        for (r = 0; r < set->nrev; r++) {
            c[k] += rev_sse(set, r, g, (double)(k - 180));
        }
        c[k] = set->ns ? c[k] / (double)set->ns : 0.0;
    }
    q->rms0 = sqrt(c[180] > 0 ? c[180] : 0);
    q->best_rot = curve_min(c, &best);
    q->rms_best = sqrt(best > 0 ? best : 0);
}
