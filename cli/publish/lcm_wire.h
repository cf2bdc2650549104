/*
 * A bounded, validating receiver for LCM's UDP multicast wire format (udpm), used by
 * arrest-listen --lcm instead of liblcm's receive thread. Host tools only; no sockets here (the
 * socket lives in publish_lcm.c), so the parser is fuzzed on its own (fuzz_lcmudp).
 *
 * Wire format (LCM's "UDP multicast protocol"), all integers big endian:
 *   LC02, a whole message:  u32 magic 0x4c433032, u32 sequence number,
 *                           channel name + NUL, payload
 *   LC03, one fragment:     u32 magic 0x4c433033, u32 sequence number, u32 message size,
 *                           u32 fragment offset, u16 fragment number, u16 fragment count,
 *                           then in fragment 0: channel name + NUL; then the fragment's payload
 *
 * Why our own: liblcm 1.3.1 trusts the fragment offset and size (offset + length wraps in 32 bits
 * and its receive thread writes past its buffer; one datagram crashes the process). Here every
 * length and offset is checked in 64-bit arithmetic before a byte is copied, messages are bounded
 * by LCMW_MAX_MSG, a reassembly completes only when every byte of the message arrived exactly
 * once, and at most LCMW_SLOTS reassemblies (one per sender) are kept.
 */
#ifndef ARREST_CLI_LCM_WIRE_H
#define ARREST_CLI_LCM_WIRE_H

#include <stddef.h>
#include <stdint.h>

#define LCMW_MAGIC_SHORT 0x4c433032u /* "LC02" */
#define LCMW_MAGIC_LONG 0x4c433033u  /* "LC03" */
/* LCM's own bound on channel names (LCM_MAX_CHANNEL_NAME_LENGTH). */
#define LCMW_MAX_CHANNEL 63
/* Largest message reassembled: an arrest Sweep is 3,354 bytes, an Estimate ~330; anything this
 * large is not an arrest message and is refused without being stored. */
#define LCMW_MAX_MSG 16384
/* Largest fragment count accepted (LCM sends ~1,400-byte fragments: 12 for LCMW_MAX_MSG). */
#define LCMW_MAX_FRAGS 256
/* Reassemblies in progress at once, one per sender; the oldest is dropped for a new sender. */
#define LCMW_SLOTS 8

/** Result of lcmw_feed(): a message, nothing yet, or why the datagram was refused. */
typedef enum {
    LCMW_MESSAGE = 1,    /**< a whole message is in *out */
    LCMW_PENDING = 0,    /**< a fragment was stored; the message is not complete yet */
    LCMW_E_SHORT = -1,   /**< shorter than its header */
    LCMW_E_MAGIC = -2,   /**< neither LC02 nor LC03 */
    LCMW_E_CHANNEL = -3, /**< channel name missing, unterminated, empty or too long */
    LCMW_E_SIZE = -4,    /**< message size 0 or above LCMW_MAX_MSG */
    LCMW_E_FRAGMENT = -5, /**< fragment number/count/offset/length inconsistent */
    LCMW_E_DUPLICATE = -6, /**< a fragment of this reassembly already received (ignored) */
    LCMW_E_OVERLAP = -7, /**< a fragment overlapping bytes already received: reassembly dropped */
    LCMW_E_MISMATCH = -8 /**< a fragment disagreeing with its reassembly (size, count) */
} lcmw_status_t;

#define LCMW_N_STATUS 10 /* LCMW_MESSAGE .. LCMW_E_MISMATCH */

/** One received message; points into the receiver, valid until the next lcmw_feed(). */
typedef struct {
    const char *channel;
    const uint8_t *data;
    size_t size;
    uint64_t sender;
    uint32_t seqno;
} lcmw_msg_t;

/** One reassembly in progress. */
typedef struct {
    int used;
    uint64_t sender;
    uint32_t seqno;
    uint32_t size;      /* announced message size */
    uint32_t got_bytes; /* payload bytes received so far, each exactly once */
    uint16_t n_frags, got_frags;
    unsigned long stamp; /* lcmw_rx_t.clock when last touched: the oldest is evicted */
    char channel[LCMW_MAX_CHANNEL + 1];
    uint8_t have_frag[LCMW_MAX_FRAGS / 8];
    uint8_t have_byte[LCMW_MAX_MSG / 8];
    uint8_t data[LCMW_MAX_MSG];
} lcmw_slot_t;

/** Receiver state: caller-owned (about 150 KB: give it static storage). */
typedef struct {
    lcmw_slot_t slot[LCMW_SLOTS];
    unsigned long clock;
    unsigned long datagrams;  /**< datagrams fed */
    unsigned long dropped;    /**< incomplete reassemblies abandoned (new seqno, eviction) */
    unsigned long by_status[LCMW_N_STATUS]; /**< datagrams per result, index 1 - status */
    char short_channel[LCMW_MAX_CHANNEL + 1];
} lcmw_rx_t;

/** Empty receiver. */
void lcmw_init(lcmw_rx_t *rx);

/**
 * Feed one datagram of n bytes from sender (any 64-bit key: address and port).
 * @return LCMW_MESSAGE with *out filled, LCMW_PENDING, or a negative lcmw_status_t (the datagram
 *         was refused; rx is unchanged but for its counters, except LCMW_E_OVERLAP, which drops
 *         the sender's reassembly).
 */
int lcmw_feed(lcmw_rx_t *rx, uint64_t sender, const uint8_t *d, size_t n, lcmw_msg_t *out);

/** A short English name of a status ("fragment inconsistent", ...). */
const char *lcmw_strstatus(int status);

/** Datagrams refused so far (every negative status but LCMW_E_DUPLICATE). */
unsigned long lcmw_refused(const lcmw_rx_t *rx);

#endif /* ARREST_CLI_LCM_WIRE_H */
