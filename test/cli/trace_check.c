/* The trace reader's fast path (cli/common/trace.c) against its general path and strtod: random
 * traces in every numeric form a writer may use (fixed and %g precisions, exponents, signs,
 * leading zeros, ".5" and "5.", 16 and more digits, blanks, empty optional fields), CRLF and LF,
 * comments, blank lines, a byte-order mark, the standard column order and others, lines across
 * the 256 KiB read blocks, and files that end in a bad row. Every file is read twice in lockstep,
 * once as arrest-replay reads it and once with every line through the general path (csv.c's
 * parsers, strtod and strtol); the rows must be the same bit for bit, the errors the same text.
 * Every accepted number must also be the double strtod makes of its field (the independent
 * reference), a bin kept by the fast path the library's bin of the angle, and a kept sine and
 * cosine those of libm. Exit 0 if all agree. Part of test-cli (about 4 s). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "trace.h"

#define TC_PI 3.14159265358979323846

#define XORSHIFT_SEED 0x9E3779B97F4A7C15ull
#include "xorshift.h"

static double uniform(void)
{
    return (double)(next() >> 11) / 9007199254740992.0;
}

static int one_in(unsigned n)
{
    return next() % n == 0;
}

static unsigned long nrows, nfast, nnum, nerr, bad;

static void fail(const char *what, const char *file, unsigned long line)
{
    if (bad++ < 10) {
        printf("trace_check: %s (%s line %lu)\n", what, file, line);
    }
}

/* V as text in one of the forms a writer may use; `plain` keeps to forms whose value is V within
 * 5e-5 (the monotonic t_s) */
static void num(char *b, size_t n, double v, int plain)
{
    unsigned k = (unsigned)(next() % (plain ? 4u : 16u));
    switch (k) {
    case 0: snprintf(b, n, "%.4f", v); break;
    case 1: snprintf(b, n, "%.9g", v); break;
    case 2: snprintf(b, n, "%.17g", v); break;
    case 3: snprintf(b, n, "%.6f", v); break;
    case 4: snprintf(b, n, "%.*f", (int)(next() % 10u), v); break;
    case 5: snprintf(b, n, "%+.3f", v); break;
    case 6: snprintf(b, n, "%09.3f", v); break;
    case 7: snprintf(b, n, "%.3e", v); break;
    case 8: snprintf(b, n, "%.20f", v); break;          /* more digits than exact */
    case 9: snprintf(b, n, " %.2f ", v); break;          /* blanks to trim */
    case 10: snprintf(b, n, "%.0f.", v); break;          /* "5." */
    case 11: {                                           /* ".5", "-.5" */
        char t[64];
        snprintf(t, sizeof(t), "%.3f", fmod(v, 1.0));
        if (t[0] == '-' && t[1] == '0') {
            snprintf(b, n, "-%s", t + 2);
        } else {
            snprintf(b, n, "%s", t[0] == '0' ? t + 1 : t);
        }
        break;
    }
    case 12: snprintf(b, n, "%.16f", v); break;          /* 16+ digits */
    case 13: snprintf(b, n, "%.1f", v); break;
    case 14: snprintf(b, n, "%.15g", v); break;
    default: snprintf(b, n, "%.2f", v); break;
    }
}

/* a field that is wrong in one of the ways a row can be (the file's last data row) */
static const char *const junk[] = { "1.2.3", "abc", "nan", "inf", "0x10", "-", ".", "+-1",
                                    "1e999", "", " ", "1,5", "999", "-999", "1e2x", "2000000001",
                                    "99999999999", "-1", "180", "180.0", "-180.0001", "0.5",
                                    "1.8000001", "-0", "1e-400", "3\t", "\t3", "4 4", "1\r",
                                    "1\r5", "1@", "-1@", "1.5@", "LONG", "-180.0@", "1.00@",
                                    "0.000@", "1.55", "1.5", "3.0001", "0.00", "-180.01" };
/* @: a NUL byte */
#define NJUNK (sizeof(junk) / sizeof(junk[0]))
#define FIELD_MAX 4200 /* a field may make the line longer than CSV_MAX_LINE */

/* values at and just beyond the columns' limits (traces/FORMAT.md), for the optional fields */
static const char *const edge[] = { "-0.0", "0", "-1e-9", "179.99", "-180", "180", "-180.00",
                                    "179.999999999", "1e1", "2.5e-3", "00000000000000001.5",
                                    "0.000000000000000000000001", "10", "1.0000000000000002" };

typedef struct {
    int col[10];        /* field index of each known column (trace_cols_t order), -1 if none */
    int nf;             /* fields per row */
    int rec;            /* the recorder's columns only: the four required ones (and lqi) */
    const char *eol;
} layout_t;

static const char *const names[10] = { "t_s", "sweep", "angle_deg", "rssi_dbm", "v_f_mps",
                                       "turn_deg", "obstacle", "true_d_m", "true_aoa_deg",
                                       "true_v_l_mps" };

static void make_layout(layout_t *L)
{
    int order[11];
    int i;
    L->rec = one_in(3); /* arrest-record's t_s,sweep,angle_deg,rssi_dbm[,lqi] */
    L->nf = L->rec ? (one_in(2) ? 5 : 4) : one_in(8) ? 11 : 10; /* an unknown column now and then */
    for (i = 0; i < 10; i++) {
        L->col[i] = -1;
    }
    for (i = 0; i < L->nf; i++) {
        order[i] = L->rec && i == 4 ? 10 : i; /* order[field] = known column, 10 = unknown */
    }
    if (L->rec ? one_in(4) : !one_in(3)) {
        for (i = L->nf - 1; i > 0; i--) {
            int j = (int)(next() % (unsigned)(i + 1));
            int tmp = order[i];
            order[i] = order[j];
            order[j] = tmp;
        }
    }
    for (i = 0; i < L->nf; i++) {
        if (order[i] < 10) {
            L->col[order[i]] = i;
        }
    }
    L->eol = one_in(4) ? "\r\n" : "\n";
}

/* field texts of one row, the standard values drifting as a trace's do */
typedef struct {
    double t, d, aoa, vl, vf, turn;
    long sweep;
    int k, per, fmt;
    int edgy; /* values at the limits now and then (small files: one ends the file) */
    int ms;   /* t_s to the millisecond throughout, as arrest-record writes it */
} gen_t;

static const char *const fmts[4][2] = { { "%.3f", "%.2f" }, { "%.4f", "%.3f" }, { "%g", "%g" },
                                        { "%.17g", "%.17g" } };

/* the bad field of file number BAD (1..): every column with every kind of junk in turn */
static void bad_field(char f[10][FIELD_MAX], long bad_no)
{
    int c = (int)(bad_no % 10);
    const char *j = junk[(bad_no / 10) % NJUNK];
    if (strcmp(j, "LONG") == 0) {
        memset(f[c], '0', FIELD_MAX - 8);
        strcpy(f[c] + FIELD_MAX - 8, "1.5");
    } else {
        snprintf(f[c], FIELD_MAX, "%s", j);
    }
}

static void row_fields(gen_t *g, char f[10][FIELD_MAX], long last_bad)
{
    g->t += 0.001 + 0.01 * uniform();
    if (++g->k >= g->per) {
        g->k = 0;
        g->sweep += one_in(10) ? 2 : 1;
        g->vf = one_in(3) ? 0.0 : 1.8 * uniform();
        g->turn = -180.0 + 360.0 * uniform();
    }
    g->d = fabs(g->d + 0.01 * (uniform() - 0.5));
    g->aoa += 0.05 * (uniform() - 0.5);
    if (g->aoa >= 180.0 || g->aoa < -180.0) {
        g->aoa = 0.0;
    }
    if (g->ms) {
        snprintf(f[0], 64, "%.3f", g->t);
    } else {
        num(f[0], 64, g->t, 1);
    }
    snprintf(f[1], 64, one_in(50) ? "%03ld" : "%ld", g->sweep);
    if (one_in(10)) {
        num(f[2], 64, -180.0 + 360.0 * uniform(), 0);
    } else {
        snprintf(f[2], 64, "%.1f", -180.0 + 1.8 * (double)(g->k % 200));
    }
    snprintf(f[3], 64, one_in(40) ? "%+ld" : "%ld", -100 + (long)(next() % 80u));
    if (one_in(500)) {
        g->fmt = (int)(next() % 4u); /* the writer's precision changes now and then */
    }
    snprintf(f[4], 64, fmts[g->fmt][0], g->vf);
    snprintf(f[5], 64, fmts[g->fmt][1], g->turn);
    snprintf(f[6], 64, "%s", one_in(30) ? "1" : one_in(20) ? "1.0" : "0");
    snprintf(f[7], 64, fmts[g->fmt][0], g->d);
    snprintf(f[8], 64, fmts[g->fmt][1], g->aoa);
    snprintf(f[9], 64, fmts[g->fmt][0], g->vl);
    if (g->edgy && one_in(400)) {
        snprintf(f[4 + (int)(next() % 6u)], 64, "%s", edge[next() % (sizeof(edge) / sizeof(edge[0]))]);
    }
    if (one_in(20)) {
        int c = 4 + (int)(next() % 6u);
        double v = c == 6 ? 0.0 : c == 7 ? g->d : c == 8 ? g->aoa : 0.5 * (uniform() - 0.5);
        if (one_in(3)) {
            f[c][0] = '\0'; /* an empty optional field */
        } else {
            num(f[c], 64, v, 0);
        }
    }
    if (last_bad) {
        bad_field(f, last_bad);
    }
}

/* a field's text, '@' written as a NUL byte */
static void put_field(FILE *fp, const char *s)
{
    for (; *s; s++) {
        fputc(*s == '@' ? '\0' : *s, fp);
    }
}

/* the lqi column of the recorder's layout: a link quality 0-255, now and then something else
 * (the reader does not read a column it does not know, but must find its end) */
static const char *lqi_text(void)
{
    static char b[16];
    static const char *const odd[] = { "", "x", "1.5", "-3", " 7", "@", "\r" };
    if (one_in(100)) {
        return odd[next() % (sizeof(odd) / sizeof(odd[0]))];
    }
    snprintf(b, sizeof(b), "%u", (unsigned)(next() % 256u));
    return b;
}

/* a random trace into PATH, its last row bad when END_BAD (the number of the bad file) */
static long make_trace(const char *path, long rows, long end_bad)
{
    FILE *fp = fopen(path, "wb");
    layout_t L;
    gen_t g;
    static char f[10][FIELD_MAX];
    long i;
    long last_bad;
    int j, c;
    if (fp == NULL) {
        perror(path);
        exit(2);
    }
    make_layout(&L);
    memset(&g, 0, sizeof(g));
    g.per = 20 + (int)(next() % 200u);
    g.edgy = rows < 1000;
    g.fmt = (int)(next() % 4u);
    g.d = 3.0;
    /* t_s from an arbitrary origin: across 0 from below now and then, or with more digits (up
     * to ten before the point: a clock's seconds since 1970) */
    g.t = one_in(4) ? -0.05 - uniform() : one_in(3) ? 1000.0 * uniform()
        : one_in(2) ? 2e9 * uniform() : 0.0;
    g.ms = L.rec ? !one_in(4) : one_in(4);
    if (one_in(10)) {
        fputs("\xEF\xBB\xBF", fp);
    }
    fprintf(fp, "# arrest-trace 1 synthetic (trace_check)%s", L.eol);
    for (j = 0; j < L.nf; j++) {
        for (c = 0; c < 10 && L.col[c] != j; c++) {
        }
        fprintf(fp, "%s%s", j ? "," : "", c < 10 ? names[c] : L.rec ? "lqi" : "extra");
    }
    fputs(L.eol, fp);
    /* the last row's junk (the recorder's layout: in one of its four columns) */
    last_bad = L.rec && end_bad ? end_bad / 10 * 10 + end_bad % 4 : end_bad;
    for (i = 0; i < rows; i++) {
        row_fields(&g, f, i == rows - 1 ? last_bad : 0);
        if (one_in(200)) {
            fprintf(fp, one_in(2) ? "# a comment%s" : "%s", L.eol);
        }
        for (j = 0; j < L.nf; j++) {
            for (c = 0; c < 10 && L.col[c] != j; c++) {
            }
            if (j) {
                fputc(',', fp);
            }
            put_field(fp, c < 10 ? f[c] : L.rec ? lqi_text() : "x");
        }
        fputs(L.eol, fp);
    }
    fclose(fp);
    return rows;
}

/* the field of known column k of the raw line (its text, blanks trimmed) into b; 0 if none */
static int raw_field(const trace_reader_t *t, const char *line, int k, char *b, size_t n)
{
    const int *col = &t->c.t;
    int idx = col[k], i = 0;
    const char *p = line;
    size_t len;
    while (i < idx && (p = strchr(p, ',')) != NULL) {
        p++;
        i++;
    }
    if (p == NULL || idx < 0) {
        return 0;
    }
    len = strcspn(p, ",\r\n");
    while (len > 0 && (*p == ' ' || *p == '\t')) {
        p++;
        len--;
    }
    while (len > 0 && (p[len - 1] == ' ' || p[len - 1] == '\t')) {
        len--;
    }
    if (len == 0 || len >= n) {
        return 0;
    }
    memcpy(b, p, len);
    b[len] = '\0';
    return 1;
}

static void check_number(const trace_reader_t *t, const char *line, int k, double v,
                         const char *file)
{
    char b[128];
    double s;
    if (!raw_field(t, line, k, b, sizeof(b))) {
        return;
    }
    s = strtod(b, NULL);
    nnum++;
    if (memcmp(&s, &v, sizeof(s)) != 0) {
        char m[300];
        snprintf(m, sizeof(m), "column %s '%s': %.17g, strtod %.17g", names[k], b, v, s);
        fail(m, file, t->r.line);
    }
}

/* the row of the reader as replay reads it against strtod and the library */
static void check_row(const trace_reader_t *t, const trace_row_t *w, const char *line,
                      const char *file)
{
    uint16_t bin;
    check_number(t, line, 0, w->t_s, file);
    check_number(t, line, 2, w->angle_deg, file);
    if (w->has_vf) {
        check_number(t, line, 4, w->vf, file);
    }
    if (w->has_turn) {
        check_number(t, line, 5, w->turn, file);
    }
    if (w->has_d) {
        check_number(t, line, 7, w->true_d, file);
    }
    if (w->has_aoa) {
        check_number(t, line, 8, w->true_aoa, file);
    }
    if (w->has_vl) {
        check_number(t, line, 9, w->true_vl, file);
    }
    if (w->bin1 != 0 && (arrest_sweep_bin_of((arrest_real_t)w->angle_deg, &bin) != ARREST_OK ||
                         bin + 1u != w->bin1)) {
        fail("kept bin is not the library's", file, t->r.line);
    }
    if (w->has_sincos) {
        double a = w->true_aoa * TC_PI / 180.0;
        double s = sin(a), c = cos(a);
        if (memcmp(&s, &w->aoa_sin, sizeof(s)) != 0 || memcmp(&c, &w->aoa_cos, sizeof(c)) != 0) {
            fail("kept sin/cos differ from libm", file, t->r.line);
        }
    }
}

/* the rows as replay reads them (a) and through the general path only (b): the same */
static int same_row(const trace_row_t *a, const trace_row_t *b)
{
    return memcmp(&a->t_s, &b->t_s, sizeof(double)) == 0 && a->sweep == b->sweep &&
           memcmp(&a->angle_deg, &b->angle_deg, sizeof(double)) == 0 &&
           a->rssi_dbm == b->rssi_dbm && a->has_vf == b->has_vf && a->has_turn == b->has_turn &&
           a->has_obstacle == b->has_obstacle && a->has_d == b->has_d &&
           a->has_aoa == b->has_aoa && a->has_vl == b->has_vl && a->obstacle == b->obstacle &&
           memcmp(&a->vf, &b->vf, sizeof(double)) == 0 &&
           memcmp(&a->turn, &b->turn, sizeof(double)) == 0 &&
           memcmp(&a->true_d, &b->true_d, sizeof(double)) == 0 &&
           memcmp(&a->true_aoa, &b->true_aoa, sizeof(double)) == 0 &&
           memcmp(&a->true_vl, &b->true_vl, sizeof(double)) == 0;
}

static trace_reader_t ta, tb;

/* the text of line LINE of the file (1-based) from its start in mem */
static const char *line_at(const char *mem, unsigned long line)
{
    unsigned long i;
    const char *p = mem;
    for (i = 1; i < line && p != NULL; i++) {
        p = strchr(p, '\n');
        p = p ? p + 1 : NULL;
    }
    return p ? p : "";
}

static char *slurp(const char *path)
{
    FILE *fp = fopen(path, "rb");
    long n;
    char *m;
    if (fp == NULL || fseek(fp, 0, SEEK_END) != 0 || (n = ftell(fp)) < 0) {
        perror(path);
        exit(2);
    }
    rewind(fp);
    m = malloc((size_t)n + 1);
    if (m == NULL || fread(m, 1, (size_t)n, fp) != (size_t)n) {
        perror(path);
        exit(2);
    }
    m[n] = '\0';
    fclose(fp);
    return m;
}

static void check_file(const char *path)
{
    char *mem = slurp(path);
    const char *cur = mem;
    unsigned long cur_line = 1;
    trace_row_t a, b;
    int ra, rb;
    if (trace_open(&ta, path, NULL, "trace_check") != 0 ||
        trace_open(&tb, path, NULL, "trace_check") != 0) {
        fail("cannot open", path, 0);
        free(mem);
        return;
    }
    tb.general_only = 1;
    for (;;) {
        ra = trace_next_row(&ta, &a);
        rb = trace_next_row(&tb, &b);
        if (ra != rb || ta.r.line != tb.r.line) {
            fail("fast and general paths disagree on the row", path, ta.r.line);
            break;
        }
        if (ra <= 0) {
            if (ra < 0 && strcmp(ta.r.err, tb.r.err) != 0) {
                fail("the messages differ", path, ta.r.line);
                printf("  fast:    %s\n  general: %s\n", ta.r.err, tb.r.err);
            }
            nerr += ra < 0;
            break;
        }
        nrows++;
        nfast += a.bin1 != 0 || a.has_sincos;
        if (!same_row(&a, &b)) {
            fail("the rows differ", path, ta.r.line);
        }
        while (cur_line < ta.r.line) { /* the line just read, for strtod */
            cur = line_at(cur, 2);
            cur_line++;
        }
        check_row(&ta, &a, cur, path);
    }
    trace_close(&ta);
    trace_close(&tb);
    free(mem);
}

/* the sweeps of both paths: the same bins, sums and truth means */
static void check_sweeps(const char *path)
{
    static trace_sweep_t sa, sb;
    int ra, rb;
    if (trace_open(&ta, path, NULL, "trace_check") != 0 ||
        trace_open(&tb, path, NULL, "trace_check") != 0) {
        return;
    }
    tb.general_only = 1;
    do {
        ra = trace_next_sweep(&ta, &sa);
        rb = trace_next_sweep(&tb, &sb);
        if (ra != rb || (ra == 1 && (memcmp(&sa.sw, &sb.sw, sizeof(sa.sw)) != 0 ||
                                     sa.id != sb.id || sa.rows != sb.rows ||
                                     memcmp(&sa.sum_s, &sb.sum_s, sizeof(double)) != 0 ||
                                     memcmp(&sa.sum_c, &sb.sum_c, sizeof(double)) != 0 ||
                                     memcmp(&sa.sum_d, &sb.sum_d, sizeof(double)) != 0 ||
                                     memcmp(&sa.sum_v, &sb.sum_v, sizeof(double)) != 0))) {
            fail("the sweeps differ", path, ta.r.line);
            break;
        }
    } while (ra == 1);
    trace_close(&ta);
    trace_close(&tb);
}

/* the recorder's layouts (t_s,sweep,angle_deg,rssi_dbm and the same with lqi) with every junk
 * text in each column, after two good rows whose t_s the third's shares all but its last digit */
static void check_recorder_cases(const char *path, const char *const good[10])
{
    static char f[10][FIELD_MAX];
    int nf, k, r, c;
    size_t j;
    FILE *fp;
    for (nf = 4; nf <= 5; nf++) {
        for (k = 0; k < nf; k++) {
            for (j = 0; j < NJUNK; j++) {
                fp = fopen(path, "wb");
                if (fp == NULL) {
                    perror(path);
                    exit(2);
                }
                fputs(nf == 4 ? "t_s,sweep,angle_deg,rssi_dbm\n"
                              : "t_s,sweep,angle_deg,rssi_dbm,lqi\n", fp);
                for (r = 0; r < 3; r++) {
                    for (c = 0; c < 10; c++) {
                        snprintf(f[c], FIELD_MAX, "%s", good[c]);
                    }
                    snprintf(f[0], FIELD_MAX, "12.34%d", r);
                    snprintf(f[4], FIELD_MAX, "%d", 100 + r); /* the lqi */
                    if (r == 2) {
                        bad_field(f, (long)(j * 10 + (size_t)k)); /* f[4] is the lqi */
                    }
                    for (c = 0; c < nf; c++) {
                        if (c) {
                            fputc(',', fp);
                        }
                        put_field(fp, f[c]);
                    }
                    fputc('\n', fp);
                }
                fclose(fp);
                check_file(path);
                check_sweeps(path);
            }
        }
    }
}

/* t_s that goes back by one in the last digit before the point, the rest of the text the same
 * as the row before's: an error for every length of the integer part (1 to 12 digits); and t_s
 * whose point became a digit */
static void check_ts_back(const char *path)
{
    int nd;
    for (nd = 1; nd <= 12; nd++) {
        long long sec = 1;
        int i;
        FILE *fp = fopen(path, "wb");
        if (fp == NULL) {
            perror(path);
            exit(2);
        }
        for (i = 1; i < nd; i++) {
            sec *= 10;
        }
        sec += 1; /* 2, 11, 101, ...: sec - 1 has as many digits */
        fprintf(fp, "t_s,sweep,angle_deg,rssi_dbm\n%lld.500,1,0.0,-50\n%lld.600,1,1.8,-50\n"
                    "%lld.700,1,3.6,-50\n", sec, sec, sec - 1);
        fclose(fp);
        check_file(path);
        /* the point replaced by a digit, as many digits after it: a larger number, no error */
        fp = fopen(path, "wb");
        if (fp == NULL) {
            perror(path);
            exit(2);
        }
        fprintf(fp, "t_s,sweep,angle_deg,rssi_dbm\n%lld.340,1,0.0,-50\n%lld.341,1,1.8,-50\n"
                    "%lld5412,1,3.6,-50\n", sec, sec, sec);
        fclose(fp);
        check_file(path);
    }
}

/* every column of the standard order and of the reversed one, with every junk text, after two
 * good rows that leave their texts in the tables: then a span longer than the 32 bytes compared
 * at once, whose 33rd byte changes */
static void check_cases(const char *path)
{
    static const char *const good[10] = { "0.1", "7", "-180.0", "-50", "1.5", "1.5", "0",
                                          "3.000", "1.00", "0.000" };
    static const char *const span[2] = {
        "t_s,sweep,angle_deg,rssi_dbm,v_f_mps,turn_deg,obstacle,true_d_m,true_aoa_deg,true_v_l_mps\n"
        "0.1,7,-180.0,-50,0.000000000000000,0.00000000,0,3.000,1.00,0.000\n"
        "0.2,7,-178.2,-50,0.000000000000000,0.00000000,0,3.001,1.00,0.000\n",
        "t_s,sweep,angle_deg,rssi_dbm,v_f_mps,turn_deg,obstacle,true_d_m,true_aoa_deg,true_v_l_mps\n"
        "0.1,7,-180.0,-50,0.000000000000000,0.00000000,0,3.000,1.00,0.000\r\n"
        "0.2,7,-178.2,-50,0.000000000000000,0.00000000,0,3.000,1.00,0.000\r5\n" };
    static char f[10][FIELD_MAX];
    int rev, k, r;
    size_t j;
    FILE *fp;
    for (rev = 0; rev < 2; rev++) {
        for (k = 0; k < 10; k++) {
            for (j = 0; j < NJUNK; j++) {
                fp = fopen(path, "wb");
                if (fp == NULL) {
                    perror(path);
                    exit(2);
                }
                for (r = 0; r < 10; r++) {
                    fprintf(fp, "%s%s", r ? "," : "", names[rev ? 9 - r : r]);
                }
                fputc('\n', fp);
                for (r = 0; r < 3; r++) {
                    int c;
                    for (c = 0; c < 10; c++) {
                        snprintf(f[c], FIELD_MAX, "%s", good[c]);
                    }
                    if (r == 2) {
                        bad_field(f, (long)(j * 10 + (size_t)k));
                    }
                    for (c = 0; c < 10; c++) {
                        if (c) {
                            fputc(',', fp);
                        }
                        put_field(fp, f[rev ? 9 - c : c]);
                    }
                    fputc('\n', fp);
                }
                fclose(fp);
                check_file(path);
                check_sweeps(path);
            }
        }
    }
    for (r = 0; r < 2; r++) {
        fp = fopen(path, "wb");
        if (fp == NULL) {
            perror(path);
            exit(2);
        }
        fputs(span[r], fp);
        fclose(fp);
        check_file(path);
    }
    check_recorder_cases(path, good);
    check_ts_back(path);
}

int main(void)
{
    char path[64];
    long i, nbad = 0;
    snprintf(path, sizeof(path), "/tmp/trace_check.%ld.csv", (long)getpid());
    for (i = 0; i < 500; i++) {
        /* small files, most ending in a bad row; every 50th large enough to cross read blocks */
        long rows = i % 50 == 0 ? 12000 + (long)(next() % 5000u) : 1 + (long)(next() % 200u);
        int end_bad = i % 50 != 0 && !one_in(5);
        make_trace(path, rows, end_bad ? ++nbad : 0);
        check_file(path);
        check_sweeps(path);
    }
    check_cases(path);
    remove(path);
    printf("trace_check: %lu rows (%lu with kept bins or sines), %lu numbers against strtod, "
           "%lu files ending in an error, %lu disagreements\n", nrows, nfast, nnum, nerr, bad);
    return bad != 0 || nrows < 100000 || nfast == 0 || nerr < 200;
}
