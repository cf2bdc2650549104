/*
 * Fuzz target: the trace reader (cli/common/trace.c over cli/common/csv.c) read to the end with
 * trace_next_sweep(), each sweep then stepped through the tracker as arrest-replay does.
 *
 * Invariants: the reader returns 1/0/-1 only; an error leaves a "FILE:LINE: ..." or "FILE: ..."
 * message; every sweep holds between 1 and its row count of samples, the bins' counts add up to
 * n_samples, sweep ids strictly increase and times do not go backwards; the truth means are NaN
 * or finite; the tracker accepts every sweep the reader returns (or refuses a non-finite speed)
 * and its result is finite with a speed command in [0, v_F^max] (or backwards, down to -v_F^max,
 * in hold with reverse). The same input read again with
 * every line through the reader's general path (general_only) gives the same sweeps bit for bit
 * and the same end (the same message): the fast path is an exact shortcut. And read by three
 * threads in parts of 1 KB (trace_par.c, as arrest-replay --threads reads a large file): the same
 * sweeps, the same end, the same message and row count.
 */
#include <math.h>

#include "fuzz_common.h"
#include "trace.h"
#include "trace_par.h"

static arrest_pattern_t pattern;
static trace_reader_t tg; /* the general path's reader */
static trace_sweep_t sg;
static trace_reader_t tq; /* the reader of the threads' fallback */
static trace_par_t par;
static trace_sweep_t sq;

/* the sweep of the general path equals the fast path's (a fresh memset in add_row: no padding) */
static int same_sweep(const trace_sweep_t *a, const trace_sweep_t *b)
{
    return a->id == b->id && a->rows == b->rows && memcmp(&a->sw, &b->sw, sizeof(a->sw)) == 0 &&
           memcmp(&a->t_first, &b->t_first, sizeof(double)) == 0 &&
           memcmp(&a->t_last, &b->t_last, sizeof(double)) == 0 && a->has_vf == b->has_vf &&
           a->has_turn == b->has_turn && memcmp(&a->vf, &b->vf, sizeof(double)) == 0 &&
           memcmp(&a->turn, &b->turn, sizeof(double)) == 0 && a->obstacle == b->obstacle &&
           memcmp(&a->sum_d, &b->sum_d, sizeof(double)) == 0 &&
           memcmp(&a->sum_s, &b->sum_s, sizeof(double)) == 0 &&
           memcmp(&a->sum_c, &b->sum_c, sizeof(double)) == 0 &&
           memcmp(&a->sum_v, &b->sum_v, sizeof(double)) == 0 && a->n_d == b->n_d &&
           a->n_a == b->n_a && a->n_v == b->n_v;
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_keep_stderr();
    arrest_pattern_model(&pattern);
    setenv("ARREST_TRACE_PART", "1024", 1); /* small parts, for a file of any size */
    return 0;
}

static void check_result(const arrest_tracker_t *trk, const arrest_tracker_result_t *res)
{
    int i;
    for (i = 0; i < 3; i++) {
        FUZZ_CHECK(arrest_isfinite(res->x_prior[i]) && arrest_isfinite(res->x_post[i]));
    }
    FUZZ_CHECK(arrest_isfinite(res->turn_deg) && arrest_isfinite(res->v_l_est_mps));
    FUZZ_CHECK(arrest_isfinite(res->v_rel_est_mps) && arrest_isfinite(res->d_obs_m));
    FUZZ_CHECK(arrest_isfinite(res->aoa_obs_deg) && arrest_isfinite(res->p_mean_dbm));
    FUZZ_CHECK(res->v_f_cmd_mps >= -trk->cfg.v_f_max_mps &&
               res->v_f_cmd_mps <= trk->cfg.v_f_max_mps);
    /* backwards only to back away from a Leader held too close */
    FUZZ_CHECK(res->v_f_cmd_mps >= ARREST_R(0.0) ||
               (trk->cfg.reverse && res->mode == ARREST_MODE_HOLD));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static trace_reader_t tr;
    static trace_sweep_t sw;
    static arrest_tracker_t trk;
    arrest_tracker_config_t cfg;
    const char *path = fuzz_file(data, size);
    long prev_id = -1;
    double prev_t = -INFINITY;
    int rc;

    if (trace_open(&tr, path, NULL, "fuzz_trace") != 0) {
        FUZZ_CHECK(strncmp(tr.r.err, path, strlen(path)) == 0);
        trace_close(&tr);
        return 0;
    }
    FUZZ_CHECK(tr.c.t >= 0 && tr.c.sweep >= 0 && tr.c.angle >= 0 && tr.c.rssi >= 0);
    FUZZ_CHECK(trace_open(&tg, path, NULL, "fuzz_trace") == 0);
    tg.general_only = 1;
    FUZZ_CHECK(trace_open(&tq, path, NULL, "fuzz_trace") == 0);
    (void)trace_par_start(&par, &tq, 3, 0);
    FUZZ_CHECK(arrest_tracker_config_default(&cfg, ARREST_STRATEGY_PRAGMATIC) == ARREST_OK);
    FUZZ_CHECK(arrest_tracker_init(&trk, &cfg, &pattern) == ARREST_OK);
    while ((rc = trace_next_sweep(&tr, &sw)) == 1) {
        uint32_t k, total = 0, valid = 0;
        arrest_tracker_result_t res;
        arrest_err_t e;
        double t;
        FUZZ_CHECK(trace_next_sweep(&tg, &sg) == 1 && same_sweep(&sw, &sg));
        FUZZ_CHECK(trace_par_next_sweep(&par, &sq) == 1 && same_sweep(&sw, &sq));
        FUZZ_CHECK(sw.rows >= 1);
        FUZZ_CHECK(sw.id > prev_id);
        FUZZ_CHECK(sw.t_first >= prev_t && sw.t_last >= sw.t_first);
        for (k = 0; k < ARREST_SWEEP_BINS; k++) {
            total += sw.sw.count[k];
            valid += sw.sw.count[k] > 0;
        }
        FUZZ_CHECK(total == sw.sw.n_samples && total == sw.rows && valid == sw.sw.n_valid);
        t = trace_sweep_true_d(&sw);
        FUZZ_CHECK(isnan(t) == (sw.n_d == 0) && (isnan(t) || isfinite(t)));
        t = trace_sweep_true_aoa(&sw);
        FUZZ_CHECK(isnan(t) || (t >= -180.0 && t <= 180.0));
        t = trace_sweep_true_vl(&sw);
        FUZZ_CHECK(isnan(t) == (sw.n_v == 0));
        prev_id = sw.id;
        prev_t = sw.t_last;
        if (sw.has_turn) {
            e = arrest_tracker_set_turn(&trk, (arrest_real_t)sw.turn);
            FUZZ_CHECK(e == ARREST_OK || e == ARREST_ERR_NONFINITE);
        }
        e = arrest_tracker_step(&trk, &sw.sw, (arrest_real_t)(sw.has_vf ? sw.vf : 0.0),
                                sw.obstacle, &res);
        if (e == ARREST_ERR_NONFINITE || e == ARREST_ERR_RANGE) {
            /* a v_f_mps beyond the real type's range or beyond ARREST_V_LIMIT_MPS: refused (B2,
             * fixed: such a speed used to overflow the state), arrest-replay stops there; so is
             * one beyond the tracker's own plausibility limit, v_f_limit_x * v_f_max_mps */
            FUZZ_CHECK(sw.has_vf && (!(fabs(sw.vf) <= ARREST_V_LIMIT_MPS) ||
                                     (trk.cfg.v_f_limit_x > 0 &&
                                      fabs(sw.vf) > (double)(trk.cfg.v_f_limit_x *
                                                             trk.cfg.v_f_max_mps))));
            continue;
        }
        FUZZ_CHECK(e == ARREST_OK);
        check_result(&trk, &res);
    }
    FUZZ_CHECK(rc == 0 || rc == -1);
    FUZZ_CHECK(trace_next_sweep(&tg, &sg) == rc && tg.r.line == tr.r.line);
    FUZZ_CHECK(rc == 0 || strcmp(tg.r.err, tr.r.err) == 0);
    trace_close(&tg);
    FUZZ_CHECK(trace_par_next_sweep(&par, &sq) == rc && tq.rows == tr.rows);
    FUZZ_CHECK(rc == 0 || strcmp(tq.r.err, tr.r.err) == 0);
    trace_par_stop(&par);
    trace_close(&tq);
    if (rc < 0) {
        FUZZ_CHECK(strncmp(tr.r.err, path, strlen(path)) == 0);
        FUZZ_CHECK(tr.r.err[strlen(path)] == ':');
    }
    trace_close(&tr);
    return 0;
}
