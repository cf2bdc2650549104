/*
 * Stop-and-wait ARQ over HDLC frames, with a 16-bit frame counter and sessions started by a boot
 * nonce (arrest/link.h).
 */
#include "arrest/link.h"

#include <string.h>

/* An ACK or RESYNC frame: 2 flags, address, control, its echo, 2 FCS bytes, each possibly
 * escaped. */
#define SFRAME_MAX ARREST_HDLC_ENCODED_MAX(ARREST_LINK_ECHO)

/* The link header of a received data frame. */
typedef struct {
    uint8_t flags;
    uint16_t ctr;
    uint32_t nonce;
} hdr_t;

static void put16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

static void put32(uint8_t *p, uint32_t v)
{
    put16(p, (uint16_t)v);
    put16(p + 2, (uint16_t)(v >> 16));
}

static uint16_t get16(const uint8_t *p)
{
    return (uint16_t)(p[0] | (p[1] << 8));
}

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)get16(p) | ((uint32_t)get16(p + 2) << 16);
}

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

/* An ACK or RESYNC (echo: the frame's counter and nonce), or an FCS NACK (echo NULL). */
static void send_sframe(arrest_link_t *l, arrest_hdlc_kind_t kind, uint8_t seq, const hdr_t *echo)
{
    uint8_t buf[SFRAME_MAX];
    uint8_t pl[ARREST_LINK_ECHO];
    arrest_err_t n;
    if (echo != NULL) {
        put16(pl, echo->ctr);
        put32(pl + 2, echo->nonce);
    }
    n = arrest_hdlc_encode(kind, seq, pl, echo != NULL ? sizeof(pl) : 0u, buf, sizeof(buf));
    if (n > 0) {
        uart_out(l, buf, (size_t)n);
        if (kind == ARREST_HDLC_ACK) {
            l->stats.tx_acks++;
        } else if (echo != NULL) {
            l->stats.tx_resyncs++;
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

/* Encode the outstanding message with its header into tx_frame. */
static arrest_err_t encode_tx(arrest_link_t *l)
{
    uint8_t pl[ARREST_HDLC_MAX_PAYLOAD];
    arrest_err_t n;
    pl[0] = l->tx_syn ? (uint8_t)ARREST_LINK_SYN : 0u;
    put16(pl + 1, l->tx_ctr);
    put32(pl + 3, l->tx_nonce);
    if (l->tx_msg_len > 0u) {
        memcpy(pl + ARREST_LINK_HDR, l->tx_msg, l->tx_msg_len);
    }
    n = arrest_hdlc_encode(ARREST_HDLC_DATA, l->tx_seq, pl, ARREST_LINK_HDR + l->tx_msg_len,
                           l->tx_frame, sizeof(l->tx_frame));
    if (n > 0) {
        l->tx_len = (uint16_t)n;
    }
    return n;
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
    link->tx_syn = 1;
    link->tx_nonce = cfg->boot_nonce;
    link->rx_last = ARREST_HDLC_SEQ_MASK; /* so that the first expected number is 0 */
    return arrest_hdlc_decoder_init(&link->dec);
}

arrest_err_t arrest_link_send(arrest_link_t *link, const uint8_t *payload, size_t len)
{
    arrest_err_t n;
    if (link == NULL || link->plat == NULL || (payload == NULL && len > 0u)) {
        return ARREST_ERR_NULL;
    }
    if (link->tx_busy) {
        return ARREST_ERR_STATE;
    }
    if (len > ARREST_LINK_MAX_PAYLOAD) {
        return ARREST_ERR_NOSPACE;
    }
    if (len > 0u) {
        memcpy(link->tx_msg, payload, len);
    }
    link->tx_msg_len = (uint16_t)len;
    link->tx_seq = (uint8_t)(link->tx_ctr & ARREST_HDLC_SEQ_MASK);
    n = encode_tx(link);
    if (n < 0) {
        return n;
    }
    link->tx_busy = 1;
    link->tx_tries = 0;
    link->stats.tx_accepted++;
    transmit(link);
    return ARREST_OK;
}

/* The outstanding frame is done (ACKed, or dropped): the next payload takes the next counter. A
 * session none of whose frames was ACKed is abandoned with its frame: the next one starts a new
 * session (a peer that kept this nonce from an earlier boot refuses its frames as stale). */
static void tx_done(arrest_link_t *l, int acked)
{
    l->tx_busy = 0;
    l->tx_ctr++;
    l->tx_seq = (uint8_t)(l->tx_ctr & ARREST_HDLC_SEQ_MASK);
    if (acked) {
        l->tx_syn = 0;
    } else if (l->tx_syn) {
        l->tx_nonce++;
    }
}

static void retransmit(arrest_link_t *l)
{
    if (l->tx_tries < l->cfg.max_retries) {
        l->tx_tries++;
        l->stats.tx_retries++;
        transmit(l);
    }
}

/* An ACK, NACK or RESYNC: only those naming the outstanding frame count. */
static void on_sframe(arrest_link_t *l, const arrest_hdlc_frame_t *f)
{
    int echo = (f->len == ARREST_LINK_ECHO);
    if ((f->kind == ARREST_HDLC_ACK && !echo) || (f->len != 0u && !echo)) {
        l->stats.rx_other++;
        return;
    }
    if (!l->tx_busy || f->seq != l->tx_seq ||
        (echo && (get16(f->payload) != l->tx_ctr || get32(f->payload + 2) != l->tx_nonce))) {
        l->stats.rx_stale++;
        return;
    }
    if (f->kind == ARREST_HDLC_ACK) {
        l->stats.rx_acks++;
        l->stats.tx_acked++;
        tx_done(l, 1);
    } else if (echo) {
        /* RESYNC: the peer knows no session of ours; the frame again, as SYN */
        l->stats.rx_resyncs++;
        l->tx_syn = 1;
        if (encode_tx(l) > 0) {
            retransmit(l);
        }
    } else {
        /* NACK of the outstanding frame: retransmit now if retries remain; else the timer drops
         * it */
        l->stats.rx_nacks++;
        retransmit(l);
    }
}

/* Classify a data frame of a valid header against the receiver's session: 1 deliver, 0 refuse
 * (counted here; a duplicate or a frame of no session is answered). */
static int rx_accept(arrest_link_t *l, const arrest_hdlc_frame_t *f, const hdr_t *h)
{
    if (l->rx_have && h->nonce == l->rx_nonce) {
        uint16_t d = (uint16_t)(h->ctr - l->rx_ctr);
        if (d == 0u && f->fcs == l->rx_last_fcs) {
            l->stats.rx_duplicates++;
            send_sframe(l, ARREST_HDLC_ACK, f->seq, h);
            return 0;
        }
        if (d == 0u || d >= 0x8000u) {
            l->stats.rx_stale_data++;
            return 0;
        }
        if (d != 1u) {
            l->stats.rx_gaps++;
            l->stats.rx_lost += (uint32_t)d - 1u;
        }
        return 1;
    }
    if ((h->flags & ARREST_LINK_SYN) == 0u && !l->cfg.passive) {
        l->stats.rx_no_session++;
        send_sframe(l, ARREST_HDLC_NACK, f->seq, h);
        return 0;
    }
    l->stats.rx_sessions++;
    return 1;
}

static int on_data(arrest_link_t *l, const arrest_hdlc_frame_t *f)
{
    hdr_t h;
    l->stats.rx_data++;
    if (f->len < ARREST_LINK_HDR || (f->payload[0] & (uint8_t)~ARREST_LINK_SYN) != 0u ||
        (get16(f->payload + 1) & ARREST_HDLC_SEQ_MASK) != f->seq) {
        l->stats.rx_bad_header++;
        return 0;
    }
    h.flags = f->payload[0];
    h.ctr = get16(f->payload + 1);
    h.nonce = get32(f->payload + 3);
    if (!rx_accept(l, f, &h)) {
        return 0;
    }
    /* ACK first: the peer may move on while this side processes the payload */
    send_sframe(l, ARREST_HDLC_ACK, f->seq, &h);
    l->rx_have = 1;
    l->rx_nonce = h.nonce;
    l->rx_ctr = h.ctr;
    l->rx_last = f->seq;
    l->rx_last_fcs = f->fcs;
    l->stats.rx_delivered++;
    if (l->deliver != NULL) {
        uint16_t n = (uint16_t)(f->len - ARREST_LINK_HDR);
        l->deliver(l->deliver_user, n > 0u ? f->payload + ARREST_LINK_HDR : NULL, n);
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
            } else if (f.kind == ARREST_HDLC_ACK || f.kind == ARREST_HDLC_NACK) {
                on_sframe(link, &f);
            } else {
                link->stats.rx_other++;
            }
        } else if (r == ARREST_ERR_CORRUPT && link->cfg.nack_on_error &&
                   link->dec.stats.fcs_errors != fcs_before) {
            send_sframe(link, ARREST_HDLC_NACK,
                        (uint8_t)((link->rx_last + 1u) & ARREST_HDLC_SEQ_MASK), NULL);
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
    tx_done(link, 0);
    return ARREST_ERR_TIMEOUT;
}

int arrest_link_busy(const arrest_link_t *link)
{
    return (link != NULL && link->tx_busy) ? 1 : 0;
}

size_t arrest_link_counters(const arrest_link_t *link, arrest_counter_t *out)
{
    const arrest_hdlc_stats_t *d;
    if (link == NULL || out == NULL) {
        return 0;
    }
    d = &link->dec.stats;
    out[0].id = (uint8_t)ARREST_CTR_UART_TX_DROPS;
    out[0].value = link->stats.tx_uart_errors;
    out[1].id = (uint8_t)ARREST_CTR_LINK_TX_DROPPED;
    out[1].value = link->stats.tx_dropped;
    out[2].id = (uint8_t)ARREST_CTR_LINK_TX_RETRIES;
    out[2].value = link->stats.tx_retries;
    out[3].id = (uint8_t)ARREST_CTR_LINK_RX_LOST;
    out[3].value = link->stats.rx_lost;
    out[4].id = (uint8_t)ARREST_CTR_LINK_RX_ERRORS;
    out[4].value = d->fcs_errors + d->runts + d->aborts + d->bad_address + d->overlong;
    return ARREST_LINK_COUNTERS;
}
