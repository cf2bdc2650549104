/*
 * ARREST TrackBot controller (the mbed NXP LPC1768 of Section VI-A, Table I), mbed OS 6.
 *
 * It runs libarrest's decision cycle (arrest_cycle_*: docs/firmware.md "Decision cycle and
 * movement"): every 6 s one antenna revolution of 2 s, stepped through the EasyDriver, binning
 * the RSSI records the radio MCU (OpenMote, ports/riot/radio) sends over the HDLC link; then the
 * tracker's decision (CANE + CAST, Pragmatic by default, the prototype's gains: dt = 4 s); then a
 * rotation pulse and a forward pulse on the L298N, the forward pulse cut as soon as the HC-SR04
 * sees an obstacle closer than 10 cm. Optionally, every N decisions, a TDoA ranging sweep
 * (Section IX-B) gives a ground-truth distance and bearing, printed on the console.
 *
 * This file only fills arrest_platform_t with mbed drivers and moves bytes; every algorithm and
 * state machine is the library's. Pins: pins.h. Settings: mbed_app.json.
 */
#include "mbed.h"

#include <string.h>

#include "arrest/arrest.h"

#include "pins.h"

#ifdef ARREST_CONTROLLER_PATTERN_HEADER
/* A measured antenna pattern, compiled in (CMake option ARREST_PATTERN_HEADER): the header
 * defines arrest_pattern_angle_deg[] (strictly increasing, within [-180, 180]) and
 * arrest_pattern_gain_db[] of equal length (docs/model.md). */
#include ARREST_CONTROLLER_PATTERN_HEADER
#endif

using namespace std::chrono_literals;

namespace {

/* ------------------------------------------------------------------------- hardware */

BufferedSerial radio(PIN_RADIO_TX, PIN_RADIO_RX, 115200);

DigitalOut step_pin(PIN_STEPPER_STEP, 0);
DigitalOut dir_pin(PIN_STEPPER_DIR, 0);
DigitalOut stepper_en_n(PIN_STEPPER_EN_N, 1);

PwmOut pwm_left(PIN_MOTOR_L_PWM);
PwmOut pwm_right(PIN_MOTOR_R_PWM);
DigitalOut in1(PIN_MOTOR_L_IN1, 0);
DigitalOut in2(PIN_MOTOR_L_IN2, 0);
DigitalOut in3(PIN_MOTOR_R_IN3, 0);
DigitalOut in4(PIN_MOTOR_R_IN4, 0);

DigitalOut sonar_trig(PIN_SONAR_TRIG, 0);
InterruptIn sonar_echo(PIN_SONAR_ECHO);
Timer echo_timer;
Ticker sonar_ticker;

DigitalOut led_heartbeat(PIN_LED_HEARTBEAT, 0);
DigitalOut led_rssi(PIN_LED_RSSI, 0);
DigitalOut led_motors(PIN_LED_MOTORS, 0);
DigitalOut led_obstacle(PIN_LED_OBSTACLE, 0);

/* The HC-SR04's last echo, written by the interrupts. */
volatile uint32_t echo_width_us;
volatile uint32_t echo_time_ms;
volatile bool echo_seen;

/* HC-SR04: a pulse this long (or none) means nothing within its 4 m (it times out at ~38 ms). */
constexpr uint32_t ECHO_MAX_US = 25000;

/* ------------------------------------------------------------------------- ARREST state */

arrest_platform_t plat;
arrest_link_t link;
arrest_antenna_t antenna;
arrest_pattern_t pattern;
arrest_tracker_t tracker;
arrest_cycle_t cycle;
arrest_ranging_sweep_t ranging;

bool ranging_pending;
bool ranging_active;
uint32_t records_in;
uint32_t records_refused;
uint32_t bad_msgs;
uint32_t link_drops;

uint32_t now_ms()
{
    /* 64-bit ms since boot, truncated: wraps at 2^32 like every ARREST clock */
    return static_cast<uint32_t>(Kernel::Clock::now().time_since_epoch().count());
}

/* ------------------------------------------------------------------------- platform callbacks */

uint32_t plat_clock_ms(void *)
{
    return now_ms();
}

void plat_stepper_dir(void *, int dir)
{
    int ccw = (dir == ARREST_DIR_CCW);
    dir_pin = MBED_CONF_APP_STEPPER_INVERT ? !ccw : ccw;
    wait_us(1); /* A3967: DIR set-up time before the STEP edge (200 ns) */
}

void plat_stepper_step(void *)
{
    /* A3967: STEP high and low for at least 1 us each */
    step_pin = 1;
    wait_us(2);
    step_pin = 0;
    wait_us(2);
}

arrest_err_t plat_uart_write(void *, const uint8_t *data, size_t len)
{
    /* blocking: waits for room in the transmit buffer */
    ssize_t n = radio.write(data, len);
    return (n == static_cast<ssize_t>(len)) ? ARREST_OK : ARREST_ERR_STATE;
}

void motor_side(PwmOut &pwm, DigitalOut &a, DigitalOut &b, int16_t permille)
{
    int16_t mag = permille < 0 ? static_cast<int16_t>(-permille) : permille;
    if (mag > ARREST_DUTY_FULL) {
        mag = ARREST_DUTY_FULL;
    }
    a = permille > 0;
    b = permille < 0;
    pwm.write(static_cast<float>(mag) / static_cast<float>(ARREST_DUTY_FULL));
}

void plat_motors_pwm(void *, int16_t left, int16_t right)
{
    motor_side(pwm_left, in1, in2, left);
    motor_side(pwm_right, in3, in4, right);
    led_motors = (left != 0 || right != 0);
}

arrest_err_t plat_ultrasonic_mm(void *, uint16_t *range_mm)
{
    uint32_t width;
    uint32_t at;
    bool seen;
    core_util_critical_section_enter();
    width = echo_width_us;
    at = echo_time_ms;
    seen = echo_seen;
    core_util_critical_section_exit();
    /* a reading older than three trigger periods: the sensor is not answering */
    if (!seen || now_ms() - at > 3u * MBED_CONF_APP_SONAR_PERIOD_MS) {
        return ARREST_ERR_TIMEOUT;
    }
    if (width == 0 || width >= ECHO_MAX_US) {
        return ARREST_ERR_RANGE; /* no echo: nothing in front */
    }
    /* there and back at 343 m/s: mm = us * 0.343 / 2 */
    *range_mm = static_cast<uint16_t>((width * 343u) / 2000u);
    return ARREST_OK;
}

/* ------------------------------------------------------------------------- HC-SR04 interrupts */

void sonar_trigger()
{
    sonar_trig = 1;
    wait_us(10); /* HC-SR04: a 10 us trigger pulse */
    sonar_trig = 0;
}

void sonar_rise()
{
    echo_timer.reset();
    echo_timer.start();
}

void sonar_fall()
{
    echo_timer.stop();
    echo_width_us = static_cast<uint32_t>(echo_timer.elapsed_time().count());
    echo_time_ms = now_ms();
    echo_seen = true;
}

/* ------------------------------------------------------------------------- messages */

arrest_err_t send_msg(void *, const arrest_msg_t *msg)
{
    uint8_t buf[ARREST_PROTO_MAX];
    arrest_err_t n = arrest_proto_encode(msg, buf, sizeof(buf));
    if (n < 0) {
        return n;
    }
    return arrest_link_send(&link, buf, static_cast<size_t>(n));
}

void deliver(void *, const uint8_t *payload, uint16_t len)
{
    arrest_msg_t m;
    if (arrest_proto_decode(payload, len, &m) != ARREST_OK) {
        bad_msgs++;
        return;
    }
    switch (m.id) {
    case ARREST_MSG_RSSI:
        records_in++;
        led_rssi = !led_rssi;
        /* binned at the angle of their reception time, during the scan phase only; refused
         * (heard outside the revolution, other sweep, moving) otherwise */
        if (ranging_active || arrest_cycle_message(&cycle, &m) != ARREST_OK) {
            records_refused++;
        }
        break;
    case ARREST_MSG_TIME_RESP:
        (void)arrest_cycle_message(&cycle, &m); /* the radio's clock, and its heartbeat */
        break;
    case ARREST_MSG_RANGE_RESULT:
        (void)arrest_cycle_message(&cycle, &m); /* heard */
        if (ranging_active) {
            (void)arrest_ranging_sweep_result(&ranging, &m.u.range_result);
        }
        break;
    case ARREST_MSG_STATUS:
        (void)arrest_cycle_message(&cycle, &m); /* heard */
        if (m.u.status.source == ARREST_STATUS_SRC_APP) {
            printf("radio MCU started (protocol version %lu)\n",
                   static_cast<unsigned long>(m.u.status.value));
        }
        break;
    default:
        bad_msgs++; /* controller -> radio messages never come this way */
        break;
    }
}

/* ------------------------------------------------------------------------- reports */

void report_decision()
{
    const arrest_tracker_result_t &r = cycle.res;
    const arrest_move_plan_t &p = cycle.plan;
    if (!MBED_CONF_APP_REPORT) {
        return;
    }
    printf("period %lu: %u samples, aoa %.1f deg, d %.2f m, turn %.1f deg, v %.3f m/s"
           " | rotate %lu ms @%d, forward %lu ms @%d, flags 0x%lx | records %lu (refused %lu),"
           " obstacle stops %lu, link drops %lu, link-silence stops %lu, timed %lu\n",
           static_cast<unsigned long>(r.period), static_cast<unsigned>(cycle.sweep.n_valid),
           static_cast<double>(r.aoa_obs_deg), static_cast<double>(r.d_obs_m),
           static_cast<double>(r.turn_deg), static_cast<double>(r.v_f_cmd_mps),
           static_cast<unsigned long>(p.rot_on_ms), p.rot_duty,
           static_cast<unsigned long>(p.fwd_on_ms), p.fwd_duty,
           static_cast<unsigned long>(r.flags | (p.flags << 8)),
           static_cast<unsigned long>(records_in), static_cast<unsigned long>(records_refused),
           static_cast<unsigned long>(cycle.obstacle_stops),
           static_cast<unsigned long>(link_drops), static_cast<unsigned long>(cycle.link_stops),
           static_cast<unsigned long>(cycle.scan.timed));
}

void report_ranging()
{
    const arrest_ranging_result_t &r = ranging.result;
    if (r.err != ARREST_OK) {
        printf("ranging: no valid orientation (%s), %u retries\n", arrest_strerror(r.err),
               static_cast<unsigned>(r.retries));
        return;
    }
    printf("ranging: %.2f m at %.1f deg (TDoA %lu us, %u of %u orientations, %u retries,"
           " %u outliers)\n",
           static_cast<double>(r.distance_m), static_cast<double>(r.angle_deg),
           static_cast<unsigned long>(r.tdoa_min_us), static_cast<unsigned>(r.n_valid),
           static_cast<unsigned>(ranging.cfg.orientations), static_cast<unsigned>(r.retries),
           static_cast<unsigned>(r.outliers));
}

void fail(const char *what, arrest_err_t err)
{
    plat_motors_pwm(nullptr, 0, 0);
    printf("arrest controller: %s: %s\n", what, arrest_strerror(err));
    for (;;) {
        led_obstacle = !led_obstacle;
        ThisThread::sleep_for(200ms);
    }
}

} // namespace

int main()
{
    arrest_tracker_config_t tc;
    arrest_err_t err;

    pwm_left.period_us(MBED_CONF_APP_MOTOR_PWM_PERIOD_US);
    pwm_right.period_us(MBED_CONF_APP_MOTOR_PWM_PERIOD_US);
    plat_motors_pwm(nullptr, 0, 0);
    stepper_en_n = 0;

    sonar_echo.rise(&sonar_rise);
    sonar_echo.fall(&sonar_fall);
    sonar_ticker.attach(&sonar_trigger, std::chrono::milliseconds(MBED_CONF_APP_SONAR_PERIOD_MS));

    plat.clock_ms = plat_clock_ms;
    plat.stepper_dir = plat_stepper_dir;
    plat.stepper_step = plat_stepper_step;
    plat.uart_write = plat_uart_write;
    plat.motors_pwm = plat_motors_pwm;
    plat.ultrasonic_mm = plat_ultrasonic_mm;

    printf("ARREST TrackBot controller, libarrest %s, gains '%s'\n", ARREST_VERSION,
           arrest_gains_builtin_design());

#ifdef ARREST_CONTROLLER_PATTERN_HEADER
    err = arrest_pattern_resample(
        &pattern, arrest_pattern_angle_deg, arrest_pattern_gain_db,
        static_cast<uint32_t>(sizeof(arrest_pattern_gain_db) / sizeof(arrest_pattern_gain_db[0])));
#else
    err = arrest_pattern_model(&pattern); /* Table I's antenna, modelled (docs/model.md) */
#endif
    if (err != ARREST_OK) {
        fail("antenna pattern", err);
    }
    err = arrest_tracker_config_default(&tc, MBED_CONF_APP_STRATEGY);
    if (err == ARREST_OK) {
        tc.pathloss.p_ref_dbm = ARREST_R(MBED_CONF_APP_PREF_DBM);
        tc.pathloss.eta = ARREST_R(MBED_CONF_APP_ETA);
        err = arrest_tracker_init(&tracker, &tc, &pattern);
    }
    if (err != ARREST_OK) {
        fail("tracker", err);
    }
    err = arrest_link_init(&link, nullptr, &plat, deliver, nullptr);
    if (err == ARREST_OK) {
        /* the antenna starts pointing straight ahead (bin N/2: 0 degrees in R_F) */
        err = arrest_antenna_init(&antenna, &plat, ARREST_SWEEP_BINS / 2);
    }
    if (err != ARREST_OK) {
        fail("link / antenna", err);
    }
    /* refuses a tracker whose dt is not the cycle's 4 s: build with GAINS_DESIGN=prototype.
     * TIME_REQ heartbeat every 100 ms, motors stop after 300 ms of radio silence; records still
     * queued on the link when the revolution ends are binned for another 150 ms */
    arrest_cycle_config_t cc = ARREST_CYCLE_CONFIG_INIT;
    cc.grace_ms = MBED_CONF_APP_SCAN_GRACE_MS;
    cc.max_step_hz = MBED_CONF_APP_STEPPER_MAX_HZ;
    cc.ramp_permille_per_ms = MBED_CONF_APP_MOTOR_RAMP_PERMILLE_PER_MS;
    err = arrest_cycle_init(&cycle, &cc, nullptr, &antenna, &tracker, send_msg, nullptr);
    if (err != ARREST_OK) {
        fail("decision cycle", err);
    }
    err = arrest_ranging_sweep_init(&ranging, nullptr, &antenna, send_msg, nullptr);
    if (err != ARREST_OK) {
        fail("ranging sweep", err);
    }
    err = arrest_cycle_start(&cycle);
    if (err != ARREST_OK) {
        fail("cycle start", err);
    }

    uint32_t decisions = 0;
    uint32_t t_beat = now_ms();
#if DEVICE_WATCHDOG
    /* started only once everything is up: an init failure stays in fail() (motors off, LED) */
    if (MBED_CONF_APP_WATCHDOG_MS > 0) {
        Watchdog::get_instance().start(MBED_CONF_APP_WATCHDOG_MS);
    }
#endif
    for (;;) {
#if DEVICE_WATCHDOG
        /* fed by the loop alone: a hang anywhere below resets the MCU; main() sets duty 0
         * first. Between reset and that, the pins are inputs with the LPC1768's reset pull-ups:
         * the L298N enables need external pull-downs (ports/mbed/README.md) */
        Watchdog::get_instance().kick();
#endif
        uint8_t buf[64];
        while (radio.readable()) {
            ssize_t n = radio.read(buf, sizeof(buf));
            if (n <= 0) {
                break;
            }
            (void)arrest_link_input(&link, buf, static_cast<size_t>(n));
        }
        if (arrest_link_poll(&link) == ARREST_ERR_TIMEOUT) {
            link_drops++;
        }

        if (ranging_active) {
            if (arrest_ranging_sweep_poll(&ranging) == 1) {
                report_ranging();
                ranging_active = false;
                (void)arrest_cycle_start(&cycle);
            }
        } else {
            if (arrest_cycle_poll(&cycle) == 1) {
                led_obstacle = cycle.obstacle;
                report_decision();
                decisions++;
                if (MBED_CONF_APP_RANGING_EVERY > 0 &&
                    decisions % static_cast<uint32_t>(MBED_CONF_APP_RANGING_EVERY) == 0) {
                    ranging_pending = true;
                }
            }
            /* ranging needs the robot standing still: at the start of the next scan phase */
            if (ranging_pending && cycle.phase == ARREST_CYCLE_SCAN) {
                (void)arrest_cycle_stop(&cycle);
                if (arrest_ranging_sweep_start(&ranging) == ARREST_OK) {
                    ranging_active = true;
                } else {
                    (void)arrest_cycle_start(&cycle);
                }
                ranging_pending = false;
            }
        }

        if (now_ms() - t_beat >= 500u) {
            t_beat += 500u;
            led_heartbeat = !led_heartbeat;
        }
        /* one antenna step slot is 10 ms: poll every millisecond */
        ThisThread::sleep_for(1ms);
    }
}
