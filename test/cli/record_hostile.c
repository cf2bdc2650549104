/*
 * record_hostile: a hostile radio MCU for test/cli/test_writers.sh. Writes to stdout CRC-valid
 * HDLC data frames (link headers of arrest/link.h, frame counters in order) carrying RSSI records.
 *
 * record_hostile N: N frames whose sweep ids alternate between 1 and 32768: each is "ahead" of
 * the other by 32767 in 16-bit serial arithmetic. arrest-record used to take every such jump for
 * 32,767 lost sweeps and reached sweep id 2,000,027,648 at row 122,073, past what a trace may
 * hold (traces/FORMAT.md), so that arrest-replay refused the trace it wrote (reliability R4).
 *
 * record_hostile --replay: 12 records of one sweep (steps 0..11), and after frame 9 a byte-exact
 * copy of frame 1 (both carry the 3-bit sequence number 1). arrest-record used to write the copy
 * as a duplicate row and count 7 frames lost (reliability R11); it must be refused as a replay.
 *
 * Usage: record_hostile N > stream;  record_hostile --replay > stream
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arrest/arrest.h"
#include "arrest/hdlc.h"
#include "arrest/link.h"
#include "arrest/proto.h"

/* Frame i carrying record m (link header: SYN on frame 0, counter i, nonce 1) into frame[64]. */
static arrest_err_t encode(long i, const arrest_msg_t *m, uint8_t *frame)
{
    uint8_t payload[ARREST_LINK_HDR + ARREST_PROTO_MAX];
    arrest_err_t plen;
    payload[0] = i == 0 ? (uint8_t)ARREST_LINK_SYN : 0u;
    payload[1] = (uint8_t)i;
    payload[2] = (uint8_t)(i >> 8);
    payload[3] = 1;
    payload[4] = payload[5] = payload[6] = 0;
    plen = arrest_proto_encode(m, payload + ARREST_LINK_HDR, ARREST_PROTO_MAX);
    if (plen <= 0) {
        return ARREST_ERR_PARAM;
    }
    return arrest_hdlc_encode(ARREST_HDLC_DATA, (uint8_t)(i & ARREST_HDLC_SEQ_MASK), payload,
                              ARREST_LINK_HDR + (size_t)plen, frame, 64);
}

static void record(arrest_msg_t *m, uint16_t sweep_id, long i)
{
    memset(m, 0, sizeof(*m));
    m->id = ARREST_MSG_RSSI;
    m->u.rssi.sweep_id = sweep_id;
    m->u.rssi.index = (uint16_t)(i % ARREST_SWEEP_BINS);
    m->u.rssi.flags = ARREST_RSSI_INDEX_IS_STEP;
    m->u.rssi.rssi_dbm = -60;
    m->u.rssi.lqi = 100;
    m->u.rssi.timestamp_ms = (uint32_t)(i * 5);
}

static int put(const uint8_t *frame, arrest_err_t len)
{
    return len > 0 && fwrite(frame, 1, (size_t)len, stdout) == (size_t)len ? 0 : 1;
}

static int replay_stream(void)
{
    uint8_t frame[64], frame1[64];
    arrest_err_t len1 = 0;
    long i;
    for (i = 0; i < 12; i++) {
        arrest_msg_t m;
        arrest_err_t len;
        record(&m, 1, i);
        len = encode(i, &m, frame);
        if (put(frame, len) != 0) {
            return 1;
        }
        if (i == 1) {
            memcpy(frame1, frame, (size_t)len);
            len1 = len;
        }
        if (i == 9 && put(frame1, len1) != 0) {
            return 1;
        }
    }
    return 0;
}

int main(int argc, char **argv)
{
    long n = argc == 2 ? strtol(argv[1], NULL, 10) : 0;
    long i;
    if (argc == 2 && strcmp(argv[1], "--replay") == 0) {
        return replay_stream() == 0 && fflush(stdout) == 0 ? 0 : 1;
    }
    if (n <= 0) {
        fprintf(stderr, "usage: record_hostile N | --replay\n");
        return 2;
    }
    for (i = 0; i < n; i++) {
        arrest_msg_t m;
        uint8_t frame[64];
        record(&m, (i % 2) ? 32768u : 1u, i);
        if (put(frame, encode(i, &m, frame)) != 0) {
            return 1;
        }
    }
    return fflush(stdout) == 0 ? 0 : 1;
}
