/*
 * HDLC framing: byte stuffing, CRC-16/X.25 FCS, a bounded byte-at-a-time decoder.
 */
#include "arrest/hdlc.h"

#include <string.h>

/* decoder states */
#define ST_HUNT 0u    /* before the first flag */
#define ST_FRAME 1u   /* after a flag: collecting a frame */
#define ST_SKIP 2u    /* an overlong frame: skipping to the next flag */

/* control byte fields (yahdlc's bit positions) */
#define CTRL_S_OR_U 0x01u  /* bit 0: 0 = I-frame */
#define CTRL_U 0x02u       /* bit 1 (with bit 0): U-frame */
#define CTRL_POLL 0x10u    /* bit 4 */
#define CTRL_S_REJ 0x08u   /* S-frame type 2 (REJ) in bits 2..3 */

uint16_t arrest_hdlc_fcs_update(uint16_t fcs, uint8_t byte)
{
    /* Table-free CRC-CCITT, reflected (poly 0x8408), one byte at a time: the formulation of
     * RFC 1662's fcs16 unrolled into shifts (as in avr-libc's _crc_ccitt_update). */
    uint8_t x = (uint8_t)(byte ^ (uint8_t)(fcs & 0xFFu));
    uint16_t w;
    x = (uint8_t)(x ^ (uint8_t)(x << 4));
    w = (uint16_t)(((uint16_t)x << 8) | (uint16_t)(fcs >> 8));
    w = (uint16_t)(w ^ (uint16_t)(x >> 4));
    w = (uint16_t)(w ^ (uint16_t)((uint16_t)x << 3));
    return w;
}

uint16_t arrest_hdlc_fcs(const uint8_t *data, size_t n)
{
    uint16_t fcs = ARREST_HDLC_FCS_INIT;
    size_t i;
    if (data == NULL && n > 0) {
        return 0;
    }
    for (i = 0; i < n; i++) {
        fcs = arrest_hdlc_fcs_update(fcs, data[i]);
    }
    return (uint16_t)(fcs ^ 0xFFFFu);
}

uint8_t arrest_hdlc_ctrl(arrest_hdlc_kind_t kind, uint8_t seq)
{
    uint8_t s = (uint8_t)(seq & ARREST_HDLC_SEQ_MASK);
    switch (kind) {
    case ARREST_HDLC_DATA:
        return (uint8_t)((uint8_t)(s << 1) | CTRL_POLL);
    case ARREST_HDLC_ACK:
        return (uint8_t)((uint8_t)(s << 5) | CTRL_S_OR_U);
    case ARREST_HDLC_NACK:
        return (uint8_t)((uint8_t)(s << 5) | CTRL_S_REJ | CTRL_S_OR_U);
    case ARREST_HDLC_OTHER:
    default:
        return 0;
    }
}

static void parse_ctrl(uint8_t c, arrest_hdlc_frame_t *f)
{
    f->ctrl = c;
    if ((c & CTRL_S_OR_U) == 0u) {
        f->kind = (uint8_t)ARREST_HDLC_DATA;
        f->seq = (uint8_t)((c >> 1) & ARREST_HDLC_SEQ_MASK);
    } else if ((c & CTRL_U) != 0u) {
        f->kind = (uint8_t)ARREST_HDLC_OTHER; /* U-frame */
        f->seq = 0;
    } else if (((c >> 2) & 0x03u) == 0u) {
        f->kind = (uint8_t)ARREST_HDLC_ACK; /* RR */
        f->seq = (uint8_t)(c >> 5);
    } else if (((c >> 2) & 0x03u) == 2u) {
        f->kind = (uint8_t)ARREST_HDLC_NACK; /* REJ */
        f->seq = (uint8_t)(c >> 5);
    } else {
        f->kind = (uint8_t)ARREST_HDLC_OTHER; /* RNR, SREJ */
        f->seq = 0;
    }
}

static int needs_escape(uint8_t b)
{
    return b == ARREST_HDLC_FLAG || b == ARREST_HDLC_ESCAPE;
}

/* A byte sink: a bounded buffer or a put callback. */
typedef struct {
    uint8_t *out;
    size_t pos;
    arrest_hdlc_put_t put;
    void *user;
    arrest_err_t err;
} sink_t;

static void sink_raw(sink_t *s, uint8_t b)
{
    if (s->err != ARREST_OK) {
        return;
    }
    if (s->put != NULL) {
        arrest_err_t e = s->put(s->user, b);
        if (e < 0) {
            s->err = e;
            return;
        }
    } else {
        s->out[s->pos] = b; /* bounded: the caller checked the encoded length against cap */
    }
    s->pos++;
}

static void sink_byte(sink_t *s, uint8_t b)
{
    if (needs_escape(b)) {
        sink_raw(s, (uint8_t)ARREST_HDLC_ESCAPE);
        sink_raw(s, (uint8_t)(b ^ ARREST_HDLC_ESC_XOR));
    } else {
        sink_raw(s, b);
    }
}

arrest_err_t arrest_hdlc_encoded_len(arrest_hdlc_kind_t kind, uint8_t seq, const uint8_t *payload,
                                     size_t len)
{
    uint16_t fcs = ARREST_HDLC_FCS_INIT;
    uint8_t ctrl;
    size_t n = 2; /* flags */
    size_t i;
    if (payload == NULL && len > 0) {
        return ARREST_ERR_NULL;
    }
    if (seq > ARREST_HDLC_SEQ_MASK) {
        return ARREST_ERR_RANGE;
    }
    if (kind != ARREST_HDLC_DATA && kind != ARREST_HDLC_ACK && kind != ARREST_HDLC_NACK) {
        return ARREST_ERR_PARAM;
    }
    if (len > ARREST_HDLC_MAX_PAYLOAD) {
        return ARREST_ERR_NOSPACE;
    }
    ctrl = arrest_hdlc_ctrl(kind, seq);
    fcs = arrest_hdlc_fcs_update(fcs, (uint8_t)ARREST_HDLC_ADDRESS);
    fcs = arrest_hdlc_fcs_update(fcs, ctrl);
    n += 1u + (size_t)needs_escape((uint8_t)ARREST_HDLC_ADDRESS);
    n += 1u + (size_t)needs_escape(ctrl);
    for (i = 0; i < len; i++) {
        fcs = arrest_hdlc_fcs_update(fcs, payload[i]);
        n += 1u + (size_t)needs_escape(payload[i]);
    }
    fcs = (uint16_t)(fcs ^ 0xFFFFu);
    n += 1u + (size_t)needs_escape((uint8_t)(fcs & 0xFFu));
    n += 1u + (size_t)needs_escape((uint8_t)(fcs >> 8));
    return (arrest_err_t)n;
}

/* A sink writing to out (put NULL) or handing each byte to put */
static void sink_init(sink_t *s, uint8_t *out, arrest_hdlc_put_t put, void *user)
{
    s->out = out;
    s->pos = 0;
    s->put = put;
    s->user = user;
    s->err = ARREST_OK;
}

static arrest_err_t encode(sink_t *s, arrest_hdlc_kind_t kind, uint8_t seq, const uint8_t *payload,
                           size_t len)
{
    uint16_t fcs = ARREST_HDLC_FCS_INIT;
    uint8_t ctrl = arrest_hdlc_ctrl(kind, seq);
    size_t i;
    sink_raw(s, (uint8_t)ARREST_HDLC_FLAG);
    fcs = arrest_hdlc_fcs_update(fcs, (uint8_t)ARREST_HDLC_ADDRESS);
    sink_byte(s, (uint8_t)ARREST_HDLC_ADDRESS);
    fcs = arrest_hdlc_fcs_update(fcs, ctrl);
    sink_byte(s, ctrl);
    for (i = 0; i < len; i++) {
        fcs = arrest_hdlc_fcs_update(fcs, payload[i]);
        sink_byte(s, payload[i]);
    }
    fcs = (uint16_t)(fcs ^ 0xFFFFu);
    sink_byte(s, (uint8_t)(fcs & 0xFFu)); /* low byte first */
    sink_byte(s, (uint8_t)(fcs >> 8));
    sink_raw(s, (uint8_t)ARREST_HDLC_FLAG);
    if (s->err != ARREST_OK) {
        return s->err;
    }
    return (arrest_err_t)s->pos;
}

arrest_err_t arrest_hdlc_encode(arrest_hdlc_kind_t kind, uint8_t seq, const uint8_t *payload,
                                size_t len, uint8_t *out, size_t cap)
{
    sink_t s;
    arrest_err_t n = arrest_hdlc_encoded_len(kind, seq, payload, len);
    if (n < 0) {
        return n;
    }
    if (out == NULL) {
        return ARREST_ERR_NULL;
    }
    if ((size_t)n > cap) {
        return ARREST_ERR_NOSPACE;
    }
    sink_init(&s, out, NULL, NULL);
    return encode(&s, kind, seq, payload, len);
}

arrest_err_t arrest_hdlc_encode_cb(arrest_hdlc_kind_t kind, uint8_t seq, const uint8_t *payload,
                                   size_t len, arrest_hdlc_put_t put, void *user)
{
    sink_t s;
    arrest_err_t n = arrest_hdlc_encoded_len(kind, seq, payload, len);
    if (n < 0) {
        return n;
    }
    if (put == NULL) {
        return ARREST_ERR_NULL;
    }
    sink_init(&s, NULL, put, user);
    return encode(&s, kind, seq, payload, len);
}

arrest_err_t arrest_hdlc_decoder_init(arrest_hdlc_decoder_t *dec)
{
    if (dec == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(dec, 0, sizeof(*dec));
    dec->state = ST_HUNT;
    dec->fcs = ARREST_HDLC_FCS_INIT;
    return ARREST_OK;
}

static void restart(arrest_hdlc_decoder_t *dec)
{
    dec->state = ST_FRAME;
    dec->len = 0;
    dec->escape = 0;
    dec->fcs = ARREST_HDLC_FCS_INIT;
}

/* A flag closed the frame in dec->buf: classify it. */
static arrest_err_t close_frame(arrest_hdlc_decoder_t *dec, arrest_hdlc_frame_t *out)
{
    uint16_t n = dec->len;
    if (dec->escape) {
        dec->stats.aborts++;
        return ARREST_ERR_CORRUPT;
    }
    if (n == 0) {
        return ARREST_OK; /* two flags in a row: inter-frame fill or a shared flag */
    }
    if (n < 4) {
        dec->stats.runts++;
        return ARREST_ERR_CORRUPT;
    }
    if (dec->fcs != ARREST_HDLC_FCS_GOOD) {
        dec->stats.fcs_errors++;
        return ARREST_ERR_CORRUPT;
    }
    if (dec->buf[0] != ARREST_HDLC_ADDRESS) {
        dec->stats.bad_address++;
        return ARREST_ERR_CORRUPT;
    }
    parse_ctrl(dec->buf[1], out);
    out->fcs = (uint16_t)(dec->buf[n - 2u] | (uint16_t)(dec->buf[n - 1u] << 8));
    out->len = (uint16_t)(n - 4u);
    out->payload = (out->len > 0) ? &dec->buf[2] : NULL;
    dec->stats.frames++;
    return 1;
}

arrest_err_t arrest_hdlc_feed(arrest_hdlc_decoder_t *dec, uint8_t byte, arrest_hdlc_frame_t *out)
{
    arrest_err_t ret = ARREST_OK;
    if (dec == NULL || out == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(out, 0, sizeof(*out));
    dec->stats.bytes++;
    if (byte == ARREST_HDLC_FLAG) {
        if (dec->state == ST_FRAME) {
            ret = close_frame(dec, out);
        }
        /* an overlong frame was reported when it overflowed; its closing flag says nothing more */
        restart(dec); /* this flag also opens the next frame */
        return ret;
    }
    switch (dec->state) {
    case ST_HUNT:
        dec->stats.hunt_bytes++;
        return ARREST_OK;
    case ST_SKIP:
        return ARREST_OK;
    default:
        break;
    }
    if (byte == ARREST_HDLC_ESCAPE) {
        dec->escape = 1;
        return ARREST_OK;
    }
    if (dec->escape) {
        byte = (uint8_t)(byte ^ ARREST_HDLC_ESC_XOR);
        dec->escape = 0;
    }
    if (dec->len >= (uint16_t)ARREST_HDLC_MAX_FRAME) {
        /* The bound: the byte does not fit. Never written; the frame is dropped. */
        dec->stats.overlong++;
        dec->state = ST_SKIP;
        dec->len = 0;
        return ARREST_ERR_NOSPACE;
    }
    dec->buf[dec->len++] = byte;
    dec->fcs = arrest_hdlc_fcs_update(dec->fcs, byte);
    return ARREST_OK;
}
