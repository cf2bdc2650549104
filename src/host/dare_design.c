/*
 * The ARREST model: shipped designs, the Section IV-A/VI-B problem, the gains; fault reason names.
 *
 * Part of the offline Riccati solver (arrest/dare.h; method and tolerances: docs/gains.md).
 * Host only (never linked into firmware). Double precision throughout, whatever arrest_real_t
 * is. No heap, no stdio.
 */
#include "dare_priv.h"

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
    dare_mzero(&pb->a, n, n);
    dare_mzero(&pb->b, n, n);
    dare_mzero(&pb->c, n, n);
    dare_mzero(&pb->q, n, n);
    dare_mzero(&pb->h, n, n);
    dare_mzero(&pb->szz, n, n);
    dare_mzero(&pb->sww, n, n);
}

int dare_positive(double x)
{
    return x > 0.0 && dare_isfin(x);
}

arrest_err_t arrest_dare_arrest_problem(arrest_dare_strategy_t strategy, double dt, double vl,
                                        double vf, arrest_dare_lqg_problem_t *pb,
                                        arrest_dare_fault_t *fault)
{
    arrest_dare_fault_t local;
    arrest_dare_fault_t *f = dare_fault_use(fault, &local);
    if (pb == NULL) {
        return ARREST_ERR_NULL;
    }
    problem_zero(pb, 3);
    if (strategy != ARREST_DARE_OPTIMISTIC && strategy != ARREST_DARE_PRAGMATIC) {
        dare_fault_set(f, ARREST_DARE_BAD_PARAM, "strategy", -1, -1, (double)strategy, 0.0);
        return ARREST_ERR_PARAM;
    }
    if (!dare_positive(dt)) {
        dare_fault_set(f, ARREST_DARE_BAD_PARAM, "dt", -1, -1, dt, 0.0);
        return ARREST_ERR_PARAM;
    }
    if (!dare_positive(vl)) {
        dare_fault_set(f, ARREST_DARE_BAD_PARAM, "v_L^max", -1, -1, vl, 0.0);
        return ARREST_ERR_PARAM;
    }
    if (!dare_positive(vf)) {
        dare_fault_set(f, ARREST_DARE_BAD_PARAM, "v_F^max", -1, -1, vf, 0.0);
        return ARREST_ERR_PARAM;
    }
    /* eq. (15): det of the upper 2x2 block of the Pragmatic S_WW is vf^2 - vl^2 */
    if (strategy == ARREST_DARE_PRAGMATIC && !(vf > vl)) {
        dare_fault_set(f, ARREST_DARE_PRAGMATIC_SWW, "S_WW", -1, -1, vf, vl);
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
    dare_meye(&pb->c, 3);
    /* eq. (14) with Q_d = 10 v_L^max, Q_v = 0.1, Q_theta = 1; H = I (Section VI-B-1) */
    pb->q.v[0][0] = 10.0 * vl;
    pb->q.v[1][1] = 0.1;
    pb->q.v[2][2] = 1.0;
    dare_meye(&pb->h, 3);
    /* Section VI-B-2: S_ZZ = I, S_WW of eq. (15) */
    dare_meye(&pb->szz, 3);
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
    dare_lqg_zero(d, 0, 0, 0);
    dare_report_clear(&d->control);
    dare_report_clear(&d->filter);
    dare_fault_clear(&d->fault);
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
/* Names of the fault reasons                                                                  */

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
