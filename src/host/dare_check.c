/*
 * Stabilisability and detectability (controllability staircase) and the input checks.
 *
 * Part of the offline Riccati solver (arrest/dare.h; method and tolerances: docs/gains.md).
 * Host only (never linked into firmware). Double precision throughout, whatever arrest_real_t
 * is. No heap, no stdio.
 */
#include "dare_priv.h"

/* ------------------------------------------------------------------------------------------ */
/* Stabilisability: controllability staircase, then the eigenvalues of the uncontrollable part */

static double vnorm(const double *v, int n)
{
    double s = 0.0;
    int i;
    for (i = 0; i < n; i++) {
        s += v[i] * v[i];
    }
    return sqrt(s);
}

/* v -= (u'v) u for a unit vector u */
static void vproj(double *v, const double *u, int n)
{
    double d = 0.0;
    int i;
    for (i = 0; i < n; i++) {
        d += u[i] * v[i];
    }
    for (i = 0; i < n; i++) {
        v[i] -= d * u[i];
    }
}

/* Append to the orthonormal basis[0..r-1] the candidates that are independent of it: Gram-Schmidt
 * applied twice (which makes it as good as Householder for orthogonality), pivoting on the
 * largest remaining candidate, keeping it only if its residual exceeds its threshold. */
static int basis_extend(double basis[N][N], int r, int n, double cand[N][N], const double thr[N],
                        int nc)
{
    int used[N] = { 0 };
    int c, k, pass;
    for (c = 0; c < nc; c++) {
        for (pass = 0; pass < 2; pass++) {
            for (k = 0; k < r; k++) {
                vproj(cand[c], basis[k], n);
            }
        }
    }
    while (r < n) {
        int best = -1;
        double bestn = 0.0;
        for (c = 0; c < nc; c++) {
            double nrm;
            if (used[c]) {
                continue;
            }
            nrm = vnorm(cand[c], n);
            if (nrm > thr[c] && nrm > bestn) {
                best = c;
                bestn = nrm;
            }
        }
        if (best < 0) {
            break;
        }
        for (k = 0; k < n; k++) {
            basis[r][k] = cand[best][k] / bestn;
        }
        used[best] = 1;
        for (c = 0; c < nc; c++) {
            if (!used[c]) {
                vproj(cand[c], basis[r], n);
                vproj(cand[c], basis[r], n);
            }
        }
        r++;
    }
    return r;
}

/* Orthogonal controllability decomposition of (A, B) (the staircase form of Van Dooren): builds an
 * orthonormal basis V of the controllable subspace span{B, AB, A^2 B, ...} block by block, then
 * completes it by W; A is block upper triangular in [V W] and AU = W'AW carries the uncontrollable
 * modes. Returns dim W (AU is then that size, or 0 x 0). */
static int uncontrollable_part(const mat_t *a, const mat_t *b, mat_t *au)
{
    double basis[N][N], cand[N][N], thr[N];
    int n = a->rows, m = b->cols, nc = 0, r = 0, r0, i, j, k;
    double anorm = dare_mfrob(a);

    for (j = 0; j < m && nc < N; j++) {
        double nrm;
        for (i = 0; i < n; i++) {
            cand[nc][i] = b->v[i][j];
        }
        nrm = vnorm(cand[nc], n);
        if (nrm > 0.0) {
            thr[nc] = ARREST_DARE_RANK_RTOL * nrm;
            nc++;
        }
    }
    while (nc > 0 && r < n) {
        int first = r;
        r = basis_extend(basis, r, n, cand, thr, nc);
        if (r == first || r == n) {
            break;
        }
        nc = 0;
        for (k = first; k < r; k++) { /* next block of the staircase: A times the newest block */
            for (i = 0; i < n; i++) {
                double s = 0.0;
                for (j = 0; j < n; j++) {
                    s += a->v[i][j] * basis[k][j];
                }
                cand[nc][i] = s;
            }
            thr[nc] = ARREST_DARE_RANK_RTOL * anorm;
            nc++;
        }
    }
    r0 = r;
    dare_mzero(au, n - r0, n - r0);
    if (r0 == n) {
        return 0;
    }
    /* complete with unit vectors; after projection one of them always keeps a residual of at
     * least sqrt((n - r) / n) >= 0.35, far above the threshold */
    for (i = 0; i < n; i++) {
        for (j = 0; j < n; j++) {
            cand[i][j] = (i == j) ? 1.0 : 0.0;
        }
        thr[i] = 0.1;
    }
    r = basis_extend(basis, r0, n, cand, thr, n);
    for (i = r0; i < r; i++) {
        for (j = r0; j < r; j++) {
            double s = 0.0;
            int p, q;
            for (p = 0; p < n; p++) {
                double ap = 0.0;
                for (q = 0; q < n; q++) {
                    ap += a->v[p][q] * basis[j][q];
                }
                s += basis[i][p] * ap;
            }
            au->v[i - r0][j - r0] = s;
        }
    }
    return n - r0;
}

/* (A, B) stabilisable: every uncontrollable mode has |lambda| < 1 - margin. */
static arrest_err_t check_stabilisable(const mat_t *a, const mat_t *b, const char *what,
                                       arrest_dare_reason_t why, arrest_dare_fault_t *f)
{
    mat_t au;
    double re[N], im[N], worst = 0.0;
    int nu = uncontrollable_part(a, b, &au), i;
    arrest_err_t err;
    if (nu == 0) {
        return ARREST_OK;
    }
    err = arrest_dare_eig(&au, re, im);
    if (err < 0) {
        dare_fault_set(f, ARREST_DARE_EIG_FAILED, what, -1, -1, 0.0, 0.0);
        return ARREST_ERR_TIMEOUT;
    }
    for (i = 0; i < nu; i++) {
        double mag = hypot(re[i], im[i]);
        if (mag > worst) {
            worst = mag;
        }
    }
    if (worst >= 1.0 - ARREST_DARE_UNIT_MARGIN) {
        dare_fault_set(f, why, what, -1, -1, worst, 0.0);
        return ARREST_ERR_PARAM;
    }
    return ARREST_OK;
}

/* ------------------------------------------------------------------------------------------ */
/* Input checks                                                                               */

int dare_size_ok(const mat_t *m)
{
    return m->rows >= 1 && m->rows <= N && m->cols >= 1 && m->cols <= N;
}

/* m must be rows x cols (expected sizes given in the caller's orientation). */
arrest_err_t dare_check_size(const mat_t *m, int rows, int cols, const char *what,
                             arrest_dare_fault_t *f)
{
    if (!dare_size_ok(m)) {
        dare_fault_set(f, ARREST_DARE_BAD_SIZE, what, 0, 0, (double)m->rows, (double)m->cols);
        return ARREST_ERR_RANGE;
    }
    if (m->rows != rows || m->cols != cols) {
        dare_fault_set(f, ARREST_DARE_BAD_SIZE, what, rows, cols, (double)m->rows, (double)m->cols);
        return ARREST_ERR_RANGE;
    }
    return ARREST_OK;
}

static arrest_err_t check_finite(const mat_t *m, const char *what, int transposed,
                                 arrest_dare_fault_t *f)
{
    int i, j;
    for (i = 0; i < m->rows; i++) {
        for (j = 0; j < m->cols; j++) {
            if (!dare_isfin(m->v[i][j])) {
                dare_fault_set(f, ARREST_DARE_NONFINITE, what, transposed ? j : i,
                               transposed ? i : j,
                          m->v[i][j], 0.0);
                return ARREST_ERR_NONFINITE;
            }
        }
    }
    return ARREST_OK;
}

static double mmaxabs(const mat_t *m)
{
    double mx = 0.0;
    int i, j;
    for (i = 0; i < m->rows; i++) {
        for (j = 0; j < m->cols; j++) {
            if (fabs(m->v[i][j]) > mx) {
                mx = fabs(m->v[i][j]);
            }
        }
    }
    return mx;
}

static arrest_err_t check_symmetric(const mat_t *m, const char *what, arrest_dare_fault_t *f)
{
    double tol = ARREST_DARE_CHECK_RTOL * mmaxabs(m), worst = 0.0;
    int i, j, wi = -1, wj = -1;
    for (i = 0; i < m->rows; i++) {
        for (j = i + 1; j < m->cols; j++) {
            double d = fabs(m->v[i][j] - m->v[j][i]);
            if (d > tol && d > worst) {
                worst = d;
                wi = i;
                wj = j;
            }
        }
    }
    if (wi >= 0) {
        dare_fault_set(f, ARREST_DARE_ASYMMETRIC, what, wi, wj, m->v[wi][wj], m->v[wj][wi]);
        return ARREST_ERR_PARAM;
    }
    return ARREST_OK;
}

/* Positive semi-definite (strict = 0) or definite (strict = 1), relative to the largest
 * eigenvalue magnitude. */
static arrest_err_t check_definite(const mat_t *m, int strict, const char *what,
                                   arrest_dare_fault_t *f)
{
    double w[N], lo, big = 0.0;
    int i, ok;
    if (dare_eig_sym(m, w) != 0) {
        dare_fault_set(f, ARREST_DARE_EIG_FAILED, what, -1, -1, 0.0, 0.0);
        return ARREST_ERR_TIMEOUT;
    }
    lo = w[0];
    for (i = 0; i < m->rows; i++) {
        if (w[i] < lo) {
            lo = w[i];
        }
        if (fabs(w[i]) > big) {
            big = fabs(w[i]);
        }
    }
    ok = strict ? (lo > ARREST_DARE_CHECK_RTOL * big) : (lo >= -ARREST_DARE_CHECK_RTOL * big);
    if (!ok) {
        dare_fault_set(f, strict ? ARREST_DARE_NOT_PD : ARREST_DARE_NOT_PSD, what, -1, -1, lo, big);
        return ARREST_ERR_PARAM;
    }
    return ARREST_OK;
}

/* Everything arrest_dare_check() promises, with faults named by nm. */
arrest_err_t dare_check_all(const mat_t *a, const mat_t *b, const mat_t *q, const mat_t *r,
                            const names_t *nm, int skip, arrest_dare_fault_t *f)
{
    arrest_err_t err;
    mat_t at;
    int n, m;
    int tr = nm->transposed;

    dare_fault_clear(f);
    if (!dare_size_ok(a)) {
        dare_fault_set(f, ARREST_DARE_BAD_SIZE, nm->a, 0, 0, (double)a->rows, (double)a->cols);
        return ARREST_ERR_RANGE;
    }
    n = a->rows;
    if ((err = dare_check_size(a, n, n, nm->a, f)) != ARREST_OK) {
        return err;
    }
    if (!dare_size_ok(b)) {
        dare_fault_set(f, ARREST_DARE_BAD_SIZE, nm->b, 0, 0, (double)(tr ? b->cols : b->rows),
                  (double)(tr ? b->rows : b->cols));
        return ARREST_ERR_RANGE;
    }
    m = b->cols;
    if (b->rows != n) {
        if (tr) {
            dare_fault_set(f, ARREST_DARE_BAD_SIZE, nm->b, m, n, (double)b->cols, (double)b->rows);
        } else {
            dare_fault_set(f, ARREST_DARE_BAD_SIZE, nm->b, n, m, (double)b->rows, (double)b->cols);
        }
        return ARREST_ERR_RANGE;
    }
    if ((err = dare_check_size(q, n, n, nm->q, f)) != ARREST_OK ||
        (err = dare_check_size(r, m, m, nm->r, f)) != ARREST_OK) {
        return err;
    }
    if ((err = check_finite(a, nm->a, tr, f)) != ARREST_OK ||
        (err = check_finite(b, nm->b, tr, f)) != ARREST_OK ||
        (err = check_finite(q, nm->q, 0, f)) != ARREST_OK ||
        (err = check_finite(r, nm->r, 0, f)) != ARREST_OK) {
        return err;
    }
    if ((err = check_symmetric(q, nm->q, f)) != ARREST_OK ||
        (err = check_symmetric(r, nm->r, f)) != ARREST_OK) {
        return err;
    }
    if (skip) {
        return ARREST_OK;
    }
    if ((err = check_definite(q, 0, nm->q, f)) != ARREST_OK ||
        (err = check_definite(r, 1, nm->r, f)) != ARREST_OK) {
        return err;
    }
    /* (A, B) stabilisable and (A, Q^1/2) detectable: the hypotheses under which the DARE has a
     * unique stabilising solution X >= 0 and the doubling converges to it quadratically.
     * (A, Q^1/2) detectable <=> (A', Q) stabilisable, since range(Q^1/2) = range(Q). */
    if ((err = check_stabilisable(a, b, nm->ab, nm->ab_why, f)) != ARREST_OK) {
        return err;
    }
    dare_mtrans(&at, a);
    return check_stabilisable(&at, q, nm->aq, nm->aq_why, f);
}

arrest_err_t dare_check_opts(const arrest_dare_opts_t *o, arrest_dare_fault_t *f)
{
    if (o->max_iter < 1) {
        dare_fault_set(f, ARREST_DARE_BAD_PARAM, "max_iter", -1, -1, (double)o->max_iter, 0.0);
        return ARREST_ERR_PARAM;
    }
    if (!(o->tol > 0.0) || !dare_isfin(o->tol)) {
        dare_fault_set(f, ARREST_DARE_BAD_PARAM, "tol", -1, -1, o->tol, 0.0);
        return ARREST_ERR_PARAM;
    }
    if (!(o->res_max > 0.0) || !dare_isfin(o->res_max)) {
        dare_fault_set(f, ARREST_DARE_BAD_PARAM, "res_max", -1, -1, o->res_max, 0.0);
        return ARREST_ERR_PARAM;
    }
    return ARREST_OK;
}
