/*
 * arrest-emulate's serial link between the radio MCU and the controller (docs/emulation.md,
 * "The serial link"): every received beacon becomes an RSSI record stamped with its reception
 * time, waits in the radio's queue (32 records, new ones dropped when it is full) and crosses the
 * stop-and-wait link (2.4 ms per record and its ACK at 115200 baud; a lost try is retransmitted
 * after 50 ms; after 5 retransmissions the record is dropped), then the controller bins it:
 *
 *   - by reception time (the library's arrest_clock_to_local() + arrest_scan_bin_at()): at the
 *     step the antenna had when the beacon was heard, give or take the clock estimate's error;
 *     a record that arrives after the decision instant misses its sweep;
 *   - by arrival time (the prototype, the paper): at the step the antenna has when the record
 *     arrives; one that arrives after the revolution lands in the next one.
 *
 * The antenna steps on the nominal schedule (step j of the revolution from j T/N to (j+1) T/N),
 * which is what arrest_scan_bin_at() returns for a revolution stepped on time.
 */
#ifndef ARREST_SIM_LINK_DELAY_H
#define ARREST_SIM_LINK_DELAY_H

#include <stdint.h>

#include "arrest/arrest.h"
#include "synth_rng.h"

#define EMU_LINK_QUEUE 32      /* the radio's record queue (the RIOT port's) */
#define EMU_LINK_TX_MS 2.4     /* one record (21 bytes framed) and its ACK (6) at 115200 baud */
#define EMU_LINK_RTO_MS 50.0   /* the link's retransmission timeout (arrest/link.h default) */
#define EMU_LINK_RETRIES 5     /* retransmissions before a record is dropped */
#define EMU_LINK_CARRY 128     /* records in flight across a revolution's end (arrival binning) */

typedef struct {
    int on;              /* 0: no link model (records binned where heard, no delay, no loss) */
    double loss;         /* probability that one try (the record or its ACK) is lost */
    int by_arrival;      /* 1: bin at the arrival time (the paper); 0: at the reception time */
    double clock_err_ms; /* reception binning: the clock estimate's error, uniform in +-this,
                            drawn once per revolution */
} emu_link_config_t;

/* What the link did to one revolution's records. */
typedef struct {
    int heard;          /* beacons received during the revolution */
    int binned;         /* records that went into the sweep (carried ones included) */
    int queue_drops;    /* dropped: the queue was full */
    int retry_drops;    /* dropped: every try lost */
    int late;           /* reception binning: arrived after the decision instant */
    int shifted;        /* binned records placed at another bin than the one heard at */
    double delay_max_ms;/* largest reception-to-arrival delay of the revolution's records */
    double delay_sum_ms;/* sum of those delays (records not dropped) */
    int delayed;        /* records that number */
} emu_link_stats_t;

typedef struct {
    emu_link_config_t cfg;
    synth_rng_t rng;
    double t_free_ms;                 /* when the link finishes its current record */
    double wait[EMU_LINK_QUEUE];      /* service start times of the last EMU_LINK_QUEUE records */
    int n_wait;
    int wait_head;
    double carry_t[EMU_LINK_CARRY];   /* arrival binning: records arriving in a later revolution */
    int carry_rssi[EMU_LINK_CARRY];
    int carry_bin[EMU_LINK_CARRY];    /* the bin they were heard at */
    int n_carry;
} emu_link_t;

/** @brief Start a link (idle, empty queue) with its own random stream of `seed`. */
void emu_link_init(emu_link_t *lk, const emu_link_config_t *cfg, uint64_t seed);

/**
 * @brief One revolution through the link into `sw` (already initialised).
 * @param t0_ms     the revolution's start (absolute, ms); it lasts dur_ms
 * @param bin_of    bin_of[j] = the bin visited at step j
 * @param valid, rssi  by bin: the beacon heard at that bin's step (valid) and its RSSI
 * Every beacon is heard at a uniformly random moment of its step's dwell.
 * Draws 1 + (EMU_LINK_RETRIES + 2) * ARREST_SWEEP_BINS uniforms, always.
 */
void emu_link_sweep(emu_link_t *lk, double t0_ms, double dur_ms, const int *bin_of,
                    const unsigned char *valid, const int *rssi, arrest_sweep_t *sw,
                    emu_link_stats_t *st);

#endif /* ARREST_SIM_LINK_DELAY_H */
