/*
 * Discrete algebraic Riccati equations (host only): the offline solver behind arrest-gains.
 *
 * Solves, for small dense problems (every dimension 1..ARREST_DARE_MAX),
 *
 *     X = A'XA - A'XB (B'XB + R)^-1 B'XA + Q                                     (DARE)
 *
 * with a structure-preserving doubling algorithm (SDA), and from two such equations builds the
 * steady-state LQG of Section IV-A of the paper (eq. (2)-(5)):
 *
 *     control DARE (A,  B,  Q,    H)    -> X,  L = (B'XB + H)^-1 B'XA,        u = -L s
 *     filter  DARE (A', C', S_ZZ, S_WW) -> P,  K = P C'(C P C' + S_WW)^-1   (filter form, eq. (4))
 *
 * K is the a-posteriori (filter) gain that eq. (4) applies to the innovation O[n+1] - C(A s + B u),
 * not the predictor gain A K that some tools return.
 *
 * This module is never linked into firmware images (arrest.mk lists it in ARREST_HOST_SRC):
 * firmware compiles in the gains that arrest-gains emitted. It computes in double whatever
 * arrest_real_t is, does not allocate and does not print. Worst-case stack use is about 24 KiB,
 * on the path arrest_dare_arrest_gains() -> arrest_dare_lqg() -> solve -> refinement (gcc 12
 * -fstack-usage, -O0 and -O2): fine on a host, which is the only place this runs.
 * sizeof(arrest_dare_mat_t) = 520 bytes, sizeof(arrest_dare_lqg_problem_t) = 3640,
 * sizeof(arrest_dare_lqg_t) = 2280 (x86-64).
 *
 * Method, tolerances and checks are documented in docs/gains.md.
 *
 * Layer: host (uses core; host tools only, never firmware).
 */
#ifndef ARREST_DARE_H
#define ARREST_DARE_H

#include <stddef.h>

#include "arrest/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Largest dimension (states, inputs, outputs) the solver accepts. */
#define ARREST_DARE_MAX 8

/** Default cap on doubling steps (quadratic convergence needs far fewer; see docs/gains.md). */
#define ARREST_DARE_MAX_ITER 100

/**
 * Default convergence tolerance: the doubling stops when
 * ||H_{k+1} - H_k||_F <= tol * ||H_{k+1}||_F.
 */
#define ARREST_DARE_TOL 1e-15

/**
 * Default acceptance threshold: a solution whose relative residual (after refinement) exceeds it
 * is refused as ARREST_DARE_INACCURATE instead of returned.
 */
#define ARREST_DARE_RES_MAX 1e-8

/**
 * Relative tolerance of the input checks: symmetry (|M_ij - M_ji| <= tol * max|M|), positive
 * semi-definiteness (lambda_min >= -tol * max|lambda|) and definiteness
 * (lambda_min > tol * max|lambda|).
 */
#define ARREST_DARE_CHECK_RTOL 1e-12

/** Relative rank tolerance of the controllability (staircase) decomposition. */
#define ARREST_DARE_RANK_RTOL 1e-10

/**
 * Stability margin of the stabilisability and detectability checks: an uncontrollable
 * (unobservable) mode with |lambda| >= 1 - ARREST_DARE_UNIT_MARGIN is refused.
 */
#define ARREST_DARE_UNIT_MARGIN 1e-6

/** A dense matrix of fixed capacity. Elements outside rows x cols are ignored (kept 0). */
typedef struct {
    int rows;                                          /**< 1..ARREST_DARE_MAX */
    int cols;                                          /**< 1..ARREST_DARE_MAX */
    double v[ARREST_DARE_MAX][ARREST_DARE_MAX];        /**< v[i][j]: row i, column j */
} arrest_dare_mat_t;

/** Why a problem was refused or could not be solved. */
typedef enum {
    ARREST_DARE_OK = 0,            /**< no fault */
    ARREST_DARE_BAD_SIZE,          /**< a dimension outside 1..ARREST_DARE_MAX or inconsistent */
    ARREST_DARE_BAD_PARAM,         /**< dt, v_L^max, v_F^max, strategy or an option invalid */
    ARREST_DARE_NONFINITE,         /**< an element is NaN or infinite */
    ARREST_DARE_ASYMMETRIC,        /**< Q, R (H), S_ZZ or S_WW is not symmetric */
    ARREST_DARE_NOT_PSD,           /**< Q or S_ZZ is not positive semi-definite */
    ARREST_DARE_NOT_PD,            /**< R (H) or S_WW is not positive definite */
    ARREST_DARE_PRAGMATIC_SWW,     /**< Pragmatic S_WW of eq. (15) with v_F^max <= v_L^max */
    ARREST_DARE_NOT_STABILISABLE,  /**< (A, B) or (A, S_ZZ) is not stabilisable */
    ARREST_DARE_NOT_DETECTABLE,    /**< (A, C) or (A, Q) is not detectable */
    ARREST_DARE_NO_CONVERGENCE,    /**< the doubling did not converge within max_iter steps */
    ARREST_DARE_NOT_STABILISING,   /**< the solution leaves a closed-loop spectral radius >= 1 */
    ARREST_DARE_INACCURATE,        /**< the residual exceeds res_max: numerically ill-conditioned */
    ARREST_DARE_SINGULAR,          /**< a matrix that must be inverted is numerically singular */
    ARREST_DARE_EIG_FAILED         /**< the eigenvalue (QR) iteration did not converge */
} arrest_dare_reason_t;

/**
 * A refusal or failure, precise enough to name the condition. The meaning of row, col and
 * value[] depends on reason:
 *   BAD_SIZE          what = matrix; row x col = expected size (0 x 0: sizes must be 1..8);
 *                     value = { actual rows, actual cols }
 *   BAD_PARAM         what = parameter name ("dt", "v_L^max", ...); value[0] = its value
 *   NONFINITE         what = matrix; row, col = element; value[0] = the element
 *   ASYMMETRIC        what = matrix; row, col = worst pair; value = { M[row][col], M[col][row] }
 *   NOT_PSD, NOT_PD   what = matrix; value = { smallest eigenvalue, largest |eigenvalue| }
 *   PRAGMATIC_SWW     what = "S_WW"; value = { v_F^max, v_L^max }
 *   NOT_STABILISABLE  what = the pair, "(A, B)" or "(A, S_ZZ)"; value[0] = |lambda| of the worst
 *                     uncontrollable mode
 *   NOT_DETECTABLE    what = the pair, "(A, C)" or "(A, Q)"; value[0] = |lambda| of the worst
 *                     unobservable mode
 *   NO_CONVERGENCE    what = the equation ("control DARE", "filter DARE", "DARE");
 *                     row = steps taken; value[0] = last relative change
 *   NOT_STABILISING   what = the equation; value[0] = closed-loop spectral radius
 *   INACCURATE        what = the equation; value = { relative residual, res_max }
 *   SINGULAR          what = the matrix ("B'XB + R", "I + G H", ...)
 *   EIG_FAILED        what = the matrix whose eigenvalues were wanted
 * Rows and columns count from 0 here; the tools print them counting from 1.
 */
typedef struct {
    arrest_dare_reason_t reason; /**< ARREST_DARE_OK when nothing went wrong */
    const char *what;            /**< static string naming the matrix, pair or parameter; "" */
    int row;                     /**< see above; -1 when unused */
    int col;                     /**< see above; -1 when unused */
    double value[2];             /**< see above; 0 when unused */
} arrest_dare_fault_t;

/** What one DARE solve did. */
typedef struct {
    arrest_dare_fault_t fault; /**< reason ARREST_DARE_OK on success */
    int iterations;            /**< doubling steps taken */
    int refinements;           /**< Newton refinement steps kept after the doubling (0..10) */
    double residual_sda;       /**< relative residual of the doubling's result, before refinement */
    double change;             /**< last relative change ||H_{k+1} - H_k||_F / ||H_{k+1}||_F */
    double residual;           /**< ||X - (A'XA - A'XB(B'XB+R)^-1 B'XA + Q)||_F
                                    / max(||X||_F, ||Q||_F) (1 if both are 0) */
    double rho;                /**< spectral radius of the closed loop A - B (B'XB+R)^-1 B'XA */
} arrest_dare_report_t;

/** Solver options. Pass NULL to any function taking them for the defaults (OPTS_INIT). */
typedef struct {
    int max_iter;    /**< cap on doubling steps, >= 1 (default ARREST_DARE_MAX_ITER) */
    double tol;      /**< convergence tolerance, > 0 (default ARREST_DARE_TOL) */
    double res_max;  /**< largest relative residual accepted, > 0 (ARREST_DARE_RES_MAX) */
    int skip_checks; /**< 1: skip the definiteness, stabilisability and detectability checks (tests
                          and experts only; sizes, finiteness and symmetry are always checked) */
} arrest_dare_opts_t;

/** Default options. */
#define ARREST_DARE_OPTS_INIT { ARREST_DARE_MAX_ITER, ARREST_DARE_TOL, ARREST_DARE_RES_MAX, 0 }

/** A full LQG design problem, eq. (2)-(3): n states, m inputs, p outputs. */
typedef struct {
    arrest_dare_mat_t a;   /**< n x n state transition */
    arrest_dare_mat_t b;   /**< n x m input matrix */
    arrest_dare_mat_t c;   /**< p x n observation matrix */
    arrest_dare_mat_t q;   /**< n x n state weight, symmetric PSD */
    arrest_dare_mat_t h;   /**< m x m control weight, symmetric PD */
    arrest_dare_mat_t szz; /**< n x n system noise covariance S_ZZ, symmetric PSD */
    arrest_dare_mat_t sww; /**< p x p observation noise covariance S_WW, symmetric PD */
} arrest_dare_lqg_problem_t;

/** A solved LQG design. */
typedef struct {
    arrest_dare_mat_t x;          /**< n x n control DARE solution */
    arrest_dare_mat_t p;          /**< n x n filter DARE solution (a-priori error covariance) */
    arrest_dare_mat_t k;          /**< n x p Kalman gain, filter form P C'(C P C' + S_WW)^-1 */
    arrest_dare_mat_t l;          /**< m x n LQR gain (B'XB + H)^-1 B'XA */
    arrest_dare_report_t control; /**< control DARE; rho = spectral radius of A - B L */
    arrest_dare_report_t filter;  /**< filter DARE; rho = spectral radius of (I - K C) A */
    arrest_dare_fault_t fault;    /**< the first refusal or failure; ARREST_DARE_OK on success */
} arrest_dare_lqg_t;

/** Observation-speed strategy of Section V-C, which selects S_WW of eq. (15). */
typedef enum {
    ARREST_DARE_OPTIMISTIC = 0, /**< S_WW = diag(4, 2, 1) */
    ARREST_DARE_PRAGMATIC = 1   /**< S_WW = [[1, vl, 0], [vl, vf^2, 0], [0, 0, 0.1]] */
} arrest_dare_strategy_t;

/** Parameters of one ARREST design. */
typedef struct {
    const char *name;  /**< "emulation", "prototype", ... */
    double dt_s;       /**< delta t of eq. (5), seconds, > 0 */
    double vl_max_mps; /**< v_L^max, m/s, > 0 */
    double vf_max_mps; /**< v_F^max, m/s, > 0 */
} arrest_dare_design_t;

/**
 * @brief Set a matrix to rows x cols zeros.
 * @param[out] m     the matrix
 * @param[in]  rows  1..ARREST_DARE_MAX
 * @param[in]  cols  1..ARREST_DARE_MAX
 * @return ARREST_OK; ARREST_ERR_NULL; ARREST_ERR_RANGE if a size is outside 1..ARREST_DARE_MAX
 *         (m is then 0 x 0)
 */
arrest_err_t arrest_dare_mat_init(arrest_dare_mat_t *m, int rows, int cols);

/**
 * @brief Check that a DARE has a unique stabilising solution the doubling finds, before solving.
 *
 * In this order: sizes (A n x n, B n x m, Q n x n, R m x m), finiteness of every element,
 * symmetry of Q and R, Q positive semi-definite, R positive definite, (A, B) stabilisable,
 * (A, Q) detectable (every mode of A that Q does not weigh is stable).
 *
 * @param[in]  a      n x n state transition
 * @param[in]  b      n x m input matrix
 * @param[in]  q      n x n weight, symmetric positive semi-definite
 * @param[in]  r      m x m weight, symmetric positive definite
 * @param[out] fault  the first condition violated; may be NULL
 * @return ARREST_OK; ARREST_ERR_NULL; ARREST_ERR_RANGE (BAD_SIZE); ARREST_ERR_NONFINITE;
 *         ARREST_ERR_PARAM (ASYMMETRIC, NOT_PSD, NOT_PD, NOT_STABILISABLE, NOT_DETECTABLE);
 *         ARREST_ERR_TIMEOUT (EIG_FAILED)
 */
arrest_err_t arrest_dare_check(const arrest_dare_mat_t *a, const arrest_dare_mat_t *b,
                               const arrest_dare_mat_t *q, const arrest_dare_mat_t *r,
                               arrest_dare_fault_t *fault);

/**
 * @brief Solve X = A'XA - A'XB (B'XB + R)^-1 B'XA + Q for the stabilising solution.
 *
 * Runs arrest_dare_check() (unless opts->skip_checks), then the doubling algorithm, then Newton
 * refinement steps while they reduce the residual; then verifies that the relative residual is at
 * most opts->res_max and that the closed loop A - B (B'XB + R)^-1 B'XA has spectral radius < 1.
 *
 * @param[in]  a     n x n state transition
 * @param[in]  b     n x m input matrix
 * @param[in]  q     n x n weight, symmetric PSD (used as (Q + Q')/2)
 * @param[in]  r     m x m weight, symmetric PD (used as (R + R')/2)
 * @param[in]  opts  NULL for the defaults
 * @param[out] x     n x n solution, symmetric; all zeros (n x n, or 0 x 0 for bad sizes) after
 *                   a failure. Must not alias an input.
 * @param[out] rep   iterations, change, residual, rho and the fault; may be NULL
 * @return ARREST_OK; the codes of arrest_dare_check(); ARREST_ERR_PARAM for bad opts,
 *         NOT_STABILISING or SINGULAR; ARREST_ERR_TIMEOUT for NO_CONVERGENCE, INACCURATE or
 *         EIG_FAILED
 */
arrest_err_t arrest_dare_solve(const arrest_dare_mat_t *a, const arrest_dare_mat_t *b,
                               const arrest_dare_mat_t *q, const arrest_dare_mat_t *r,
                               const arrest_dare_opts_t *opts, arrest_dare_mat_t *x,
                               arrest_dare_report_t *rep);

/**
 * @brief Steady-state LQG design: both DAREs, both gains, both closed-loop spectral radii.
 *
 * Checks both problems (control first) before solving either. The filter DARE is solved as
 * (A', C', S_ZZ, S_WW); its faults are named in the problem's terms: "(A, C)" not detectable,
 * "(A, S_ZZ)" not stabilisable, "S_WW" not positive definite...
 *
 * @param[in]  pb    the problem
 * @param[in]  opts  NULL for the defaults
 * @param[out] out   X, P, K, L, reports; on failure all matrices are zeros of their sizes (0 x 0
 *                   if the sizes were invalid) and out->fault says why
 * @return ARREST_OK; the codes of arrest_dare_solve()
 */
arrest_err_t arrest_dare_lqg(const arrest_dare_lqg_problem_t *pb, const arrest_dare_opts_t *opts,
                             arrest_dare_lqg_t *out);

/**
 * @brief Build the ARREST problem of eq. (5), (14), (15) for one design and strategy.
 *
 * A = [[1, -dt, 0], [0, 1, 0], [0, 0, 1]], B = [[0, -dt, 0], [0, 1, 0], [0, 0, -1]], C = I,
 * Q = diag(10 vl, 0.1, 1), H = I, S_ZZ = I, S_WW per strategy (see arrest_dare_strategy_t).
 *
 * @param[in]  strategy  ARREST_DARE_OPTIMISTIC or ARREST_DARE_PRAGMATIC
 * @param[in]  dt        delta t, s: finite, > 0
 * @param[in]  vl        v_L^max, m/s: finite, > 0
 * @param[in]  vf        v_F^max, m/s: finite, > 0; the Pragmatic S_WW needs vf > vl
 * @param[out] pb        the problem; all matrices 3 x 3 zeros after a failure
 * @param[out] fault     why it failed (BAD_PARAM, PRAGMATIC_SWW); may be NULL
 * @return ARREST_OK; ARREST_ERR_NULL; ARREST_ERR_PARAM
 */
arrest_err_t arrest_dare_arrest_problem(arrest_dare_strategy_t strategy, double dt, double vl,
                                        double vf, arrest_dare_lqg_problem_t *pb,
                                        arrest_dare_fault_t *fault);

/**
 * @brief The ARREST gains for one design and strategy: the C API host tools use at start-up.
 *
 * arrest_dare_arrest_problem() followed by arrest_dare_lqg() with default options.
 *
 * @param[in]  strategy  as for arrest_dare_arrest_problem()
 * @param[in]  dt        as for arrest_dare_arrest_problem()
 * @param[in]  vl        as for arrest_dare_arrest_problem()
 * @param[in]  vf        as for arrest_dare_arrest_problem()
 * @param[out] k       Kalman gain, filter form (eq. (4)); zeros after a failure
 * @param[out] l       LQR gain (u = -L s); zeros after a failure
 * @param[out] design  the whole design (X, P, reports, fault); may be NULL
 * @return ARREST_OK; ARREST_ERR_NULL; the codes of arrest_dare_arrest_problem() and
 *         arrest_dare_lqg()
 */
arrest_err_t arrest_dare_arrest_gains(arrest_dare_strategy_t strategy, double dt, double vl,
                                      double vf, double k[3][3], double l[3][3],
                                      arrest_dare_lqg_t *design);

/**
 * @brief Look up a shipped design by name.
 *
 * "emulation": dt = 1 s, v_L^max = 1 m/s, v_F^max = 1.8 m/s (Section VII);
 * "prototype": dt = 4 s, v_F^max = 0.10 m/s, v_L^max = v_F^max / 1.8 (Section VIII).
 *
 * @param[in]  name  design name
 * @param[out] out   the design; name "" and zeros if not found
 * @return ARREST_OK; ARREST_ERR_NULL; ARREST_ERR_RANGE if no design has that name
 */
arrest_err_t arrest_dare_design_find(const char *name, arrest_dare_design_t *out);

/**
 * @brief The shipped designs, in a fixed order.
 * @param[in] i  0, 1, ...
 * @return the i-th design, or NULL past the last
 */
const arrest_dare_design_t *arrest_dare_design_get(int i);

/**
 * @brief Eigenvalues of a general square matrix (Hessenberg reduction, shifted complex QR).
 * @param[in]  m   n x n matrix
 * @param[out] re  real parts, n entries (ARREST_DARE_MAX is always enough)
 * @param[out] im  imaginary parts, n entries
 * @return n on success; ARREST_ERR_NULL; ARREST_ERR_RANGE (not square or bad size);
 *         ARREST_ERR_NONFINITE; ARREST_ERR_TIMEOUT if the QR iteration did not converge
 *         (re, im then zeros)
 */
arrest_err_t arrest_dare_eig(const arrest_dare_mat_t *m, double re[ARREST_DARE_MAX],
                             double im[ARREST_DARE_MAX]);

/**
 * @brief Spectral radius max |lambda_i| of a square matrix.
 * @param[in]  m    n x n matrix
 * @param[out] rho  the spectral radius; 0 after a failure
 * @return ARREST_OK; the error codes of arrest_dare_eig()
 */
arrest_err_t arrest_dare_spectral_radius(const arrest_dare_mat_t *m, double *rho);

/**
 * @brief Short name of a reason ("not positive definite", ...).
 * @return a static string, never NULL
 */
const char *arrest_dare_reason_str(arrest_dare_reason_t reason);


#ifdef __cplusplus
}
#endif

#endif /* ARREST_DARE_H */
