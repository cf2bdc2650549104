/*
 * arrest-replay output rows and the sweep plot.
 */
#include "replay_out.h"

#include "csv.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Enough digits to round-trip the library's real type. */
#if ARREST_REAL_IS_DOUBLE
#define RF "%.17g"
#define RF_PREC 17
#else
#define RF "%.9g"
#define RF_PREC 9
#endif

static const char cols[] =
    "sweep,t_s,n_valid,d_obs_m,aoa_obs_deg,d_est_m,aoa_est_deg,v_rel_est_mps,v_l_est_mps,turn_deg,"
    "v_f_cmd_mps,n_clusters,mean_cluster_deg,mean_gap_deg,contrast,margin,flags,obs_err";
static const char truth_cols[] = "err_d_m,err_aoa_deg,err_v_l_mps";

const char *replay_columns(void)
{
    return cols;
}

const char *replay_truth_columns(void)
{
    return truth_cols;
}

void replay_out_init(replay_out_t *o, FILE *fp, int jsonl, int truth, int flush_each)
{
    memset(o, 0, sizeof(*o));
    o->fp = fp;
    o->jsonl = jsonl;
    o->truth = truth;
    o->flush_each = flush_each;
}

static int put_n(replay_out_t *o, const char *s, size_t n)
{
    if (fwrite(s, 1, n, o->fp) != n) {
        return -1;
    }
    if (o->flush_each && fflush(o->fp) != 0) {
        return -1;
    }
    return 0;
}

static int put(replay_out_t *o, const char *s)
{
    if (fputs(s, o->fp) == EOF) {
        return -1;
    }
    if (o->flush_each && fflush(o->fp) != 0) {
        return -1;
    }
    return 0;
}

int replay_out_header(replay_out_t *o)
{
    if (o->jsonl) {
        return 0;
    }
    snprintf(o->buf, sizeof(o->buf), "%s%s%s\n", cols, o->truth ? "," : "", o->truth ? truth_cols : "");
    return put(o, o->buf);
}

static double wrap180(double a)
{
    a = fmod(a + 180.0, 360.0);
    if (a < 0) {
        a += 360.0;
    }
    return a - 180.0;
}

/* a number or, for JSON, null; for CSV an empty field */
static int fmt_opt(char *dst, size_t n, int jsonl, double v)
{
    if (isnan(v)) {
        return snprintf(dst, n, "%s", jsonl ? "null" : "");
    }
    return snprintf(dst, n, "%.9g", v);
}

/* The CSV row, the bytes of snprintf "%ld,%.9g,%u," RF ... ",%u,%d" (+ ",%s,%s,%s" of fmt_opt with
 * ground truth) without printf: csv_format_g and csv_format_long give printf's digits exactly
 * (test-csv-parse checks them against snprintf on millions of values). */
static char *put_g(char *d, double v, int prec)
{
    return d + csv_format_g(d, v, prec);
}

static char *put_opt(char *d, double v)
{
    return isnan(v) ? d : put_g(d, v, 9);
}

static size_t csv_row(char *b, const replay_row_t *row, int truth)
{
    const arrest_tracker_result_t *r = row->res;
    char *d = b;
    d += csv_format_long(d, row->sweep);
    *d++ = ',';
    d = put_g(d, row->t_s, 9);
    *d++ = ',';
    d += csv_format_long(d, (long)(unsigned)r->aoa.n_valid);
    *d++ = ',';
    d = put_g(d, (double)r->d_obs_m, RF_PREC);
    *d++ = ',';
    d = put_g(d, (double)r->aoa_obs_deg, RF_PREC);
    *d++ = ',';
    d = put_g(d, (double)r->x_post[0], RF_PREC);
    *d++ = ',';
    d = put_g(d, (double)r->x_post[2], RF_PREC);
    *d++ = ',';
    d = put_g(d, (double)r->x_post[1], RF_PREC);
    *d++ = ',';
    d = put_g(d, (double)r->v_l_est_mps, RF_PREC);
    *d++ = ',';
    d = put_g(d, (double)r->turn_deg, RF_PREC);
    *d++ = ',';
    d = put_g(d, (double)r->v_f_cmd_mps, RF_PREC);
    *d++ = ',';
    d += csv_format_long(d, (long)(unsigned)r->aoa.n_clusters);
    *d++ = ',';
    d = put_g(d, (double)r->aoa.mean_cluster_deg, RF_PREC);
    *d++ = ',';
    d = put_g(d, (double)r->aoa.mean_gap_deg, RF_PREC);
    *d++ = ',';
    d = put_g(d, (double)r->aoa.contrast, RF_PREC);
    *d++ = ',';
    d = put_g(d, (double)r->aoa.margin, RF_PREC);
    *d++ = ',';
    d += csv_format_long(d, (long)(unsigned)r->flags);
    *d++ = ',';
    d += csv_format_long(d, (long)(int)r->obs_err);
    if (truth) {
        *d++ = ',';
        d = put_opt(d, row->err_d);
        *d++ = ',';
        d = put_opt(d, row->err_aoa);
        *d++ = ',';
        d = put_opt(d, row->err_vl);
    }
    *d++ = '\n';
    *d = '\0';
    return (size_t)(d - b);
}

int replay_out_row(replay_out_t *o, replay_row_t *row)
{
    const arrest_tracker_result_t *r = row->res;
    char ed[40], ea[40], ev[40];
    int len;
    row->err_d = isnan(row->truth_d) ? NAN : (double)r->x_post[0] - row->truth_d;
    row->err_aoa = isnan(row->truth_aoa) ? NAN : wrap180((double)r->x_post[2] - row->truth_aoa);
    row->err_vl = isnan(row->truth_vl) ? NAN : (double)r->v_l_est_mps - row->truth_vl;
    if (!o->jsonl) {
        return put_n(o, o->buf, csv_row(o->buf, row, o->truth));
    }
    fmt_opt(ed, sizeof(ed), o->jsonl, row->err_d);
    fmt_opt(ea, sizeof(ea), o->jsonl, row->err_aoa);
    fmt_opt(ev, sizeof(ev), o->jsonl, row->err_vl);
    len = snprintf(o->buf, sizeof(o->buf),
                   "{\"sweep\":%ld,\"t_s\":%.9g,\"n_valid\":%u,\"d_obs_m\":" RF ",\"aoa_obs_deg\":" RF
                   ",\"d_est_m\":" RF ",\"aoa_est_deg\":" RF ",\"v_rel_est_mps\":" RF
                   ",\"v_l_est_mps\":" RF ",\"turn_deg\":" RF ",\"v_f_cmd_mps\":" RF
                   ",\"n_clusters\":%u,\"mean_cluster_deg\":" RF ",\"mean_gap_deg\":" RF
                   ",\"contrast\":" RF ",\"margin\":" RF ",\"flags\":%u,\"obs_err\":%d",
                   row->sweep, row->t_s, (unsigned)r->aoa.n_valid, r->d_obs_m, r->aoa_obs_deg,
                   r->x_post[0], r->x_post[2], r->x_post[1], r->v_l_est_mps, r->turn_deg,
                   r->v_f_cmd_mps, (unsigned)r->aoa.n_clusters, r->aoa.mean_cluster_deg,
                   r->aoa.mean_gap_deg, r->aoa.contrast, r->aoa.margin, (unsigned)r->flags,
                   (int)r->obs_err);
    if (o->truth) {
        len += snprintf(o->buf + len, sizeof(o->buf) - (size_t)len,
                        ",\"err_d_m\":%s,\"err_aoa_deg\":%s,\"err_v_l_mps\":%s", ed, ea, ev);
    }
    snprintf(o->buf + len, sizeof(o->buf) - (size_t)len, "}\n");
    return put(o, o->buf);
}

int replay_out_finish(replay_out_t *o)
{
    if (o->fp == NULL) {
        return 0;
    }
    if (fflush(o->fp) != 0 || ferror(o->fp)) {
        if (errno == 0) {
            errno = EIO;
        }
        return -1;
    }
    return 0;
}

int replay_plot_sweep(const arrest_sweep_t *sw, const arrest_pattern_t *pat,
                      const arrest_tracker_result_t *res, double true_aoa_deg, const char *out,
                      long sweep, const char *prog)
{
    char def[64];
    char script[4096 + 64];
    FILE *fp;
    arrest_real_t lo = 0, hi = 0;
    uint32_t k;
    int png;
    double beta = (double)res->aoa_obs_deg;
    double floor_db;
    if (out == NULL) {
        snprintf(def, sizeof(def), "sweep-%ld.svg", sweep);
        out = def;
    }
    png = strlen(out) > 4 && strcmp(out + strlen(out) - 4, ".png") == 0;
    if (arrest_sweep_extrema(sw, &lo, &hi) != ARREST_OK) {
        fprintf(stderr, "%s: sweep %ld has no samples to plot\n", prog, sweep);
        return 1;
    }
    floor_db = floor((double)(lo - hi)) - 3.0;
    if (floor_db > -ARREST_PATTERN_MODEL_FTB_DB - 3.0) {
        floor_db = -ARREST_PATTERN_MODEL_FTB_DB - 3.0;
    }
    snprintf(script, sizeof(script), "%s.gp", out);
    fp = fopen(script, "w");
    if (fp == NULL) {
        fprintf(stderr, "%s: cannot write %s: %s\n", prog, script, strerror(errno));
        return 1;
    }
    fprintf(fp, "# arrest-replay --plot-sweep %ld: RSSI r' = r - max(r) against the pattern shifted to the\n"
                "# estimated bearing (eq. (8)-(9)); run: gnuplot %s\n", sweep, script);
    fprintf(fp, "set terminal %s size 640,640\nset output '%s'\n", png ? "pngcairo" : "svg", out);
    fprintf(fp, "set polar\nset angles degrees\nset size square\nset grid polar 30\nunset xtics\nunset ytics\n"
                "set border 0\nset rrange [%g:0]\nset rtics 5\nset key outside bottom center\n", floor_db);
    fprintf(fp, "set title 'sweep %ld: %u samples, %u clusters, estimate %.1f deg%s'\n", sweep,
            (unsigned)res->aoa.n_valid, (unsigned)res->aoa.n_clusters, beta,
            isnan(true_aoa_deg) ? "" : " (truth shown)");
    fprintf(fp, "$rssi << EOD\n");
    for (k = 0; k < ARREST_SWEEP_BINS; k++) {
        arrest_real_t v;
        if (arrest_sweep_value(sw, (uint16_t)k, &v) == ARREST_OK) {
            fprintf(fp, "%.3f %.3f\n", (double)arrest_sweep_bin_angle(k), (double)(v - hi));
        }
    }
    fprintf(fp, "EOD\n$fit << EOD\n");
    for (k = 0; k <= 360; k++) {
        double phi = -180.0 + (double)k;
        fprintf(fp, "%.3f %.3f\n", phi, (double)arrest_pattern_gain(pat, (arrest_real_t)(beta - phi)));
    }
    fprintf(fp, "EOD\n$est << EOD\n%.3f %g\n%.3f 0\nEOD\n", beta, floor_db, beta);
    if (!isnan(true_aoa_deg)) {
        fprintf(fp, "$truth << EOD\n%.3f %g\n%.3f 0\nEOD\n", true_aoa_deg, floor_db, true_aoa_deg);
    }
    fprintf(fp, "plot $fit using 1:2 with lines lw 2 title 'pattern shifted to the estimate', \\\n"
                "     $rssi using 1:2 with points pt 7 ps 0.5 title \"RSSI - max (dB)\", \\\n"
                "     $est using 1:2 with lines dt 2 lw 2 title 'estimate'");
    if (!isnan(true_aoa_deg)) {
        fprintf(fp, ", \\\n     $truth using 1:2 with lines dt 3 lw 2 title 'truth'");
    }
    fprintf(fp, "\n");
    if (fclose(fp) != 0) {
        fprintf(stderr, "%s: cannot write %s: %s\n", prog, script, strerror(errno));
        return 1;
    }
    {
        char cmd[8300];
        int rc;
        snprintf(cmd, sizeof(cmd), "gnuplot '%s'", script);
        rc = system(cmd);
        if (rc != 0) {
            fprintf(stderr, "%s: gnuplot failed (status %d) on %s; is gnuplot-nox installed?\n", prog, rc,
                    script);
            return 1;
        }
    }
    fprintf(stderr, "%s: wrote %s (script %s)\n", prog, out, script);
    return 0;
}
