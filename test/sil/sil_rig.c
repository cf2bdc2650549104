/*
 * The software-in-the-loop rig (sil_rig.h).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "arrest/dare.h"
#include "sil_rig.h"

/* 115200 baud 8N1: 11.52 bytes per millisecond */
#define LINE_BYTES_PER_MS 11.52
/* The LPC1768's mbed buffers (mbed_app.json: uart-serial-rxbuf-size, -txbuf-size). */
#define CTL_RXBUF 512u
#define CTL_TXBUF 256u
/* The Leader's beacons (ports/riot/beacon: 200 packets/s). */
#define BEACON_MS 5u
/* From the watchdog's reset to main() running again. */
#define BOOT_MS 20u

/* ------------------------------------------------------------------ the serial line */

static void fifo_init(sil_fifo_t *f, size_t cap)
{
    memset(f, 0, sizeof(*f));
    f->cap = cap;
}

static void fifo_put(sil_fifo_t *f, const uint8_t *d, size_t n)
{
    size_t i;
    for (i = 0; i < n; i++) {
        if (f->len == f->cap) {
            f->drops++;
            continue;
        }
        f->buf[(f->head + f->len) % sizeof(f->buf)] = d[i];
        f->len++;
    }
}

static size_t fifo_get(sil_fifo_t *f, uint8_t *d, size_t cap)
{
    size_t n = 0;
    while (n < cap && f->len > 0u) {
        d[n++] = f->buf[f->head];
        f->head = (f->head + 1u) % sizeof(f->buf);
        f->len--;
    }
    return n;
}

/* Up to the line's rate, bytes from `from` (the sender's UART buffer) out of the wire. */
static size_t line_take(sil_fifo_t *from, double rate, uint8_t *d, size_t cap)
{
    size_t n;
    from->credit += rate;
    n = (size_t)from->credit;
    if (n > cap) {
        n = cap;
    }
    n = fifo_get(from, d, n);
    from->credit -= (double)n;
    if (from->len == 0u && from->credit > rate) {
        from->credit = rate; /* an idle line stores no credit */
    }
    return n;
}

static void radio_write(void *u, const uint8_t *data, size_t len)
{
    sil_rig_t *g = u;
    fifo_put(&g->r2c_line, data, len);
}

/* ------------------------------------------------------------------ ctl_hal_t */

static uint32_t h_now(void *u)
{
    const sil_rig_t *g = u;
    return g->t_ms - g->boot_ms; /* ms since the controller's boot */
}

static void h_delay(void *u, uint32_t us)
{
    (void)u;
    (void)us;
}

static size_t h_read(void *u, uint8_t *buf, size_t cap)
{
    sil_rig_t *g = u;
    return fifo_get(&g->c_rx, buf, cap);
}

static arrest_err_t h_write(void *u, const uint8_t *data, size_t len)
{
    sil_rig_t *g = u;
    if (g->c2r.cap - g->c2r.len < len) {
        return ARREST_ERR_STATE;
    }
    fifo_put(&g->c2r, data, len);
    return ARREST_OK;
}

/* The L298N: a side drives at its PWM duty in the direction of its input pins; both pins equal
 * (brake) or a duty of 0 is no drive. */
static void motors_update(sil_rig_t *g)
{
    int l = g->pins[CTL_PIN_L_IN1] - g->pins[CTL_PIN_L_IN2];
    int r = g->pins[CTL_PIN_R_IN3] - g->pins[CTL_PIN_R_IN4];
    g->world.duty[0] = (int16_t)(l * (int)g->pwm[0]);
    g->world.duty[1] = (int16_t)(r * (int)g->pwm[1]);
}

static void h_pwm(void *u, int ch, uint16_t permille)
{
    sil_rig_t *g = u;
    g->pwm[ch == CTL_PWM_LEFT ? 0 : 1] = permille;
    motors_update(g);
}

static void h_gpio(void *u, ctl_pin_t pin, int level)
{
    sil_rig_t *g = u;
    int rising = pin == CTL_PIN_STEP && level && !g->pins[CTL_PIN_STEP];
    g->pins[pin] = level != 0;
    if (rising && !g->pins[CTL_PIN_STEPPER_EN_N]) {
        /* the EasyDriver steps on STEP's rising edge, in DIR's direction (not inverted) */
        sil_world_step(&g->world, g->pins[CTL_PIN_DIR] ? ARREST_DIR_CCW : ARREST_DIR_CW);
        g->steps_this_ms++;
    }
    motors_update(g);
}

static arrest_err_t h_sonar(void *u, uint32_t *width_us, uint32_t *age_ms)
{
    (void)u;
    *width_us = 0u; /* open ground: never an echo */
    *age_ms = 10u;
    return ARREST_OK;
}

static void h_wdt_start(void *u, uint32_t ms)
{
    sil_rig_t *g = u;
    g->wdt_on = 1;
    g->wdt_timeout_ms = ms;
    g->wdt_kick_ms = g->t_ms;
}

static void h_wdt_kick(void *u)
{
    sil_rig_t *g = u;
    g->wdt_kick_ms = g->t_ms;
}

static arrest_err_t h_flash_read(void *u, uint32_t off, uint8_t *buf, size_t len)
{
    const sil_rig_t *g = u;
    return simflash_read(&g->flash, off, buf, len);
}

static arrest_err_t h_flash_write(void *u, uint32_t off, const uint8_t *data, size_t len)
{
    sil_rig_t *g = u;
    return simflash_write(&g->flash, off, data, len);
}

static int h_index(void *u)
{
    const sil_rig_t *g = u;
    return sil_world_index(&g->world);
}

static uint32_t h_rx_overruns(void *u)
{
    const sil_rig_t *g = u;
    return g->c_rx.drops;
}

static void h_log(void *u, const char *line)
{
    sil_rig_t *g = u;
    g->warnings += strncmp(line, "warning:", 8) == 0;
    if (g->log != NULL) {
        fprintf(g->log, "%9.3f s: %s\n", (double)g->t_ms / 1000.0, line);
    }
}

/* ------------------------------------------------------------------ set-up */

double sil_chassis_speed(const sil_params_t *p)
{
    double dt = (double)(p->scan_ms + p->rotate_ms + p->translate_ms) / 1000.0;
    return p->vf_max_mps * dt / ((double)p->translate_ms / 1000.0);
}

/* The study's chassis: fast enough to turn 180 degrees within the rotation window and to drive
 * v_F^max delta t within the translation window, at full duty. */
static void rig_settings(sil_rig_t *g, const sil_params_t *p)
{
    ctl_settings_t *s = &g->set;
    ctl_settings_default(s);
    s->p_ref_dbm = -40.0f; /* the channel's P_ref and eta: a calibrated path loss */
    s->eta = (float)g->world.cfg.chan->eta;
    s->watchdog_ms = p->watchdog_ms;
    s->cycle.scan_ms = p->scan_ms;
    s->cycle.rotate_ms = p->rotate_ms;
    s->cycle.translate_ms = p->translate_ms;
    /* the study's fast antenna platform turns at N / scan_ms steps/s (333 at 600 ms), above the
     * controller's assumed start-stop rate (200): its motor is taken to start and stop at its
     * revolution's own rate, so that the ramp engages only above it (a catch-up after a stall).
     * With the controller's 200 steps/s the 600 ms revolution takes 646 ms (docs/firmware.md) */
    if ((uint32_t)ARREST_SWEEP_BINS * 1000u > (uint32_t)s->cycle.ramp_start_hz * p->scan_ms) {
        s->cycle.ramp_start_hz =
            (uint16_t)(((uint32_t)ARREST_SWEEP_BINS * 1000u + p->scan_ms - 1u) / p->scan_ms);
    }
    /* the whole period: the Leader moves all of it */
    s->cycle.dt_s = (arrest_real_t)(p->scan_ms + p->rotate_ms + p->translate_ms) / ARREST_R(1000.0);
    (void)arrest_move_calib_default(&g->cal);
    g->cal.rot_deg_per_s = (arrest_real_t)(180.0 * 1000.0 / p->rotate_ms);
    g->cal.fwd_speed_mps[1] = (arrest_real_t)sil_chassis_speed(p);
    s->calib = &g->cal;
    s->gains = &g->gains;
    s->pattern = &g->pattern;
}

static int rig_gains(sil_rig_t *g, const sil_params_t *p, double dt)
{
    double k[3][3];
    double l[3][3];
    int i;
    int j;
    if (arrest_dare_arrest_gains(ARREST_DARE_PRAGMATIC, dt, p->vl_max_mps, p->vf_max_mps, k, l,
                                 NULL) != ARREST_OK) {
        fprintf(stderr, "sil: no gains for dt %g s, v_L^max %g, v_F^max %g\n", dt,
                p->vl_max_mps, p->vf_max_mps);
        return -1;
    }
    memset(&g->gains, 0, sizeof(g->gains));
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            g->gains.K[i][j] = (arrest_real_t)k[i][j];
            g->gains.L[i][j] = (arrest_real_t)l[i][j];
        }
    }
    g->gains.dt_s = (arrest_real_t)dt;
    g->gains.v_l_max_mps = (arrest_real_t)p->vl_max_mps;
    g->gains.v_f_max_mps = (arrest_real_t)p->vf_max_mps;
    g->gains.strategy = ARREST_STRATEGY_PRAGMATIC;
    return 0;
}

static void boot_controller(sil_rig_t *g)
{
    g->boot_ms = g->t_ms;
    g->reboot_at = 0;
    memset(g->pins, 0, sizeof(g->pins));
    g->pins[CTL_PIN_STEPPER_EN_N] = 1;
    g->pwm[0] = g->pwm[1] = 0;
    motors_update(g);
    fifo_init(&g->c2r, CTL_TXBUF);
    fifo_init(&g->c_rx, CTL_RXBUF);
    g->set.boot_nonce = 0xC0000000u + g->st.wdt_resets * 0x9E3779B9u; /* differs per boot */
    if (ctl_init(&g->ctl, &g->hal, &g->set) != ARREST_OK) {
        fprintf(stderr, "sil: the controller failed to start: %s\n",
                g->ctl.fail_what != NULL ? g->ctl.fail_what : "?");
    }
}

int sil_rig_init(sil_rig_t *g, const sil_params_t *p, uint64_t seed, emu_setup_t *leader,
                 synth_config_t *chan, synth_pattern_t *spat)
{
    sil_world_config_t wc;
    const ctl_hal_t hal = { NULL, h_now, h_delay, h_read, h_write, h_pwm, h_gpio, h_sonar,
                            h_wdt_start, h_wdt_kick, h_log, h_flash_read, h_flash_write,
                            NULL, h_index, h_rx_overruns };
    FILE *log = g->log;
    simflash_t flash = g->flash; /* the flash survives: the caller may preset it */
    memset(g, 0, sizeof(*g));
    g->log = log;
    g->flash = flash;
    if (synth_channel_preset(p->env, chan) != 0) {
        fprintf(stderr, "sil: unknown channel preset '%s'\n", p->env);
        return -1;
    }
    leader->vl_max_mps = p->vl_max_mps;
    memset(&wc, 0, sizeof(wc));
    wc.leader = leader;
    wc.leader_period_ms = 3000u;
    wc.chan = chan;
    wc.spat = spat;
    wc.v_full_mps = sil_chassis_speed(p) * (1.0 + p->cal_error);
    wc.rot_full_dps = 180.0 * 1000.0 / p->rotate_ms * (1.0 + p->cal_error);
    wc.sweep_ms = 3000u;
    sil_world_init(&g->world, &wc, seed);
    sil_radio_init(&g->radio, 77000u, radio_write, g);
    fifo_init(&g->r2c_line, sizeof(g->r2c_line.buf));
    g->bytes_per_ms = LINE_BYTES_PER_MS;
    g->d_th_m = 5.0;
    g->hal = hal;
    g->hal.user = g;
    if (arrest_pattern_model(&g->pattern) != ARREST_OK ||
        rig_gains(g, p, (double)(p->scan_ms + p->rotate_ms + p->translate_ms) / 1000.0) != 0) {
        return -1;
    }
    rig_settings(g, p);
    g->st.min_step_gap_ms = UINT32_MAX;
    boot_controller(g);
    return g->ctl.fail_what != NULL ? -1 : 0;
}

/* ------------------------------------------------------------------ running */

static void line_service(sil_rig_t *g)
{
    uint8_t buf[64];
    size_t n;
    n = line_take(&g->c2r, g->bytes_per_ms, buf, sizeof(buf));
    if (n > 0u && !g->line_cut) {
        sil_radio_input(&g->radio, buf, n);
    }
    n = line_take(&g->r2c_line, g->bytes_per_ms, buf, sizeof(buf));
    if (n > 0u && !g->line_cut && g->reboot_at == 0u) {
        fifo_put(&g->c_rx, buf, n);
    }
}

static void record_decision(sil_rig_t *g)
{
    sil_stats_t *s = &g->st;
    double d;
    double beta;
    sil_world_truth(&g->world, &d, &beta);
    if (s->decisions < 4096u) {
        s->dist[s->decisions] = d;
        s->n_valid[s->decisions] = g->ctl.cycle.sweep.n_valid;
        s->dec_ms[s->decisions] = g->t_ms;
    }
    s->decisions++;
    s->within += d <= g->d_th_m;
    s->d_sum += d;
    s->d_max = d > s->d_max ? d : s->d_max;
    s->valid_sum += g->ctl.cycle.sweep.n_valid;
}

static void record_tick(sil_rig_t *g)
{
    sil_stats_t *s = &g->st;
    if (g->steps_this_ms > 0u) {
        if (s->last_step_ms > 0u && g->t_ms - s->last_step_ms < s->min_step_gap_ms) {
            s->min_step_gap_ms = g->t_ms - s->last_step_ms;
        }
        s->last_step_ms = g->t_ms;
        s->max_steps_ms = g->steps_this_ms > s->max_steps_ms ? g->steps_this_ms : s->max_steps_ms;
        g->steps_this_ms = 0;
    }
    if (!sil_rig_motors_off(g)) {
        s->motors_last_on_ms = g->t_ms;
    }
    if (g->t_ms % 100u == 0u) {
        double d;
        double beta;
        sil_world_truth(&g->world, &d, &beta);
        s->samples++;
        s->samples_within += d <= g->d_th_m;
    }
}

void sil_rig_reset_controller(sil_rig_t *g)
{
    g->wdt_on = 0;
    memset(g->pins, 0, sizeof(g->pins));
    g->pwm[0] = g->pwm[1] = 0;
    motors_update(g);
    g->hung = 0;
    g->reboot_at = g->t_ms + BOOT_MS;
    fifo_init(&g->c_rx, CTL_RXBUF);
    fifo_init(&g->c2r, CTL_TXBUF);
}

/* The watchdog: not kicked for its timeout, it resets the MCU. Until main() runs again the
 * pins are inputs and the L298N enables' pull-downs hold the motors off. */
static void watchdog_service(sil_rig_t *g)
{
    if (g->reboot_at != 0u) {
        if (g->t_ms >= g->reboot_at) {
            boot_controller(g);
        }
        return;
    }
    if (g->wdt_on && g->t_ms - g->wdt_kick_ms > g->wdt_timeout_ms) {
        g->st.wdt_resets++;
        sil_rig_reset_controller(g);
    }
}

void sil_rig_tick(sil_rig_t *g)
{
    int rssi;
    g->t_ms++;
    sil_world_tick(&g->world);
    sil_radio_tick(&g->radio);
    if (g->t_ms % BEACON_MS == 0u && sil_world_beacon(&g->world, &rssi)) {
        sil_radio_beacon(&g->radio, rssi);
    }
    line_service(g);
    if (g->reboot_at == 0u && !g->hung && ctl_step(&g->ctl) == 1) {
        record_decision(g);
    }
    watchdog_service(g);
    record_tick(g);
}

void sil_rig_run(sil_rig_t *g, uint32_t decisions, uint32_t max_ms)
{
    uint32_t t_end = g->t_ms + max_ms;
    while (g->st.decisions < decisions && g->t_ms < t_end) {
        sil_rig_tick(g);
    }
}

int sil_rig_motors_off(const sil_rig_t *g)
{
    return g->world.duty[0] == 0 && g->world.duty[1] == 0;
}
