/*
 * Eigenvalues: symmetric (Jacobi) and general (Hessenberg QR), the spectral radius.
 *
 * Part of the offline Riccati solver (arrest/dare.h; method and tolerances: docs/gains.md).
 * Host only (never linked into firmware). Double precision throughout, whatever arrest_real_t
 * is. No heap, no stdio.
 */
#include "dare_priv.h"

/* ------------------------------------------------------------------------------------------ */
/* Eigenvalues                                                                                */

/* Eigenvalues of a symmetric matrix by cyclic Jacobi rotations: slow in general, but for n <= 8
 * it is simple, always converges and is accurate to a few ulps of ||M||. Returns -1 if 60 sweeps
 * do not suffice (never observed: convergence is quadratic). */
int dare_eig_sym(const mat_t *m, double w[N])
{
    mat_t a = *m;
    int n = m->rows, sweep, p, q, r;
    for (p = 0; p < N; p++) {
        w[p] = 0.0;
    }
    dare_msym(&a);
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

/* Householder reduction to upper Hessenberg form (a similarity: eigenvalues unchanged). */
static void hessenberg(double t[N][N], int n)
{
    int i, j, k;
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
}

/* One shifted QR step on the active block [lo, hi] of the Hessenberg matrix: a Wilkinson shift
 * (an exceptional one every 10 steps without deflation), H - mu I = QR by Givens rotations, then
 * RQ + mu I. */
static void qr_step(double complex h[N][N], int lo, int hi, int its)
{
    double complex mu;
    double complex cs_s[N];
    double cs_c[N];
    int i, j, k;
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

arrest_err_t arrest_dare_eig(const arrest_dare_mat_t *m, double re[ARREST_DARE_MAX],
                             double im[ARREST_DARE_MAX])
{
    double t[N][N];
    double complex h[N][N];
    double hnorm = 0.0;
    int n, i, j, hi, its;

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
    if (!dare_mfinite(m)) {
        return ARREST_ERR_NONFINITE;
    }
    for (i = 0; i < n; i++) {
        for (j = 0; j < n; j++) {
            t[i][j] = m->v[i][j];
        }
    }
    hessenberg(t, n);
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
        qr_step(h, lo, hi, its);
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
