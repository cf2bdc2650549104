/*
 * The radio MCU of the software-in-the-loop test: what ports/riot/radio does in tracking mode,
 * speaking the real serial protocol (libarrest's HDLC framing, stop-and-wait link and messages).
 * Each received beacon becomes an RSSI record (the radio's clock, a sample counter, the sweep id
 * between SWEEP_START and SWEEP_STOP) in a bounded queue (drop and count when full); a TIME_REQ
 * is answered with TIME_RESP stamped by the radio's clock, before any queued record; after a
 * (re)start it says STATUS "started". It keeps the controller's STATUS counter reports. Its clock starts at `clock0_ms` and restarts from it on
 * sil_radio_reset().
 */
#ifndef ARREST_SIM_SIL_RADIO_H
#define ARREST_SIM_SIL_RADIO_H

#include <stddef.h>
#include <stdint.h>

#include "arrest/arrest.h"

/** Queue length (ports/riot/radio: ARREST_RADIO_QUEUE). */
#define SIL_RADIO_QUEUE 32

/** Bytes towards the controller (the UART); the radio's writes never fail. */
typedef void (*sil_radio_write_t)(void *user, const uint8_t *data, size_t len);

typedef struct {
    arrest_platform_t plat;
    arrest_link_t link;
    sil_radio_write_t write;
    void *write_user;
    uint32_t clock0_ms;   /**< the radio clock at (re)start */
    uint32_t t_ms;        /**< time since (re)start */
    uint8_t sweep_active;
    uint8_t time_pending;
    uint8_t hello_pending;
    uint16_t sweep_id;
    uint16_t counter;
    uint32_t sweep_t0_ms;
    uint32_t sweep_ms;
    arrest_msg_time_resp_t time_resp;
    arrest_msg_rssi_t q[SIL_RADIO_QUEUE];
    unsigned q_head;
    unsigned q_len;
    uint32_t queued;
    uint32_t queue_drops;
    uint32_t sent;
    uint32_t time_reqs;
    uint32_t sweep_starts;
    uint32_t resets;
    arrest_msg_config_t config;  /**< the last CONFIG answer heard */
    uint32_t config_answers;
    /** the controller's counters as its last STATUS counter reports gave them (by id) */
    uint32_t ctl_counter[ARREST_CTR_COUNT];
    uint32_t ctl_counter_seen;   /**< bit id: that counter was reported */
    uint32_t ctl_reports;        /**< counter reports heard */
} sil_radio_t;

/** @brief Start (power on): empty queue, new link, STATUS "started" pending. */
void sil_radio_init(sil_radio_t *r, uint32_t clock0_ms, sil_radio_write_t write, void *user);

/** @brief A reset: everything as at power on, the clock from clock0_ms again. */
void sil_radio_reset(sil_radio_t *r, uint32_t clock0_ms);

/** @brief Bytes from the controller. */
void sil_radio_input(sil_radio_t *r, const uint8_t *data, size_t n);

/** @brief One millisecond: the link's timer, the pending answers and records. */
void sil_radio_tick(sil_radio_t *r);

/** @brief Send a message to the controller (as a host tool on the link would).
 *  @return as arrest_link_send() */
arrest_err_t sil_radio_send(sil_radio_t *r, const arrest_msg_t *m);

/** @brief A beacon received now with this RSSI. */
void sil_radio_beacon(sil_radio_t *r, int rssi_dbm);

#endif /* ARREST_SIM_SIL_RADIO_H */
