/*
 * HDLC framing of the serial line between the radio MCU and the controller MCU, wire-compatible
 * with the original prototype (ANRGUSC/iris-riot, sys/net/link_layer/hdlc, built on yahdlc):
 *
 *     7E | FF | ctrl | payload ... | FCS lo | FCS hi | 7E
 *
 * - 0x7E is the flag. Between two flags, 0x7E and 0x7D are sent as 0x7D, byte ^ 0x20 (RFC 1662
 *   transparency); every other byte is sent as is. 7D 7E aborts a frame.
 * - 0xFF is the address (HDLC all-stations, as in the prototype).
 * - ctrl is the HDLC control byte (docs/firmware.md, "Frame format"): I-frame (data) with a 3-bit
 *   send sequence number, or S-frame RR (ACK) / REJ (NACK) with a 3-bit sequence number (and the
 *   payload arrest/link.h gives them).
 * - FCS is CRC-16/X.25 (poly 0x1021 reflected, init 0xFFFF, final xor 0xFFFF; check value of
 *   "123456789" is 0x906E) over address, control and payload, sent low byte first.
 *
 * Options (override with -D):
 *   ARREST_HDLC_MAX_FRAME  largest frame the decoder accepts, in unescaped bytes between the flags
 *                          (address + control + payload + 2 FCS bytes). Default 64, so payloads
 *                          of up to ARREST_HDLC_MAX_PAYLOAD = 60 bytes. 4..1024.
 *
 * The decoder takes one byte at a time and never writes past its buffer: a frame longer than
 * ARREST_HDLC_MAX_FRAME is reported once (ARREST_ERR_NOSPACE) and skipped up to the next flag.
 * (The prototype's receive path wrote past a 10-byte buffer; test_hdlc has the regression test.)
 *
 * sizeof(arrest_hdlc_decoder_t) = ARREST_HDLC_MAX_FRAME + 40 bytes (104 at the default).
 * Stack (Cortex-M3, -Os): at most 48 bytes (arrest_hdlc_encode), plus what a put callback uses.
 *
 * Layer: firmware (uses core, CANE, CAST and the platform callbacks).
 */
#ifndef ARREST_HDLC_H
#define ARREST_HDLC_H

#include <stddef.h>
#include <stdint.h>

#include "arrest/types.h"

#ifndef ARREST_HDLC_MAX_FRAME
#define ARREST_HDLC_MAX_FRAME 64
#endif

#if ARREST_HDLC_MAX_FRAME < 4 || ARREST_HDLC_MAX_FRAME > 1024
#error "ARREST_HDLC_MAX_FRAME must be within 4..1024"
#endif

#ifdef __cplusplus
extern "C" {
#endif

/** Largest payload of a data frame, bytes. */
#define ARREST_HDLC_MAX_PAYLOAD (ARREST_HDLC_MAX_FRAME - 4)
/** Worst-case encoded size of a frame with n payload bytes (every byte escaped, two flags). */
#define ARREST_HDLC_ENCODED_MAX(n) (2 + 2 * ((n) + 4))

#define ARREST_HDLC_FLAG 0x7Eu     /**< frame delimiter */
#define ARREST_HDLC_ESCAPE 0x7Du   /**< control escape */
#define ARREST_HDLC_ESC_XOR 0x20u  /**< an escaped byte is sent xor this */
#define ARREST_HDLC_ADDRESS 0xFFu  /**< all-stations address, the only one sent and accepted */
#define ARREST_HDLC_FCS_INIT 0xFFFFu /**< FCS register before the first byte */
/** FCS register after running over a good frame's address..FCS bytes (RFC 1662 "good FCS"). */
#define ARREST_HDLC_FCS_GOOD 0xF0B8u
/** Largest sequence number (3 bits). */
#define ARREST_HDLC_SEQ_MASK 0x07u

/** Frame kinds (decoded from the control byte). */
typedef enum {
    ARREST_HDLC_DATA = 0, /**< I-frame: carries a payload and a send sequence number */
    ARREST_HDLC_ACK = 1,  /**< S-frame RR: acknowledges the data frame with this sequence number */
    ARREST_HDLC_NACK = 2, /**< S-frame REJ: the frame with this sequence number arrived damaged */
    ARREST_HDLC_OTHER = 3 /**< any other control byte (RNR, SREJ, U-frames): never sent */
} arrest_hdlc_kind_t;

/** A decoded frame. `payload` points into the decoder and is valid until the next feed. */
typedef struct {
    const uint8_t *payload; /**< payload bytes (NULL when len is 0) */
    uint16_t len;           /**< payload length, 0..ARREST_HDLC_MAX_PAYLOAD */
    uint8_t kind;           /**< arrest_hdlc_kind_t */
    uint8_t seq;            /**< sequence number, 0..7 (0 for ARREST_HDLC_OTHER) */
    uint8_t ctrl;           /**< the raw control byte */
    uint16_t fcs;           /**< the frame's FCS as sent (low byte first on the line) */
} arrest_hdlc_frame_t;

/** Decoder counters. bytes counts every byte fed; each non-empty frame counts in exactly one of
 *  frames, fcs_errors, runts, bad_address, aborts or overlong. */
typedef struct {
    uint32_t bytes;       /**< bytes fed */
    uint32_t frames;      /**< good frames returned */
    uint32_t fcs_errors;  /**< frames whose FCS did not check */
    uint32_t runts;       /**< frames of 1..3 bytes between flags (no room for address, control,
                               FCS) */
    uint32_t bad_address; /**< frames with a good FCS and an address other than 0xFF */
    uint32_t aborts;      /**< frames ended by 7D 7E */
    uint32_t overlong;    /**< frames longer than ARREST_HDLC_MAX_FRAME (skipped to the next
                               flag) */
    uint32_t hunt_bytes;  /**< bytes before the first flag (line noise, a partial frame at
                               start-up) */
} arrest_hdlc_stats_t;

/** Byte-at-a-time decoder. Caller-owned; initialise with arrest_hdlc_decoder_init(). */
typedef struct {
    uint8_t buf[ARREST_HDLC_MAX_FRAME]; /**< unescaped address..FCS of the frame being received */
    uint16_t len;                       /**< bytes in buf */
    uint16_t fcs;                       /**< running FCS register */
    uint8_t state;                      /**< internal: hunting, in a frame, skipping */
    uint8_t escape;                     /**< 1 after a 7D */
    uint16_t reserved;
    arrest_hdlc_stats_t stats;
} arrest_hdlc_decoder_t;

/** Put-byte callback of the streaming encoder: ARREST_OK, or a negative code that aborts the
 *  encoding. */
typedef arrest_err_t (*arrest_hdlc_put_t)(void *user, uint8_t byte);

/**
 * @brief One step of the FCS register (CRC-16/X.25 without the final xor).
 * @return the updated register
 */
uint16_t arrest_hdlc_fcs_update(uint16_t fcs, uint8_t byte);

/**
 * @brief CRC-16/X.25 of a buffer: init 0xFFFF, reflected 0x1021, final xor 0xFFFF
 *        (the value sent as FCS, low byte first). "123456789" gives 0x906E.
 * @param[in] data n bytes (may be NULL when n is 0)
 * @return the CRC; 0x0000 for (NULL, n > 0)
 */
uint16_t arrest_hdlc_fcs(const uint8_t *data, size_t n);

/**
 * @brief The control byte of a frame, as yahdlc builds it: DATA (seq << 1) | 0x10 (poll bit);
 *        ACK (seq << 5) | 0x01 (RR); NACK (seq << 5) | 0x09 (REJ).
 * @return the byte, or 0 for an invalid kind (check arguments first: arrest_hdlc_encode does)
 */
uint8_t arrest_hdlc_ctrl(arrest_hdlc_kind_t kind, uint8_t seq);

/**
 * @brief Size of the encoded frame (flags, escapes and FCS included).
 * @return the size in bytes (> 0); ARREST_ERR_NULL (payload NULL with len > 0); ARREST_ERR_RANGE
 *         (seq > 7); ARREST_ERR_PARAM (kind not DATA/ACK/NACK; ACK and NACK may carry a payload);
 *         ARREST_ERR_NOSPACE (len > ARREST_HDLC_MAX_PAYLOAD: the peer's decoder would drop it)
 */
arrest_err_t arrest_hdlc_encoded_len(arrest_hdlc_kind_t kind, uint8_t seq, const uint8_t *payload,
                                     size_t len);

/**
 * @brief Encode one frame into a caller buffer.
 * @param[in]  kind    ARREST_HDLC_DATA, ARREST_HDLC_ACK or ARREST_HDLC_NACK
 * @param[in]  seq     sequence number, 0..7
 * @param[in]  payload len bytes (DATA only; ACK and NACK take none); may alias nothing in out
 * @param[in]  len     0..ARREST_HDLC_MAX_PAYLOAD
 * @param[out] out     the frame; at most ARREST_HDLC_ENCODED_MAX(len) bytes are written
 * @param[in]  cap     size of out
 * @return the frame length in bytes (> 0); the errors of arrest_hdlc_encoded_len();
 *         ARREST_ERR_NULL (out); ARREST_ERR_NOSPACE (cap too small). On error nothing is written.
 */
arrest_err_t arrest_hdlc_encode(arrest_hdlc_kind_t kind, uint8_t seq, const uint8_t *payload,
                                size_t len, uint8_t *out, size_t cap);

/**
 * @brief Encode one frame through a put-byte callback (e.g. straight into a UART FIFO).
 * @return the number of bytes put (> 0); the errors of arrest_hdlc_encoded_len(); ARREST_ERR_NULL
 *         (put); or the first negative code put returned (then the frame is incomplete on the
 *         line: the peer's decoder drops it as damaged or too short)
 */
arrest_err_t arrest_hdlc_encode_cb(arrest_hdlc_kind_t kind, uint8_t seq, const uint8_t *payload,
                                   size_t len, arrest_hdlc_put_t put, void *user);

/** @brief Reset a decoder: hunting for a flag, counters zero. @return ARREST_OK, ARREST_ERR_NULL */
arrest_err_t arrest_hdlc_decoder_init(arrest_hdlc_decoder_t *dec);

/**
 * @brief Feed one received byte.
 * @param[in,out] dec  the decoder
 * @param[in]     byte the byte
 * @param[out]    out  the frame when 1 is returned; zeroed on every other return
 * @return 1: a good frame is in *out (its payload valid until the next call);
 *         ARREST_OK (0): no frame completed (inside a frame, or an empty frame between two flags);
 *         ARREST_ERR_CORRUPT: a frame ended with a bad FCS, was too short, carried another
 *         address, or was aborted (7D 7E);
 *         ARREST_ERR_NOSPACE: the frame exceeded ARREST_HDLC_MAX_FRAME (reported once; the rest up
 *         to the next flag is skipped);
 *         ARREST_ERR_NULL (dec or out NULL; nothing consumed)
 */
arrest_err_t arrest_hdlc_feed(arrest_hdlc_decoder_t *dec, uint8_t byte, arrest_hdlc_frame_t *out);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_HDLC_H */
