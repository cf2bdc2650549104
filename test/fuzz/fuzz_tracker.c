/*
 * Fuzz target: the tracker (src/cast/tracker.c: AoA, distance, speed observation, LQG, LQR, speed
 * controller, Multipath Angle Correction) fed arbitrary periods.
 *
 * Input: a configuration header (strategy, AoA method and metric, refinement, compensation,
 * Multipath Angle Correction and its k / spacing / eps, seed, channel eta and P_ref), then one
 * period per op byte: a sweep of arbitrary samples (bins, RSSI anywhere in the radio's range,
 * floor and saturation included, repeated hits), a sweep of a synthetic Leader with gaps, a stuck
 * sweep (every bin the same RSSI), an external (d, theta) observation (any value, NaN and
 * infinities included), a period without observation, a reported turn; each with the TrackBot's
 * own speed (in range, or any float) and the obstacle flag.
 *
 * Invariants (abort on violation): every step returns ARREST_OK, or ARREST_ERR_NONFINITE /
 * ARREST_ERR_RANGE exactly when the speed is not finite / beyond ARREST_V_LIMIT_MPS (and then
 * leaves the state untouched); every result and the tracker's state are finite; the command is in
 * [0, v_F^max] (or backwards, down to -v_F^max, in hold with reverse) and the turn in
 * [-180, 180]; a period whose observation was not used says so
 * (obs_err != ARREST_OK and ARREST_TRK_PREDICT_ONLY); the AoA quality figures are in [0, 1].
 */
#include <math.h>

#include "fuzz_common.h"

#include "arrest/arrest.h"

static arrest_pattern_t pattern;

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_keep_stderr();
    arrest_pattern_model(&pattern);
    return 0;
}

static float any_float(fuzz_in_t *in)
{
    uint32_t u = fuzz_u32(in);
    float f;
    memcpy(&f, &u, sizeof(f));
    return f;
}

/* RSSI from a byte: 0 is the floor, 255 saturation, the rest spread over the range. */
static int16_t rssi_of(uint8_t b)
{
    if (b == 0) {
        return ARREST_RSSI_MIN_DBM;
    }
    if (b == 255) {
        return ARREST_RSSI_MAX_DBM;
    }
    return (int16_t)(ARREST_RSSI_MIN_DBM + (b * (ARREST_RSSI_MAX_DBM - ARREST_RSSI_MIN_DBM)) / 255);
}

static void check_state(const arrest_tracker_t *t)
{
    int i;
    for (i = 0; i < 3; i++) {
        FUZZ_CHECK(arrest_isfinite(t->lqg.x[i]) && arrest_isfinite(t->lqg.u[i]));
    }
    FUZZ_CHECK(arrest_isfinite(t->v_l_est) && arrest_isfinite(t->d_post_prev));
    FUZZ_CHECK(arrest_isfinite(t->theta_post_prev) && arrest_isfinite(t->turn_cmd_prev));
}

static void check_result(const arrest_tracker_t *t, const arrest_tracker_result_t *r, int sweep_in)
{
    int i;
    for (i = 0; i < 3; i++) {
        FUZZ_CHECK(arrest_isfinite(r->x_prior[i]) && arrest_isfinite(r->x_post[i]));
    }
    FUZZ_CHECK(arrest_isfinite(r->d_obs_m) && arrest_isfinite(r->aoa_obs_deg));
    FUZZ_CHECK(arrest_isfinite(r->p_mean_dbm) && arrest_isfinite(r->d_e_m));
    FUZZ_CHECK(arrest_isfinite(r->v_l_est_mps) && arrest_isfinite(r->v_rel_est_mps));
    FUZZ_CHECK(arrest_isfinite(r->turn_deg));
    FUZZ_CHECK(r->turn_deg >= ARREST_R(-180.0) && r->turn_deg <= ARREST_R(180.0));
    FUZZ_CHECK(r->v_f_cmd_mps >= -t->cfg.v_f_max_mps && r->v_f_cmd_mps <= t->cfg.v_f_max_mps);
    /* backwards only to back away from a Leader held too close */
    FUZZ_CHECK(r->v_f_cmd_mps >= ARREST_R(0.0) ||
               (t->cfg.reverse && r->mode == ARREST_MODE_HOLD));
    FUZZ_CHECK(r->duration_s == t->cfg.dt_s);
    if (r->obs_err != ARREST_OK) {
        FUZZ_CHECK(r->flags & ARREST_TRK_PREDICT_ONLY);
    }
    if (sweep_in && r->obs_err == ARREST_OK) {
        FUZZ_CHECK(r->aoa.contrast >= ARREST_R(0.0) && r->aoa.contrast <= ARREST_R(1.0));
        FUZZ_CHECK(r->aoa.margin >= ARREST_R(0.0) && r->aoa.margin <= ARREST_R(1.0));
        FUZZ_CHECK(r->d_obs_m > ARREST_R(0.0));
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static arrest_tracker_t trk, before;
    static arrest_sweep_t sw;
    fuzz_in_t in = { data, size, 0 };
    arrest_tracker_config_t cfg;
    uint8_t c0 = fuzz_u8(&in), c1 = fuzz_u8(&in);
    int periods = 0;

    uint8_t c2 = fuzz_u8(&in);
    uint8_t c3 = fuzz_u8(&in);

    FUZZ_CHECK(arrest_tracker_config_default(&cfg, (arrest_strategy_t)(c0 % 4u)) == ARREST_OK);
    cfg.follow = (uint8_t)(c2 & 1u); /* the following behaviour, or the paper's tracker */
    cfg.standoff_m = (arrest_real_t)(c2 >> 1) * ARREST_R(0.05);
    /* the motion-aware sensing and robust filter, each on or off */
    cfg.motion_comp = (uint8_t)(c3 & 1u);
    cfg.gate = (uint8_t)((c3 >> 1) & 1u);
    cfg.drop_codes = (uint8_t)((c3 >> 2) & 1u);
    cfg.v_f_limit_x = (c3 & 0x10u) ? ARREST_R(2.0) : ARREST_R(0.0);
    cfg.aoa.method = (arrest_aoa_method_t)((c0 >> 2) % 3u);
    cfg.aoa.metric = (arrest_metric_t)((c0 >> 4) & 1u);
    cfg.aoa.refine = (uint8_t)((c0 >> 5) & 1u);
    cfg.compensate_distance = (uint8_t)((c0 >> 6) & 1u);
    cfg.mpc_enable = (uint8_t)((c0 >> 7) & 1u);
    cfg.mpc_k = (uint8_t)(1u + (c1 & 7u));
    cfg.mpc_spacing = (uint8_t)(c1 >> 3);
    cfg.mpc_eps_m = (arrest_real_t)fuzz_u8(&in) / ARREST_R(50.0);
    cfg.seed = fuzz_u32(&in);
    /* a channel a calibration could produce: eta 0.5 .. 6.5, P_ref -90 .. -10 dBm */
    cfg.pathloss.eta = ARREST_R(0.5) + (arrest_real_t)fuzz_u8(&in) / ARREST_R(42.5);
    cfg.pathloss.p_ref_dbm = ARREST_R(-90.0) + (arrest_real_t)fuzz_u8(&in) / ARREST_R(3.1875);
    FUZZ_CHECK(arrest_tracker_init(&trk, &cfg, &pattern) == ARREST_OK);

    while (fuzz_more(&in) && periods++ < 512) {
        uint8_t op = fuzz_u8(&in);
        uint8_t sp = fuzz_u8(&in);
        arrest_real_t v_f;
        int obstacle = (op >> 3) & 1;
        int sweep_in = 0;
        arrest_tracker_result_t res;
        arrest_err_t e;
        memcpy(&before, &trk, sizeof(trk));
        if (sp & 0x80u) {
            v_f = (arrest_real_t)any_float(&in); /* anything, NaN and infinities included */
        } else {
            v_f = (arrest_real_t)sp / ARREST_R(40.0) - ARREST_R(0.2); /* -0.2 .. 3 m/s */
        }
        switch (op & 7u) {
        case 0:
        case 1: { /* arbitrary samples */
            uint32_t n = fuzz_u8(&in), k;
            arrest_sweep_init(&sw);
            for (k = 0; k < n * 2u && fuzz_more(&in); k++) {
                uint8_t b = fuzz_u8(&in);
                int16_t r = rssi_of(fuzz_u8(&in));
                e = arrest_sweep_add_bin(&sw, (uint16_t)(b % ARREST_SWEEP_BINS), r);
                FUZZ_CHECK(e == ARREST_OK);
            }
            e = arrest_tracker_step(&trk, &sw, v_f, obstacle, &res);
            sweep_in = 1;
            break;
        }
        case 2: { /* a Leader at some bearing and power, with bursts of loss */
            arrest_real_t beta =
                (arrest_real_t)fuzz_u8(&in) * ARREST_R(360.0 / 256.0) - ARREST_R(180.0);
            arrest_real_t p0 = ARREST_R(-127.0) + (arrest_real_t)fuzz_u8(&in) * ARREST_R(0.6);
            uint8_t gap = fuzz_u8(&in), phase = fuzz_u8(&in);
            uint32_t k;
            arrest_sweep_init(&sw);
            for (k = 0; k < ARREST_SWEEP_BINS; k++) {
                arrest_real_t phi = arrest_sweep_bin_angle(k);
                arrest_real_t v = p0 + arrest_pattern_gain(&pattern, beta - phi);
                long r = lrintf((float)v);
                if (gap != 0 && ((k + phase) % (1u + (gap & 31u))) < (uint32_t)(gap >> 5)) {
                    continue;
                }
                r = r < ARREST_RSSI_MIN_DBM ? ARREST_RSSI_MIN_DBM : r;
                r = r > ARREST_RSSI_MAX_DBM ? ARREST_RSSI_MAX_DBM : r;
                FUZZ_CHECK(arrest_sweep_add_bin(&sw, (uint16_t)k, (int16_t)r) == ARREST_OK);
            }
            if (c3 & 8u) {
                /* a sweep taken over the last period, rewritten by the tracker */
                arrest_sweep_timing_t tm;
                FUZZ_CHECK(arrest_motion_timing_revolution(&tm, cfg.dt_s, ARREST_R(0.0), 0,
                                                           (op & 0x40u) ? -1 : 1) == ARREST_OK);
                e = arrest_tracker_step_timed(&trk, &sw, &tm, v_f, obstacle, &res);
            } else {
                e = arrest_tracker_step(&trk, &sw, v_f, obstacle, &res);
            }
            sweep_in = 1;
            break;
        }
        case 3: { /* stuck RSSI: every bin the same value */
            int16_t r = rssi_of(fuzz_u8(&in));
            uint32_t k;
            arrest_sweep_init(&sw);
            for (k = 0; k < ARREST_SWEEP_BINS; k++) {
                FUZZ_CHECK(arrest_sweep_add_bin(&sw, (uint16_t)k, r) == ARREST_OK);
            }
            e = arrest_tracker_step(&trk, &sw, v_f, obstacle, &res);
            sweep_in = 1;
            break;
        }
        case 4: { /* external observation in range */
            arrest_real_t d = (arrest_real_t)fuzz_u16(&in) / ARREST_R(1000.0);
            arrest_real_t a =
                (arrest_real_t)fuzz_u16(&in) * ARREST_R(400.0 / 65536.0) - ARREST_R(200.0);
            e = arrest_tracker_step_obs(&trk, d, a, v_f, obstacle, &res);
            break;
        }
        case 5: { /* external observation: any floats */
            arrest_real_t d = (arrest_real_t)any_float(&in);
            arrest_real_t a = (arrest_real_t)any_float(&in);
            e = arrest_tracker_step_obs(&trk, d, a, v_f, obstacle, &res);
            break;
        }
        case 6: /* no observation */
            e = arrest_tracker_step(&trk, NULL, v_f, obstacle, &res);
            break;
        default: { /* the turn actually made differs from the command */
            arrest_real_t turn;
            if (op & 0x80u) {
                turn = (arrest_real_t)any_float(&in);
            } else {
                turn = (arrest_real_t)fuzz_u8(&in) * ARREST_R(1.5) - ARREST_R(190.0);
            }
            e = arrest_tracker_set_turn(&trk, turn);
            FUZZ_CHECK(e == (arrest_isfinite(turn) ? ARREST_OK : ARREST_ERR_NONFINITE));
            continue;
        }
        }
        if (!arrest_isfinite(v_f) || v_f > ARREST_R(ARREST_V_LIMIT_MPS) ||
            v_f < ARREST_R(-ARREST_V_LIMIT_MPS) ||
            (cfg.v_f_limit_x > ARREST_R(0.0) && (v_f > cfg.v_f_limit_x * cfg.v_f_max_mps ||
                                                v_f < -cfg.v_f_limit_x * cfg.v_f_max_mps))) {
            /* not a speed (B2, fixed: a 3e38 m/s speed used to overflow the state to -inf) */
            FUZZ_CHECK(e == (arrest_isfinite(v_f) ? ARREST_ERR_RANGE : ARREST_ERR_NONFINITE));
            FUZZ_CHECK(res.v_f_cmd_mps == ARREST_R(0.0));
            FUZZ_CHECK(memcmp(&before, &trk, sizeof(trk)) == 0); /* state unchanged */
        } else {
            FUZZ_CHECK(e == ARREST_OK);
            check_result(&trk, &res, sweep_in);
        }
        check_state(&trk);
    }
    return 0;
}
