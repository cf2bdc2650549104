/*
 * arrest-gains: solve the LQG Riccati equations offline (src/host/dare_*.c) and print the gains,
 * or emit the C header that firmware compiles in. See `arrest-gains --help` and docs/gains.md.
 *
 * Exit status: 0 success, 1 refused or unsolvable problem / unreadable file, 2 usage error.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "arrest/dare.h"
#include "cliopt.h"
#include "cliutil.h"
#include "dare_text.h"

#define PROG "arrest-gains"
#define VERSION ARREST_VERSION

#define EXIT_REFUSED 1
#define EXIT_USAGE 2

/* ---------------------------------------------------------------------------------------- */
/* Help                                                                                     */

static void usage(void);

/* "PROG: message" + the --help hint on stderr, exit 2 (EXIT_USAGE) */
#define usage_error(...) cli_usage_error(PROG, __VA_ARGS__)

/* ---------------------------------------------------------------------------------------- */
/* Numbers                                                                                  */

/* The shortest %.Ng (N = 15..17) that reads back as the same double. */
static void fmt_short(char *buf, size_t size, double v)
{
    int prec;
    for (prec = 15; prec <= 17; prec++) {
        snprintf(buf, size, "%.*g", prec, v);
        if (strtod(buf, NULL) == v) {
            return;
        }
    }
}

/* A C floating literal: the shortest round-trip form, with ".0" if it looks like an integer. */
static void fmt_c_double(char *buf, size_t size, double v)
{
    fmt_short(buf, size, v);
    if (strpbrk(buf, ".eEn") == NULL) {
        strncat(buf, ".0", size - strlen(buf) - 1);
    }
}

static int parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    *out = strtod(s, &end);
    return end != s && *end == '\0';
}

/* ---------------------------------------------------------------------------------------- */
/* Problem files                                                                            */

#define N_MATS 7
static const char *const mat_names[N_MATS] = { "A", "B", "C", "Q", "H", "S_ZZ", "S_WW" };

typedef struct {
    arrest_dare_lqg_problem_t pb;
    int line[N_MATS]; /* where each matrix starts; 0 = not given */
    int row_line[N_MATS][ARREST_DARE_MAX]; /* where each row was read */
    char design[64];
    const char *path;
} pfile_t;

/* Matrix i of a problem, in the order of mat_names */
static arrest_dare_mat_t *problem_mat(arrest_dare_lqg_problem_t *pb, int i)
{
    arrest_dare_mat_t *m[N_MATS];
    m[0] = &pb->a;
    m[1] = &pb->b;
    m[2] = &pb->c;
    m[3] = &pb->q;
    m[4] = &pb->h;
    m[5] = &pb->szz;
    m[6] = &pb->sww;
    return m[i];
}

static const arrest_dare_mat_t *problem_mat_c(const arrest_dare_lqg_problem_t *pb, int i)
{
    return problem_mat((arrest_dare_lqg_problem_t *)pb, i); /* read only */
}

static arrest_dare_mat_t *pfile_mat(pfile_t *pf, int i)
{
    return problem_mat(&pf->pb, i);
}

static void file_error(const char *path, int line, const char *fmt, const char *a, const char *b)
{
    if (line > 0) {
        fprintf(stderr, "%s:%d: ", path, line);
    } else {
        fprintf(stderr, "%s: ", path);
    }
    fprintf(stderr, fmt, a, b);
    fputc('\n', stderr);
}

/* Split a line into whitespace-separated words, ending it at '#'. */
static int split(char *line, char **words, int max)
{
    int n = 0;
    char *p = strchr(line, '#');
    if (p != NULL) {
        *p = '\0';
    }
    p = line;
    for (;;) {
        while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n') {
            p++;
        }
        if (*p == '\0') {
            return n;
        }
        if (n == max) {
            return max + 1;
        }
        words[n++] = p;
        while (*p != '\0' && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n') {
            p++;
        }
        if (*p != '\0') {
            *p++ = '\0';
        }
    }
}

#define MAX_WORDS 16

/* The next line with words on it; 0 at end of file, -1 on a line too long. */
static int next_words(FILE *f, int *lineno, char *buf, size_t size, char **words, int *nw)
{
    while (fgets(buf, (int)size, f) != NULL) {
        (*lineno)++;
        if (strchr(buf, '\n') == NULL && !feof(f)) {
            return -1;
        }
        *nw = split(buf, words, MAX_WORDS);
        if (*nw > 0) {
            return 1;
        }
    }
    return 0;
}

static int parse_size(const char *s, int *out)
{
    char *end;
    long v;
    errno = 0;
    v = strtol(s, &end, 10);
    if (end == s || *end != '\0' || errno != 0 || v < 1 || v > ARREST_DARE_MAX) {
        return 0;
    }
    *out = (int)v;
    return 1;
}

/* Read a problem file; 0 on success, -1 after printing "FILE:LINE: message". */
static int read_problem(const char *path, pfile_t *pf)
{
    char buf[1024], *w[MAX_WORDS + 1];
    int lineno = 0, nw, got, i;
    FILE *f;
    const char *shown = strcmp(path, "-") == 0 ? "<stdin>" : path;

    memset(pf, 0, sizeof *pf);
    pf->path = shown;
    if (strcmp(path, "-") == 0) {
        f = stdin;
    } else {
        const char *base = strrchr(path, '/');
        f = fopen(path, "r");
        if (f == NULL) {
            file_error(shown, 0, "cannot open: %s%s", strerror(errno), "");
            return -1;
        }
        snprintf(pf->design, sizeof pf->design, "%s", base != NULL ? base + 1 : path);
    }
    if (pf->design[0] == '\0') {
        snprintf(pf->design, sizeof pf->design, "stdin");
    }
    while ((got = next_words(f, &lineno, buf, sizeof buf, w, &nw)) == 1) {
        int idx = -1, rows = 0, cols = 0, kind = 0, r, c, start = lineno;
        arrest_dare_mat_t *m;
        if (strcmp(w[0], "design") == 0) {
            if (nw != 2) {
                file_error(shown, lineno, "expected 'design NAME'%s%s", "", "");
                goto fail;
            }
            snprintf(pf->design, sizeof pf->design, "%s", w[1]);
            continue;
        }
        for (i = 0; i < N_MATS; i++) {
            if (strcmp(w[0], mat_names[i]) == 0) {
                idx = i;
            }
        }
        if (idx < 0) {
            file_error(shown, lineno,
                       "unknown name '%s' (expected design, A, B, C, Q, H, S_ZZ or S_WW)%s", w[0],
                       "");
            goto fail;
        }
        if (pf->line[idx] != 0) {
            file_error(shown, lineno, "%s given twice%s", w[0], "");
            goto fail;
        }
        if (nw == 3 && (strcmp(w[1], "diag") == 0 || strcmp(w[1], "eye") == 0)) {
            kind = w[1][0] == 'd' ? 1 : 2;
            if (!parse_size(w[2], &rows)) {
                file_error(shown, lineno, "size '%s' is not an integer in 1..8%s", w[2], "");
                goto fail;
            }
            cols = rows;
        } else if (nw == 3) {
            if (!parse_size(w[1], &rows) || !parse_size(w[2], &cols)) {
                file_error(shown, lineno, "size '%s %s' is not two integers in 1..8", w[1], w[2]);
                goto fail;
            }
        } else {
            file_error(shown, lineno, "expected '%s ROWS COLS', '%s diag N' or '%s eye N'", w[0],
                       w[0]);
            goto fail;
        }
        m = pfile_mat(pf, idx);
        arrest_dare_mat_init(m, rows, cols);
        pf->line[idx] = start;
        if (kind == 2) {
            for (r = 0; r < rows; r++) {
                m->v[r][r] = 1.0;
                pf->row_line[idx][r] = start;
            }
            continue;
        }
        for (r = 0; r < (kind == 1 ? 1 : rows); r++) {
            char count[16];
            got = next_words(f, &lineno, buf, sizeof buf, w, &nw);
            if (got <= 0) {
                file_error(shown, lineno, got < 0 ? "line too long%s%s" : "%s ends early%s",
                           got < 0 ? "" : mat_names[idx], "");
                goto fail;
            }
            if (nw != cols) {
                snprintf(count, sizeof count, "%d", nw > MAX_WORDS ? MAX_WORDS + 1 : nw);
                file_error(shown, lineno, "%s: wrong number of elements on this row (%s)",
                           mat_names[idx], count);
                goto fail;
            }
            for (c = 0; c < (kind == 1 ? rows : 1); c++) {
                pf->row_line[idx][kind == 1 ? c : r] = lineno;
            }
            for (c = 0; c < cols; c++) {
                double v;
                if (!parse_double(w[c], &v)) {
                    file_error(shown, lineno, "'%s' is not a number%s", w[c], "");
                    goto fail;
                }
                if (kind == 1) {
                    m->v[c][c] = v;
                } else {
                    m->v[r][c] = v;
                }
            }
        }
    }
    if (got < 0) {
        file_error(shown, lineno, "line too long%s%s", "", "");
        goto fail;
    }
    if (ferror(f)) {
        file_error(shown, lineno, "read error: %s%s", strerror(errno), "");
        goto fail;
    }
    for (i = 0; i < N_MATS; i++) {
        if (pf->line[i] == 0) {
            file_error(shown, 0, "matrix %s is missing%s", mat_names[i], "");
            goto fail;
        }
    }
    if (f != stdin) {
        fclose(f);
    }
    return 0;
fail:
    if (f != stdin) {
        fclose(f);
    }
    return -1;
}

/* ---------------------------------------------------------------------------------------- */
/* Designs to solve                                                                         */

typedef struct {
    const char *strategy;        /* "optimistic", "pragmatic", or NULL for a problem file */
    arrest_dare_lqg_problem_t pb;
    arrest_dare_lqg_t sol;
} job_t;

typedef struct {
    int preset_mode;             /* 1: ARREST model; 0: problem file */
    char design[64];
    double dt, vl, vf;
    char command[2048];          /* the command line, for the header */
    int njobs;
    job_t job[2];
} run_t;

static void print_fault(const run_t *run, const pfile_t *pf, const job_t *job)
{
    char msg[256];
    dare_fault_text(&job->sol.fault, msg, sizeof msg);
    if (!run->preset_mode) {
        int i;
        const arrest_dare_fault_t *f = &job->sol.fault;
        for (i = 0; i < N_MATS; i++) {
            if (strcmp(f->what, mat_names[i]) == 0) {
                /* the row of the element concerned, else the matrix's first line */
                int at = pf->line[i];
                if ((f->reason == ARREST_DARE_NONFINITE || f->reason == ARREST_DARE_ASYMMETRIC) &&
                    f->row >= 0 && f->row < ARREST_DARE_MAX && pf->row_line[i][f->row] > 0) {
                    at = pf->row_line[i][f->row];
                }
                fprintf(stderr, "%s:%d: %s\n", pf->path, at, msg);
                return;
            }
        }
        fprintf(stderr, "%s: %s\n", pf->path, msg);
        return;
    }
    fprintf(stderr, PROG ": %s\n", msg);
}

/* ---------------------------------------------------------------------------------------- */
/* Report                                                                                   */

static void print_mat(FILE *out, const char *name, const arrest_dare_mat_t *m)
{
    int i, j;
    for (i = 0; i < m->rows; i++) {
        if (i == 0) {
            fprintf(out, "  %-4s = [", name);
        } else {
            fprintf(out, "%9s[", "");
        }
        for (j = 0; j < m->cols; j++) {
            fprintf(out, " %13.6g", m->v[i][j]);
        }
        fputs(" ]\n", out);
    }
}

/* One DARE of the report: its solution, its gain and the closed loop's spectral radius */
static void print_dare(FILE *out, const char *title, const arrest_dare_report_t *r,
                       const char *xname, const arrest_dare_mat_t *x, const char *gain_text,
                       const char *gname, const arrest_dare_mat_t *g, const char *loop)
{
    fprintf(out, "\n%s: %d doubling + %d Newton steps, relative residual %.3g\n", title,
            r->iterations, r->refinements, r->residual);
    print_mat(out, xname, x);
    fputs(gain_text, out);
    print_mat(out, gname, g);
    fprintf(out, "  spectral radius of %s: %.12g (%s)\n", loop, r->rho,
            r->rho < 1.0 ? "stable" : "UNSTABLE");
}

static void print_report(FILE *out, const run_t *run)
{
    int i, j;
    for (j = 0; j < run->njobs; j++) {
        const job_t *jb = &run->job[j];
        const arrest_dare_lqg_t *s = &jb->sol;
        if (j > 0) {
            fputc('\n', out);
        }
        if (run->preset_mode) {
            fprintf(out, "LQG design '%s', %s strategy: dt = %g s, v_L^max = %g m/s, "
                         "v_F^max = %g m/s\n",
                    run->design, jb->strategy, run->dt, run->vl, run->vf);
        } else {
            fprintf(out, "LQG design '%s': n = %d states, m = %d inputs, p = %d outputs\n",
                    run->design, jb->pb.a.rows, jb->pb.b.cols, jb->pb.c.rows);
        }
        fputs("\nProblem\n", out);
        for (i = 0; i < N_MATS; i++) {
            print_mat(out, mat_names[i], problem_mat_c(&jb->pb, i));
        }
        print_dare(out, "Control DARE X = A'XA - A'XB(B'XB + H)^-1 B'XA + Q", &s->control, "X",
                   &s->x, "  L = (B'XB + H)^-1 B'XA, u = -L s:\n", "L", &s->l, "A - BL");
        print_dare(out, "Filter DARE P = APA' - APC'(CPC' + S_WW)^-1 CPA' + S_ZZ", &s->filter,
                   "P", &s->p, "  K = P C'(C P C' + S_WW)^-1 (filter form, eq. (4)):\n", "K",
                   &s->k, "(I - KC)A");
    }
}

/* ---------------------------------------------------------------------------------------- */
/* JSON                                                                                     */

static void json_str(FILE *out, const char *s)
{
    fputc('"', out);
    for (; *s != '\0'; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') {
            fprintf(out, "\\%c", c);
        } else if (c < 0x20) {
            fprintf(out, "\\u%04x", c);
        } else {
            fputc(c, out);
        }
    }
    fputc('"', out);
}

/* The rows of m, comma-separated, each as OPEN elements CLOSE; an element is printed with fmt
 * (one %.17g conversion: the exact double) */
static void mat_rows(FILE *out, const arrest_dare_mat_t *m, const char *open, const char *fmt,
                     const char *close)
{
    int i, j;
    for (i = 0; i < m->rows; i++) {
        fputs(i > 0 ? ", " : "", out);
        fputs(open, out);
        for (j = 0; j < m->cols; j++) {
            fputs(j > 0 ? ", " : "", out);
            fprintf(out, fmt, m->v[i][j]);
        }
        fputs(close, out);
    }
}

static void json_mat(FILE *out, const arrest_dare_mat_t *m)
{
    fputc('[', out);
    mat_rows(out, m, "[", "%.17g", "]");
    fputc(']', out);
}

static void json_job(FILE *out, const run_t *run, const job_t *jb, const char *indent)
{
    const arrest_dare_lqg_t *s = &jb->sol;
    fprintf(out, "{\n%s  \"design\": ", indent);
    json_str(out, run->design);
    if (run->preset_mode) {
        fprintf(out, ",\n%s  \"strategy\": ", indent);
        json_str(out, jb->strategy);
        fprintf(out, ",\n%s  \"dt\": %.17g,\n%s  \"vl_max\": %.17g,\n%s  \"vf_max\": %.17g", indent,
                run->dt, indent, run->vl, indent, run->vf);
    }
    fprintf(out, ",\n%s  \"X\": ", indent);
    json_mat(out, &s->x);
    fprintf(out, ",\n%s  \"P\": ", indent);
    json_mat(out, &s->p);
    fprintf(out, ",\n%s  \"K\": ", indent);
    json_mat(out, &s->k);
    fprintf(out, ",\n%s  \"L\": ", indent);
    json_mat(out, &s->l);
    fprintf(out, ",\n%s  \"residual_control\": %.17g", indent, s->control.residual);
    fprintf(out, ",\n%s  \"residual_filter\": %.17g", indent, s->filter.residual);
    fprintf(out, ",\n%s  \"rho_control\": %.17g", indent, s->control.rho);
    fprintf(out, ",\n%s  \"rho_filter\": %.17g", indent, s->filter.rho);
    fprintf(out, ",\n%s  \"iterations_control\": %d", indent, s->control.iterations);
    fprintf(out, ",\n%s  \"iterations_filter\": %d", indent, s->filter.iterations);
    fprintf(out, ",\n%s  \"refinements_control\": %d", indent, s->control.refinements);
    fprintf(out, ",\n%s  \"refinements_filter\": %d\n%s}", indent, s->filter.refinements, indent);
}

static void print_json(FILE *out, const run_t *run)
{
    int j;
    if (run->njobs == 1) {
        json_job(out, run, &run->job[0], "");
        fputc('\n', out);
        return;
    }
    fputs("{\n", out);
    for (j = 0; j < run->njobs; j++) {
        fprintf(out, "  \"%s\": ", run->job[j].strategy);
        json_job(out, run, &run->job[j], "  ");
        fputs(j + 1 < run->njobs ? ",\n" : "\n", out);
    }
    fputs("}\n", out);
}

/* ---------------------------------------------------------------------------------------- */
/* C header                                                                                 */

/* Text safe inside a C comment. */
static void comment_text(FILE *out, const char *s)
{
    for (; *s != '\0'; s++) {
        fputc(*s, out);
        if (*s == '*' && s[1] == '/') {
            fputc(' ', out);
        }
    }
}

static void c_string(FILE *out, const char *s)
{
    fputc('"', out);
    for (; *s != '\0'; s++) {
        if (*s == '"' || *s == '\\') {
            fputc('\\', out);
        }
        fputc(*s, out);
    }
    fputc('"', out);
}

static void comment_mat(FILE *out, const char *name, const arrest_dare_mat_t *m)
{
    char num[40];
    int i, j;
    fprintf(out, " *   %-5s = [", name);
    for (i = 0; i < m->rows; i++) {
        fputs(i > 0 ? "; " : "", out);
        for (j = 0; j < m->cols; j++) {
            fmt_short(num, sizeof num, m->v[i][j]);
            fprintf(out, j > 0 ? " %s" : "%s", num);
        }
    }
    fputs("]\n", out);
}

static void macro_gain(FILE *out, const char *prefix, const char *name,
                       const arrest_dare_mat_t *m)
{
    fprintf(out, "#define %s_%s { ", prefix, name);
    mat_rows(out, m, "{ ", "ARREST_R(%.17g)", " }");
    fputs(" }\n", out);
}

static void macro_double(FILE *out, const char *prefix, const char *name, double v)
{
    char num[40];
    fmt_c_double(num, sizeof num, v);
    fprintf(out, "#define %s_%s %s\n", prefix, name, num);
}

static void header_strategy(FILE *out, const char *prefix, const job_t *jb, int with_name)
{
    const arrest_dare_lqg_t *s = &jb->sol;
    if (with_name && jb->strategy != NULL) {
        fprintf(out, "#define %s_STRATEGY ", prefix);
        c_string(out, jb->strategy);
        fputc('\n', out);
    }
    macro_double(out, prefix, "RHO_CONTROL", s->control.rho);
    macro_double(out, prefix, "RHO_FILTER", s->filter.rho);
    macro_double(out, prefix, "RESIDUAL_CONTROL", s->control.residual);
    macro_double(out, prefix, "RESIDUAL_FILTER", s->filter.residual);
    fprintf(out, "#define %s_ITERATIONS_CONTROL %d\n", prefix, s->control.iterations);
    fprintf(out, "#define %s_ITERATIONS_FILTER %d\n", prefix, s->filter.iterations);
    macro_gain(out, prefix, "K", &s->k);
    macro_gain(out, prefix, "L", &s->l);
}

static void write_header(FILE *out, const run_t *run, const char *prefix, const char *guard)
{
    char num[3][40];
    int i, j;
    const job_t *j0 = &run->job[0];

    fprintf(out, "/*\n * Generated by " PROG " " VERSION ": do not edit.\n *\n *   command:  ");
    comment_text(out, run->command);
    fprintf(out, "\n *   design:   ");
    comment_text(out, run->design);
    fputc('\n', out);
    if (run->preset_mode) {
        fmt_short(num[0], sizeof num[0], run->dt);
        fmt_short(num[1], sizeof num[1], run->vl);
        fmt_short(num[2], sizeof num[2], run->vf);
        fprintf(out, " *   dt = %s s, v_L^max = %s m/s, v_F^max = %s m/s\n", num[0], num[1],
                num[2]);
        fputs(" *   ARREST model: A, B, C of eq. (5); Q = diag(10 v_L^max, 0.1, 1) (eq. (14)), "
              "H = I,\n *   S_ZZ = I, S_WW of eq. (15) for the strategy\n", out);
    }
    for (j = 0; j < run->njobs; j++) {
        const job_t *jb = &run->job[j];
        const arrest_dare_lqg_t *s = &jb->sol;
        fputs(" *\n", out);
        if (jb->strategy != NULL) {
            fprintf(out, " *   strategy %s:\n", jb->strategy);
        }
        for (i = j == 0 ? 0 : N_MATS - 1; i < N_MATS; i++) { /* S_WW: per strategy */
            comment_mat(out, mat_names[i], problem_mat_c(&jb->pb, i));
        }
        fprintf(out, " *   control DARE: rho(A - BL) = %.12g, relative residual %.3g, "
                     "%d doubling + %d Newton steps\n",
                s->control.rho, s->control.residual, s->control.iterations,
                s->control.refinements);
        fprintf(out, " *   filter DARE:  rho((I - KC)A) = %.12g, relative residual %.3g, "
                     "%d doubling + %d Newton steps\n",
                s->filter.rho, s->filter.residual, s->filter.iterations, s->filter.refinements);
    }
    fputs(" *\n * K: Kalman gain in filter form, K = P C'(C P C' + S_WW)^-1 (eq. (4)), n x p.\n"
          " * L: LQR gain (B'XB + H)^-1 B'XA, u = -L s, m x n. Elements are ARREST_R(x), the\n"
          " * library's real type (arrest/types.h), so float builds compile without warnings.\n"
          " */\n",
          out);
    fprintf(out, "#ifndef %s\n#define %s\n\n", guard, guard);
    fprintf(out, "#define %s_GENERATOR \"" PROG " " VERSION "\"\n", prefix);
    fprintf(out, "#define %s_COMMAND ", prefix);
    c_string(out, run->command);
    fprintf(out, "\n#define %s_DESIGN ", prefix);
    c_string(out, run->design);
    fputc('\n', out);
    if (run->preset_mode) {
        macro_double(out, prefix, "DT_S", run->dt);
        macro_double(out, prefix, "VL_MAX_MPS", run->vl);
        macro_double(out, prefix, "VF_MAX_MPS", run->vf);
    }
    fprintf(out, "#define %s_NX %d\n#define %s_NU %d\n#define %s_NY %d\n", prefix, j0->pb.a.rows,
            prefix, j0->pb.b.cols, prefix, j0->pb.c.rows);
    if (run->njobs == 1) {
        header_strategy(out, prefix, j0, 1);
    } else {
        for (j = 0; j < run->njobs; j++) {
            char sub[128];
            size_t k;
            snprintf(sub, sizeof sub, "%s_%s", prefix, run->job[j].strategy);
            for (k = strlen(prefix); sub[k] != '\0'; k++) {
                if (sub[k] >= 'a' && sub[k] <= 'z') {
                    sub[k] = (char)(sub[k] - 'a' + 'A');
                }
            }
            fprintf(out, "\n/* %s strategy */\n", run->job[j].strategy);
            header_strategy(out, sub, &run->job[j], 0);
        }
    }
    fprintf(out, "\n#endif /* %s */\n", guard);
}

/* Include guard from the file name: arrest_gains_table.h -> ARREST_GAINS_TABLE_H. */
static void make_guard(char *guard, size_t size, const char *path, const char *prefix)
{
    const char *base = strrchr(path, '/');
    size_t k = 0;
    base = base != NULL ? base + 1 : path;
    if (strcmp(path, "-") == 0) {
        snprintf(guard, size, "%s_H", prefix);
        return;
    }
    if (base[0] >= '0' && base[0] <= '9' && k + 1 < size) {
        guard[k++] = 'H';
        guard[k++] = '_';
    }
    for (; *base != '\0' && k + 1 < size; base++) {
        char c = *base;
        if (c >= 'a' && c <= 'z') {
            c = (char)(c - 'a' + 'A');
        } else if (!((c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9'))) {
            c = '_';
        }
        guard[k++] = c;
    }
    guard[k] = '\0';
}

static int same_content(const char *p1, const char *p2)
{
    FILE *f1 = fopen(p1, "rb"), *f2 = fopen(p2, "rb");
    int same = f1 != NULL && f2 != NULL;
    while (same) {
        int c1 = getc(f1), c2 = getc(f2);
        if (c1 != c2) {
            same = 0;
        } else if (c1 == EOF) {
            break;
        }
    }
    if (f1 != NULL) {
        fclose(f1);
    }
    if (f2 != NULL) {
        fclose(f2);
    }
    return same;
}

/* Write through a temporary file and rename, so that make never sees half a header. */
static int emit_header(const run_t *run, const char *path, const char *prefix)
{
    char guard[128], tmp[4096];
    FILE *out;
    make_guard(guard, sizeof guard, path, prefix);
    if (strcmp(path, "-") == 0) {
        write_header(stdout, run, prefix, guard);
        if (fflush(stdout) != 0 || ferror(stdout)) {
            fprintf(stderr, PROG ": write error on standard output: %s\n", strerror(errno));
            return -1;
        }
        return 0;
    }
    {
        /* rename only over a regular file: a device or fifo named as the output (/dev/null,
         * /dev/stdout ...) is written to directly, never replaced (docs/reliability.md, B4) */
        struct stat sb;
        if (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode)) {
            out = fopen(path, "w");
            if (out == NULL) {
                fprintf(stderr, PROG ": %s: %s\n", path, strerror(errno));
                return -1;
            }
            write_header(out, run, prefix, guard);
            if (fflush(out) != 0 || ferror(out)) {
                fprintf(stderr, PROG ": %s: write error: %s\n", path, strerror(errno));
                fclose(out);
                return -1;
            }
            if (fclose(out) != 0) {
                fprintf(stderr, PROG ": %s: write error: %s\n", path, strerror(errno));
                return -1;
            }
            return 0;
        }
    }
    snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid());
    out = fopen(tmp, "w");
    if (out == NULL) {
        fprintf(stderr, PROG ": %s: %s\n", tmp, strerror(errno));
        return -1;
    }
    write_header(out, run, prefix, guard);
    if (ferror(out) || fclose(out) != 0) {
        fprintf(stderr, PROG ": %s: write error\n", tmp);
        remove(tmp);
        return -1;
    }
    if (same_content(tmp, path)) {
        /* leave an identical header untouched: its time stamp does not change, so make does not
         * rebuild everything that includes it */
        remove(tmp);
        return 0;
    }
    if (rename(tmp, path) != 0) {
        fprintf(stderr, PROG ": %s: %s\n", path, strerror(errno));
        remove(tmp);
        return -1;
    }
    return 0;
}

/* ---------------------------------------------------------------------------------------- */
/* --print-problem                                                                          */

static void print_problem(FILE *out, const run_t *run, const job_t *jb)
{
    const arrest_dare_mat_t *m[N_MATS];
    char num[40];
    int i, r, c;
    for (i = 0; i < N_MATS; i++) {
        m[i] = problem_mat_c(&jb->pb, i);
    }
    fputs("# " PROG " problem file (docs/gains.md). Written by: ", out);
    fputs(run->command, out);
    fputc('\n', out);
    if (run->preset_mode) {
        fmt_short(num, sizeof num, run->dt);
        fprintf(out, "# ARREST model, %s strategy: dt = %s s", jb->strategy, num);
        fmt_short(num, sizeof num, run->vl);
        fprintf(out, ", v_L^max = %s m/s", num);
        fmt_short(num, sizeof num, run->vf);
        fprintf(out, ", v_F^max = %s m/s\n", num);
    }
    if (jb->strategy != NULL) {
        fprintf(out, "design %s-%s\n", run->design, jb->strategy);
    } else {
        fprintf(out, "design %s\n", run->design);
    }
    for (i = 0; i < N_MATS; i++) {
        fprintf(out, "%s %d %d\n", mat_names[i], m[i]->rows, m[i]->cols);
        for (r = 0; r < m[i]->rows; r++) {
            for (c = 0; c < m[i]->cols; c++) {
                fmt_short(num, sizeof num, m[i]->v[r][c]);
                fprintf(out, c > 0 ? " %s" : "%s", num);
            }
            fputc('\n', out);
        }
    }
}

/* ---------------------------------------------------------------------------------------- */

static void record_command(run_t *run, int argc, char **argv)
{
    size_t len = 0;
    int i;
    run->command[0] = '\0';
    /* the program is recorded by its name, not by the path it was run from, so that the
     * output does not depend on the build directory */
    for (i = 0; i < argc; i++) {
        const char *a = i == 0 ? PROG : argv[i];
        int quote = a[0] == '\0' || strpbrk(a, " \t\n'\"\\$`*?;&|<>()[]{}#~") != NULL;
        int n;
        if (quote) {
            /* single quotes; a ' inside becomes '\'' */
            char q[1024];
            size_t k = 0;
            const char *p;
            q[k++] = '\'';
            for (p = a; *p != '\0' && k + 6 < sizeof q; p++) {
                if (*p == '\'') {
                    memcpy(q + k, "'\\''", 4);
                    k += 4;
                } else {
                    q[k++] = *p;
                }
            }
            q[k++] = '\'';
            q[k] = '\0';
            n = snprintf(run->command + len, sizeof run->command - len, i > 0 ? " %s" : "%s", q);
        } else {
            n = snprintf(run->command + len, sizeof run->command - len, i > 0 ? " %s" : "%s", a);
        }
        if (n < 0 || (size_t)n >= sizeof run->command - len) {
            break;
        }
        len += (size_t)n;
    }
}

static int valid_prefix(const char *p)
{
    const char *s;
    if (!((p[0] >= 'A' && p[0] <= 'Z') || (p[0] >= 'a' && p[0] <= 'z'))) {
        return 0;
    }
    for (s = p; *s != '\0'; s++) {
        if (!((*s >= 'A' && *s <= 'Z') || (*s >= 'a' && *s <= 'z') || (*s >= '0' && *s <= '9') ||
              *s == '_')) {
            return 0;
        }
    }
    return strlen(p) < 64;
}

/* --prefix: a C identifier */
static void parse_prefix(const char *prog, const cli_opt_t *opt, const char *arg, void *base);

static const char *const strategy_names[] = { "optimistic", "pragmatic", "both", NULL };
enum { STRATEGY_BOTH = 2 };

/* The command line. */
typedef struct {
    const char *preset, *problem, *header, *name, *prefix;
    int strategy; /* in strategy_names */
    int have_strategy, have_dt, have_vl, have_vf, json, print_pb;
    double dt, vl, vf;
    arrest_dare_opts_t opts;
} gopts_t;

#define TO(f) CLI_TO(gopts_t, f)
#define SEEN(f) CLI_SEEN(gopts_t, f)
/* dt, v_L^max, v_F^max: any finite real; their range is the model's to check (exit 1 with the
 * model's words) */
#define MODEL_REAL .type = CLI_REAL, .lo = -HUGE_VAL, .hi = CLI_NO_MAX

static const cli_opt_t options[] = {
    { .name = "preset", .short_name = 'p', .metavar = "NAME", .type = CLI_STRING, TO(preset),
      .help = "a shipped design: 'emulation' (dt 1 s,\n"
              "v_L^max 1 m/s, v_F^max 1.8 m/s) or 'prototype'\n"
              "(dt 4 s, v_F^max 0.10 m/s, v_L^max = v_F^max / 1.8)" },
    { .name = "dt", .metavar = "S", MODEL_REAL, TO(dt), SEEN(have_dt),
      .help = "or the ARREST model with this delta t, seconds, ..." },
    { .name = "vl-max", .metavar = "M/S", MODEL_REAL, TO(vl), SEEN(have_vl),
      .help = "... this Leader speed bound v_L^max, m/s ..." },
    { .name = "vf-max", .metavar = "M/S", MODEL_REAL, TO(vf), SEEN(have_vf),
      .help = "... and TrackBot speed bound v_F^max, m/s\n"
              "[1.8 x --vl-max]" },
    { .name = "name", .metavar = "NAME", .type = CLI_STRING, TO(name),
      .help = "design name recorded in the output ['custom']" },
    { .name = "strategy", .short_name = 's', .metavar = "S", .def = "both", .type = CLI_CHOICE,
      .choices = strategy_names, TO(strategy), SEEN(have_strategy),
      .help = "optimistic, pragmatic or both; it\nselects S_WW" },
    { .name = "problem", .short_name = 'f', .metavar = "FILE", .type = CLI_STRING, TO(problem),
      .help = "or a general problem from FILE ('-': standard input)" },
    { .name = "json", .short_name = 'j', .type = CLI_FLAG, TO(json),
      .section = "\nOutput (a readable report on standard output by default):",
      .help = "JSON on standard output instead of the report" },
    { .name = "emit-header", .short_name = 'o', .metavar = "FILE", .type = CLI_STRING,
      TO(header),
      .help = "write a C header of the gains to FILE ('-': standard\n"
              "output) instead of the report" },
    { .name = "prefix", .metavar = "P", .def = "ARREST_GAINS", .type = CLI_CALL,
      .call = parse_prefix, .help = "macro prefix of the header" },
    { .name = "print-problem", .type = CLI_FLAG, TO(print_pb),
      .help = "print the problem in the --problem format and exit" },
    { .name = "max-iter", .metavar = "N", .type = CLI_INT, TO(opts.max_iter), .min = 1,
      .max = 100000, .help = "cap on doubling steps [100]" },
    { .name = "max-residual", .metavar = "R", .type = CLI_REAL, TO(opts.res_max), .lo_open = 1,
      .hi = 1e300,
      .help = "refuse solutions whose relative residual exceeds R\n[1e-8]" },
    { .name = "help", .short_name = 'h', .type = CLI_HELP, .help = "this help, then exit" },
    { .name = "version", .short_name = 'V', .type = CLI_VERSION, .help = "version, then exit" },
    { .name = NULL }
};

static void version(void)
{
    printf(PROG " (libarrest) " VERSION "\n");
}

static const cli_tool_t tool = { .prog = PROG, .opts = options, .help = usage,
                                  .version = version, .help_col = 25 };

static void parse_prefix(const char *prog, const cli_opt_t *opt, const char *arg, void *base)
{
    (void)prog;
    (void)opt;
    if (!valid_prefix(arg)) {
        usage_error("--prefix: '%s' is not a C identifier (letters, digits, _)", arg);
    }
    ((gopts_t *)base)->prefix = arg;
}

static void usage(void)
{
    fputs("Usage: " PROG " [OPTION]...\n"
          "Solve the discrete algebraic Riccati equations of an LQG design offline\n"
          "(structure-preserving doubling, double precision) and print the gains, or emit\n"
          "the C header of gains that firmware compiles in.\n"
          "\n"
          "Problem: an ARREST design (eq. (5), (14), (15) of the paper) or a problem file.\n",
          stdout);
    cli_opt_help(&tool, stdout);
    fputs("\n"
          "Model: A = [1 -dt 0; 0 1 0; 0 0 1], B = [0 -dt 0; 0 1 0; 0 0 -1], C = I,\n"
          "Q = diag(10 v_L^max, 0.1, 1), H = I, S_ZZ = I, and S_WW = diag(4, 2, 1)\n"
          "(optimistic) or [1 v_L^max 0; v_L^max (v_F^max)^2 0; 0 0 0.1] (pragmatic,\n"
          "which needs v_F^max > v_L^max).\n"
          "Gains: L = (B'XB + H)^-1 B'XA from the control DARE (A, B, Q, H), u = -L s;\n"
          "and the Kalman gain in filter form K = P C'(C P C' + S_WW)^-1 from the filter\n"
          "DARE (A', C', S_ZZ, S_WW), as eq. (4) uses it.\n"
          "\n"
          "Problem file: '#' starts a comment; blank lines are ignored. Each matrix is a\n"
          "line 'NAME ROWS COLS' followed by ROWS lines of COLS numbers, or 'NAME diag N'\n"
          "followed by one line of N numbers, or 'NAME eye N'. All seven of A (n x n),\n"
          "B (n x m), C (p x n), Q (n x n), H (m x m), S_ZZ (n x n) and S_WW (p x p) are\n"
          "required, each dimension 1..8. An optional line 'design NAME' names the\n"
          "design. Example:\n"
          "    design scalar-example\n"
          "    A 1 1\n"
          "    1\n"
          "    B 1 1\n"
          "    -1\n"
          "    C eye 1\n"
          "    Q diag 1\n"
          "    1\n"
          "    H eye 1\n"
          "    S_ZZ eye 1\n"
          "    S_WW eye 1\n"
          "\n"
          "Before solving, the problem is refused (exit 1, with the condition named) if\n"
          "a number is not finite; Q, H, S_ZZ or S_WW is not symmetric; Q or S_ZZ is not\n"
          "positive semi-definite; H or S_WW is not positive definite; (A, B) or\n"
          "(A, S_ZZ) is not stabilisable; or (A, C) or (A, Q) is not detectable.\n"
          "\n"
          "Exit status: 0 success; 1 refused or unsolvable problem, or a file error;\n"
          "2 usage error. Documentation: docs/gains.md.\n",
          stdout);
}

static void parse_args(int argc, char **argv, gopts_t *g)
{
    static const arrest_dare_opts_t dopts = ARREST_DARE_OPTS_INIT;
    memset(g, 0, sizeof(*g));
    g->opts = dopts; /* the solver's settings; --max-iter and --max-residual set two */
    cli_opt_parse(&tool, argc, argv, g, NULL, NULL);
}

/* Which problem: a problem file, a shipped design, or the ARREST model at given speeds. */
static void choose_problem(const gopts_t *g, run_t *run)
{
    if (g->problem != NULL) {
        if (g->preset != NULL || g->have_dt || g->have_vl || g->have_vf || g->have_strategy ||
            g->name != NULL) {
            usage_error("--problem excludes --preset, --dt, --vl-max, --vf-max, --strategy and "
                        "--name%s",
                        "");
        }
    } else if (g->preset != NULL) {
        arrest_dare_design_t des;
        if (g->have_dt || g->have_vl || g->have_vf || g->name != NULL) {
            usage_error("--preset excludes --dt, --vl-max, --vf-max and --name%s", "");
        }
        if (arrest_dare_design_find(g->preset, &des) != ARREST_OK) {
            usage_error("--preset: unknown design '%s' (emulation or prototype)", g->preset);
        }
        snprintf(run->design, sizeof run->design, "%s", des.name);
        run->dt = des.dt_s;
        run->vl = des.vl_max_mps;
        run->vf = des.vf_max_mps;
    } else if (g->have_dt || g->have_vl || g->have_vf) {
        if (!g->have_dt || !g->have_vl) {
            usage_error("the ARREST model needs both --dt and --vl-max%s", "");
        }
        run->dt = g->dt;
        run->vl = g->vl;
        run->vf = g->have_vf ? g->vf : 1.8 * g->vl;
        snprintf(run->design, sizeof run->design, "%s", g->name != NULL ? g->name : "custom");
    } else {
        usage_error("no problem: give --preset, --dt and --vl-max, or --problem%s", "");
    }
    if (g->print_pb && (g->json || g->header != NULL)) {
        usage_error("--print-problem excludes --json and --emit-header%s", "");
    }
}

/* The problems to solve: the file's one, or one per strategy of the ARREST model. */
static int make_jobs(const gopts_t *g, run_t *run, pfile_t *pf)
{
    int j;
    if (g->problem != NULL) {
        if (read_problem(g->problem, pf) != 0) {
            return EXIT_REFUSED;
        }
        run->preset_mode = 0;
        snprintf(run->design, sizeof run->design, "%s", pf->design);
        run->njobs = 1;
        run->job[0].strategy = NULL;
        run->job[0].pb = pf->pb;
        return 0;
    }
    run->preset_mode = 1;
    run->njobs = 0;
    if (g->strategy == 0 || g->strategy == STRATEGY_BOTH) {
        run->job[run->njobs++].strategy = strategy_names[0];
    }
    if (g->strategy == 1 || g->strategy == STRATEGY_BOTH) {
        run->job[run->njobs++].strategy = strategy_names[1];
    }
    if (g->print_pb && run->njobs != 1) {
        usage_error("--print-problem needs --strategy optimistic or pragmatic%s", "");
    }
    for (j = 0; j < run->njobs; j++) {
        job_t *jb = &run->job[j];
        arrest_dare_strategy_t st = strcmp(jb->strategy, "optimistic") == 0
                                        ? ARREST_DARE_OPTIMISTIC
                                        : ARREST_DARE_PRAGMATIC;
        if (arrest_dare_arrest_problem(st, run->dt, run->vl, run->vf, &jb->pb, &jb->sol.fault) !=
            ARREST_OK) {
            print_fault(run, pf, jb);
            return EXIT_REFUSED;
        }
    }
    return 0;
}

/* Solve every job; the header, the JSON or the report. */
static int solve_and_write(const gopts_t *g, run_t *run, pfile_t *pf)
{
    int j;
    for (j = 0; j < run->njobs; j++) {
        job_t *jb = &run->job[j];
        if (arrest_dare_lqg(&jb->pb, &g->opts, &jb->sol) != ARREST_OK) {
            print_fault(run, pf, jb);
            return EXIT_REFUSED;
        }
    }
    if (g->header != NULL && emit_header(run, g->header, g->prefix) != 0) {
        return EXIT_REFUSED;
    }
    if (g->json) {
        print_json(stdout, run);
    } else if (g->header == NULL) {
        print_report(stdout, run);
    }
    if (fflush(stdout) != 0) {
        fprintf(stderr, PROG ": write error on standard output\n");
        return EXIT_REFUSED;
    }
    return 0;
}

int main(int argc, char **argv)
{
    static run_t run;
    static pfile_t pf;
    gopts_t g;
    int rc;

    parse_args(argc, argv, &g);
    record_command(&run, argc, argv);
    choose_problem(&g, &run);
    rc = make_jobs(&g, &run, &pf);
    if (rc != 0) {
        return rc;
    }
    if (g.print_pb) {
        print_problem(stdout, &run, &run.job[0]);
        if (fflush(stdout) != 0 || ferror(stdout)) {
            fprintf(stderr, PROG ": write error on standard output: %s\n", strerror(errno));
            return EXIT_REFUSED;
        }
        return 0;
    }
    return solve_and_write(&g, &run, &pf);
}
