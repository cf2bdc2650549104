/*
 * arrest-pattern's outputs (pattern_out.h).
 */
#include "pattern_out.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int pout_atomic(const char *prog, const char *path, pout_writer_t fn, const void *ctx)
{
    struct stat sb;
    char *tmp;
    FILE *f;
    int rc;
    if (strcmp(path, "-") == 0 || (stat(path, &sb) == 0 && !S_ISREG(sb.st_mode))) {
        f = strcmp(path, "-") == 0 ? stdout : fopen(path, "w");
        if (f == NULL) {
            fprintf(stderr, "%s: %s: %s\n", prog, path, strerror(errno));
            return -1;
        }
        rc = fn(f, ctx);
        rc |= fflush(f) != 0 || ferror(f);
        if (f != stdout) {
            rc |= fclose(f) != 0;
        }
        if (rc != 0) {
            fprintf(stderr, "%s: %s: write error: %s\n", prog, path, strerror(errno));
            return -1;
        }
        return 0;
    }
    tmp = malloc(strlen(path) + 32);
    if (tmp == NULL) {
        fprintf(stderr, "%s: out of memory\n", prog);
        return -1;
    }
    sprintf(tmp, "%s.tmp%ld", path, (long)getpid());
    f = fopen(tmp, "w");
    if (f == NULL) {
        fprintf(stderr, "%s: %s: %s\n", prog, path, strerror(errno));
        free(tmp);
        return -1;
    }
    rc = fn(f, ctx);
    rc |= fflush(f) != 0 || ferror(f);
    rc |= fclose(f) != 0;
    if (rc != 0 || rename(tmp, path) != 0) {
        fprintf(stderr, "%s: %s: write error: %s\n", prog, path, strerror(errno));
        remove(tmp);
        free(tmp);
        return -1;
    }
    free(tmp);
    return 0;
}

static void loo_text(char *buf, size_t n, const plearn_loo_t *l)
{
    if (l->n == 0) {
        snprintf(buf, n, "not available (needs 2 revolutions or more)");
    } else {
        snprintf(buf, n, "mean %.2f, P90 %.2f, max %.2f deg over %lu revolutions%s", l->mean_abs,
                 l->p90_abs, l->max_abs, (unsigned long)l->n, l->failed ? " (some refused)" : "");
    }
}

int pout_pattern(FILE *f, const void *ctx)
{
    const pout_t *o = ctx;
    char loo[200];
    int k;
    int i;
    loo_text(loo, sizeof(loo), o->loo);
    fprintf(f, "# arrest-pattern: gain pattern learnt from calibration spins (docs/pattern.md)\n");
    fprintf(f, "# from:");
    for (i = 0; i < o->nfiles; i++) {
        fprintf(f, " %s", o->files[i]);
    }
    fprintf(f, "\n# sweeps %lu, samples %lu, coverage %.1f%% of the offsets (the rest interpolated "
               "on the circle)\n", (unsigned long)o->set->nrev, (unsigned long)o->set->ns,
            o->coverage_pct);
    fprintf(f, "# smoothing: local linear, circular Gaussian kernel of %g deg full width at half "
               "maximum\n",
            o->set->smooth_deg);
    fprintf(f, "# bearing: %s\n", o->unknown_bearing ?
            "unknown (revolutions aligned among themselves; offset 0 at the learnt maximum)" :
            "known (true_aoa_deg)");
    fprintf(f, "# residual %.2f dB RMS; leave-one-revolution-out angle error: %s\n", o->resid_db,
            loo);
    fprintf(f, "angle_deg,gain_db\n");
    for (k = 0; k < PLEARN_N; k++) {
        fprintf(f, "%d,%.3f\n", k - 180, o->g[k] + 0.0);
    }
    return ferror(f) ? -1 : 0;
}

static void json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') {
            fprintf(f, "\\%c", c);
        } else if (c < 0x20) {
            fprintf(f, "\\u%04x", c);
        } else {
            fputc(c, f);
        }
    }
    fputc('"', f);
}

int pout_report(FILE *f, const void *ctx)
{
    const pout_t *o = ctx;
    const plearn_set_t *s = o->set;
    size_t r;
    int i;
    fprintf(f, "{\n  \"tool\": \"arrest-pattern\",\n  \"files\": [");
    for (i = 0; i < o->nfiles; i++) {
        fprintf(f, "%s", i ? ", " : "");
        json_str(f, o->files[i]);
    }
    fprintf(f, "],\n  \"bearing\": \"%s\",\n  \"smooth_deg\": %g,\n",
            o->unknown_bearing ? "unknown" : "known", s->smooth_deg);
    fprintf(f, "  \"sweeps\": %lu,\n  \"samples\": %lu,\n  \"coverage_pct\": %.2f,\n  "
               "\"residual_db\": %.4f,\n", (unsigned long)s->nrev, (unsigned long)s->ns,
            o->coverage_pct, o->resid_db);
    fprintf(f, "  \"loo\": {\"n\": %lu, \"refused\": %lu", (unsigned long)o->loo->n,
            (unsigned long)o->loo->failed);
    if (o->loo->n > 0) {
        fprintf(f, ", \"mean_abs_deg\": %.4f, \"p90_abs_deg\": %.4f, \"max_abs_deg\": %.4f, "
                   "\"mean_signed_deg\": %.4f", o->loo->mean_abs, o->loo->p90_abs, o->loo->max_abs,
                o->loo->mean_signed);
    }
    fprintf(f, "},\n  \"revolutions\": [\n");
    for (r = 0; r < s->nrev; r++) {
        const plearn_rev_t *v = &s->rev[r];
        fprintf(f, "    {\"file\": %d, \"sweep\": %ld, \"line\": %lu, \"samples\": %lu, "
                   "\"span_deg\": %.2f, \"bearing_deg\": %.3f, \"level_dbm\": %.3f, "
                   "\"residual_db\": %.4f, \"loo_error_deg\": ", v->file, v->sweep, v->line,
                (unsigned long)v->n, v->span_deg, v->bearing_deg, v->level_db, v->resid_db);
        if (v->loo_ok) {
            fprintf(f, "%.4f}", v->loo_err_deg);
        } else {
            fprintf(f, "null}");
        }
        fprintf(f, "%s\n", r + 1 < s->nrev ? "," : "");
    }
    fprintf(f, "  ]\n}\n");
    return ferror(f) ? -1 : 0;
}

void pout_summary(FILE *f, const char *prog, const pout_t *o)
{
    const plearn_set_t *s = o->set;
    char loo[200];
    size_t r;
    double worst = 0;
    size_t iw = 0;
    loo_text(loo, sizeof(loo), o->loo);
    for (r = 0; r < s->nrev; r++) {
        if (s->rev[r].resid_db > worst) {
            worst = s->rev[r].resid_db;
            iw = r;
        }
    }
    fprintf(f, "%s: %lu sweeps, %lu samples, coverage %.1f%%, smoothing %g deg, bearing %s\n", prog,
            (unsigned long)s->nrev, (unsigned long)s->ns, o->coverage_pct, s->smooth_deg,
            o->unknown_bearing ? "unknown" : "known");
    fprintf(f, "%s: residual %.2f dB RMS over all samples; worst sweep %ld of %s: %.2f dB\n", prog,
            o->resid_db, s->nrev ? s->rev[iw].sweep : 0L, s->nrev ? o->files[s->rev[iw].file] : "-",
            worst);
    for (r = 0; r < s->nrev; r++) {
        const plearn_rev_t *v = &s->rev[r];
        fprintf(f, "%s:   sweep %ld: %lu samples, span %.0f deg, residual %.2f dB", prog, v->sweep,
                (unsigned long)v->n, v->span_deg, v->resid_db);
        if (v->loo_ok) {
            fprintf(f, ", leave-out angle error %+.2f deg\n", v->loo_err_deg);
        } else {
            fprintf(f, "\n");
        }
    }
    fprintf(f, "%s: leave-one-revolution-out angle error%s: %s\n", prog,
            o->unknown_bearing ? " (against the learnt alignment)" : "", loo);
}

static int plot_script(FILE *fp, const void *ctx)
{
    const pout_t *o = ((const void *const *)ctx)[0];
    const char *out = ((const void *const *)ctx)[1];
    const plearn_set_t *s = o->set;
    double lo = 0;
    size_t i;
    int k;
    int png = strlen(out) > 4 && strcmp(out + strlen(out) - 4, ".png") == 0;
    for (k = 0; k < PLEARN_N; k++) {
        lo = o->g[k] < lo ? o->g[k] : lo;
    }
    lo = floor(lo) - 6.0;
    fprintf(fp, "# arrest-pattern --plot: the learnt pattern over the samples (RSSI - level of "
                "their revolution)\n# run: gnuplot THIS_FILE\n");
    fprintf(fp, "set terminal %s size 640,640\nset output '%s'\n", png ? "pngcairo" : "svg", out);
    fprintf(fp, "set polar\nset angles degrees\nset size square\nset grid polar 30\nunset xtics\n"
                "unset ytics\nset border 0\nset rrange [%g:3]\nset rtics 5\n"
                "set key outside bottom center\n", lo);
    fprintf(fp, "set title 'learnt pattern: %lu sweeps, %lu samples, %g deg smoothing'\n",
            (unsigned long)s->nrev, (unsigned long)s->ns, s->smooth_deg);
    fprintf(fp, "$samples << EOD\n");
    for (i = 0; i < s->ns; i++) {
        double y = s->s[i].rssi_dbm - s->rev[s->s[i].rev].level_db;
        fprintf(fp, "%.3f %.3f\n", s->s[i].off_deg, y < lo ? lo : y);
    }
    fprintf(fp, "EOD\n$pattern << EOD\n");
    for (k = 0; k <= PLEARN_N; k++) {
        fprintf(fp, "%d %.3f\n", k - 180, o->g[k % PLEARN_N]);
    }
    fprintf(fp, "EOD\nplot $samples using 1:2 with points pt 7 ps 0.3 title 'samples (dB)', \\\n"
                "     $pattern using 1:2 with lines lw 2 title 'learnt pattern (dB)'\n");
    return ferror(fp) ? -1 : 0;
}

int pout_plot(const char *prog, const char *path, const pout_t *o)
{
    char *script = malloc(strlen(path) + 8);
    char *tmp = malloc(strlen(path) + 40);
    char *cmd = malloc(2 * strlen(path) + 80);
    const void *ctx[2];
    const char *ext = strrchr(path, '.');
    int rc = 1;
    if (script == NULL || tmp == NULL || cmd == NULL) {
        fprintf(stderr, "%s: out of memory\n", prog);
        goto out;
    }
    if (strchr(path, '\'') != NULL) {
        fprintf(stderr, "%s: --plot %s: a quote in the file name is not supported\n", prog, path);
        goto out;
    }
    sprintf(script, "%s.gp", path);
    /* gnuplot draws to a temporary name with the same extension, renamed when complete */
    sprintf(tmp, "%s.tmp%ld%s", path, (long)getpid(),
            ext != NULL && strchr(ext, '/') == NULL ? ext : "");
    ctx[0] = o;
    ctx[1] = tmp;
    if (pout_atomic(prog, script, plot_script, ctx) != 0) {
        goto out;
    }
    sprintf(cmd, "gnuplot '%s'", script);
    if (system(cmd) != 0) {
        fprintf(stderr, "%s: gnuplot failed on %s; is gnuplot-nox installed?\n", prog, script);
        remove(tmp);
        goto out;
    }
    if (rename(tmp, path) != 0) {
        fprintf(stderr, "%s: %s: %s\n", prog, path, strerror(errno));
        remove(tmp);
        goto out;
    }
    ctx[1] = path; /* the script kept beside the plot draws the plot itself */
    if (pout_atomic(prog, script, plot_script, ctx) != 0) {
        goto out;
    }
    fprintf(stderr, "%s: wrote %s (script %s)\n", prog, path, script);
    rc = 0;
out:
    free(script);
    free(tmp);
    free(cmd);
    return rc;
}
