/*
 * The DARE solver (structure-preserving doubling, refinement, residuals) and the LQG design.
 *
 * Part of the offline Riccati solver (arrest/dare.h; method and tolerances: docs/gains.md).
 * Host only (never linked into firmware). Double precision throughout, whatever arrest_real_t
 * is. No heap, no stdio.
 */
#include "dare_priv.h"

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
    dare_mmul(&xa, x, a);
    dare_mmul(&xb, x, b);
    dare_mmul_tn(f, b, &xa);          /* B'XA */
    dare_mmul_tn(&s, b, &xb);         /* B'XB */
    dare_maxpy(&s, &s, 1.0, r);       /* + R */
    dare_msym(&s);
    dare_mmul_tn(&axa, a, &xa);       /* A'XA */
    if (dare_spd_solve(&s, f) != 0) { /* F = S^-1 B'XA */
        return -1;
    }
    dare_mmul_tn(&t, &xa, b);         /* A'XB */
    dare_mmul(cl, &t, f);             /* A'XB S^-1 B'XA */
    dare_maxpy(res, &axa, -1.0, cl);
    dare_maxpy(res, res, 1.0, q);
    dare_maxpy(res, res, -1.0, x);
    dare_msym(res);
    den = fmax(dare_mfrob(x), dare_mfrob(q));
    *rel = dare_mfrob(res) / (den > 0.0 ? den : 1.0);
    dare_mmul(&t, b, f);
    dare_maxpy(cl, a, -1.0, &t);
    return dare_mfinite(res) ? 0 : -1;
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
        dare_mmul(&t1, d, &mk);
        dare_mmul_tn(&t2, &mk, &t1);
        dare_msym(&t2);
        dare_maxpy(d, d, 1.0, &t2);
        inc = dare_mfrob(&t2);
        tot = dare_mfrob(d);
        if (!dare_mfinite(d)) {
            return -1;
        }
        if (inc <= DBL_EPSILON * tot || inc == 0.0) {
            return 0;
        }
        dare_mmul(&t1, &mk, &mk);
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
        dare_maxpy(&xn, x, 1.0, &d);
        dare_msym(&xn);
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

void dare_report_clear(arrest_dare_report_t *rep)
{
    dare_fault_clear(&rep->fault);
    rep->iterations = 0;
    rep->refinements = 0;
    rep->residual_sda = 0.0;
    rep->change = 0.0;
    rep->residual = 0.0;
    rep->rho = 0.0;
}

arrest_dare_report_t *dare_report_use(arrest_dare_report_t *rep, arrest_dare_report_t *local)
{
    arrest_dare_report_t *r = rep != NULL ? rep : local;
    dare_report_clear(r);
    return r;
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

    dare_report_clear(rep);
    dare_mzero(x, 0, 0);
    if ((err = dare_check_opts(o, &rep->fault)) != ARREST_OK) {
        return err;
    }
    if (!checked &&
        (err = dare_check_all(a, b, q, r, nm, o->skip_checks, &rep->fault)) != ARREST_OK) {
        return err;
    }
    n = a->rows;
    dare_mzero(x, n, n);

    /* G_0 = B R^-1 B' */
    rs = *r;
    dare_msym(&rs);
    dare_mtrans(&y, b);
    if (dare_spd_solve(&rs, &y) != 0) {
        dare_fault_set(&rep->fault, ARREST_DARE_SINGULAR, nm->r, -1, -1, 0.0, 0.0);
        return ARREST_ERR_PARAM;
    }
    dare_mmul(&g, b, &y);
    dare_msym(&g);
    ak = *a;
    h = *q;
    dare_msym(&h);

    for (it = 1; it <= o->max_iter; it++) {
        double hn;
        dare_meye(&w, n);
        dare_mmul(&t1, &g, &h);
        dare_maxpy(&w, &w, 1.0, &t1);
        if (dare_lu_factor(&w, piv) != 0) {
            rep->iterations = it;
            dare_fault_set(&rep->fault, ARREST_DARE_SINGULAR, "I + G_k H_k", -1, -1, 0.0, 0.0);
            return ARREST_ERR_PARAM;
        }
        x1 = ak; /* W^-1 A_k */
        dare_lu_apply(&w, piv, &x1);
        x2 = g; /* W^-1 G_k */
        dare_lu_apply(&w, piv, &x2);

        dare_mmul(&t1, &ak, &x2);   /* G += A_k W^-1 G_k A_k' */
        dare_mmul_nt(&t2, &t1, &ak);
        dare_maxpy(&g, &g, 1.0, &t2);
        dare_msym(&g);

        dare_mmul(&t1, &h, &x1);    /* H += A_k' H_k W^-1 A_k */
        dare_mmul_tn(&t2, &ak, &t1);
        dare_msym(&t2);
        dare_maxpy(&h, &h, 1.0, &t2);

        dare_mmul(&t1, &ak, &x1);   /* A_k+1 = A_k W^-1 A_k */
        ak = t1;

        rep->iterations = it;
        if (!dare_mfinite(&h) || !dare_mfinite(&g) || !dare_mfinite(&ak)) {
            dare_fault_set(&rep->fault, ARREST_DARE_NO_CONVERGENCE, nm->eq, it, -1, HUGE_VAL, 0.0);
            rep->change = HUGE_VAL;
            return ARREST_ERR_TIMEOUT;
        }
        hn = dare_mfrob(&h);
        change = dare_mfrob(&t2);
        change = hn > 0.0 ? change / hn : change;
        rep->change = change;
        if (change <= o->tol) {
            break;
        }
    }
    if (it > o->max_iter) {
        dare_fault_set(&rep->fault, ARREST_DARE_NO_CONVERGENCE, nm->eq, o->max_iter, -1, change,
                       0.0);
        return ARREST_ERR_TIMEOUT;
    }
    rep->refinements = refine(a, b, q, &rs, &h, &rep->residual_sda, &rep->residual);
    if (gain_residual(a, b, q, &rs, &h, &fgain, &rep->residual, &rep->rho) != 0) {
        dare_fault_set(&rep->fault, ARREST_DARE_SINGULAR, "B'XB + R", -1, -1, 0.0, 0.0);
        return ARREST_ERR_PARAM;
    }
    /* never hand out a matrix that does not solve the equation */
    if (!(rep->residual <= o->res_max)) {
        dare_fault_set(&rep->fault, ARREST_DARE_INACCURATE, nm->eq, -1, -1, rep->residual,
                       o->res_max);
        return ARREST_ERR_TIMEOUT;
    }
    if (!(rep->rho < 1.0)) {
        dare_fault_set(&rep->fault, ARREST_DARE_NOT_STABILISING, nm->eq, -1, -1, rep->rho, 0.0);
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
        dare_mzero(m, 0, 0);
        return ARREST_ERR_RANGE;
    }
    dare_mzero(m, rows, cols);
    return ARREST_OK;
}

arrest_err_t arrest_dare_check(const arrest_dare_mat_t *a, const arrest_dare_mat_t *b,
                               const arrest_dare_mat_t *q, const arrest_dare_mat_t *r,
                               arrest_dare_fault_t *fault)
{
    arrest_dare_fault_t local;
    arrest_dare_fault_t *f = dare_fault_use(fault, &local);
    if (a == NULL || b == NULL || q == NULL || r == NULL) {
        return ARREST_ERR_NULL;
    }
    return dare_check_all(a, b, q, r, &generic_names, 0, f);
}

arrest_err_t arrest_dare_solve(const arrest_dare_mat_t *a, const arrest_dare_mat_t *b,
                               const arrest_dare_mat_t *q, const arrest_dare_mat_t *r,
                               const arrest_dare_opts_t *opts, arrest_dare_mat_t *x,
                               arrest_dare_report_t *rep)
{
    arrest_dare_report_t local;
    arrest_dare_report_t *rp = dare_report_use(rep, &local);
    if (x == NULL) {
        return ARREST_ERR_NULL;
    }
    dare_mzero(x, 0, 0);
    if (a == NULL || b == NULL || q == NULL || r == NULL) {
        return ARREST_ERR_NULL;
    }
    return solve_named(a, b, q, r, opts, &generic_names, 0, x, rp);
}

/* ------------------------------------------------------------------------------------------ */
/* LQG design                                                                                 */

void dare_lqg_zero(arrest_dare_lqg_t *out, int n, int m, int p)
{
    dare_mzero(&out->x, n, n);
    dare_mzero(&out->p, n, n);
    dare_mzero(&out->k, n, p);
    dare_mzero(&out->l, m, n);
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
    dare_lqg_zero(out, 0, 0, 0);
    dare_report_clear(&out->control);
    dare_report_clear(&out->filter);
    dare_fault_clear(f);
    if (pb == NULL) {
        return ARREST_ERR_NULL;
    }
    if ((err = dare_check_opts(o, f)) != ARREST_OK) {
        return err;
    }
    /* sizes of all seven matrices first, so that the transposes below are meaningful */
    if (!dare_size_ok(&pb->a)) {
        dare_fault_set(f, ARREST_DARE_BAD_SIZE, "A", 0, 0, (double)pb->a.rows, (double)pb->a.cols);
        return ARREST_ERR_RANGE;
    }
    n = pb->a.rows;
    if ((err = dare_check_size(&pb->a, n, n, "A", f)) != ARREST_OK) {
        return err;
    }
    if (!dare_size_ok(&pb->b) || !dare_size_ok(&pb->c)) {
        const mat_t *bad = dare_size_ok(&pb->b) ? &pb->c : &pb->b;
        dare_fault_set(f, ARREST_DARE_BAD_SIZE, bad == &pb->b ? "B" : "C", 0, 0, (double)bad->rows,
                  (double)bad->cols);
        return ARREST_ERR_RANGE;
    }
    m = pb->b.cols;
    p = pb->c.rows;
    if ((err = dare_check_size(&pb->b, n, m, "B", f)) != ARREST_OK ||
        (err = dare_check_size(&pb->c, p, n, "C", f)) != ARREST_OK ||
        (err = dare_check_size(&pb->q, n, n, "Q", f)) != ARREST_OK ||
        (err = dare_check_size(&pb->h, m, m, "H", f)) != ARREST_OK ||
        (err = dare_check_size(&pb->szz, n, n, "S_ZZ", f)) != ARREST_OK ||
        (err = dare_check_size(&pb->sww, p, p, "S_WW", f)) != ARREST_OK) {
        return err;
    }
    dare_lqg_zero(out, n, m, p);
    dare_mtrans(&at, &pb->a);
    dare_mtrans(&ct, &pb->c);

    /* every check of both problems before solving either */
    if ((err = dare_check_all(&pb->a, &pb->b, &pb->q, &pb->h, &control_names, o->skip_checks, f)) !=
            ARREST_OK ||
        (err = dare_check_all(&at, &ct, &pb->szz, &pb->sww, &filter_names, o->skip_checks, f)) !=
            ARREST_OK) {
        return err;
    }

    err = solve_named(&pb->a, &pb->b, &pb->q, &pb->h, o, &control_names, 1, &out->x,
                      &out->control);
    if (err != ARREST_OK) {
        *f = out->control.fault;
        dare_lqg_zero(out, n, m, p);
        return err;
    }
    err = solve_named(&at, &ct, &pb->szz, &pb->sww, o, &filter_names, 1, &out->p, &out->filter);
    if (err != ARREST_OK) {
        *f = out->filter.fault;
        dare_lqg_zero(out, n, m, p);
        return err;
    }

    /* L = (B'XB + H)^-1 B'XA */
    s = pb->h;
    dare_msym(&s);
    if (gain_residual(&pb->a, &pb->b, &pb->q, &s, &out->x, &f_ctrl, &out->control.residual,
                      &out->control.rho) != 0) {
        dare_fault_set(f, ARREST_DARE_SINGULAR, "B'XB + H", -1, -1, 0.0, 0.0);
        dare_lqg_zero(out, n, m, p);
        return ARREST_ERR_PARAM;
    }
    out->l = f_ctrl;

    /* K = P C' (C P C' + S_WW)^-1 = (S^-1 C P)', S = C P C' + S_WW (P and S symmetric) */
    dare_mmul(&y, &pb->c, &out->p);     /* C P */
    dare_mmul_nt(&s, &y, &pb->c);       /* C P C' */
    dare_maxpy(&s, &s, 1.0, &pb->sww);
    dare_msym(&s);
    if (dare_spd_solve(&s, &y) != 0) {
        dare_fault_set(f, ARREST_DARE_SINGULAR, "C P C' + S_WW", -1, -1, 0.0, 0.0);
        dare_lqg_zero(out, n, m, p);
        return ARREST_ERR_PARAM;
    }
    dare_mtrans(&out->k, &y);

    /* filter error dynamics e+[n+1] = (I - KC) A e+[n] + ... */
    dare_mmul(&t1, &out->k, &pb->c);
    dare_meye(&t2, n);
    dare_maxpy(&t2, &t2, -1.0, &t1);
    dare_mmul(&t1, &t2, &pb->a);
    if (arrest_dare_spectral_radius(&t1, &out->filter.rho) != ARREST_OK) {
        dare_fault_set(f, ARREST_DARE_EIG_FAILED, "(I - KC)A", -1, -1, 0.0, 0.0);
        dare_lqg_zero(out, n, m, p);
        return ARREST_ERR_TIMEOUT;
    }
    if (!(out->filter.rho < 1.0)) {
        dare_fault_set(f, ARREST_DARE_NOT_STABILISING, "filter DARE", -1, -1, out->filter.rho, 0.0);
        dare_lqg_zero(out, n, m, p);
        return ARREST_ERR_PARAM;
    }
    return ARREST_OK;
}
