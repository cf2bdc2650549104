/*
 * Offset and drift of the radio MCU's clock against the controller's: interval intersection of
 * probe round trips under a drift bound (arrest/clock.h). Bounds are kept in microseconds.
 */
#include "arrest/clock.h"

#include <string.h>

#define CLOCK_MAX_DRIFT_PPM 10000u
#define CLOCK_MAX_RTT_LIMIT 60000u
#define CLOCK_MAX_AGE_LIMIT 3600000u

/* Unsigned difference to signed without implementation-defined conversions. */
static int32_t s32(uint32_t u)
{
    if (u < 0x80000000u) {
        return (int32_t)u;
    }
    return (int32_t)(u - 0x80000000u) - (int32_t)0x7FFFFFFF - 1;
}

static int32_t clamp32(int64_t v)
{
    if (v > INT32_MAX) {
        return INT32_MAX;
    }
    if (v < INT32_MIN) {
        return INT32_MIN;
    }
    return (int32_t)v;
}

/* floor(a / b) and ceil(a / b) for b > 0. */
static int64_t floor_div(int64_t a, int64_t b)
{
    return (a >= 0) ? a / b : -((-a + b - 1) / b);
}

static int64_t ceil_div(int64_t a, int64_t b)
{
    return -floor_div(-a, b);
}

/* Drift widening over span ms, us, rounded up: drift_ppm * 1e-6 * span ms. */
static int64_t widen_us(const arrest_clock_t *clk, uint32_t span)
{
    return ((int64_t)span * (int64_t)clk->cfg.drift_ppm + 999) / 1000;
}

arrest_err_t arrest_clock_init(arrest_clock_t *clk, const arrest_clock_config_t *cfg)
{
    static const arrest_clock_config_t def = ARREST_CLOCK_CONFIG_INIT;
    if (clk == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(clk, 0, sizeof(*clk));
    if (cfg == NULL) {
        cfg = &def;
    }
    if (cfg->drift_ppm > CLOCK_MAX_DRIFT_PPM || cfg->max_rtt_ms == 0u ||
        cfg->max_rtt_ms > CLOCK_MAX_RTT_LIMIT || cfg->max_age_ms == 0u ||
        cfg->max_age_ms > CLOCK_MAX_AGE_LIMIT) {
        return ARREST_ERR_PARAM;
    }
    clk->cfg = *cfg;
    return ARREST_OK;
}

arrest_err_t arrest_clock_probe(arrest_clock_t *clk, uint32_t now_ms, arrest_msg_t *msg)
{
    if (clk == NULL || msg == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(msg, 0, sizeof(*msg));
    msg->id = (uint8_t)ARREST_MSG_TIME_REQ;
    msg->u.time_req.seq = clk->seq++;
    msg->u.time_req.t_ctrl_ms = now_ms;
    clk->stats.probes++;
    return ARREST_OK;
}

static void restart(arrest_clock_t *clk, int64_t lo, int64_t hi, uint32_t now_ms)
{
    clk->cur.lo_us = lo;
    clk->cur.hi_us = hi;
    clk->cur.t_ms = now_ms;
    clk->anchor = clk->cur;
    clk->drift_known = 0;
    clk->drift_ppm_est = 0;
    clk->drift_ppm_err = 0;
    clk->valid = 1;
}

/* Drift from the interval centres at the anchor and now: est +- err, ppm. */
static void update_drift(arrest_clock_t *clk)
{
    uint32_t base = clk->cur.t_ms - clk->anchor.t_ms;
    int64_t dsum;
    int64_t width;
    if (base < ARREST_CLOCK_DRIFT_BASE_MS) {
        return;
    }
    dsum = (clk->cur.lo_us + clk->cur.hi_us) - (clk->anchor.lo_us + clk->anchor.hi_us);
    width = (clk->cur.hi_us - clk->cur.lo_us) + (clk->anchor.hi_us - clk->anchor.lo_us);
    /* centre difference dsum / 2 us over base ms, in ppm (1 us / 1 ms = 1000 ppm); bound: half
     * the summed widths over the baseline */
    clk->drift_ppm_est = clamp32(dsum * 500 / (int64_t)base);
    clk->drift_ppm_err = (uint32_t)clamp32(ceil_div(width * 500, (int64_t)base));
    clk->drift_known = 1;
}

arrest_err_t arrest_clock_answer(arrest_clock_t *clk, const arrest_msg_time_resp_t *resp,
                                 uint32_t now_ms)
{
    uint32_t rtt;
    int64_t lo;
    int64_t hi;
    if (clk == NULL || resp == NULL) {
        return ARREST_ERR_NULL;
    }
    rtt = now_ms - resp->t_ctrl_ms;
    if (rtt >= 0x80000000u || rtt > clk->cfg.max_rtt_ms) {
        clk->stats.ignored++;
        return ARREST_ERR_RANGE;
    }
    /* t_r - t_a - 1 < theta < t_r - t_c + 1 (ms) */
    lo = ((int64_t)s32(resp->t_radio_ms - now_ms) - 1) * 1000;
    hi = ((int64_t)s32(resp->t_radio_ms - resp->t_ctrl_ms) + 1) * 1000;
    clk->stats.answers++;
    if (clk->valid) {
        uint32_t age = now_ms - clk->cur.t_ms;
        if (age < CLOCK_MAX_AGE_LIMIT) {
            int64_t w = widen_us(clk, age);
            int64_t n_lo = (lo > clk->cur.lo_us - w) ? lo : clk->cur.lo_us - w;
            int64_t n_hi = (hi < clk->cur.hi_us + w) ? hi : clk->cur.hi_us + w;
            if (n_lo < n_hi) {
                clk->cur.lo_us = n_lo;
                clk->cur.hi_us = n_hi;
                clk->cur.t_ms = now_ms;
                update_drift(clk);
                return ARREST_OK;
            }
            clk->stats.resets++; /* no offset fits both: a clock jumped */
        }
    }
    restart(clk, lo, hi, now_ms);
    return ARREST_OK;
}

/* 1 when there is an estimate not older than max_age_ms; its age in *age. */
static int usable(const arrest_clock_t *clk, uint32_t now_ms, uint32_t *age)
{
    *age = now_ms - clk->cur.t_ms;
    return clk->valid && *age <= clk->cfg.max_age_ms;
}

arrest_err_t arrest_clock_offset(const arrest_clock_t *clk, uint32_t now_ms, int32_t *lo_ms,
                                 int32_t *hi_ms)
{
    uint32_t age;
    int64_t w;
    if (clk == NULL || lo_ms == NULL || hi_ms == NULL) {
        return ARREST_ERR_NULL;
    }
    if (!usable(clk, now_ms, &age)) {
        return ARREST_ERR_STATE;
    }
    w = widen_us(clk, age);
    *lo_ms = clamp32(floor_div(clk->cur.lo_us - w, 1000));
    *hi_ms = clamp32(ceil_div(clk->cur.hi_us + w, 1000));
    return ARREST_OK;
}

/* Radio reading t_r (the radio clock in [t_r, t_r + 1) ms) under offset bounds (lo, hi) us: the
 * controller instant lies in (t_r - hi, t_r + 1 ms - lo). Its centre, rounded down to a ms, in
 * *t; *err such that the instant is within *t +- *err ms. */
static void local_of(uint32_t t_r, int64_t lo, int64_t hi, uint32_t *t, uint32_t *err)
{
    int64_t a = -hi;        /* relative to t_r, us */
    int64_t b = 1000 - lo;
    int64_t c = floor_div(a + b, 2000); /* ms */
    int64_t e1 = ceil_div(c * 1000 - a, 1000);
    int64_t e2 = ceil_div(b - c * 1000, 1000);
    *t = t_r + (uint32_t)clamp32(c);
    *err = (uint32_t)clamp32(e1 > e2 ? e1 : e2);
}

arrest_err_t arrest_clock_to_local(const arrest_clock_t *clk, uint32_t t_radio_ms,
                                   uint32_t now_ms, uint32_t *t_ms, uint32_t *err_ms)
{
    uint32_t age;
    uint32_t t0;
    uint32_t e0;
    uint32_t span;
    uint32_t dist;
    int64_t w;
    if (clk == NULL || t_ms == NULL) {
        return ARREST_ERR_NULL;
    }
    if (!usable(clk, now_ms, &age)) {
        return ARREST_ERR_STATE;
    }
    /* the widening is for the distance between t_ref and the reading's instant (or now, if
     * larger): bound that distance from the unwidened interval first */
    local_of(t_radio_ms, clk->cur.lo_us, clk->cur.hi_us, &t0, &e0);
    dist = t0 - clk->cur.t_ms;
    if (dist >= 0x80000000u) {
        dist = 0u - dist;
    }
    span = (dist + e0 > age) ? dist + e0 : age;
    if (span > CLOCK_MAX_AGE_LIMIT) {
        return ARREST_ERR_STATE;
    }
    w = widen_us(clk, span + 1u);
    w = widen_us(clk, span + 1u + (uint32_t)(w / 1000) + 1u);
    local_of(t_radio_ms, clk->cur.lo_us - w, clk->cur.hi_us + w, t_ms, &e0);
    if (err_ms != NULL) {
        *err_ms = e0;
    }
    return ARREST_OK;
}
