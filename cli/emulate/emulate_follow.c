/*
 * arrest-emulate: the following behaviour's figures (docs/emulation.md).
 */
#include "emulate_follow.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void emu_follow_reset(emu_follow_t *f, double standoff_m, double dt_s, double vf_max_mps)
{
    stats_vec_t keep = f->settle;
    memset(f, 0, sizeof(*f));
    f->settle = keep;
    stats_vec_clear(&f->settle);
    f->standoff_m = standoff_m;
    f->dt_s = dt_s;
    f->vf_max_mps = vf_max_mps;
    f->since = -1;
}

static void end_stop(emu_follow_t *f)
{
    if (f->in_stop && !f->settled && stats_vec_push(&f->settle, (double)f->stop_k) != 0) {
        fprintf(stderr, "arrest-emulate: out of memory\n");
        exit(1);
    }
    f->in_stop = 0;
}

static void step_stopped(emu_follow_t *f, const emu_step_t *st)
{
    double err = fabs(st->true_d_m - f->standoff_m);
    if (!f->in_stop) {
        f->in_stop = 1;
        f->stop_k = 0;
        f->settled = 0;
    }
    f->stop_periods++;
    if (!f->settled && st->v_f_cmd_mps == 0.0 && err <= EMU_SETTLE_TOL_M) {
        f->settled = 1;
        if (stats_vec_push(&f->settle, (double)f->stop_k) != 0) {
            fprintf(stderr, "arrest-emulate: out of memory\n");
            exit(1);
        }
    }
    if (f->settled) {
        f->after++;
        f->within += err <= EMU_SETTLE_TOL_M;
        f->v_zero += st->v_f_cmd_mps == 0.0;
        f->turn45 += fabs(st->turn_deg) > 45.0;
    }
    f->stop_k++;
}

static void step_blackout(emu_follow_t *f, const emu_step_t *st)
{
    if (st->blackout) {
        double v = st->v_f_cmd_mps;
        if (!f->in_dark) {
            f->in_dark = 1;
            f->drift_m = 0.0;
            f->since = -1;
        }
        v = v < 0.0 ? 0.0 : (v > f->vf_max_mps ? f->vf_max_mps : v);
        f->drift_m += v * f->dt_s;
        f->max_drift_m = f->drift_m > f->max_drift_m ? f->drift_m : f->max_drift_m;
        return;
    }
    if (f->in_dark) {
        f->in_dark = 0;
        f->events++;
        f->since = 0;
    }
    if (f->since >= 0) {
        int tracking = st->mode == ARREST_MODE_TRACK || st->mode == ARREST_MODE_HOLD;
        if (tracking && st->have_est && !(st->flags & ARREST_TRK_PREDICT_ONLY) &&
            fabs(st->err_aoa_deg) < EMU_REACQ_DEG) {
            f->reacquired++;
            f->since = -1;
        } else if (++f->since >= EMU_REACQ_PERIODS) {
            f->since = -1;
        }
    }
}

void emu_follow_step(emu_follow_t *f, const emu_step_t *st)
{
    if (st->leader_stopped) {
        step_stopped(f, st);
    } else {
        end_stop(f);
        f->moving++;
        f->turn90 += fabs(st->turn_deg) > 90.0;
        /* a large turn the truth did not call for: the Leader was in front */
        f->turn90_ahead += fabs(st->turn_deg) > 90.0 && fabs(st->true_aoa_deg) <= 90.0;
        f->err_sum += fabs(st->true_d_m - f->standoff_m);
    }
    step_blackout(f, st);
}

void emu_follow_end_run(emu_follow_t *f)
{
    end_stop(f);
    if (f->in_dark) {
        f->in_dark = 0; /* the run ended in the dark: no reacquisition to judge */
    }
    f->since = -1; /* waiting when the run ended: an event not reacquired */
    stats_vec_sort(&f->settle);
}

int emu_follow_merge(emu_follow_t *p, const emu_follow_t *a)
{
    if (stats_vec_append(&p->settle, &a->settle) != 0) {
        return -1;
    }
    p->standoff_m = a->standoff_m;
    p->stop_periods += a->stop_periods;
    p->after += a->after;
    p->within += a->within;
    p->v_zero += a->v_zero;
    p->turn45 += a->turn45;
    p->moving += a->moving;
    p->turn90 += a->turn90;
    p->turn90_ahead += a->turn90_ahead;
    p->err_sum += a->err_sum;
    p->events += a->events;
    p->reacquired += a->reacquired;
    p->max_drift_m = a->max_drift_m > p->max_drift_m ? a->max_drift_m : p->max_drift_m;
    stats_vec_sort(&p->settle);
    return 0;
}

void emu_follow_free(emu_follow_t *f)
{
    stats_vec_free(&f->settle);
}

/* a fraction, or null when there is nothing to divide by */
static const char *frac(char *buf, size_t len, long k, long n)
{
    if (n <= 0) {
        snprintf(buf, len, "null");
    } else {
        snprintf(buf, len, "%.6g", (double)k / (double)n);
    }
    return buf;
}

void emu_follow_json(const emu_follow_t *f, char *buf, size_t len)
{
    char a[32];
    char b[32];
    char c[32];
    char p90[32];
    size_t n;
    n = (size_t)snprintf(buf, len, ",\"standoff_m\":%.6g", f->standoff_m);
    if (n >= len) {
        return;
    }
    if (f->stop_periods == 0) {
        n += (size_t)snprintf(buf + n, len - n, ",\"stopped\":null");
    } else {
        /* nearest rank, as the distance percentiles (settle is sorted) */
        snprintf(p90, sizeof(p90), f->settle.n ? "%.6g" : "null",
                 f->settle.n ? stats_vec_pct(&f->settle, 90) : 0.0);
        n += (size_t)snprintf(buf + n, len - n,
                              ",\"stopped\":{\"periods\":%ld,\"events\":%lu,"
                              "\"settle_periods_p90\":%s,\"within_0.3m_frac\":%s,"
                              "\"v_cmd_zero_frac\":%s,\"turn_gt45_frac\":%s}",
                              f->stop_periods, (unsigned long)f->settle.n, p90,
                              frac(a, sizeof(a), f->within, f->after),
                              frac(b, sizeof(b), f->v_zero, f->after),
                              frac(c, sizeof(c), f->turn45, f->after));
    }
    if (n < len && f->moving == 0) {
        n += (size_t)snprintf(buf + n, len - n, ",\"moving\":null");
    } else if (n < len) {
        n += (size_t)snprintf(buf + n, len - n,
                              ",\"moving\":{\"periods\":%ld,\"turn_gt90_frac\":%s,"
                              "\"turn_gt90_ahead_frac\":%s,\"dist_err_standoff_mean_m\":%.6g}",
                              f->moving, frac(a, sizeof(a), f->turn90, f->moving),
                              frac(b, sizeof(b), f->turn90_ahead, f->moving),
                              f->err_sum / (double)f->moving);
    }
    if (n < len && f->events == 0) {
        snprintf(buf + n, len - n, ",\"blackout\":null");
    } else if (n < len) {
        snprintf(buf + n, len - n,
                 ",\"blackout\":{\"events\":%ld,\"reacquired_within_5_frac\":%s,"
                 "\"max_drift_m\":%.6g}",
                 f->events, frac(a, sizeof(a), f->reacquired, f->events), f->max_drift_m);
    }
}
