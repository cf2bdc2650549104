/*
 * Reliability under faults (docs/reliability.md).
 *
 * Sensor faults: sweeps with 0-100 % of their samples missing (at random and in bursts), stuck
 * RSSI, RSSI at the radio's floor and at saturation, clipped main lobes, interference, a Leader
 * that jumps. The tracker must keep a finite state, say when an observation was unusable
 * (obs_err, ARREST_TRK_PREDICT_ONLY), report lower AoA quality (contrast, margin) for corrupted
 * sweeps, and converge again once good sweeps return. The long randomised run (fault episodes
 * between good stretches, closed loop, moving Leader) lasts ARREST_SOAK_PERIODS periods
 * (environment; default 20000 for make test, make soak runs 1000000).
 *
 * Link faults: byte error rates 1e-5 .. 1e-2, dropped and duplicated frames, a peer that resets
 * mid-stream, a flood of garbage. No corrupted record is ever delivered, delivered records are in
 * order and each at most once, the link recovers when the fault ends, and the counters (FCS
 * errors, NACKs, retries, drops) add up. test/test_link.c covers the protocol cases; this file
 * covers fault rates, resets and floods.
 *
 * Tests of reported, unfixed bugs are compiled only with -DFAULTS_KNOWN_BUGS (make
 * test-faults-known): they fail until the bug is fixed, then move out of the #ifdef.
 */
#include "testutil.h"

#include "arrest/link.h"

static arrest_pattern_t pat;
static long soak_periods = 20000;

static int setup(void **state)
{
    const char *s = getenv("ARREST_SOAK_PERIODS");
    (void)state;
    arrest_pattern_model(&pat);
    if (s != NULL && atol(s) > 0) {
        soak_periods = atol(s);
    }
    return 0;
}

/* ======================================================================================== */
/* Sensor faults                                                                            */

/* The channel of test_tracker: sweep-average power -40 dBm at 1 m, eta 2, model pattern. */
#define P_REF (-40.0)
#define ETA 2.0
#define SIGMA_DB 2.0

typedef enum {
    F_NONE = 0,
    F_LOSS_RANDOM, /* each sample lost with probability p */
    F_LOSS_BURST,  /* bursts of loss, fraction p of the bins */
    F_STUCK,       /* the radio repeats one reading for the whole sweep */
    F_STUCK_RUN,   /* a stale reading repeated over a run of p * N bins */
    F_FLOOR,       /* every sample at the radio's floor (ARREST_RSSI_MIN_DBM) */
    F_FLOOR_LOW,   /* samples below the sensitivity read as the floor code */
    F_SATURATE,    /* every sample at saturation (ARREST_RSSI_MAX_DBM) */
    F_CLIP,        /* the main lobe clipped at a ceiling (front end compression) */
    F_GARBAGE,     /* interference: readings unrelated to the Leader */
    F_JUMP,        /* the Leader is suddenly somewhere else (once, at the episode's start) */
    F_KINDS
} fault_t;

static const char *const fault_name[F_KINDS] = {
    "none", "loss-random", "loss-burst", "stuck", "stuck-run", "floor", "floor-low",
    "saturate", "clip", "garbage", "jump",
};

static double clip_rssi(double v)
{
    v = floor(v + 0.5);
    if (v < ARREST_RSSI_MIN_DBM) {
        v = ARREST_RSSI_MIN_DBM;
    }
    if (v > ARREST_RSSI_MAX_DBM) {
        v = ARREST_RSSI_MAX_DBM;
    }
    return v;
}

/* Boresight power of a Leader at distance d, so that the sweep average follows the path loss. */
static double boresight_dbm(double d)
{
    if (d < 0.3) {
        d = 0.3;
    }
    return P_REF - 10.0 * ETA * log10(d) - (double)arrest_pattern_mean(&pat);
}

/* One sweep of a Leader at (d, beta) as the radio reports it under fault `kind` with parameter
 * p. Returns the number of bins kept. */
static uint32_t fault_sweep(arrest_sweep_t *s, double d, double beta, fault_t kind, double p,
                            trng_t *r)
{
    uint8_t keep[N];
    double v[N];
    double p0 = boresight_dbm(d);
    uint32_t k, kept = 0;
    for (k = 0; k < N; k++) {
        double phi = (double)arrest_sweep_bin_angle(k);
        v[k] = p0 + (double)arrest_pattern_gain(&pat, (arrest_real_t)(beta - phi)) +
               SIGMA_DB * trng_normal(r);
        keep[k] = 1;
    }
    switch (kind) {
    case F_LOSS_RANDOM:
        for (k = 0; k < N; k++) {
            keep[k] = trng_uniform(r) >= p;
        }
        break;
    case F_LOSS_BURST:
        if (p >= 1.0) {
            memset(keep, 0, sizeof(keep));
        } else if (p > 0.0) {
            burst_mask(keep, 20.0 * (1.0 - p) + 0.5, 20.0 * p + 0.5, r);
        }
        break;
    case F_STUCK: {
        double v0 = v[(uint32_t)(trng_uniform(r) * N) % N];
        for (k = 0; k < N; k++) {
            v[k] = v0;
        }
        break;
    }
    case F_STUCK_RUN: {
        uint32_t start = (uint32_t)(trng_uniform(r) * N) % N;
        uint32_t len = (uint32_t)(p * N);
        for (k = 1; k < len; k++) {
            v[(start + k) % N] = v[start];
        }
        break;
    }
    case F_FLOOR:
        for (k = 0; k < N; k++) {
            v[k] = ARREST_RSSI_MIN_DBM;
        }
        break;
    case F_FLOOR_LOW:
        for (k = 0; k < N; k++) {
            if (v[k] < p0 - 8.0) {
                v[k] = ARREST_RSSI_MIN_DBM;
            }
        }
        break;
    case F_SATURATE:
        for (k = 0; k < N; k++) {
            v[k] = ARREST_RSSI_MAX_DBM;
        }
        break;
    case F_CLIP:
        for (k = 0; k < N; k++) {
            v[k] = v[k] > p0 - 6.0 ? p0 - 6.0 : v[k];
        }
        break;
    case F_GARBAGE:
        for (k = 0; k < N; k++) {
            v[k] = -110.0 + 80.0 * trng_uniform(r);
        }
        break;
    default:
        break;
    }
    arrest_sweep_init(s);
    for (k = 0; k < N; k++) {
        if (keep[k]) {
            assert_int_equal(arrest_sweep_add_bin(s, (uint16_t)k, (int16_t)clip_rssi(v[k])),
                             ARREST_OK);
            kept++;
        }
    }
    assert_int_equal(s->n_valid, kept);
    return kept;
}

/* 1: the trackers run with the following behaviour (stand-off, hold, turn discipline, lost-Leader
 * mode); 0: the paper's tracker, whose rotation tweak the convergence criterion below assumes */
static int with_follow;

static void make_tracker(arrest_tracker_t *t, arrest_strategy_t s, int mpc)
{
    arrest_tracker_config_t cfg;
    if (with_follow) {
        assert_int_equal(arrest_tracker_config_default(&cfg, s), ARREST_OK);
    } else {
        assert_int_equal(arrest_tracker_config_paper(&cfg, s), ARREST_OK);
    }
    cfg.pathloss.p_ref_dbm = ARREST_R(P_REF);
    cfg.pathloss.eta = ARREST_R(ETA);
    cfg.mpc_enable = (uint8_t)mpc;
    assert_int_equal(arrest_tracker_init(t, &cfg, &pat), ARREST_OK);
}

/* Every period, whatever the input: a finite state and result, a command within limits, the
 * sweep's sample count reported, an unused observation flagged. */
static void check_period(const arrest_tracker_t *t, const arrest_tracker_result_t *res,
                         const arrest_sweep_t *sw)
{
    int i;
    for (i = 0; i < 3; i++) {
        assert_true(arrest_isfinite(res->x_prior[i]) && arrest_isfinite(res->x_post[i]));
        assert_true(arrest_isfinite(t->lqg.x[i]) && arrest_isfinite(t->lqg.u[i]));
    }
    assert_true(arrest_isfinite(res->turn_deg) && arrest_isfinite(res->v_l_est_mps));
    assert_true(arrest_isfinite(res->v_rel_est_mps) && arrest_isfinite(res->d_obs_m));
    assert_true(res->turn_deg >= ARREST_R(-180.0) && res->turn_deg <= ARREST_R(180.0));
    assert_true(res->v_f_cmd_mps >= -t->cfg.v_f_max_mps &&
                res->v_f_cmd_mps <= t->cfg.v_f_max_mps);
    /* backwards only to back away from a Leader held too close, when the TrackBot may reverse */
    assert_true(res->v_f_cmd_mps >= ARREST_R(0.0) ||
                (t->cfg.reverse && res->mode == ARREST_MODE_HOLD));
    assert_true(arrest_isfinite(t->v_l_est) && arrest_isfinite(t->d_post_prev));
    assert_true(res->mode <= ARREST_MODE_SEARCH);
    assert_true(t->cfg.follow || res->mode == ARREST_MODE_TRACK);
    if (sw != NULL) {
        assert_int_equal(res->aoa.n_valid, sw->n_valid);
    }
    if (res->obs_err != ARREST_OK) {
        assert_true(res->flags & ARREST_TRK_PREDICT_ONLY);
        assert_near(res->d_obs_m, 0.0, 0);
    } else {
        assert_true(res->d_obs_m > ARREST_R(0.0));
        assert_true(res->aoa.contrast >= ARREST_R(0.0) && res->aoa.contrast <= ARREST_R(1.0));
        assert_true(res->aoa.margin >= ARREST_R(0.0) && res->aoa.margin <= ARREST_R(1.0));
    }
}

/* What a fault must do to the observation: the sweep's content decides. */
static void check_obs_err(fault_t kind, double p, const arrest_sweep_t *sw,
                          const arrest_tracker_result_t *res)
{
    if (sw->n_valid == 0) {
        assert_int_equal(res->obs_err, ARREST_ERR_EMPTY);
    } else if (sw->n_valid < ARREST_AOA_MIN_VALID) {
        assert_int_equal(res->obs_err, ARREST_ERR_TOO_FEW);
    } else if (kind == F_STUCK || kind == F_FLOOR || kind == F_SATURATE ||
               (kind == F_STUCK_RUN && p >= 1.0)) {
        assert_int_equal(res->obs_err, ARREST_ERR_FLAT);
    }
}

/* A moving Leader (speed <= 0.6 m/s, random turns) and the TrackBot, in R_G. */
typedef struct {
    world_t w;
    double heading, speed;
    double last_v;
    trng_t r;
} scene_t;

static void scene_init(scene_t *sc, uint64_t seed)
{
    memset(sc, 0, sizeof(*sc));
    sc->r.s = seed;
    sc->w.lx = 3.0;
    sc->w.ly = 1.0;
    sc->speed = 0.4;
}

static void scene_move_leader(scene_t *sc, double dt)
{
    if (trng_uniform(&sc->r) < 0.1) {
        sc->heading += (trng_uniform(&sc->r) - 0.5) * 2.0;
        sc->speed = 0.6 * trng_uniform(&sc->r);
    }
    sc->w.lx += sc->speed * cos(sc->heading) * dt;
    sc->w.ly += sc->speed * sin(sc->heading) * dt;
}

static void scene_jump(scene_t *sc)
{
    double a = (trng_uniform(&sc->r) - 0.5) * 6.283185307179586;
    double d = 2.0 + 4.0 * trng_uniform(&sc->r);
    sc->w.lx = (double)sc->w.bot.x + d * cos(a);
    sc->w.ly = (double)sc->w.bot.y + d * sin(a);
}

/* Estimate close to the truth: distance within 0.5 m + 20 %; beyond 1 m (closer, the bearing
 * changes faster than a sweep) the posterior bearing within 20 degrees of what the filter makes
 * of the true one: the fraction K_theta (gains.K[2][2]) of it, since the prior bearing is 0 after
 * the rotation tweak (the whole bearing for Baseline, which has no filter). */
static int converged(const arrest_tracker_t *t, const arrest_tracker_result_t *res, double d,
                     double b)
{
    double k = t->cfg.strategy == ARREST_STRATEGY_BASELINE ? 1.0 : (double)t->cfg.gains.K[2][2];
    if (!(fabs((double)res->x_post[0] - d) < 0.5 + 0.2 * d)) {
        return 0;
    }
    if (t->cfg.follow) {
        /* the following behaviour does not always turn (dead band in hold): the prior bearing is
         * then the last posterior, and the posterior tends to the true bearing itself */
        if (res->mode != ARREST_MODE_TRACK && res->mode != ARREST_MODE_HOLD) {
            return 0;
        }
        if (d >= 1.0 && angdiff((double)res->x_post[2], b) < 20.0) {
            return 1;
        }
    }
    return d < 1.0 || angdiff((double)res->x_post[2], k * b) < 20.0;
}

typedef struct {
    unsigned long periods, obs_ok;
    double contrast, margin, aoa_err; /* sums over obs_ok periods */
} qual_t;

typedef struct {
    unsigned long episodes[F_KINDS];
    unsigned long recovered[F_KINDS];
    unsigned long rec_sum[F_KINDS];
    unsigned long rec_max[F_KINDS];
    qual_t q[F_KINDS];
    unsigned long predict_only;
} soak_t;

/* The long randomised run: good stretches of 40..100 periods, fault episodes of 1..20 periods
 * between them; recovery = 3 converged periods in a row, measured from the end of the episode. */
static void soak_run(arrest_strategy_t strategy, int mpc, long periods, uint64_t seed,
                     soak_t *st)
{
    static arrest_tracker_t t;
    scene_t sc;
    long n = 0;
    memset(st, 0, sizeof(*st));
    scene_init(&sc, seed);
    make_tracker(&t, strategy, mpc);
    while (n < periods) {
        fault_t kind = (fault_t)(1 + trng_next(&sc.r) % (F_KINDS - 1));
        long len = 1 + (long)(trng_next(&sc.r) % 20);
        long good = 40 + (long)(trng_next(&sc.r) % 61);
        double p = 0.3 + 0.7 * trng_uniform(&sc.r);
        long i, run = 0, rec = -1;
        if (kind == F_JUMP) {
            scene_jump(&sc);
        }
        for (i = 0; i < len + good && n < periods; i++, n++) {
            arrest_sweep_t sw;
            arrest_tracker_result_t res;
            double d, b;
            fault_t k = i < len ? kind : F_NONE;
            qual_t *q = &st->q[k];
            world_relative(&sc.w, &d, &b);
            fault_sweep(&sw, d, b, k == F_JUMP ? F_NONE : k, p, &sc.r);
            assert_int_equal(arrest_tracker_step(&t, &sw, (arrest_real_t)sc.last_v, 0, &res),
                             ARREST_OK);
            check_period(&t, &res, &sw);
            check_obs_err(k, p, &sw, &res);
            q->periods++;
            if (res.obs_err == ARREST_OK) {
                q->obs_ok++;
                q->contrast += (double)res.aoa.contrast;
                q->margin += (double)res.aoa.margin;
                q->aoa_err += angdiff((double)res.aoa_obs_deg, b);
            } else {
                st->predict_only++;
            }
            if (i >= len && rec < 0) {
                run = converged(&t, &res, d, b) ? run + 1 : 0;
                if (run == 3) {
                    rec = i - len - 2;
                }
            }
            world_move_bot(&sc.w, &res);
            sc.last_v = (double)res.v_f_cmd_mps;
            scene_move_leader(&sc, (double)t.cfg.dt_s);
        }
        if (i == len + good) { /* the episode and its good stretch completed */
            st->episodes[kind]++;
            if (rec >= 0) {
                st->recovered[kind]++;
                st->rec_sum[kind] += (unsigned long)rec;
                if ((unsigned long)rec > st->rec_max[kind]) {
                    st->rec_max[kind] = (unsigned long)rec;
                }
            }
        }
    }
}

static void soak_report(const char *name, const soak_t *st, long periods)
{
    int k;
    print_message("%s: %ld periods, %lu predict-only\n", name, periods, st->predict_only);
    for (k = 0; k < F_KINDS; k++) {
        const qual_t *q = &st->q[k];
        print_message("  %-11s episodes %6lu recovered %6lu (mean %.2f, max %lu periods)  "
                      "obs used %5.1f%%  contrast %.3f margin %.3f AoA err %.1f deg\n",
                      fault_name[k], st->episodes[k], st->recovered[k],
                      st->recovered[k] ? (double)st->rec_sum[k] / (double)st->recovered[k] : 0.0,
                      st->rec_max[k],
                      q->periods ? 100.0 * (double)q->obs_ok / (double)q->periods : 0.0,
                      q->obs_ok ? q->contrast / (double)q->obs_ok : 0.0,
                      q->obs_ok ? q->margin / (double)q->obs_ok : 0.0,
                      q->obs_ok ? q->aoa_err / (double)q->obs_ok : 0.0);
    }
}

/* Every fault episode was followed by convergence, within a bound; corrupted sweeps show a lower
 * AoA contrast than clean ones. */
static void soak_check(const soak_t *st, unsigned long max_recovery)
{
    const qual_t *clean = &st->q[F_NONE];
    int k;
    for (k = 1; k < F_KINDS; k++) {
        assert_int_equal(st->recovered[k], st->episodes[k]);
        assert_true(st->rec_max[k] <= max_recovery);
    }
    assert_true(clean->obs_ok == clean->periods); /* a clean full sweep is always usable */
    assert_true(st->q[F_GARBAGE].obs_ok > 0);
    assert_true(st->q[F_GARBAGE].contrast / (double)st->q[F_GARBAGE].obs_ok <
                0.5 * clean->contrast / (double)clean->obs_ok);
    assert_true(st->q[F_GARBAGE].margin / (double)st->q[F_GARBAGE].obs_ok <
                clean->margin / (double)clean->obs_ok);
    assert_int_equal(st->q[F_FLOOR].obs_ok, 0);
    assert_int_equal(st->q[F_SATURATE].obs_ok, 0);
    assert_int_equal(st->q[F_STUCK].obs_ok, 0);
}

static void test_soak_pragmatic(void **state)
{
    soak_t st;
    (void)state;
    soak_run(ARREST_STRATEGY_PRAGMATIC, 0, soak_periods, 1, &st);
    soak_report("pragmatic", &st, soak_periods);
    soak_check(&st, 20);
}

/* The same faults with the following behaviour: after every episode the TrackBot is back to
 * following (tracking or holding) with a converged estimate, within a bound that includes the
 * lost-Leader mode's restart. */
static void test_soak_follow(void **state)
{
    soak_t st;
    long n = soak_periods / 4 > 2000 ? soak_periods / 4 : 2000;
    (void)state;
    with_follow = 1;
    soak_run(ARREST_STRATEGY_PRAGMATIC, 0, n, 4, &st);
    soak_report("pragmatic + following behaviour", &st, n);
    soak_check(&st, 20);
    soak_run(ARREST_STRATEGY_BLENDED, 0, n / 2, 5, &st);
    soak_report("blended + following behaviour", &st, n / 2);
    with_follow = 0;
    soak_check(&st, 20);
}

static void test_soak_optimistic_mpc(void **state)
{
    soak_t st;
    long n = soak_periods / 4 > 2000 ? soak_periods / 4 : 2000;
    (void)state;
    soak_run(ARREST_STRATEGY_OPTIMISTIC, 1, n, 2, &st);
    soak_report("optimistic + multipath correction", &st, n);
    soak_check(&st, 25);
}

static void test_soak_baseline(void **state)
{
    soak_t st;
    long n = soak_periods / 4 > 2000 ? soak_periods / 4 : 2000;
    (void)state;
    soak_run(ARREST_STRATEGY_BASELINE, 0, n, 3, &st);
    soak_report("baseline", &st, n);
    soak_check(&st, 20);
}

/* 0 % to 100 % of the samples missing, at random and in bursts: the observation is used while
 * there are samples to correlate, its quality figures fall as samples go, and a sweep without
 * samples is a predict-only period (ARREST_ERR_EMPTY). */
static void test_missing_fraction(void **state)
{
    int mode;
    (void)state;
    for (mode = 0; mode < 2; mode++) {
        fault_t kind = mode == 0 ? F_LOSS_RANDOM : F_LOSS_BURST;
        int step;
        double prev_err = 0.0;
        for (step = 0; step <= 10; step++) {
            static arrest_tracker_t t;
            double p = step / 10.0;
            scene_t sc;
            int n, periods = 150;
            unsigned long used = 0, empty = 0;
            double err = 0.0, contrast = 0.0, valid = 0.0;
            scene_init(&sc, 100u + (uint64_t)step);
            make_tracker(&t, ARREST_STRATEGY_PRAGMATIC, 0);
            /* converge on clean sweeps first, then the losses */
            for (n = 0; n < 20 + periods; n++) {
                arrest_sweep_t sw;
                arrest_tracker_result_t res;
                double d, b;
                world_relative(&sc.w, &d, &b);
                fault_sweep(&sw, d, b, n < 20 ? F_NONE : kind, p, &sc.r);
                assert_int_equal(arrest_tracker_step(&t, &sw, (arrest_real_t)sc.last_v, 0, &res),
                                 ARREST_OK);
                check_period(&t, &res, &sw);
                check_obs_err(kind, p, &sw, &res);
                if (n >= 20) {
                    valid += sw.n_valid;
                    if (res.obs_err == ARREST_OK) {
                        used++;
                        err += angdiff((double)res.aoa_obs_deg, b);
                        contrast += (double)res.aoa.contrast;
                    } else if (res.obs_err == ARREST_ERR_EMPTY) {
                        empty++;
                    }
                }
                world_move_bot(&sc.w, &res);
                sc.last_v = (double)res.v_f_cmd_mps;
                scene_move_leader(&sc, (double)t.cfg.dt_s);
            }
            print_message("%s %3.0f%% missing: %5.1f valid bins, obs used %3lu/%d, empty %3lu, "
                          "mean AoA error %5.1f deg, contrast %.3f\n", fault_name[kind], 100 * p,
                          valid / periods, used, periods, empty, used ? err / (double)used : 0.0,
                          used ? contrast / (double)used : 0.0);
            if (step == 10) {
                assert_int_equal(used, 0);
                assert_int_equal(empty, periods);
            } else if (step <= 5) {
                assert_int_equal(used, periods);
                assert_true(err / (double)used < 15.0);
            }
            if (step <= 8 && used > 0) {
                /* the error grows with the loss, within the noise of 150 periods */
                assert_true(err / (double)used >= prev_err - 3.0);
                prev_err = err / (double)used;
            }
        }
    }
}

/* The Leader jumps behind the TrackBot: the estimates follow within a few periods, for every
 * strategy; the command never leaves [-v_F^max, v_F^max] on the way (negative only in hold). */
static void test_leader_jumps(void **state)
{
    arrest_strategy_t s;
    (void)state;
    for (s = ARREST_STRATEGY_OPTIMISTIC; s <= ARREST_STRATEGY_BASELINE; s++) {
        static arrest_tracker_t t;
        scene_t sc;
        int n, run = 0, rec = -1;
        scene_init(&sc, 7);
        sc.speed = 0.5;
        make_tracker(&t, s, 0);
        for (n = 0; n < 80; n++) {
            arrest_sweep_t sw;
            arrest_tracker_result_t res;
            double d, b;
            if (n == 30) {
                /* from ahead to 6 m behind and to the left */
                double th = (double)sc.w.bot.theta_rot;
                sc.w.lx = (double)sc.w.bot.x + 6.0 * cos(th + 2.5);
                sc.w.ly = (double)sc.w.bot.y + 6.0 * sin(th + 2.5);
            }
            world_relative(&sc.w, &d, &b);
            fault_sweep(&sw, d, b, F_NONE, 0.0, &sc.r);
            assert_int_equal(arrest_tracker_step(&t, &sw, (arrest_real_t)sc.last_v, 0, &res),
                             ARREST_OK);
            check_period(&t, &res, &sw);
            if (n >= 30 && rec < 0) {
                run = converged(&t, &res, d, b) ? run + 1 : 0;
                if (run == 3) {
                    rec = n - 30 - 2;
                }
            }
            world_move_bot(&sc.w, &res);
            sc.last_v = (double)res.v_f_cmd_mps;
            scene_move_leader(&sc, (double)t.cfg.dt_s);
        }
        print_message("strategy %d: estimates converged %d periods after the jump\n", (int)s, rec);
        assert_true(rec >= 0 && rec <= 10);
    }
}

/* One corrupted sweep in a good run (floor-coded, every sample +30 dB, half the bins lost, the
 * bearing 90 degrees off), the default tracker (innovation gate, floor codes): |d^e - d| <= 2 m
 * from the second period after it on, and never above 10 m; several seeds, both LQG strategies.
 * The paper's tracker is run on the same sweeps for the record (printed, not checked). */
static void corrupt_sweep(arrest_sweep_t *sw, double d, double b, int kind, trng_t *r)
{
    uint32_t k;
    switch (kind) {
    case 0:
        fault_sweep(sw, d, b, F_FLOOR, 0.0, r);
        break;
    case 1:
        fault_sweep(sw, d, b, F_NONE, 0.0, r);
        for (k = 0; k < N; k++) {
            sw->sum[k] += 30 * (int32_t)sw->count[k];
        }
        break;
    case 2:
        fault_sweep(sw, d, b, F_LOSS_RANDOM, 0.5, r);
        break;
    default:
        fault_sweep(sw, d, b + 90.0, F_NONE, 0.0, r);
        break;
    }
}

static double single_fault_run(arrest_strategy_t s, int paper, int kind, uint64_t seed,
                               double *worst_after2)
{
    static arrest_tracker_t t;
    arrest_tracker_config_t cfg;
    scene_t sc;
    double worst = 0.0;
    int n;
    scene_init(&sc, seed);
    sc.speed = 0.5;
    if (paper) {
        assert_int_equal(arrest_tracker_config_paper(&cfg, s), ARREST_OK);
    } else {
        assert_int_equal(arrest_tracker_config_default(&cfg, s), ARREST_OK);
    }
    cfg.pathloss.p_ref_dbm = ARREST_R(P_REF);
    cfg.pathloss.eta = ARREST_R(ETA);
    assert_int_equal(arrest_tracker_init(&t, &cfg, &pat), ARREST_OK);
    *worst_after2 = 0.0;
    for (n = 0; n < 45; n++) {
        arrest_sweep_t sw;
        arrest_tracker_result_t res;
        double d, b, err;
        world_relative(&sc.w, &d, &b);
        if (n == 30) {
            corrupt_sweep(&sw, d, b, kind, &sc.r);
        } else {
            fault_sweep(&sw, d, b, F_NONE, 0.0, &sc.r);
        }
        assert_int_equal(arrest_tracker_step_timed(&t, &sw, NULL, (arrest_real_t)sc.last_v, 0,
                                                   &res), ARREST_OK);
        err = fabs((double)res.x_post[0] - d);
        if (n >= 30) {
            worst = err > worst ? err : worst;
        }
        if (n >= 32 && err > *worst_after2) {
            *worst_after2 = err;
        }
        world_move_bot(&sc.w, &res);
        sc.last_v = (double)res.v_f_cmd_mps;
        scene_move_leader(&sc, (double)t.cfg.dt_s);
    }
    return worst;
}

static void test_single_corrupted_sweep(void **state)
{
    static const char *const kinds[4] = { "floor", "+30 dB", "half lost", "bearing +90" };
    arrest_strategy_t s;
    (void)state;
    for (s = ARREST_STRATEGY_OPTIMISTIC; s <= ARREST_STRATEGY_PRAGMATIC; s++) {
        int kind;
        for (kind = 0; kind < 4; kind++) {
            double w = 0.0, w2 = 0.0, pw = 0.0, pw2 = 0.0;
            uint64_t seed;
            for (seed = 1; seed <= 12; seed++) {
                double a2, b2;
                double a = single_fault_run(s, 0, kind, 1000 + seed, &a2);
                double b = single_fault_run(s, 1, kind, 1000 + seed, &b2);
                w = a > w ? a : w;
                w2 = a2 > w2 ? a2 : w2;
                pw = b > pw ? b : pw;
                pw2 = b2 > pw2 ? b2 : pw2;
            }
            print_message("strategy %d, %-11s: |d^e - d| max %.2f m, from 2 periods on %.2f m "
                          "(paper mode: %.2f / %.2f m)\n", (int)s, kinds[kind], w, w2, pw, pw2);
            assert_true(w <= 10.0);
            assert_true(w2 <= 2.0);
        }
    }
}

/* A Leader that teleports every period (a broken position source, or two Leaders on one
 * channel): no NaN, no command out of range, for 5000 periods. */
static void test_leader_teleports(void **state)
{
    static arrest_tracker_t t;
    scene_t sc;
    int n;
    (void)state;
    scene_init(&sc, 9);
    make_tracker(&t, ARREST_STRATEGY_PRAGMATIC, 1);
    for (n = 0; n < 5000; n++) {
        arrest_sweep_t sw;
        arrest_tracker_result_t res;
        double d, b;
        scene_jump(&sc);
        world_relative(&sc.w, &d, &b);
        fault_sweep(&sw, d, b, (fault_t)(n % F_KINDS), 0.5, &sc.r);
        assert_int_equal(arrest_tracker_step(&t, &sw, (arrest_real_t)sc.last_v, n % 7 == 0, &res),
                         ARREST_OK);
        check_period(&t, &res, &sw);
        world_move_bot(&sc.w, &res);
        sc.last_v = (double)res.v_f_cmd_mps;
    }
}

/* The radio's limits: RSSI at the floor and at saturation is accepted, one step beyond is
 * refused and leaves the sweep unchanged; a bin saturates its counter at 65535 hits; sweeps made
 * only of floor and saturation readings, and a far Leader whose every reading is the floor, give
 * finite results. */
static void test_rssi_limits(void **state)
{
    static arrest_tracker_t t;
    arrest_sweep_t sw, copy;
    arrest_tracker_result_t res;
    uint32_t k;
    (void)state;
    arrest_sweep_init(&sw);
    assert_int_equal(arrest_sweep_add_bin(&sw, 0, ARREST_RSSI_MIN_DBM), ARREST_OK);
    assert_int_equal(arrest_sweep_add_bin(&sw, 1, ARREST_RSSI_MAX_DBM), ARREST_OK);
    copy = sw;
    assert_int_equal(arrest_sweep_add_bin(&sw, 2, ARREST_RSSI_MIN_DBM - 1), ARREST_ERR_RANGE);
    assert_int_equal(arrest_sweep_add_bin(&sw, 2, ARREST_RSSI_MAX_DBM + 1), ARREST_ERR_RANGE);
    assert_memory_equal(&sw, &copy, sizeof(sw));
    for (k = 1; k < 65535; k++) {
        assert_int_equal(arrest_sweep_add_bin(&sw, 0, ARREST_RSSI_MIN_DBM), ARREST_OK);
    }
    copy = sw;
    assert_int_equal(arrest_sweep_add_bin(&sw, 0, ARREST_RSSI_MIN_DBM), ARREST_ERR_OVERFLOW);
    assert_memory_equal(&sw, &copy, sizeof(sw));

    make_tracker(&t, ARREST_STRATEGY_PRAGMATIC, 0);
    /* alternate floor and saturation: the widest possible contrast */
    arrest_sweep_init(&sw);
    for (k = 0; k < N; k++) {
        int16_t v = (k / 10) % 2 ? ARREST_RSSI_MAX_DBM : ARREST_RSSI_MIN_DBM;
        assert_int_equal(arrest_sweep_add_bin(&sw, (uint16_t)k, v), ARREST_OK);
    }
    for (k = 0; k < 50; k++) {
        assert_int_equal(arrest_tracker_step(&t, &sw, ARREST_R(0.5), 0, &res), ARREST_OK);
        check_period(&t, &res, &sw);
    }
    /* every reading at the floor but one a step above: 22 km away at eta 2, beyond
     * ARREST_D_LIMIT_M: no observation to act on (predict-only, ARREST_ERR_RANGE); then
     * saturation */
    arrest_sweep_init(&sw);
    for (k = 0; k < N; k++) {
        assert_int_equal(arrest_sweep_add_bin(&sw, (uint16_t)k, k == 100 ? ARREST_RSSI_MIN_DBM + 1
                                                                           : ARREST_RSSI_MIN_DBM),
                         ARREST_OK);
    }
    for (k = 0; k < 50; k++) {
        assert_int_equal(arrest_tracker_step(&t, &sw, ARREST_R(1.8), 0, &res), ARREST_OK);
        check_period(&t, &res, &sw);
        assert_int_equal(res.obs_err, ARREST_ERR_RANGE);
    }
    arrest_sweep_init(&sw);
    for (k = 0; k < N; k++) {
        assert_int_equal(arrest_sweep_add_bin(&sw, (uint16_t)k, k == 3 ? ARREST_RSSI_MAX_DBM - 1
                                                                         : ARREST_RSSI_MAX_DBM),
                         ARREST_OK);
    }
    for (k = 0; k < 50; k++) {
        assert_int_equal(arrest_tracker_step(&t, &sw, ARREST_R(0.0), 0, &res), ARREST_OK);
        check_period(&t, &res, &sw);
        assert_true(res.d_obs_m < ARREST_R(0.01));
    }
}

/* Regression (B2, docs/reliability.md; found by fuzz_tracker): one implausible own-speed reading
 * (an odometry glitch, a corrupt v_f_mps in a trace) used to be accepted and poison the state
 * for good: 3e38 m/s made the distance estimate -inf for ever, 1000 m/s made it negative. Now a
 * speed beyond ARREST_V_LIMIT_MPS is refused with the state untouched, and the estimates go on
 * converging. */
static void test_implausible_speed_refused(void **state)
{
    static const double glitch[4] = { 1e3, 1e19, 3e38, -1e6 };
    int g;
    (void)state;
    for (g = 0; g < 4; g++) {
        static arrest_tracker_t t, before;
        scene_t sc;
        int n, ok_tail = 0;
        scene_init(&sc, 11);
        sc.speed = 0.0;
        make_tracker(&t, ARREST_STRATEGY_PRAGMATIC, 0);
        for (n = 0; n < 60; n++) {
            arrest_sweep_t sw;
            arrest_tracker_result_t res;
            double d, b;
            world_relative(&sc.w, &d, &b);
            fault_sweep(&sw, d, b, F_NONE, 0.0, &sc.r);
            if (n == 20) {
                before = t;
                assert_int_equal(arrest_tracker_step(&t, &sw, (arrest_real_t)glitch[g], 0, &res),
                                 ARREST_ERR_RANGE);
                assert_memory_equal(&before, &t, sizeof(t));
                assert_true(res.flags & ARREST_TRK_PREDICT_ONLY);
                assert_near(res.v_f_cmd_mps, 0.0, 0);
                sc.last_v = 0.0; /* the robot stopped on the refused period */
                continue;
            }
            assert_int_equal(arrest_tracker_step(&t, &sw, (arrest_real_t)sc.last_v, 0, &res),
                             ARREST_OK);
            check_period(&t, &res, &sw);
            assert_true(res.x_post[0] >= ARREST_R(0.0));
            if (n >= 40) {
                ok_tail += converged(&t, &res, d, b);
            }
            world_move_bot(&sc.w, &res);
            sc.last_v = (double)res.v_f_cmd_mps;
        }
        assert_int_equal(ok_tail, 20);
    }
}

/* ======================================================================================== */
/* Link faults                                                                              */

#define PIPE_CAP (1u << 17)
#define BYTE_US 87u /* 10 bits at 115200 baud */

typedef struct {
    uint8_t b[PIPE_CAP];
    uint64_t t_us[PIPE_CAP];
    size_t head, tail;
    uint64_t line_free_us;
} lpipe_t;

typedef struct {
    double p_byte;       /* per byte: replaced by another value */
    double p_drop_frame; /* per uart_write: lost */
    double p_dup_frame;  /* per uart_write: received twice */
} limpair_t;

typedef struct lsim lsim_t;

typedef struct {
    lsim_t *sim;
    lpipe_t *out;
    arrest_platform_t plat;
    arrest_link_t link;
    arrest_link_config_t cfg;
    uint32_t next_tx, n_tx; /* records: next to send, how many */
    int64_t inflight;       /* record awaiting its ACK, -1 none */
    uint32_t acked, dropped, lost_reset;
    uint8_t *acked_rec;     /* per record: 1 once ACKed */
    uint32_t n_rx;          /* records delivered */
    int64_t last_rx;        /* last delivered record */
    uint8_t *got;           /* per record of the peer */
    uint32_t bad_rx;        /* a delivery that was not a record the peer sent */
    uint32_t disorder;      /* a delivery not after the last one */
    uint32_t writes;
    uint32_t resets;        /* times this end's link was re-initialised */
    uint32_t reset_dups;    /* the last record before a reset, delivered again after it */
} lend_t;

struct lsim {
    uint64_t now_us;
    limpair_t imp;
    trng_t r;
    lpipe_t ab, ba;
    lend_t a, b;
};

static uint32_t lsim_clock(void *user)
{
    return (uint32_t)(((lend_t *)user)->sim->now_us / 1000u);
}

static void lpipe_push(lpipe_t *p, uint8_t b, uint64_t t)
{
    assert_true(p->tail - p->head < PIPE_CAP);
    p->b[p->tail % PIPE_CAP] = b;
    p->t_us[p->tail % PIPE_CAP] = t;
    p->tail++;
}

static void lline_send(lsim_t *s, lpipe_t *p, const uint8_t *data, size_t n)
{
    size_t i;
    if (p->line_free_us < s->now_us) {
        p->line_free_us = s->now_us;
    }
    for (i = 0; i < n; i++) {
        uint8_t b = data[i];
        p->line_free_us += BYTE_US;
        if (s->imp.p_byte > 0 && trng_uniform(&s->r) < s->imp.p_byte) {
            b = (uint8_t)(b ^ (uint8_t)(1u + trng_next(&s->r) % 255u)); /* any other value */
        }
        lpipe_push(p, b, p->line_free_us);
    }
}

static arrest_err_t lsim_write(void *user, const uint8_t *data, size_t len)
{
    lend_t *e = user;
    lsim_t *s = e->sim;
    e->writes++;
    if (s->imp.p_drop_frame > 0 && trng_uniform(&s->r) < s->imp.p_drop_frame) {
        return ARREST_OK;
    }
    lline_send(s, e->out, data, len);
    if (s->imp.p_dup_frame > 0 && trng_uniform(&s->r) < s->imp.p_dup_frame) {
        lline_send(s, e->out, data, len);
    }
    return ARREST_OK;
}

/* Record i: [i u32 LE][bytes derived from i], 4..ARREST_LINK_MAX_PAYLOAD bytes, with many flag and
 * escape bytes. */
static size_t lrecord(uint32_t i, uint8_t *buf)
{
    trng_t r = { 0xABCDEF12ull ^ ((uint64_t)i * 0x9E3779B97F4A7C15ull) };
    size_t len = 4u + (size_t)(trng_next(&r) % (ARREST_LINK_MAX_PAYLOAD - 3));
    size_t k;
    buf[0] = (uint8_t)i;
    buf[1] = (uint8_t)(i >> 8);
    buf[2] = (uint8_t)(i >> 16);
    buf[3] = (uint8_t)(i >> 24);
    for (k = 4; k < len; k++) {
        uint64_t x = trng_next(&r);
        buf[k] = (x % 6 == 0) ? 0x7E : (x % 6 == 1) ? 0x7D : (uint8_t)(x >> 16);
    }
    return len;
}

static void lon_deliver(void *user, const uint8_t *payload, uint16_t len)
{
    lend_t *e = user;
    lend_t *peer = (e == &e->sim->a) ? &e->sim->b : &e->sim->a;
    uint8_t expect[ARREST_HDLC_MAX_PAYLOAD];
    uint32_t i;
    e->n_rx++;
    if (len < 4) {
        e->bad_rx++;
        return;
    }
    i = (uint32_t)payload[0] | ((uint32_t)payload[1] << 8) | ((uint32_t)payload[2] << 16) |
        ((uint32_t)payload[3] << 24);
    if (i >= peer->n_tx || lrecord(i, expect) != len || memcmp(expect, payload, len) != 0) {
        e->bad_rx++; /* corrupted: not a record the peer sent */
        return;
    }
    if ((int64_t)i == e->last_rx && e->reset_dups < e->resets) {
        /* this end lost its link state in a reset, and with it the memory of the last frame it
         * delivered: the peer's retransmission of that frame (its ACK was lost in the reset) is
         * delivered again. Once per reset at most (docs/reliability.md). */
        e->reset_dups++;
        return;
    }
    if ((int64_t)i <= e->last_rx) {
        e->disorder++;
        return;
    }
    e->last_rx = i;
    e->got[i] = 1;
}

/* Every (re)initialisation is a boot with a new nonce (arrest/link.h: boot_nonce). */
static void lend_link_init(lend_t *e)
{
    e->cfg.boot_nonce = (e == &e->sim->a ? 0xA0000000u : 0xB0000000u) + e->resets * 0x9E3779u;
    assert_int_equal(arrest_link_init(&e->link, &e->cfg, &e->plat, lon_deliver, e), ARREST_OK);
}

static void lend_init(lsim_t *s, lend_t *e, lpipe_t *out, uint32_t n_tx, uint32_t n_peer,
                      const arrest_link_config_t *cfg)
{
    memset(e, 0, sizeof(*e));
    e->sim = s;
    e->out = out;
    e->plat.user = e;
    e->plat.clock_ms = lsim_clock;
    e->plat.uart_write = lsim_write;
    e->n_tx = n_tx;
    e->inflight = -1;
    e->last_rx = -1;
    e->acked_rec = calloc(n_tx + 1, 1);
    e->got = calloc(n_peer + 1, 1);
    assert_non_null(e->acked_rec);
    assert_non_null(e->got);
    e->cfg = *cfg;
    lend_link_init(e);
}

static lsim_t *lsim_new(const limpair_t *imp, uint64_t seed, uint32_t n_ab, uint32_t n_ba,
                        uint8_t retries)
{
    arrest_link_config_t cfg = ARREST_LINK_CONFIG_INIT;
    lsim_t *s = calloc(1, sizeof(*s));
    assert_non_null(s);
    cfg.max_retries = retries;
    s->imp = *imp;
    s->r.s = seed;
    lend_init(s, &s->a, &s->ab, n_ab, n_ba, &cfg);
    lend_init(s, &s->b, &s->ba, n_ba, n_ab, &cfg);
    return s;
}

static void lsim_free(lsim_t *s)
{
    free(s->a.acked_rec);
    free(s->a.got);
    free(s->b.acked_rec);
    free(s->b.got);
    free(s);
}

static void ldeliver_due(lsim_t *s, lpipe_t *p, lend_t *to)
{
    while (p->head != p->tail && p->t_us[p->head % PIPE_CAP] <= s->now_us) {
        uint8_t b = p->b[p->head % PIPE_CAP];
        p->head++;
        assert_true(arrest_link_input(&to->link, &b, 1) >= 0);
    }
}

static void lapp_step(lend_t *e)
{
    arrest_err_t r = arrest_link_poll(&e->link);
    if (r == ARREST_ERR_TIMEOUT) {
        assert_true(e->inflight >= 0);
        e->dropped++;
        e->inflight = -1;
    } else {
        assert_int_equal(r, ARREST_OK);
    }
    if (e->inflight >= 0 && !arrest_link_busy(&e->link)) {
        e->acked_rec[e->inflight] = 1;
        e->acked++;
        e->inflight = -1;
    }
    if (e->inflight < 0 && e->next_tx < e->n_tx) {
        uint8_t buf[ARREST_HDLC_MAX_PAYLOAD];
        size_t n = lrecord(e->next_tx, buf);
        assert_int_equal(arrest_link_send(&e->link, buf, n), ARREST_OK);
        e->inflight = (int64_t)e->next_tx;
        e->next_tx++;
    }
}

static int ldone(const lsim_t *s)
{
    return s->a.next_tx == s->a.n_tx && s->b.next_tx == s->b.n_tx && s->a.inflight < 0 &&
           s->b.inflight < 0 && s->ab.head == s->ab.tail && s->ba.head == s->ba.tail;
}

/* One simulated millisecond. */
static void ltick(lsim_t *s)
{
    s->now_us += 1000u;
    ldeliver_due(s, &s->ab, &s->b);
    ldeliver_due(s, &s->ba, &s->a);
    lapp_step(&s->a);
    lapp_step(&s->b);
}

static void lrun(lsim_t *s, uint64_t max_ms)
{
    uint64_t t;
    for (t = 0; t < max_ms && !ldone(s); t++) {
        ltick(s);
    }
    assert_true(ldone(s));
}

/* The counters of one end add up (arrest/link.h), and tie to the application's view: every FCS
 * error was answered with one NACK, the drops the link reported are the ones the application
 * saw, an ACKed record was delivered. */
static void lcheck_counters(const lend_t *e, const lend_t *peer)
{
    const arrest_link_stats_t *st = &e->link.stats;
    const arrest_hdlc_stats_t *ds = &e->link.dec.stats;
    uint32_t i, n_got = 0;
    assert_int_equal(st->tx_accepted,
                     st->tx_acked + st->tx_dropped + (uint32_t)arrest_link_busy(&e->link));
    assert_int_equal(st->tx_data_frames, st->tx_accepted + st->tx_retries);
    assert_int_equal(st->rx_data, st->rx_delivered + st->rx_duplicates + st->rx_stale_data +
                                      st->rx_no_session + st->rx_bad_header);
    assert_int_equal(ds->frames, st->rx_data + st->rx_acks + st->rx_nacks + st->rx_resyncs +
                                     st->rx_stale + st->rx_other);
    assert_int_equal(st->rx_acks, st->tx_acked);
    assert_int_equal(st->tx_resyncs, st->rx_no_session);
    assert_int_equal(st->tx_nacks, ds->fcs_errors); /* nack_on_error: one NACK per FCS error */
    assert_true(st->tx_retries <= (uint32_t)e->link.cfg.max_retries * st->tx_accepted);
    assert_int_equal(e->bad_rx, 0);   /* no corrupted record delivered */
    assert_int_equal(e->disorder, 0); /* in order, each at most once */
    for (i = 0; i < peer->n_tx; i++) {
        n_got += e->got[i];
        if (peer->acked_rec[i]) {
            assert_int_equal(e->got[i], 1);
        }
    }
    assert_int_equal(n_got + e->reset_dups, e->n_rx);
    if (e->resets == 0) {
        assert_int_equal(st->tx_dropped, e->dropped);
        assert_int_equal(st->rx_delivered, e->n_rx);
        assert_int_equal(e->writes,
                         st->tx_data_frames + st->tx_acks + st->tx_nacks + st->tx_resyncs);
    }
}

/* Byte error rates 1e-5 .. 1e-2, full duplex, enough retries: everything delivered, once, in
 * order, nothing corrupted accepted; the retries and FCS errors scale with the rate. */
static void test_link_byte_error_rates(void **state)
{
    static const double rates[] = { 0.0, 1e-5, 1e-4, 1e-3, 3e-3, 1e-2 };
    size_t k;
    (void)state;
    for (k = 0; k < sizeof(rates) / sizeof(rates[0]); k++) {
        limpair_t imp = { rates[k], 0, 0 };
        uint32_t n = rates[k] >= 1e-3 ? 3000 : 6000;
        lsim_t *s = lsim_new(&imp, 1000 + k, n, n / 2, 30);
        const arrest_link_stats_t *sa = &s->a.link.stats;
        const arrest_hdlc_stats_t *db = &s->b.link.dec.stats;
        lrun(s, 100000000);
        lcheck_counters(&s->a, &s->b);
        lcheck_counters(&s->b, &s->a);
        assert_int_equal(s->b.n_rx, n);
        assert_int_equal(s->a.n_rx, n / 2);
        assert_int_equal(s->a.dropped + s->b.dropped, 0);
        print_message("byte error rate %.0e: %u + %u records, A: %u retries (%u after a NACK), "
                      "B: %u FCS errors, %u runts, %u aborts, %u overlong, %u duplicates\n",
                      rates[k], n, n / 2, sa->tx_retries, sa->rx_nacks, db->fcs_errors, db->runts,
                      db->aborts, db->overlong, s->b.link.stats.rx_duplicates);
        if (rates[k] == 0.0) {
            assert_int_equal(sa->tx_retries, 0);
            assert_int_equal(db->fcs_errors, 0);
        }
        if (rates[k] >= 1e-3) {
            assert_true(sa->tx_retries > 0 && db->fcs_errors > 0);
        }
        lsim_free(s);
    }
}

/* Whole frames dropped and duplicated (UART overruns, a repeater), with few retries: records
 * may be dropped after the retries, never corrupted or reordered; duplicates are suppressed. */
static void test_link_drop_and_duplicate(void **state)
{
    static const limpair_t imps[] = { { 0, 0.2, 0 }, { 0, 0, 0.3 }, { 1e-3, 0.1, 0.1 } };
    size_t k;
    (void)state;
    for (k = 0; k < sizeof(imps) / sizeof(imps[0]); k++) {
        lsim_t *s = lsim_new(&imps[k], 2000 + k, 3000, 1000, 2);
        lrun(s, 100000000);
        lcheck_counters(&s->a, &s->b);
        lcheck_counters(&s->b, &s->a);
        print_message("drop %.2f dup %.2f: B got %u of 3000 (A dropped %u), %u duplicates "
                      "suppressed, %u gaps seen\n", imps[k].p_drop_frame, imps[k].p_dup_frame,
                      s->b.n_rx, s->a.dropped, s->b.link.stats.rx_duplicates,
                      s->b.link.stats.rx_gaps);
        assert_int_equal(s->b.n_rx + s->a.dropped >= 3000, 1);
        if (imps[k].p_dup_frame > 0) {
            assert_true(s->b.link.stats.rx_duplicates > 0);
        }
        if (imps[k].p_drop_frame == 0) {
            assert_int_equal(s->a.dropped, 0);
            assert_int_equal(s->b.n_rx, 3000);
        }
        lsim_free(s);
    }
}

/* Reset end A mid-stream (its link state is lost: sequence numbers restart, a frame is cut short
 * on the line, the record in flight is lost), several times, on a slightly noisy line. The
 * application keeps numbering its records. B never delivers a corrupted or out-of-order record,
 * and every record A sends after a reset gets through. */
static void test_link_peer_reset(void **state)
{
    limpair_t imp = { 1e-4, 0, 0 };
    lsim_t *s = lsim_new(&imp, 3000, 4000, 2000, 10);
    uint32_t resets = 0;
    uint64_t t;
    (void)state;
    for (t = 0; t < 100000000 && !ldone(s); t++) {
        ltick(s);
        if (t % 2777 == 1000 && resets < 8) {
            /* cut A's frame being written, lose its state */
            if (s->ab.tail - s->ab.head > 5) {
                s->ab.tail -= 5;
            }
            if (s->a.inflight >= 0) {
                s->a.lost_reset++;
                s->a.inflight = -1;
            }
            s->a.resets++;
            lend_link_init(&s->a);
            resets++;
        }
    }
    assert_true(ldone(s));
    assert_int_equal(resets, 8);
    lcheck_counters(&s->b, &s->a);
    lcheck_counters(&s->a, &s->b);
    /* everything not lost in a reset was delivered */
    print_message("peer reset x%u: B got %u of 4000 (%u lost in flight at a reset), A got %u "
                  "(%u delivered again after a reset)\n", resets, s->b.n_rx, s->a.lost_reset,
                  s->a.n_rx, s->a.reset_dups);
    assert_true(s->b.n_rx + s->a.lost_reset >= 4000);
    assert_int_equal(s->a.n_rx - s->a.reset_dups, 2000);
    lsim_free(s);
}

/* A flood of random bytes into B (a babbling peer, a baud-rate mismatch) while traffic flows:
 * nothing corrupted is delivered, the framing counters absorb it, and traffic resumes. */
static void test_link_garbage_flood(void **state)
{
    limpair_t imp = { 0, 0, 0 };
    lsim_t *s = lsim_new(&imp, 4000, 2000, 0, 40);
    trng_t g = { 77 };
    uint64_t t;
    uint32_t before_flood = 0;
    (void)state;
    for (t = 0; t < 100000000 && !ldone(s); t++) {
        ltick(s);
        if (t == 2000) {
            uint32_t k;
            before_flood = s->b.n_rx;
            for (k = 0; k < 200000; k++) {
                uint8_t b = (uint8_t)trng_next(&g);
                if (k % 997 == 0) {
                    b = 0x7E; /* some flags, so that frames are attempted */
                }
                assert_true(arrest_link_input(&s->b.link, &b, 1) >= 0);
            }
        }
    }
    assert_true(ldone(s));
    lcheck_counters(&s->b, &s->a);
    lcheck_counters(&s->a, &s->b);
    {
        const arrest_hdlc_stats_t *d = &s->b.link.dec.stats;
        print_message("flood: %u bytes; B: %u FCS errors, %u runts, %u bad address, %u aborts, "
                      "%u overlong; delivered %u before, %u in all\n", d->bytes, d->fcs_errors,
                      d->runts, d->bad_address, d->aborts, d->overlong, before_flood, s->b.n_rx);
        assert_true(d->overlong > 0 && d->fcs_errors > 0);
    }
    assert_true(before_flood > 0);
    assert_int_equal(s->b.n_rx, 2000);
    lsim_free(s);
}

/* B5 (docs/reliability.md): a peer that resets and sends the same first payload as before the
 * reset (a fixed "booted" STATUS sent first after every boot). Before the link had sessions this
 * frame (same sequence number 0, same FCS) was taken for a retransmission, ACKed and not
 * delivered. Each boot now starts a session with its own nonce: both boots are delivered. */
static void test_link_reset_same_first_message(void **state)
{
    limpair_t imp = { 0, 0, 0 };
    lsim_t *s = lsim_new(&imp, 5000, 0, 0, 5);
    uint8_t boot[6] = { 1, 7, 5, 0, 0, 0 };
    int boot_no, t;
    (void)state;
    for (boot_no = 0; boot_no < 3; boot_no++) {
        s->a.resets = (uint32_t)boot_no;
        lend_link_init(&s->a); /* the radio MCU boots */
        assert_int_equal(arrest_link_send(&s->a.link, boot, sizeof(boot)), ARREST_OK);
        for (t = 0; t < 100; t++) {
            s->now_us += 1000u;
            ldeliver_due(s, &s->ab, &s->b);
            ldeliver_due(s, &s->ba, &s->a);
            arrest_link_poll(&s->a.link);
        }
        assert_false(arrest_link_busy(&s->a.link));
        assert_int_equal(s->a.link.stats.tx_acked, 1);
    }
    assert_int_equal(s->b.link.stats.rx_delivered, 3);
    assert_int_equal(s->b.link.stats.rx_duplicates, 0);
    assert_int_equal(s->b.link.stats.rx_sessions, 3);
    lsim_free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_missing_fraction),
        cmocka_unit_test(test_rssi_limits),
        cmocka_unit_test(test_leader_jumps),
        cmocka_unit_test(test_leader_teleports),
        cmocka_unit_test(test_single_corrupted_sweep),
        cmocka_unit_test(test_implausible_speed_refused),
        cmocka_unit_test(test_soak_pragmatic),
        cmocka_unit_test(test_soak_optimistic_mpc),
        cmocka_unit_test(test_soak_follow),
        cmocka_unit_test(test_soak_baseline),
        cmocka_unit_test(test_link_byte_error_rates),
        cmocka_unit_test(test_link_drop_and_duplicate),
        cmocka_unit_test(test_link_peer_reset),
        cmocka_unit_test(test_link_garbage_flood),
        cmocka_unit_test(test_link_reset_same_first_message),
#ifdef FAULTS_KNOWN_BUGS
        /* tests of reported, unfixed bugs go here (none open) */
#endif
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
