/*
 * Reliable serial link: stop-and-wait ARQ over HDLC frames (arrest/hdlc.h), as the prototype ran
 * between its OpenMote (radio MCU) and its mbed (controller MCU), with the bounds it lacked, a
 * 16-bit frame counter and a session started by a boot nonce.
 *
 * Every data frame's payload starts with a 7-byte link header (docs/firmware.md, "Link header"):
 *
 *     flags (0x01 SYN: first frames of a session) | counter u16 LE | session nonce u32 LE | message
 *
 * The HDLC sequence number of a data frame is its counter's low 3 bits. The frames of one
 * direction form a session: its nonce is the sender's boot nonce (cfg.boot_nonce, which must
 * differ between boots: a hardware random number, or a boot counter kept in non-volatile memory),
 * its counter starts at 0 and counts every payload accepted by arrest_link_send(). The sender
 * marks its frames SYN until one of them is ACKed (the session is then established); a session
 * that never got an ACK is abandoned when its frame is dropped, and the next payload starts a new
 * one with nonce + 1.
 *
 * Sender: one data frame outstanding at a time. It is retransmitted when no ACK of it arrives
 * within rto_ms (50 ms on the prototype), or at once when a NACK carrying its number arrives, at
 * most max_retries times; then it is dropped (arrest_link_poll() returns ARREST_ERR_TIMEOUT once)
 * and the next payload takes the next counter. An ACK names the frame it acknowledges by its
 * sequence number, counter and nonce (a 6-byte payload: counter u16 LE, nonce u32 LE): an ACK of
 * any other frame (a late, doubled or replayed one) is stale.
 * Receiver: a frame of the current session (same nonce) is delivered when its counter is ahead of
 * the last delivered one (by 1..32767; a jump of more than 1 is a gap: the peer dropped frames,
 * counted in rx_gaps and rx_lost); the last delivered frame again (same counter and FCS) is a
 * retransmission after a lost ACK or a doubled frame: ACKed again, not delivered; any other
 * frame of the session (an older counter, or the last counter with other contents) is a stale or
 * replayed frame: refused without an answer (rx_stale_data). A SYN frame with another nonce
 * starts a new session (the peer booted): delivered whatever its counter. A frame of no known
 * session that is not SYN (this end booted, or the peer's session is not the one this end knows)
 * is refused and answered with a RESYNC (a NACK carrying the frame's counter and nonce), on which
 * the sender sends the frame again as SYN; a passive receiver (cfg.passive: a tap or a capture
 * file, which cannot answer) adopts that frame's session instead. A damaged frame (FCS error)
 * is answered with a NACK carrying the number the receiver expects next, which makes the sender
 * retransmit without waiting. The serial line must keep byte order (it does): then every delivered payload is one
 * that was sent, in order, each at most once per session.
 * Limits (docs/reliability.md): an end that resets forgets the last frame it delivered, so the
 * peer's retransmission of it (its ACK lost in the reset) is delivered again, once; a byte-exact
 * replay of the first (SYN) frame of an earlier session is taken for a boot of the peer and
 * delivered (telling the two apart needs a challenge round trip before the first delivery); a
 * peer that boots with the nonce of its previous boot loses its first payload (its SYN frame is
 * refused as stale until dropped; the next session, nonce + 1, gets through).
 *
 * Time comes from the platform's clock_ms callback only, so tests drive the link with simulated
 * time. Needs platform callbacks clock_ms and uart_write.
 *
 * Options (override with -D):
 *   ARREST_LINK_RTO_MS       default retransmission timeout, ms (default 50, the prototype's)
 *   ARREST_LINK_MAX_RETRIES  default retransmissions before a frame is dropped (default 5)
 *
 * sizeof(arrest_link_t) = 4 * ARREST_HDLC_MAX_FRAME + 176 bytes on a 32-bit MCU (432 at the
 * default).
 * Stack (Cortex-M3, -Os, -fstack-usage frames): arrest_link_input() 248 bytes (64 + encode_tx 88
 * + arrest_hdlc_encode 96, re-encoding a frame as SYN on a RESYNC), plus what the callbacks use.
 *
 * Layer: firmware (uses core, CANE, CAST and the platform callbacks).
 */
#ifndef ARREST_LINK_H
#define ARREST_LINK_H

#include <stddef.h>
#include <stdint.h>

#include "arrest/hdlc.h"
#include "arrest/platform.h"
#include "arrest/proto.h"
#include "arrest/types.h"

#ifndef ARREST_LINK_RTO_MS
#define ARREST_LINK_RTO_MS 50
#endif
#ifndef ARREST_LINK_MAX_RETRIES
#define ARREST_LINK_MAX_RETRIES 5
#endif

/** Bytes of the link header at the start of every data frame's payload. */
#define ARREST_LINK_HDR 7u
/** Largest message arrest_link_send() takes: a data frame's payload less the link header. */
#define ARREST_LINK_MAX_PAYLOAD (ARREST_HDLC_MAX_PAYLOAD - ARREST_LINK_HDR)
/** Link header flag: a frame of a session not yet acknowledged (its nonce starts a session). */
#define ARREST_LINK_SYN 0x01u
/** Bytes of the payload of an ACK and of a RESYNC: counter u16 LE, nonce u32 LE. */
#define ARREST_LINK_ECHO 6u

#if ARREST_HDLC_MAX_FRAME < 4 + 7 + 1
#error "arrest/link.h needs ARREST_HDLC_MAX_FRAME >= 12 (its 7-byte header and a message)"
#endif

#ifdef __cplusplus
extern "C" {
#endif

/** Called once for every delivered payload (NULL when len is 0); payload is valid during the call
 *  only. The callback may call arrest_link_send() and arrest_link_poll(), not
 *  arrest_link_input(). */
typedef void (*arrest_link_deliver_t)(void *user, const uint8_t *payload, uint16_t len);

/** Link configuration. */
typedef struct {
    uint32_t rto_ms;       /**< retransmission timeout, ms, >= 1 (default ARREST_LINK_RTO_MS) */
    uint8_t max_retries;   /**< retransmissions of one frame before it is dropped (default
                                ARREST_LINK_MAX_RETRIES; 0: send once) */
    uint8_t nack_on_error; /**< 1: answer an FCS error with a NACK (default 1) */
    uint8_t passive;       /**< 1: a listener that cannot answer (a tap, a capture file): a
                                frame of no known session is delivered and its session adopted
                                instead of asking for a RESYNC (default 0) */
    uint32_t boot_nonce;   /**< nonce of this end's first session; must differ between boots
                                (a hardware random number, a boot counter in non-volatile
                                memory); the default 0 suits only an end that never resets */
} arrest_link_config_t;

/** Default configuration (boot_nonce 0: set it, see boot_nonce). */
#define ARREST_LINK_CONFIG_INIT { ARREST_LINK_RTO_MS, ARREST_LINK_MAX_RETRIES, 1, 0, 0u }

/**
 * Link counters. They add up (test_link checks it):
 *   tx_accepted = tx_acked + tx_dropped + arrest_link_busy()
 *   tx_data_frames = tx_accepted + tx_retries
 *   rx_data = rx_delivered + rx_duplicates + rx_stale_data + rx_no_session + rx_bad_header
 *   dec.stats.frames = rx_data + rx_acks + rx_nacks + rx_resyncs + rx_stale + rx_other
 *   rx_acks = tx_acked
 *   tx_resyncs = rx_no_session
 * The framing errors (FCS, runt, abort, address, overlong) are in the decoder's counters.
 */
typedef struct {
    uint32_t tx_accepted;    /**< payloads accepted by arrest_link_send() */
    uint32_t tx_acked;       /**< ... confirmed by an ACK */
    uint32_t tx_dropped;     /**< ... given up after max_retries retransmissions */
    uint32_t tx_retries;     /**< retransmissions (after a timeout or a NACK) */
    uint32_t tx_data_frames; /**< data frames written to the UART, first sends and retries */
    uint32_t tx_acks;        /**< ACK frames written */
    uint32_t tx_nacks;       /**< NACK frames written (FCS errors) */
    uint32_t tx_resyncs;     /**< RESYNC frames written (frames of no known session) */
    uint32_t tx_uart_errors; /**< uart_write failures (the frame counts as sent) */
    uint32_t rx_data;        /**< good data frames received */
    uint32_t rx_delivered;   /**< ... delivered to the callback */
    uint32_t rx_duplicates;  /**< ... equal to the last delivered one (ACKed, not delivered) */
    uint32_t rx_stale_data;  /**< ... of the current session but older than the last delivered
                                  one, or reusing its counter with other contents (replayed):
                                  refused, not answered */
    uint32_t rx_no_session;  /**< ... of no known session and not SYN: refused, RESYNC sent */
    uint32_t rx_bad_header;  /**< ... without a valid link header: refused, not answered */
    uint32_t rx_sessions;    /**< sessions started by the peer (deliveries of a SYN frame with a
                                  new nonce) */
    uint32_t rx_gaps;        /**< deliveries whose counter was not last + 1 within a session
                                  (the peer dropped frames) */
    uint32_t rx_lost;        /**< frames missing within sessions: the sum of those jumps - 1 */
    uint32_t rx_acks;        /**< ACKs of the outstanding frame */
    uint32_t rx_nacks;       /**< NACKs of the outstanding frame */
    uint32_t rx_resyncs;     /**< RESYNCs of the outstanding frame (sent again as SYN) */
    uint32_t rx_stale;       /**< ACKs, NACKs or RESYNCs of no outstanding frame (late, doubled,
                                  replayed) */
    uint32_t rx_other;       /**< good frames of no use (U-frames, S-frames of a wrong size) */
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
    /** its message (to encode it again as SYN after a RESYNC) */
    uint8_t tx_msg[ARREST_LINK_MAX_PAYLOAD];
    uint16_t tx_len;     /**< its encoded length */
    uint16_t tx_msg_len; /**< its message's length */
    uint16_t tx_ctr;     /**< its counter (the next one's when idle) */
    uint8_t tx_seq;      /**< its sequence number, tx_ctr & 7 */
    uint8_t tx_busy;     /**< 1 while it awaits an ACK */
    uint8_t tx_tries;    /**< retransmissions made of it */
    uint8_t tx_syn;      /**< 1 until a frame of this session is ACKed */
    uint8_t rx_last;     /**< sequence number of the last delivered frame */
    uint8_t rx_have;     /**< 1 once a session is known (a SYN frame was delivered) */
    uint32_t tx_nonce;   /**< nonce of this end's session */
    uint32_t rx_nonce;   /**< nonce of the peer's session */
    uint16_t rx_ctr;     /**< counter of the last delivered frame */
    uint16_t rx_last_fcs; /**< FCS of the last delivered frame */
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
 * @param[in] len     0..ARREST_LINK_MAX_PAYLOAD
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

/** How many counters arrest_link_counters() gives. */
#define ARREST_LINK_COUNTERS 5u

/**
 * @brief The link's counters for a STATUS counter report (arrest/proto.h): uart_tx_drops
 *        (tx_uart_errors), link_tx_dropped, link_tx_retries, link_rx_lost and link_rx_errors
 *        (the decoder's FCS errors, runts, aborts, other addresses and overlong frames).
 * @param[out] out ARREST_LINK_COUNTERS entries
 * @return ARREST_LINK_COUNTERS, or 0 when link or out is NULL
 */
size_t arrest_link_counters(const arrest_link_t *link, arrest_counter_t *out);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_LINK_H */
