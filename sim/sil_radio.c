/*
 * The software-in-the-loop radio MCU (sil_radio.h), after ports/riot/radio's tracking mode.
 */
#include <string.h>

#include "sil_radio.h"

/* Records stay tagged this long past a sweep's duration when its SWEEP_STOP never comes. */
#define SWEEP_GRACE_MS 500u

static uint32_t r_clock(void *u)
{
    const sil_radio_t *r = u;
    return r->clock0_ms + r->t_ms;
}

static arrest_err_t r_write(void *u, const uint8_t *data, size_t len)
{
    sil_radio_t *r = u;
    r->write(r->write_user, data, len);
    return ARREST_OK;
}

static arrest_err_t r_send(sil_radio_t *r, const arrest_msg_t *m)
{
    return arrest_proto_link_send(&r->link, m);
}

static void r_deliver(void *u, const uint8_t *payload, uint16_t len)
{
    sil_radio_t *r = u;
    arrest_msg_t m;
    if (arrest_proto_decode(payload, len, &m) != ARREST_OK) {
        return;
    }
    if (m.id == ARREST_MSG_SWEEP_START) {
        r->sweep_active = 1;
        r->sweep_id = m.u.sweep_start.sweep_id;
        r->sweep_t0_ms = r_clock(r);
        r->sweep_ms = m.u.sweep_start.duration_ms;
        r->counter = 0;
        r->sweep_starts++;
    } else if (m.id == ARREST_MSG_SWEEP_STOP) {
        if (r->sweep_active && m.u.sweep_stop.sweep_id == r->sweep_id) {
            r->sweep_active = 0;
            r->counter = 0;
        }
    } else if (m.id == ARREST_MSG_CONFIG && m.u.config.op == ARREST_CONFIG_ANSWER) {
        r->config = m.u.config;
        r->config_answers++;
    } else if (m.id == ARREST_MSG_STATUS && m.u.status.source == ARREST_STATUS_SRC_COUNTER &&
               m.u.status.state < (uint8_t)ARREST_CTR_COUNT) {
        r->ctl_counter[m.u.status.state] = m.u.status.value;
        r->ctl_counter_seen |= 1u << m.u.status.state;
        r->ctl_reports++;
    } else if (m.id == ARREST_MSG_TIME_REQ) {
        /* a newer probe replaces an answer not yet sent */
        r->time_resp.seq = m.u.time_req.seq;
        r->time_resp.t_ctrl_ms = m.u.time_req.t_ctrl_ms;
        r->time_resp.t_radio_ms = r_clock(r);
        r->time_pending = 1;
        r->time_reqs++;
    }
}

static void r_start(sil_radio_t *r, uint32_t clock0_ms)
{
    sil_radio_write_t write = r->write;
    void *user = r->write_user;
    uint32_t resets = r->resets;
    memset(r, 0, sizeof(*r));
    r->write = write;
    r->write_user = user;
    r->resets = resets;
    r->clock0_ms = clock0_ms;
    r->plat.user = r;
    r->plat.clock_ms = r_clock;
    r->plat.uart_write = r_write;
    {
        /* a new link session on every boot, as the RIOT radio's hardware random number gives */
        arrest_link_config_t lcfg = ARREST_LINK_CONFIG_INIT;
        lcfg.boot_nonce = 0x5A000000u + resets * 0x9E3779B9u;
        (void)arrest_link_init(&r->link, &lcfg, &r->plat, r_deliver, r);
    }
    r->hello_pending = 1;
}

void sil_radio_init(sil_radio_t *r, uint32_t clock0_ms, sil_radio_write_t write, void *user)
{
    memset(r, 0, sizeof(*r));
    r->write = write;
    r->write_user = user;
    r_start(r, clock0_ms);
}

void sil_radio_reset(sil_radio_t *r, uint32_t clock0_ms)
{
    r->resets++;
    r_start(r, clock0_ms);
}

arrest_err_t sil_radio_send(sil_radio_t *r, const arrest_msg_t *m)
{
    return r_send(r, m);
}

void sil_radio_input(sil_radio_t *r, const uint8_t *data, size_t n)
{
    (void)arrest_link_input(&r->link, data, n);
}

static void send_pending(sil_radio_t *r)
{
    arrest_msg_t m;
    memset(&m, 0, sizeof(m));
    if (r->hello_pending && !arrest_link_busy(&r->link)) {
        /* the link's sequence numbers begin at 0 again */
        m.id = (uint8_t)ARREST_MSG_STATUS;
        m.u.status.source = ARREST_STATUS_SRC_APP;
        m.u.status.state = 1u;
        m.u.status.value = ARREST_PROTO_VERSION;
        if (r_send(r, &m) == ARREST_OK) {
            r->hello_pending = 0;
        }
    }
    /* a clock probe's answer before any record: its round trip bounds the clock estimate */
    if (r->time_pending && !arrest_link_busy(&r->link)) {
        m.id = (uint8_t)ARREST_MSG_TIME_RESP;
        m.u.time_resp = r->time_resp;
        if (r_send(r, &m) == ARREST_OK) {
            r->time_pending = 0;
        }
    }
    while (r->q_len > 0u && !arrest_link_busy(&r->link)) {
        m.id = (uint8_t)ARREST_MSG_RSSI;
        m.u.rssi = r->q[r->q_head];
        if (r_send(r, &m) != ARREST_OK) {
            break;
        }
        r->q_head = (r->q_head + 1u) % SIL_RADIO_QUEUE;
        r->q_len--;
        r->sent++;
    }
}

void sil_radio_tick(sil_radio_t *r)
{
    r->t_ms++;
    (void)arrest_link_poll(&r->link);
    send_pending(r);
}

void sil_radio_beacon(sil_radio_t *r, int rssi_dbm)
{
    arrest_msg_rssi_t *rec;
    uint32_t now = r_clock(r);
    if (r->sweep_active && now - r->sweep_t0_ms > r->sweep_ms + SWEEP_GRACE_MS) {
        r->sweep_active = 0; /* its SWEEP_STOP was lost: stop tagging */
        r->counter = 0;
    }
    if (r->q_len == SIL_RADIO_QUEUE) {
        r->queue_drops++;
        r->counter++;
        return;
    }
    rec = &r->q[(r->q_head + r->q_len) % SIL_RADIO_QUEUE];
    memset(rec, 0, sizeof(*rec));
    rec->sweep_id = r->sweep_active ? r->sweep_id : 0u;
    rec->index = r->counter++;
    rec->flags = 0; /* index counts samples: the controller bins by its antenna step */
    rec->rssi_dbm = (int16_t)(rssi_dbm < ARREST_RSSI_MIN_DBM ? ARREST_RSSI_MIN_DBM : rssi_dbm);
    rec->lqi = 200u;
    rec->timestamp_ms = now;
    r->q_len++;
    r->queued++;
    send_pending(r);
}
