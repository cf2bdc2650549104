/*
 * PRICE: the decision cycle of Section VIII-A (scan, decide, rotate, translate).
 */
#include "arrest/cycle.h"

#include <string.h>

#include "../core/mathx.h"

#define CYCLE_MAX_SCAN_MS 600000u
#define CYCLE_MAX_HEARTBEAT_MS 1000u

static uint32_t cyc_now(const arrest_cycle_t *c)
{
    return c->plat->clock_ms(c->plat->user);
}

/* One side's duty one ramp step towards its target: to 0 at once for a stop or a reversal,
 * then up by at most `up` permille. */
static int16_t ramp_side(int16_t applied, int16_t target, int32_t up)
{
    int32_t a = applied;
    int32_t t = target;
    if (t == 0 || (a > 0 && t < 0) || (a < 0 && t > 0)) {
        a = 0;
    }
    if (t > a) {
        a = (t - a > up) ? a + up : t;
    } else if (t < a) {
        a = (a - t > up) ? a - up : t;
    }
    return (int16_t)a;
}

/* The applied duties one step towards the targets; the driver is told only of a change. */
static void motors_apply(arrest_cycle_t *c, uint32_t now)
{
    int32_t up = 2000; /* no ramp: the whole range at once */
    int16_t l;
    int16_t r;
    if (c->cfg.ramp_permille_per_ms > 0u) {
        uint32_t dt = now - c->t_ramp_ms;
        uint32_t u = (dt == 0u ? 1u : dt) * c->cfg.ramp_permille_per_ms;
        up = (u > 2000u || dt > 2000u) ? 2000 : (int32_t)u;
    }
    c->t_ramp_ms = now;
    l = ramp_side(c->applied[0], c->target[0], up);
    r = ramp_side(c->applied[1], c->target[1], up);
    if (l != c->applied[0] || r != c->applied[1]) {
        c->applied[0] = l;
        c->applied[1] = r;
        c->plat->motors_pwm(c->plat->user, l, r);
    }
}

static void motors(arrest_cycle_t *c, int16_t left, int16_t right)
{
    c->target[0] = left;
    c->target[1] = right;
    c->motors_on = (uint8_t)((left != 0 || right != 0) ? 1 : 0);
    if (left == 0 && right == 0) {
        /* a stop is always told to the driver, even when it believes the motors stopped */
        c->applied[0] = 0;
        c->applied[1] = 0;
        c->plat->motors_pwm(c->plat->user, 0, 0);
        return;
    }
    c->t_ramp_ms = cyc_now(c); /* a new target: its ramp starts now */
    motors_apply(c, c->t_ramp_ms);
}

arrest_err_t arrest_cycle_init(arrest_cycle_t *c, const arrest_cycle_config_t *cfg,
                               const arrest_move_calib_t *cal, arrest_antenna_t *ant,
                               arrest_tracker_t *trk, arrest_proto_send_t send, void *send_user)
{
    static const arrest_cycle_config_t def = ARREST_CYCLE_CONFIG_INIT;
    arrest_scan_config_t scfg = ARREST_SCAN_CONFIG_INIT;
    arrest_err_t err;
    if (c == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(c, 0, sizeof(*c));
    if (ant == NULL || trk == NULL ||
        arrest_platform_missing(ant->plat, ARREST_PLAT_CLOCK | ARREST_PLAT_MOTORS |
                                               ARREST_PLAT_STEPPER) != 0u) {
        return ARREST_ERR_NULL;
    }
    if (cfg == NULL) {
        cfg = &def;
    }
    if (!arrest_isfinite(cfg->dt_s)) {
        return ARREST_ERR_NONFINITE;
    }
    if (cfg->scan_ms == 0u || cfg->scan_ms > CYCLE_MAX_SCAN_MS || cfg->translate_ms == 0u ||
        !(cfg->dt_s > ARREST_R(0.0)) || cfg->heartbeat_ms > CYCLE_MAX_HEARTBEAT_MS ||
        cfg->link_timeout_ms > CYCLE_MAX_SCAN_MS || cfg->overrun_ms > CYCLE_MAX_SCAN_MS ||
        cfg->ramp_permille_per_ms > (uint32_t)ARREST_DUTY_FULL ||
        (cfg->grace_ms > 0u && cfg->grace_ms >= cfg->rotate_ms)) {
        return ARREST_ERR_PARAM;
    }
    /* the gains and the speed observations assume this delta t */
    if (RFABS(trk->cfg.dt_s - cfg->dt_s) > ARREST_R(1e-5) * cfg->dt_s) {
        return ARREST_ERR_PARAM;
    }
    if (cal == NULL) {
        (void)arrest_move_calib_default(&c->cal);
    } else {
        err = arrest_move_calib_check(cal);
        if (err != ARREST_OK) {
            return err;
        }
        c->cal = *cal;
    }
    scfg.duration_ms = cfg->scan_ms;
    scfg.max_step_hz = cfg->max_step_hz;
    scfg.ramp_start_hz = cfg->ramp_start_hz;
    scfg.ramp_accel = cfg->ramp_accel;
    err = arrest_scan_init(&c->scan, &scfg, ant);
    if (err != ARREST_OK) {
        memset(c, 0, sizeof(*c));
        return err;
    }
    c->cfg = *cfg;
    c->plat = ant->plat;
    c->trk = trk;
    c->send = send;
    c->send_user = send_user;
    c->phase = (uint8_t)ARREST_CYCLE_IDLE;
    (void)arrest_sweep_init(&c->sweep);
    (void)arrest_clock_init(&c->clock, NULL);
    return ARREST_OK;
}

/* A control message to the radio MCU; one the link refuses (busy) is kept and sent again from
 * the next poll (a newer one replaces it). */
static void send_ctl(arrest_cycle_t *c, const arrest_msg_t *m)
{
    if (c->send == NULL) {
        return;
    }
    c->have_pending = 0;
    if (c->send(c->send_user, m) != ARREST_OK) {
        c->pending = *m;
        c->have_pending = 1;
    }
}

/* The pending control message first, then the heartbeat probe when it is due. */
static void link_service(arrest_cycle_t *c, uint32_t now)
{
    arrest_msg_t m;
    if (c->send == NULL) {
        return;
    }
    if (c->have_pending) {
        if (c->send(c->send_user, &c->pending) != ARREST_OK) {
            return;
        }
        c->have_pending = 0;
    }
    if (c->cfg.heartbeat_ms == 0u ||
        (c->probed && (uint32_t)(now - c->t_probe_ms) < c->cfg.heartbeat_ms)) {
        return;
    }
    (void)arrest_clock_probe(&c->clock, now, &m);
    if (c->send(c->send_user, &m) == ARREST_OK) {
        c->t_probe_ms = now;
        c->probed = 1;
    }
}

/* Link supervision: 1 while the radio MCU, once heard answering, is silent too long. */
static int link_silent(arrest_cycle_t *c, uint32_t now)
{
    if (c->cfg.heartbeat_ms == 0u || c->cfg.link_timeout_ms == 0u || !c->clock.valid) {
        return 0;
    }
    if ((uint32_t)(now - c->t_heard_ms) >= c->cfg.link_timeout_ms) {
        if (!c->link_lost) {
            c->link_lost = 1;
            c->link_stops++;
        }
        return 1;
    }
    return 0;
}

/* 1 when this poll came more than overrun_ms after the previous one while a pulse ran. */
static int overran(arrest_cycle_t *c, uint32_t now)
{
    int late = c->polled && c->cfg.overrun_ms > 0u &&
               (uint32_t)(now - c->t_poll_ms) > c->cfg.overrun_ms;
    c->t_poll_ms = now;
    c->polled = 1;
    if (late && c->motors_on) {
        c->overruns++;
        return 1;
    }
    return 0;
}

static void begin_scan(arrest_cycle_t *c)
{
    arrest_msg_t m;
    c->phase = (uint8_t)ARREST_CYCLE_SCAN;
    (void)arrest_scan_start(&c->scan, &c->sweep, &m);
    send_ctl(c, &m); /* untagged records are binned anyway */
}

arrest_err_t arrest_cycle_start(arrest_cycle_t *c)
{
    if (c == NULL || c->plat == NULL) {
        return ARREST_ERR_NULL;
    }
    if (c->phase != (uint8_t)ARREST_CYCLE_IDLE) {
        return ARREST_ERR_STATE;
    }
    c->t_period_ms = cyc_now(c);
    c->v_f_mps = ARREST_R(0.0);
    c->obstacle = 0;
    begin_scan(c);
    return ARREST_OK;
}

/* The scan closed: step the tracker with what the last period actually did, plan the motion. */
static void decide(arrest_cycle_t *c)
{
    if (c->periods > 0) {
        /* the turn the chassis made (the pulse is whole milliseconds, a late poll lengthens it,
         * the window may have cut it): the tracker's prior starts from there */
        arrest_real_t turn_made = (arrest_real_t)c->plan.rot_dir * c->cal.rot_deg_per_s *
                                  ((arrest_real_t)c->rot_driven_ms * ARREST_R(0.001));
        (void)arrest_tracker_set_turn(c->trk, turn_made);
    }
    (void)arrest_tracker_step(c->trk, &c->sweep, c->v_f_mps, c->obstacle, &c->res);
    (void)arrest_move_plan_command(&c->cal, &c->cfg, &c->res, &c->plan);
    c->periods++;
    c->rot_driven_ms = 0;
    c->fwd_driven_ms = 0;
    c->obstacle = 0;
}

static int obstacle_ahead(arrest_cycle_t *c)
{
    uint16_t mm = 0;
    if (c->plat->ultrasonic_mm == NULL) {
        return 0;
    }
    /* no reading (no echo) means nothing within the sensor's reach */
    return c->plat->ultrasonic_mm(c->plat->user, &mm) == ARREST_OK && mm < c->cal.obstacle_mm;
}

/* Motors off; book the time they actually ran. */
static void end_pulse(arrest_cycle_t *c, uint32_t now, uint32_t *driven)
{
    if (c->motors_on) {
        motors(c, 0, 0);
        *driven = (uint32_t)(now - c->t_motor_ms);
    }
}

/* 1 once t has come (wrap-safe). */
static int reached(uint32_t now, uint32_t t)
{
    return (uint32_t)(now - t) < 0x80000000u;
}

static void start_rotation(arrest_cycle_t *c, uint32_t now)
{
    int16_t d = c->plan.rot_duty;
    if (c->plan.rot_on_ms == 0u) {
        return;
    }
    if (c->link_lost) {
        return;
    }
    c->t_motor_ms = now;
    /* skid steering: counter-clockwise = left side backwards, right side forwards */
    if (c->plan.rot_dir == ARREST_DIR_CCW) {
        motors(c, (int16_t)-d, d);
    } else {
        motors(c, d, (int16_t)-d);
    }
}

static void start_translation(arrest_cycle_t *c, uint32_t now)
{
    if (c->plan.fwd_on_ms == 0u) {
        return;
    }
    if (c->link_lost) {
        return;
    }
    if (c->plan.fwd_duty > 0 && obstacle_ahead(c)) {
        c->obstacle = 1;
        c->obstacle_stops++;
        return;
    }
    c->t_motor_ms = now;
    motors(c, c->plan.fwd_duty, c->plan.fwd_duty);
}

/* Scan phase: steps; at the last one SWEEP_STOP; grace_ms later the decision. 1 on a decision. */
static int poll_scan(arrest_cycle_t *c, uint32_t now, uint32_t t_tr)
{
    if (arrest_scan_poll(&c->scan) == 1) {
        arrest_msg_t m;
        (void)arrest_scan_stop_msg(&c->scan, &m);
        send_ctl(c, &m);
        c->t_close_ms = now;
    }
    if (c->scan.state != (uint8_t)ARREST_SCAN_DONE ||
        !reached(now, c->t_close_ms + c->cfg.grace_ms)) {
        return 0;
    }
    decide(c);
    c->phase = (uint8_t)ARREST_CYCLE_ROTATE;
    if (!reached(now, t_tr)) {
        start_rotation(c, now);
    }
    return 1;
}

arrest_err_t arrest_cycle_poll(arrest_cycle_t *c)
{
    arrest_err_t ret = ARREST_OK;
    uint32_t now;
    uint32_t t_tr;
    uint32_t t_end;
    int silent;
    if (c == NULL || c->plat == NULL) {
        return ARREST_ERR_NULL;
    }
    now = cyc_now(c);
    t_tr = c->t_period_ms + c->cfg.scan_ms + c->cfg.rotate_ms;
    t_end = t_tr + c->cfg.translate_ms;
    silent = overran(c, now); /* first: it notes every poll's time */
    silent = link_silent(c, now) || silent;

    if (c->phase == (uint8_t)ARREST_CYCLE_SCAN && poll_scan(c, now, t_tr)) {
        ret = 1;
    }
    if (c->phase == (uint8_t)ARREST_CYCLE_ROTATE) {
        if (c->motors_on && (silent || reached(now, c->t_motor_ms + c->plan.rot_on_ms) ||
                             reached(now, t_tr))) {
            end_pulse(c, now, &c->rot_driven_ms);
        }
        if (reached(now, t_tr)) {
            c->phase = (uint8_t)ARREST_CYCLE_TRANSLATE;
            if (!reached(now, t_end)) {
                start_translation(c, now);
            }
        }
    }
    if (c->phase == (uint8_t)ARREST_CYCLE_TRANSLATE) {
        if (c->motors_on) {
            if (silent || reached(now, c->t_motor_ms + c->plan.fwd_on_ms) ||
                reached(now, t_end)) {
                end_pulse(c, now, &c->fwd_driven_ms);
            } else if (c->plan.fwd_duty > 0 && obstacle_ahead(c)) {
                /* Section VI-A: stop at once when something is closer than 10 cm */
                end_pulse(c, now, &c->fwd_driven_ms);
                c->obstacle = 1;
                c->obstacle_stops++;
            }
        }
        if (reached(now, t_end)) {
            /* v_F[n] of the next step: the distance actually driven over delta t */
            c->v_f_mps = arrest_move_speed(&c->cal, c->plan.fwd_duty) *
                         ((arrest_real_t)c->fwd_driven_ms * ARREST_R(0.001)) / c->cfg.dt_s;
            c->t_period_ms = t_end;
            begin_scan(c);
        }
    }
    if (c->phase != (uint8_t)ARREST_CYCLE_IDLE) {
        link_service(c, now);
    }
    if (c->motors_on) {
        motors_apply(c, now);
    }
    return ret;
}

arrest_err_t arrest_cycle_rssi(arrest_cycle_t *c, const arrest_msg_rssi_t *rec)
{
    uint32_t now;
    uint32_t t_heard;
    if (c == NULL || c->plat == NULL || rec == NULL) {
        return ARREST_ERR_NULL;
    }
    now = cyc_now(c);
    c->t_heard_ms = now;
    c->link_lost = 0;
    if (c->phase != (uint8_t)ARREST_CYCLE_SCAN) {
        c->scan.rejected++;
        return ARREST_ERR_STATE;
    }
    if (!(rec->flags & ARREST_RSSI_INDEX_IS_STEP) &&
        arrest_clock_to_local(&c->clock, rec->timestamp_ms, now, &t_heard, NULL) == ARREST_OK) {
        return arrest_scan_record_at(&c->scan, rec, t_heard);
    }
    if (!(rec->flags & ARREST_RSSI_INDEX_IS_STEP)) {
        c->untimed++;
    }
    return arrest_scan_record(&c->scan, rec);
}

arrest_err_t arrest_cycle_message(arrest_cycle_t *c, const arrest_msg_t *msg)
{
    uint32_t now;
    if (c == NULL || c->plat == NULL || msg == NULL) {
        return ARREST_ERR_NULL;
    }
    if (msg->id == (uint8_t)ARREST_MSG_RSSI) {
        return arrest_cycle_rssi(c, &msg->u.rssi);
    }
    now = cyc_now(c);
    c->t_heard_ms = now;
    c->link_lost = 0;
    if (msg->id == (uint8_t)ARREST_MSG_TIME_RESP) {
        return arrest_clock_answer(&c->clock, &msg->u.time_resp, now);
    }
    return ARREST_OK;
}

arrest_err_t arrest_cycle_stop(arrest_cycle_t *c)
{
    if (c == NULL || c->plat == NULL) {
        return ARREST_ERR_NULL;
    }
    motors(c, 0, 0);
    if (c->scan.state == (uint8_t)ARREST_SCAN_RUNNING) {
        arrest_msg_t m;
        (void)arrest_scan_abort(&c->scan, &m);
        if (c->send != NULL) {
            (void)c->send(c->send_user, &m);
        }
    }
    c->phase = (uint8_t)ARREST_CYCLE_IDLE;
    return ARREST_OK;
}
