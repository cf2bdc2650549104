/*
 * arrest-record --scan: the controller's side of the scan on the host (record_scan.h).
 */
#include <string.h>
#include <time.h>

#include "record_scan.h"

static double mono_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1000.0 + 1e-6 * (double)ts.tv_nsec;
}

/* The controller clock: CLOCK_MONOTONIC in ms, wrapping at 2^32 (as arrest-record's link). */
static uint32_t clock_cb(void *user)
{
    (void)user;
    return (uint32_t)(unsigned long long)mono_ms();
}

static void dir_cb(void *user, int dir)
{
    (void)user;
    (void)dir;
}

/* One step: a line "t_ms sweep bin" (the bin the antenna points at after it; t in ms of
 * CLOCK_MONOTONIC, to the microsecond) on the step log. */
static void step_cb(void *user)
{
    recscan_t *rs = user;
    unsigned next;
    if (rs->steplog == NULL || rs->log_failed) {
        return;
    }
    next = (unsigned)(rs->ant.bin + (rs->ant.dir == ARREST_DIR_CW ? ARREST_SWEEP_BINS - 1 : 1)) %
           (unsigned)ARREST_SWEEP_BINS;
    if (fprintf(rs->steplog, "%.3f %u %u\n", mono_ms(), (unsigned)rs->scan.sweep_id, next) < 0) {
        rs->log_failed = 1;
    }
}

int recscan_init(recscan_t *rs, arrest_link_t *link, uint32_t duration_ms, FILE *steplog)
{
    /* what the scan uses: the host's clock, and a stepper that writes the step log */
    static const arrest_platform_t plat = {
        .clock_ms = clock_cb, .stepper_dir = dir_cb, .stepper_step = step_cb
    };
    arrest_scan_config_t sc = ARREST_SCAN_CONFIG_INIT;
    memset(rs, 0, sizeof(*rs));
    rs->link = link;
    rs->steplog = steplog;
    rs->plat = plat;
    rs->plat.user = rs;
    rs->err_limit_ms = duration_ms / ARREST_SWEEP_BINS;
    if (rs->err_limit_ms < RECSCAN_MIN_ERR_MS) {
        rs->err_limit_ms = RECSCAN_MIN_ERR_MS;
    }
    sc.duration_ms = duration_ms;
    /* a late poll (the host is not a real-time system) catches up at 400 steps/s, as the mbed
     * port, instead of a burst of steps within one millisecond, in which the 1 ms angle history
     * could not tell the steps apart; bins passed too fast are marked missing (arrest/scan.h) */
    sc.max_step_hz = RECSCAN_STEP_HZ;
    if (arrest_antenna_init(&rs->ant, &rs->plat, (uint16_t)(ARREST_SWEEP_BINS / 2)) != ARREST_OK ||
        arrest_scan_init(&rs->scan, &sc, &rs->ant) != ARREST_OK ||
        arrest_clock_init(&rs->clock, NULL) != ARREST_OK) {
        return -1;
    }
    return 0;
}

static int send_msg(recscan_t *rs, const arrest_msg_t *m)
{
    if (arrest_proto_link_send(rs->link, m) != ARREST_OK) {
        rs->send_fail++;
        return -1;
    }
    return 0;
}

/* The messages for the radio, one at a time (stop-and-wait): SWEEP_STOP, SWEEP_START, then the
 * clock probe when it is due (stamped when the link takes it). */
static void send_service(recscan_t *rs, uint32_t now)
{
    arrest_msg_t m;
    (void)arrest_link_poll(rs->link); /* retransmissions; a dropped message is not sent again */
    if (arrest_link_busy(rs->link)) {
        return;
    }
    if (rs->stop_pending) {
        rs->stop_pending = send_msg(rs, &rs->stop_msg) != 0;
        return;
    }
    if (rs->start_pending) {
        rs->start_pending = send_msg(rs, &rs->start_msg) != 0;
        return;
    }
    if (rs->probed && (uint32_t)(now - rs->t_probe) < RECSCAN_PROBE_MS) {
        return;
    }
    (void)arrest_clock_probe(&rs->clock, now, &m);
    if (send_msg(rs, &m) == 0) {
        rs->probed = 1;
        rs->t_probe = now;
        rs->probes++;
    }
}

int recscan_poll(recscan_t *rs, uint32_t now)
{
    int ev = RECSCAN_NONE;
    if (!rs->started || (!rs->closing && rs->scan.state == (uint8_t)ARREST_SCAN_DONE)) {
        if (arrest_scan_start(&rs->scan, &rs->sweep, &rs->start_msg) == ARREST_OK) {
            rs->started = 1;
            rs->start_pending = 1;
            ev = RECSCAN_STARTED;
        }
    } else if (rs->scan.state == (uint8_t)ARREST_SCAN_RUNNING) {
        if (arrest_scan_poll(&rs->scan) == 1) {
            rs->closing = 1;
            rs->t_closed = now;
            (void)arrest_scan_stop_msg(&rs->scan, &rs->stop_msg);
            rs->stop_pending = 1;
        }
    } else if (rs->closing && (uint32_t)(now - rs->t_closed) >= RECSCAN_GRACE_MS) {
        rs->closing = 0; /* the next poll starts the next revolution */
        ev = RECSCAN_CLOSED;
    }
    send_service(rs, now);
    return ev;
}

void recscan_answer(recscan_t *rs, const arrest_msg_time_resp_t *resp, uint32_t now_ms)
{
    if (arrest_clock_answer(&rs->clock, resp, now_ms) == ARREST_OK) {
        rs->answers++;
    }
}

int recscan_record(recscan_t *rs, const arrest_msg_rssi_t *m, uint32_t now_ms, uint16_t *bin)
{
    uint32_t t;
    uint32_t err;
    if (arrest_clock_to_local(&rs->clock, m->timestamp_ms, now_ms, &t, &err) != ARREST_OK) {
        rs->untimed++;
        return 1;
    }
    if (err > rs->err_limit_ms) {
        rs->imprecise++; /* e.g. before a first clean round trip: it could land bins off */
        return 1;
    }
    if (arrest_scan_record_at(&rs->scan, m, t) != ARREST_OK ||
        arrest_scan_bin_at(&rs->scan, t, bin) != ARREST_OK) {
        rs->refused++;
        return 2;
    }
    rs->timed++;
    rs->err_max_ms = err > rs->err_max_ms ? err : rs->err_max_ms;
    return 0;
}
