/*
 * arrest-emulate: the calibration pool of Section VII-A and the pairwise eta.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "csv.h"
#include "emulate_sim.h"

#define NB ARREST_SWEEP_BINS
#define CALIB_MAX_SWEEPS 4096
#define SWEEP_MAX_ROWS 100000

/* One sample read from the trace, filed once its sweep is complete. */
typedef struct {
    double d_m;
    int bin;      /* relative-angle bin */
    int16_t rssi;
} sample_t;

typedef struct {
    double d_m;
    unsigned char hit[NB]; /* relative-angle bins received in this sweep */
} sweep_rec_t;

/* Relative-angle bin of a Leader offset beta - phi from boresight: the nearest bin offset. */
static int rel_bin(double offset_deg)
{
    double w = synth_wrap_deg(offset_deg);
    long b = lround((w + 180.0) / (360.0 / (double)NB));
    return (int)(((b % NB) + NB) % NB);
}

static int grow(void **p, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap) {
        return 0;
    }
    {
        size_t n = *cap ? *cap : 1024;
        void *q;
        while (n < need) {
            n *= 2;
        }
        q = realloc(*p, n * elem);
        if (q == NULL) {
            return -1;
        }
        *p = q;
        *cap = n;
    }
    return 0;
}

void emu_calib_free(emu_calib_t *c)
{
    free(c->count);
    free(c->lost);
    free(c->first);
    free(c->val);
    memset(c, 0, sizeof(*c));
}

static int find_dist(const emu_calib_t *c, double d)
{
    int i;
    for (i = 0; i < c->n_dist; i++) {
        if (fabs(c->dist_m[i] - d) <= 1e-6 * (1.0 + d)) {
            return i;
        }
    }
    return -1;
}

/* The loader's state while it reads the calibration trace. */
typedef struct {
    csv_reader_t r;
    arrest_real_t dist[CALIB_MAX_SWEEPS];
    arrest_real_t pw[CALIB_MAX_SWEEPS];
    arrest_sweep_t sw;
    sample_t *smp;          /* every sample of the file */
    size_t n_smp, cap_smp;
    sweep_rec_t *rec;       /* one per sweep */
    size_t cap_rec;
    size_t first_of_sweep;  /* index in smp of the current sweep's first sample */
    double *cur_aoa;        /* the current sweep's rows: bearing (truth) and orientation */
    double *cur_phi;
    size_t cap_cur, cap_cur2, n_cur;
    int isw, ia, ir, id, it; /* columns */
    long cur;               /* the current sweep id, -1 before the first */
    double dsum;
    uint32_t n;             /* sweeps filed */
} loader_t;

static int read_header(loader_t *L, emu_calib_t *c)
{
    int rc = csv_next(&L->r);
    if (rc <= 0) {
        if (rc == 0) {
            csv_fail(&L->r, "empty calibration file (no header)");
        }
        return -1;
    }
    L->isw = csv_column(&L->r, "sweep");
    L->ia = csv_column(&L->r, "angle_deg");
    L->ir = csv_column(&L->r, "rssi_dbm");
    L->id = csv_column(&L->r, "true_d_m");
    L->it = csv_column(&L->r, "true_aoa_deg");
    if (L->isw < 0 || L->ia < 0 || L->ir < 0 || L->id < 0) {
        csv_fail(&L->r, "calibration header needs columns sweep, angle_deg, rssi_dbm and true_d_m");
        return -1;
    }
    c->aoa_from_truth = L->it >= 0;
    return 0;
}

/* Close the current sweep: its mean power and distance (eta), its samples (pool). */
static int close_sweep(loader_t *L, emu_calib_t *c, const arrest_pattern_t *pattern)
{
    arrest_real_t m;
    double beta_est = 0.0;
    size_t k;
    sweep_rec_t *sr;
    if (L->n == CALIB_MAX_SWEEPS) {
        csv_fail(&L->r, "more than %d calibration sweeps", CALIB_MAX_SWEEPS);
        return -1;
    }
    arrest_sweep_mean(&L->sw, &m);
    L->pw[L->n] = m;
    L->dist[L->n] = (arrest_real_t)(L->dsum / (double)L->n_cur);
    if (!c->aoa_from_truth) {
        /* no ground-truth bearing: the sweep's own basic-correlation estimate */
        arrest_aoa_config_t acfg = ARREST_AOA_CONFIG_INIT;
        arrest_aoa_result_t ar;
        acfg.method = ARREST_AOA_BASIC;
        if (arrest_aoa_estimate(&L->sw, pattern, &acfg, &ar) != ARREST_OK) {
            csv_fail(&L->r, "sweep %ld: cannot estimate the Leader's bearing (no "
                     "true_aoa_deg column, and the sweep has no angle information)", L->cur);
            return -1;
        }
        beta_est = (double)ar.aoa_deg;
    }
    if (grow((void **)&L->rec, &L->cap_rec, L->n + 1, sizeof(*L->rec)) != 0) {
        csv_fail(&L->r, "out of memory");
        return -1;
    }
    sr = &L->rec[L->n];
    memset(sr, 0, sizeof(*sr));
    sr->d_m = (double)L->dist[L->n];
    for (k = 0; k < L->n_cur; k++) {
        double beta = c->aoa_from_truth ? L->cur_aoa[k] : beta_est;
        sample_t *q = &L->smp[L->first_of_sweep + k];
        q->bin = rel_bin(beta - L->cur_phi[k]);
        q->d_m = sr->d_m;
        sr->hit[q->bin] = 1;
    }
    L->n++;
    return 0;
}

/* One data row of the current sweep. */
static int add_row(loader_t *L)
{
    csv_reader_t *r = &L->r;
    double a, d, t = 0.0;
    long rssi;
    if (csv_field_double(r, L->ia, "angle_deg", &a) != 0 ||
        csv_field_double(r, L->id, "true_d_m", &d) != 0) {
        return -1;
    }
    if (L->it >= 0 && csv_field_double(r, L->it, "true_aoa_deg", &t) != 0) {
        return -1;
    }
    if (csv_parse_long(r->field[L->ir], ARREST_RSSI_MIN_DBM, ARREST_RSSI_MAX_DBM, &rssi) != 0) {
        csv_fail(r, "column 'rssi_dbm': '%s' is not an integer in [%d, %d] dBm", r->field[L->ir],
                 ARREST_RSSI_MIN_DBM, ARREST_RSSI_MAX_DBM);
        return -1;
    }
    if (d <= 0.0) {
        csv_fail(r, "true_d_m %g must be > 0", d);
        return -1;
    }
    if (arrest_sweep_add(&L->sw, (arrest_real_t)a, (int16_t)rssi) != ARREST_OK) {
        csv_fail(r, "angle_deg %g outside [-180, 180)", a);
        return -1;
    }
    if (L->n_cur >= SWEEP_MAX_ROWS) {
        csv_fail(r, "more than %d rows in one sweep", SWEEP_MAX_ROWS);
        return -1;
    }
    if (grow((void **)&L->smp, &L->cap_smp, L->n_smp + 1, sizeof(*L->smp)) != 0 ||
        grow((void **)&L->cur_aoa, &L->cap_cur, L->n_cur + 1, sizeof(double)) != 0 ||
        grow((void **)&L->cur_phi, &L->cap_cur2, L->n_cur + 1, sizeof(double)) != 0) {
        csv_fail(r, "out of memory");
        return -1;
    }
    L->smp[L->n_smp].rssi = (int16_t)rssi;
    L->smp[L->n_smp].bin = 0;
    L->smp[L->n_smp].d_m = d;
    L->n_smp++;
    L->cur_aoa[L->n_cur] = t;
    L->cur_phi[L->n_cur] = a;
    L->n_cur++;
    L->dsum += d;
    return 0;
}

/* Every row of the trace, sweep by sweep. */
static int read_rows(loader_t *L, emu_calib_t *c, const arrest_pattern_t *pattern)
{
    csv_reader_t *r = &L->r;
    arrest_sweep_init(&L->sw);
    for (;;) {
        long s = -1;
        int rc = csv_next(r);
        if (rc < 0) {
            return -1;
        }
        if (rc == 1) {
            int need = L->isw;
            need = L->ia > need ? L->ia : need;
            need = L->ir > need ? L->ir : need;
            need = L->id > need ? L->id : need;
            need = L->it > need ? L->it : need;
            if (r->nfield <= need) {
                csv_fail(r, "expected at least %d fields, found %d", need + 1, r->nfield);
                return -1;
            }
            if (csv_parse_long(r->field[L->isw], 0, 2000000000L, &s) != 0) {
                csv_fail(r, "column 'sweep': '%s' is not a non-negative integer", r->field[L->isw]);
                return -1;
            }
        }
        if (rc == 0 || s != L->cur) {
            if (L->cur >= 0 && L->sw.n_valid > 0) {
                if (close_sweep(L, c, pattern) != 0) {
                    return -1;
                }
            } else if (L->cur >= 0) {
                L->n_smp = L->first_of_sweep; /* a sweep without samples: nothing to file */
            }
            if (rc == 0) {
                return 0;
            }
            if (s < L->cur) {
                csv_fail(r, "sweep id %ld goes backwards (previous %ld)", s, L->cur);
                return -1;
            }
            L->cur = s;
            arrest_sweep_init(&L->sw);
            L->dsum = 0.0;
            L->n_cur = 0;
            L->first_of_sweep = L->n_smp;
        }
        if (add_row(L) != 0) {
            return -1;
        }
    }
}

/* eta and P_ref by the pairwise method; the distinct distances, ascending. */
static int calibrate(loader_t *L, emu_calib_t *c, const char *path)
{
    arrest_real_t e_out;
    arrest_real_t p_out;
    arrest_err_t e = arrest_eta_pairwise(L->dist, L->pw, L->n, ARREST_R(ARREST_D_REF_M), &e_out,
                                         &p_out);
    int i;
    if (e < 0) {
        snprintf(L->r.err, sizeof(L->r.err),
                 "%s: cannot calibrate from %u sweeps: %s (need sweeps at two or more distinct "
                 "distances, with power falling with distance)",
                 path, L->n, arrest_strerror(e));
        return -1;
    }
    c->eta = (double)e_out;
    c->p_ref_dbm = (double)p_out;
    c->pairs = (int)e;
    c->n_sweeps = (int)L->n;
    for (i = 0; i < (int)L->n; i++) {
        if (find_dist(c, L->rec[i].d_m) < 0) {
            int j;
            if (c->n_dist == EMU_MAX_DIST) {
                snprintf(L->r.err, sizeof(L->r.err),
                         "%s: more than %d distinct calibration distances", path, EMU_MAX_DIST);
                return -1;
            }
            for (j = c->n_dist; j > 0 && c->dist_m[j - 1] > L->rec[i].d_m; j--) {
                c->dist_m[j] = c->dist_m[j - 1];
            }
            c->dist_m[j] = L->rec[i].d_m;
            c->n_dist++;
        }
    }
    return 0;
}

/* The sample pool: per (distance, relative bin) the samples received and how often none was. */
static int build_pool(loader_t *L, emu_calib_t *c, const char *path)
{
    size_t k;
    long acc = 0;
    long *fill;
    int i;
    c->count = calloc((size_t)c->n_dist * NB, sizeof(int));
    c->lost = calloc((size_t)c->n_dist * NB, sizeof(int));
    c->first = calloc((size_t)c->n_dist * NB, sizeof(long));
    c->val = malloc((L->n_smp > 0 ? L->n_smp : 1) * sizeof(int16_t));
    fill = calloc((size_t)c->n_dist * NB, sizeof(long));
    if (c->count == NULL || c->lost == NULL || c->first == NULL || c->val == NULL ||
        fill == NULL) {
        snprintf(L->r.err, sizeof(L->r.err), "%s: out of memory", path);
        free(fill);
        return -1;
    }
    for (i = 0; i < (int)L->n; i++) {
        int di = find_dist(c, L->rec[i].d_m);
        int b;
        c->sweeps_at[di]++;
        for (b = 0; b < NB; b++) {
            if (!L->rec[i].hit[b]) {
                c->lost[di * NB + b]++;
            }
        }
    }
    for (k = 0; k < L->n_smp; k++) {
        sample_t *q = &L->smp[k];
        int di = find_dist(c, q->d_m);
        if (di < 0) { /* a row whose distance is not its sweep's mean: use the nearest */
            di = 0;
            for (i = 1; i < c->n_dist; i++) {
                if (fabs(c->dist_m[i] - q->d_m) < fabs(c->dist_m[di] - q->d_m)) {
                    di = i;
                }
            }
            q->d_m = c->dist_m[di];
        }
        c->count[di * NB + q->bin]++;
    }
    for (i = 0; i < c->n_dist * NB; i++) {
        c->first[i] = acc;
        acc += c->count[i];
    }
    for (k = 0; k < L->n_smp; k++) {
        int cell = find_dist(c, L->smp[k].d_m) * NB + L->smp[k].bin;
        c->val[c->first[cell] + fill[cell]++] = L->smp[k].rssi;
    }
    free(fill);
    c->n_val = (long)L->n_smp;
    return 0;
}

int emu_calib_load(emu_calib_t *c, const char *path, const arrest_pattern_t *pattern, char *err,
                   size_t errlen)
{
    static loader_t L;
    int ok;
    memset(c, 0, sizeof(*c));
    memset(&L, 0, sizeof(L));
    L.cur = -1;
    ok = csv_open(&L.r, path) == 0 && read_header(&L, c) == 0 && read_rows(&L, c, pattern) == 0 &&
         calibrate(&L, c, path) == 0 && build_pool(&L, c, path) == 0;
    if (!ok) {
        snprintf(err, errlen, "%s", L.r.err);
    }
    csv_close(&L.r);
    free(L.smp);
    free(L.rec);
    free(L.cur_aoa);
    free(L.cur_phi);
    if (!ok) {
        emu_calib_free(c);
        return -1;
    }
    return 0;
}
