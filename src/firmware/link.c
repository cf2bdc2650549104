/*
 * Stop-and-wait ARQ over HDLC frames.
 */
#include "arrest/link.h"

#include <string.h>

/* An ACK or NACK frame: 2 flags, address, control, 2 FCS bytes, each possibly escaped. */
#define SFRAME_MAX ARREST_HDLC_ENCODED_MAX(0)

static uint32_t now_ms(const arrest_link_t *l)
{
    return l->plat->clock_ms(l->plat->user);
}

static void uart_out(arrest_link_t *l, const uint8_t *data, size_t n)
{
    if (l->plat->uart_write(l->plat->user, data, n) != ARREST_OK) {
        l->stats.tx_uart_errors++;
    }
}

static void send_sframe(arrest_link_t *l, arrest_hdlc_kind_t kind, uint8_t seq)
{
    uint8_t buf[SFRAME_MAX];
    arrest_err_t n = arrest_hdlc_encode(kind, seq, NULL, 0, buf, sizeof(buf));
    if (n > 0) {
        uart_out(l, buf, (size_t)n);
        if (kind == ARREST_HDLC_ACK) {
            l->stats.tx_acks++;
        } else {
            l->stats.tx_nacks++;
        }
    }
}

static void transmit(arrest_link_t *l)
{
    uart_out(l, l->tx_frame, l->tx_len);
    l->stats.tx_data_frames++;
    l->tx_time_ms = now_ms(l);
}

arrest_err_t arrest_link_init(arrest_link_t *link, const arrest_link_config_t *cfg,
                              const arrest_platform_t *plat, arrest_link_deliver_t deliver,
                              void *user)
{
    static const arrest_link_config_t def = ARREST_LINK_CONFIG_INIT;
    if (link == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(link, 0, sizeof(*link));
    if (arrest_platform_missing(plat, ARREST_PLAT_CLOCK | ARREST_PLAT_UART) != 0u) {
        return ARREST_ERR_NULL;
    }
    if (cfg == NULL) {
        cfg = &def;
    }
    if (cfg->rto_ms == 0u) {
        return ARREST_ERR_PARAM;
    }
    link->cfg = *cfg;
    link->plat = plat;
    link->deliver = deliver;
    link->deliver_user = user;
    link->rx_last = ARREST_HDLC_SEQ_MASK; /* so that the first expected number is 0 */
    return arrest_hdlc_decoder_init(&link->dec);
}

arrest_err_t arrest_link_send(arrest_link_t *link, const uint8_t *payload, size_t len)
{
    arrest_err_t n;
    if (link == NULL || link->plat == NULL) {
        return ARREST_ERR_NULL;
    }
    if (link->tx_busy) {
        return ARREST_ERR_STATE;
    }
    n = arrest_hdlc_encode(ARREST_HDLC_DATA, link->tx_seq, payload, len, link->tx_frame,
                           sizeof(link->tx_frame));
    if (n < 0) {
        return n;
    }
    link->tx_len = (uint16_t)n;
    link->tx_busy = 1;
    link->tx_tries = 0;
    link->stats.tx_accepted++;
    transmit(link);
    return ARREST_OK;
}

static void tx_done(arrest_link_t *l)
{
    l->tx_busy = 0;
    l->tx_seq = (uint8_t)((l->tx_seq + 1u) & ARREST_HDLC_SEQ_MASK);
}

static void on_sframe(arrest_link_t *l, const arrest_hdlc_frame_t *f)
{
    if (!l->tx_busy || f->seq != l->tx_seq) {
        l->stats.rx_stale++;
        return;
    }
    if (f->kind == ARREST_HDLC_ACK) {
        l->stats.rx_acks++;
        l->stats.tx_acked++;
        tx_done(l);
        return;
    }
    /* NACK of the outstanding frame: retransmit now if retries remain; else the timer drops it */
    l->stats.rx_nacks++;
    if (l->tx_tries < l->cfg.max_retries) {
        l->tx_tries++;
        l->stats.tx_retries++;
        transmit(l);
    }
}

static int on_data(arrest_link_t *l, const arrest_hdlc_frame_t *f)
{
    l->stats.rx_data++;
    /* ACK first: the peer may move on while this side processes the payload */
    send_sframe(l, ARREST_HDLC_ACK, f->seq);
    if (l->rx_have && f->seq == l->rx_last && f->fcs == l->rx_last_fcs) {
        l->stats.rx_duplicates++;
        return 0;
    }
    if (l->rx_have && f->seq != ((l->rx_last + 1u) & ARREST_HDLC_SEQ_MASK)) {
        l->stats.rx_gaps++;
    }
    l->rx_last = f->seq;
    l->rx_last_fcs = f->fcs;
    l->rx_have = 1;
    l->stats.rx_delivered++;
    if (l->deliver != NULL) {
        l->deliver(l->deliver_user, f->payload, f->len);
    }
    return 1;
}

arrest_err_t arrest_link_input(arrest_link_t *link, const uint8_t *data, size_t n)
{
    arrest_err_t delivered = 0;
    size_t i;
    if (link == NULL || link->plat == NULL || (data == NULL && n > 0)) {
        return ARREST_ERR_NULL;
    }
    for (i = 0; i < n; i++) {
        arrest_hdlc_frame_t f;
        uint32_t fcs_before = link->dec.stats.fcs_errors;
        arrest_err_t r = arrest_hdlc_feed(&link->dec, data[i], &f);
        if (r == 1) {
            if (f.kind == ARREST_HDLC_DATA) {
                delivered += on_data(link, &f);
            } else if ((f.kind == ARREST_HDLC_ACK || f.kind == ARREST_HDLC_NACK) && f.len == 0) {
                on_sframe(link, &f);
            } else {
                link->stats.rx_other++;
            }
        } else if (r == ARREST_ERR_CORRUPT && link->cfg.nack_on_error &&
                   link->dec.stats.fcs_errors != fcs_before) {
            send_sframe(link, ARREST_HDLC_NACK,
                        (uint8_t)((link->rx_last + 1u) & ARREST_HDLC_SEQ_MASK));
        }
    }
    return delivered;
}

arrest_err_t arrest_link_poll(arrest_link_t *link)
{
    uint32_t now;
    if (link == NULL || link->plat == NULL) {
        return ARREST_ERR_NULL;
    }
    if (!link->tx_busy) {
        return ARREST_OK;
    }
    now = now_ms(link);
    if ((uint32_t)(now - link->tx_time_ms) < link->cfg.rto_ms) {
        return ARREST_OK;
    }
    if (link->tx_tries < link->cfg.max_retries) {
        link->tx_tries++;
        link->stats.tx_retries++;
        transmit(link);
        return ARREST_OK;
    }
    link->stats.tx_dropped++;
    tx_done(link);
    return ARREST_ERR_TIMEOUT;
}

int arrest_link_busy(const arrest_link_t *link)
{
    return (link != NULL && link->tx_busy) ? 1 : 0;
}
