/*
 * Unit tests of the dare module (src/host/dare_*.c): the offline Riccati solver behind arrest-gains.
 *
 * Tolerances (stated once, used throughout):
 *   - against scipy (test/vectors/dare_*.txt, /usr/bin/python3 test/vectors/gen_dare_vectors.py):
 *     every element within 1e-9 relative, |got - ref| <= 1e-9 * max(|ref|, 1e-6 * max|REF|)
 *     (the floor only matters for elements a million times smaller than the matrix's largest);
 *   - closed forms (scalar DARE, golden ratio): 1e-13 relative;
 *   - relative residuals of well-conditioned problems: <= 1e-12.
 * Run from the repository root (the vectors are read from test/vectors/).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "arrest/dare.h"
#include "dare_text.h"
#if defined(ARREST_GAINS_PROTOTYPE)
#include "../src/cast/gains_prototype.h"
#else
#include "../src/cast/gains_emulation.h"
#endif

#define VEC_ARREST "test/vectors/dare_arrest.txt"
#define VEC_RANDOM "test/vectors/dare_random.txt"

#define RTOL_REF 1e-9
#define RTOL_CLOSED 1e-13
#define RES_MAX 1e-12

static const double golden = 1.6180339887498948482; /* (1 + sqrt 5) / 2 */

/* ---------------------------------------------------------------------------------------- */
/* Reading the vector files                                                                 */

#define MAX_CASES 16
#define MAX_ITEMS 12

typedef struct {
    char name[16];
    arrest_dare_mat_t m; /* scalars are 1 x 1 */
} item_t;

typedef struct {
    char words[8][32]; /* the words after "case" */
    int nwords;
    item_t item[MAX_ITEMS];
    int nitem;
} vcase_t;

static int load_cases(const char *path, vcase_t *cases, int max)
{
    char line[8192];
    int nc = 0, lineno = 0;
    vcase_t *cur = NULL;
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        fail_msg("cannot open %s (run the tests from the repository root)", path);
    }
    while (fgets(line, sizeof line, f) != NULL) {
        char *tok, *save = NULL;
        lineno++;
        if (line[0] == '#' || line[0] == '\n') {
            continue;
        }
        tok = strtok_r(line, " \n", &save);
        if (tok == NULL) {
            continue;
        }
        if (strcmp(tok, "case") == 0) {
            assert_true(nc < max);
            cur = &cases[nc++];
            memset(cur, 0, sizeof *cur);
            while ((tok = strtok_r(NULL, " \n", &save)) != NULL && cur->nwords < 8) {
                snprintf(cur->words[cur->nwords++], sizeof cur->words[0], "%s", tok);
            }
        } else if (strcmp(tok, "end") == 0) {
            cur = NULL;
        } else {
            item_t *it;
            char *t1, *t2;
            if (cur == NULL || cur->nitem >= MAX_ITEMS) {
                fail_msg("%s:%d: item outside a case", path, lineno);
            }
            it = &cur->item[cur->nitem++];
            snprintf(it->name, sizeof it->name, "%s", tok);
            t1 = strtok_r(NULL, " \n", &save);
            t2 = strtok_r(NULL, " \n", &save);
            assert_non_null(t1);
            if (t2 == NULL) { /* scalar */
                assert_int_equal(arrest_dare_mat_init(&it->m, 1, 1), ARREST_OK);
                it->m.v[0][0] = strtod(t1, NULL);
            } else {
                int r = atoi(t1), c = atoi(t2), i, j;
                assert_int_equal(arrest_dare_mat_init(&it->m, r, c), ARREST_OK);
                for (i = 0; i < r; i++) {
                    for (j = 0; j < c; j++) {
                        tok = strtok_r(NULL, " \n", &save);
                        if (tok == NULL) {
                            fail_msg("%s:%d: %s has too few elements", path, lineno, it->name);
                        }
                        it->m.v[i][j] = strtod(tok, NULL);
                    }
                }
            }
        }
    }
    fclose(f);
    return nc;
}

static const arrest_dare_mat_t *item(const vcase_t *c, const char *name)
{
    int i;
    for (i = 0; i < c->nitem; i++) {
        if (strcmp(c->item[i].name, name) == 0) {
            return &c->item[i].m;
        }
    }
    fail_msg("case %s: no item %s", c->words[0], name);
    return NULL;
}

/* ---------------------------------------------------------------------------------------- */
/* Helpers                                                                                  */

static void close_mat(const char *what, const arrest_dare_mat_t *got, const arrest_dare_mat_t *ref,
                      double rtol)
{
    double big = 0.0;
    int i, j;
    assert_int_equal(got->rows, ref->rows);
    assert_int_equal(got->cols, ref->cols);
    for (i = 0; i < ref->rows; i++) {
        for (j = 0; j < ref->cols; j++) {
            big = fmax(big, fabs(ref->v[i][j]));
        }
    }
    for (i = 0; i < ref->rows; i++) {
        for (j = 0; j < ref->cols; j++) {
            double tol = rtol * fmax(fabs(ref->v[i][j]), 1e-6 * big);
            double d = fabs(got->v[i][j] - ref->v[i][j]);
            if (!(d <= tol)) {
                fail_msg("%s(%d,%d) = %.17g, reference %.17g: |diff| %.3g > %.3g", what, i + 1,
                         j + 1, got->v[i][j], ref->v[i][j], d, tol);
            }
        }
    }
}

static void close_rel(const char *what, double got, double ref, double rtol)
{
    if (!(fabs(got - ref) <= rtol * fabs(ref))) {
        fail_msg("%s = %.17g, expected %.17g (relative %.3g > %.3g)", what, got, ref,
                 fabs(got - ref) / fabs(ref), rtol);
    }
}

static void set_mat(arrest_dare_mat_t *m, int r, int c, const double *vals)
{
    int i, j;
    assert_int_equal(arrest_dare_mat_init(m, r, c), ARREST_OK);
    for (i = 0; i < r; i++) {
        for (j = 0; j < c; j++) {
            m->v[i][j] = vals[i * c + j];
        }
    }
}

static void scalar(arrest_dare_mat_t *m, double v)
{
    set_mat(m, 1, 1, &v);
}

static arrest_dare_strategy_t strategy_of(const char *s)
{
    if (strcmp(s, "optimistic") == 0) {
        return ARREST_DARE_OPTIMISTIC;
    }
    assert_string_equal(s, "pragmatic");
    return ARREST_DARE_PRAGMATIC;
}

static void emulation_problem(arrest_dare_lqg_problem_t *pb, arrest_dare_strategy_t s)
{
    assert_int_equal(arrest_dare_arrest_problem(s, 1.0, 1.0, 1.8, pb, NULL), ARREST_OK);
}

static void expect_fault(const arrest_dare_lqg_problem_t *pb, arrest_err_t err,
                         arrest_dare_reason_t why, const char *what)
{
    arrest_dare_lqg_t d;
    char msg[200];
    arrest_err_t got = arrest_dare_lqg(pb, NULL, &d);
    assert_true(dare_fault_text(&d.fault, msg, sizeof msg) > 0);
    if (got != err || d.fault.reason != why || strcmp(d.fault.what, what) != 0) {
        fail_msg("expected %d/%s/%s, got %d/%s/%s: %s", err, arrest_dare_reason_str(why), what,
                 got, arrest_dare_reason_str(d.fault.reason), d.fault.what, msg);
    }
    /* outputs in a defined state: zero gains of the problem's sizes (0 x 0 if those are bad) */
    assert_int_equal(d.k.rows, err == ARREST_ERR_RANGE ? 0 : pb->a.rows);
    assert_true(d.k.v[0][0] == 0.0 && d.l.v[1][1] == 0.0 && d.x.v[0][0] == 0.0);
}

/* ---------------------------------------------------------------------------------------- */
/* Against scipy                                                                            */

static void test_vectors_arrest(void **state)
{
    vcase_t cases[MAX_CASES];
    int nc = load_cases(VEC_ARREST, cases, MAX_CASES), i;
    (void)state;
    assert_int_equal(nc, 4); /* two designs x two strategies */
    for (i = 0; i < nc; i++) {
        const vcase_t *c = &cases[i];
        double dt = strtod(c->words[2], NULL), vl = strtod(c->words[3], NULL);
        double vf = strtod(c->words[4], NULL);
        double k[3][3], l[3][3];
        arrest_dare_lqg_t d;
        arrest_dare_design_t des;
        char what[64];
        int r, col;

        /* the shipped design is exactly the one the reference was computed for */
        assert_int_equal(arrest_dare_design_find(c->words[0], &des), ARREST_OK);
        assert_true(des.dt_s == dt && des.vl_max_mps == vl && des.vf_max_mps == vf);

        assert_int_equal(arrest_dare_arrest_gains(strategy_of(c->words[1]), dt, vl, vf, k, l, &d),
                         ARREST_OK);
        snprintf(what, sizeof what, "%s/%s K", c->words[0], c->words[1]);
        close_mat(what, &d.k, item(c, "K"), RTOL_REF);
        snprintf(what, sizeof what, "%s/%s L", c->words[0], c->words[1]);
        close_mat(what, &d.l, item(c, "L"), RTOL_REF);
        snprintf(what, sizeof what, "%s/%s X", c->words[0], c->words[1]);
        close_mat(what, &d.x, item(c, "X"), RTOL_REF);
        snprintf(what, sizeof what, "%s/%s P", c->words[0], c->words[1]);
        close_mat(what, &d.p, item(c, "P"), RTOL_REF);
        close_rel("rho_control", d.control.rho, item(c, "rho_control")->v[0][0], RTOL_REF);
        close_rel("rho_filter", d.filter.rho, item(c, "rho_filter")->v[0][0], RTOL_REF);
        assert_true(d.control.rho < 1.0 && d.filter.rho < 1.0);
        assert_true(d.control.residual <= RES_MAX);
        assert_true(d.filter.residual <= RES_MAX);
        /* the double[3][3] outputs are the design's K and L */
        for (r = 0; r < 3; r++) {
            for (col = 0; col < 3; col++) {
                assert_true(k[r][col] == d.k.v[r][col] && l[r][col] == d.l.v[r][col]);
            }
        }
    }
}

static void test_vectors_random(void **state)
{
    vcase_t cases[MAX_CASES];
    int nc = load_cases(VEC_RANDOM, cases, MAX_CASES), i;
    (void)state;
    assert_true(nc >= 8);
    for (i = 0; i < nc; i++) {
        const vcase_t *c = &cases[i];
        arrest_dare_mat_t x;
        arrest_dare_report_t rep;
        arrest_err_t err = arrest_dare_solve(item(c, "A"), item(c, "B"), item(c, "Q"),
                                             item(c, "R"), NULL, &x, &rep);
        if (err != ARREST_OK) {
            char msg[200];
            dare_fault_text(&rep.fault, msg, sizeof msg);
            fail_msg("%s: %s", c->words[0], msg);
        }
        close_mat(c->words[0], &x, item(c, "X"), RTOL_REF);
        close_rel("rho", rep.rho, item(c, "rho")->v[0][0], RTOL_REF);
        if (!(rep.residual <= RES_MAX)) {
            fail_msg("%s: residual %.3g > %.3g", c->words[0], rep.residual, RES_MAX);
        }
        assert_true(rep.iterations >= 1 && rep.iterations < 20);
    }
}

/* ---------------------------------------------------------------------------------------- */
/* Closed forms                                                                             */

/* Scalar DARE x = a^2 x - a^2 b^2 x^2 / (b^2 x + r) + q, i.e.
 * b^2 x^2 + c x - q r = 0 with c = r (1 - a^2) - q b^2; positive root, computed without
 * cancellation. */
static double scalar_dare(double a, double b, double q, double r)
{
    double c = r * (1.0 - a * a) - q * b * b;
    double disc = sqrt(c * c + 4.0 * b * b * q * r);
    return c > 0.0 ? 2.0 * q * r / (c + disc) : (disc - c) / (2.0 * b * b);
}

static void test_scalar_closed_form(void **state)
{
    static const double cases[][4] = {
        { 0.5, 1.0, 1.0, 1.0 },  { 2.0, 1.0, 1.0, 1.0 },   { -3.0, 0.5, 2.0, 0.1 },
        { 1.0, 1.0, 1.0, 1.0 },  { 0.9, 2.0, 0.0, 1.0 },   { 10.0, 1.0, 1.0, 1e-3 },
        { 0.1, 1e-3, 5.0, 2.0 }, { -1.0, 3.0, 0.5, 10.0 }, { 1.05, 1.0, 100.0, 1.0 },
    };
    size_t i;
    (void)state;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        arrest_dare_mat_t a, b, q, r, x;
        arrest_dare_report_t rep;
        double want = scalar_dare(cases[i][0], cases[i][1], cases[i][2], cases[i][3]);
        double f = cases[i][0] * cases[i][1] * want / (cases[i][1] * cases[i][1] * want +
                                                        cases[i][3]);
        scalar(&a, cases[i][0]);
        scalar(&b, cases[i][1]);
        scalar(&q, cases[i][2]);
        scalar(&r, cases[i][3]);
        assert_int_equal(arrest_dare_solve(&a, &b, &q, &r, NULL, &x, &rep), ARREST_OK);
        if (want == 0.0) {
            assert_true(x.v[0][0] == 0.0);
        } else {
            close_rel("scalar x", x.v[0][0], want, RTOL_CLOSED);
        }
        close_rel("scalar rho", rep.rho, fabs(cases[i][0] - cases[i][1] * f), 1e-12);
        assert_true(rep.residual <= RES_MAX);
    }
}

/* The theta row of eq. (5) decouples: a = 1, b = -1, q = Q_theta = 1, r = 1, so
 * x = x - x^2 / (x + 1) + 1, x^2 = x + 1: X_33 is the golden ratio for every dt, v_L^max,
 * and so is P_33 with the Optimistic S_WW_33 = 1; then K_33 = 1/phi and L_33 = -1/phi. */
static void test_golden_ratio(void **state)
{
    arrest_dare_mat_t a, b, q, r, x;
    arrest_dare_report_t rep;
    int i, s;
    (void)state;
    scalar(&a, 1.0);
    scalar(&b, -1.0);
    scalar(&q, 1.0);
    scalar(&r, 1.0);
    assert_int_equal(arrest_dare_solve(&a, &b, &q, &r, NULL, &x, &rep), ARREST_OK);
    close_rel("phi", x.v[0][0], golden, RTOL_CLOSED);
    close_rel("rho", rep.rho, 1.0 / (golden * golden), RTOL_CLOSED);
    for (i = 0; arrest_dare_design_get(i) != NULL; i++) {
        const arrest_dare_design_t *des = arrest_dare_design_get(i);
        for (s = 0; s < 2; s++) {
            double k[3][3], l[3][3];
            arrest_dare_lqg_t d;
            assert_int_equal(arrest_dare_arrest_gains((arrest_dare_strategy_t)s, des->dt_s,
                                                      des->vl_max_mps, des->vf_max_mps, k, l, &d),
                             ARREST_OK);
            close_rel("X_33", d.x.v[2][2], golden, RTOL_CLOSED);
            close_rel("L_33", l[2][2], -1.0 / golden, RTOL_CLOSED);
            if (s == ARREST_DARE_OPTIMISTIC) {
                close_rel("P_33", d.p.v[2][2], golden, RTOL_CLOSED);
                close_rel("K_33", k[2][2], golden - 1.0, RTOL_CLOSED);
            } else { /* S_WW_33 = 0.1: p^2 = p + 0.1 */
                close_rel("P_33", d.p.v[2][2], (1.0 + sqrt(1.4)) / 2.0, RTOL_CLOSED);
            }
            /* B's first column is zero: u_1 does nothing and costs, so L's first row is 0 */
            assert_true(l[0][0] == 0.0 && l[0][1] == 0.0 && l[0][2] == 0.0);
            /* theta is decoupled from (d, v_rel) */
            assert_true(d.x.v[0][2] == 0.0 && d.x.v[1][2] == 0.0 && k[0][2] == 0.0);
        }
    }
}

/* Stabilisable but not controllable, detectable but not observable: still solvable. */
static void test_uncontrollable_stable_mode(void **state)
{
    static const double av[] = { 2.0, 0.0, 0.0, 0.5 }, bv[] = { 1.0, 0.0 };
    static const double qv[] = { 1.0, 0.0, 0.0, 1.0 }, q2v[] = { 1.0, 0.0, 0.0, 0.0 };
    arrest_dare_mat_t a, b, q, r, x;
    arrest_dare_report_t rep;
    (void)state;
    set_mat(&a, 2, 2, av);
    set_mat(&b, 2, 1, bv);
    set_mat(&q, 2, 2, qv);
    scalar(&r, 1.0);
    assert_int_equal(arrest_dare_solve(&a, &b, &q, &r, NULL, &x, &rep), ARREST_OK);
    close_rel("x11", x.v[0][0], scalar_dare(2.0, 1.0, 1.0, 1.0), RTOL_CLOSED);
    close_rel("x22 (Stein 1 / (1 - 0.25))", x.v[1][1], 4.0 / 3.0, RTOL_CLOSED);
    assert_true(fabs(x.v[0][1]) < 1e-15);
    close_rel("rho: the uncontrolled mode stays", rep.rho, 0.5, 1e-12);
    set_mat(&q, 2, 2, q2v); /* the stable mode unweighted */
    assert_int_equal(arrest_dare_solve(&a, &b, &q, &r, NULL, &x, &rep), ARREST_OK);
    assert_true(fabs(x.v[1][1]) < 1e-15);
    assert_true(rep.residual <= RES_MAX);
}

/* ---------------------------------------------------------------------------------------- */
/* Refusals                                                                                 */

static void test_refuse_asymmetric(void **state)
{
    arrest_dare_lqg_problem_t pb;
    arrest_dare_lqg_t d;
    char msg[200];
    (void)state;
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.q.v[0][1] = 0.5;
    expect_fault(&pb, ARREST_ERR_PARAM, ARREST_DARE_ASYMMETRIC, "Q");
    assert_int_equal(arrest_dare_lqg(&pb, NULL, &d), ARREST_ERR_PARAM);
    assert_int_equal(d.fault.row, 0);
    assert_int_equal(d.fault.col, 1);
    assert_true(dare_fault_text(&d.fault, msg, sizeof msg) > 0);
    assert_string_equal(msg, "Q is not symmetric: Q(1,2) = 0.5 but Q(2,1) = 0");

    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.h.v[2][0] = 1e-3;
    expect_fault(&pb, ARREST_ERR_PARAM, ARREST_DARE_ASYMMETRIC, "H");
    emulation_problem(&pb, ARREST_DARE_PRAGMATIC);
    pb.sww.v[0][1] = 0.9;
    expect_fault(&pb, ARREST_ERR_PARAM, ARREST_DARE_ASYMMETRIC, "S_WW");
    emulation_problem(&pb, ARREST_DARE_PRAGMATIC);
    pb.szz.v[1][2] = 0.1;
    expect_fault(&pb, ARREST_ERR_PARAM, ARREST_DARE_ASYMMETRIC, "S_ZZ");
    /* within the relative tolerance: accepted, used as (M + M')/2 */
    emulation_problem(&pb, ARREST_DARE_PRAGMATIC);
    pb.sww.v[0][1] *= 1.0 + 1e-14;
    assert_int_equal(arrest_dare_lqg(&pb, NULL, &d), ARREST_OK);
}

static void test_refuse_definiteness(void **state)
{
    arrest_dare_lqg_problem_t pb;
    (void)state;
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.q.v[1][1] = -0.1;
    expect_fault(&pb, ARREST_ERR_PARAM, ARREST_DARE_NOT_PSD, "Q");
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.szz.v[0][1] = pb.szz.v[1][0] = 2.0; /* eigenvalues 3, -1, 1 */
    expect_fault(&pb, ARREST_ERR_PARAM, ARREST_DARE_NOT_PSD, "S_ZZ");
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.h.v[1][1] = 0.0; /* singular: semi-definite is not enough for H */
    expect_fault(&pb, ARREST_ERR_PARAM, ARREST_DARE_NOT_PD, "H");
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.h.v[0][0] = -1.0;
    expect_fault(&pb, ARREST_ERR_PARAM, ARREST_DARE_NOT_PD, "H");
    /* the Pragmatic S_WW of eq. (15) written out by hand with v_F^max < v_L^max */
    emulation_problem(&pb, ARREST_DARE_PRAGMATIC);
    pb.sww.v[1][1] = 0.25;
    expect_fault(&pb, ARREST_ERR_PARAM, ARREST_DARE_NOT_PD, "S_WW");
    /* semi-definite Q and S_ZZ are fine when the pairs stay detectable/stabilisable: v_rel is
     * seen by Q through d[n+1] = d - dt v_rel, and noise on v_rel reaches d the same way */
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.q.v[1][1] = 0.0;
    pb.szz.v[0][0] = 0.0;
    {
        arrest_dare_lqg_t d;
        assert_int_equal(arrest_dare_lqg(&pb, NULL, &d), ARREST_OK);
        assert_true(d.control.residual <= RES_MAX && d.filter.residual <= RES_MAX);
    }
}

static void test_refuse_pragmatic_sww(void **state)
{
    static const double vfs[] = { 0.5, 1.0 }; /* indefinite; singular */
    double k[3][3], l[3][3];
    arrest_dare_lqg_t d;
    char msg[200];
    size_t i;
    (void)state;
    for (i = 0; i < 2; i++) {
        k[1][1] = l[1][1] = 42.0;
        assert_int_equal(arrest_dare_arrest_gains(ARREST_DARE_PRAGMATIC, 1.0, 1.0, vfs[i], k, l,
                                                  &d),
                         ARREST_ERR_PARAM);
        assert_int_equal(d.fault.reason, ARREST_DARE_PRAGMATIC_SWW);
        assert_true(k[1][1] == 0.0 && l[1][1] == 0.0);
        assert_true(dare_fault_text(&d.fault, msg, sizeof msg) > 0);
        assert_non_null(strstr(msg, "pragmatic S_WW of eq. (15) is indefinite when "
                                    "v_F^max <= v_L^max"));
    }
    assert_string_equal(msg, "pragmatic S_WW of eq. (15) is indefinite when v_F^max <= v_L^max "
                             "(singular when equal): v_F^max = 1 m/s, v_L^max = 1 m/s");
    /* the Optimistic S_WW does not involve v_F^max */
    assert_int_equal(arrest_dare_arrest_gains(ARREST_DARE_OPTIMISTIC, 1.0, 1.0, 0.5, k, l, &d),
                     ARREST_OK);
    /* just above v_L^max: definite, solvable */
    assert_int_equal(arrest_dare_arrest_gains(ARREST_DARE_PRAGMATIC, 1.0, 1.0, 1.01, k, l, &d),
                     ARREST_OK);
}

static void test_refuse_structure(void **state)
{
    arrest_dare_lqg_problem_t pb;
    arrest_dare_lqg_t d;
    char msg[200];
    (void)state;
    /* only theta is actuated: d and v_rel (eigenvalue 1, a Jordan block) are uncontrollable */
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.b.v[0][1] = 0.0;
    pb.b.v[1][1] = 0.0;
    expect_fault(&pb, ARREST_ERR_PARAM, ARREST_DARE_NOT_STABILISABLE, "(A, B)");
    assert_int_equal(arrest_dare_lqg(&pb, NULL, &d), ARREST_ERR_PARAM);
    close_rel("|lambda|", d.fault.value[0], 1.0, 1e-12);
    assert_true(dare_fault_text(&d.fault, msg, sizeof msg) > 0);
    assert_string_equal(msg, "(A, B) is not stabilisable: an uncontrollable mode has |lambda| = 1"
                             " (must be < 1 - 1e-06)");
    /* only theta observed */
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.c.v[0][0] = 0.0;
    pb.c.v[1][1] = 0.0;
    expect_fault(&pb, ARREST_ERR_PARAM, ARREST_DARE_NOT_DETECTABLE, "(A, C)");
    /* observing d alone is enough: v_rel is seen through d[n+1] = d - dt v_rel */
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.c.v[1][1] = 0.0;
    pb.c.v[2][2] = 1.0;
    assert_int_equal(arrest_dare_lqg(&pb, NULL, &d), ARREST_OK);
    /* Q ignores d and v_rel: the Jordan block at 1 is not detectable through Q */
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.q.v[0][0] = 0.0;
    pb.q.v[1][1] = 0.0;
    expect_fault(&pb, ARREST_ERR_PARAM, ARREST_DARE_NOT_DETECTABLE, "(A, Q)");
    /* no system noise on theta */
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.szz.v[2][2] = 0.0;
    expect_fault(&pb, ARREST_ERR_PARAM, ARREST_DARE_NOT_STABILISABLE, "(A, S_ZZ)");
}

static void test_refuse_nonfinite(void **state)
{
    arrest_dare_lqg_problem_t pb;
    arrest_dare_lqg_t d;
    char msg[200];
    (void)state;
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.a.v[0][1] = NAN;
    expect_fault(&pb, ARREST_ERR_NONFINITE, ARREST_DARE_NONFINITE, "A");
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.q.v[2][2] = INFINITY;
    expect_fault(&pb, ARREST_ERR_NONFINITE, ARREST_DARE_NONFINITE, "Q");
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.sww.v[1][1] = -INFINITY;
    expect_fault(&pb, ARREST_ERR_NONFINITE, ARREST_DARE_NONFINITE, "S_WW");
    /* C enters the filter transposed: the fault still names C's own element */
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.c.v[0][2] = NAN;
    assert_int_equal(arrest_dare_lqg(&pb, NULL, &d), ARREST_ERR_NONFINITE);
    assert_string_equal(d.fault.what, "C");
    assert_int_equal(d.fault.row, 0);
    assert_int_equal(d.fault.col, 2);
    assert_true(dare_fault_text(&d.fault, msg, sizeof msg) > 0);
    assert_string_equal(msg, "C(1,3) is not finite (nan)");
    /* the presets' parameters */
    {
        double k[3][3], l[3][3];
        assert_int_equal(arrest_dare_arrest_gains(ARREST_DARE_OPTIMISTIC, NAN, 1.0, 1.8, k, l, &d),
                         ARREST_ERR_PARAM);
        assert_int_equal(d.fault.reason, ARREST_DARE_BAD_PARAM);
        assert_string_equal(d.fault.what, "dt");
        assert_int_equal(arrest_dare_arrest_gains(ARREST_DARE_OPTIMISTIC, 1.0, INFINITY, 1.8, k,
                                                  l, &d),
                         ARREST_ERR_PARAM);
        assert_string_equal(d.fault.what, "v_L^max");
        assert_int_equal(arrest_dare_arrest_gains(ARREST_DARE_PRAGMATIC, 1.0, 1.0, -1.0, k, l,
                                                  &d),
                         ARREST_ERR_PARAM);
        assert_string_equal(d.fault.what, "v_F^max");
        assert_int_equal(arrest_dare_arrest_gains(ARREST_DARE_OPTIMISTIC, 0.0, 1.0, 1.8, k, l,
                                                  &d),
                         ARREST_ERR_PARAM);
        assert_true(dare_fault_text(&d.fault, msg, sizeof msg) > 0);
        assert_string_equal(msg, "dt = 0 is invalid: it must be finite and > 0");
        assert_int_equal(arrest_dare_arrest_gains((arrest_dare_strategy_t)7, 1.0, 1.0, 1.8, k, l,
                                                  &d),
                         ARREST_ERR_PARAM);
        assert_string_equal(d.fault.what, "strategy");
    }
}

static void test_refuse_sizes_and_nulls(void **state)
{
    arrest_dare_lqg_problem_t pb;
    arrest_dare_lqg_t d;
    arrest_dare_mat_t a, b, q, r, x;
    arrest_dare_report_t rep;
    char msg[200];
    double k[3][3], l[3][3];
    (void)state;
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.sww.rows = 2;
    pb.sww.cols = 2;
    expect_fault(&pb, ARREST_ERR_RANGE, ARREST_DARE_BAD_SIZE, "S_WW");
    assert_int_equal(arrest_dare_lqg(&pb, NULL, &d), ARREST_ERR_RANGE);
    assert_true(dare_fault_text(&d.fault, msg, sizeof msg) > 0);
    assert_string_equal(msg, "S_WW is 2x2 but must be 3x3");
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    pb.a.rows = 9;
    pb.a.cols = 9;
    assert_int_equal(arrest_dare_lqg(&pb, NULL, &d), ARREST_ERR_RANGE);
    assert_true(dare_fault_text(&d.fault, msg, sizeof msg) > 0);
    assert_string_equal(msg, "A is 9x9: every dimension must be 1..8");
    assert_int_equal(d.x.rows, 0);

    assert_int_equal(arrest_dare_mat_init(&a, 0, 1), ARREST_ERR_RANGE);
    assert_int_equal(arrest_dare_mat_init(NULL, 1, 1), ARREST_ERR_NULL);
    scalar(&a, 0.5);
    scalar(&q, 1.0);
    scalar(&r, 1.0);
    assert_int_equal(arrest_dare_mat_init(&b, 2, 1), ARREST_OK);
    assert_int_equal(arrest_dare_solve(&a, &b, &q, &r, NULL, &x, &rep), ARREST_ERR_RANGE);
    assert_string_equal(rep.fault.what, "B");
    assert_int_equal(arrest_dare_solve(&a, NULL, &q, &r, NULL, &x, &rep), ARREST_ERR_NULL);
    assert_int_equal(arrest_dare_solve(&a, &a, &q, &r, NULL, NULL, &rep), ARREST_ERR_NULL);
    assert_int_equal(arrest_dare_lqg(NULL, NULL, &d), ARREST_ERR_NULL);
    assert_int_equal(arrest_dare_lqg(&pb, NULL, NULL), ARREST_ERR_NULL);
    assert_int_equal(arrest_dare_arrest_gains(ARREST_DARE_OPTIMISTIC, 1.0, 1.0, 1.8, NULL, l, NULL),
                     ARREST_ERR_NULL);
    assert_int_equal(arrest_dare_arrest_gains(ARREST_DARE_OPTIMISTIC, 1.0, 1.0, 1.8, k, l, NULL),
                     ARREST_OK); /* the design report is optional */
    assert_int_equal(arrest_dare_check(&a, &a, &q, NULL, NULL), ARREST_ERR_NULL);
    /* the generic check names the generic matrices */
    scalar(&r, -1.0);
    {
        arrest_dare_fault_t f;
        assert_int_equal(arrest_dare_check(&a, &a, &q, &r, &f), ARREST_ERR_PARAM);
        assert_int_equal(f.reason, ARREST_DARE_NOT_PD);
        assert_string_equal(f.what, "R");
    }
}

/* ---------------------------------------------------------------------------------------- */
/* Failure of the iteration itself                                                          */

static void test_no_convergence(void **state)
{
    arrest_dare_lqg_problem_t pb;
    arrest_dare_lqg_t d;
    arrest_dare_opts_t opts = ARREST_DARE_OPTS_INIT;
    arrest_dare_mat_t a, b, q, r, x;
    arrest_dare_report_t rep;
    char msg[200];
    (void)state;
    /* the emulation design needs 6 doublings; allow 2 */
    emulation_problem(&pb, ARREST_DARE_OPTIMISTIC);
    opts.max_iter = 2;
    assert_int_equal(arrest_dare_lqg(&pb, &opts, &d), ARREST_ERR_TIMEOUT);
    assert_int_equal(d.fault.reason, ARREST_DARE_NO_CONVERGENCE);
    assert_string_equal(d.fault.what, "control DARE");
    assert_int_equal(d.control.iterations, 2);
    assert_true(d.fault.value[0] > opts.tol);
    assert_true(d.k.v[0][0] == 0.0 && d.x.v[0][0] == 0.0);
    assert_true(dare_fault_text(&d.fault, msg, sizeof msg) > 0);
    assert_non_null(strstr(msg, "control DARE did not converge in 2 doubling steps"));

    /* unstabilisable problem forced through (checks skipped): X grows without bound */
    scalar(&a, 2.0);
    scalar(&b, 0.0);
    scalar(&q, 1.0);
    scalar(&r, 1.0);
    opts = (arrest_dare_opts_t)ARREST_DARE_OPTS_INIT;
    assert_int_equal(arrest_dare_solve(&a, &b, &q, &r, &opts, &x, &rep), ARREST_ERR_PARAM);
    assert_int_equal(rep.fault.reason, ARREST_DARE_NOT_STABILISABLE);
    opts.skip_checks = 1;
    assert_int_equal(arrest_dare_solve(&a, &b, &q, &r, &opts, &x, &rep), ARREST_ERR_TIMEOUT);
    assert_int_equal(rep.fault.reason, ARREST_DARE_NO_CONVERGENCE);
    assert_true(x.v[0][0] == 0.0);

    /* a unit-circle mode Q does not see: the iteration settles on X = 0, which does not
     * stabilise (rho = 1); the post-solve check catches it */
    scalar(&a, 1.0);
    scalar(&b, 1.0);
    scalar(&q, 0.0);
    assert_int_equal(arrest_dare_solve(&a, &b, &q, &r, &opts, &x, &rep), ARREST_ERR_PARAM);
    assert_int_equal(rep.fault.reason, ARREST_DARE_NOT_STABILISING);
    opts.skip_checks = 0;
    assert_int_equal(arrest_dare_solve(&a, &b, &q, &r, &opts, &x, &rep), ARREST_ERR_PARAM);
    assert_int_equal(rep.fault.reason, ARREST_DARE_NOT_DETECTABLE);
    assert_string_equal(rep.fault.what, "(A, Q)");

    /* invalid options */
    opts.max_iter = 0;
    assert_int_equal(arrest_dare_solve(&a, &b, &q, &r, &opts, &x, &rep), ARREST_ERR_PARAM);
    assert_int_equal(rep.fault.reason, ARREST_DARE_BAD_PARAM);
    opts.max_iter = 10;
    opts.tol = NAN;
    assert_int_equal(arrest_dare_solve(&a, &b, &q, &r, &opts, &x, &rep), ARREST_ERR_PARAM);
}

/* Regression (found by a random stress test against scipy during development): with a large
 * B and a rank-one Q the matrices I + G_k H_k of the doubling are badly conditioned, and the
 * doubling alone returned X with relative residual 8e-6 (another 8 x 8 case: 0.33). Newton
 * refinement on the original data restores it. */
static void test_refinement_regression(void **state)
{
    static const double av[] = { -0.777, 3.141, -2.913, 2.266, -5.281, 4.279,
                                 2.507,  3.917, -1.177 };
    static const double bv[] = { -137.867, -104.975, -12.481 };
    arrest_dare_mat_t a, b, q, r, x;
    arrest_dare_report_t rep;
    (void)state;
    set_mat(&a, 3, 3, av);
    set_mat(&b, 3, 1, bv);
    assert_int_equal(arrest_dare_mat_init(&q, 3, 3), ARREST_OK);
    q.v[0][0] = 61.999;
    scalar(&r, 0.587);
    assert_int_equal(arrest_dare_solve(&a, &b, &q, &r, NULL, &x, &rep), ARREST_OK);
    if (!(rep.residual <= RES_MAX)) {
        fail_msg("residual %.3g after %d refinements (doubling alone %.3g)", rep.residual,
                 rep.refinements, rep.residual_sda);
    }
    assert_true(rep.residual <= rep.residual_sda);
    close_rel("X(2,2)", x.v[1][1], 40658.373906129702, 1e-9);
}

/* Two modes 1.1e-7 apart driven by nearly parallel inputs: X ~ 1e15 and no double-precision
 * method solves it (scipy's residual is as bad). Refused rather than returned. */
static void test_refuse_inaccurate(void **state)
{
    static const double av[] = { 2.5818698, 0.0, 0.0, 2.58186991 };
    static const double bv[] = { 1.0, 1.00000861 };
    static const double qv[] = { 0.489, 0.0, 0.0, 0.489 };
    arrest_dare_mat_t a, b, q, r, x;
    arrest_dare_report_t rep;
    arrest_dare_opts_t opts = ARREST_DARE_OPTS_INIT;
    char msg[200];
    (void)state;
    set_mat(&a, 2, 2, av);
    set_mat(&b, 2, 1, bv);
    set_mat(&q, 2, 2, qv);
    scalar(&r, 0.0311);
    assert_int_equal(arrest_dare_solve(&a, &b, &q, &r, NULL, &x, &rep), ARREST_ERR_TIMEOUT);
    assert_int_equal(rep.fault.reason, ARREST_DARE_INACCURATE);
    assert_true(rep.fault.value[0] > ARREST_DARE_RES_MAX);
    assert_true(x.v[0][0] == 0.0 && x.v[1][1] == 0.0);
    assert_true(dare_fault_text(&rep.fault, msg, sizeof msg) > 0);
    assert_non_null(strstr(msg, "DARE: relative residual "));
    assert_non_null(strstr(msg, " exceeds 1e-08: too ill-conditioned for double precision"));
    opts.res_max = 0.0;
    assert_int_equal(arrest_dare_solve(&a, &b, &q, &r, &opts, &x, &rep), ARREST_ERR_PARAM);
    assert_string_equal(rep.fault.what, "res_max");
}

/* ---------------------------------------------------------------------------------------- */
/* Eigenvalues, designs, messages                                                           */

static void test_eig(void **state)
{
    arrest_dare_mat_t m;
    double re[ARREST_DARE_MAX], im[ARREST_DARE_MAX], rho;
    static const double rot[] = { 0.6, -0.8, 0.8, 0.6 };
    static const double jordan[] = { 0.9, 1.0, 0.0, 0.0, 0.9, 1.0, 0.0, 0.0, 0.9 };
    /* companion matrix of (x - 1)(x - 2)(x - 3)(x - 4) = x^4 - 10x^3 + 35x^2 - 50x + 24 */
    static const double comp[] = { 10, -35, 50, -24, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 };
    double sum = 0.0;
    int i;
    (void)state;
    set_mat(&m, 2, 2, rot);
    assert_int_equal(arrest_dare_eig(&m, re, im), 2);
    close_rel("rotation re", re[0], 0.6, 1e-14);
    close_rel("rotation |im|", fabs(im[0]), 0.8, 1e-14);
    close_rel("rotation im pair", im[0], -im[1], 1e-14);
    set_mat(&m, 3, 3, jordan);
    assert_int_equal(arrest_dare_spectral_radius(&m, &rho), ARREST_OK);
    close_rel("Jordan rho", rho, 0.9, 1e-14);
    set_mat(&m, 4, 4, comp);
    assert_int_equal(arrest_dare_eig(&m, re, im), 4);
    for (i = 0; i < 4; i++) {
        sum += re[i];
        assert_true(fabs(im[i]) < 1e-9);
        assert_true(fabs(re[i] - floor(re[i] + 0.5)) < 1e-9);
    }
    close_rel("companion trace", sum, 10.0, 1e-12);
    assert_int_equal(arrest_dare_spectral_radius(&m, &rho), ARREST_OK);
    close_rel("companion rho", rho, 4.0, 1e-9);
    /* 8-cycle permutation: the 8th roots of unity, all on the unit circle */
    assert_int_equal(arrest_dare_mat_init(&m, 8, 8), ARREST_OK);
    for (i = 0; i < 8; i++) {
        m.v[(i + 1) % 8][i] = 1.0;
    }
    assert_int_equal(arrest_dare_eig(&m, re, im), 8);
    for (i = 0; i < 8; i++) {
        close_rel("root of unity", hypot(re[i], im[i]), 1.0, 1e-12);
    }
    /* nilpotent */
    assert_int_equal(arrest_dare_mat_init(&m, 5, 5), ARREST_OK);
    for (i = 0; i + 1 < 5; i++) {
        m.v[i][i + 1] = 1.0;
    }
    assert_int_equal(arrest_dare_spectral_radius(&m, &rho), ARREST_OK);
    assert_true(rho == 0.0);
    /* errors */
    assert_int_equal(arrest_dare_mat_init(&m, 2, 3), ARREST_OK);
    assert_int_equal(arrest_dare_eig(&m, re, im), ARREST_ERR_RANGE);
    assert_int_equal(arrest_dare_mat_init(&m, 2, 2), ARREST_OK);
    m.v[1][0] = NAN;
    assert_int_equal(arrest_dare_spectral_radius(&m, &rho), ARREST_ERR_NONFINITE);
    assert_true(rho == 0.0);
    assert_int_equal(arrest_dare_eig(NULL, re, im), ARREST_ERR_NULL);
}

static void test_designs(void **state)
{
    arrest_dare_design_t d;
    (void)state;
    assert_int_equal(arrest_dare_design_find("emulation", &d), ARREST_OK);
    assert_true(d.dt_s == 1.0 && d.vl_max_mps == 1.0 && d.vf_max_mps == 1.8);
    assert_int_equal(arrest_dare_design_find("prototype", &d), ARREST_OK);
    assert_true(d.dt_s == 4.0 && d.vf_max_mps == 0.10 && d.vl_max_mps == 0.10 / 1.8);
    assert_int_equal(arrest_dare_design_find("bogus", &d), ARREST_ERR_RANGE);
    assert_string_equal(d.name, "");
    assert_int_equal(arrest_dare_design_find(NULL, &d), ARREST_ERR_NULL);
    assert_non_null(arrest_dare_design_get(1));
    assert_null(arrest_dare_design_get(2));
    assert_null(arrest_dare_design_get(-1));
}

static void test_format(void **state)
{
    arrest_dare_fault_t f;
    char msg[200], small[8];
    (void)state;
    memset(&f, 0, sizeof f);
    f.what = "Q";
    f.reason = ARREST_DARE_NOT_PSD;
    f.value[0] = -0.000123456789;
    {
        arrest_err_t len = dare_fault_text(&f, msg, sizeof msg);
        assert_int_equal(len, (arrest_err_t)strlen(msg));
    }
    assert_string_equal(msg, "Q is not positive semi-definite (smallest eigenvalue -0.000123457)");
    f.value[0] = 123456789.0;
    assert_true(dare_fault_text(&f, msg, sizeof msg) > 0);
    assert_string_equal(msg, "Q is not positive semi-definite (smallest eigenvalue 1.23457e+08)");
    f.value[0] = 9.9999996;
    assert_true(dare_fault_text(&f, msg, sizeof msg) > 0);
    assert_string_equal(msg, "Q is not positive semi-definite (smallest eigenvalue 10)");
    f.value[0] = 1e-300;
    assert_true(dare_fault_text(&f, msg, sizeof msg) > 0);
    assert_string_equal(msg, "Q is not positive semi-definite (smallest eigenvalue 1e-300)");
    f.value[0] = 0.5;
    assert_int_equal(dare_fault_text(&f, small, sizeof small), ARREST_ERR_NOSPACE);
    assert_string_equal(small, "Q is no");
    f.reason = ARREST_DARE_NOT_STABILISING;
    f.what = "filter DARE";
    f.value[0] = 1.0;
    assert_true(dare_fault_text(&f, msg, sizeof msg) > 0);
    assert_string_equal(msg, "filter DARE: the solution does not stabilise the closed loop "
                             "(spectral radius 1 >= 1)");
    assert_string_equal(arrest_dare_reason_str(ARREST_DARE_NOT_DETECTABLE), "not detectable");
    assert_string_equal(arrest_dare_reason_str((arrest_dare_reason_t)99), "unknown reason");
    assert_int_equal(dare_fault_text(NULL, msg, sizeof msg), ARREST_ERR_NULL);
}

/* ---------------------------------------------------------------------------------------- */
/* The committed table the library compiles in (src/cast/gains_<design>.h)                 */

static void test_generated_table(void **state)
{
    static const arrest_real_t tk[2][3][3] = { ARREST_GAINS_OPTIMISTIC_K,
                                               ARREST_GAINS_PRAGMATIC_K };
    static const arrest_real_t tl[2][3][3] = { ARREST_GAINS_OPTIMISTIC_L,
                                               ARREST_GAINS_PRAGMATIC_L };
    /* %.17g in the header: exact in double builds up to the compiler's own rounding; float
     * builds round each gain to float */
    const double tol = ARREST_REAL_IS_DOUBLE ? 1e-12 : 1e-6;
    arrest_dare_design_t des;
    int s, i, j;
    (void)state;
    assert_int_equal(arrest_dare_design_find(ARREST_GAINS_DESIGN, &des), ARREST_OK);
    assert_true(ARREST_GAINS_DT_S == des.dt_s);
    assert_true(ARREST_GAINS_VL_MAX_MPS == des.vl_max_mps);
    assert_true(ARREST_GAINS_VF_MAX_MPS == des.vf_max_mps);
    for (s = 0; s < 2; s++) {
        double k[3][3], l[3][3];
        assert_int_equal(arrest_dare_arrest_gains((arrest_dare_strategy_t)s, des.dt_s,
                                                  des.vl_max_mps, des.vf_max_mps, k, l, NULL),
                         ARREST_OK);
        for (i = 0; i < 3; i++) {
            for (j = 0; j < 3; j++) {
                if (!(fabs((double)tk[s][i][j] - k[i][j]) <= tol * fmax(1.0, fabs(k[i][j])) &&
                      fabs((double)tl[s][i][j] - l[i][j]) <= tol * fmax(1.0, fabs(l[i][j])))) {
                    fail_msg("table %s strategy %d (%d,%d): K %.17g vs %.17g, L %.17g vs %.17g",
                             ARREST_GAINS_DESIGN, s, i + 1, j + 1, (double)tk[s][i][j], k[i][j],
                             (double)tl[s][i][j], l[i][j]);
                }
            }
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_vectors_arrest),
        cmocka_unit_test(test_vectors_random),
        cmocka_unit_test(test_scalar_closed_form),
        cmocka_unit_test(test_golden_ratio),
        cmocka_unit_test(test_uncontrollable_stable_mode),
        cmocka_unit_test(test_refuse_asymmetric),
        cmocka_unit_test(test_refuse_definiteness),
        cmocka_unit_test(test_refuse_pragmatic_sww),
        cmocka_unit_test(test_refuse_structure),
        cmocka_unit_test(test_refuse_nonfinite),
        cmocka_unit_test(test_refuse_sizes_and_nulls),
        cmocka_unit_test(test_no_convergence),
        cmocka_unit_test(test_refinement_regression),
        cmocka_unit_test(test_refuse_inaccurate),
        cmocka_unit_test(test_eig),
        cmocka_unit_test(test_designs),
        cmocka_unit_test(test_format),
        cmocka_unit_test(test_generated_table),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
