/*
 * LCM udpm wire format, received with every length checked first (lcm_wire.h).
 */
#include "lcm_wire.h"

#include <string.h>

#define HDR_SHORT 8u
#define HDR_LONG 20u

static uint32_t be32(const uint8_t *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | (uint32_t)p[3];
}

static uint16_t be16(const uint8_t *p)
{
    return (uint16_t)((unsigned)p[0] << 8 | (unsigned)p[1]);
}

void lcmw_init(lcmw_rx_t *rx)
{
    memset(rx, 0, sizeof(*rx));
}

static int count(lcmw_rx_t *rx, int status)
{
    rx->by_status[1 - status]++;
    return status;
}

/* The channel name at d[0..n): NUL-terminated within n, 1..LCMW_MAX_CHANNEL printable bytes.
 * Returns its length (without the NUL) or -1. */
static long channel_len(const uint8_t *d, size_t n)
{
    size_t i;
    for (i = 0; i < n && i <= LCMW_MAX_CHANNEL; i++) {
        if (d[i] == 0) {
            return i > 0 ? (long)i : -1;
        }
        if (d[i] < 0x20 || d[i] > 0x7e) {
            return -1;
        }
    }
    return -1;
}

static int feed_short(lcmw_rx_t *rx, uint64_t sender, const uint8_t *d, size_t n, lcmw_msg_t *out)
{
    long cl = channel_len(d + HDR_SHORT, n - HDR_SHORT);
    size_t off;
    if (cl < 0) {
        return count(rx, LCMW_E_CHANNEL);
    }
    off = HDR_SHORT + (size_t)cl + 1u;
    if (n - off > LCMW_MAX_MSG) {
        return count(rx, LCMW_E_SIZE);
    }
    memcpy(rx->short_channel, d + HDR_SHORT, (size_t)cl + 1u);
    out->channel = rx->short_channel;
    out->data = d + off;
    out->size = n - off;
    out->sender = sender;
    out->seqno = be32(d + 4);
    return count(rx, LCMW_MESSAGE);
}

/* The slot of sender, or a free one, or the least recently touched (its reassembly dropped). */
static lcmw_slot_t *slot_for(lcmw_rx_t *rx, uint64_t sender)
{
    lcmw_slot_t *oldest = &rx->slot[0];
    int i;
    for (i = 0; i < LCMW_SLOTS; i++) {
        if (rx->slot[i].used && rx->slot[i].sender == sender) {
            return &rx->slot[i];
        }
    }
    for (i = 0; i < LCMW_SLOTS; i++) {
        if (!rx->slot[i].used) {
            return &rx->slot[i];
        }
        if (rx->slot[i].stamp < oldest->stamp) {
            oldest = &rx->slot[i];
        }
    }
    oldest->used = 0;
    rx->dropped++;
    return oldest;
}

static void slot_start(lcmw_slot_t *s, uint64_t sender, uint32_t seqno, uint32_t size,
                       uint16_t n_frags)
{
    s->used = 1;
    s->sender = sender;
    s->seqno = seqno;
    s->size = size;
    s->n_frags = n_frags;
    s->got_bytes = 0;
    s->got_frags = 0;
    s->channel[0] = '\0';
    memset(s->have_frag, 0, sizeof(s->have_frag));
    memset(s->have_byte, 0, (size + 7u) / 8u);
    memset(s->data, 0, size);
}

/* Bytes [off, off + len) of the slot already received? (len >= 1, off + len <= size) */
static int overlaps(const lcmw_slot_t *s, uint32_t off, uint32_t len)
{
    uint32_t i;
    for (i = off; i < off + len; i++) {
        if (s->have_byte[i / 8u] & (1u << (i % 8u))) {
            return 1;
        }
    }
    return 0;
}

static void mark(lcmw_slot_t *s, uint32_t off, uint32_t len)
{
    uint32_t i;
    for (i = off; i < off + len; i++) {
        s->have_byte[i / 8u] = (uint8_t)(s->have_byte[i / 8u] | (1u << (i % 8u)));
    }
}

/* Header checks of one LC03 datagram that need no state; body: where the payload starts
 * (after the channel in fragment 0); cl: the channel length (fragment 0). */
static int check_long(const uint8_t *d, size_t n, size_t *body, long *cl)
{
    uint32_t size = be32(d + 8), off = be32(d + 12);
    uint16_t no = be16(d + 16), nf = be16(d + 18);
    uint64_t len;
    *cl = -1;
    *body = HDR_LONG;
    if (size == 0 || size > LCMW_MAX_MSG) {
        return LCMW_E_SIZE;
    }
    if (nf < 1 || nf > LCMW_MAX_FRAGS || no >= nf) {
        return LCMW_E_FRAGMENT;
    }
    if (no == 0) {
        *cl = channel_len(d + HDR_LONG, n - HDR_LONG);
        if (*cl < 0) {
            return LCMW_E_CHANNEL;
        }
        *body = HDR_LONG + (size_t)*cl + 1u;
        if (off != 0) {
            return LCMW_E_FRAGMENT;
        }
    }
    len = (uint64_t)(n - *body);
    /* 64-bit sums: offset + length cannot wrap */
    if (len == 0 || (uint64_t)off + len > (uint64_t)size ||
        (no == nf - 1 && (uint64_t)off + len != (uint64_t)size)) {
        return LCMW_E_FRAGMENT;
    }
    return 0;
}

static int feed_long(lcmw_rx_t *rx, uint64_t sender, const uint8_t *d, size_t n, lcmw_msg_t *out)
{
    uint32_t seqno = be32(d + 4), size = be32(d + 8), off = be32(d + 12);
    uint16_t no = be16(d + 16), nf = be16(d + 18);
    size_t body;
    long cl;
    uint32_t len;
    lcmw_slot_t *s;
    int rc = check_long(d, n, &body, &cl);
    if (rc != 0) {
        return count(rx, rc);
    }
    len = (uint32_t)(n - body);
    s = slot_for(rx, sender);
    if (!s->used || s->seqno != seqno) {
        if (s->used) {
            rx->dropped++; /* a new message before the previous one completed (as liblcm) */
        }
        slot_start(s, sender, seqno, size, nf);
    } else if (s->size != size || s->n_frags != nf) {
        return count(rx, LCMW_E_MISMATCH);
    }
    s->stamp = ++rx->clock;
    if (s->have_frag[no / 8u] & (1u << (no % 8u))) {
        return count(rx, LCMW_E_DUPLICATE);
    }
    if (overlaps(s, off, len)) {
        s->used = 0;
        rx->dropped++;
        return count(rx, LCMW_E_OVERLAP);
    }
    if (no == 0) {
        memcpy(s->channel, d + HDR_LONG, (size_t)cl + 1u);
    }
    memcpy(s->data + off, d + body, len);
    mark(s, off, len);
    s->have_frag[no / 8u] = (uint8_t)(s->have_frag[no / 8u] | (1u << (no % 8u)));
    s->got_frags++;
    s->got_bytes += len;
    if (s->got_frags < s->n_frags) {
        return count(rx, LCMW_PENDING);
    }
    /* every fragment once, no overlap, the last one ends at size: then every byte arrived
     * exactly when the byte count is the size */
    s->used = 0;
    if (s->got_bytes != s->size) {
        rx->dropped++;
        return count(rx, LCMW_E_FRAGMENT);
    }
    out->channel = s->channel;
    out->data = s->data;
    out->size = s->size;
    out->sender = sender;
    out->seqno = seqno;
    return count(rx, LCMW_MESSAGE);
}

int lcmw_feed(lcmw_rx_t *rx, uint64_t sender, const uint8_t *d, size_t n, lcmw_msg_t *out)
{
    uint32_t magic;
    rx->datagrams++;
    if (n < HDR_SHORT) {
        return count(rx, LCMW_E_SHORT);
    }
    magic = be32(d);
    if (magic == LCMW_MAGIC_SHORT) {
        return feed_short(rx, sender, d, n, out);
    }
    if (magic != LCMW_MAGIC_LONG) {
        return count(rx, LCMW_E_MAGIC);
    }
    if (n < HDR_LONG) {
        return count(rx, LCMW_E_SHORT);
    }
    return feed_long(rx, sender, d, n, out);
}

const char *lcmw_strstatus(int status)
{
    static const char *const names[LCMW_N_STATUS] = {
        "message", "fragment stored", "shorter than its header", "not LC02/LC03",
        "bad channel name", "message size out of range", "fragment inconsistent",
        "duplicate fragment", "overlapping fragment", "fragment disagrees with its message"
    };
    return status <= 1 && status > 1 - LCMW_N_STATUS ? names[1 - status] : "unknown";
}

unsigned long lcmw_refused(const lcmw_rx_t *rx)
{
    unsigned long n = 0;
    int i;
    for (i = 1 - LCMW_E_SHORT; i < LCMW_N_STATUS; i++) {
        if (i != 1 - LCMW_E_DUPLICATE) {
            n += rx->by_status[i];
        }
    }
    return n;
}
