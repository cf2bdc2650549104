/*
 * arrest-sil-riot: the controller's application logic (ports/mbed/controller/controller.c,
 * unchanged) in real time against the RIOT native radio application on a pseudo-terminal, with
 * the RIOT native beacon sending over socket_zep (test/silriot/sil-riot.sh starts them, inside a
 * private network namespace).
 *
 *   arrest-sil-riot --pty LINK [--seconds S] [--min-decisions N]
 *
 * Makes a pty, links its slave at LINK (the radio opens it with -c) and runs ctl_step() every
 * millisecond of the wall clock for S seconds (default 26). The motors, stepper and sonar are
 * stand-ins (nothing moves: socket_zep gives every beacon the same RSSI, so there is no bearing to
 * follow and no distance figure); what is checked is the firmware pair: the radio's hello, records
 * flowing and binned by reception time through the clock estimate, the heartbeat keeping the
 * motors enabled (no link-silence stop), the link's drops. Prints one JSON line; exit 0 when
 * at least N decisions (default 3) were made, every decided sweep after the first has at least
 * a quarter of the bins, all its records were timed, the clock estimate is valid, no link-silence
 * stop happened and the radio said it started; 1 otherwise; 2 usage.
 */
#define _XOPEN_SOURCE 600 /* posix_openpt, grantpt, unlockpt, ptsname; clock_nanosleep */
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "../cli/pty_raw.h"
#include "../simflash.h"
#include "controller.h"

#define PROG "arrest-sil-riot"
#define MAX_DEC 64

typedef struct {
    int mfd;
    simflash_t flash;
    uint32_t n_valid[MAX_DEC];
    uint32_t timed[MAX_DEC];
    uint32_t records[MAX_DEC];
} rig_t;

static uint32_t h_now(void *u)
{
    struct timespec ts;
    (void)u;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint32_t)((uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u);
}

static void h_delay(void *u, uint32_t us)
{
    (void)u;
    (void)us; /* pin timing: nothing to wait for here */
}

static size_t h_read(void *u, uint8_t *buf, size_t cap)
{
    rig_t *g = u;
    ssize_t n = read(g->mfd, buf, cap);
    return n > 0 ? (size_t)n : 0u;
}

static arrest_err_t h_write(void *u, const uint8_t *data, size_t len)
{
    rig_t *g = u;
    return write(g->mfd, data, len) == (ssize_t)len ? ARREST_OK : ARREST_ERR_STATE;
}

static void h_pwm(void *u, int ch, uint16_t permille)
{
    (void)u;
    (void)ch;
    (void)permille;
}

static void h_gpio(void *u, ctl_pin_t pin, int level)
{
    (void)u;
    (void)pin;
    (void)level;
}

static arrest_err_t h_sonar(void *u, uint32_t *width_us, uint32_t *age_ms)
{
    (void)u;
    *width_us = 0u; /* nothing in front */
    *age_ms = 10u;
    return ARREST_OK;
}

static void h_log(void *u, const char *line)
{
    (void)u;
    fprintf(stderr, PROG ": %s\n", line);
}

static arrest_err_t h_flash_read(void *u, uint32_t off, uint8_t *buf, size_t len)
{
    const rig_t *g = u;
    return simflash_read(&g->flash, off, buf, len);
}

static arrest_err_t h_flash_write(void *u, uint32_t off, const uint8_t *data, size_t len)
{
    rig_t *g = u;
    return simflash_write(&g->flash, off, data, len);
}

static volatile sig_atomic_t stop;

static void on_signal(int sig)
{
    (void)sig;
    stop = 1;
}

static long arg_long(const char *opt, const char *v, long lo, long hi)
{
    char *end;
    long x = v != NULL ? strtol(v, &end, 10) : 0;
    if (v == NULL || *end != '\0' || end == v || x < lo || x > hi) {
        fprintf(stderr, PROG ": %s needs a whole number within [%ld, %ld]\n", opt, lo, hi);
        exit(2);
    }
    return x;
}

/* The controller's settings: the prototype's cycle (2 s scan, 6 s period) with the compiled-in
 * gains, their delta t as the cycle's. */
static int settings(ctl_settings_t *s, arrest_gains_t *gains)
{
    ctl_settings_default(s);
    if (arrest_gains_builtin(ARREST_STRATEGY_PRAGMATIC, gains) != ARREST_OK) {
        return -1;
    }
    s->gains = gains;
    s->cycle.dt_s = gains->dt_s;
    s->watchdog_ms = 0u;
    s->boot_nonce = h_now(NULL) * 2654435761u;
    return 0;
}

/* One pass a millisecond until the time is up; the sweeps of the decisions into g. */
static uint32_t run(rig_t *g, ctl_t *c, uint32_t seconds)
{
    struct timespec next;
    uint32_t t_end = h_now(NULL) + seconds * 1000u;
    uint32_t dec = 0;
    clock_gettime(CLOCK_MONOTONIC, &next);
    while (!stop && (int32_t)(h_now(NULL) - t_end) < 0) {
        if (ctl_step(c) == 1 && dec < MAX_DEC) {
            g->n_valid[dec] = c->cycle.sweep.n_valid;
            g->timed[dec] = c->cycle.scan.timed;
            g->records[dec] = c->cycle.scan.records;
            dec++;
        }
        next.tv_nsec += 1000000L;
        if (next.tv_nsec >= 1000000000L) {
            next.tv_nsec -= 1000000000L;
            next.tv_sec++;
        }
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
    }
    return dec;
}

int main(int argc, char **argv)
{
    static rig_t g;
    static ctl_t c;
    ctl_settings_t set;
    arrest_gains_t gains;
    const char *link_path = NULL;
    char slave[128];
    long seconds = 26, min_dec = 3;
    uint32_t dec, k, min_valid = UINT32_MAX, untimed = 0;
    int i, ok;
    const ctl_hal_t hal = { &g, h_now, h_delay, h_read, h_write, h_pwm, h_gpio, h_sonar, NULL,
                            NULL, h_log, h_flash_read, h_flash_write, NULL, NULL, NULL };
    for (i = 1; i < argc; i++) {
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(argv[i], "--pty") == 0 && v != NULL) {
            link_path = v;
        } else if (strcmp(argv[i], "--seconds") == 0) {
            seconds = arg_long(argv[i], v, 1, 3600);
        } else if (strcmp(argv[i], "--min-decisions") == 0) {
            min_dec = arg_long(argv[i], v, 1, MAX_DEC);
        } else {
            fprintf(stderr, "usage: " PROG " --pty LINK [--seconds S] [--min-decisions N]\n");
            return 2;
        }
        i++;
    }
    if (link_path == NULL) {
        fprintf(stderr, "usage: " PROG " --pty LINK [--seconds S] [--min-decisions N]\n");
        return 2;
    }
    (void)pty_spawn; /* pty_raw.h's, for the recorder's tests */
    simflash_erase(&g.flash);
    if (pty_open_raw(&g.mfd, slave, sizeof(slave), PROG) < 0 ||
        (unlink(link_path), symlink(slave, link_path)) != 0 || settings(&set, &gains) != 0) {
        fprintf(stderr, PROG ": cannot set up the serial line or the settings\n");
        return 1;
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    if (ctl_init(&c, &hal, &set) != ARREST_OK) {
        return 1;
    }
    dec = run(&g, &c, (uint32_t)seconds);
    for (k = 1; k < dec && k < MAX_DEC; k++) {
        min_valid = g.n_valid[k] < min_valid ? g.n_valid[k] : min_valid;
        untimed += g.records[k] - (g.timed[k] < g.records[k] ? g.timed[k] : g.records[k]);
    }
    ok = dec >= (uint32_t)min_dec && min_valid >= ARREST_SWEEP_BINS / 4u && untimed == 0u &&
         c.cycle.clock.valid && c.cycle.link_stops == 0u && c.radio_hellos >= 1u;
    printf("{\"seconds\": %ld, \"decisions\": %u, \"min_bins_per_sweep\": %u, "
           "\"records_in\": %u, \"records_refused\": %u, \"untimed_in_decided_sweeps\": %u, "
           "\"clock_valid\": %s, \"link_silence_stops\": %u, \"radio_hellos\": %u, "
           "\"link_tx_dropped\": %u, \"link_rx_lost\": %u, \"passed\": %s}\n",
           seconds, (unsigned)dec, (unsigned)(dec > 1u ? min_valid : 0u),
           (unsigned)c.records_in, (unsigned)c.records_refused, (unsigned)untimed,
           c.cycle.clock.valid ? "true" : "false", (unsigned)c.cycle.link_stops,
           (unsigned)c.radio_hellos, (unsigned)c.link.stats.tx_dropped,
           (unsigned)c.link.stats.rx_lost, ok ? "true" : "false");
    return ok ? 0 : 1;
}
