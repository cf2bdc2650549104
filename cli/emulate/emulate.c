/*
 * arrest-emulate: the closed-loop Leader / TrackBot emulation of Section VII of the paper
 * (docs/emulation.md). For each setting (v_L^max, v_F^max, controlled errors) and each strategy,
 * `--runs` independent Leader paths of `--periods` periods; the TrackBot runs the library's tracker
 * on sweeps synthesised for the true geometry (Section VII-A interpolation of calibration samples,
 * or arrest-synth's channel model) or on observations with controlled errors (Section X-B).
 *
 * Output: one JSON object (JSON Lines) or CSV row per setting and strategy on stdout; optionally
 * every period (--steps) and the quantiles of the distance and of the errors (--cdf).
 * Exit status: 0 success, 1 runtime error (unreadable or unusable file: FILE:LINE: message),
 * 2 usage error.
 */
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "arrest/arrest.h"
#include "arrest/dare.h"
#include "dare_text.h"
#include "cliutil.h"
#include "csv.h"
#include "emulate_follow.h"
#include "emulate_opts.h"
#include "emulate_jobs.h"
#include "emu_scan.h"
#include "emulate_sim.h"
#include "patternfile.h"
#include "stats.h"
#include "synth_model.h"
#include "synth_pattern.h"

#define PROG "arrest-emulate"
#define usage_error(...) cli_usage_error(PROG, __VA_ARGS__)
#define strategy_names cli_strategy_names
#define env_names emu_env_names
/* the channel draws kept for reuse across settings (emu_cache_t), bytes */
#define EMU_CACHE_BYTES ((size_t)1 << 30)

/* ---- statistics ------------------------------------------------------------------------------ */

/* the engine's exact store (cli/common/stats.h); out of memory ends the tool */
static void vec_push(stats_vec_t *a, double x)
{
    if (stats_vec_push(a, x) != 0) {
        fprintf(stderr, PROG ": out of memory\n");
        exit(1);
    }
}

/* Everything gathered over the runs of one setting and strategy. */
typedef struct {
    stats_vec_t dist;
    stats_vec_t ed;
    stats_vec_t ea;
    stats_vec_t ev;
    double end_sum;
    long n_runs;
    long predict_only;
    long clamp_high;
    long steps;
    /* for --steps */
    FILE *steps_fp;
    const char *strategy;
    double vl;
    double vf;
    double cd;
    double ca;
    int ctrl;
    long run;
    uint64_t seed;
    int speed_estimated;
    double last_d;
    emu_follow_t fol;
    emu_link_stats_t link; /* sums over the periods (delay_max_ms: the largest) */
} acc_t;

static void link_add(emu_link_stats_t *sum, const emu_link_stats_t *x)
{
    sum->heard += x->heard;
    sum->binned += x->binned;
    sum->queue_drops += x->queue_drops;
    sum->retry_drops += x->retry_drops;
    sum->late += x->late;
    sum->shifted += x->shifted;
    sum->delay_sum_ms += x->delay_sum_ms;
    sum->delayed += x->delayed;
    sum->delay_max_ms = x->delay_max_ms > sum->delay_max_ms ? x->delay_max_ms : sum->delay_max_ms;
}

/* --pool: add one setting's statistics to the strategy's pooled ones */
static void acc_merge(acc_t *p, const acc_t *a)
{
    if (stats_vec_append(&p->dist, &a->dist) != 0 || stats_vec_append(&p->ed, &a->ed) != 0 ||
        stats_vec_append(&p->ea, &a->ea) != 0 || stats_vec_append(&p->ev, &a->ev) != 0) {
        fprintf(stderr, PROG ": out of memory\n");
        exit(1);
    }
    p->end_sum += a->end_sum;
    p->n_runs += a->n_runs;
    p->predict_only += a->predict_only;
    p->clamp_high += a->clamp_high;
    p->steps += a->steps;
    link_add(&p->link, &a->link);
    if (emu_follow_merge(&p->fol, &a->fol) != 0) {
        fprintf(stderr, PROG ": out of memory\n");
        exit(1);
    }
}

static void acc_free(acc_t *a)
{
    stats_vec_free(&a->dist);
    stats_vec_free(&a->ed);
    stats_vec_free(&a->ea);
    stats_vec_free(&a->ev);
    emu_follow_free(&a->fol);
}

/* -j --pool: one setting's statistics to the parent (the same program: the struct as it is,
 * then the values of its vectors); 0 or -1 */
static int vec_save(FILE *f, const stats_vec_t *v)
{
    return fwrite(v->v, sizeof(double), v->n, f) == v->n ? 0 : -1;
}

static int vec_load(FILE *f, stats_vec_t *v)
{
    size_t n = v->n;
    v->v = malloc((n > 0 ? n : 1) * sizeof(double));
    v->cap = n;
    if (v->v == NULL) {
        v->n = v->cap = 0;
        return -1;
    }
    return fread(v->v, sizeof(double), n, f) == n ? 0 : -1;
}

static int acc_save(FILE *f, const acc_t *a)
{
    if (fwrite(a, sizeof(*a), 1, f) != 1 || vec_save(f, &a->dist) != 0 ||
        vec_save(f, &a->ed) != 0 || vec_save(f, &a->ea) != 0 || vec_save(f, &a->ev) != 0 ||
        vec_save(f, &a->fol.settle) != 0) {
        return -1;
    }
    return 0;
}

/* 0; -1 at the end of the file; 1 on a short read or out of memory (nothing kept) */
static int acc_load(FILE *f, acc_t *a)
{
    int bad;
    if (fread(a, sizeof(*a), 1, f) != 1) {
        return -1;
    }
    a->dist.v = a->ed.v = a->ea.v = a->ev.v = a->fol.settle.v = NULL;
    bad = vec_load(f, &a->dist) | vec_load(f, &a->ed) | vec_load(f, &a->ea) |
          vec_load(f, &a->ev) | vec_load(f, &a->fol.settle);
    if (bad) {
        acc_free(a);
        return 1;
    }
    return 0;
}

static void acc_reset(acc_t *a)
{
    a->dist.n = a->ed.n = a->ea.n = a->ev.n = 0;
    a->end_sum = 0.0;
    a->n_runs = 0;
    a->predict_only = 0;
    a->clamp_high = 0;
    a->steps = 0;
    memset(&a->link, 0, sizeof(a->link));
}

/* A line built piece by piece (no unsequenced buffer juggling in one printf). */
typedef struct {
    char s[8192];
    size_t n;
    int fields; /* CSV fields so far: a comma goes before every one but the first */
} sb_t;

static void sb_vadd(sb_t *b, const char *fmt, va_list ap)
{
    if (b->n + 1 < sizeof(b->s)) {
        int k = vsnprintf(b->s + b->n, sizeof(b->s) - b->n, fmt, ap);
        if (k > 0) {
            b->n += (size_t)k;
            if (b->n >= sizeof(b->s)) {
                b->n = sizeof(b->s) - 1;
            }
        }
    }
}

#if defined(__GNUC__)
static void sb_add(sb_t *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void sb_field(sb_t *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
#endif

static void sb_add(sb_t *b, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    sb_vadd(b, fmt, ap);
    va_end(ap);
}

/* one CSV field */
static void sb_field(sb_t *b, const char *fmt, ...)
{
    va_list ap;
    if (b->fields++ > 0) {
        sb_add(b, ",");
    }
    va_start(ap, fmt);
    sb_vadd(b, fmt, ap);
    va_end(ap);
}

/* a number: %.6g; NaN is an empty CSV field */
static void sb_fnum(sb_t *b, double x)
{
    if (isnan(x)) {
        sb_field(b, "%s", "");
    } else {
        sb_field(b, "%.6g", x);
    }
}

/* a JSON member "key":number (null for NaN), with the comma unless it opens the object */
static void sb_jnum(sb_t *b, const char *key, double x)
{
    if (b->n > 0 && b->s[b->n - 1] != '{') {
        sb_add(b, ",");
    }
    if (isnan(x)) {
        sb_add(b, "\"%s\":null", key);
    } else {
        sb_add(b, "\"%s\":%.6g", key, x);
    }
}

static int sb_write(const sb_t *b, FILE *fp)
{
    return fwrite(b->s, 1, b->n, fp) == b->n ? 0 : -1;
}

static int on_step(const emu_step_t *st, void *user)
{
    acc_t *a = user;
    a->steps++;
    link_add(&a->link, &st->link);
    emu_follow_step(&a->fol, st);
    vec_push(&a->dist, st->true_d_m);
    a->last_d = st->true_d_m;
    if (st->flags & ARREST_TRK_PREDICT_ONLY) {
        a->predict_only++;
    }
    if (st->flags & ARREST_TRK_CLAMP_HIGH) {
        a->clamp_high++;
    }
    if (st->have_est) {
        vec_push(&a->ed, fabs(st->err_d_m));
        vec_push(&a->ea, fabs(st->err_aoa_deg));
        if (a->speed_estimated) {
            vec_push(&a->ev, fabs(st->err_v_l_mps));
        }
    }
    if (a->steps_fp != NULL) {
        static sb_t b;
        int have = st->have_est;
        int obs = !(st->flags & ARREST_TRK_PREDICT_ONLY) && have;
        int spd = have && a->speed_estimated;
        b.n = 0;
        b.fields = 0;
        sb_field(&b, "%s", a->strategy);
        sb_fnum(&b, a->vl);
        sb_fnum(&b, a->vf);
        sb_fnum(&b, a->ctrl ? a->cd : NAN);
        sb_fnum(&b, a->ctrl ? a->ca : NAN);
        sb_field(&b, "%ld", a->run);
        sb_field(&b, "%llu", (unsigned long long)a->seed);
        sb_field(&b, "%ld", st->period);
        sb_fnum(&b, st->t_s);
        sb_field(&b, "%.4f", st->leader_x);
        sb_field(&b, "%.4f", st->leader_y);
        sb_field(&b, "%.3f", st->leader_heading_deg);
        sb_field(&b, "%.4f", st->leader_speed_mps);
        sb_field(&b, "%.4f", st->trackbot_x);
        sb_field(&b, "%.4f", st->trackbot_y);
        sb_field(&b, "%.3f", st->trackbot_heading_deg);
        sb_field(&b, "%.4f", st->true_d_m);
        sb_field(&b, "%.3f", st->true_aoa_deg);
        sb_field(&b, "%.4f", st->true_v_l_mps);
        sb_field(&b, "%d", st->n_valid);
        sb_fnum(&b, obs ? st->d_obs_m : NAN);
        sb_fnum(&b, obs ? st->aoa_obs_deg : NAN);
        sb_fnum(&b, have ? st->d_est_m : NAN);
        sb_fnum(&b, have ? st->aoa_est_deg : NAN);
        sb_fnum(&b, spd ? st->v_l_est_mps : NAN);
        sb_fnum(&b, have ? st->err_d_m : NAN);
        sb_fnum(&b, have ? st->err_aoa_deg : NAN);
        sb_fnum(&b, spd ? st->err_v_l_mps : NAN);
        sb_field(&b, "%.3f", st->turn_deg);
        sb_field(&b, "%.4f", st->v_f_cmd_mps);
        sb_field(&b, "%u", (unsigned)st->flags);
        sb_field(&b, "%u", (unsigned)st->mode);
        sb_fnum(&b, spd ? st->v_l_var : NAN);
        sb_add(&b, "\n");
        if (sb_write(&b, a->steps_fp) != 0 || ferror(a->steps_fp)) {
            return 2;
        }
    }
    return 0;
}

static const char steps_header[] =
    "strategy,vl_max_mps,vf_max_mps,ctrl_dist_err_m,ctrl_angle_err_deg,run,seed,period,t_s,"
    "leader_x_m,leader_y_m,leader_heading_deg,leader_speed_mps,trackbot_x_m,trackbot_y_m,"
    "trackbot_heading_deg,true_d_m,true_aoa_deg,true_v_l_mps,n_valid,d_obs_m,aoa_obs_deg,d_est_m,"
    "aoa_est_deg,v_l_est_mps,err_d_m,err_aoa_deg,err_v_l_mps,turn_deg,v_f_cmd_mps,flags,mode,"
    "v_l_var";

static const char summary_header[] =
    "strategy,source,env,scan,vl_max_mps,vf_max_mps,vf_ratio,dt_s,d_th_m,ctrl_dist_err_m,"
    "ctrl_angle_err_deg,runs,periods,seed,feasible,steps,p_within_dth,d_mean_m,d_p50_m,d_p90_m,"
    "d_p99_m,d_max_m,d_end_mean_m,derr_mean_m,derr_p50_m,derr_p90_m,derr_p99_m,derr_max_m,"
    "derr_within_1m,derr_within_1_5m,aerr_mean_deg,aerr_p50_deg,aerr_p90_deg,aerr_p99_deg,"
    "aerr_max_deg,aerr_within_40deg,verr_mean_mps,verr_p50_mps,verr_p90_mps,verr_p99_mps,"
    "verr_max_mps,verr_within_1mps,predict_only_frac,clamp_high_frac,note";

typedef struct {
    const char *name;
    double mean, p50, p90, p99, max;
} qs_t;

static void quant(stats_vec_t *a, qs_t *q)
{
    stats_vec_sort(a);
    q->mean = stats_vec_mean(a);
    q->p50 = stats_vec_pct(a, 50);
    q->p90 = stats_vec_pct(a, 90);
    q->p99 = stats_vec_pct(a, 99);
    q->max = stats_vec_pct(a, 100);
}

/* A JSON object {"n":..,"mean":..,...} of one error quantity. */
static void json_block(sb_t *b, const char *key, const qs_t *q, size_t n, const char *wk1,
                       double w1, const char *wk2, double w2)
{
    sb_add(b, ",\"%s\":{\"n\":%lu", key, (unsigned long)n);
    sb_jnum(b, "mean", q->mean);
    sb_jnum(b, "p50", q->p50);
    sb_jnum(b, "p90", q->p90);
    sb_jnum(b, "p99", q->p99);
    sb_jnum(b, "max", q->max);
    if (wk1 != NULL) {
        sb_jnum(b, wk1, w1);
    }
    if (wk2 != NULL) {
        sb_jnum(b, wk2, w2);
    }
    sb_add(b, "}");
}

/* ---- main ------------------------------------------------------------------------------------ */

typedef struct {
    const opts_t *o;
    const char *strategy;
    double vl, vf, ratio, cd, ca;
    int feasible;
    char reason[320];
} row_t;

/* The summary row of one setting and strategy; its sorted vectors also give the CDF rows. */
/* The figures of one summary row. */
typedef struct {
    qs_t qd, qed, qea, qev;
    double p_within, end_mean, ed1, ed15, ea40, ev1, po, ch;
} figs_t;

static void row_figures(const row_t *rw, acc_t *a, figs_t *f)
{
    const opts_t *o = rw->o;
    f->p_within = f->end_mean = f->ed1 = f->ed15 = f->ea40 = f->ev1 = f->po = f->ch = NAN;
    f->qd.mean = f->qd.p50 = f->qd.p90 = f->qd.p99 = f->qd.max = NAN;
    f->qed = f->qea = f->qev = f->qd;
    if (!rw->feasible) {
        return;
    }
    f->p_within = stats_vec_frac_le(&a->dist, o->d_th);
    f->end_mean = a->end_sum / (double)a->n_runs;
    f->ed1 = stats_vec_frac_le(&a->ed, 1.0);
    f->ed15 = stats_vec_frac_le(&a->ed, 1.5);
    f->ea40 = stats_vec_frac_le(&a->ea, 40.0);
    f->ev1 = stats_vec_frac_le(&a->ev, 1.0);
    f->po = (double)a->predict_only / (double)a->steps;
    f->ch = (double)a->clamp_high / (double)a->steps;
    quant(&a->dist, &f->qd);
    quant(&a->ed, &f->qed);
    quant(&a->ea, &f->qea);
    quant(&a->ev, &f->qev);
}

/* One JSON Lines object. */
/* With --link-loss: what the serial link did, over every period of the row. */
static void link_json(sb_t *b, const emu_link_config_t *c, const emu_link_stats_t *l)
{
    double heard = l->heard > 0 ? (double)l->heard : NAN;
    sb_add(b, ",\"link\":{\"bin_by\":\"%s\"", c->by_arrival ? "arrival" : "reception");
    sb_jnum(b, "loss", c->loss);
    sb_jnum(b, "clock_err_ms", c->by_arrival ? NAN : c->clock_err_ms);
    sb_add(b, ",\"heard\":%d", l->heard);
    sb_jnum(b, "binned_frac", (double)l->binned / heard);
    sb_jnum(b, "queue_drop_frac", (double)l->queue_drops / heard);
    sb_jnum(b, "retry_drop_frac", (double)l->retry_drops / heard);
    sb_jnum(b, "late_frac", (double)l->late / heard);
    sb_jnum(b, "shifted_frac", l->binned > 0 ? (double)l->shifted / (double)l->binned : NAN);
    sb_jnum(b, "delay_mean_ms", l->delayed > 0 ? l->delay_sum_ms / (double)l->delayed : NAN);
    sb_jnum(b, "delay_max_ms", l->delay_max_ms);
    sb_add(b, "}");
}

static void row_json(sb_t *b, const row_t *rw, const acc_t *a, const figs_t *f, const char *src)
{
    const opts_t *o = rw->o;
    sb_add(b, "{\"strategy\":\"%s\",\"source\":\"%s\",\"env\":", rw->strategy, src);
    if (o->ctrl) {
        sb_add(b, "null");
    } else {
        sb_add(b, "\"%s\"", o->env);
    }
    sb_add(b, ",\"scan\":\"%s\"", o->scan_concurrent ? "concurrent" : "snapshot");
    sb_jnum(b, "vl_max_mps", rw->vl);
    sb_jnum(b, "vf_max_mps", rw->vf);
    sb_jnum(b, "vf_ratio", rw->ratio);
    sb_jnum(b, "dt_s", o->dt);
    sb_jnum(b, "d_th_m", o->d_th);
    sb_jnum(b, "ctrl_dist_err_m", rw->cd);
    sb_jnum(b, "ctrl_angle_err_deg", rw->ca);
    sb_add(b, ",\"runs\":%ld,\"periods\":%ld,\"seed\":%llu,\"feasible\":%s", o->runs,
           o->periods, (unsigned long long)o->seed, rw->feasible ? "true" : "false");
    if (!rw->feasible) {
        sb_add(b, ",\"reason\":\"%s\"}\n", rw->reason);
        return;
    }
    sb_add(b, ",\"steps\":%ld", a->steps);
    sb_jnum(b, "p_within_dth", f->p_within);
    sb_add(b, ",\"distance_m\":{");
    sb_jnum(b, "mean", f->qd.mean);
    sb_jnum(b, "p50", f->qd.p50);
    sb_jnum(b, "p90", f->qd.p90);
    sb_jnum(b, "p99", f->qd.p99);
    sb_jnum(b, "max", f->qd.max);
    sb_jnum(b, "end_mean", f->end_mean);
    sb_add(b, "}");
    json_block(b, "dist_err_m", &f->qed, a->ed.n, "within_1m", f->ed1, "within_1.5m", f->ed15);
    json_block(b, "angle_err_deg", &f->qea, a->ea.n, "within_40deg", f->ea40, NULL, 0.0);
    if (a->speed_estimated) {
        json_block(b, "speed_err_mps", &f->qev, a->ev.n, "within_1mps", f->ev1, NULL, 0.0);
    } else {
        sb_add(b, ",\"speed_err_mps\":\"n/a\""); /* no estimate of the Leader's speed */
    }
    sb_jnum(b, "predict_only_frac", f->po);
    sb_jnum(b, "clamp_high_frac", f->ch);
    if (o->link.on) {
        link_json(b, &o->link, &a->link);
    }
    {
        static char fj[1024];
        emu_follow_json(&a->fol, fj, sizeof(fj));
        sb_add(b, "%s", fj);
    }
    sb_add(b, "}\n");
}

/* One CSV row (columns of summary_header). */
static void row_csv(sb_t *b, const row_t *rw, const acc_t *a, const figs_t *f, const char *src)
{
    const opts_t *o = rw->o;
    const qs_t *q[4];
    double head[2];
    int i, k;
    sb_field(b, "%s", rw->strategy);
    sb_field(b, "%s", src);
    sb_field(b, "%s", o->ctrl ? "" : o->env);
    sb_field(b, "%s", o->scan_concurrent ? "concurrent" : "snapshot");
    sb_fnum(b, rw->vl);
    sb_fnum(b, rw->vf);
    sb_fnum(b, rw->ratio);
    sb_fnum(b, o->dt);
    sb_fnum(b, o->d_th);
    sb_fnum(b, rw->cd);
    sb_fnum(b, rw->ca);
    sb_field(b, "%ld", o->runs);
    sb_field(b, "%ld", o->periods);
    sb_field(b, "%llu", (unsigned long long)o->seed);
    sb_field(b, "%d", rw->feasible);
    head[0] = rw->feasible ? (double)a->steps : NAN;
    head[1] = f->p_within;
    for (i = 0; i < 2; i++) {
        sb_fnum(b, head[i]);
    }
    q[0] = &f->qd;
    q[1] = &f->qed;
    q[2] = &f->qea;
    q[3] = &f->qev;
    for (k = 0; k < 4; k++) {
        sb_fnum(b, q[k]->mean);
        sb_fnum(b, q[k]->p50);
        sb_fnum(b, q[k]->p90);
        sb_fnum(b, q[k]->p99);
        sb_fnum(b, q[k]->max);
        if (k == 0) {
            sb_fnum(b, f->end_mean);
        } else if (k == 1) {
            sb_fnum(b, f->ed1);
            sb_fnum(b, f->ed15);
        } else {
            sb_fnum(b, k == 2 ? f->ea40 : f->ev1);
        }
    }
    sb_fnum(b, f->po);
    sb_fnum(b, f->ch);
    sb_field(b, "%s\n", rw->feasible ? "" : rw->reason);
}

/* --cdf: the 201 percentiles of this row's distributions. */
static int write_cdf(sb_t *b, const row_t *rw, const acc_t *a, FILE *cdf)
{
    int i;
    for (i = 0; i <= 200; i++) {
        double q = 0.5 * (double)i;
        b->n = 0;
        b->fields = 0;
        sb_field(b, "%s", rw->strategy);
        sb_fnum(b, rw->vl);
        sb_fnum(b, rw->vf);
        sb_fnum(b, rw->cd);
        sb_fnum(b, rw->ca);
        sb_fnum(b, q);
        sb_fnum(b, stats_vec_pct(&a->dist, q));
        sb_fnum(b, stats_vec_pct(&a->ed, q));
        sb_fnum(b, stats_vec_pct(&a->ea, q));
        sb_fnum(b, stats_vec_pct(&a->ev, q));
        sb_add(b, "\n");
        if (sb_write(b, cdf) != 0) {
            return -2;
        }
    }
    return 0;
}

static int write_row(FILE *fp, const row_t *rw, acc_t *a, FILE *cdf)
{
    static sb_t b;
    const opts_t *o = rw->o;
    const char *src = o->ctrl ? "ctrl" : (o->source == EMU_SRC_CALIB ? "calib" : "model");
    figs_t f;
    row_figures(rw, a, &f);
    b.n = 0;
    b.fields = 0;
    if (!o->csv) {
        row_json(&b, rw, a, &f, src);
    } else {
        row_csv(&b, rw, a, &f, src);
    }
    if (sb_write(&b, fp) != 0) {
        return -1;
    }
    if (cdf != NULL && rw->feasible) {
        return write_cdf(&b, rw, a, cdf);
    }
    return 0;
}

/* Everything one arrest-emulate run holds. */
typedef struct {
    opts_t o;
    arrest_pattern_t pattern;
    synth_pattern_t spat;
    emu_calib_t calib;
    synth_config_t chan;
    acc_t acc;
    emu_cache_t cache;
    acc_t pooled[N_STRAT];
    int pooled_any[N_STRAT];
    emu_setup_t s;
    char err[CSV_MAX_LINE + 512];
    FILE *steps_fp;
    FILE *cdf_fp;
    FILE *out;      /* the rows: stdout, or a -j worker's file */
    FILE *cdf_out;  /* --cdf: cdf_fp, or a -j worker's file */
    FILE *pool_out; /* --pool in a -j worker: each setting's statistics, for the parent */
    int have_calib;
    long total_periods;
} emu_t;

/* --print-channel: the preset's channel settings as options */
static int print_channel(const opts_t *o)
{
    static synth_config_t chan;
    int i;
    if (synth_channel_preset(o->env, &chan) != 0) {
        usage_error("--env: unknown environment '%s'", o->env);
    }
    printf("--p-ref-dbm %g --eta %g --d-min-m %g --sigma-db %g --sweep-sigma-db %g "
           "--sweep-corr %g --rays ",
           chan.p_ref_dbm, chan.eta, chan.d_min_m, chan.sigma_db, chan.sweep_sigma_db,
           chan.sweep_corr);
    for (i = 0; i < chan.n_rays; i++) {
        printf("%s%g:%g:%s", i ? "," : "", chan.rays[i].rel_db, chan.rays[i].angle_deg,
               chan.rays[i].per_sample ? "sample" : "sweep");
    }
    printf("%s --nlos-db %g --nlos-enter %g --nlos-exit %g --sensitivity-dbm %d --soft-db %g "
           "--saturation-dbm %d --ge-p-gb %g --ge-p-bg %g --ge-loss-good %g --ge-loss-bad %g\n",
           chan.n_rays ? "" : "none", chan.nlos_db, chan.nlos_enter, chan.nlos_exit,
           chan.sens_dbm, chan.soft_db, chan.sat_dbm, chan.ge_p_gb, chan.ge_p_bg,
           chan.ge_loss_good, chan.ge_loss_bad);
    return 0;
}

/* The tracker's pattern, the calibration trace and the channel model's pattern. */
static int load_inputs(emu_t *e)
{
    const opts_t *o = &e->o;
    if (o->pattern != NULL) {
        if (patternfile_load(o->pattern, &e->pattern, e->err, sizeof(e->err)) != 0) {
            fprintf(stderr, PROG ": %s\n", e->err);
            return 1;
        }
    } else {
        arrest_pattern_model(&e->pattern);
    }
    if (!o->ctrl) {
        if (emu_calib_load(&e->calib, o->calib, &e->pattern, e->err, sizeof(e->err)) != 0) {
            fprintf(stderr, PROG ": %s\n", e->err);
            return 1;
        }
        e->have_calib = 1;
        if (!e->calib.aoa_from_truth) {
            fprintf(stderr,
                    PROG ": %s: no true_aoa_deg column: each calibration sweep's Leader bearing "
                    "is estimated by the basic correlation\n",
                    o->calib);
        }
    }
    if (!o->ctrl && o->source == EMU_SRC_MODEL) {
        if (synth_channel_preset(o->env, &e->chan) != 0) {
            usage_error("--env: unknown environment '%s'", o->env); /* checked already */
        }
        if (o->pattern != NULL) {
            if (synth_pattern_load(&e->spat, o->pattern, e->err, sizeof(e->err)) != 0) {
                fprintf(stderr, PROG ": %s\n", e->err);
                return 1;
            }
        } else if (synth_pattern_model(&e->spat) != 0) {
            fprintf(stderr, PROG ": out of memory\n");
            return 1;
        }
    }
    return 0;
}

/* --steps and --cdf files, with their headers; the summary header. */
static int open_outputs(emu_t *e)
{
    const opts_t *o = &e->o;
    if (o->steps != NULL) {
        e->steps_fp = fopen(o->steps, "w");
        if (e->steps_fp == NULL) {
            fprintf(stderr, PROG ": %s: cannot open for writing: %s\n", o->steps, strerror(errno));
            return 1;
        }
        fprintf(e->steps_fp, "%s\n", steps_header);
    }
    if (o->cdf != NULL) {
        e->cdf_fp = fopen(o->cdf, "w");
        if (e->cdf_fp == NULL) {
            fprintf(stderr, PROG ": %s: cannot open for writing: %s\n", o->cdf, strerror(errno));
            return 1;
        }
        fprintf(e->cdf_fp, "strategy,vl_max_mps,vf_max_mps,ctrl_dist_err_m,ctrl_angle_err_deg,"
                           "percent,distance_m,abs_err_d_m,abs_err_aoa_deg,abs_err_v_l_mps\n");
    }
    if (o->csv) {
        printf("%s\n", summary_header);
    }
    return 0;
}

/* The part of the emulation setup that no setting changes. */
static void setup_fixed(emu_t *e)
{
    const opts_t *o = &e->o;
    emu_setup_t *s = &e->s;
    s->dt_s = o->dt;
    s->periods = o->periods;
    s->scan_concurrent = o->scan_concurrent;
    s->link = o->link;
    s->init_dist_m = o->init_dist;
    s->leader_static = o->leader_static;
    s->leader_speed_min_frac = o->l_min_frac;
    s->leader_turn_prob = o->l_turn_p;
    s->leader_max_turn_deg = o->l_max_turn;
    s->leader_reverse_prob = o->l_rev_p;
    s->leader = o->leader;
    s->source = o->ctrl ? EMU_SRC_CTRL : o->source;
    s->calib = &e->calib;
    s->extra_noise_var_db2 = o->extra_var;
    s->sens_dbm = o->sens_dbm;
    s->sat_dbm = o->sat_dbm;
    s->chan = &e->chan;
    s->spat = &e->spat;
    s->pattern = &e->pattern;
    s->stop = &cli_interrupted;
    /* every setting and strategy reuses the channel draws of the runs' seeds */
    s->cache = emu_cache_init(&e->cache, (int)o->runs, EMU_CACHE_BYTES) == 0 ? &e->cache : NULL;
    e->acc.steps_fp = e->steps_fp;
    e->acc.ctrl = o->ctrl;
}

/* LQG gains of one setting, solved now; an infeasible design marks the row instead. */
static void setting_gains(arrest_tracker_config_t *tc, int strat, double dt, double vl, double vf,
                          row_t *rw)
{
    static arrest_dare_lqg_t design;
    double K[3][3];
    double L[3][3];
    int i;
    int j;
    arrest_err_t e = arrest_dare_arrest_gains(strat == ARREST_STRATEGY_OPTIMISTIC
                                                  ? ARREST_DARE_OPTIMISTIC
                                                  : ARREST_DARE_PRAGMATIC,
                                              dt, vl, vf, K, L, &design);
    if (e != ARREST_OK) {
        char why[256];
        size_t q;
        dare_fault_text(&design.fault, why, sizeof(why));
        for (q = 0; why[q] != '\0'; q++) {
            if (why[q] == '"' || why[q] == ',' || why[q] == '\\') {
                why[q] = ';'; /* keep the JSON string and the CSV field */
            }
        }
        snprintf(rw->reason, sizeof(rw->reason), "no gains: %s", why);
        rw->feasible = 0;
    }
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            tc->gains.K[i][j] = (arrest_real_t)K[i][j];
            tc->gains.L[i][j] = (arrest_real_t)L[i][j];
        }
    }
    tc->gains.dt_s = (arrest_real_t)dt;
    tc->gains.v_l_max_mps = (arrest_real_t)vl;
    tc->gains.v_f_max_mps = (arrest_real_t)vf;
    tc->gains.strategy = (arrest_strategy_t)strat;
}

/* The tracker configuration and the setup of one setting (strategy, speeds, controller errors). */
static void setting_config(emu_t *e, row_t *rw, int strat)
{
    const opts_t *o = &e->o;
    arrest_tracker_config_t *tc = &e->s.tcfg;
    if (o->paper) {
        arrest_tracker_config_paper(tc, (arrest_strategy_t)strat);
    } else {
        arrest_tracker_config_default(tc, (arrest_strategy_t)strat);
    }
    if (o->have_standoff) {
        tc->standoff_m = (arrest_real_t)o->standoff;
    }
    tc->dt_s = (arrest_real_t)o->dt;
    tc->v_f_max_mps = (arrest_real_t)rw->vf;
    tc->v_l_max_mps = (arrest_real_t)rw->vl;
    if (e->have_calib) {
        tc->pathloss.eta = (arrest_real_t)e->calib.eta;
        tc->pathloss.p_ref_dbm = (arrest_real_t)e->calib.p_ref_dbm;
    }
    if (strat != ARREST_STRATEGY_BASELINE) {
        setting_gains(tc, strat, o->dt, rw->vl, rw->vf, rw);
    }
    e->s.strategy = (arrest_strategy_t)strat;
    e->s.vl_max_mps = rw->vl;
    e->s.vf_max_mps = rw->vf;
    e->s.ctrl_dist_err_m = o->ctrl ? rw->cd : 0.0;
    e->s.ctrl_dist_sd_m = o->ctrl ? (o->have_ctrl_sd ? o->ctrl_sd : fabs(rw->cd)) : 0.0;
    e->s.ctrl_angle_err_deg = o->ctrl ? rw->ca : 0.0;
}

/* Every run of one setting; its summary row (or its share of the pooled one). */
static int run_setting(emu_t *e, row_t *rw, int strat)
{
    const opts_t *o = &e->o;
    acc_t *acc = &e->acc;
    long run;
    setting_config(e, rw, strat);
    acc_reset(acc);
    emu_follow_reset(&acc->fol, (double)e->s.tcfg.standoff_m, o->dt, rw->vf);
    acc->strategy = rw->strategy;
    acc->vl = rw->vl;
    acc->vf = rw->vf;
    acc->cd = rw->cd;
    acc->ca = rw->ca;
    /* Optimistic assumes a static Leader: its v_L^e is 0, not an estimate */
    acc->speed_estimated = strat == ARREST_STRATEGY_PRAGMATIC || strat == ARREST_STRATEGY_BLENDED;
    for (run = 0; rw->feasible && run < o->runs && !cli_interrupted; run++) {
        int rc;
        acc->run = run;
        acc->seed = o->seed + (uint64_t)run;
        rc = emu_run(&e->s, acc->seed, on_step, acc, e->err, sizeof(e->err));
        if (rc == 2) {
            if (!cli_epipe()) { /* --steps into a closed pipe: quietly, SIGPIPE's status */
                fprintf(stderr, PROG ": %s: write error\n", o->steps);
            }
            return 1;
        }
        if (rc != 0) {
            fprintf(stderr, PROG ": %s\n", e->err);
            return 1;
        }
        acc->end_sum += acc->last_d;
        acc->n_runs++;
        emu_follow_end_run(&acc->fol);
    }
    e->total_periods += acc->steps;
    if (o->pool && e->pool_out != NULL) {
        if (rw->feasible && acc_save(e->pool_out, acc) != 0) {
            cli_write_error(PROG);
            return 1;
        }
    } else if (o->pool) {
        if (rw->feasible) {
            acc_merge(&e->pooled[strat], acc);
            e->pooled_any[strat] = 1;
        }
    } else if (write_row(e->out, rw, acc, e->cdf_out) != 0) {
        cli_write_error(PROG);
        return 1;
    }
    return 0;
}

/* Item `item` of the grid of settings, v_L^max x (v_F^max or ratio) x controller errors x
 * strategies, in this order (the strategy varies fastest); its strategy. */
static int grid_row(const opts_t *o, long item, row_t *rw)
{
    long nr = o->have_vf ? o->vf.n : o->ratio.n;
    long q = item / o->n_strategies;
    int is = (int)(item % o->n_strategies);
    int ica = (int)(q % o->ca.n);
    int icd = (int)(q / o->ca.n % o->cd.n);
    int ir = (int)(q / o->ca.n / o->cd.n % nr);
    int iv = (int)(q / o->ca.n / o->cd.n / nr);
    double vl = o->vl.v[iv];
    double vf = o->have_vf ? o->vf.v[ir] : round(o->ratio.v[ir] * vl * 1e9) / 1e9;
    memset(rw, 0, sizeof(*rw));
    rw->o = o;
    rw->strategy = strategy_names[o->strategies[is]];
    rw->vl = vl;
    rw->vf = vf;
    rw->ratio = o->have_vf ? vf / vl : o->ratio.v[ir];
    rw->cd = o->ctrl ? o->cd.v[icd] : NAN;
    rw->ca = o->ctrl ? o->ca.v[ica] : NAN;
    rw->feasible = 1;
    return o->strategies[is];
}

static long grid_items(const opts_t *o)
{
    long nr = o->have_vf ? o->vf.n : o->ratio.n;
    return (long)o->vl.n * nr * o->cd.n * o->ca.n * o->n_strategies;
}

/* -j: one item in a worker, into its files (emulate_jobs.h) */
static int job_item(void *ctx, long item, FILE *const *streams, long *periods)
{
    emu_t *e = ctx;
    row_t rw;
    int strat = grid_row(&e->o, item, &rw);
    long before = e->total_periods;
    int rc;
    e->out = streams[0];
    e->acc.steps_fp = e->steps_fp != NULL ? streams[1] : NULL;
    e->cdf_out = e->cdf_fp != NULL ? streams[2] : NULL;
    e->pool_out = streams[3];
    rc = run_setting(e, &rw, strat);
    *periods = e->total_periods - before;
    return rc;
}

/* -j --pool: the settings' statistics in grid order, as one process pools them; 0 or 1 */
static int pool_load(emu_t *e, FILE *f)
{
    acc_t a;
    rewind(f);
    for (;;) {
        int rc = acc_load(f, &a);
        int is;
        if (rc != 0) {
            return rc < 0 ? 0 : 1;
        }
        for (is = 0; is < N_STRAT && strcmp(strategy_names[is], a.strategy) != 0; is++) {
        }
        if (is < N_STRAT) {
            acc_merge(&e->pooled[is], &a);
            e->pooled_any[is] = 1;
        }
        acc_free(&a);
    }
}

/* Every setting of the grid, in order: here, or on -j worker processes. */
static int run_grid(emu_t *e)
{
    const opts_t *o = &e->o;
    long n = grid_items(o);
    long item;
    FILE *dst[EMU_JOB_STREAMS];
    long periods = 0;
    int rc;
    e->out = stdout;
    e->cdf_out = e->cdf_fp;
    if (o->jobs <= 1) {
        for (item = 0; item < n; item++) {
            row_t rw;
            int strat = grid_row(o, item, &rw);
            if (run_setting(e, &rw, strat) != 0) {
                return 1;
            }
        }
        return 0;
    }
    dst[0] = stdout;
    dst[1] = e->steps_fp;
    dst[2] = e->cdf_fp;
    dst[3] = o->pool ? tmpfile() : NULL;
    if (o->pool && dst[3] == NULL) {
        fprintf(stderr, PROG ": temporary file: %s\n", strerror(errno));
        return 1;
    }
    rc = emu_jobs_run(o->jobs, n, job_item, e, dst, &periods);
    e->total_periods += periods;
    if (rc == 0 && o->pool && pool_load(e, dst[3]) != 0) {
        fprintf(stderr, PROG ": temporary file: read error or out of memory\n");
        rc = 1;
    }
    if (dst[3] != NULL) {
        fclose(dst[3]);
    }
    return rc == 1 ? 1 : 0; /* interrupted: finish() says so */
}

/* --pool: one row per strategy over every feasible setting. */
static int write_pooled(emu_t *e)
{
    int is;
    for (is = 0; is < e->o.n_strategies; is++) {
        int strat = e->o.strategies[is];
        row_t rw;
        memset(&rw, 0, sizeof(rw));
        rw.o = &e->o;
        rw.strategy = strategy_names[strat];
        rw.vl = rw.vf = rw.ratio = rw.cd = rw.ca = NAN;
        rw.feasible = e->pooled_any[strat];
        e->pooled[strat].speed_estimated =
            strat == ARREST_STRATEGY_PRAGMATIC || strat == ARREST_STRATEGY_BLENDED;
        if (!rw.feasible) {
            snprintf(rw.reason, sizeof(rw.reason), "no feasible setting to pool");
        }
        if (write_row(stdout, &rw, &e->pooled[strat], e->cdf_fp) != 0) {
            cli_write_error(PROG);
            return 1;
        }
        acc_free(&e->pooled[strat]);
    }
    return 0;
}

/* --timing, flush and close the outputs, free; the exit status. */
static int finish(emu_t *e, const struct timespec *t0)
{
    const opts_t *o = &e->o;
    struct timespec t1;
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (o->timing) {
        double el = (double)(t1.tv_sec - t0->tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0->tv_nsec);
        fprintf(stderr, PROG ": %ld periods in %.3f s (%.0f periods/s)\n", e->total_periods, el,
                el > 0 ? (double)e->total_periods / el : 0.0);
    }
    if (fflush(stdout) != 0 || ferror(stdout)) {
        cli_write_error(PROG);
        return 1;
    }
    if (cli_interrupted) {
        if (e->steps_fp != NULL) {
            fclose(e->steps_fp);
        }
        fprintf(stderr, PROG ": interrupted; output ends at a complete row\n");
        return cli_exit_status(0); /* 130 after SIGINT, 143 after SIGTERM */
    }
    if (e->steps_fp != NULL && (fclose(e->steps_fp) != 0)) {
        fprintf(stderr, PROG ": %s: write error\n", o->steps);
        return 1;
    }
    if (e->cdf_fp != NULL && (fclose(e->cdf_fp) != 0)) {
        fprintf(stderr, PROG ": %s: write error\n", o->cdf);
        return 1;
    }
    if (e->have_calib) {
        emu_calib_free(&e->calib);
    }
    if (e->spat.n > 0) {
        synth_pattern_free(&e->spat);
    }
    emu_cache_free(&e->cache);
    acc_free(&e->acc);
    return 0;
}

int main(int argc, char **argv)
{
    static emu_t e;
    struct timespec t0;

    emu_parse_opts(argc, argv, &e.o);
    /* the concurrent scan's bins four at a time where the CPU can (the same results);
     * ARREST_EMU_PORTABLE set: the portable loops (the tests compare the two) */
    emu_scan_select(getenv("ARREST_EMU_PORTABLE") != NULL);
    cli_catch_signals();
    clock_gettime(CLOCK_MONOTONIC, &t0);
    if (e.o.print_channel) {
        return print_channel(&e.o);
    }
    if (load_inputs(&e) != 0 || open_outputs(&e) != 0) {
        return 1;
    }
    setup_fixed(&e);
    if (run_grid(&e) != 0 || (e.o.pool && write_pooled(&e) != 0)) {
        return cli_exit_status(1); /* SIGPIPE's status after a closed pipe */
    }
    return cli_exit_status(finish(&e, &t0));
}
