/*
 * The software-in-the-loop fault tests (sil_faults.h). Each brings the closed loop (seed `seed`,
 * the study's settings) to steady following, injects one fault and checks the controller's
 * answer on what the world sees: the motor duties at the L298N, the steps at the EasyDriver,
 * the decisions' sweeps. Where a safety mechanism is under test, the same fault is run once more
 * without it, to show that the check can fail.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sil_faults.h"

/* Decisions made before a fault: steady following. */
#define WARMUP 10u

typedef struct {
    sil_rig_t g;
    emu_setup_t leader;
    synth_config_t chan;
    synth_pattern_t spat;
} fx_t;

static int fx_init(fx_t *f, const sil_params_t *p, uint64_t seed, int log)
{
    memset(&f->leader, 0, sizeof(f->leader));
    f->leader.init_dist_m = 3.0;
    f->leader.leader_speed_min_frac = 0.5;
    f->leader.leader_turn_prob = 0.3;
    f->leader.leader_max_turn_deg = 90.0;
    f->leader.leader_reverse_prob = 0.05;
    if (synth_pattern_model(&f->spat) != 0) {
        return -1;
    }
    f->g.log = log ? stderr : NULL;
    simflash_erase(&f->g.flash); /* erased */
    if (sil_rig_init(&f->g, p, seed, &f->leader, &f->chan, &f->spat) != 0) {
        synth_pattern_free(&f->spat);
        return -1;
    }
    return 0;
}

static void fx_free(fx_t *f)
{
    synth_pattern_free(&f->spat);
}

/* Run to the next forward pulse after the warm-up (motors on in the translation phase). */
static int to_translation(sil_rig_t *g)
{
    uint32_t t_end = g->t_ms + 120000u;
    sil_rig_run(g, WARMUP, 120000u);
    while (g->t_ms < t_end) {
        sil_rig_tick(g);
        if (g->ctl.cycle.phase == ARREST_CYCLE_TRANSLATE && !sil_rig_motors_off(g) &&
            g->ctl.cycle.t_motor_ms + 50u < g->t_ms - g->boot_ms) {
            return 0;
        }
    }
    return -1;
}

/* Run to the middle of a scan after the warm-up. */
static int to_mid_scan(sil_rig_t *g, uint16_t slot)
{
    uint32_t t_end = g->t_ms + 120000u;
    sil_rig_run(g, WARMUP, 120000u);
    while (g->t_ms < t_end) {
        sil_rig_tick(g);
        if (g->ctl.cycle.phase == ARREST_CYCLE_SCAN && g->ctl.cycle.scan.slot == slot) {
            return 0;
        }
    }
    return -1;
}

/* Ticks until the motors are off; returns the time they went off (0: not within max_ms). */
static uint32_t until_off(sil_rig_t *g, uint32_t max_ms)
{
    uint32_t t_end = g->t_ms + max_ms;
    while (g->t_ms < t_end) {
        sil_rig_tick(g);
        if (sil_rig_motors_off(g)) {
            return g->t_ms;
        }
    }
    return 0;
}

/* ---------------------------------------------------------------- link cut */

/* The serial line goes dead during a forward pulse: duty 0 within 300 ms; nothing moves while
 * it stays dead (5 s); once it is back, decisions with full sweeps resume within 2 periods. */
static int fault_link_cut(const sil_params_t *p, uint64_t seed, int log)
{
    fx_t *f = calloc(1, sizeof(*f));
    sil_rig_t *g;
    uint32_t t_cut;
    uint32_t t_off;
    uint32_t d0;
    uint32_t heard;
    int moved;
    int ok;
    if (f == NULL || fx_init(f, p, seed, log) != 0) {
        free(f);
        return 1;
    }
    g = &f->g;
    ok = to_translation(g) == 0;
    t_cut = g->t_ms;
    g->line_cut = 1;
    t_off = until_off(g, 2000u);
    ok = ok && t_off != 0u && t_off - t_cut <= 300u;
    sil_rig_run(g, UINT32_MAX, 5000u);
    moved = g->st.motors_last_on_ms > t_off;
    ok = ok && !moved && g->ctl.cycle.link_stops >= 1u;
    g->line_cut = 0;
    d0 = g->st.decisions;
    sil_rig_run(g, d0 + 2u, 30000u);
    ok = ok && g->st.decisions == d0 + 2u && g->st.n_valid[d0 + 1u] >= ARREST_SWEEP_BINS / 2u;
    /* the frames the controller dropped while the line was dead, in its STATUS reports */
    heard = g->radio.ctl_counter[ARREST_CTR_LINK_TX_DROPPED];
    ok = ok && heard >= 1u && heard <= g->ctl.link.stats.tx_dropped;
    printf("{\"fault\": \"link-cut\", \"seed\": %llu, \"cut_at_ms\": %u, \"motors_off_after_ms\": "
           "%u, \"limit_ms\": 300, \"link_stops\": %u, \"moved_while_cut\": %s, "
           "\"samples_2nd_period_after\": %u, \"link_tx_dropped_in_status\": %u, \"passed\": %s}\n",
           (unsigned long long)seed, (unsigned)t_cut, (unsigned)(t_off - t_cut),
           (unsigned)g->ctl.cycle.link_stops, moved ? "true" : "false",
           (unsigned)(g->st.decisions >= d0 + 2u ? g->st.n_valid[d0 + 1u] : 0u),
           (unsigned)heard, ok ? "true" : "false");
    fx_free(f);
    free(f);
    return ok ? 0 : 1;
}

/* ---------------------------------------------------------------- main loop hang */

/* The main loop hangs during a forward pulse (the PWM hardware keeps its duty): the watchdog
 * resets the MCU, which stops the motors, within its timeout; the controller comes up again and
 * decides again. Without the watchdog the motors still run 2 s later (the check can fail). */
static int hang_once(const sil_params_t *p, uint64_t seed, int log, uint32_t *off_after,
                     int *recovered)
{
    fx_t *f = calloc(1, sizeof(*f));
    sil_rig_t *g;
    uint32_t t_hang;
    uint32_t t_off;
    uint32_t d0;
    int ok;
    if (f == NULL || fx_init(f, p, seed, log) != 0) {
        free(f);
        return -1;
    }
    g = &f->g;
    ok = to_translation(g) == 0;
    t_hang = g->t_ms;
    g->hung = 1;
    t_off = until_off(g, 2000u);
    *off_after = t_off != 0u ? t_off - t_hang : UINT32_MAX;
    d0 = g->st.decisions;
    sil_rig_run(g, d0 + 2u, 30000u);
    *recovered = g->st.wdt_resets == 1u && g->st.decisions == d0 + 2u &&
                 g->st.n_valid[d0 + 1u] >= ARREST_SWEEP_BINS / 2u;
    fx_free(f);
    free(f);
    return ok ? 0 : -1;
}

static int fault_hang(const sil_params_t *p, uint64_t seed, int log)
{
    sil_params_t q = *p;
    uint32_t off = 0;
    uint32_t off_nowdt = 0;
    int rec = 0;
    int rec_nowdt = 0;
    int ok = hang_once(p, seed, log, &off, &rec) == 0 && off <= p->watchdog_ms + 1u && rec;
    q.watchdog_ms = 0;
    ok = ok && hang_once(&q, seed, log, &off_nowdt, &rec_nowdt) == 0 && off_nowdt == UINT32_MAX;
    printf("{\"fault\": \"hang\", \"seed\": %llu, \"watchdog_ms\": %u, "
           "\"motors_off_after_ms\": %u, "
           "\"rebooted_and_deciding\": %s, \"without_watchdog_motors_off_within_2s\": %s, "
           "\"passed\": %s}\n",
           (unsigned long long)seed, (unsigned)p->watchdog_ms, (unsigned)off,
           rec ? "true" : "false", off_nowdt != UINT32_MAX ? "true" : "false",
           ok ? "true" : "false");
    return ok ? 0 : 1;
}

/* ---------------------------------------------------------------- radio reset */

/* The radio MCU resets in the middle of a scan (its clock starts again from another origin, its
 * link from sequence 0, its queue empty): within 2 periods a decision again has a full sweep,
 * binned by reception time. */
static int fault_radio_reset(const sil_params_t *p, uint64_t seed, int log)
{
    fx_t *f = calloc(1, sizeof(*f));
    sil_rig_t *g;
    uint32_t d0;
    uint32_t n_after[2] = { 0, 0 };
    uint32_t timed = 0;
    uint32_t normal;
    int ok;
    if (f == NULL || fx_init(f, p, seed, log) != 0) {
        free(f);
        return 1;
    }
    g = &f->g;
    ok = to_mid_scan(g, ARREST_SWEEP_BINS / 2u) == 0;
    normal = g->st.n_valid[g->st.decisions - 1u];
    sil_radio_reset(&g->radio, 5000u);
    d0 = g->st.decisions;
    while (g->st.decisions < d0 + 2u && g->t_ms < 200000u) {
        uint32_t d = g->st.decisions;
        sil_rig_tick(g);
        if (g->st.decisions != d) {
            n_after[d - d0] = g->st.n_valid[d];
            timed = g->ctl.cycle.scan.timed;
        }
    }
    /* the 2nd decision after the reset: at least 80 % of the sweep before it, all timed */
    ok = ok && g->st.decisions == d0 + 2u && 5u * n_after[1] >= 4u * normal &&
         timed >= n_after[1] && g->ctl.radio_restarts == 1u && g->ctl.cycle.clock.valid;
    printf("{\"fault\": \"radio-reset\", \"seed\": %llu, \"samples_before\": %u, "
           "\"samples_1st_after\": %u, \"samples_2nd_after\": %u, \"timed_2nd_after\": %u, "
           "\"radio_restarts_seen\": %u, \"passed\": %s}\n",
           (unsigned long long)seed, (unsigned)normal, (unsigned)n_after[0],
           (unsigned)n_after[1], (unsigned)timed, (unsigned)g->ctl.radio_restarts,
           ok ? "true" : "false");
    fx_free(f);
    free(f);
    return ok ? 0 : 1;
}

/* ---------------------------------------------------------------- late stepper */

/* The loop stalls 200 ms in the middle of a revolution (below the watchdog's timeout): no burst
 * of steps (one per millisecond at most, none closer than the step-rate limit allows), the bins
 * passed late are marked missing and empty in the decided sweep. Without the limit the steps
 * due go out in one burst (the check can fail). */
static int late_once(const sil_params_t *p, uint64_t seed, int log, uint32_t max_hz,
                     uint32_t *burst, uint32_t *gap, uint32_t *skipped, int *empty_ok,
                     int *reported_ok)
{
    fx_t *f = calloc(1, sizeof(*f));
    sil_rig_t *g;
    uint32_t d0;
    uint32_t k;
    int ok;
    if (f == NULL || fx_init(f, p, seed, log) != 0) {
        free(f);
        return -1;
    }
    g = &f->g;
    g->set.cycle.max_step_hz = max_hz;
    g->ctl.cycle.scan.cfg.max_step_hz = max_hz;
    ok = to_mid_scan(g, ARREST_SWEEP_BINS / 4u) == 0;
    g->st.max_steps_ms = 0;
    g->st.min_step_gap_ms = UINT32_MAX;
    g->hung = 1;
    sil_rig_run(g, UINT32_MAX, 200u);
    g->hung = 0;
    d0 = g->st.decisions;
    sil_rig_run(g, d0 + 1u, 10000u);
    *burst = g->st.max_steps_ms;
    *gap = g->st.min_step_gap_ms;
    *skipped = g->ctl.cycle.scan.skipped;
    *empty_ok = 1;
    for (k = 0; k < ARREST_SWEEP_BINS; k++) {
        if (((g->ctl.cycle.scan.skip[k / 8u] >> (k % 8u)) & 1u) && g->ctl.cycle.sweep.count[k]) {
            *empty_ok = 0;
        }
    }
    ok = ok && g->st.decisions == d0 + 1u && g->st.wdt_resets == 0u;
    /* the missing bins reach the radio MCU in the controller's STATUS counter reports (one
     * counter every 100 ms: the whole set within ~1.2 s) */
    sil_rig_run(g, UINT32_MAX, 2000u);
    *reported_ok = (g->radio.ctl_counter_seen >> ARREST_CTR_BINS_MISSING) & 1u &&
                   g->radio.ctl_counter[ARREST_CTR_BINS_MISSING] ==
                       g->ctl.cycle.scan.skipped_total &&
                   g->ctl.cycle.scan.skipped_total >= *skipped;
    fx_free(f);
    free(f);
    return ok ? 0 : -1;
}

static int fault_late_stepper(const sil_params_t *p, uint64_t seed, int log)
{
    sil_params_t q = *p;
    uint32_t burst = 0, gap = 0, skipped = 0, burst0 = 0, gap0 = 0, skipped0 = 0;
    uint32_t burst1 = 0, gap1 = 0, skipped1 = 0;
    int empty = 0, empty0 = 0, empty1 = 0;
    int rep = 0, rep0 = 0, rep1 = 0;
    int ok;
    /* the prototype's 2 s revolution (10 ms per step): the limit lets the scan catch up, the
     * bins it passes in under half a slot are missing */
    q.scan_ms = 2000u;
    q.rotate_ms = 2000u;
    q.translate_ms = 2000u;
    ok = late_once(&q, seed, log, 400u, &burst, &gap, &skipped, &empty, &rep) == 0 &&
         burst == 1u && gap >= 1000u / 400u && skipped >= 10u && empty && rep;
    ok = late_once(&q, seed, log, 0u, &burst0, &gap0, &skipped0, &empty0, &rep0) == 0 &&
         burst0 > 1u && ok;
    /* the study's 600 ms revolution (3 ms per step, 333 steps/s): 400 steps/s cannot catch up
     * at 1 ms polls, the revolution ends late instead, still without a burst */
    ok = late_once(p, seed, log, 400u, &burst1, &gap1, &skipped1, &empty1, &rep1) == 0 &&
         burst1 == 1u && gap1 >= 1000u / 400u && empty1 && rep1 && ok;
    printf("{\"fault\": \"late-stepper\", \"seed\": %llu, \"late_ms\": 200, \"max_step_hz\": 400, "
           "\"scan_2000ms\": {\"max_steps_per_ms\": %u, \"min_step_gap_ms\": %u, "
           "\"bins_missing\": %u, \"missing_bins_empty\": %s, \"in_status\": %s, "
           "\"without_limit_max_steps_per_ms\": %u}, \"scan_%ums\": {\"max_steps_per_ms\": %u, "
           "\"min_step_gap_ms\": %u, \"bins_missing\": %u, \"in_status\": %s}, "
           "\"passed\": %s}\n",
           (unsigned long long)seed, (unsigned)burst, (unsigned)gap, (unsigned)skipped,
           empty ? "true" : "false", rep ? "true" : "false", (unsigned)burst0,
           (unsigned)p->scan_ms, (unsigned)burst1, (unsigned)gap1, (unsigned)skipped1,
           rep1 ? "true" : "false", ok ? "true" : "false");
    return ok ? 0 : 1;
}

/* ---------------------------------------------------------------- stored configuration */

/* A valid record (stand-off 2 m, eta 2.2) is used at boot; after one byte of each slot is
 * corrupted, the next boot runs on the compiled-in defaults (stand-off 1 m), says so once on the
 * log, and follows as before. */
static int fault_config(const sil_params_t *p, uint64_t seed, int log)
{
    fx_t *f = calloc(1, sizeof(*f));
    sil_rig_t *g;
    arrest_store_t st;
    uint32_t gen = 0;
    uint32_t d0;
    double used_standoff;
    arrest_err_t used_err;
    int ok;
    if (f == NULL || fx_init(f, p, seed, log) != 0) {
        free(f);
        return 1;
    }
    g = &f->g;
    (void)arrest_store_default(&st);
    st.standoff_m = ARREST_R(2.0);
    st.eta = ARREST_R(2.2);
    ok = arrest_store_save(&g->ctl.plat, &st, &gen) == ARREST_OK && gen == 1u;
    sil_rig_reset_controller(g);
    sil_rig_run(g, WARMUP, 60000u);
    used_err = g->ctl.store_err;
    used_standoff = (double)g->ctl.tracker.cfg.standoff_m;
    ok = ok && used_err == ARREST_OK && used_standoff == 2.0 && g->warnings == 0u;
    g->flash.mem[20] ^= 0x10u; /* inside the record's entries: slot 0 */
    g->flash.mem[ARREST_STORE_SLOT + 20] ^= 0x10u;
    sil_rig_reset_controller(g);
    d0 = g->st.decisions;
    sil_rig_run(g, d0 + 5u, 60000u);
    ok = ok && g->ctl.store_err == ARREST_ERR_CORRUPT && g->warnings == 1u &&
         (double)g->ctl.tracker.cfg.standoff_m == 1.0 && g->st.decisions == d0 + 5u &&
         g->st.n_valid[d0 + 4u] >= ARREST_SWEEP_BINS / 2u;
    printf("{\"fault\": \"config-corrupt\", \"seed\": %llu, \"valid_record\": {\"load\": "
           "\"%s\", \"standoff_m\": %.1f}, \"corrupted\": {\"load\": \"%s\", \"standoff_m\": "
           "%.1f, \"warnings\": %u, \"decisions_after\": %u}, \"passed\": %s}\n",
           (unsigned long long)seed, arrest_strerror(used_err), used_standoff,
           arrest_strerror(g->ctl.store_err), (double)g->ctl.tracker.cfg.standoff_m,
           (unsigned)g->warnings, (unsigned)(g->st.decisions - d0), ok ? "true" : "false");
    fx_free(f);
    free(f);
    return ok ? 0 : 1;
}

/* One CONFIG request through the link from the radio's side (where a host tool would sit); its
 * answer, or an answer with status 1 when none came within 2 s. */
static arrest_msg_config_t config_call(sil_rig_t *g, uint8_t op, uint8_t key, double value)
{
    arrest_msg_t m;
    uint32_t n0 = g->radio.config_answers;
    uint32_t t_end = g->t_ms + 2000u;
    memset(&m, 0, sizeof(m));
    m.id = ARREST_MSG_CONFIG;
    m.u.config.op = op;
    m.u.config.key = key;
    m.u.config.value_bits = arrest_store_value_bits(value);
    while (sil_radio_send(&g->radio, &m) != ARREST_OK && g->t_ms < t_end) {
        sil_rig_tick(g);
    }
    while (g->radio.config_answers == n0 && g->t_ms < t_end) {
        sil_rig_tick(g);
    }
    if (g->radio.config_answers == n0) {
        memset(&m.u.config, 0, sizeof(m.u.config));
        m.u.config.status = 1;
        return m.u.config;
    }
    return g->radio.config;
}

/* Stored configuration over the serial link while following: SET stand-off 2.5 m is saved
 * (generation 1), SET eta 9 is refused (out of range) and changes nothing, GET reads 2.5; after
 * a reset the controller runs with the stand-off 2.5 m. */
static int fault_config_link(const sil_params_t *p, uint64_t seed, int log)
{
    fx_t *f = calloc(1, sizeof(*f));
    sil_rig_t *g;
    arrest_msg_config_t a1, a2, a3;
    uint32_t d0;
    int ok;
    if (f == NULL || fx_init(f, p, seed, log) != 0) {
        free(f);
        return 1;
    }
    g = &f->g;
    sil_rig_run(g, WARMUP, 60000u);
    a1 = config_call(g, ARREST_CONFIG_SET, ARREST_KEY_STANDOFF_M, 2.5);
    a2 = config_call(g, ARREST_CONFIG_SET, ARREST_KEY_ETA, 9.0);
    a3 = config_call(g, ARREST_CONFIG_GET, ARREST_KEY_STANDOFF_M, 0.0);
    ok = a1.status == ARREST_OK && a1.generation == 1u &&
         arrest_store_bits_value(a1.value_bits) == 2.5 && a2.status == ARREST_ERR_RANGE &&
         a2.generation == 1u && arrest_store_bits_value(a2.value_bits) == 2.0 &&
         a3.status == ARREST_OK && arrest_store_bits_value(a3.value_bits) == 2.5;
    sil_rig_reset_controller(g);
    d0 = g->st.decisions;
    sil_rig_run(g, d0 + 3u, 60000u);
    ok = ok && g->ctl.store_gen == 1u && (double)g->ctl.tracker.cfg.standoff_m == 2.5 &&
         g->st.decisions == d0 + 3u;
    printf("{\"fault\": \"config-link\", \"seed\": %llu, \"set_standoff\": {\"status\": %d, "
           "\"generation\": %u}, \"set_eta_9\": {\"status\": %d, \"eta_now\": %.1f}, "
           "\"get_standoff\": %.2f, \"after_reset_standoff_m\": %.2f, \"passed\": %s}\n",
           (unsigned long long)seed, a1.status, (unsigned)a1.generation, a2.status,
           arrest_store_bits_value(a2.value_bits), arrest_store_bits_value(a3.value_bits),
           (double)g->ctl.tracker.cfg.standoff_m, ok ? "true" : "false");
    fx_free(f);
    free(f);
    return ok ? 0 : 1;
}

/* ---------------------------------------------------------------- lost steps */

/* The stepper misses 3 step pulses in the middle of a scan: the next pass of the index mark is
 * seen 3 bins off and the drift flag is set (before: sightings on position, no flag). */
static int fault_step_loss(const sil_params_t *p, uint64_t seed, int log)
{
    fx_t *f = calloc(1, sizeof(*f));
    sil_rig_t *g;
    uint32_t seen0, drifts0, d0;
    int flag_heard;
    int ok;
    if (f == NULL || fx_init(f, p, seed, log) != 0) {
        free(f);
        return 1;
    }
    g = &f->g;
    ok = to_mid_scan(g, ARREST_SWEEP_BINS / 4u) == 0;
    seen0 = g->ctl.antenna.index_seen;
    drifts0 = g->ctl.antenna.index_drifts;
    ok = ok && seen0 >= WARMUP && drifts0 == 0u && g->ctl.antenna.index_drift == 0u;
    g->world.slip = 3;
    d0 = g->st.decisions;
    sil_rig_run(g, d0 + 2u, 20000u);
    ok = ok && g->ctl.antenna.index_drift == 1u && g->ctl.antenna.index_drifts >= 1u &&
         (g->ctl.antenna.index_offset == 3 || g->ctl.antenna.index_offset == -3);
    /* the flag reaches the radio MCU in the controller's STATUS counter reports */
    sil_rig_run(g, UINT32_MAX, 2000u);
    flag_heard = ((g->radio.ctl_counter_seen >> ARREST_CTR_INDEX_DRIFT) & 1u) != 0u &&
                 g->radio.ctl_counter[ARREST_CTR_INDEX_DRIFT] == 1u &&
                 g->radio.ctl_counter[ARREST_CTR_INDEX_DRIFTS] >= 1u &&
                 g->radio.ctl_counter[ARREST_CTR_INDEX_DRIFTS] <= g->ctl.antenna.index_drifts;
    ok = ok && flag_heard;
    printf("{\"fault\": \"step-loss\", \"seed\": %llu, \"sightings_before\": %u, "
           "\"drifts_before\": %u, \"lost_steps\": 3, \"drift_flag\": %u, \"offset_bins\": %d, "
           "\"flag_in_status\": %s, \"passed\": %s}\n",
           (unsigned long long)seed, (unsigned)seen0, (unsigned)drifts0,
           (unsigned)g->ctl.antenna.index_drift, (int)g->ctl.antenna.index_offset,
           flag_heard ? "true" : "false", ok ? "true" : "false");
    fx_free(f);
    free(f);
    return ok ? 0 : 1;
}

int sil_fault_run(const char *name, const sil_params_t *p, uint64_t seed, int log)
{
    int all = strcmp(name, "all") == 0;
    int known = 0;
    int bad = 0;
    if (all || strcmp(name, "link-cut") == 0) {
        known = 1;
        bad |= fault_link_cut(p, seed, log);
    }
    if (all || strcmp(name, "hang") == 0) {
        known = 1;
        bad |= fault_hang(p, seed, log);
    }
    if (all || strcmp(name, "radio-reset") == 0) {
        known = 1;
        bad |= fault_radio_reset(p, seed, log);
    }
    if (all || strcmp(name, "late-stepper") == 0) {
        known = 1;
        bad |= fault_late_stepper(p, seed, log);
    }
    if (all || strcmp(name, "config-corrupt") == 0) {
        known = 1;
        bad |= fault_config(p, seed, log);
    }
    if (all || strcmp(name, "config-link") == 0) {
        known = 1;
        bad |= fault_config_link(p, seed, log);
    }
    if (all || strcmp(name, "step-loss") == 0) {
        known = 1;
        bad |= fault_step_loss(p, seed, log);
    }
    if (!known) {
        fprintf(stderr, "arrest-sil: unknown fault '%s' (link-cut, hang, radio-reset, "
                        "late-stepper, config-corrupt, config-link, step-loss, all)\n", name);
        return 2;
    }
    return bad;
}
