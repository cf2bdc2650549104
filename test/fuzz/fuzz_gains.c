/*
 * Fuzz target: arrest-gains' problem-file reader, read_problem() of cli/gains/arrest-gains.c (static
 * there: this file includes arrest-gains.c with its main renamed, so the reader is the shipped
 * one), then the solver (arrest_dare_lqg, src/host/dare_*.c) on what it read and the tool's output
 * writers (report, JSON, C header, --print-problem) on the result.
 *
 * Invariants: the reader returns 0 or -1; a problem it accepts has all seven matrices with sizes
 * 1..8; the solver returns a documented code and, on success, finite gains of the right sizes,
 * residuals within res_max and both closed loops stable; the --print-problem text of an accepted
 * problem reads back as the same matrices, bit for bit.
 */
#define main gains_main
#include "../../cli/gains/arrest-gains.c"
#undef main

#include <math.h>

#include "fuzz_common.h"

static FILE *devnull;
static char second_path[256];

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_keep_stderr();
    devnull = fopen("/dev/null", "w");
    FUZZ_CHECK(devnull != NULL);
    (void)fuzz_scratch(second_path, sizeof(second_path)); /* kept open for the process */
    return 0;
}

static void check_mat(const arrest_dare_mat_t *m, int rows, int cols)
{
    int i, j;
    FUZZ_CHECK(m->rows == rows && m->cols == cols);
    for (i = 0; i < rows; i++) {
        for (j = 0; j < cols; j++) {
            FUZZ_CHECK(isfinite(m->v[i][j]));
        }
    }
}

static int same_mat(const arrest_dare_mat_t *a, const arrest_dare_mat_t *b)
{
    int i, j;
    if (a->rows != b->rows || a->cols != b->cols) {
        return 0;
    }
    for (i = 0; i < a->rows; i++) {
        for (j = 0; j < a->cols; j++) {
            if (memcmp(&a->v[i][j], &b->v[i][j], sizeof(double)) != 0) {
                return 0;
            }
        }
    }
    return 1;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static pfile_t pfz, back;
    static run_t rn;
    arrest_dare_opts_t opts = ARREST_DARE_OPTS_INIT;
    const char *path = fuzz_file(data, size);
    const arrest_dare_lqg_problem_t *pb = &pfz.pb;
    arrest_dare_lqg_t *sol;
    arrest_err_t e;
    int i, n, m, p;

    if (read_problem(path, &pfz) != 0) {
        return 0;
    }
    for (i = 0; i < N_MATS; i++) {
        const arrest_dare_mat_t *mm = pfile_mat(&pfz, i);
        FUZZ_CHECK(mm->rows >= 1 && mm->rows <= ARREST_DARE_MAX);
        FUZZ_CHECK(mm->cols >= 1 && mm->cols <= ARREST_DARE_MAX);
    }
    memset(&rn, 0, sizeof(rn));
    snprintf(rn.command, sizeof(rn.command), "arrest-gains --problem fuzz");
    snprintf(rn.design, sizeof(rn.design), "%s", pfz.design);
    rn.preset_mode = 0;
    rn.njobs = 1;
    rn.job[0].strategy = NULL;
    rn.job[0].pb = pfz.pb;
    sol = &rn.job[0].sol;
    e = arrest_dare_lqg(&rn.job[0].pb, &opts, sol);
    if (e != ARREST_OK) {
        FUZZ_CHECK(e == ARREST_ERR_RANGE || e == ARREST_ERR_NONFINITE || e == ARREST_ERR_PARAM ||
                   e == ARREST_ERR_TIMEOUT);
        FUZZ_CHECK(sol->fault.reason != ARREST_DARE_OK && sol->fault.what != NULL);
        print_fault(&rn, &pfz, &rn.job[0]);
        return 0;
    }
    n = pb->a.rows;
    m = pb->b.cols;
    p = pb->c.rows;
    check_mat(&sol->x, n, n);
    check_mat(&sol->p, n, n);
    check_mat(&sol->k, n, p);
    check_mat(&sol->l, m, n);
    FUZZ_CHECK(sol->control.residual <= opts.res_max && sol->filter.residual <= opts.res_max);
    FUZZ_CHECK(sol->control.rho < 1.0 && sol->filter.rho < 1.0);

    print_report(devnull, &rn);
    print_json(devnull, &rn);
    write_header(devnull, &rn, "FUZZ_GAINS", "FUZZ_GAINS_H");
    {
        FILE *f = fopen(second_path, "w");
        FUZZ_CHECK(f != NULL);
        print_problem(f, &rn, &rn.job[0]);
        FUZZ_CHECK(fclose(f) == 0);
    }
    FUZZ_CHECK(read_problem(second_path, &back) == 0);
    for (i = 0; i < N_MATS; i++) {
        FUZZ_CHECK(same_mat(pfile_mat(&pfz, i), pfile_mat(&back, i)));
    }
    FUZZ_CHECK(strcmp(back.design, pfz.design) == 0);
    return 0;
}
