/*
 * arrest-pattern: learn the antenna's normalised gain pattern from calibration spins (sweeps of a
 * TrackBot standing next to a Leader whose bearing is known, or unknown but fixed), validate it
 * by leave-one-revolution-out angle errors of the tracker's own correlation, and check an
 * existing pattern file's convention against a trace. docs/pattern.md.
 * Exit codes: 0 success, 1 bad data or I/O error, 2 usage error, 3 (--check) the pattern fits the
 * trace better mirrored or rotated.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arrest/arrest.h"
#include "cliopt.h"
#include "cliutil.h"
#include "patternfile.h"
#include "pattern_learn.h"
#include "pattern_out.h"
#include "trace.h"

#define PROG "arrest-pattern"
#define MAX_FILES 64
/* --check: a variant is better when its residual is lower by this much, dB, and by 5 % */
#define CHECK_MARGIN_DB 0.25
#define CHECK_MIN_ROT_DEG 3.0

typedef struct {
    const char *files[MAX_FILES];
    int nfiles;
    const char *out, *report, *plot, *check;
    double smooth;
    int unknown;
    int fixed;         /* --bearing DEG */
    double bearing;    /* its value */
} opts_t;

/* --calib FILE, repeatable */
static void add_calib(const char *prog, const cli_opt_t *opt, const char *arg, void *base)
{
    opts_t *o = base;
    (void)opt;
    if (o->nfiles == MAX_FILES) {
        cli_usage_error(prog, "at most %d --calib files", MAX_FILES);
    }
    o->files[o->nfiles++] = arg;
}

/* --smooth auto|DEG, DEG in [0.5, 90] */
static void parse_smooth(const char *prog, const cli_opt_t *opt, const char *arg, void *base)
{
    opts_t *o = base;
    o->smooth = strcmp(arg, "auto") == 0 ? 0 : cli_opt_real(prog, opt, arg);
    if (o->smooth > 90) {
        cli_usage_error(prog, "--smooth %s: at most 90 degrees", arg);
    }
}

/* --bearing known|unknown|DEG, DEG in [-180, 180) */
static void parse_bearing(const char *prog, const cli_opt_t *opt, const char *arg, void *base)
{
    opts_t *o = base;
    o->unknown = strcmp(arg, "unknown") == 0;
    o->fixed = !o->unknown && strcmp(arg, "known") != 0;
    if (o->fixed) {
        o->bearing = cli_opt_real(prog, opt, arg);
        if (o->bearing >= 180.0) {
            cli_usage_error(prog, "--bearing %s: known, unknown or a bearing in [-180, 180)", arg);
        }
    }
}

#define TO(f) CLI_TO(opts_t, f)

static const cli_opt_t options[] = {
    { .name = "calib", .metavar = "FILE", .type = CLI_CALL, .call = add_calib,
      .help = "calibration spin (repeatable; '-' reads standard input once)" },
    { .name = "out", .short_name = 'o', .metavar = "FILE", .type = CLI_STRING, TO(out),
      .help = "the learnt pattern, angle_deg,gain_db ('-': standard output)" },
    { .name = "smooth", .metavar = "DEG", .def = "20", .type = CLI_CALL, .call = parse_smooth,
      .lo = 0.5, .hi = CLI_NO_MAX,
      .help = "full width at half maximum of the circular Gaussian smoothing, degrees\n"
              "(0.5 .. 90; auto: chosen among 8 .. 48 by cross-validation)" },
    { .name = "bearing", .metavar = "MODE", .def = "known", .type = CLI_CALL,
      .call = parse_bearing, .lo = -180.0, .hi = CLI_NO_MAX,
      .help = "known: true_aoa_deg of every row | DEG: the Leader stood at\n"
              "this bearing in R_F, CCW degrees, for every row (a recorded spin has no\n"
              "true_aoa_deg) | unknown: it stood still somewhere; revolutions are aligned\n"
              "among themselves and the offset is 0 at the learnt maximum" },
    { .name = "report", .metavar = "FILE", .type = CLI_STRING, TO(report),
      .help = "the validation as JSON" },
    { .name = "plot", .metavar = "FILE", .type = CLI_STRING, TO(plot),
      .help = "polar plot of the pattern over the samples (gnuplot; .svg or .png)" },
    { .name = "check", .metavar = "PATTERN", .type = CLI_STRING, TO(check),
      .help = "with one operand TRACE: does PATTERN fit TRACE (with true_aoa_deg)\n"
              "better mirrored or rotated? Exit 3 with a warning when it does" },
    { .name = "help", .short_name = 'h', .type = CLI_HELP, .help = "this help" },
    { .name = "version", .short_name = 'V', .type = CLI_VERSION, .help = "version" },
    { .name = NULL }
};

static void help(void);

static void version(void)
{
    printf(PROG " (libarrest) %s\ntrace format: arrest-trace 1\n", ARREST_VERSION);
}

static const cli_tool_t tool = { .prog = PROG, .opts = options, .help = help,
                                  .version = version, .help_col = 24, .operands = 1 };

static void help(void)
{
    printf("Usage: %s --calib SPIN.csv [--calib MORE.csv ...] --out PATTERN.csv [OPTIONS]\n"
"       %s --check PATTERN.csv TRACE.csv\n"
"Learn the antenna's normalised gain pattern from calibration spins (traces/FORMAT.md): gain\n"
"against the Leader's offset from boresight (true_aoa_deg - angle_deg), each revolution's level\n"
"fitted, circular smoothing, gaps interpolated on the circle, maximum 0 dB, written at 1 degree.\n"
"Validation on stderr: per-revolution residual, coverage, and the leave-one-revolution-out angle\n"
"error of the tracker's correlation with a pattern learnt from the other revolutions.\n"
"\n", PROG, PROG);
    cli_opt_help(&tool, stdout);
    printf(
"Exit status: 0 success, 1 bad input data or I/O error (FILE:LINE: message), 2 usage error,\n"
"3 (--check) the pattern fits better mirrored or rotated.\n");
}

static void parse_opts(int argc, char **argv, opts_t *o)
{
    int first; /* the first operand */
    memset(o, 0, sizeof(*o));
    first = cli_opt_parse(&tool, argc, argv, o, NULL, NULL);
    if (o->check != NULL) {
        if (first + 1 != argc || o->nfiles || o->out || o->report || o->plot || o->unknown) {
            cli_usage_error(PROG, "--check PATTERN.csv TRACE.csv takes exactly one trace, "
                                  "no other option");
        }
        o->files[o->nfiles++] = argv[first];
        return;
    }
    if (first != argc) {
        cli_usage_error(PROG, "unexpected argument '%s' (calibration files go after --calib)",
                        argv[first]);
    }
    if (o->nfiles == 0 || o->out == NULL) {
        cli_usage_error(PROG, "need --calib FILE and --out FILE");
    }
}

/* ---- loading ------------------------------------------------------------------------------ */

typedef struct {
    plearn_set_t set;
    size_t cap_s, cap_r;
} loader_t;

/* Room for one more element in *arr (n used of *cap, elem bytes each): 0, or -1 out of memory. */
static int grow(void **arr, size_t *cap, size_t n, size_t elem, size_t first)
{
    if (n == *cap) {
        size_t c = *cap ? 2 * *cap : first;
        void *p = realloc(*arr, c * elem);
        if (p == NULL) {
            return -1;
        }
        *arr = p;
        *cap = c;
    }
    return 0;
}

static int push_sample(loader_t *L, const plearn_sample_t *s)
{
    void *p = L->set.s;
    int rc = grow(&p, &L->cap_s, L->set.ns, sizeof(*s), 4096);
    L->set.s = p;
    if (rc != 0) {
        return -1;
    }
    L->set.s[L->set.ns++] = *s;
    return 0;
}

static int push_rev(loader_t *L, int file, long sweep, unsigned long line)
{
    plearn_rev_t *v;
    void *p = L->set.rev;
    int rc = grow(&p, &L->cap_r, L->set.nrev, sizeof(*v), 64);
    L->set.rev = p;
    if (rc != 0) {
        return -1;
    }
    v = &L->set.rev[L->set.nrev++];
    memset(v, 0, sizeof(*v));
    v->file = file;
    v->sweep = sweep;
    v->line = line;
    v->first = L->set.ns;
    return 0;
}

/* unknown: bearings 0 (aligned later); fixed: every bearing is `bearing`; else the column's */
static int load_file(loader_t *L, const char *path, int fi, int unknown, const double *fixed)
{
    static trace_reader_t t;
    trace_row_t row;
    int rc;
    if (trace_open(&t, path, stderr, PROG) != 0) {
        fprintf(stderr, "%s: %s\n", PROG, t.r.err);
        return -1;
    }
    if (!unknown && fixed == NULL && t.c.ta < 0) {
        fprintf(stderr, "%s: %s:%lu: no true_aoa_deg column: the Leader's bearing must be known "
                "(give --bearing DEG, or --bearing unknown)\n", PROG, t.r.name, t.r.line);
        trace_close(&t);
        return -1;
    }
    while ((rc = trace_next_row(&t, &row)) == 1) {
        plearn_sample_t s;
        size_t last = L->set.nrev - 1;
        if (!unknown && fixed == NULL && !row.has_aoa) {
            fprintf(stderr, "%s: %s:%lu: no bearing (true_aoa_deg is empty)\n", PROG, t.r.name,
                    t.r.line);
            trace_close(&t);
            return -1;
        }
        int new_rev = L->set.nrev == 0 || L->set.rev[last].file != fi ||
                      L->set.rev[last].sweep != row.sweep;
        if (new_rev && push_rev(L, fi, row.sweep, t.r.line) != 0) {
            goto oom;
        }
        s.phi_deg = row.angle_deg;
        s.beta_deg = unknown ? 0.0 : fixed != NULL ? *fixed : row.true_aoa;
        s.off_deg = plearn_wrap(s.beta_deg - s.phi_deg);
        s.rssi_dbm = (double)row.rssi_dbm;
        s.rev = L->set.nrev - 1;
        if (push_sample(L, &s) != 0) {
            goto oom;
        }
        L->set.rev[L->set.nrev - 1].n++;
    }
    if (rc < 0) {
        fprintf(stderr, "%s: %s\n", PROG, t.r.err);
        trace_close(&t);
        return -1;
    }
    trace_close(&t);
    return 0;
oom:
    fprintf(stderr, "%s: %s: out of memory\n", PROG, path);
    trace_close(&t);
    return -1;
}

/* Refuse absurd revolutions, leave out unusable ones (with a warning), compact the set and set
 * each revolution's mean bearing. Returns 0, or -1 with a message. */
static int screen_revs(plearn_set_t *set, const char *const *files)
{
    size_t r;
    size_t nr = 0;
    size_t ns = 0;
    for (r = 0; r < set->nrev; r++) {
        plearn_rev_t v = set->rev[r];
        double lo = 1e9, hi = -1e9, sn = 0, cs = 0;
        size_t i;
        for (i = v.first; i < v.first + v.n; i++) {
            double b = set->s[i].beta_deg * (3.14159265358979323846 / 180.0);
            lo = set->s[i].rssi_dbm < lo ? set->s[i].rssi_dbm : lo;
            hi = set->s[i].rssi_dbm > hi ? set->s[i].rssi_dbm : hi;
            sn += sin(b);
            cs += cos(b);
        }
        if (hi - lo > PLEARN_MAX_RANGE_DB) {
            fprintf(stderr, "%s: %s:%lu: sweep %ld: RSSI spans %g dB (%g .. %g dBm) within one "
                    "revolution, more than %g dB: not a calibration spin at a fixed distance\n",
                    PROG, files[v.file], v.line, v.sweep, hi - lo, lo, hi, PLEARN_MAX_RANGE_DB);
            return -1;
        }
        if (v.n < PLEARN_MIN_SAMPLES || hi == lo) {
            fprintf(stderr, "%s: %s:%lu: warning: sweep %ld: %s, left out\n", PROG, files[v.file],
                    v.line, v.sweep, v.n < PLEARN_MIN_SAMPLES ? "too few samples" :
                    "every sample has the same RSSI");
            continue;
        }
        v.bearing_deg = plearn_wrap(atan2(sn, cs) * (180.0 / 3.14159265358979323846));
        memmove(&set->s[ns], &set->s[v.first], v.n * sizeof(set->s[0]));
        v.first = ns;
        for (i = ns; i < ns + v.n; i++) {
            set->s[i].rev = nr;
        }
        ns += v.n;
        set->rev[nr++] = v;
    }
    set->nrev = nr;
    set->ns = ns;
    if (nr == 0) {
        fprintf(stderr, "%s: %s: no usable revolution (each needs %d samples or more)\n", PROG,
                files[0], PLEARN_MIN_SAMPLES);
        return -1;
    }
    return 0;
}

static int load_all(loader_t *L, const opts_t *o)
{
    int i;
    memset(L, 0, sizeof(*L));
    L->set.smooth_deg = o->smooth;
    for (i = 0; i < o->nfiles; i++) {
        if (load_file(L, o->files[i], i, o->unknown, o->fixed ? &o->bearing : NULL) != 0) {
            return -1;
        }
    }
    return screen_revs(&L->set, o->files);
}

/* ---- learning ----------------------------------------------------------------------------- */

static int learn(const opts_t *o)
{
    loader_t L;
    double g[PLEARN_N];
    unsigned char cov[PLEARN_N];
    plearn_loo_t loo;
    pout_t out;
    double lo = 0, sq = 0;
    size_t r;
    int k, ncov = 0;
    int status = 1;
    if (load_all(&L, o) != 0) {
        goto done;
    }
    if (o->smooth == 0) {
        static const double cand[] = { 8, 11, 15, 20, 27, 36, 48 };
        L.set.smooth_deg = cand[2];
        if (o->unknown) {
            plearn_align(&L.set); /* aligned with the middle smoothing, then chosen */
        }
        plearn_choose_smooth(&L.set, cand, (int)(sizeof(cand) / sizeof(cand[0])));
    }
    if (o->unknown) {
        plearn_align(&L.set);
    }
    plearn_spans(&L.set);
    if (plearn_fit(&L.set, -1, g, NULL, cov) != 0) {
        fprintf(stderr, "%s: %s: nothing to learn from\n", PROG, o->files[0]);
        goto done;
    }
    plearn_residuals(&L.set, g);
    for (k = 0; k < PLEARN_N; k++) {
        lo = g[k] < lo ? g[k] : lo;
        ncov += cov[k];
    }
    if (-lo < PLEARN_MIN_RANGE_DB) {
        fprintf(stderr, "%s: %s: the learnt pattern is flat (%.2f dB from maximum to minimum, less "
                "than %g): no directivity; is the antenna directional and the bearing right?\n",
                PROG, o->files[0], -lo, PLEARN_MIN_RANGE_DB);
        goto done;
    }
    plearn_loo(&L.set, &loo);
    for (r = 0; r < L.set.nrev; r++) {
        sq += L.set.rev[r].resid_db * L.set.rev[r].resid_db * (double)L.set.rev[r].n;
    }
    memset(&out, 0, sizeof(out));
    out.set = &L.set;
    out.g = g;
    out.covered = cov;
    out.loo = &loo;
    out.files = o->files;
    out.nfiles = o->nfiles;
    out.unknown_bearing = o->unknown;
    out.coverage_pct = 100.0 * ncov / PLEARN_N;
    out.resid_db = sqrt(sq / (double)L.set.ns);
    pout_summary(stderr, PROG, &out);
    if (pout_atomic(PROG, o->out, pout_pattern, &out) != 0 ||
        (o->report != NULL && pout_atomic(PROG, o->report, pout_report, &out) != 0) ||
        (o->plot != NULL && pout_plot(PROG, o->plot, &out) != 0)) {
        goto done;
    }
    status = 0;
done:
    free(L.set.s);
    free(L.set.rev);
    return status;
}

/* ---- --check ------------------------------------------------------------------------------ */

/* Mean absolute angle error of the tracker's correlation with p over the revolutions. */
static double mean_angle_error(const plearn_set_t *set, const arrest_pattern_t *p)
{
    double s = 0;
    size_t r;
    size_t n = 0;
    for (r = 0; r < set->nrev; r++) {
        double e;
        if (plearn_rev_error(set, r, p, &e) == 0) {
            s += fabs(e);
            n++;
        }
    }
    return n ? s / (double)n : NAN;
}

static int better(double a, double b)
{
    return a < b - CHECK_MARGIN_DB && a < 0.95 * b;
}

static int check(const opts_t *o)
{
    static arrest_pattern_t p, pm;
    char err[1200];
    double g[PLEARN_N], gm[PLEARN_N];
    plearn_fitq_t q, qm;
    loader_t L;
    int k;
    int warn = 0;
    int status = 1;
    if (patternfile_load(o->check, &p, err, sizeof(err)) != 0) {
        fprintf(stderr, "%s: %s\n", PROG, err);
        return 1;
    }
    if (load_all(&L, o) != 0) {
        goto done;
    }
    for (k = 0; k < PLEARN_N; k++) {
        g[k] = (double)arrest_pattern_gain(&p, (arrest_real_t)(k - 180));
        gm[k] = (double)arrest_pattern_gain(&p, (arrest_real_t)(180 - k));
    }
    plearn_to_pattern(gm, &pm);
    plearn_fit_quality(&L.set, g, &q);
    plearn_fit_quality(&L.set, gm, &qm);
    printf("%s --check %s against %s (%lu sweeps, %lu samples):\n", PROG, o->check, o->files[0],
           (unsigned long)L.set.nrev, (unsigned long)L.set.ns);
    printf("  as given: residual %.2f dB RMS, angle error mean %.2f deg; best rotation %+.1f deg "
           "(residual %.2f dB)\n", q.rms0, mean_angle_error(&L.set, &p), q.best_rot, q.rms_best);
    printf("  mirrored: residual %.2f dB RMS, angle error mean %.2f deg; best rotation %+.1f deg "
           "(residual %.2f dB)\n", qm.rms0, mean_angle_error(&L.set, &pm), qm.best_rot,
           qm.rms_best);
    if (better(qm.rms0, q.rms0) ||
        (better(qm.rms_best, q.rms_best) && better(qm.rms_best, q.rms0))) {
        fprintf(stderr, "%s: warning: %s fits %s better mirrored (gain at -x instead of x): its "
                "offsets are probably clockwise or orientation-minus-bearing; the library indexes "
                "the pattern by bearing minus orientation, counter-clockwise (traces/FORMAT.md)\n",
                PROG, o->check, o->files[0]);
        warn = 1;
    } else if (fabs(q.best_rot) > CHECK_MIN_ROT_DEG && better(q.rms_best, q.rms0)) {
        fprintf(stderr, "%s: warning: %s fits %s best rotated: its boresight (offset 0) appears to "
                "lie at %+.1f deg of the pattern's angles%s\n", PROG, o->check, o->files[0],
                q.best_rot, fabs(q.best_rot) > 150 ? " (antenna mounted backwards?)" : "");
        warn = 1;
    } else {
        printf("  the pattern's convention fits this trace\n");
    }
    status = warn ? 3 : 0;
done:
    free(L.set.s);
    free(L.set.rev);
    return status;
}

int main(int argc, char **argv)
{
    opts_t o;
    parse_opts(argc, argv, &o);
    return o.check != NULL ? check(&o) : learn(&o);
}
