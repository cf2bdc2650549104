/*
 * arrest-record --scan: the controller's side of the scan, on the host (docs/record.md,
 * "Reception-time binning"). arrest-record sends SWEEP_START / SWEEP_STOP for back-to-back
 * revolutions of the library's scan (arrest/scan.h, the angle history), probes the radio's clock
 * with TIME_REQ every 100 ms (arrest/clock.h) and places every record at the antenna step of its
 * reception time: arrest_clock_to_local(), then arrest_scan_record_at() / arrest_scan_bin_at().
 * The antenna's steps go to a step log (a file, or a FIFO read by a stepper driver).
 */
#ifndef ARREST_CLI_RECORD_SCAN_H
#define ARREST_CLI_RECORD_SCAN_H

#include <stdint.h>
#include <stdio.h>

#include "arrest/clock.h"
#include "arrest/link.h"
#include "arrest/proto.h"
#include "arrest/scan.h"

#define RECSCAN_PROBE_MS 100u /* TIME_REQ period: the controller's heartbeat */
#define RECSCAN_STEP_HZ 400u  /* step-rate limit (the mbed port's) */
#define RECSCAN_GRACE_MS 150u /* the sweep stays open this long after its last step (mbed port) */
/* A record gets a row only when the clock puts its instant within one bin's time (MS / bins),
 * and never asks for less than this: the two clocks' 1 ms resolution alone bounds the offset to
 * about +-2 ms */
#define RECSCAN_MIN_ERR_MS 3u

/* What recscan_poll() reports. */
enum { RECSCAN_NONE = 0, RECSCAN_STARTED = 1, RECSCAN_CLOSED = 2 };

typedef struct {
    arrest_platform_t plat; /* the antenna's: clock_ms, stepper_dir, stepper_step */
    arrest_antenna_t ant;
    arrest_scan_t scan;
    arrest_sweep_t sweep;   /* the scan's own sweep (records binned by reception time) */
    arrest_clock_t clock;
    arrest_link_t *link;
    FILE *steplog;          /* NULL: none */
    int log_failed;
    int started;            /* a revolution has begun */
    int closing;            /* the revolution is done, its grace runs */
    uint32_t t_closed;
    int start_pending, stop_pending;
    arrest_msg_t start_msg, stop_msg;
    int probed;
    uint32_t t_probe;
    unsigned long long timed, untimed, imprecise, refused, probes, answers, send_fail;
    uint32_t err_max_ms;    /* largest clock bound of a timed record */
    uint32_t err_limit_ms;  /* a record whose time is less certain gets no row (imprecise) */
} recscan_t;

/**
 * Initialise (no revolution yet) with revolutions of duration_ms; sends go through `link`.
 * @return 0, or -1 (the library refused the configuration)
 */
int recscan_init(recscan_t *rs, arrest_link_t *link, uint32_t duration_ms, FILE *steplog);

/**
 * Steps, the grace after a revolution, the next revolution, retransmissions and the messages for
 * the radio. Call at least every millisecond while scanning.
 * @return RECSCAN_STARTED (a revolution began: rs->scan.sweep_id, rs->scan.dir),
 *         RECSCAN_CLOSED (the last revolution's grace ended: its sweep is complete), or
 *         RECSCAN_NONE
 */
int recscan_poll(recscan_t *rs, uint32_t now_ms);

/** A TIME_RESP from the radio, received at now_ms. */
void recscan_answer(recscan_t *rs, const arrest_msg_time_resp_t *resp, uint32_t now_ms);

/**
 * One RSSI record without a step index: its bin by reception time.
 * @return 0 and *bin; 1 no clock estimate yet (untimed), or one whose bound for this record is
 *         wider than err_limit_ms (imprecise); 2 refused (heard outside the revolution, or of
 *         another sweep)
 */
int recscan_record(recscan_t *rs, const arrest_msg_rssi_t *m, uint32_t now_ms, uint16_t *bin);

#endif /* ARREST_CLI_RECORD_SCAN_H */
