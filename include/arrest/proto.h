/*
 * Messages between the radio MCU (OpenMote: beacons, RSSI, TDoA exchange) and the controller MCU
 * (mbed: stepper, tracker, motors), carried as link payloads (arrest/link.h).
 *
 * Encoding: byte 0 is the protocol version (ARREST_PROTO_VERSION), byte 1 the message id, then the
 * fields in the order of the structs below, little-endian, without padding; signed fields in two's
 * complement. Every message has a fixed length (arrest_proto_size()); a decoder rejects any other
 * length, any other version and unknown ids. docs/firmware.md has the table of ids, fields,
 * offsets and sizes.
 *
 * Version 1 is the first. A change of any layout takes a new version number; both ends must
 * speak the same version. A receiver that refuses a message for its version finds the peer's
 * version in byte 0 (report it, e.g. in a STATUS message).
 *
 * Layer: firmware (uses core, CANE, CAST and the platform callbacks).
 */
#ifndef ARREST_PROTO_H
#define ARREST_PROTO_H

#include <stddef.h>
#include <stdint.h>

#include "arrest/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Protocol version written into, and required from, every message. */
#define ARREST_PROTO_VERSION 1u
/** Header bytes (version, id). */
#define ARREST_PROTO_HDR 2u
/** Longest encoded message, bytes (fits an HDLC payload: ARREST_HDLC_MAX_PAYLOAD >= this). */
#define ARREST_PROTO_MAX 14u

/** Message ids. */
typedef enum {
    ARREST_MSG_SWEEP_START = 0x01,  /**< controller -> radio: an RSSI sweep begins */
    ARREST_MSG_SWEEP_STOP = 0x02,   /**< controller -> radio: the sweep ended */
    ARREST_MSG_RSSI = 0x03,         /**< radio -> controller: one received beacon */
    ARREST_MSG_RADIO_CFG = 0x04,    /**< controller -> radio: channel and transmit power */
    ARREST_MSG_RANGE_REQ = 0x05,    /**< controller -> radio: run one TDoA exchange */
    ARREST_MSG_RANGE_RESULT = 0x06, /**< radio -> controller: its outcome */
    ARREST_MSG_STATUS = 0x07,       /**< either way: state and last error of a module */
    ARREST_MSG_TIME_REQ = 0x08,     /**< controller -> radio: clock probe (also the heartbeat) */
    ARREST_MSG_TIME_RESP = 0x09,    /**< radio -> controller: the probe, stamped by the radio */
    ARREST_MSG_CONFIG = 0x0A        /**< a host tool <-> an MCU: stored configuration get / set
                                         and the answer (arrest/store.h) */
} arrest_msg_id_t;

/** SWEEP_START (7 payload bytes). */
typedef struct {
    uint16_t sweep_id;    /**< the radio tags this sweep's RSSI records with it */
    uint16_t duration_ms; /**< planned duration of the revolution */
    uint16_t steps;       /**< antenna steps in the revolution (ARREST_SWEEP_BINS) */
    int8_t dir;           /**< ARREST_DIR_CCW (+1) or ARREST_DIR_CW (-1) */
} arrest_msg_sweep_start_t;

/** SWEEP_STOP (3 payload bytes). */
typedef struct {
    uint16_t sweep_id;
    uint8_t reason; /**< ARREST_SWEEP_STOP_DONE or ARREST_SWEEP_STOP_ABORT */
} arrest_msg_sweep_stop_t;

#define ARREST_SWEEP_STOP_DONE 0u
#define ARREST_SWEEP_STOP_ABORT 1u

/** RSSI flag: `index` is the antenna step (bin) the radio knows; else a sample counter and the
 *  controller bins the record by the step it is at. */
#define ARREST_RSSI_INDEX_IS_STEP 0x01u

/** RSSI record (12 payload bytes). */
typedef struct {
    uint16_t sweep_id;     /**< from SWEEP_START (0: untagged, binned by the current sweep) */
    uint16_t index;        /**< sample counter, or antenna step with ARREST_RSSI_INDEX_IS_STEP */
    uint8_t flags;         /**< ARREST_RSSI_* */
    int16_t rssi_dbm;      /**< RSSI as the radio reports it, dBm */
    uint8_t lqi;           /**< 802.15.4 link quality indicator, 0..255 */
    uint32_t timestamp_ms; /**< radio MCU clock at reception */
} arrest_msg_rssi_t;

/** RADIO_CFG (2 payload bytes). */
typedef struct {
    uint8_t channel;   /**< 802.15.4 channel, 11..26 (26 tracking, 25 ranging on the prototype) */
    int8_t power_dbm;  /**< transmit power, dBm */
} arrest_msg_radio_cfg_t;

/** RANGE_REQ (5 payload bytes). */
typedef struct {
    uint16_t req_id;      /**< echoed in the result */
    uint8_t orientation;  /**< index of the antenna orientation (0 .. orientations-1) */
    uint16_t timeout_ms;  /**< how long the radio waits for RF and ping after GO, ms (0: its
                               default) */
} arrest_msg_range_req_t;

/** RANGE_RESULT status. */
#define ARREST_RANGE_OK 0u       /**< tdoa_us is valid */
#define ARREST_RANGE_NO_RDY 1u   /**< the RangeMote never answered REQ (retries exhausted) */
#define ARREST_RANGE_NO_PING 2u  /**< RF packet or ultrasound ping missing after GO */
#define ARREST_RANGE_BAD 3u      /**< ultrasound before RF, or TDoA beyond the timeout */
#define ARREST_RANGE_BUSY 4u     /**< an exchange was already running */
#define ARREST_RANGE_STATUS_MAX 4u

/** RANGE_RESULT (8 payload bytes). */
typedef struct {
    uint16_t req_id;
    uint8_t orientation;
    uint8_t status;   /**< ARREST_RANGE_* */
    uint32_t tdoa_us; /**< ultrasound arrival minus RF arrival, us (0 unless status is OK) */
} arrest_msg_range_result_t;

/** STATUS (10 payload bytes). */
typedef struct {
    uint8_t source;  /**< module: ARREST_STATUS_SRC_* */
    uint8_t state;   /**< the module's state machine state */
    int32_t err;     /**< last arrest_err_t (0 if none) */
    uint32_t value;  /**< a module-defined figure (a counter, the protocol version...) */
} arrest_msg_status_t;

#define ARREST_STATUS_SRC_LINK 1u
#define ARREST_STATUS_SRC_SCAN 2u
#define ARREST_STATUS_SRC_RANGING 3u
#define ARREST_STATUS_SRC_MOVE 4u
#define ARREST_STATUS_SRC_APP 5u
/** A counter report: `state` is the counter's id (arrest_counter_id_t), `err` 0, `value` the
 *  count since the sender booted (wrapping at 2^32; a flag: 0 or 1). The layout of STATUS is
 *  unchanged (protocol version 1): a receiver that does not know this source reads it as any
 *  other STATUS. */
#define ARREST_STATUS_SRC_COUNTER 6u

/** The counters an MCU reports in STATUS (source ARREST_STATUS_SRC_COUNTER): every place
 *  where it drops or refuses something, and the antenna's index drift flag. An MCU reports
 *  those it has (docs/firmware.md, "Counters in STATUS"). */
typedef enum {
    ARREST_CTR_LOG_DROPS = 1,         /**< log lines dropped: the console buffer was full */
    ARREST_CTR_UART_RX_OVERRUNS = 2,  /**< bytes lost on reception: the receive buffer was full */
    ARREST_CTR_IRQ_MSG_DROPS = 3,     /**< messages from interrupts lost: the queue was full */
    ARREST_CTR_UART_TX_DROPS = 4,     /**< frames the UART's transmit buffer refused (link
                                           tx_uart_errors; the link sends them again) */
    ARREST_CTR_LINK_TX_DROPPED = 5,   /**< frames dropped after the link's retries */
    ARREST_CTR_LINK_TX_RETRIES = 6,   /**< retransmissions */
    ARREST_CTR_LINK_RX_LOST = 7,      /**< frames the peer dropped (gaps in its counters) */
    ARREST_CTR_LINK_RX_ERRORS = 8,    /**< damaged frames: FCS, runt, abort, address, overlong */
    ARREST_CTR_RECORD_DROPS = 9,      /**< RSSI records dropped: the record queue was full */
    ARREST_CTR_BEACONS_NOT_LEADER = 10, /**< beacons from another source address, refused */
    ARREST_CTR_BEACONS_DUPLICATE = 11,  /**< beacons with a sequence number seen before */
    ARREST_CTR_BEACONS_LOST = 12,     /**< gaps in the Leader's beacon sequence numbers */
    ARREST_CTR_BINS_MISSING = 13,     /**< scan bins marked missing (a late stepper) */
    ARREST_CTR_INDEX_DRIFT = 14,      /**< flag: the index mark was last seen off position */
    ARREST_CTR_INDEX_DRIFTS = 15,     /**< sightings of the index mark off position */
    ARREST_CTR_RECORDS_REFUSED = 16,  /**< RSSI records the controller did not bin */
    ARREST_CTR_BAD_MSGS = 17,         /**< messages refused (decoder, or the wrong direction) */
    ARREST_CTR_COUNT = 18             /**< one past the last id */
} arrest_counter_id_t;

/** @brief The counter's name as host tools print it ("log_drops", ...), NULL for an unknown
 *         id. */
const char *arrest_counter_name(uint8_t id);

/** TIME_REQ (6 payload bytes): sent by the controller; arrest/clock.h. */
typedef struct {
    uint16_t seq;       /**< the controller's probe counter, echoed */
    uint32_t t_ctrl_ms; /**< controller clock when the probe was first handed to the link */
} arrest_msg_time_req_t;

/** TIME_RESP (10 payload bytes): the radio's answer to a TIME_REQ. */
typedef struct {
    uint16_t seq;        /**< the request's seq */
    uint32_t t_ctrl_ms;  /**< the request's t_ctrl_ms, echoed unchanged */
    uint32_t t_radio_ms; /**< radio MCU clock when the request was delivered to it (the clock
                              that stamps RSSI records) */
} arrest_msg_time_resp_t;

/** CONFIG operations. */
#define ARREST_CONFIG_GET 0u    /**< ask for a key's value */
#define ARREST_CONFIG_SET 1u    /**< set a key's value and save the record */
#define ARREST_CONFIG_ANSWER 2u /**< the answer to either: status, value, generation */

/** CONFIG (11 payload bytes). */
typedef struct {
    uint8_t op;          /**< ARREST_CONFIG_* */
    uint8_t key;         /**< arrest_store_key_t */
    int8_t status;       /**< answer: ARREST_OK or the arrest_err_t that refused it */
    uint32_t value_bits; /**< the value as IEEE-754 binary32 bits */
    uint32_t generation; /**< answer: the stored record's generation (0: none) */
} arrest_msg_config_t;

/** One message: id plus the fields of that id. */
typedef struct {
    uint8_t id; /**< arrest_msg_id_t */
    union {
        arrest_msg_sweep_start_t sweep_start;
        arrest_msg_sweep_stop_t sweep_stop;
        arrest_msg_rssi_t rssi;
        arrest_msg_radio_cfg_t radio_cfg;
        arrest_msg_range_req_t range_req;
        arrest_msg_range_result_t range_result;
        arrest_msg_status_t status;
        arrest_msg_time_req_t time_req;
        arrest_msg_time_resp_t time_resp;
        arrest_msg_config_t config;
    } u;
} arrest_msg_t;

/** A way to send a message to the other MCU (e.g. arrest_proto_link_send() over a serial link).
 *  Returning an error (e.g. ARREST_ERR_STATE while the link is busy) makes the caller try again
 *  on its next poll. */
typedef arrest_err_t (*arrest_proto_send_t)(void *user, const arrest_msg_t *msg);

/** One counter as an MCU reports it. */
typedef struct {
    uint8_t id;     /**< arrest_counter_id_t */
    uint32_t value; /**< its value now */
} arrest_counter_t;

/** Round-robin counter reports: one STATUS every period_ms, the next counter each time. */
typedef struct {
    uint32_t period_ms; /**< between two reports */
    uint32_t t_last_ms; /**< the last report */
    uint32_t sent;      /**< reports sent */
    uint8_t next;       /**< index of the next counter to report */
    uint8_t started;    /**< 0 until the first report */
} arrest_counter_report_t;

/** @brief Reports every period_ms (the first at the first poll).
 *  @return ARREST_OK; ARREST_ERR_NULL; ARREST_ERR_PARAM (period 0) */
arrest_err_t arrest_counter_report_init(arrest_counter_report_t *rep, uint32_t period_ms);

/**
 * @brief Send the next counter's STATUS when a report is due. A refused send (the link busy) is
 *        tried again at the next poll, with the same counter.
 * @param rep  the reporter
 * @param now_ms the sender's clock
 * @param ctr  the counters, n of them (their values now)
 * @param send how to send (e.g. arrest_proto_encode + arrest_link_send)
 * @return 1 when one was sent, 0 when none was due or the send was refused; ARREST_ERR_NULL;
 *         ARREST_ERR_PARAM (n 0 or above 255)
 */
arrest_err_t arrest_counter_report_poll(arrest_counter_report_t *rep, uint32_t now_ms,
                                        const arrest_counter_t *ctr, size_t n,
                                        arrest_proto_send_t send, void *user);

/**
 * @brief Encode a message and send it over a serial link as one data frame: an
 *        arrest_proto_send_t whose user pointer is the arrest_link_t (link.h) to send on.
 * @param[in] link the arrest_link_t
 * @param[in] msg  the message
 * @return arrest_proto_encode()'s error, or arrest_link_send()'s result (ARREST_OK when the frame
 *         was taken; ARREST_ERR_STATE while a frame is outstanding)
 */
arrest_err_t arrest_proto_link_send(void *link, const arrest_msg_t *msg);

/**
 * @brief Encoded length of a message id, header included.
 * @return the length in bytes, or 0 for an unknown id
 */
size_t arrest_proto_size(uint8_t id);

/**
 * @brief Encode a message.
 * @param[in]  msg the message
 * @param[out] buf the bytes (nothing written on error)
 * @param[in]  cap size of buf
 * @return the length (> 0); ARREST_ERR_NULL; ARREST_ERR_PARAM (unknown id); ARREST_ERR_RANGE (a
 *         field outside its documented values: dir, reason, channel, status); ARREST_ERR_NOSPACE
 */
arrest_err_t arrest_proto_encode(const arrest_msg_t *msg, uint8_t *buf, size_t cap);

/**
 * @brief Decode a message.
 * @param[in]  buf len bytes
 * @param[out] msg the message (zeroed on error)
 * @return ARREST_OK; ARREST_ERR_NULL; ARREST_ERR_CORRUPT (shorter than a header, other version,
 *         unknown id, length not that of the id, or a field outside its documented values)
 */
arrest_err_t arrest_proto_decode(const uint8_t *buf, size_t len, arrest_msg_t *msg);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_PROTO_H */
