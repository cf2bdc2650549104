/*
 * Reliable serial link: stop-and-wait ARQ over HDLC frames (arrest/hdlc.h), as the prototype ran
 * between its OpenMote (radio MCU) and its mbed (controller MCU), with the bounds it lacked.
 *
 * Sender: one data frame outstanding at a time, sequence number 0..7. It is retransmitted when no
 * ACK carrying its number arrives within rto_ms (50 ms on the prototype), or at once when a NACK
 * carrying its number arrives, at most max_retries times; then it is dropped (arrest_link_poll()
 * returns ARREST_ERR_TIMEOUT once) and the next payload takes the next sequence number.
 * Receiver: every good data frame is acknowledged with an ACK carrying its sequence number (like
 * the prototype); a frame equal to the last delivered one (same number and same FCS) is a
 * duplicate (a retransmission after a lost ACK, or a doubled frame): ACKed again, not delivered.
 * Any other frame is delivered, so the link resynchronises by itself after the sender dropped
 * frames (counted in rx_gaps). Comparing the FCS too matters after 7 frames in a row were dropped
 * without the receiver seeing any: the 8th carries the last delivered number again, and a number
 * alone would take it for a duplicate, ACK it and lose it (test_link found this on a lossy line).
 * A new frame is taken for a duplicate only if its payload, too, equals the last one's (or, with
 * probability 2^-16, its FCS does). A frame damaged on the line (FCS error) is answered with a
 * NACK carrying the number the receiver expects next, which makes the sender retransmit without
 * waiting.
 * The serial line must keep byte order (it does): then every delivered payload is one that was
 * sent, in order, each at most once.
 * Known limit (docs/reliability.md, B5): the link has no session. A peer that resets starts again
 * at sequence number 0; if its first payload equals the last one delivered before the reset (same
 * number, same FCS — e.g. a fixed "booted" status sent as the very first frame of every boot), it
 * is taken for a retransmission, ACKed and not delivered. Make the first frame after a boot differ
 * between boots (a boot counter in it), or re-initialise the receiver when the peer resets.
 *
 * Time comes from the platform's clock_ms callback only, so tests drive the link with simulated
 * time. Needs platform callbacks clock_ms and uart_write.
 *
 * Options (override with -D):
 *   ARREST_LINK_RTO_MS       default retransmission timeout, ms (default 50, the prototype's)
 *   ARREST_LINK_MAX_RETRIES  default retransmissions before a frame is dropped (default 5)
 *
 * sizeof(arrest_link_t) = 3 * ARREST_HDLC_MAX_FRAME + 144 bytes on a 32-bit MCU (336 at the
 * default).
 * Stack (Cortex-M3, -Os): arrest_link_input() 112 bytes, plus what the callbacks use.
 *
 * Layer: firmware (uses core, CANE, CAST and the platform callbacks).
 */
#ifndef ARREST_LINK_H
#define ARREST_LINK_H

#include <stddef.h>
#include <stdint.h>

#include "arrest/hdlc.h"
#include "arrest/platform.h"
#include "arrest/types.h"

#ifndef ARREST_LINK_RTO_MS
#define ARREST_LINK_RTO_MS 50
#endif
#ifndef ARREST_LINK_MAX_RETRIES
#define ARREST_LINK_MAX_RETRIES 5
#endif

#ifdef __cplusplus
extern "C" {
#endif

/** Called once for every delivered payload; payload is valid during the call only. The callback
 *  may call arrest_link_send() and arrest_link_poll(), not arrest_link_input(). */
typedef void (*arrest_link_deliver_t)(void *user, const uint8_t *payload, uint16_t len);

/** Link configuration. */
typedef struct {
    uint32_t rto_ms;       /**< retransmission timeout, ms, >= 1 (default ARREST_LINK_RTO_MS) */
    uint8_t max_retries;   /**< retransmissions of one frame before it is dropped (default
                                ARREST_LINK_MAX_RETRIES; 0: send once) */
    uint8_t nack_on_error; /**< 1: answer an FCS error with a NACK (default 1) */
} arrest_link_config_t;

/** Default configuration. */
#define ARREST_LINK_CONFIG_INIT { ARREST_LINK_RTO_MS, ARREST_LINK_MAX_RETRIES, 1 }

/**
 * Link counters. They add up (test_link checks it):
 *   tx_accepted = tx_acked + tx_dropped + arrest_link_busy()
 *   tx_data_frames = tx_accepted + tx_retries
 *   rx_data = rx_delivered + rx_duplicates
 *   dec.stats.frames = rx_data + rx_acks + rx_nacks + rx_stale + rx_other
 *   rx_acks = tx_acked
 * The framing errors (FCS, runt, abort, address, overlong) are in the decoder's counters.
 */
typedef struct {
    uint32_t tx_accepted;    /**< payloads accepted by arrest_link_send() */
    uint32_t tx_acked;       /**< ... confirmed by an ACK */
    uint32_t tx_dropped;     /**< ... given up after max_retries retransmissions */
    uint32_t tx_retries;     /**< retransmissions (after a timeout or a NACK) */
    uint32_t tx_data_frames; /**< data frames written to the UART, first sends and retries */
    uint32_t tx_acks;        /**< ACK frames written */
    uint32_t tx_nacks;       /**< NACK frames written */
    uint32_t tx_uart_errors; /**< uart_write failures (the frame counts as sent) */
    uint32_t rx_data;        /**< good data frames received */
    uint32_t rx_delivered;   /**< ... delivered to the callback */
    uint32_t rx_duplicates;  /**< ... equal to the last delivered one (ACKed, not delivered) */
    uint32_t rx_gaps;        /**< deliveries whose number was not last + 1 (the peer dropped
                                  frames) */
    uint32_t rx_acks;        /**< ACKs of the outstanding frame */
    uint32_t rx_nacks;       /**< NACKs of the outstanding frame */
    uint32_t rx_stale;       /**< ACKs or NACKs of no outstanding frame (late, doubled) */
    uint32_t rx_other;       /**< good frames of no use (U-frames, S-frames with a payload) */
} arrest_link_stats_t;

/** One end of the link. Caller-owned; initialise with arrest_link_init(). */
typedef struct {
    arrest_link_config_t cfg;
    const arrest_platform_t *plat;
    arrest_link_deliver_t deliver;
    void *deliver_user;
    arrest_hdlc_decoder_t dec;
    /** the outstanding frame, encoded */
    uint8_t tx_frame[ARREST_HDLC_ENCODED_MAX(ARREST_HDLC_MAX_PAYLOAD)];
    uint16_t tx_len;     /**< its encoded length */
    uint8_t tx_seq;      /**< its sequence number (the next one's when idle) */
    uint8_t tx_busy;     /**< 1 while it awaits an ACK */
    uint8_t tx_tries;    /**< retransmissions made of it */
    uint8_t rx_last;     /**< sequence number of the last delivered frame */
    uint8_t rx_have;     /**< 1 once a frame was delivered */
    uint8_t reserved;
    uint16_t rx_last_fcs; /**< FCS of the last delivered frame */
    uint16_t reserved2;
    uint32_t tx_time_ms; /**< when it was last written */
    arrest_link_stats_t stats;
} arrest_link_t;

/**
 * @brief Initialise one end of the link.
 * @param[out] link    the link (zeroed on error)
 * @param[in]  cfg     configuration, copied (NULL: ARREST_LINK_CONFIG_INIT)
 * @param[in]  plat    platform with clock_ms and uart_write; must outlive the link
 * @param[in]  deliver called for each delivered payload (may be NULL: payloads are ACKed and
 *                     counted, then discarded)
 * @param[in]  user    passed to deliver
 * @return ARREST_OK, ARREST_ERR_NULL (link, plat, or a callback it needs), ARREST_ERR_PARAM (rto 0)
 */
arrest_err_t arrest_link_init(arrest_link_t *link, const arrest_link_config_t *cfg,
                              const arrest_platform_t *plat, arrest_link_deliver_t deliver,
                              void *user);

/**
 * @brief Send a payload reliably: write its frame now, retransmit it from arrest_link_poll().
 * @param[in] payload len bytes, copied (may be NULL when len is 0)
 * @param[in] len     0..ARREST_HDLC_MAX_PAYLOAD
 * @return ARREST_OK; ARREST_ERR_NULL; ARREST_ERR_STATE (a frame is still outstanding: poll and
 *         retry later); ARREST_ERR_NOSPACE (len too long). On error nothing is sent.
 */
arrest_err_t arrest_link_send(arrest_link_t *link, const uint8_t *payload, size_t len);

/**
 * @brief Process bytes received from the UART: ACKs, NACKs, data (delivered through the
 *        callback, acknowledged at once).
 * @return the number of payloads delivered (>= 0); ARREST_ERR_NULL
 */
arrest_err_t arrest_link_input(arrest_link_t *link, const uint8_t *data, size_t n);

/**
 * @brief Run the retransmission timer. Call it often (at least every rto_ms / 2).
 * @return ARREST_OK; ARREST_ERR_TIMEOUT when the outstanding frame was dropped during this call
 *         (max_retries exhausted; the link is idle again); ARREST_ERR_NULL
 */
arrest_err_t arrest_link_poll(arrest_link_t *link);

/** @brief 1 while a frame awaits its ACK (arrest_link_send() would return ARREST_ERR_STATE). */
int arrest_link_busy(const arrest_link_t *link);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_LINK_H */
