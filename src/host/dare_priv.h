/*
 * The Riccati solver's parts (src/host/dare_*.c) share these: the matrix type, the fault
 * helpers, the matrix kernel, the eigen-solvers and the checks. Private to src/host/.
 *
 * Layer: host (uses core; host tools only, never firmware).
 */
#ifndef ARREST_HOST_DARE_PRIV_H
#define ARREST_HOST_DARE_PRIV_H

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

/* dare_mat.c */
void dare_fault_clear(arrest_dare_fault_t *f);
/* The optional fault out-parameter: the caller's, or local where it passed NULL; cleared. */
arrest_dare_fault_t *dare_fault_use(arrest_dare_fault_t *fault, arrest_dare_fault_t *local);
void dare_fault_set(arrest_dare_fault_t *f, arrest_dare_reason_t why, const char *what, int row,
                    int col, double v0, double v1);
void dare_mzero(mat_t *m, int rows, int cols);
void dare_meye(mat_t *m, int n);
void dare_mmul(mat_t *o, const mat_t *a, const mat_t *b);
void dare_mmul_tn(mat_t *o, const mat_t *a, const mat_t *b);
void dare_mmul_nt(mat_t *o, const mat_t *a, const mat_t *b);
void dare_mtrans(mat_t *o, const mat_t *a);
void dare_maxpy(mat_t *o, const mat_t *a, double alpha, const mat_t *b);
void dare_msym(mat_t *m);
double dare_mfrob(const mat_t *m);
int dare_mfinite(const mat_t *m);
int dare_isfin(double x);
int dare_lu_factor(mat_t *a, int piv[N]);
void dare_lu_apply(const mat_t *lu, const int piv[N], mat_t *b);
int dare_spd_solve(const mat_t *s, mat_t *b);

/* dare_eig.c */
int dare_eig_sym(const mat_t *m, double w[N]);

/* dare_check.c */
int dare_size_ok(const mat_t *m);
arrest_err_t dare_check_size(const mat_t *m, int rows, int cols, const char *what,
                             arrest_dare_fault_t *f);
arrest_err_t dare_check_all(const mat_t *a, const mat_t *b, const mat_t *q, const mat_t *r,
                            const names_t *nm, int skip, arrest_dare_fault_t *f);
arrest_err_t dare_check_opts(const arrest_dare_opts_t *o, arrest_dare_fault_t *f);

/* dare_solve.c */
void dare_report_clear(arrest_dare_report_t *rep);
/* The optional report out-parameter: the caller's, or local where it passed NULL; cleared. */
arrest_dare_report_t *dare_report_use(arrest_dare_report_t *rep, arrest_dare_report_t *local);
void dare_lqg_zero(arrest_dare_lqg_t *out, int n, int m, int p);

/* dare_design.c */
int dare_positive(double x);

#endif
