/*
 * TDoA ranging (Section IX-B): the REQ/RDY/GO exchange and the 18-degree ranging sweep.
 */
#include "arrest/ranging.h"

#include <string.h>

#include "../core/mathx.h"

#define HAVE_RF 0x01u
#define HAVE_US 0x02u
#define US_FIRST 0x04u /* the ultrasound was captured before the RF packet */

/* ---------------------------------------------------------------- exchange (radio MCU) */

static uint32_t plat_now(const arrest_platform_t *p)
{
    return p->clock_ms(p->user);
}

arrest_err_t arrest_ranging_exchange_init(arrest_ranging_exchange_t *x,
                                          const arrest_ranging_exchange_config_t *cfg,
                                          const arrest_platform_t *plat, arrest_proto_send_t send,
                                          void *send_user)
{
    static const arrest_ranging_exchange_config_t def = ARREST_RANGING_EXCHANGE_CONFIG_INIT;
    if (x == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(x, 0, sizeof(*x));
    if (send == NULL ||
        arrest_platform_missing(plat, ARREST_PLAT_CLOCK | ARREST_PLAT_RADIO_SEND |
                                          ARREST_PLAT_RADIO_CFG) != 0u) {
        return ARREST_ERR_NULL;
    }
    if (cfg == NULL) {
        cfg = &def;
    }
    if (cfg->rdy_timeout_ms == 0u || cfg->ping_timeout_ms == 0u) {
        return ARREST_ERR_PARAM;
    }
    /* the exchange is these fields, the rest zero (GCC builds it in place: 24 B of stack) */
    *x = (arrest_ranging_exchange_t){ .cfg = *cfg, .plat = plat, .send = send,
                                      .send_user = send_user,
                                      .state = (uint8_t)ARREST_XCHG_IDLE };
    return ARREST_OK;
}

static void send_pkt(arrest_ranging_exchange_t *x, uint8_t type)
{
    uint8_t pkt[ARREST_RANGE_PKT_LEN];
    pkt[0] = type;
    pkt[1] = x->session;
    /* a failed send is a lost packet: the RDY timeout retries it */
    (void)x->plat->radio_send(x->plat->user, pkt, sizeof(pkt));
}

static void finish(arrest_ranging_exchange_t *x, uint8_t status, uint32_t tdoa_us)
{
    x->result.status = status;
    x->result.tdoa_us = (status == ARREST_RANGE_OK) ? tdoa_us : 0u;
    x->state = (uint8_t)ARREST_XCHG_REPORT;
}

arrest_err_t arrest_ranging_exchange_handle(arrest_ranging_exchange_t *x, const arrest_msg_t *msg)
{
    if (x == NULL || x->plat == NULL || msg == NULL) {
        return ARREST_ERR_NULL;
    }
    if (msg->id == (uint8_t)ARREST_MSG_RADIO_CFG) {
        arrest_err_t err;
        if (msg->u.radio_cfg.channel < 11u || msg->u.radio_cfg.channel > 26u) {
            return ARREST_ERR_RANGE;
        }
        err = x->plat->radio_channel(x->plat->user, msg->u.radio_cfg.channel);
        if (err != ARREST_OK) {
            return err;
        }
        return x->plat->radio_power(x->plat->user, msg->u.radio_cfg.power_dbm);
    }
    if (msg->id != (uint8_t)ARREST_MSG_RANGE_REQ) {
        return ARREST_OK;
    }
    if (x->state != (uint8_t)ARREST_XCHG_IDLE) {
        arrest_msg_t busy;
        memset(&busy, 0, sizeof(busy));
        busy.id = (uint8_t)ARREST_MSG_RANGE_RESULT;
        busy.u.range_result.req_id = msg->u.range_req.req_id;
        busy.u.range_result.orientation = msg->u.range_req.orientation;
        busy.u.range_result.status = ARREST_RANGE_BUSY;
        (void)x->send(x->send_user, &busy); /* best effort: the controller times out anyway */
        return ARREST_OK;
    }
    memset(&x->result, 0, sizeof(x->result));
    x->result.req_id = msg->u.range_req.req_id;
    x->result.orientation = msg->u.range_req.orientation;
    x->budget_ms = msg->u.range_req.timeout_ms;
    if (x->budget_ms == 0u) {
        x->budget_ms = x->cfg.ping_timeout_ms;
    }
    x->session++;
    x->tries = 0;
    x->have = 0;
    x->t_ms = plat_now(x->plat);
    x->state = (uint8_t)ARREST_XCHG_WAIT_RDY;
    send_pkt(x, ARREST_RANGE_PKT_REQ);
    return ARREST_OK;
}

arrest_err_t arrest_ranging_exchange_radio(arrest_ranging_exchange_t *x, const uint8_t *pkt,
                                           size_t len)
{
    if (x == NULL || x->plat == NULL || (pkt == NULL && len > 0)) {
        return ARREST_ERR_NULL;
    }
    if (x->state != (uint8_t)ARREST_XCHG_WAIT_RDY || len != ARREST_RANGE_PKT_LEN ||
        pkt[0] != ARREST_RANGE_PKT_RDY || pkt[1] != x->session) {
        return ARREST_OK; /* not for us, or a late RDY of an earlier session */
    }
    /* step 5: arm the capture, then GO (the RangeMote answers GO with the RF packet and ping) */
    x->have = 0;
    x->t_ms = plat_now(x->plat);
    x->state = (uint8_t)ARREST_XCHG_WAIT_PING;
    send_pkt(x, ARREST_RANGE_PKT_GO);
    return ARREST_OK;
}

static void maybe_complete(arrest_ranging_exchange_t *x)
{
    uint32_t tdoa;
    if ((x->have & (HAVE_RF | HAVE_US)) != (HAVE_RF | HAVE_US)) {
        return;
    }
    tdoa = (uint32_t)(x->t_us_us - x->t_rf_us);
    if ((x->have & US_FIRST) || tdoa > (uint32_t)x->budget_ms * 1000u) {
        finish(x, ARREST_RANGE_BAD, 0);
    } else {
        finish(x, ARREST_RANGE_OK, tdoa);
    }
}

arrest_err_t arrest_ranging_exchange_rf(arrest_ranging_exchange_t *x, uint32_t t_us)
{
    if (x == NULL) {
        return ARREST_ERR_NULL;
    }
    if (x->state == (uint8_t)ARREST_XCHG_WAIT_PING && !(x->have & HAVE_RF)) {
        x->t_rf_us = t_us;
        x->have |= HAVE_RF;
        maybe_complete(x);
    }
    return ARREST_OK;
}

arrest_err_t arrest_ranging_exchange_ultrasound(arrest_ranging_exchange_t *x, uint32_t t_us)
{
    if (x == NULL) {
        return ARREST_ERR_NULL;
    }
    if (x->state == (uint8_t)ARREST_XCHG_WAIT_PING && !(x->have & HAVE_US)) {
        x->t_us_us = t_us;
        x->have |= (uint8_t)(HAVE_US | ((x->have & HAVE_RF) ? 0u : US_FIRST));
        maybe_complete(x);
    }
    return ARREST_OK;
}

arrest_err_t arrest_ranging_exchange_poll(arrest_ranging_exchange_t *x)
{
    uint32_t waited;
    if (x == NULL || x->plat == NULL) {
        return ARREST_ERR_NULL;
    }
    waited = (uint32_t)(plat_now(x->plat) - x->t_ms);
    switch (x->state) {
    case ARREST_XCHG_WAIT_RDY:
        if (waited >= x->cfg.rdy_timeout_ms) {
            if (x->tries < x->cfg.max_retries) {
                x->tries++;
                x->req_retries++;
                x->t_ms = plat_now(x->plat);
                send_pkt(x, ARREST_RANGE_PKT_REQ);
            } else {
                finish(x, ARREST_RANGE_NO_RDY, 0);
            }
        }
        break;
    case ARREST_XCHG_WAIT_PING:
        if (waited >= x->budget_ms) {
            finish(x, ARREST_RANGE_NO_PING, 0); /* step 7: time out, report 0 */
        }
        break;
    default:
        break;
    }
    if (x->state == (uint8_t)ARREST_XCHG_REPORT) {
        arrest_msg_t m;
        memset(&m, 0, sizeof(m));
        m.id = (uint8_t)ARREST_MSG_RANGE_RESULT;
        m.u.range_result = x->result;
        if (x->send(x->send_user, &m) == ARREST_OK) {
            x->state = (uint8_t)ARREST_XCHG_IDLE;
            x->exchanges++;
            return 1;
        }
    }
    return ARREST_OK;
}

/* ---------------------------------------------------------------- sweep (controller MCU) */

arrest_err_t arrest_ranging_config_default(arrest_ranging_config_t *cfg)
{
    if (cfg == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(cfg, 0, sizeof(*cfg));
    cfg->orientations = ARREST_RANGING_MAX_ORIENT;
    cfg->max_retries = 2;
    cfg->result_timeout_ms = 400;
    cfg->settle_ms = 50;
    cfg->xchg_timeout_ms = 100;
    cfg->first_dir = ARREST_DIR_CCW;
    cfg->power_dbm = ARREST_RADIO_POWER_DBM;
    cfg->channel_ranging = ARREST_CHANNEL_RANGING;
    cfg->channel_tracking = ARREST_CHANNEL_TRACKING;
    cfg->c_sound_mps = ARREST_R(ARREST_SPEED_OF_SOUND_MPS);
    cfg->latency_us = ARREST_R(0.0);
    cfg->d_min_m = ARREST_R(0.05);
    cfg->d_max_m = ARREST_R(10.0);
    cfg->move_start_hz = 200u;
    cfg->move_max_hz = 400u;
    cfg->move_accel = 2000u;
    return ARREST_OK;
}

arrest_err_t arrest_ranging_distance(const arrest_ranging_config_t *cfg, uint32_t tdoa_us,
                                     arrest_real_t *d_m)
{
    arrest_real_t d;
    if (d_m == NULL) {
        return ARREST_ERR_NULL;
    }
    *d_m = ARREST_R(0.0);
    if (cfg == NULL) {
        return ARREST_ERR_NULL;
    }
    if (!arrest_isfinite(cfg->c_sound_mps) || cfg->c_sound_mps <= ARREST_R(0.0) ||
        !arrest_isfinite(cfg->latency_us)) {
        return ARREST_ERR_PARAM;
    }
    d = cfg->c_sound_mps * (((arrest_real_t)tdoa_us - cfg->latency_us) * ARREST_R(1e-6));
    *d_m = d;
    if (!(d >= cfg->d_min_m && d <= cfg->d_max_m)) {
        return ARREST_ERR_RANGE;
    }
    return ARREST_OK;
}

arrest_err_t arrest_ranging_calibrate(const arrest_real_t *d_m, const uint32_t *tdoa_us,
                                      uint32_t n, arrest_real_t c_sound_mps,
                                      arrest_real_t *latency_us)
{
    arrest_real_t sum = ARREST_R(0.0);
    uint32_t i;
    if (latency_us == NULL) {
        return ARREST_ERR_NULL;
    }
    *latency_us = ARREST_R(0.0);
    if (d_m == NULL || tdoa_us == NULL) {
        return ARREST_ERR_NULL;
    }
    if (n == 0u || !arrest_isfinite(c_sound_mps) || c_sound_mps <= ARREST_R(0.0)) {
        return ARREST_ERR_PARAM;
    }
    for (i = 0; i < n; i++) {
        if (!arrest_isfinite(d_m[i])) {
            return ARREST_ERR_NONFINITE;
        }
        /* the time the sound took over the known distance; the rest is latency */
        sum += (arrest_real_t)tdoa_us[i] - d_m[i] / c_sound_mps * ARREST_R(1e6);
    }
    *latency_us = sum / (arrest_real_t)n;
    return (arrest_err_t)n;
}

arrest_err_t arrest_ranging_sweep_init(arrest_ranging_sweep_t *rs,
                                       const arrest_ranging_config_t *cfg, arrest_antenna_t *ant,
                                       arrest_proto_send_t send, void *send_user)
{
    arrest_ranging_config_t def;
    if (rs == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(rs, 0, sizeof(*rs));
    if (ant == NULL || ant->plat == NULL || send == NULL ||
        arrest_platform_missing(ant->plat, ARREST_PLAT_CLOCK | ARREST_PLAT_STEPPER) != 0u) {
        return ARREST_ERR_NULL;
    }
    if (cfg == NULL) {
        (void)arrest_ranging_config_default(&def);
        cfg = &def;
    }
    if (!arrest_isfinite(cfg->c_sound_mps) || !arrest_isfinite(cfg->latency_us) ||
        !arrest_isfinite(cfg->d_min_m) || !arrest_isfinite(cfg->d_max_m)) {
        return ARREST_ERR_NONFINITE;
    }
    if (cfg->orientations < 1u || cfg->orientations > ARREST_RANGING_MAX_ORIENT ||
        cfg->c_sound_mps <= ARREST_R(0.0) || cfg->d_min_m < ARREST_R(0.0) ||
        !(cfg->d_max_m > cfg->d_min_m) || cfg->channel_ranging < 11u ||
        cfg->channel_ranging > 26u || cfg->channel_tracking < 11u ||
        cfg->channel_tracking > 26u || cfg->result_timeout_ms == 0u ||
        (cfg->first_dir != ARREST_DIR_CCW && cfg->first_dir != ARREST_DIR_CW)) {
        return ARREST_ERR_PARAM;
    }
    rs->cfg = *cfg;
    rs->ant = ant;
    rs->send = send;
    rs->send_user = send_user;
    rs->state = (uint8_t)ARREST_RSWEEP_IDLE;
    return ARREST_OK;
}

static uint32_t sweep_now(const arrest_ranging_sweep_t *rs)
{
    return plat_now(rs->ant->plat);
}

arrest_err_t arrest_ranging_sweep_start(arrest_ranging_sweep_t *rs)
{
    if (rs == NULL || rs->ant == NULL) {
        return ARREST_ERR_NULL;
    }
    if (rs->state != (uint8_t)ARREST_RSWEEP_IDLE && rs->state != (uint8_t)ARREST_RSWEEP_DONE) {
        return ARREST_ERR_STATE;
    }
    memset(rs->tdoa_us, 0, sizeof(rs->tdoa_us));
    memset(rs->bin, 0, sizeof(rs->bin));
    memset(rs->valid, 0, sizeof(rs->valid));
    memset(&rs->result, 0, sizeof(rs->result));
    rs->result.err = ARREST_ERR_EMPTY;
    rs->k = 0;
    rs->tries = 0;
    rs->dir = (int8_t)arrest_antenna_next_dir(rs->ant, rs->cfg.first_dir);
    rs->start_bin = rs->ant->bin;
    rs->t_ms = sweep_now(rs);
    rs->state = (uint8_t)ARREST_RSWEEP_CFG;
    return ARREST_OK;
}

/* Offset, in steps from the start, of orientation j: round(j * N / orientations). */
static uint32_t orient_offset(const arrest_ranging_sweep_t *rs, uint32_t j)
{
    uint32_t o = rs->cfg.orientations;
    return (j * (uint32_t)ARREST_SWEEP_BINS + o / 2u) / o;
}

/* The move is over: settle at the next orientation, or restore the channel after the last. */
static void moved(arrest_ranging_sweep_t *rs)
{
    rs->k++;
    rs->tries = 0;
    rs->t_ms = sweep_now(rs);
    rs->state = (uint8_t)((rs->k < rs->cfg.orientations) ? ARREST_RSWEEP_SETTLE
                                                          : ARREST_RSWEEP_RESTORE);
}

static void advance(arrest_ranging_sweep_t *rs)
{
    uint32_t steps = orient_offset(rs, (uint32_t)rs->k + 1u) - orient_offset(rs, rs->k);
    /* the last move brings the antenna back to the start: N steps in all */
    if (rs->cfg.move_max_hz == 0u) {
        (void)arrest_antenna_step(rs->ant, rs->dir, steps);
        moved(rs);
        return;
    }
    rs->move_n = (uint16_t)steps;
    rs->move_i = 0;
    rs->t_step_ms = sweep_now(rs);
    rs->state = (uint8_t)ARREST_RSWEEP_MOVE;
}

/* The interval before step i of an n-step move, ms: the rate sqrt(v0^2 + 2 a m) of the nearer
 * end of the move (m steps from it), at most the top rate. */
static uint32_t step_interval_ms(const arrest_ranging_config_t *c, uint32_t i, uint32_t n)
{
    uint32_t m = (i < n - 1u - i) ? i : n - 1u - i;
    arrest_real_t v0 = (arrest_real_t)c->move_start_hz;
    arrest_real_t v = RSQRT(v0 * v0 + ARREST_R(2.0) * (arrest_real_t)c->move_accel *
                                          (arrest_real_t)m);
    uint32_t iv;
    if (v > (arrest_real_t)c->move_max_hz) {
        v = (arrest_real_t)c->move_max_hz;
    }
    iv = (uint32_t)(ARREST_R(1000.0) / v + ARREST_R(0.999));
    return iv == 0u ? 1u : iv;
}

/* One step of the move when it is due (never more than one per poll: no burst). */
static void move_poll(arrest_ranging_sweep_t *rs)
{
    uint32_t now = sweep_now(rs);
    if (rs->move_i < rs->move_n &&
        (uint32_t)(now - rs->t_step_ms) >= step_interval_ms(&rs->cfg, rs->move_i, rs->move_n)) {
        (void)arrest_antenna_step(rs->ant, rs->dir, 1u);
        rs->move_i++;
        rs->t_step_ms = now;
    }
    if (rs->move_i >= rs->move_n) {
        moved(rs);
    }
}

static void failed(arrest_ranging_sweep_t *rs)
{
    if (rs->tries < rs->cfg.max_retries) {
        rs->tries++;
        rs->result.retries++;
        rs->state = (uint8_t)ARREST_RSWEEP_REQUEST;
    } else {
        rs->valid[rs->k] = 0;
        rs->tdoa_us[rs->k] = 0;
        advance(rs);
    }
}

arrest_err_t arrest_ranging_sweep_result(arrest_ranging_sweep_t *rs,
                                         const arrest_msg_range_result_t *r)
{
    arrest_real_t d;
    if (rs == NULL || r == NULL) {
        return ARREST_ERR_NULL;
    }
    if (rs->state != (uint8_t)ARREST_RSWEEP_WAIT || r->req_id != rs->req_id) {
        return ARREST_OK; /* late or foreign: its request was already given up */
    }
    if (r->status == ARREST_RANGE_NO_PING) {
        /* no path at this orientation (Section IX-B: a measurement exists only towards the line
         * of sight or a reflection): an answer, not a failure */
        rs->valid[rs->k] = 0;
        rs->tdoa_us[rs->k] = 0;
        advance(rs);
        return ARREST_OK;
    }
    if (r->status != ARREST_RANGE_OK) {
        failed(rs); /* no RDY, busy, bad timing: a momentary failure, ask again */
        return ARREST_OK;
    }
    if (arrest_ranging_distance(&rs->cfg, r->tdoa_us, &d) != ARREST_OK) {
        rs->result.outliers++; /* implausible: measure again (Section IX-B) */
        failed(rs);
        return ARREST_OK;
    }
    rs->valid[rs->k] = 1;
    rs->tdoa_us[rs->k] = r->tdoa_us;
    advance(rs);
    return ARREST_OK;
}

static void compute_result(arrest_ranging_sweep_t *rs)
{
    arrest_ranging_result_t *res = &rs->result;
    uint32_t k;
    int found = 0;
    res->n_valid = 0;
    for (k = 0; k < rs->cfg.orientations; k++) {
        if (!rs->valid[k]) {
            continue;
        }
        res->n_valid++;
        if (!found || rs->tdoa_us[k] < res->tdoa_min_us) {
            res->tdoa_min_us = rs->tdoa_us[k];
            res->best = (uint8_t)k;
            found = 1;
        }
    }
    if (!found) {
        res->err = ARREST_ERR_EMPTY;
        res->distance_m = ARREST_R(0.0);
        res->angle_deg = ARREST_R(0.0);
        return;
    }
    (void)arrest_ranging_distance(&rs->cfg, res->tdoa_min_us, &res->distance_m);
    res->angle_deg = arrest_sweep_bin_angle(rs->bin[res->best]);
    res->err = ARREST_OK;
}

static arrest_err_t send_cfg(arrest_ranging_sweep_t *rs, uint8_t channel)
{
    arrest_msg_t m;
    memset(&m, 0, sizeof(m));
    m.id = (uint8_t)ARREST_MSG_RADIO_CFG;
    m.u.radio_cfg.channel = channel;
    m.u.radio_cfg.power_dbm = rs->cfg.power_dbm;
    return rs->send(rs->send_user, &m);
}

arrest_err_t arrest_ranging_sweep_poll(arrest_ranging_sweep_t *rs)
{
    uint32_t waited;
    if (rs == NULL || rs->ant == NULL) {
        return ARREST_ERR_NULL;
    }
    waited = (uint32_t)(sweep_now(rs) - rs->t_ms);
    switch (rs->state) {
    case ARREST_RSWEEP_CFG:
        /* step 2: the radio MCU goes to the ranging channel */
        if (send_cfg(rs, rs->cfg.channel_ranging) == ARREST_OK) {
            rs->state = (uint8_t)ARREST_RSWEEP_REQUEST;
        }
        break;
    case ARREST_RSWEEP_MOVE:
        move_poll(rs);
        break;
    case ARREST_RSWEEP_SETTLE:
        if (waited >= rs->cfg.settle_ms) {
            rs->state = (uint8_t)ARREST_RSWEEP_REQUEST;
        }
        break;
    case ARREST_RSWEEP_WAIT:
        if (waited >= rs->cfg.result_timeout_ms) {
            failed(rs); /* the result was lost (or the radio MCU is gone) */
        }
        break;
    default:
        break;
    }
    if (rs->state == (uint8_t)ARREST_RSWEEP_REQUEST) {
        arrest_msg_t m;
        memset(&m, 0, sizeof(m));
        m.id = (uint8_t)ARREST_MSG_RANGE_REQ;
        m.u.range_req.req_id = (uint16_t)(rs->req_id + 1u);
        m.u.range_req.orientation = rs->k;
        m.u.range_req.timeout_ms = rs->cfg.xchg_timeout_ms;
        if (rs->send(rs->send_user, &m) == ARREST_OK) {
            rs->req_id = m.u.range_req.req_id;
            rs->bin[rs->k] = rs->ant->bin;
            rs->t_ms = sweep_now(rs);
            rs->state = (uint8_t)ARREST_RSWEEP_WAIT;
        }
    }
    if (rs->state == (uint8_t)ARREST_RSWEEP_RESTORE) {
        /* step 9: back to the tracking channel, then the angle and distance */
        if (send_cfg(rs, rs->cfg.channel_tracking) == ARREST_OK) {
            compute_result(rs);
            rs->state = (uint8_t)ARREST_RSWEEP_DONE;
            return 1;
        }
    }
    return ARREST_OK;
}
