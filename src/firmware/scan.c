/*
 * RSSI scan sequencing: stepping the antenna through the bins, alternating directions.
 */
#include "arrest/scan.h"

#include <string.h>

#define SCAN_MAX_DURATION_MS 600000u
#define SCAN_MAX_STEP_HZ 10000u

arrest_err_t arrest_scan_init(arrest_scan_t *scan, const arrest_scan_config_t *cfg,
                              arrest_antenna_t *ant)
{
    static const arrest_scan_config_t def = ARREST_SCAN_CONFIG_INIT;
    if (scan == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(scan, 0, sizeof(*scan));
    if (ant == NULL || ant->plat == NULL ||
        arrest_platform_missing(ant->plat, ARREST_PLAT_CLOCK | ARREST_PLAT_STEPPER) != 0u) {
        return ARREST_ERR_NULL;
    }
    if (cfg == NULL) {
        cfg = &def;
    }
    if (cfg->duration_ms == 0u || cfg->duration_ms > SCAN_MAX_DURATION_MS ||
        cfg->max_step_hz > SCAN_MAX_STEP_HZ || cfg->ramp_start_hz > SCAN_MAX_STEP_HZ ||
        (cfg->first_dir != ARREST_DIR_CCW && cfg->first_dir != ARREST_DIR_CW)) {
        return ARREST_ERR_PARAM;
    }
    scan->cfg = *cfg;
    scan->ant = ant;
    scan->state = (uint8_t)ARREST_SCAN_IDLE;
    return ARREST_OK;
}

static uint32_t now_ms(const arrest_scan_t *s)
{
    return s->ant->plat->clock_ms(s->ant->plat->user);
}

arrest_err_t arrest_scan_start(arrest_scan_t *scan, arrest_sweep_t *sweep, arrest_msg_t *start)
{
    if (start != NULL) {
        memset(start, 0, sizeof(*start));
    }
    if (scan == NULL || scan->ant == NULL || sweep == NULL) {
        return ARREST_ERR_NULL;
    }
    if (scan->state == (uint8_t)ARREST_SCAN_RUNNING) {
        return ARREST_ERR_STATE;
    }
    (void)arrest_sweep_init(sweep);
    scan->sweep = sweep;
    scan->dir = (int8_t)arrest_antenna_next_dir(scan->ant, scan->cfg.first_dir);
    scan->slot = 0;
    scan->records = 0;
    scan->rejected = 0;
    scan->sweep_id++;
    if (scan->sweep_id == 0u) {
        scan->sweep_id = 1; /* 0 marks untagged records */
    }
    scan->timed = 0;
    scan->outside = 0;
    scan->skipped = 0;
    scan->run = 0; /* the motor stands: the first step starts from rest */
    memset(scan->skip, 0, sizeof(scan->skip));
    scan->start_bin = scan->ant->bin;
    scan->t0_ms = now_ms(scan);
    scan->t_step_ms = scan->t0_ms;
    scan->state = (uint8_t)ARREST_SCAN_RUNNING;
    if (start != NULL) {
        start->id = (uint8_t)ARREST_MSG_SWEEP_START;
        start->u.sweep_start.sweep_id = scan->sweep_id;
        start->u.sweep_start.duration_ms =
            (uint16_t)(scan->cfg.duration_ms > 0xFFFFu ? 0xFFFFu : scan->cfg.duration_ms);
        start->u.sweep_start.steps = (uint16_t)ARREST_SWEEP_BINS;
        start->u.sweep_start.dir = scan->dir;
    }
    return ARREST_OK;
}

/* floor(sqrt(x)), integers only (no floating point in the stepping path). */
static uint32_t isqrt32(uint32_t x)
{
    uint32_t r = 0;
    uint32_t bit = 1u << 30;
    while (bit > x) {
        bit >>= 2;
    }
    while (bit != 0u) {
        if (x >= r + bit) {
            x -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    return r;
}

/* The shortest interval before the next step, ms, under the ramp: the trapezoid's rate
 * min(max, sqrt(v0^2 + 2 a j), sqrt(v0^2 + 2 a d)) with j the steps of this run from rest and d
 * the steps after this one before the motor may stop (the end of the revolution when the
 * schedule's own rate is above v0, else the backlog), rounded up to whole ms (never sooner). */
static uint32_t ramp_interval_ms(const arrest_scan_t *scan, uint32_t due)
{
    const arrest_scan_config_t *c = &scan->cfg;
    uint32_t v0 = c->ramp_start_hz;
    uint32_t d = (uint32_t)ARREST_SWEEP_BINS - 1u - scan->slot;
    uint32_t m = scan->run;
    uint32_t v;
    if ((uint32_t)ARREST_SWEEP_BINS * 1000u / c->duration_ms <= v0 && due - scan->slot - 1u < d) {
        d = due - scan->slot - 1u; /* the schedule is within the start-stop rate */
    }
    if (d < m) {
        m = d;
    }
    /* v0 <= 10000, 2 a m <= 2 * 65535 * 1024: the sum fits 32 bits */
    v = isqrt32(v0 * v0 + 2u * (uint32_t)c->ramp_accel * m);
    if (v > c->max_step_hz) {
        v = c->max_step_hz;
    }
    return (1000u + v - 1u) / v;
}

/* Steps this poll may make: all that are due without a rate limit; with one, a single step once
 * 1 / max_step_hz has passed since the last (steps within one poll would come microseconds apart,
 * which no rate allows), or the ramp's interval with a ramp. */
static uint32_t steps_allowed(const arrest_scan_t *scan, uint32_t now, uint32_t due)
{
    uint32_t since;
    if (scan->cfg.max_step_hz == 0u) {
        return due - scan->slot;
    }
    since = now - scan->t_step_ms;
    if (since > 1000u) {
        since = 1000u;
    }
    if (scan->cfg.ramp_start_hz > 0u && scan->cfg.ramp_accel > 0u) {
        return (scan->run == 0u || since >= ramp_interval_ms(scan, due)) ? 1u : 0u;
    }
    return (since * scan->cfg.max_step_hz >= 1000u) ? 1u : 0u;
}

/* The bin of step count k of this revolution. */
static uint16_t bin_of_step(const arrest_scan_t *scan, uint32_t k)
{
    k %= (uint32_t)ARREST_SWEEP_BINS;
    if (scan->dir == ARREST_DIR_CCW) {
        return (uint16_t)((scan->start_bin + k) % (uint32_t)ARREST_SWEEP_BINS);
    }
    return (uint16_t)((scan->start_bin + (uint32_t)ARREST_SWEEP_BINS - k) %
                      (uint32_t)ARREST_SWEEP_BINS);
}

/* Step k ended the antenna's dwell at bin_of_step(k). Catching up under the rate limit, a
 * dwell shorter than half a slot is no fair sample: the bin is marked missing and emptied. */
static void check_dwell(arrest_scan_t *scan, uint32_t k)
{
    uint32_t from = (k == 0u) ? 0u : scan->step_ms[k - 1u];
    uint32_t dwell = (uint32_t)scan->step_ms[k] - from;
    uint16_t b;
    if (2u * dwell * (uint32_t)ARREST_SWEEP_BINS >= scan->cfg.duration_ms) {
        return;
    }
    b = bin_of_step(scan, k);
    scan->skip[b / 8u] = (uint8_t)(scan->skip[b / 8u] | (1u << (b % 8u)));
    scan->skipped++;
    scan->skipped_total++;
    if (scan->sweep != NULL && scan->sweep->count[b] > 0u) {
        scan->sweep->n_samples -= scan->sweep->count[b];
        scan->sweep->n_valid--;
        scan->sweep->sum[b] = 0;
        scan->sweep->count[b] = 0;
    }
}

/* The slot the revolution should have reached at elapsed ms: floor(elapsed * N / T), all of them
 * once T has passed (elapsed < T <= 600000 and N <= 1024: no overflow) */
static uint32_t slot_due(const arrest_scan_t *scan, uint32_t elapsed)
{
    if (elapsed >= scan->cfg.duration_ms) {
        return ARREST_SWEEP_BINS;
    }
    return elapsed * (uint32_t)ARREST_SWEEP_BINS / scan->cfg.duration_ms;
}

/* n steps now, elapsed ms into the revolution: the run of the ramp, the motor, the angle history
 * and the dwell check of each slot passed */
static void make_steps(arrest_scan_t *scan, uint32_t now, uint32_t elapsed, uint32_t n)
{
    uint16_t e = (uint16_t)(elapsed > 0xFFFFu ? 0xFFFFu : elapsed);
    uint32_t since = now - scan->t_step_ms;
    uint32_t k;
    /* a step more than 1 / ramp_start_hz after the last starts a new run from rest */
    since = since > 1000u ? 1000u : since;
    scan->run = (uint16_t)((scan->run == 0u || since * scan->cfg.ramp_start_hz > 1000u)
                               ? 1u : scan->run + 1u);
    (void)arrest_antenna_step(scan->ant, scan->dir, n);
    for (k = scan->slot; k < scan->slot + n; k++) {
        scan->step_ms[k] = e;
        if (scan->cfg.max_step_hz > 0u) {
            check_dwell(scan, k);
        }
    }
    scan->slot = (uint16_t)(scan->slot + n);
    scan->t_step_ms = now;
}

arrest_err_t arrest_scan_poll(arrest_scan_t *scan)
{
    uint32_t now;
    uint32_t elapsed;
    uint32_t due;
    if (scan == NULL || scan->ant == NULL) {
        return ARREST_ERR_NULL;
    }
    if (scan->state != (uint8_t)ARREST_SCAN_RUNNING) {
        return ARREST_OK;
    }
    now = now_ms(scan);
    elapsed = (uint32_t)(now - scan->t0_ms);
    due = slot_due(scan, elapsed);
    if (due > scan->slot) {
        uint32_t n = steps_allowed(scan, now, due);
        if (n > 0u) {
            make_steps(scan, now, elapsed, n);
        }
    }
    if (scan->slot >= ARREST_SWEEP_BINS) {
        scan->state = (uint8_t)ARREST_SCAN_DONE;
        scan->revolutions++;
        return 1;
    }
    return ARREST_OK;
}

static arrest_err_t add_at(arrest_scan_t *scan, uint16_t bin, int16_t rssi_dbm)
{
    arrest_err_t err;
    if (bin < ARREST_SWEEP_BINS && (scan->skip[bin / 8u] & (1u << (bin % 8u))) != 0u) {
        scan->rejected++;
        return ARREST_ERR_RANGE; /* passed without its dwell: missing */
    }
    err = arrest_sweep_add_bin(scan->sweep, bin, rssi_dbm);
    if (err == ARREST_OK) {
        scan->records++;
    } else {
        scan->rejected++;
    }
    return err;
}

/* A record that names its antenna step. */
static arrest_err_t add_at_index(arrest_scan_t *scan, const arrest_msg_rssi_t *rec)
{
    if (rec->index >= ARREST_SWEEP_BINS) {
        scan->rejected++;
        return ARREST_ERR_RANGE;
    }
    return add_at(scan, rec->index, rec->rssi_dbm);
}

arrest_err_t arrest_scan_rssi(arrest_scan_t *scan, int16_t rssi_dbm)
{
    if (scan == NULL || scan->ant == NULL) {
        return ARREST_ERR_NULL;
    }
    if (scan->state != (uint8_t)ARREST_SCAN_RUNNING) {
        scan->rejected++;
        return ARREST_ERR_STATE;
    }
    return add_at(scan, scan->ant->bin, rssi_dbm);
}

arrest_err_t arrest_scan_record(arrest_scan_t *scan, const arrest_msg_rssi_t *rec)
{
    if (scan == NULL || scan->ant == NULL || rec == NULL) {
        return ARREST_ERR_NULL;
    }
    if (scan->state != (uint8_t)ARREST_SCAN_RUNNING ||
        (rec->sweep_id != 0u && rec->sweep_id != scan->sweep_id)) {
        scan->rejected++;
        return ARREST_ERR_STATE;
    }
    if (rec->flags & ARREST_RSSI_INDEX_IS_STEP) {
        return add_at_index(scan, rec);
    }
    return add_at(scan, scan->ant->bin, rec->rssi_dbm);
}

arrest_err_t arrest_scan_bin_at(const arrest_scan_t *scan, uint32_t t_ms, uint16_t *bin)
{
    uint32_t rel;
    uint32_t lo = 0;
    uint32_t hi;
    if (bin != NULL) {
        *bin = 0;
    }
    if (scan == NULL || scan->ant == NULL || bin == NULL) {
        return ARREST_ERR_NULL;
    }
    if (scan->state == (uint8_t)ARREST_SCAN_IDLE || scan->cfg.duration_ms > 0xFFFFu) {
        return ARREST_ERR_STATE;
    }
    rel = t_ms - scan->t0_ms;
    if (rel >= 0x80000000u) {
        return ARREST_ERR_RANGE; /* before the revolution */
    }
    /* running: a time after now (within the clock's error) is the current bin */
    if (scan->state == (uint8_t)ARREST_SCAN_DONE && rel > scan->step_ms[ARREST_SWEEP_BINS - 1]) {
        return ARREST_ERR_RANGE; /* after the last step */
    }
    /* steps made at or before rel: step_ms[0..slot-1] is non-decreasing */
    hi = scan->slot;
    while (lo < hi) {
        uint32_t mid = (lo + hi) / 2u;
        if (scan->step_ms[mid] <= rel) {
            lo = mid + 1u;
        } else {
            hi = mid;
        }
    }
    *bin = bin_of_step(scan, lo);
    return ARREST_OK;
}

arrest_err_t arrest_scan_record_at(arrest_scan_t *scan, const arrest_msg_rssi_t *rec,
                                   uint32_t t_ms)
{
    uint16_t bin;
    arrest_err_t err;
    if (scan == NULL || scan->ant == NULL || rec == NULL) {
        return ARREST_ERR_NULL;
    }
    if (scan->state == (uint8_t)ARREST_SCAN_IDLE || scan->sweep == NULL ||
        (rec->sweep_id != 0u && rec->sweep_id != scan->sweep_id &&
         (uint16_t)(rec->sweep_id + 1u) != scan->sweep_id)) {
        scan->rejected++;
        return ARREST_ERR_STATE;
    }
    if (rec->flags & ARREST_RSSI_INDEX_IS_STEP) {
        return add_at_index(scan, rec);
    }
    err = arrest_scan_bin_at(scan, t_ms, &bin);
    if (err != ARREST_OK) {
        scan->rejected++;
        if (err == ARREST_ERR_RANGE) {
            scan->outside++;
        }
        return err;
    }
    err = add_at(scan, bin, rec->rssi_dbm);
    if (err == ARREST_OK) {
        scan->timed++;
    }
    return err;
}

arrest_err_t arrest_scan_abort(arrest_scan_t *scan, arrest_msg_t *stop)
{
    if (stop != NULL) {
        memset(stop, 0, sizeof(*stop));
    }
    if (scan == NULL) {
        return ARREST_ERR_NULL;
    }
    if (scan->state != (uint8_t)ARREST_SCAN_RUNNING) {
        return ARREST_ERR_STATE;
    }
    scan->state = (uint8_t)ARREST_SCAN_IDLE;
    if (stop != NULL) {
        stop->id = (uint8_t)ARREST_MSG_SWEEP_STOP;
        stop->u.sweep_stop.sweep_id = scan->sweep_id;
        stop->u.sweep_stop.reason = ARREST_SWEEP_STOP_ABORT;
    }
    return ARREST_OK;
}

arrest_err_t arrest_scan_stop_msg(const arrest_scan_t *scan, arrest_msg_t *stop)
{
    if (stop == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(stop, 0, sizeof(*stop));
    if (scan == NULL) {
        return ARREST_ERR_NULL;
    }
    stop->id = (uint8_t)ARREST_MSG_SWEEP_STOP;
    stop->u.sweep_stop.sweep_id = scan->sweep_id;
    stop->u.sweep_stop.reason = ARREST_SWEEP_STOP_DONE;
    return ARREST_OK;
}
