/*
 * Discrete algebraic Riccati equations by the structure-preserving doubling algorithm (SDA),
 * and the ARREST LQG design built on them (Section IV-A, eq. (2)-(5); Section VI-B, eq. (14),
 * (15)).
 *
 * Host only (never linked into firmware). Double precision throughout, whatever arrest_real_t is.
 * No heap, no stdio. Method and tolerances: docs/gains.md.
 */
#include "arrest/dare.h"

#include <complex.h>
#include <float.h>
#include <math.h>
#include <string.h>

#define N ARREST_DARE_MAX

typedef arrest_dare_mat_t mat_t;

/* Names used in faults, so that one solver reports in the terms of the problem it serves. */
typedef struct {
    const char *a, *b, *q, *r;   /* the matrices */
    const char *ab, *aq;         /* the pairs (A, B) and (A, Q) */
    arrest_dare_reason_t ab_why; /* what a failed (A, B) check is called */
    arrest_dare_reason_t aq_why; /* what a failed (A', Q) check is called */
    int transposed;              /* a, b are transposes of the caller's A, C: swap indices */
    const char *eq;              /* the equation */
} names_t;

static const names_t generic_names = { "A",  "B",    "Q", "R", "(A, B)", "(A, Q)",
                                       ARREST_DARE_NOT_STABILISABLE, ARREST_DARE_NOT_DETECTABLE,
                                       0,   "DARE" };
static const names_t control_names = { "A",  "B",    "Q", "H", "(A, B)", "(A, Q)",
                                       ARREST_DARE_NOT_STABILISABLE, ARREST_DARE_NOT_DETECTABLE,
                                       0,   "control DARE" };
/* Filter DARE (A', C', S_ZZ, S_WW): (A', C') stabilisable is (A, C) detectable, and (A'', S_ZZ)
 * = (A, S_ZZ) must be stabilisable. */
static const names_t filter_names = { "A",  "C",    "S_ZZ", "S_WW", "(A, C)", "(A, S_ZZ)",
                                      ARREST_DARE_NOT_DETECTABLE, ARREST_DARE_NOT_STABILISABLE,
                                      1,   "filter DARE" };

/* ------------------------------------------------------------------------------------------ */
/* Faults                                                                                     */

static void fault_clear(arrest_dare_fault_t *f)
{
    f->reason = ARREST_DARE_OK;
    f->what = "";
    f->row = -1;
    f->col = -1;
    f->value[0] = 0.0;
    f->value[1] = 0.0;
}

static void fault_set(arrest_dare_fault_t *f, arrest_dare_reason_t why, const char *what, int row,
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

static void mzero(mat_t *m, int rows, int cols)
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

static void meye(mat_t *m, int n)
{
    int i;
    mzero(m, n, n);
    for (i = 0; i < n; i++) {
        m->v[i][i] = 1.0;
    }
}

/* o = a b */
static void mmul(mat_t *o, const mat_t *a, const mat_t *b)
{
    int i, j, k;
    mzero(o, a->rows, b->cols);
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
static void mmul_tn(mat_t *o, const mat_t *a, const mat_t *b)
{
    int i, j, k;
    mzero(o, a->cols, b->cols);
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
static void mmul_nt(mat_t *o, const mat_t *a, const mat_t *b)
{
    int i, j, k;
    mzero(o, a->rows, b->rows);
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

static void mtrans(mat_t *o, const mat_t *a)
{
    int i, j;
    mzero(o, a->cols, a->rows);
    for (i = 0; i < a->rows; i++) {
        for (j = 0; j < a->cols; j++) {
            o->v[j][i] = a->v[i][j];
        }
    }
}

/* o = a + alpha b (o may alias a or b) */
static void maxpy(mat_t *o, const mat_t *a, double alpha, const mat_t *b)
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
static void msym(mat_t *m)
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

static double mfrob(const mat_t *m)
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

static int mfinite(const mat_t *m)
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

static int isfin(double x)
{
    double z = x - x;
    return z == z;
}

/* LU factorisation with partial pivoting, in place; piv[i] = row swapped with i.
 * Returns -1 if a pivot is exactly zero or not finite. */
static int lu_factor(mat_t *a, int piv[N])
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
        if (!(best > 0.0) || !isfin(best)) {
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
static void lu_apply(const mat_t *lu, const int piv[N], mat_t *b)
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
    mzero(u, n, n);
    for (i = 0; i < n; i++) {
        for (j = i; j < n; j++) {
            double t = s->v[i][j];
            for (k = 0; k < i; k++) {
                t -= u->v[k][i] * u->v[k][j];
            }
            if (i == j) {
                if (!(t > 0.0) || !isfin(t)) {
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
static int spd_solve(const mat_t *s, mat_t *b)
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

/* ------------------------------------------------------------------------------------------ */
/* Eigenvalues                                                                                */

/* Eigenvalues of a symmetric matrix by cyclic Jacobi rotations: slow in general, but for n <= 8
 * it is simple, always converges and is accurate to a few ulps of ||M||. Returns -1 if 60 sweeps
 * do not suffice (never observed: convergence is quadratic). */
static int eig_sym(const mat_t *m, double w[N])
{
    mat_t a = *m;
    int n = m->rows, sweep, p, q, r;
    for (p = 0; p < N; p++) {
        w[p] = 0.0;
    }
    msym(&a);
    for (sweep = 0; sweep < 60; sweep++) {
        double off = 0.0, tot = 0.0;
        for (p = 0; p < n; p++) {
            tot += a.v[p][p] * a.v[p][p];
            for (q = p + 1; q < n; q++) {
                off += a.v[p][q] * a.v[p][q];
            }
        }
        tot += 2.0 * off;
        if (off <= DBL_EPSILON * DBL_EPSILON * tot * 0.01 || off == 0.0) {
            for (p = 0; p < n; p++) {
                w[p] = a.v[p][p];
            }
            return 0;
        }
        for (p = 0; p < n; p++) {
            for (q = p + 1; q < n; q++) {
                double apq = a.v[p][q], theta, t, c, s;
                if (apq == 0.0) {
                    continue;
                }
                /* rotation in (p, q) that zeroes a_pq (Golub and Van Loan, sym.schur2) */
                theta = (a.v[q][q] - a.v[p][p]) / (2.0 * apq);
                if (fabs(theta) > 1e150) {
                    t = 0.5 / theta;
                } else {
                    t = 1.0 / (fabs(theta) + sqrt(theta * theta + 1.0));
                    if (theta < 0.0) {
                        t = -t;
                    }
                }
                c = 1.0 / sqrt(t * t + 1.0);
                s = t * c;
                a.v[p][p] -= t * apq;
                a.v[q][q] += t * apq;
                a.v[p][q] = 0.0;
                a.v[q][p] = 0.0;
                for (r = 0; r < n; r++) {
                    if (r != p && r != q) {
                        double arp = a.v[r][p], arq = a.v[r][q];
                        a.v[r][p] = c * arp - s * arq;
                        a.v[p][r] = a.v[r][p];
                        a.v[r][q] = s * arp + c * arq;
                        a.v[q][r] = a.v[r][q];
                    }
                }
            }
        }
    }
    return -1;
}

arrest_err_t arrest_dare_eig(const arrest_dare_mat_t *m, double re[ARREST_DARE_MAX],
                             double im[ARREST_DARE_MAX])
{
    double t[N][N];
    double complex h[N][N];
    double hnorm = 0.0;
    int n, i, j, k, hi, its;

    if (m == NULL || re == NULL || im == NULL) {
        return ARREST_ERR_NULL;
    }
    for (i = 0; i < N; i++) {
        re[i] = 0.0;
        im[i] = 0.0;
    }
    n = m->rows;
    if (n < 1 || n > N || m->cols != n) {
        return ARREST_ERR_RANGE;
    }
    if (!mfinite(m)) {
        return ARREST_ERR_NONFINITE;
    }
    for (i = 0; i < n; i++) {
        for (j = 0; j < n; j++) {
            t[i][j] = m->v[i][j];
        }
    }
    /* Householder reduction to upper Hessenberg form (a similarity: eigenvalues unchanged). */
    for (k = 0; k + 2 < n; k++) {
        double v[N], alpha = 0.0, vv = 0.0;
        for (i = k + 1; i < n; i++) {
            v[i] = t[i][k];
            alpha += v[i] * v[i];
        }
        alpha = sqrt(alpha);
        if (alpha == 0.0) {
            continue;
        }
        if (v[k + 1] > 0.0) {
            alpha = -alpha;
        }
        v[k + 1] -= alpha;
        for (i = k + 1; i < n; i++) {
            vv += v[i] * v[i];
        }
        if (vv == 0.0) {
            continue;
        }
        for (j = 0; j < n; j++) { /* T = (I - 2vv'/v'v) T */
            double s = 0.0;
            for (i = k + 1; i < n; i++) {
                s += v[i] * t[i][j];
            }
            s *= 2.0 / vv;
            for (i = k + 1; i < n; i++) {
                t[i][j] -= s * v[i];
            }
        }
        for (i = 0; i < n; i++) { /* T = T (I - 2vv'/v'v) */
            double s = 0.0;
            for (j = k + 1; j < n; j++) {
                s += t[i][j] * v[j];
            }
            s *= 2.0 / vv;
            for (j = k + 1; j < n; j++) {
                t[i][j] -= s * v[j];
            }
        }
        t[k + 1][k] = alpha;
        for (i = k + 2; i < n; i++) {
            t[i][k] = 0.0;
        }
    }
    for (i = 0; i < n; i++) {
        for (j = 0; j < n; j++) {
            h[i][j] = t[i][j];
            hnorm += fabs(t[i][j]);
        }
    }
    /* Shifted QR on the Hessenberg matrix in complex arithmetic (Wilkinson shifts, exceptional
     * shifts every 10 steps without deflation), working only on the active block [lo, hi]:
     * eigenvalues alone need no Schur vectors and no update outside the block. */
    hi = n - 1;
    its = 0;
    while (hi >= 0) {
        int lo = hi;
        double complex mu;
        double complex cs_s[N];
        double cs_c[N];
        while (lo > 0) {
            double s = cabs(h[lo - 1][lo - 1]) + cabs(h[lo][lo]);
            if (s == 0.0) {
                s = hnorm;
            }
            if (cabs(h[lo][lo - 1]) <= DBL_EPSILON * s) {
                h[lo][lo - 1] = 0.0;
                break;
            }
            lo--;
        }
        if (lo == hi) {
            re[hi] = creal(h[hi][hi]);
            im[hi] = cimag(h[hi][hi]);
            hi--;
            its = 0;
            continue;
        }
        if (++its > 60) {
            for (i = 0; i < N; i++) {
                re[i] = 0.0;
                im[i] = 0.0;
            }
            return ARREST_ERR_TIMEOUT;
        }
        if (its % 10 == 0) {
            mu = h[hi][hi] + 1.5 * cabs(h[hi][hi - 1]);
        } else {
            /* eigenvalue of the trailing 2x2 block nearer its last diagonal element */
            double complex a = h[hi - 1][hi - 1], b = h[hi - 1][hi], c = h[hi][hi - 1];
            double complex d = h[hi][hi];
            double complex half = 0.5 * (a - d);
            double complex disc = csqrt(half * half + b * c);
            double complex mu1 = d + half + disc, mu2 = d + half - disc;
            mu = cabs(mu1 - d) <= cabs(mu2 - d) ? mu1 : mu2;
        }
        for (i = lo; i <= hi; i++) {
            h[i][i] -= mu;
        }
        /* H - mu I = QR by Givens rotations G_k = [c s; -conj(s) c] on rows k, k+1 */
        for (k = lo; k < hi; k++) {
            double complex x = h[k][k], y = h[k + 1][k];
            double ax = cabs(x), ay = cabs(y), nr = hypot(ax, ay);
            double c;
            double complex s;
            if (nr == 0.0) {
                c = 1.0;
                s = 0.0;
            } else if (ax == 0.0) {
                c = 0.0;
                s = conj(y) / ay;
            } else {
                c = ax / nr;
                s = (x / ax) * conj(y) / nr;
            }
            cs_c[k] = c;
            cs_s[k] = s;
            for (j = k; j <= hi; j++) {
                double complex t1 = h[k][j], t2 = h[k + 1][j];
                h[k][j] = c * t1 + s * t2;
                h[k + 1][j] = -conj(s) * t1 + c * t2;
            }
        }
        /* R Q = R G_lo^H G_lo+1^H ...: columns k, k+1, rows lo..k+1 */
        for (k = lo; k < hi; k++) {
            double c = cs_c[k];
            double complex s = cs_s[k];
            for (i = lo; i <= k + 1; i++) {
                double complex t1 = h[i][k], t2 = h[i][k + 1];
                h[i][k] = c * t1 + conj(s) * t2;
                h[i][k + 1] = -s * t1 + c * t2;
            }
        }
        for (i = lo; i <= hi; i++) {
            h[i][i] += mu;
        }
    }
    return (arrest_err_t)n;
}

arrest_err_t arrest_dare_spectral_radius(const arrest_dare_mat_t *m, double *rho)
{
    double re[N], im[N], r = 0.0;
    arrest_err_t err;
    int i;
    if (rho == NULL) {
        return ARREST_ERR_NULL;
    }
    *rho = 0.0;
    err = arrest_dare_eig(m, re, im);
    if (err < 0) {
        return err;
    }
    for (i = 0; i < err; i++) {
        double a = hypot(re[i], im[i]);
        if (a > r) {
            r = a;
        }
    }
    *rho = r;
    return ARREST_OK;
}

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
    double anorm = mfrob(a);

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
    mzero(au, n - r0, n - r0);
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
        fault_set(f, ARREST_DARE_EIG_FAILED, what, -1, -1, 0.0, 0.0);
        return ARREST_ERR_TIMEOUT;
    }
    for (i = 0; i < nu; i++) {
        double mag = hypot(re[i], im[i]);
        if (mag > worst) {
            worst = mag;
        }
    }
    if (worst >= 1.0 - ARREST_DARE_UNIT_MARGIN) {
        fault_set(f, why, what, -1, -1, worst, 0.0);
        return ARREST_ERR_PARAM;
    }
    return ARREST_OK;
}

/* ------------------------------------------------------------------------------------------ */
/* Input checks                                                                               */

static int size_ok(const mat_t *m)
{
    return m->rows >= 1 && m->rows <= N && m->cols >= 1 && m->cols <= N;
}

/* m must be rows x cols (expected sizes given in the caller's orientation). */
static arrest_err_t check_size(const mat_t *m, int rows, int cols, const char *what,
                               arrest_dare_fault_t *f)
{
    if (!size_ok(m)) {
        fault_set(f, ARREST_DARE_BAD_SIZE, what, 0, 0, (double)m->rows, (double)m->cols);
        return ARREST_ERR_RANGE;
    }
    if (m->rows != rows || m->cols != cols) {
        fault_set(f, ARREST_DARE_BAD_SIZE, what, rows, cols, (double)m->rows, (double)m->cols);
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
            if (!isfin(m->v[i][j])) {
                fault_set(f, ARREST_DARE_NONFINITE, what, transposed ? j : i, transposed ? i : j,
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
        fault_set(f, ARREST_DARE_ASYMMETRIC, what, wi, wj, m->v[wi][wj], m->v[wj][wi]);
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
    if (eig_sym(m, w) != 0) {
        fault_set(f, ARREST_DARE_EIG_FAILED, what, -1, -1, 0.0, 0.0);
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
        fault_set(f, strict ? ARREST_DARE_NOT_PD : ARREST_DARE_NOT_PSD, what, -1, -1, lo, big);
        return ARREST_ERR_PARAM;
    }
    return ARREST_OK;
}

/* Everything arrest_dare_check() promises, with faults named by nm. */
static arrest_err_t check_all(const mat_t *a, const mat_t *b, const mat_t *q, const mat_t *r,
                              const names_t *nm, int skip, arrest_dare_fault_t *f)
{
    arrest_err_t err;
    mat_t at;
    int n, m;
    int tr = nm->transposed;

    fault_clear(f);
    if (!size_ok(a)) {
        fault_set(f, ARREST_DARE_BAD_SIZE, nm->a, 0, 0, (double)a->rows, (double)a->cols);
        return ARREST_ERR_RANGE;
    }
    n = a->rows;
    if ((err = check_size(a, n, n, nm->a, f)) != ARREST_OK) {
        return err;
    }
    if (!size_ok(b)) {
        fault_set(f, ARREST_DARE_BAD_SIZE, nm->b, 0, 0, (double)(tr ? b->cols : b->rows),
                  (double)(tr ? b->rows : b->cols));
        return ARREST_ERR_RANGE;
    }
    m = b->cols;
    if (b->rows != n) {
        if (tr) {
            fault_set(f, ARREST_DARE_BAD_SIZE, nm->b, m, n, (double)b->cols, (double)b->rows);
        } else {
            fault_set(f, ARREST_DARE_BAD_SIZE, nm->b, n, m, (double)b->rows, (double)b->cols);
        }
        return ARREST_ERR_RANGE;
    }
    if ((err = check_size(q, n, n, nm->q, f)) != ARREST_OK ||
        (err = check_size(r, m, m, nm->r, f)) != ARREST_OK) {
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
    mtrans(&at, a);
    return check_stabilisable(&at, q, nm->aq, nm->aq_why, f);
}

static arrest_err_t check_opts(const arrest_dare_opts_t *o, arrest_dare_fault_t *f)
{
    if (o->max_iter < 1) {
        fault_set(f, ARREST_DARE_BAD_PARAM, "max_iter", -1, -1, (double)o->max_iter, 0.0);
        return ARREST_ERR_PARAM;
    }
    if (!(o->tol > 0.0) || !isfin(o->tol)) {
        fault_set(f, ARREST_DARE_BAD_PARAM, "tol", -1, -1, o->tol, 0.0);
        return ARREST_ERR_PARAM;
    }
    if (!(o->res_max > 0.0) || !isfin(o->res_max)) {
        fault_set(f, ARREST_DARE_BAD_PARAM, "res_max", -1, -1, o->res_max, 0.0);
        return ARREST_ERR_PARAM;
    }
    return ARREST_OK;
}

/* ------------------------------------------------------------------------------------------ */
/* The solver                                                                                 */

/* At X: the gain F = (B'XB + R)^-1 B'XA, the residual matrix
 * Res(X) = A'XA - A'XB (B'XB + R)^-1 B'XA + Q - X, its relative size
 * ||Res||_F / max(||X||_F, ||Q||_F), and the closed loop A - BF. -1 if B'XB + R is not
 * numerically positive definite. */
static int dare_eval(const mat_t *a, const mat_t *b, const mat_t *q, const mat_t *r,
                     const mat_t *x, mat_t *f, mat_t *res, double *rel, mat_t *cl)
{
    mat_t xa, xb, s, axa, t;
    double den;
    mmul(&xa, x, a);
    mmul(&xb, x, b);
    mmul_tn(f, b, &xa);          /* B'XA */
    mmul_tn(&s, b, &xb);         /* B'XB */
    maxpy(&s, &s, 1.0, r);       /* + R */
    msym(&s);
    mmul_tn(&axa, a, &xa);       /* A'XA */
    if (spd_solve(&s, f) != 0) { /* F = S^-1 B'XA */
        return -1;
    }
    mmul_tn(&t, &xa, b);         /* A'XB */
    mmul(cl, &t, f);             /* A'XB S^-1 B'XA */
    maxpy(res, &axa, -1.0, cl);
    maxpy(res, res, 1.0, q);
    maxpy(res, res, -1.0, x);
    msym(res);
    den = fmax(mfrob(x), mfrob(q));
    *rel = mfrob(res) / (den > 0.0 ? den : 1.0);
    mmul(&t, b, f);
    maxpy(cl, a, -1.0, &t);
    return mfinite(res) ? 0 : -1;
}

/* F, the relative residual and the closed-loop spectral radius at X. */
static int gain_residual(const mat_t *a, const mat_t *b, const mat_t *q, const mat_t *r,
                         const mat_t *x, mat_t *f, double *rel, double *rho)
{
    mat_t res, cl;
    if (dare_eval(a, b, q, r, x, f, &res, rel, &cl) != 0) {
        return -1;
    }
    if (arrest_dare_spectral_radius(&cl, rho) != ARREST_OK) {
        return -2;
    }
    return 0;
}

/* Stein equation D = M'DM + E for rho(M) < 1 by Smith's doubling:
 * D = sum_j (M')^j E M^j, summed 2^k terms at a time (D += M_k' D M_k, M_k+1 = M_k^2).
 * -1 if it does not converge (rho(M) >= 1 numerically). */
static int stein(const mat_t *m, const mat_t *e, mat_t *d)
{
    mat_t mk = *m, t1, t2;
    int it;
    *d = *e;
    for (it = 0; it < ARREST_DARE_MAX_ITER; it++) {
        double inc, tot;
        mmul(&t1, d, &mk);
        mmul_tn(&t2, &mk, &t1);
        msym(&t2);
        maxpy(d, d, 1.0, &t2);
        inc = mfrob(&t2);
        tot = mfrob(d);
        if (!mfinite(d)) {
            return -1;
        }
        if (inc <= DBL_EPSILON * tot || inc == 0.0) {
            return 0;
        }
        mmul(&t1, &mk, &mk);
        mk = t1;
    }
    return -1;
}

/* Newton (Hewer) refinement of a stabilising approximation X, as defect correction: with F the
 * gain at X and A_F = A - BF, the Newton step D solves D = A_F' D A_F + Res(X), X += D. Newton's
 * method converges from any stabilising X (Hewer 1971) and, unlike the doubling, works on the
 * original data, so it restores the accuracy the doubling loses when I + G_k H_k is badly
 * conditioned (||X|| ||G|| large). Steps are taken while each at least halves the residual.
 * Returns the number of steps kept. */
static int refine(const mat_t *a, const mat_t *b, const mat_t *q, const mat_t *r, mat_t *x,
                  double *rel0, double *rel)
{
    mat_t f, res, cl, d, xn;
    double cur, next, rho;
    int steps = 0;
    if (dare_eval(a, b, q, r, x, &f, &res, &cur, &cl) != 0) {
        *rel0 = *rel = HUGE_VAL;
        return 0;
    }
    *rel0 = cur;
    while (steps < 10 && cur > 2.0 * DBL_EPSILON) {
        if (arrest_dare_spectral_radius(&cl, &rho) != ARREST_OK || !(rho < 1.0) ||
            stein(&cl, &res, &d) != 0) {
            break;
        }
        maxpy(&xn, x, 1.0, &d);
        msym(&xn);
        if (dare_eval(a, b, q, r, &xn, &f, &res, &next, &cl) != 0 || !(next < 0.5 * cur)) {
            break;
        }
        *x = xn;
        cur = next;
        steps++;
    }
    *rel = cur;
    return steps;
}

static void report_clear(arrest_dare_report_t *rep)
{
    fault_clear(&rep->fault);
    rep->iterations = 0;
    rep->refinements = 0;
    rep->residual_sda = 0.0;
    rep->change = 0.0;
    rep->residual = 0.0;
    rep->rho = 0.0;
}

/*
 * SDA (Chu, Fan, Lin, Wang, Int. J. Control 2004; Lin and Xu, SIAM J. Matrix Anal. Appl. 2006):
 *   A_0 = A, G_0 = B R^-1 B', H_0 = Q, W_k = I + G_k H_k,
 *   A_k+1 = A_k W_k^-1 A_k,  G_k+1 = G_k + A_k W_k^-1 G_k A_k',  H_k+1 = H_k + A_k' H_k W_k^-1 A_k.
 * Each step squares the symplectic pencil, so H_k -> X with error O(rho^(2^(k+1))), rho the
 * closed-loop spectral radius, and A_k -> 0: the increments vanish, no floor of rounding noise.
 * G_k, H_k stay symmetric positive semi-definite, hence W_k is never singular (the eigenvalues of
 * G H are real and >= 0). The iterates are symmetrised each step.
 */
static arrest_err_t solve_named(const mat_t *a, const mat_t *b, const mat_t *q, const mat_t *r,
                                const arrest_dare_opts_t *opts, const names_t *nm, int checked,
                                mat_t *x, arrest_dare_report_t *rep)
{
    static const arrest_dare_opts_t defaults = ARREST_DARE_OPTS_INIT;
    const arrest_dare_opts_t *o = opts != NULL ? opts : &defaults;
    mat_t ak, g, h, w, x1, x2, t1, t2, rs, y, fgain;
    int piv[N], it, n;
    arrest_err_t err;
    double change = 0.0;

    report_clear(rep);
    mzero(x, 0, 0);
    if ((err = check_opts(o, &rep->fault)) != ARREST_OK) {
        return err;
    }
    if (!checked && (err = check_all(a, b, q, r, nm, o->skip_checks, &rep->fault)) != ARREST_OK) {
        return err;
    }
    n = a->rows;
    mzero(x, n, n);

    /* G_0 = B R^-1 B' */
    rs = *r;
    msym(&rs);
    mtrans(&y, b);
    if (spd_solve(&rs, &y) != 0) {
        fault_set(&rep->fault, ARREST_DARE_SINGULAR, nm->r, -1, -1, 0.0, 0.0);
        return ARREST_ERR_PARAM;
    }
    mmul(&g, b, &y);
    msym(&g);
    ak = *a;
    h = *q;
    msym(&h);

    for (it = 1; it <= o->max_iter; it++) {
        double hn;
        meye(&w, n);
        mmul(&t1, &g, &h);
        maxpy(&w, &w, 1.0, &t1);
        if (lu_factor(&w, piv) != 0) {
            rep->iterations = it;
            fault_set(&rep->fault, ARREST_DARE_SINGULAR, "I + G_k H_k", -1, -1, 0.0, 0.0);
            return ARREST_ERR_PARAM;
        }
        x1 = ak; /* W^-1 A_k */
        lu_apply(&w, piv, &x1);
        x2 = g; /* W^-1 G_k */
        lu_apply(&w, piv, &x2);

        mmul(&t1, &ak, &x2);   /* G += A_k W^-1 G_k A_k' */
        mmul_nt(&t2, &t1, &ak);
        maxpy(&g, &g, 1.0, &t2);
        msym(&g);

        mmul(&t1, &h, &x1);    /* H += A_k' H_k W^-1 A_k */
        mmul_tn(&t2, &ak, &t1);
        msym(&t2);
        maxpy(&h, &h, 1.0, &t2);

        mmul(&t1, &ak, &x1);   /* A_k+1 = A_k W^-1 A_k */
        ak = t1;

        rep->iterations = it;
        if (!mfinite(&h) || !mfinite(&g) || !mfinite(&ak)) {
            fault_set(&rep->fault, ARREST_DARE_NO_CONVERGENCE, nm->eq, it, -1, HUGE_VAL, 0.0);
            rep->change = HUGE_VAL;
            return ARREST_ERR_TIMEOUT;
        }
        hn = mfrob(&h);
        change = mfrob(&t2);
        change = hn > 0.0 ? change / hn : change;
        rep->change = change;
        if (change <= o->tol) {
            break;
        }
    }
    if (it > o->max_iter) {
        fault_set(&rep->fault, ARREST_DARE_NO_CONVERGENCE, nm->eq, o->max_iter, -1, change, 0.0);
        return ARREST_ERR_TIMEOUT;
    }
    rep->refinements = refine(a, b, q, &rs, &h, &rep->residual_sda, &rep->residual);
    if (gain_residual(a, b, q, &rs, &h, &fgain, &rep->residual, &rep->rho) != 0) {
        fault_set(&rep->fault, ARREST_DARE_SINGULAR, "B'XB + R", -1, -1, 0.0, 0.0);
        return ARREST_ERR_PARAM;
    }
    /* never hand out a matrix that does not solve the equation */
    if (!(rep->residual <= o->res_max)) {
        fault_set(&rep->fault, ARREST_DARE_INACCURATE, nm->eq, -1, -1, rep->residual, o->res_max);
        return ARREST_ERR_TIMEOUT;
    }
    if (!(rep->rho < 1.0)) {
        fault_set(&rep->fault, ARREST_DARE_NOT_STABILISING, nm->eq, -1, -1, rep->rho, 0.0);
        return ARREST_ERR_PARAM;
    }
    *x = h;
    return ARREST_OK;
}

arrest_err_t arrest_dare_mat_init(arrest_dare_mat_t *m, int rows, int cols)
{
    if (m == NULL) {
        return ARREST_ERR_NULL;
    }
    if (rows < 1 || rows > N || cols < 1 || cols > N) {
        mzero(m, 0, 0);
        return ARREST_ERR_RANGE;
    }
    mzero(m, rows, cols);
    return ARREST_OK;
}

arrest_err_t arrest_dare_check(const arrest_dare_mat_t *a, const arrest_dare_mat_t *b,
                               const arrest_dare_mat_t *q, const arrest_dare_mat_t *r,
                               arrest_dare_fault_t *fault)
{
    arrest_dare_fault_t local;
    arrest_dare_fault_t *f = fault != NULL ? fault : &local;
    fault_clear(f);
    if (a == NULL || b == NULL || q == NULL || r == NULL) {
        return ARREST_ERR_NULL;
    }
    return check_all(a, b, q, r, &generic_names, 0, f);
}

arrest_err_t arrest_dare_solve(const arrest_dare_mat_t *a, const arrest_dare_mat_t *b,
                               const arrest_dare_mat_t *q, const arrest_dare_mat_t *r,
                               const arrest_dare_opts_t *opts, arrest_dare_mat_t *x,
                               arrest_dare_report_t *rep)
{
    arrest_dare_report_t local;
    arrest_dare_report_t *rp = rep != NULL ? rep : &local;
    report_clear(rp);
    if (x == NULL) {
        return ARREST_ERR_NULL;
    }
    mzero(x, 0, 0);
    if (a == NULL || b == NULL || q == NULL || r == NULL) {
        return ARREST_ERR_NULL;
    }
    return solve_named(a, b, q, r, opts, &generic_names, 0, x, rp);
}

/* ------------------------------------------------------------------------------------------ */
/* LQG design                                                                                 */

static void lqg_zero(arrest_dare_lqg_t *out, int n, int m, int p)
{
    mzero(&out->x, n, n);
    mzero(&out->p, n, n);
    mzero(&out->k, n, p);
    mzero(&out->l, m, n);
}

arrest_err_t arrest_dare_lqg(const arrest_dare_lqg_problem_t *pb, const arrest_dare_opts_t *opts,
                             arrest_dare_lqg_t *out)
{
    static const arrest_dare_opts_t defaults = ARREST_DARE_OPTS_INIT;
    const arrest_dare_opts_t *o = opts != NULL ? opts : &defaults;
    arrest_dare_fault_t *f;
    mat_t at, ct, f_ctrl, s, y, t1, t2;
    arrest_err_t err;
    int n, m, p;

    if (out == NULL) {
        return ARREST_ERR_NULL;
    }
    f = &out->fault;
    lqg_zero(out, 0, 0, 0);
    report_clear(&out->control);
    report_clear(&out->filter);
    fault_clear(f);
    if (pb == NULL) {
        return ARREST_ERR_NULL;
    }
    if ((err = check_opts(o, f)) != ARREST_OK) {
        return err;
    }
    /* sizes of all seven matrices first, so that the transposes below are meaningful */
    if (!size_ok(&pb->a)) {
        fault_set(f, ARREST_DARE_BAD_SIZE, "A", 0, 0, (double)pb->a.rows, (double)pb->a.cols);
        return ARREST_ERR_RANGE;
    }
    n = pb->a.rows;
    if ((err = check_size(&pb->a, n, n, "A", f)) != ARREST_OK) {
        return err;
    }
    if (!size_ok(&pb->b) || !size_ok(&pb->c)) {
        const mat_t *bad = size_ok(&pb->b) ? &pb->c : &pb->b;
        fault_set(f, ARREST_DARE_BAD_SIZE, bad == &pb->b ? "B" : "C", 0, 0, (double)bad->rows,
                  (double)bad->cols);
        return ARREST_ERR_RANGE;
    }
    m = pb->b.cols;
    p = pb->c.rows;
    if ((err = check_size(&pb->b, n, m, "B", f)) != ARREST_OK ||
        (err = check_size(&pb->c, p, n, "C", f)) != ARREST_OK ||
        (err = check_size(&pb->q, n, n, "Q", f)) != ARREST_OK ||
        (err = check_size(&pb->h, m, m, "H", f)) != ARREST_OK ||
        (err = check_size(&pb->szz, n, n, "S_ZZ", f)) != ARREST_OK ||
        (err = check_size(&pb->sww, p, p, "S_WW", f)) != ARREST_OK) {
        return err;
    }
    lqg_zero(out, n, m, p);
    mtrans(&at, &pb->a);
    mtrans(&ct, &pb->c);

    /* every check of both problems before solving either */
    if ((err = check_all(&pb->a, &pb->b, &pb->q, &pb->h, &control_names, o->skip_checks, f)) !=
            ARREST_OK ||
        (err = check_all(&at, &ct, &pb->szz, &pb->sww, &filter_names, o->skip_checks, f)) !=
            ARREST_OK) {
        return err;
    }

    err = solve_named(&pb->a, &pb->b, &pb->q, &pb->h, o, &control_names, 1, &out->x,
                      &out->control);
    if (err != ARREST_OK) {
        *f = out->control.fault;
        lqg_zero(out, n, m, p);
        return err;
    }
    err = solve_named(&at, &ct, &pb->szz, &pb->sww, o, &filter_names, 1, &out->p, &out->filter);
    if (err != ARREST_OK) {
        *f = out->filter.fault;
        lqg_zero(out, n, m, p);
        return err;
    }

    /* L = (B'XB + H)^-1 B'XA */
    s = pb->h;
    msym(&s);
    if (gain_residual(&pb->a, &pb->b, &pb->q, &s, &out->x, &f_ctrl, &out->control.residual,
                      &out->control.rho) != 0) {
        fault_set(f, ARREST_DARE_SINGULAR, "B'XB + H", -1, -1, 0.0, 0.0);
        lqg_zero(out, n, m, p);
        return ARREST_ERR_PARAM;
    }
    out->l = f_ctrl;

    /* K = P C' (C P C' + S_WW)^-1 = (S^-1 C P)', S = C P C' + S_WW (P and S symmetric) */
    mmul(&y, &pb->c, &out->p);     /* C P */
    mmul_nt(&s, &y, &pb->c);       /* C P C' */
    maxpy(&s, &s, 1.0, &pb->sww);
    msym(&s);
    if (spd_solve(&s, &y) != 0) {
        fault_set(f, ARREST_DARE_SINGULAR, "C P C' + S_WW", -1, -1, 0.0, 0.0);
        lqg_zero(out, n, m, p);
        return ARREST_ERR_PARAM;
    }
    mtrans(&out->k, &y);

    /* filter error dynamics e+[n+1] = (I - KC) A e+[n] + ... */
    mmul(&t1, &out->k, &pb->c);
    meye(&t2, n);
    maxpy(&t2, &t2, -1.0, &t1);
    mmul(&t1, &t2, &pb->a);
    if (arrest_dare_spectral_radius(&t1, &out->filter.rho) != ARREST_OK) {
        fault_set(f, ARREST_DARE_EIG_FAILED, "(I - KC)A", -1, -1, 0.0, 0.0);
        lqg_zero(out, n, m, p);
        return ARREST_ERR_TIMEOUT;
    }
    if (!(out->filter.rho < 1.0)) {
        fault_set(f, ARREST_DARE_NOT_STABILISING, "filter DARE", -1, -1, out->filter.rho, 0.0);
        lqg_zero(out, n, m, p);
        return ARREST_ERR_PARAM;
    }
    return ARREST_OK;
}

/* ------------------------------------------------------------------------------------------ */
/* The ARREST model                                                                           */

static const arrest_dare_design_t designs[] = {
    /* Section VII (emulation): dt = 1 s, v_L^max = 1 m/s, v_F^max = 1.8 v_L^max */
    { "emulation", 1.0, 1.0, 1.8 },
    /* Section VIII (TrackBot prototype): the chassis moves 4 s per decision, v_F^max = 0.10 m/s,
     * and the Leader is kept 1.8 times slower than the TrackBot */
    { "prototype", 4.0, 0.10 / 1.8, 0.10 },
};

#define N_DESIGNS ((int)(sizeof designs / sizeof designs[0]))

const arrest_dare_design_t *arrest_dare_design_get(int i)
{
    if (i < 0 || i >= N_DESIGNS) {
        return NULL;
    }
    return &designs[i];
}

arrest_err_t arrest_dare_design_find(const char *name, arrest_dare_design_t *out)
{
    int i;
    if (out == NULL) {
        return ARREST_ERR_NULL;
    }
    out->name = "";
    out->dt_s = 0.0;
    out->vl_max_mps = 0.0;
    out->vf_max_mps = 0.0;
    if (name == NULL) {
        return ARREST_ERR_NULL;
    }
    for (i = 0; i < N_DESIGNS; i++) {
        if (strcmp(name, designs[i].name) == 0) {
            *out = designs[i];
            return ARREST_OK;
        }
    }
    return ARREST_ERR_RANGE;
}

static void problem_zero(arrest_dare_lqg_problem_t *pb, int n)
{
    mzero(&pb->a, n, n);
    mzero(&pb->b, n, n);
    mzero(&pb->c, n, n);
    mzero(&pb->q, n, n);
    mzero(&pb->h, n, n);
    mzero(&pb->szz, n, n);
    mzero(&pb->sww, n, n);
}

static int positive(double x)
{
    return x > 0.0 && isfin(x);
}

arrest_err_t arrest_dare_arrest_problem(arrest_dare_strategy_t strategy, double dt, double vl,
                                        double vf, arrest_dare_lqg_problem_t *pb,
                                        arrest_dare_fault_t *fault)
{
    arrest_dare_fault_t local;
    arrest_dare_fault_t *f = fault != NULL ? fault : &local;
    fault_clear(f);
    if (pb == NULL) {
        return ARREST_ERR_NULL;
    }
    problem_zero(pb, 3);
    if (strategy != ARREST_DARE_OPTIMISTIC && strategy != ARREST_DARE_PRAGMATIC) {
        fault_set(f, ARREST_DARE_BAD_PARAM, "strategy", -1, -1, (double)strategy, 0.0);
        return ARREST_ERR_PARAM;
    }
    if (!positive(dt)) {
        fault_set(f, ARREST_DARE_BAD_PARAM, "dt", -1, -1, dt, 0.0);
        return ARREST_ERR_PARAM;
    }
    if (!positive(vl)) {
        fault_set(f, ARREST_DARE_BAD_PARAM, "v_L^max", -1, -1, vl, 0.0);
        return ARREST_ERR_PARAM;
    }
    if (!positive(vf)) {
        fault_set(f, ARREST_DARE_BAD_PARAM, "v_F^max", -1, -1, vf, 0.0);
        return ARREST_ERR_PARAM;
    }
    /* eq. (15): det of the upper 2x2 block of the Pragmatic S_WW is vf^2 - vl^2 */
    if (strategy == ARREST_DARE_PRAGMATIC && !(vf > vl)) {
        fault_set(f, ARREST_DARE_PRAGMATIC_SWW, "S_WW", -1, -1, vf, vl);
        return ARREST_ERR_PARAM;
    }
    /* eq. (5): state (d, v_rel, theta); d[n+1] = d - dt v_rel - dt u2, theta[n+1] = theta - u3 */
    pb->a.v[0][0] = 1.0;
    pb->a.v[0][1] = -dt;
    pb->a.v[1][1] = 1.0;
    pb->a.v[2][2] = 1.0;
    pb->b.v[0][1] = -dt;
    pb->b.v[1][1] = 1.0;
    pb->b.v[2][2] = -1.0;
    meye(&pb->c, 3);
    /* eq. (14) with Q_d = 10 v_L^max, Q_v = 0.1, Q_theta = 1; H = I (Section VI-B-1) */
    pb->q.v[0][0] = 10.0 * vl;
    pb->q.v[1][1] = 0.1;
    pb->q.v[2][2] = 1.0;
    meye(&pb->h, 3);
    /* Section VI-B-2: S_ZZ = I, S_WW of eq. (15) */
    meye(&pb->szz, 3);
    if (strategy == ARREST_DARE_OPTIMISTIC) {
        pb->sww.v[0][0] = 4.0;
        pb->sww.v[1][1] = 2.0;
        pb->sww.v[2][2] = 1.0;
    } else {
        pb->sww.v[0][0] = 1.0;
        pb->sww.v[0][1] = vl;
        pb->sww.v[1][0] = vl;
        pb->sww.v[1][1] = vf * vf;
        pb->sww.v[2][2] = 0.1;
    }
    return ARREST_OK;
}

arrest_err_t arrest_dare_arrest_gains(arrest_dare_strategy_t strategy, double dt, double vl,
                                      double vf, double k[3][3], double l[3][3],
                                      arrest_dare_lqg_t *design)
{
    arrest_dare_lqg_problem_t pb;
    arrest_dare_lqg_t local;
    arrest_dare_lqg_t *d = design != NULL ? design : &local;
    arrest_err_t err;
    int i, j;

    if (k != NULL && l != NULL) {
        for (i = 0; i < 3; i++) {
            for (j = 0; j < 3; j++) {
                k[i][j] = 0.0;
                l[i][j] = 0.0;
            }
        }
    }
    lqg_zero(d, 0, 0, 0);
    report_clear(&d->control);
    report_clear(&d->filter);
    fault_clear(&d->fault);
    if (k == NULL || l == NULL) {
        return ARREST_ERR_NULL;
    }
    err = arrest_dare_arrest_problem(strategy, dt, vl, vf, &pb, &d->fault);
    if (err != ARREST_OK) {
        return err;
    }
    err = arrest_dare_lqg(&pb, NULL, d);
    if (err != ARREST_OK) {
        return err;
    }
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            k[i][j] = d->k.v[i][j];
            l[i][j] = d->l.v[i][j];
        }
    }
    return ARREST_OK;
}

/* ------------------------------------------------------------------------------------------ */
/* Messages, without stdio                                                                    */

const char *arrest_dare_reason_str(arrest_dare_reason_t reason)
{
    switch (reason) {
    case ARREST_DARE_OK:
        return "no fault";
    case ARREST_DARE_BAD_SIZE:
        return "wrong size";
    case ARREST_DARE_BAD_PARAM:
        return "invalid parameter";
    case ARREST_DARE_NONFINITE:
        return "not finite";
    case ARREST_DARE_ASYMMETRIC:
        return "not symmetric";
    case ARREST_DARE_NOT_PSD:
        return "not positive semi-definite";
    case ARREST_DARE_NOT_PD:
        return "not positive definite";
    case ARREST_DARE_PRAGMATIC_SWW:
        return "pragmatic S_WW indefinite (v_F^max <= v_L^max)";
    case ARREST_DARE_NOT_STABILISABLE:
        return "not stabilisable";
    case ARREST_DARE_NOT_DETECTABLE:
        return "not detectable";
    case ARREST_DARE_NO_CONVERGENCE:
        return "no convergence";
    case ARREST_DARE_NOT_STABILISING:
        return "solution not stabilising";
    case ARREST_DARE_INACCURATE:
        return "solution inaccurate (ill-conditioned)";
    case ARREST_DARE_SINGULAR:
        return "numerically singular";
    case ARREST_DARE_EIG_FAILED:
        return "eigenvalue iteration failed";
    default:
        return "unknown reason";
    }
}
