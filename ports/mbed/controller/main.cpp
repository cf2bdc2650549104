/*
 * ARREST TrackBot controller (the mbed NXP LPC1768 of Section VI-A, Table I), mbed OS 6: the
 * board glue.
 *
 * The application logic is controller.c (controller.h): the decision cycle, the HDLC link to the
 * radio MCU (OpenMote, ports/riot/radio), ranging sweeps, reports, LEDs, watchdog feeding. This
 * file only gives it the hardware through ctl_hal_t (the serial port, PWM, GPIO, clock, sonar,
 * watchdog, console) and runs its loop; the software-in-the-loop test builds the same logic for
 * the host against simulated devices. Pins: pins.h. Settings: mbed_app.json.
 */
#include "mbed.h"
#include "hal/us_ticker_api.h"

#include <time.h>

#include <string.h>

#include "controller.h"
#include "pins.h"

using namespace std::chrono_literals;

namespace {

/* ------------------------------------------------------------------------- hardware */

/* The radio UART through two rings of this file (512 bytes in, 256 out, as BufferedSerial had),
 * filled and drained by the UART's own interrupts (UnbufferedSerial, whose read and write take no
 * lock and may run in an interrupt).
 * Not BufferedSerial: when its receive buffer is full it stops reading, and the UART then loses
 * bytes in hardware, uncounted; here a byte that finds the receive ring full is dropped and
 * counted (uart_rx_overruns in STATUS). */
UnbufferedSerial radio(PIN_RADIO_TX, PIN_RADIO_RX, 115200);
constexpr uint32_t RX_RING = 512; /* powers of two: the indices run freely */
constexpr uint32_t TX_RING = 256;
uint8_t rx_ring[RX_RING];
volatile uint32_t rx_head;     /* written by the receive interrupt only */
volatile uint32_t rx_tail;     /* written by the main loop only */
volatile uint32_t rx_overruns; /* bytes the receive ring refused */
uint8_t tx_ring[TX_RING];
volatile uint32_t tx_head;     /* written by the main loop, in a critical section */
volatile uint32_t tx_tail;     /* written by the transmit interrupt (or its priming call) */
volatile bool tx_irq_on;

void radio_rx_irq()
{
    while (radio.readable()) {
        uint8_t c;
        (void)radio.read(&c, 1);
        uint32_t h = rx_head;
        if (h - rx_tail >= RX_RING) {
            rx_overruns = rx_overruns + 1u;
        } else {
            rx_ring[h % RX_RING] = c;
            rx_head = h + 1u;
        }
    }
}

/* as many bytes as the UART takes; off when the ring is empty (called in a critical section or
 * from the transmit interrupt) */
void radio_tx_irq()
{
    uint32_t t = tx_tail;
    while (t != tx_head && radio.writeable()) {
        uint8_t c = tx_ring[t % TX_RING];
        (void)radio.write(&c, 1);
        t++;
    }
    tx_tail = t;
    if (t == tx_head && tx_irq_on) {
        radio.attach(nullptr, SerialBase::TxIrq);
        tx_irq_on = false;
    }
}

DigitalOut step_pin(PIN_STEPPER_STEP, 0);
DigitalOut dir_pin(PIN_STEPPER_DIR, 0);
DigitalOut stepper_en_n(PIN_STEPPER_EN_N, 1);
DigitalOut in1(PIN_MOTOR_L_IN1, 0);
DigitalOut in2(PIN_MOTOR_L_IN2, 0);
DigitalOut in3(PIN_MOTOR_R_IN3, 0);
DigitalOut in4(PIN_MOTOR_R_IN4, 0);
DigitalOut led_heartbeat(PIN_LED_HEARTBEAT, 0);
DigitalOut led_rssi(PIN_LED_RSSI, 0);
DigitalOut led_motors(PIN_LED_MOTORS, 0);
DigitalOut led_obstacle(PIN_LED_OBSTACLE, 0);

/* in ctl_pin_t order */
DigitalOut *const pins[CTL_PIN_COUNT] = {
    &step_pin, &dir_pin,       &stepper_en_n, &in1,        &in2,          &in3,
    &in4,      &led_heartbeat, &led_rssi,     &led_motors, &led_obstacle,
};

PwmOut pwm_left(PIN_MOTOR_L_PWM);
PwmOut pwm_right(PIN_MOTOR_R_PWM);

DigitalOut sonar_trig(PIN_SONAR_TRIG, 0);
InterruptIn sonar_echo(PIN_SONAR_ECHO);
Timer echo_timer;

/* The antenna platform's index sensor (pins.h; used with index-sensor 1). Its interrupt latches
 * the edge into the mark, so that a mark narrower than a step is not missed between two reads. */
InterruptIn index_in(PIN_INDEX, MBED_CONF_APP_INDEX_ACTIVE_HIGH ? PullDown : PullUp);
volatile bool index_latched;
Ticker sonar_ticker;
Timeout sonar_pulse_end;

/* The main loop: ctl_step() every millisecond from an event queue (no sleep-and-poll loop). */
EventQueue queue(8 * EVENTS_EVENT_SIZE);

/* The console: log lines go into a bounded ring, drained from the loop without blocking it;
 * a line that does not fit is dropped and counted (log_drops, in the decision report). */
constexpr size_t LOG_RING = 1024;
char log_ring[LOG_RING];
size_t log_head;
size_t log_len;
uint32_t log_drops;
BufferedSerial console(CONSOLE_TX, CONSOLE_RX, MBED_CONF_PLATFORM_STDIO_BAUD_RATE);

/* The HC-SR04's last echo, written by the interrupts. */
volatile uint32_t echo_width_us;
volatile uint32_t echo_time_ms;
volatile bool echo_seen;

ctl_t ctl;

#if DEVICE_FLASH
/* The stored configuration (arrest/store.h): its two slots in the last two flash sectors (32 KB
 * each on the LPC1768), so that erasing one never touches the other. The image must end below
 * them (it takes about 75 KB of the 512 KB). */
FlashIAP flash;
bool flash_ok;
#endif

uint32_t now_ms()
{
    /* 64-bit ms since boot, truncated: wraps at 2^32 like every ARREST clock */
    return static_cast<uint32_t>(Kernel::Clock::now().time_since_epoch().count());
}

/* ------------------------------------------------------------------------- HC-SR04 interrupts */

void sonar_trigger_end()
{
    sonar_trig = 0;
}

void sonar_trigger()
{
    /* HC-SR04: a 10 us trigger pulse, ended by a timeout interrupt (no busy-wait in here) */
    sonar_trig = 1;
    sonar_pulse_end.attach(&sonar_trigger_end, 10us);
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

void index_edge()
{
    index_latched = true;
}

/* ------------------------------------------------------------------------- ctl_hal_t */

uint32_t hal_now_ms(void *)
{
    return now_ms();
}

void hal_delay_us(void *, uint32_t us)
{
    wait_us(static_cast<int>(us));
}

size_t hal_serial_read(void *, uint8_t *buf, size_t cap)
{
    uint32_t head = rx_head;
    uint32_t t = rx_tail;
    size_t n = 0;
    while (n < cap && t != head) {
        buf[n++] = rx_ring[t % RX_RING];
        t++;
    }
    rx_tail = t;
    return n;
}

arrest_err_t hal_serial_write(void *, const uint8_t *data, size_t len)
{
    /* into the transmit ring, whole or not at all: with the stop-and-wait link at most one data
     * frame (<= 37 bytes) and a few ACKs are queued, so it never fills; a refused write is
     * counted by the link and sent again (ARREST_ERR_STATE) */
    core_util_critical_section_enter();
    bool fits = TX_RING - (tx_head - tx_tail) >= len;
    if (fits) {
        for (size_t i = 0; i < len; i++) {
            tx_ring[(tx_head + i) % TX_RING] = data[i];
        }
        tx_head = tx_head + static_cast<uint32_t>(len);
        radio_tx_irq(); /* the UART may be idle: start it (its interrupt comes on emptying) */
        if (tx_tail != tx_head && !tx_irq_on) {
            tx_irq_on = true;
            radio.attach(&radio_tx_irq, SerialBase::TxIrq);
        }
    }
    core_util_critical_section_exit();
    return fits ? ARREST_OK : ARREST_ERR_STATE;
}

uint32_t hal_rx_overruns(void *)
{
    return rx_overruns;
}

void hal_pwm_write(void *, int channel, uint16_t permille)
{
    PwmOut &p = channel == CTL_PWM_LEFT ? pwm_left : pwm_right;
    p.write(static_cast<float>(permille) / static_cast<float>(ARREST_DUTY_FULL));
}

void hal_gpio_write(void *, ctl_pin_t pin, int level)
{
    *pins[pin] = level;
}

arrest_err_t hal_sonar_read(void *, uint32_t *width_us, uint32_t *age_ms)
{
    bool seen;
    core_util_critical_section_enter();
    *width_us = echo_width_us;
    *age_ms = now_ms() - echo_time_ms;
    seen = echo_seen;
    core_util_critical_section_exit();
    return seen ? ARREST_OK : ARREST_ERR_TIMEOUT;
}

void hal_watchdog_start(void *, uint32_t ms)
{
#if DEVICE_WATCHDOG
    /* between a reset and main(), the pins are inputs with the LPC1768's reset pull-ups: the
     * L298N enables need external pull-downs (ports/mbed/README.md) */
    Watchdog::get_instance().start(ms);
#else
    (void)ms;
#endif
}

void hal_watchdog_kick(void *)
{
#if DEVICE_WATCHDOG
    Watchdog::get_instance().kick();
#endif
}

void hal_log(void *, const char *line)
{
    size_t n = strlen(line);
    size_t i;
    if (n + 1u > LOG_RING - log_len) {
        log_drops++;
        return;
    }
    for (i = 0; i <= n; i++) {
        log_ring[(log_head + log_len + i) % LOG_RING] = i < n ? line[i] : '\n';
    }
    log_len += n + 1u;
}

uint32_t hal_dropped(void *)
{
    return log_drops;
}

/* 1 at the mark: the pin's level now, or an edge latched since the last read (read after every
 * step by the library, which looks for the rising edge of this value) */
int hal_index_read(void *)
{
    bool latched = core_util_atomic_exchange_bool(&index_latched, false);
    bool level = index_in.read() == (MBED_CONF_APP_INDEX_ACTIVE_HIGH ? 1 : 0);
    return (latched || level) ? 1 : 0;
}

/* As much of the ring as the console's transmit buffer takes now. */
void log_drain()
{
    while (log_len > 0u) {
        size_t chunk = LOG_RING - log_head < log_len ? LOG_RING - log_head : log_len;
        ssize_t n = console.write(&log_ring[log_head], chunk);
        if (n <= 0) {
            return;
        }
        log_head = (log_head + static_cast<size_t>(n)) % LOG_RING;
        log_len -= static_cast<size_t>(n);
    }
}

#if DEVICE_FLASH
uint32_t slot_addr(uint32_t slot)
{
    uint32_t end = flash.get_flash_start() + flash.get_flash_size();
    return end - (2u - slot) * flash.get_sector_size(end - 1u);
}

arrest_err_t hal_flash_read(void *, uint32_t off, uint8_t *buf, size_t len)
{
    uint32_t slot = off / ARREST_STORE_SLOT;
    if (!flash_ok || slot > 1u || len > ARREST_STORE_SLOT - off % ARREST_STORE_SLOT) {
        return ARREST_ERR_RANGE;
    }
    return flash.read(buf, slot_addr(slot) + off % ARREST_STORE_SLOT, len) == 0 ? ARREST_OK
                                                                                 : ARREST_ERR_STATE;
}

arrest_err_t hal_flash_write(void *, uint32_t off, const uint8_t *data, size_t len)
{
    /* one program page (1024 bytes on the LPC1768), word-aligned: the LPC176x flash driver
     * would allocate an aligned copy otherwise */
    static uint32_t page[1024u / 4u];
    uint32_t slot = off / ARREST_STORE_SLOT;
    uint32_t addr;
    uint32_t pg = flash.get_page_size();
    if (!flash_ok || slot > 1u || off % ARREST_STORE_SLOT != 0u || len > ARREST_STORE_SLOT ||
        pg == 0u || pg > sizeof(page)) {
        return ARREST_ERR_RANGE;
    }
    addr = slot_addr(slot);
    memset(page, 0xFF, sizeof(page));
    memcpy(page, data, len);
    if (flash.erase(addr, flash.get_sector_size(addr)) != 0 ||
        flash.program(page, addr, pg) != 0) {
        return ARREST_ERR_STATE;
    }
    return ARREST_OK;
}
#endif

/* not const: index_read is cleared when no index sensor is fitted (index-sensor 0) */
ctl_hal_t hal = {
    nullptr,          hal_now_ms,       hal_delay_us,       hal_serial_read,   hal_serial_write,
    hal_pwm_write,    hal_gpio_write,   hal_sonar_read,     hal_watchdog_start, hal_watchdog_kick,
    hal_log,
#if DEVICE_FLASH
    hal_flash_read,   hal_flash_write,
#else
    nullptr,          nullptr,
#endif
    hal_dropped,      hal_index_read,
    hal_rx_overruns,
};

void loop_pass()
{
    (void)ctl_step(&ctl);
    log_drain();
}

void fail_pass()
{
    ctl_fail_tick(&ctl);
    log_drain();
}

} // namespace

int main()
{
    ctl_settings_t set;
    ctl_settings_default(&set);
    set.strategy = MBED_CONF_APP_STRATEGY;
    set.p_ref_dbm = MBED_CONF_APP_PREF_DBM;
    set.eta = MBED_CONF_APP_ETA;
    set.stepper_invert = MBED_CONF_APP_STEPPER_INVERT;
    set.sonar_period_ms = MBED_CONF_APP_SONAR_PERIOD_MS;
    set.ranging_every = MBED_CONF_APP_RANGING_EVERY;
    set.watchdog_ms = MBED_CONF_APP_WATCHDOG_MS;
    set.report = MBED_CONF_APP_REPORT;
    /* refuses a tracker whose dt is not the cycle's 4 s: build with GAINS_DESIGN=prototype */
    set.cycle.grace_ms = MBED_CONF_APP_SCAN_GRACE_MS;
    set.cycle.max_step_hz = MBED_CONF_APP_STEPPER_MAX_HZ;
    set.cycle.ramp_start_hz = MBED_CONF_APP_STEPPER_RAMP_START_HZ;
    set.cycle.ramp_accel = MBED_CONF_APP_STEPPER_RAMP_ACCEL;
    set.cycle.ramp_permille_per_ms = MBED_CONF_APP_MOTOR_RAMP_PERMILLE_PER_MS;
    /* the link's boot nonce, a new session on every boot (docs/firmware.md, "Link header"): the
     * LPC1768 has no random generator; its RTC keeps counting through a reset on its own 32 kHz
     * crystal, and the microsecond timer's phase against it at this point jitters, so the two
     * mixed differ between boots (after a power cycle without an RTC battery the RTC restarts
     * at 0 and only the jitter is left) */
    set.boot_nonce = static_cast<uint32_t>(time(nullptr)) * 2654435761u ^ us_ticker_read();

    console.set_blocking(false);
    radio.attach(&radio_rx_irq, SerialBase::RxIrq);
    pwm_left.period_us(MBED_CONF_APP_MOTOR_PWM_PERIOD_US);
    pwm_right.period_us(MBED_CONF_APP_MOTOR_PWM_PERIOD_US);
    pwm_left.write(0.0f);
    pwm_right.write(0.0f);

    if (MBED_CONF_APP_INDEX_SENSOR) {
        if (MBED_CONF_APP_INDEX_ACTIVE_HIGH) {
            index_in.rise(&index_edge);
        } else {
            index_in.fall(&index_edge);
        }
    } else {
        hal.index_read = nullptr;
    }
    sonar_echo.rise(&sonar_rise);
    sonar_echo.fall(&sonar_fall);
    sonar_ticker.attach(&sonar_trigger, std::chrono::milliseconds(MBED_CONF_APP_SONAR_PERIOD_MS));

#if DEVICE_FLASH
    flash_ok = flash.init() == 0;
#endif
    if (ctl_init(&ctl, &hal, &set) != ARREST_OK) {
        /* motors off, the obstacle LED blinking, the reason on the console; no watchdog runs */
        queue.call_every(200ms, fail_pass);
    } else {
        /* one antenna step slot is >= 5 ms: a pass every millisecond */
        queue.call_every(1ms, loop_pass);
    }
    queue.dispatch_forever();
}
