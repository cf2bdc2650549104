/*
 * Message set between the radio MCU and the controller MCU: explicit little-endian encoding.
 */
#include "arrest/proto.h"

#include <string.h>

#include "arrest/link.h"
#include "arrest/platform.h"

/* Bounded little-endian writer and reader: explicit byte order, no struct overlay. */
typedef struct {
    uint8_t *p;
    size_t pos;
} wr_t;

static void put_u8(wr_t *w, uint8_t v)
{
    w->p[w->pos++] = v;
}

static void put_u16(wr_t *w, uint16_t v)
{
    put_u8(w, (uint8_t)(v & 0xFFu));
    put_u8(w, (uint8_t)(v >> 8));
}

static void put_u32(wr_t *w, uint32_t v)
{
    put_u16(w, (uint16_t)(v & 0xFFFFu));
    put_u16(w, (uint16_t)(v >> 16));
}

/* Signed to two's complement: the conversion to unsigned is defined (modulo 2^n) in C. */
static void put_i8(wr_t *w, int8_t v)
{
    put_u8(w, (uint8_t)v);
}

static void put_i16(wr_t *w, int16_t v)
{
    put_u16(w, (uint16_t)v);
}

static void put_i32(wr_t *w, int32_t v)
{
    put_u32(w, (uint32_t)v);
}

typedef struct {
    const uint8_t *p;
    size_t pos;
} rd_t;

static uint8_t get_u8(rd_t *r)
{
    return r->p[r->pos++];
}

static uint16_t get_u16(rd_t *r)
{
    uint16_t lo = get_u8(r);
    uint16_t hi = get_u8(r);
    return (uint16_t)(lo | (uint16_t)(hi << 8));
}

static uint32_t get_u32(rd_t *r)
{
    uint32_t lo = get_u16(r);
    uint32_t hi = get_u16(r);
    return lo | (hi << 16);
}

/* Two's complement to signed without implementation-defined conversions. */
static int8_t get_i8(rd_t *r)
{
    uint8_t u = get_u8(r);
    return (u < 0x80u) ? (int8_t)u : (int8_t)((int16_t)u - 256);
}

static int16_t get_i16(rd_t *r)
{
    uint16_t u = get_u16(r);
    return (u < 0x8000u) ? (int16_t)u : (int16_t)((int32_t)u - 65536);
}

static int32_t get_i32(rd_t *r)
{
    uint32_t u = get_u32(r);
    if (u < 0x80000000u) {
        return (int32_t)u;
    }
    return (int32_t)(u - 0x80000000u) - (int32_t)0x7FFFFFFF - 1;
}

size_t arrest_proto_size(uint8_t id)
{
    switch (id) {
    case ARREST_MSG_SWEEP_START:
        return ARREST_PROTO_HDR + 7u;
    case ARREST_MSG_SWEEP_STOP:
        return ARREST_PROTO_HDR + 3u;
    case ARREST_MSG_RSSI:
        return ARREST_PROTO_HDR + 12u;
    case ARREST_MSG_RADIO_CFG:
        return ARREST_PROTO_HDR + 2u;
    case ARREST_MSG_RANGE_REQ:
        return ARREST_PROTO_HDR + 5u;
    case ARREST_MSG_RANGE_RESULT:
        return ARREST_PROTO_HDR + 8u;
    case ARREST_MSG_STATUS:
        return ARREST_PROTO_HDR + 10u;
    case ARREST_MSG_TIME_REQ:
        return ARREST_PROTO_HDR + 6u;
    case ARREST_MSG_TIME_RESP:
        return ARREST_PROTO_HDR + 10u;
    case ARREST_MSG_CONFIG:
        return ARREST_PROTO_HDR + 11u;
    default:
        return 0;
    }
}

/* The documented value sets of the enumerated fields; 1 if the message respects them. */
static int fields_valid(const arrest_msg_t *m)
{
    switch (m->id) {
    case ARREST_MSG_SWEEP_START:
        return m->u.sweep_start.dir == ARREST_DIR_CCW || m->u.sweep_start.dir == ARREST_DIR_CW;
    case ARREST_MSG_SWEEP_STOP:
        return m->u.sweep_stop.reason <= ARREST_SWEEP_STOP_ABORT;
    case ARREST_MSG_RADIO_CFG:
        return m->u.radio_cfg.channel >= 11u && m->u.radio_cfg.channel <= 26u;
    case ARREST_MSG_RANGE_RESULT:
        return m->u.range_result.status <= ARREST_RANGE_STATUS_MAX;
    case ARREST_MSG_CONFIG:
        return m->u.config.op <= ARREST_CONFIG_ANSWER && m->u.config.status <= 0;
    default:
        return 1;
    }
}

arrest_err_t arrest_proto_encode(const arrest_msg_t *msg, uint8_t *buf, size_t cap)
{
    size_t n;
    wr_t w;
    if (msg == NULL || buf == NULL) {
        return ARREST_ERR_NULL;
    }
    n = arrest_proto_size(msg->id);
    if (n == 0) {
        return ARREST_ERR_PARAM;
    }
    if (!fields_valid(msg)) {
        return ARREST_ERR_RANGE;
    }
    if (n > cap) {
        return ARREST_ERR_NOSPACE;
    }
    w.p = buf;
    w.pos = 0;
    put_u8(&w, (uint8_t)ARREST_PROTO_VERSION);
    put_u8(&w, msg->id);
    switch (msg->id) {
    case ARREST_MSG_SWEEP_START:
        put_u16(&w, msg->u.sweep_start.sweep_id);
        put_u16(&w, msg->u.sweep_start.duration_ms);
        put_u16(&w, msg->u.sweep_start.steps);
        put_i8(&w, msg->u.sweep_start.dir);
        break;
    case ARREST_MSG_SWEEP_STOP:
        put_u16(&w, msg->u.sweep_stop.sweep_id);
        put_u8(&w, msg->u.sweep_stop.reason);
        break;
    case ARREST_MSG_RSSI:
        put_u16(&w, msg->u.rssi.sweep_id);
        put_u16(&w, msg->u.rssi.index);
        put_u8(&w, msg->u.rssi.flags);
        put_i16(&w, msg->u.rssi.rssi_dbm);
        put_u8(&w, msg->u.rssi.lqi);
        put_u32(&w, msg->u.rssi.timestamp_ms);
        break;
    case ARREST_MSG_RADIO_CFG:
        put_u8(&w, msg->u.radio_cfg.channel);
        put_i8(&w, msg->u.radio_cfg.power_dbm);
        break;
    case ARREST_MSG_RANGE_REQ:
        put_u16(&w, msg->u.range_req.req_id);
        put_u8(&w, msg->u.range_req.orientation);
        put_u16(&w, msg->u.range_req.timeout_ms);
        break;
    case ARREST_MSG_RANGE_RESULT:
        put_u16(&w, msg->u.range_result.req_id);
        put_u8(&w, msg->u.range_result.orientation);
        put_u8(&w, msg->u.range_result.status);
        put_u32(&w, msg->u.range_result.tdoa_us);
        break;
    case ARREST_MSG_TIME_REQ:
        put_u16(&w, msg->u.time_req.seq);
        put_u32(&w, msg->u.time_req.t_ctrl_ms);
        break;
    case ARREST_MSG_TIME_RESP:
        put_u16(&w, msg->u.time_resp.seq);
        put_u32(&w, msg->u.time_resp.t_ctrl_ms);
        put_u32(&w, msg->u.time_resp.t_radio_ms);
        break;
    case ARREST_MSG_CONFIG:
        put_u8(&w, msg->u.config.op);
        put_u8(&w, msg->u.config.key);
        put_i8(&w, msg->u.config.status);
        put_u32(&w, msg->u.config.value_bits);
        put_u32(&w, msg->u.config.generation);
        break;
    default: /* ARREST_MSG_STATUS: the only id left after arrest_proto_size() */
        put_u8(&w, msg->u.status.source);
        put_u8(&w, msg->u.status.state);
        put_i32(&w, msg->u.status.err);
        put_u32(&w, msg->u.status.value);
        break;
    }
    return (arrest_err_t)w.pos;
}

arrest_err_t arrest_proto_decode(const uint8_t *buf, size_t len, arrest_msg_t *msg)
{
    rd_t r;
    if (msg == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(msg, 0, sizeof(*msg));
    if (buf == NULL) {
        return ARREST_ERR_NULL;
    }
    if (len < ARREST_PROTO_HDR || buf[0] != ARREST_PROTO_VERSION) {
        return ARREST_ERR_CORRUPT;
    }
    if (arrest_proto_size(buf[1]) == 0 || arrest_proto_size(buf[1]) != len) {
        return ARREST_ERR_CORRUPT;
    }
    r.p = buf;
    r.pos = ARREST_PROTO_HDR;
    msg->id = buf[1];
    switch (msg->id) {
    case ARREST_MSG_SWEEP_START:
        msg->u.sweep_start.sweep_id = get_u16(&r);
        msg->u.sweep_start.duration_ms = get_u16(&r);
        msg->u.sweep_start.steps = get_u16(&r);
        msg->u.sweep_start.dir = get_i8(&r);
        break;
    case ARREST_MSG_SWEEP_STOP:
        msg->u.sweep_stop.sweep_id = get_u16(&r);
        msg->u.sweep_stop.reason = get_u8(&r);
        break;
    case ARREST_MSG_RSSI:
        msg->u.rssi.sweep_id = get_u16(&r);
        msg->u.rssi.index = get_u16(&r);
        msg->u.rssi.flags = get_u8(&r);
        msg->u.rssi.rssi_dbm = get_i16(&r);
        msg->u.rssi.lqi = get_u8(&r);
        msg->u.rssi.timestamp_ms = get_u32(&r);
        break;
    case ARREST_MSG_RADIO_CFG:
        msg->u.radio_cfg.channel = get_u8(&r);
        msg->u.radio_cfg.power_dbm = get_i8(&r);
        break;
    case ARREST_MSG_RANGE_REQ:
        msg->u.range_req.req_id = get_u16(&r);
        msg->u.range_req.orientation = get_u8(&r);
        msg->u.range_req.timeout_ms = get_u16(&r);
        break;
    case ARREST_MSG_RANGE_RESULT:
        msg->u.range_result.req_id = get_u16(&r);
        msg->u.range_result.orientation = get_u8(&r);
        msg->u.range_result.status = get_u8(&r);
        msg->u.range_result.tdoa_us = get_u32(&r);
        break;
    case ARREST_MSG_TIME_REQ:
        msg->u.time_req.seq = get_u16(&r);
        msg->u.time_req.t_ctrl_ms = get_u32(&r);
        break;
    case ARREST_MSG_TIME_RESP:
        msg->u.time_resp.seq = get_u16(&r);
        msg->u.time_resp.t_ctrl_ms = get_u32(&r);
        msg->u.time_resp.t_radio_ms = get_u32(&r);
        break;
    case ARREST_MSG_CONFIG:
        msg->u.config.op = get_u8(&r);
        msg->u.config.key = get_u8(&r);
        msg->u.config.status = get_i8(&r);
        msg->u.config.value_bits = get_u32(&r);
        msg->u.config.generation = get_u32(&r);
        break;
    default: /* ARREST_MSG_STATUS */
        msg->u.status.source = get_u8(&r);
        msg->u.status.state = get_u8(&r);
        msg->u.status.err = get_i32(&r);
        msg->u.status.value = get_u32(&r);
        break;
    }
    if (!fields_valid(msg)) {
        memset(msg, 0, sizeof(*msg));
        return ARREST_ERR_CORRUPT;
    }
    return ARREST_OK;
}

/* ------------------------------------------------------------------ counter reports */

const char *arrest_counter_name(uint8_t id)
{
    static const char *const names[ARREST_CTR_COUNT] = {
        NULL,
        "log_drops",
        "uart_rx_overruns",
        "irq_msg_drops",
        "uart_tx_drops",
        "link_tx_dropped",
        "link_tx_retries",
        "link_rx_lost",
        "link_rx_errors",
        "record_drops",
        "beacons_not_leader",
        "beacons_duplicate",
        "beacons_lost",
        "bins_missing",
        "index_drift",
        "index_drifts",
        "records_refused",
        "bad_msgs",
    };
    return id < (uint8_t)ARREST_CTR_COUNT ? names[id] : NULL;
}

arrest_err_t arrest_counter_report_init(arrest_counter_report_t *rep, uint32_t period_ms)
{
    if (rep == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(rep, 0, sizeof(*rep));
    if (period_ms == 0u) {
        return ARREST_ERR_PARAM;
    }
    rep->period_ms = period_ms;
    return ARREST_OK;
}

arrest_err_t arrest_counter_report_poll(arrest_counter_report_t *rep, uint32_t now_ms,
                                        const arrest_counter_t *ctr, size_t n,
                                        arrest_proto_send_t send, void *user)
{
    arrest_msg_t m;
    const arrest_counter_t *c;
    if (rep == NULL || ctr == NULL || send == NULL) {
        return ARREST_ERR_NULL;
    }
    if (n == 0u || n > 255u || rep->period_ms == 0u) {
        return ARREST_ERR_PARAM;
    }
    if (rep->started && (uint32_t)(now_ms - rep->t_last_ms) < rep->period_ms) {
        return 0;
    }
    if (rep->next >= n) {
        rep->next = 0;
    }
    c = &ctr[rep->next];
    memset(&m, 0, sizeof(m));
    m.id = (uint8_t)ARREST_MSG_STATUS;
    m.u.status.source = ARREST_STATUS_SRC_COUNTER;
    m.u.status.state = c->id;
    m.u.status.value = c->value;
    if (send(user, &m) != ARREST_OK) {
        return 0; /* the same counter at the next poll */
    }
    rep->next = (uint8_t)((rep->next + 1u) % n);
    rep->t_last_ms = now_ms; /* not += period: no burst of reports after a stall */
    rep->started = 1;
    rep->sent++;
    return 1;
}

arrest_err_t arrest_proto_link_send(void *link, const arrest_msg_t *msg)
{
    uint8_t buf[ARREST_PROTO_MAX];
    arrest_err_t n = arrest_proto_encode(msg, buf, sizeof(buf));
    if (n < 0) {
        return n;
    }
    return arrest_link_send((arrest_link_t *)link, buf, (size_t)n);
}
