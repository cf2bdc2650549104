/*
 * Faults and the small dense-matrix kernel (products, LU, Cholesky).
 *
 * Part of the offline Riccati solver (arrest/dare.h; method and tolerances: docs/gains.md).
 * Host only (never linked into firmware). Double precision throughout, whatever arrest_real_t
 * is. No heap, no stdio.
 */
#include "dare_priv.h"

/* ------------------------------------------------------------------------------------------ */
/* Faults                                                                                     */

void dare_fault_clear(arrest_dare_fault_t *f)
{
    f->reason = ARREST_DARE_OK;
    f->what = "";
    f->row = -1;
    f->col = -1;
    f->value[0] = 0.0;
    f->value[1] = 0.0;
}

arrest_dare_fault_t *dare_fault_use(arrest_dare_fault_t *fault, arrest_dare_fault_t *local)
{
    arrest_dare_fault_t *f = fault != NULL ? fault : local;
    dare_fault_clear(f);
    return f;
}

void dare_fault_set(arrest_dare_fault_t *f, arrest_dare_reason_t why, const char *what, int row,
                    int col, double v0, double v1)
{
    f->reason = why;
    f->what = what;
    f->row = row;
    f->col = col;
    f->value[0] = v0;
    f->value[1] = v1;
}

/* ------------------------------------------------------------------------------------------ */
/* Small dense matrices. Outputs never alias inputs unless said so.                          */

void dare_mzero(mat_t *m, int rows, int cols)
{
    int i, j;
    m->rows = rows;
    m->cols = cols;
    for (i = 0; i < N; i++) {
        for (j = 0; j < N; j++) {
            m->v[i][j] = 0.0;
        }
    }
}

void dare_meye(mat_t *m, int n)
{
    int i;
    dare_mzero(m, n, n);
    for (i = 0; i < n; i++) {
        m->v[i][i] = 1.0;
    }
}

/* o = a b */
void dare_mmul(mat_t *o, const mat_t *a, const mat_t *b)
{
    int i, j, k;
    dare_mzero(o, a->rows, b->cols);
    for (i = 0; i < a->rows; i++) {
        for (j = 0; j < b->cols; j++) {
            double s = 0.0;
            for (k = 0; k < a->cols; k++) {
                s += a->v[i][k] * b->v[k][j];
            }
            o->v[i][j] = s;
        }
    }
}

/* o = a' b */
void dare_mmul_tn(mat_t *o, const mat_t *a, const mat_t *b)
{
    int i, j, k;
    dare_mzero(o, a->cols, b->cols);
    for (i = 0; i < a->cols; i++) {
        for (j = 0; j < b->cols; j++) {
            double s = 0.0;
            for (k = 0; k < a->rows; k++) {
                s += a->v[k][i] * b->v[k][j];
            }
            o->v[i][j] = s;
        }
    }
}

/* o = a b' */
void dare_mmul_nt(mat_t *o, const mat_t *a, const mat_t *b)
{
    int i, j, k;
    dare_mzero(o, a->rows, b->rows);
    for (i = 0; i < a->rows; i++) {
        for (j = 0; j < b->rows; j++) {
            double s = 0.0;
            for (k = 0; k < a->cols; k++) {
                s += a->v[i][k] * b->v[j][k];
            }
            o->v[i][j] = s;
        }
    }
}

void dare_mtrans(mat_t *o, const mat_t *a)
{
    int i, j;
    dare_mzero(o, a->cols, a->rows);
    for (i = 0; i < a->rows; i++) {
        for (j = 0; j < a->cols; j++) {
            o->v[j][i] = a->v[i][j];
        }
    }
}

/* o = a + alpha b (o may alias a or b) */
void dare_maxpy(mat_t *o, const mat_t *a, double alpha, const mat_t *b)
{
    int i, j;
    int rows = a->rows, cols = a->cols;
    for (i = 0; i < rows; i++) {
        for (j = 0; j < cols; j++) {
            o->v[i][j] = a->v[i][j] + alpha * b->v[i][j];
        }
    }
    o->rows = rows;
    o->cols = cols;
}

/* m = (m + m') / 2: keeps iterates exactly symmetric. */
void dare_msym(mat_t *m)
{
    int i, j;
    for (i = 0; i < m->rows; i++) {
        for (j = i + 1; j < m->cols; j++) {
            double s = 0.5 * (m->v[i][j] + m->v[j][i]);
            m->v[i][j] = s;
            m->v[j][i] = s;
        }
    }
}

double dare_mfrob(const mat_t *m)
{
    /* scaled sum of squares, so that large entries cannot overflow the norm */
    double scale = 0.0, ssq = 1.0;
    int i, j;
    for (i = 0; i < m->rows; i++) {
        for (j = 0; j < m->cols; j++) {
            double x = fabs(m->v[i][j]);
            if (x > 0.0) {
                if (scale < x) {
                    ssq = 1.0 + ssq * (scale / x) * (scale / x);
                    scale = x;
                } else {
                    ssq += (x / scale) * (x / scale);
                }
            }
        }
    }
    return scale * sqrt(ssq);
}

int dare_mfinite(const mat_t *m)
{
    int i, j;
    for (i = 0; i < m->rows; i++) {
        for (j = 0; j < m->cols; j++) {
            double z = m->v[i][j] - m->v[i][j];
            if (z != z) {
                return 0;
            }
        }
    }
    return 1;
}

int dare_isfin(double x)
{
    double z = x - x;
    return z == z;
}

/* LU factorisation with partial pivoting, in place; piv[i] = row swapped with i.
 * Returns -1 if a pivot is exactly zero or not finite. */
int dare_lu_factor(mat_t *a, int piv[N])
{
    int n = a->rows, i, j, k;
    for (k = 0; k < n; k++) {
        int p = k;
        double best = fabs(a->v[k][k]);
        for (i = k + 1; i < n; i++) {
            if (fabs(a->v[i][k]) > best) {
                best = fabs(a->v[i][k]);
                p = i;
            }
        }
        piv[k] = p;
        if (!(best > 0.0) || !dare_isfin(best)) {
            return -1;
        }
        if (p != k) {
            for (j = 0; j < n; j++) {
                double t = a->v[k][j];
                a->v[k][j] = a->v[p][j];
                a->v[p][j] = t;
            }
        }
        for (i = k + 1; i < n; i++) {
            double f = a->v[i][k] / a->v[k][k];
            a->v[i][k] = f;
            for (j = k + 1; j < n; j++) {
                a->v[i][j] -= f * a->v[k][j];
            }
        }
    }
    return 0;
}

/* Solve (LU) X = B in place, B has lu->rows rows. */
void dare_lu_apply(const mat_t *lu, const int piv[N], mat_t *b)
{
    int n = lu->rows, i, j, k;
    for (k = 0; k < n; k++) {
        if (piv[k] != k) {
            for (j = 0; j < b->cols; j++) {
                double t = b->v[k][j];
                b->v[k][j] = b->v[piv[k]][j];
                b->v[piv[k]][j] = t;
            }
        }
    }
    for (j = 0; j < b->cols; j++) {
        for (i = 0; i < n; i++) {
            double s = b->v[i][j];
            for (k = 0; k < i; k++) {
                s -= lu->v[i][k] * b->v[k][j];
            }
            b->v[i][j] = s;
        }
        for (i = n - 1; i >= 0; i--) {
            double s = b->v[i][j];
            for (k = i + 1; k < n; k++) {
                s -= lu->v[i][k] * b->v[k][j];
            }
            b->v[i][j] = s / lu->v[i][i];
        }
    }
}

/* Cholesky S = U'U (U upper); -1 if S is not numerically positive definite. */
static int chol(const mat_t *s, mat_t *u)
{
    int n = s->rows, i, j, k;
    dare_mzero(u, n, n);
    for (i = 0; i < n; i++) {
        for (j = i; j < n; j++) {
            double t = s->v[i][j];
            for (k = 0; k < i; k++) {
                t -= u->v[k][i] * u->v[k][j];
            }
            if (i == j) {
                if (!(t > 0.0) || !dare_isfin(t)) {
                    return -1;
                }
                u->v[i][i] = sqrt(t);
            } else {
                u->v[i][j] = t / u->v[i][i];
            }
        }
    }
    return 0;
}

/* Solve S X = B in place for symmetric positive definite S. */
int dare_spd_solve(const mat_t *s, mat_t *b)
{
    mat_t u;
    int n = s->rows, i, j, k;
    if (chol(s, &u) != 0) {
        return -1;
    }
    for (j = 0; j < b->cols; j++) {
        for (i = 0; i < n; i++) { /* U'y = b */
            double t = b->v[i][j];
            for (k = 0; k < i; k++) {
                t -= u.v[k][i] * b->v[k][j];
            }
            b->v[i][j] = t / u.v[i][i];
        }
        for (i = n - 1; i >= 0; i--) { /* U x = y */
            double t = b->v[i][j];
            for (k = i + 1; k < n; k++) {
                t -= u.v[i][k] * b->v[k][j];
            }
            b->v[i][j] = t / u.v[i][i];
        }
    }
    return 0;
}
