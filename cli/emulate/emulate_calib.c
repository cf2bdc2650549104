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

int emu_calib_load(emu_calib_t *c, const char *path, const arrest_pattern_t *pattern, char *err,
                   size_t errlen)
{
    static csv_reader_t r;
    static arrest_real_t dist[CALIB_MAX_SWEEPS];
    static arrest_real_t pw[CALIB_MAX_SWEEPS];
    static arrest_sweep_t sw;
    sample_t *smp = NULL;      /* every sample of the file */
    size_t n_smp = 0;
    size_t cap_smp = 0;
    sweep_rec_t *rec = NULL;   /* one per sweep */
    size_t cap_rec = 0;
    size_t first_of_sweep = 0; /* index in smp of the current sweep's first sample */
    double *cur_aoa = NULL;    /* the current sweep's rows: bearing (truth) and orientation */
    double *cur_phi = NULL;
    size_t cap_cur = 0;
    size_t cap_cur2 = 0;
    size_t n_cur = 0;
    int isw;
    int ia;
    int ir;
    int id;
    int it;
    long cur = -1;
    double dsum = 0.0;
    uint32_t n = 0;
    int rc;
    int i;
    arrest_real_t e_out;
    arrest_real_t p_out;
    arrest_err_t e;

    memset(c, 0, sizeof(*c));
    if (csv_open(&r, path) != 0) {
        goto fail;
    }
    rc = csv_next(&r);
    if (rc <= 0) {
        if (rc == 0) {
            csv_fail(&r, "empty calibration file (no header)");
        }
        goto fail;
    }
    isw = csv_column(&r, "sweep");
    ia = csv_column(&r, "angle_deg");
    ir = csv_column(&r, "rssi_dbm");
    id = csv_column(&r, "true_d_m");
    it = csv_column(&r, "true_aoa_deg");
    if (isw < 0 || ia < 0 || ir < 0 || id < 0) {
        csv_fail(&r, "calibration header needs columns sweep, angle_deg, rssi_dbm and true_d_m");
        goto fail;
    }
    c->aoa_from_truth = it >= 0;
    arrest_sweep_init(&sw);
    for (;;) {
        long s = -1;
        double a;
        double d;
        double t = 0.0;
        long rssi;
        rc = csv_next(&r);
        if (rc < 0) {
            goto fail;
        }
        if (rc == 1) {
            int need = isw;
            need = ia > need ? ia : need;
            need = ir > need ? ir : need;
            need = id > need ? id : need;
            need = it > need ? it : need;
            if (r.nfield <= need) {
                csv_fail(&r, "expected at least %d fields, found %d", need + 1, r.nfield);
                goto fail;
            }
            if (csv_parse_long(r.field[isw], 0, 2000000000L, &s) != 0) {
                csv_fail(&r, "column 'sweep': '%s' is not a non-negative integer", r.field[isw]);
                goto fail;
            }
        }
        if (rc == 0 || s != cur) {
            if (cur >= 0 && sw.n_valid > 0) {
                /* close the sweep: its mean power and distance (eta), its samples (pool) */
                arrest_real_t m;
                double beta_est = 0.0;
                size_t k;
                sweep_rec_t *sr;
                if (n == CALIB_MAX_SWEEPS) {
                    csv_fail(&r, "more than %d calibration sweeps", CALIB_MAX_SWEEPS);
                    goto fail;
                }
                arrest_sweep_mean(&sw, &m);
                pw[n] = m;
                dist[n] = (arrest_real_t)(dsum / (double)n_cur);
                if (!c->aoa_from_truth) {
                    /* no ground-truth bearing: the sweep's own basic-correlation estimate */
                    arrest_aoa_config_t acfg = ARREST_AOA_CONFIG_INIT;
                    arrest_aoa_result_t ar;
                    acfg.method = ARREST_AOA_BASIC;
                    if (arrest_aoa_estimate(&sw, pattern, &acfg, &ar) != ARREST_OK) {
                        csv_fail(&r, "sweep %ld: cannot estimate the Leader's bearing (no "
                                 "true_aoa_deg column, and the sweep has no angle information)",
                                 cur);
                        goto fail;
                    }
                    beta_est = (double)ar.aoa_deg;
                }
                if (grow((void **)&rec, &cap_rec, n + 1, sizeof(*rec)) != 0) {
                    csv_fail(&r, "out of memory");
                    goto fail;
                }
                sr = &rec[n];
                memset(sr, 0, sizeof(*sr));
                sr->d_m = (double)dist[n];
                for (k = 0; k < n_cur; k++) {
                    double beta = c->aoa_from_truth ? cur_aoa[k] : beta_est;
                    sample_t *q = &smp[first_of_sweep + k];
                    q->bin = rel_bin(beta - cur_phi[k]);
                    q->d_m = sr->d_m;
                    sr->hit[q->bin] = 1;
                }
                n++;
            } else if (cur >= 0) {
                n_smp = first_of_sweep; /* a sweep without samples: nothing to file */
            }
            if (rc == 0) {
                break;
            }
            if (s < cur) {
                csv_fail(&r, "sweep id %ld goes backwards (previous %ld)", s, cur);
                goto fail;
            }
            cur = s;
            arrest_sweep_init(&sw);
            dsum = 0.0;
            n_cur = 0;
            first_of_sweep = n_smp;
        }
        if (csv_field_double(&r, ia, "angle_deg", &a) != 0 ||
            csv_field_double(&r, id, "true_d_m", &d) != 0) {
            goto fail;
        }
        if (it >= 0 && csv_field_double(&r, it, "true_aoa_deg", &t) != 0) {
            goto fail;
        }
        if (csv_parse_long(r.field[ir], ARREST_RSSI_MIN_DBM, ARREST_RSSI_MAX_DBM, &rssi) != 0) {
            csv_fail(&r, "column 'rssi_dbm': '%s' is not an integer in [%d, %d] dBm", r.field[ir],
                     ARREST_RSSI_MIN_DBM, ARREST_RSSI_MAX_DBM);
            goto fail;
        }
        if (d <= 0.0) {
            csv_fail(&r, "true_d_m %g must be > 0", d);
            goto fail;
        }
        if (arrest_sweep_add(&sw, (arrest_real_t)a, (int16_t)rssi) != ARREST_OK) {
            csv_fail(&r, "angle_deg %g outside [-180, 180)", a);
            goto fail;
        }
        if (n_cur >= SWEEP_MAX_ROWS) {
            csv_fail(&r, "more than %d rows in one sweep", SWEEP_MAX_ROWS);
            goto fail;
        }
        if (grow((void **)&smp, &cap_smp, n_smp + 1, sizeof(*smp)) != 0 ||
            grow((void **)&cur_aoa, &cap_cur, n_cur + 1, sizeof(double)) != 0 ||
            grow((void **)&cur_phi, &cap_cur2, n_cur + 1, sizeof(double)) != 0) {
            csv_fail(&r, "out of memory");
            goto fail;
        }
        smp[n_smp].rssi = (int16_t)rssi;
        smp[n_smp].bin = 0;
        smp[n_smp].d_m = d;
        n_smp++;
        cur_aoa[n_cur] = t;
        cur_phi[n_cur] = a;
        n_cur++;
        dsum += d;
    }

    e = arrest_eta_pairwise(dist, pw, n, ARREST_R(ARREST_D_REF_M), &e_out, &p_out);
    if (e < 0) {
        snprintf(r.err, sizeof(r.err),
                 "%s: cannot calibrate from %u sweeps: %s (need sweeps at two or more distinct "
                 "distances, with power falling with distance)",
                 path, n, arrest_strerror(e));
        goto fail;
    }
    c->eta = (double)e_out;
    c->p_ref_dbm = (double)p_out;
    c->pairs = (int)e;
    c->n_sweeps = (int)n;

    /* the distinct distances, ascending */
    for (i = 0; i < (int)n; i++) {
        if (find_dist(c, rec[i].d_m) < 0) {
            int j;
            if (c->n_dist == EMU_MAX_DIST) {
                snprintf(r.err, sizeof(r.err), "%s: more than %d distinct calibration distances",
                         path, EMU_MAX_DIST);
                goto fail;
            }
            for (j = c->n_dist; j > 0 && c->dist_m[j - 1] > rec[i].d_m; j--) {
                c->dist_m[j] = c->dist_m[j - 1];
            }
            c->dist_m[j] = rec[i].d_m;
            c->n_dist++;
        }
    }
    c->count = calloc((size_t)c->n_dist * NB, sizeof(int));
    c->lost = calloc((size_t)c->n_dist * NB, sizeof(int));
    c->first = calloc((size_t)c->n_dist * NB, sizeof(long));
    c->val = malloc((n_smp > 0 ? n_smp : 1) * sizeof(int16_t));
    if (c->count == NULL || c->lost == NULL || c->first == NULL || c->val == NULL) {
        snprintf(r.err, sizeof(r.err), "%s: out of memory", path);
        goto fail;
    }
    for (i = 0; i < (int)n; i++) {
        int di = find_dist(c, rec[i].d_m);
        int b;
        c->sweeps_at[di]++;
        for (b = 0; b < NB; b++) {
            if (!rec[i].hit[b]) {
                c->lost[di * NB + b]++;
            }
        }
    }
    {
        size_t k;
        long acc = 0;
        long *fill;
        for (k = 0; k < n_smp; k++) {
            int di = find_dist(c, smp[k].d_m);
            if (di < 0) { /* a row whose distance is not its sweep's mean: use the nearest */
                di = 0;
                for (i = 1; i < c->n_dist; i++) {
                    if (fabs(c->dist_m[i] - smp[k].d_m) < fabs(c->dist_m[di] - smp[k].d_m)) {
                        di = i;
                    }
                }
                smp[k].d_m = c->dist_m[di];
            }
            c->count[di * NB + smp[k].bin]++;
        }
        for (i = 0; i < c->n_dist * NB; i++) {
            c->first[i] = acc;
            acc += c->count[i];
        }
        fill = calloc((size_t)c->n_dist * NB, sizeof(long));
        if (fill == NULL) {
            snprintf(r.err, sizeof(r.err), "%s: out of memory", path);
            goto fail;
        }
        for (k = 0; k < n_smp; k++) {
            int cell = find_dist(c, smp[k].d_m) * NB + smp[k].bin;
            c->val[c->first[cell] + fill[cell]++] = smp[k].rssi;
        }
        free(fill);
        c->n_val = (long)n_smp;
    }
    csv_close(&r);
    free(smp);
    free(rec);
    free(cur_aoa);
    free(cur_phi);
    return 0;
fail:
    snprintf(err, errlen, "%s", r.err);
    csv_close(&r);
    free(smp);
    free(rec);
    free(cur_aoa);
    free(cur_phi);
    emu_calib_free(c);
    return -1;
}
