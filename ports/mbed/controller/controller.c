/*
 * ARREST TrackBot controller: the application logic (controller.h), for the LPC1768 and, unchanged,
 * for the host in the software-in-the-loop test.
 *
 * Every period one antenna revolution, stepped through the EasyDriver, bins the RSSI records the
 * radio MCU sends over the HDLC link; then the tracker's decision (CANE + CAST); then a rotation
 * and a forward pulse on the L298N, the forward pulse cut as soon as the HC-SR04 sees an obstacle
 * closer than 10 cm. Optionally, every N decisions, a TDoA ranging sweep (Section IX-B). Every
 * algorithm and state machine is the library's; this file wires them to the board.
 */
#include <stdio.h>
#include <string.h>

#include "controller.h"

#ifdef ARREST_CONTROLLER_PATTERN_HEADER
/* A measured antenna pattern, compiled in (CMake option ARREST_PATTERN_HEADER): the header
 * defines arrest_pattern_angle_deg[] (strictly increasing, within [-180, 180]) and
 * arrest_pattern_gain_db[] of equal length (docs/model.md). */
#include ARREST_CONTROLLER_PATTERN_HEADER
#endif

/* HC-SR04: a pulse this long (or none) means nothing within its 4 m (it times out at ~38 ms). */
#define ECHO_MAX_US 25000u
/* Heartbeat LED half period, ms. */
#define BEAT_MS 500u

/* The reports' line buffers stay out of the decision cycle's call chain (stack depth). */
#ifdef __GNUC__
#define CTL_NOINLINE __attribute__((noinline))
#else
#define CTL_NOINLINE
#endif

void ctl_settings_default(ctl_settings_t *s)
{
    arrest_cycle_config_t cc = ARREST_CYCLE_CONFIG_INIT;
    memset(s, 0, sizeof(*s));
    s->strategy = ARREST_STRATEGY_PRAGMATIC;
    s->p_ref_dbm = -40.0f;
    s->eta = 2.0f;
    s->sonar_period_ms = 60u;
    s->watchdog_ms = 500u;
    s->report = 1;
    /* TIME_REQ heartbeat every 100 ms, motors stop after 300 ms of radio silence; records still
     * queued on the link when the revolution ends are binned for another 150 ms */
    cc.grace_ms = 150u;
    cc.max_step_hz = 400u;
    /* the scan's ramp: the same assumed Nema 17 figures as the ranging moves (start-stop rate
     * 200 steps/s, 2000 steps/s^2; docs/firmware.md, "Scan") */
    cc.ramp_start_hz = 200u;
    cc.ramp_accel = 2000u;
    cc.ramp_permille_per_ms = 10u;
    s->cycle = cc;
}

static void logf_line(ctl_t *c, const char *line)
{
    if (c->hal->log != NULL) {
        c->hal->log(c->hal->user, line);
    }
}

/* ------------------------------------------------------------------ platform callbacks */

static uint32_t plat_clock_ms(void *u)
{
    ctl_t *c = u;
    return c->hal->now_ms(c->hal->user);
}

static void plat_stepper_dir(void *u, int dir)
{
    ctl_t *c = u;
    int ccw = (dir == ARREST_DIR_CCW);
    c->hal->gpio_write(c->hal->user, CTL_PIN_DIR, c->set.stepper_invert ? !ccw : ccw);
    c->hal->delay_us(c->hal->user, 1u); /* A3967: DIR set-up time before the STEP edge (200 ns) */
}

static void plat_stepper_step(void *u)
{
    ctl_t *c = u;
    /* A3967: STEP high and low for at least 1 us each */
    c->hal->gpio_write(c->hal->user, CTL_PIN_STEP, 1);
    c->hal->delay_us(c->hal->user, 2u);
    c->hal->gpio_write(c->hal->user, CTL_PIN_STEP, 0);
    c->hal->delay_us(c->hal->user, 2u);
}

static arrest_err_t plat_uart_write(void *u, const uint8_t *data, size_t len)
{
    ctl_t *c = u;
    return c->hal->serial_write(c->hal->user, data, len);
}

/* One L298N side: the direction pins only ever change at duty 0 (the cycle's ramp goes through
 * zero on a reversal), so set the duty first when stopping and last when starting. */
static void motor_side(ctl_t *c, int ch, ctl_pin_t a, ctl_pin_t b, int16_t permille)
{
    int16_t mag = permille < 0 ? (int16_t)-permille : permille;
    if (mag > ARREST_DUTY_FULL) {
        mag = ARREST_DUTY_FULL;
    }
    if (mag == 0) {
        c->hal->pwm_write(c->hal->user, ch, 0u);
    }
    c->hal->gpio_write(c->hal->user, a, permille > 0);
    c->hal->gpio_write(c->hal->user, b, permille < 0);
    if (mag != 0) {
        c->hal->pwm_write(c->hal->user, ch, (uint16_t)mag);
    }
}

static void plat_motors_pwm(void *u, int16_t left, int16_t right)
{
    ctl_t *c = u;
    motor_side(c, CTL_PWM_LEFT, CTL_PIN_L_IN1, CTL_PIN_L_IN2, left);
    motor_side(c, CTL_PWM_RIGHT, CTL_PIN_R_IN3, CTL_PIN_R_IN4, right);
    c->hal->gpio_write(c->hal->user, CTL_PIN_LED_MOTORS, left != 0 || right != 0);
}

static arrest_err_t plat_ultrasonic_mm(void *u, uint16_t *range_mm)
{
    ctl_t *c = u;
    uint32_t width;
    uint32_t age;
    if (c->hal->sonar_read(c->hal->user, &width, &age) != ARREST_OK ||
        age > 3u * c->set.sonar_period_ms) {
        return ARREST_ERR_TIMEOUT; /* the sensor is not answering */
    }
    if (width == 0u || width >= ECHO_MAX_US) {
        return ARREST_ERR_RANGE; /* no echo: nothing in front */
    }
    /* there and back at 343 m/s: mm = us * 0.343 / 2 */
    *range_mm = (uint16_t)((width * 343u) / 2000u);
    return ARREST_OK;
}

/* ------------------------------------------------------------------ messages */

static int plat_index_read(void *u)
{
    ctl_t *c = u;
    return c->hal->index_read(c->hal->user);
}

static arrest_err_t plat_flash_read(void *u, uint32_t off, uint8_t *buf, size_t len)
{
    ctl_t *c = u;
    return c->hal->flash_read(c->hal->user, off, buf, len);
}

static arrest_err_t plat_flash_write(void *u, uint32_t off, const uint8_t *data, size_t len)
{
    ctl_t *c = u;
    return c->hal->flash_write(c->hal->user, off, data, len);
}

static arrest_err_t send_msg(void *u, const arrest_msg_t *msg)
{
    ctl_t *c = u;
    return arrest_proto_link_send(&c->link, msg);
}

/* The radio MCU said it started: its clock began again from 0, so the clock estimate (and the
 * record times binned by it) is void until it answers new probes. */
static void radio_started(ctl_t *c, const arrest_msg_status_t *st)
{
    char line[80];
    c->radio_hellos++;
    if (c->radio_hellos > 1u) {
        c->radio_restarts++;
        (void)arrest_clock_init(&c->cycle.clock, NULL);
    }
    (void)snprintf(line, sizeof(line), "radio MCU started (protocol version %lu)",
                   (unsigned long)st->value);
    logf_line(c, line);
}

/* A CONFIG request from a host tool on the link (arrest-record --config): answered at once, or
 * from the next loop pass when the link is busy. A SET is saved and in force from the next
 * start. */
static void config_request(ctl_t *c, const arrest_msg_config_t *req)
{
    if (arrest_store_serve(&c->plat, &c->store, &c->store_gen, req, &c->config_answer) !=
        ARREST_OK) {
        c->bad_msgs++; /* an answer: not for us */
        return;
    }
    c->config_requests++;
    if (req->op == ARREST_CONFIG_SET && c->config_answer.u.config.status == ARREST_OK) {
        c->store_err = ARREST_OK;
    }
    c->config_pending = send_msg(c, &c->config_answer) != ARREST_OK;
}

static void deliver(void *u, const uint8_t *payload, uint16_t len)
{
    ctl_t *c = u;
    arrest_msg_t m;
    if (arrest_proto_decode(payload, len, &m) != ARREST_OK) {
        c->bad_msgs++;
        return;
    }
    switch (m.id) {
    case ARREST_MSG_RSSI:
        c->records_in++;
        c->led_rssi = (uint8_t)!c->led_rssi;
        c->hal->gpio_write(c->hal->user, CTL_PIN_LED_RSSI, c->led_rssi);
        /* binned at the angle of their reception time, during the scan phase only; refused
         * (heard outside the revolution, other sweep, moving) otherwise */
        if (c->ranging_active || arrest_cycle_message(&c->cycle, &m) != ARREST_OK) {
            c->records_refused++;
        }
        break;
    case ARREST_MSG_TIME_RESP:
        (void)arrest_cycle_message(&c->cycle, &m); /* the radio's clock, and its heartbeat */
        break;
    case ARREST_MSG_RANGE_RESULT:
        (void)arrest_cycle_message(&c->cycle, &m); /* heard */
        if (c->ranging_active) {
            (void)arrest_ranging_sweep_result(&c->ranging, &m.u.range_result);
        }
        break;
    case ARREST_MSG_STATUS:
        (void)arrest_cycle_message(&c->cycle, &m); /* heard */
        if (m.u.status.source == ARREST_STATUS_SRC_APP) {
            radio_started(c, &m.u.status);
        }
        break;
    case ARREST_MSG_CONFIG:
        config_request(c, &m.u.config);
        break;
    default:
        c->bad_msgs++; /* controller -> radio messages never come this way */
        break;
    }
}

/* ------------------------------------------------------------------ reports */

static CTL_NOINLINE void report_decision(ctl_t *c)
{
    const arrest_tracker_result_t *r = &c->cycle.res;
    const arrest_move_plan_t *p = &c->cycle.plan;
    char line[512];
    if (!c->set.report) {
        return;
    }
    (void)snprintf(line, sizeof(line),
                   "period %lu: %u samples, aoa %.1f deg, d %.2f m, turn %.1f deg, v %.3f m/s"
                   " | rotate %lu ms @%d, forward %lu ms @%d, flags 0x%lx | records %lu"
                   " (refused %lu), obstacle stops %lu, link drops %lu, link-silence stops %lu,"
                   " timed %lu, skipped bins %lu, uart refused %lu, log drops %lu,"
                   " index seen %lu drift %u (offset %d)",
                   (unsigned long)r->period, (unsigned)c->cycle.sweep.n_valid,
                   (double)r->aoa_obs_deg, (double)r->d_obs_m, (double)r->turn_deg,
                   (double)r->v_f_cmd_mps, (unsigned long)p->rot_on_ms, p->rot_duty,
                   (unsigned long)p->fwd_on_ms, p->fwd_duty,
                   (unsigned long)(r->flags | (p->flags << 8)), (unsigned long)c->records_in,
                   (unsigned long)c->records_refused, (unsigned long)c->cycle.obstacle_stops,
                   (unsigned long)c->link_drops, (unsigned long)c->cycle.link_stops,
                   (unsigned long)c->cycle.scan.timed, (unsigned long)c->cycle.scan.skipped,
                   (unsigned long)c->link.stats.tx_uart_errors,
                   (unsigned long)(c->hal->log_dropped != NULL
                                       ? c->hal->log_dropped(c->hal->user) : 0u),
                   (unsigned long)c->antenna.index_seen, (unsigned)c->antenna.index_drift,
                   (int)c->antenna.index_offset);
    logf_line(c, line);
}

static CTL_NOINLINE void report_ranging(ctl_t *c)
{
    const arrest_ranging_result_t *r = &c->ranging.result;
    char line[160];
    if (r->err != ARREST_OK) {
        (void)snprintf(line, sizeof(line), "ranging: no valid orientation (%s), %u retries",
                       arrest_strerror(r->err), (unsigned)r->retries);
    } else {
        (void)snprintf(line, sizeof(line),
                       "ranging: %.2f m at %.1f deg (TDoA %lu us, %u of %u orientations,"
                       " %u retries, %u outliers)",
                       (double)r->distance_m, (double)r->angle_deg,
                       (unsigned long)r->tdoa_min_us, (unsigned)r->n_valid,
                       (unsigned)c->ranging.cfg.orientations, (unsigned)r->retries,
                       (unsigned)r->outliers);
    }
    logf_line(c, line);
}

/* ------------------------------------------------------------------ bring-up */

static arrest_err_t fail(ctl_t *c, const char *what, arrest_err_t err)
{
    char line[96];
    plat_motors_pwm(c, 0, 0);
    c->fail_what = what;
    c->fail_err = err;
    (void)snprintf(line, sizeof(line), "arrest controller: %s: %s", what, arrest_strerror(err));
    logf_line(c, line);
    return err;
}

static arrest_err_t setup_pattern(ctl_t *c)
{
    if (c->set.pattern != NULL) {
        c->pattern = *c->set.pattern;
        return ARREST_OK;
    }
#ifdef ARREST_CONTROLLER_PATTERN_HEADER
    return arrest_pattern_resample(
        &c->pattern, arrest_pattern_angle_deg, arrest_pattern_gain_db,
        (uint32_t)(sizeof(arrest_pattern_gain_db) / sizeof(arrest_pattern_gain_db[0])));
#else
    return arrest_pattern_model(&c->pattern); /* Table I's antenna, modelled (docs/model.md) */
#endif
}

static arrest_err_t setup_tracker(ctl_t *c)
{
    arrest_tracker_config_t tc;
    arrest_err_t err = arrest_tracker_config_default(&tc, c->set.strategy);
    if (err != ARREST_OK) {
        return err;
    }
    tc.pathloss.p_ref_dbm = (arrest_real_t)c->set.p_ref_dbm;
    tc.pathloss.eta = (arrest_real_t)c->set.eta;
    if (c->store_err == ARREST_OK) {
        tc.standoff_m = c->store.standoff_m;
    }
    /* The Leader filter for this cycle (scan, then move): alpha 0.4 with Kalata's beta 0.1. The
     * library's default pair (0.7, 0.409) was chosen for the emulator's timing; in the
     * software-in-the-loop study it loses the Leader (docs/firmware.md, "Software in the loop":
     * the pair chosen among 0.4, 0.55, 0.7 on seeds 201-220) */
    tc.vl_alpha = ARREST_R(0.4);
    tc.vl_beta = ARREST_R(0.1);
    if (c->set.gains != NULL) {
        tc.gains = *c->set.gains;
        tc.dt_s = tc.gains.dt_s;
        tc.v_f_max_mps = tc.gains.v_f_max_mps;
        tc.v_l_max_mps = tc.gains.v_l_max_mps;
    }
    return arrest_tracker_init(&c->tracker, &tc, &c->pattern);
}

static void setup_platform(ctl_t *c)
{
    arrest_platform_t *p = &c->plat;
    memset(p, 0, sizeof(*p));
    p->user = c;
    p->clock_ms = plat_clock_ms;
    p->stepper_dir = plat_stepper_dir;
    p->stepper_step = plat_stepper_step;
    p->uart_write = plat_uart_write;
    p->motors_pwm = plat_motors_pwm;
    p->ultrasonic_mm = plat_ultrasonic_mm;
    if (c->hal->index_read != NULL) {
        p->index_read = plat_index_read;
    }
    if (c->hal->flash_read != NULL && c->hal->flash_write != NULL) {
        p->flash_read = plat_flash_read;
        p->flash_write = plat_flash_write;
    }
}

/* The stored configuration: a valid record overrides the build's settings; an erased area keeps
 * them silently; anything else keeps them with a warning. */
static CTL_NOINLINE void setup_store(ctl_t *c)
{
    char line[128];
    if (c->plat.flash_read == NULL) {
        (void)arrest_store_default(&c->store);
        c->store_err = ARREST_ERR_EMPTY;
        return;
    }
    c->store_err = arrest_store_load(&c->plat, &c->store, &c->store_gen);
    if (c->store_err == ARREST_OK) {
        c->set.p_ref_dbm = (float)c->store.p_ref_dbm;
        c->set.eta = (float)c->store.eta;
        c->set.strategy = (arrest_strategy_t)c->store.strategy;
        c->set.stepper_invert = c->store.stepper_invert;
        (void)snprintf(line, sizeof(line), "stored configuration: generation %lu",
                       (unsigned long)c->store_gen);
        if (c->store.gains_design != 0u &&
            strcmp(c->store.gains_design == 1u ? "emulation" : "prototype",
                   arrest_gains_builtin_design()) != 0) {
            (void)snprintf(line, sizeof(line), "warning: stored configuration, generation %lu,"
                           " asks for other gains than the compiled-in '%s': these are used",
                           (unsigned long)c->store_gen, arrest_gains_builtin_design());
        }
    } else if (c->store_err == ARREST_ERR_EMPTY) {
        return;
    } else {
        (void)snprintf(line, sizeof(line),
                       "warning: stored configuration unusable (%s): compiled-in defaults",
                       arrest_strerror(c->store_err));
    }
    logf_line(c, line);
}

arrest_err_t ctl_init(ctl_t *c, const ctl_hal_t *hal, const ctl_settings_t *set)
{
    arrest_err_t err;
    char line[96];
    memset(c, 0, sizeof(*c));
    c->hal = hal;
    c->set = *set;
    setup_platform(c);
    plat_motors_pwm(c, 0, 0);
    hal->gpio_write(hal->user, CTL_PIN_STEPPER_EN_N, 0);
    setup_store(c);
    (void)snprintf(line, sizeof(line), "ARREST TrackBot controller, libarrest %s, gains '%s'",
                   ARREST_VERSION, set->gains != NULL ? "settings" : arrest_gains_builtin_design());
    logf_line(c, line);
    if ((err = setup_pattern(c)) != ARREST_OK) {
        return fail(c, "antenna pattern", err);
    }
    if ((err = setup_tracker(c)) != ARREST_OK) {
        return fail(c, "tracker", err);
    }
    {
        arrest_link_config_t lcfg = ARREST_LINK_CONFIG_INIT;
        lcfg.boot_nonce = set->boot_nonce; /* a new link session on every boot */
        err = arrest_link_init(&c->link, &lcfg, &c->plat, deliver, c);
    }
    if (err == ARREST_OK) {
        /* the antenna starts pointing straight ahead (bin N/2: 0 degrees in R_F), where the
         * index mark is when the platform has one */
        err = arrest_antenna_init(&c->antenna, &c->plat, ARREST_SWEEP_BINS / 2);
    }
    if (err == ARREST_OK && c->plat.index_read != NULL) {
        err = arrest_antenna_set_index(&c->antenna, ARREST_SWEEP_BINS / 2, 1u);
    }
    if (err != ARREST_OK) {
        return fail(c, "link / antenna", err);
    }
    err = arrest_cycle_init(&c->cycle, &c->set.cycle, c->set.calib, &c->antenna, &c->tracker,
                            send_msg, c);
    if (err != ARREST_OK) {
        return fail(c, "decision cycle", err);
    }
    if ((err = arrest_ranging_sweep_init(&c->ranging, NULL, &c->antenna, send_msg, c)) !=
        ARREST_OK) {
        return fail(c, "ranging sweep", err);
    }
    if ((err = arrest_cycle_start(&c->cycle)) != ARREST_OK) {
        return fail(c, "cycle start", err);
    }
    c->t_beat_ms = hal->now_ms(hal->user);
    (void)arrest_counter_report_init(&c->counters, CTL_COUNTER_MS);
    /* started only once everything is up: an init failure stays in ctl_fail_tick() */
    if (c->set.watchdog_ms > 0u && hal->watchdog_start != NULL) {
        hal->watchdog_start(hal->user, c->set.watchdog_ms);
    }
    return ARREST_OK;
}

void ctl_fail_tick(ctl_t *c)
{
    plat_motors_pwm(c, 0, 0);
    c->led_heartbeat = (uint8_t)!c->led_heartbeat;
    c->hal->gpio_write(c->hal->user, CTL_PIN_LED_OBSTACLE, c->led_heartbeat);
}

/* ------------------------------------------------------------------ the loop */

/* The drop counters reported in STATUS, their values now; returns how many. */
static size_t counters_now(const ctl_t *c, arrest_counter_t *ctr)
{
    const ctl_hal_t *h = c->hal;
    size_t n = arrest_link_counters(&c->link, ctr);
    ctr[n].id = (uint8_t)ARREST_CTR_LOG_DROPS;
    ctr[n++].value = h->log_dropped != NULL ? h->log_dropped(h->user) : 0u;
    if (h->rx_overruns != NULL) {
        ctr[n].id = (uint8_t)ARREST_CTR_UART_RX_OVERRUNS;
        ctr[n++].value = h->rx_overruns(h->user);
    }
    ctr[n].id = (uint8_t)ARREST_CTR_BINS_MISSING;
    ctr[n++].value = c->cycle.scan.skipped_total;
    ctr[n].id = (uint8_t)ARREST_CTR_RECORDS_REFUSED;
    ctr[n++].value = c->records_refused;
    ctr[n].id = (uint8_t)ARREST_CTR_BAD_MSGS;
    ctr[n++].value = c->bad_msgs;
    if (c->plat.index_read != NULL) {
        ctr[n].id = (uint8_t)ARREST_CTR_INDEX_DRIFT;
        ctr[n++].value = c->antenna.index_drift;
        ctr[n].id = (uint8_t)ARREST_CTR_INDEX_DRIFTS;
        ctr[n++].value = c->antenna.index_drifts;
    }
    return n;
}

static CTL_NOINLINE void report_counters(ctl_t *c)
{
    arrest_counter_t ctr[ARREST_CTR_COUNT];
    size_t n = counters_now(c, ctr);
    (void)arrest_counter_report_poll(&c->counters, c->hal->now_ms(c->hal->user), ctr, n,
                                     send_msg, c);
}

static int run_cycle(ctl_t *c)
{
    int decided = 0;
    if (c->ranging_active) {
        if (arrest_ranging_sweep_poll(&c->ranging) == 1) {
            report_ranging(c);
            c->ranging_active = 0;
            (void)arrest_cycle_start(&c->cycle);
        }
        return 0;
    }
    if (arrest_cycle_poll(&c->cycle) == 1) {
        c->hal->gpio_write(c->hal->user, CTL_PIN_LED_OBSTACLE, c->cycle.obstacle);
        report_decision(c);
        c->decisions++;
        decided = 1;
        if (c->set.ranging_every > 0u && c->decisions % c->set.ranging_every == 0u) {
            c->ranging_pending = 1;
        }
    }
    /* ranging needs the robot standing still: at the start of the next scan phase */
    if (c->ranging_pending && c->cycle.phase == ARREST_CYCLE_SCAN) {
        (void)arrest_cycle_stop(&c->cycle);
        if (arrest_ranging_sweep_start(&c->ranging) == ARREST_OK) {
            c->ranging_active = 1;
        } else {
            (void)arrest_cycle_start(&c->cycle);
        }
        c->ranging_pending = 0;
    }
    return decided;
}

int ctl_step(ctl_t *c)
{
    const ctl_hal_t *h = c->hal;
    uint8_t buf[64];
    size_t n;
    int decided;
    /* fed by the loop alone: a hang anywhere below resets the MCU */
    if (c->set.watchdog_ms > 0u && h->watchdog_kick != NULL) {
        h->watchdog_kick(h->user);
    }
    while ((n = h->serial_read(h->user, buf, sizeof(buf))) > 0u) {
        (void)arrest_link_input(&c->link, buf, n);
    }
    if (arrest_link_poll(&c->link) == ARREST_ERR_TIMEOUT) {
        c->link_drops++;
    }
    if (c->config_pending) {
        c->config_pending = send_msg(c, &c->config_answer) != ARREST_OK;
    }
    decided = run_cycle(c);
    report_counters(c);
    if (h->now_ms(h->user) - c->t_beat_ms >= BEAT_MS) {
        c->t_beat_ms += BEAT_MS;
        c->led_heartbeat = (uint8_t)!c->led_heartbeat;
        h->gpio_write(h->user, CTL_PIN_LED_HEARTBEAT, c->led_heartbeat);
    }
    return decided;
}
