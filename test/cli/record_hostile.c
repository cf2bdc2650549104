/*
 * record_hostile: a hostile radio MCU for test/cli/test_writers.sh. Writes to stdout N CRC-valid
 * HDLC data frames (sequence numbers in order) carrying RSSI records whose sweep ids alternate
 * between 1 and 32768: each is "ahead" of the other by 32767 in 16-bit serial arithmetic.
 * arrest-record used to take every such jump for 32,767 lost sweeps and reached sweep id
 * 2,000,027,648 at row 122,073, past what a trace may hold (traces/FORMAT.md), so that
 * arrest-replay refused the trace it wrote (reliability R4).
 *
 * Usage: record_hostile N > stream
 */
#include <stdio.h>
#include <stdlib.h>

#include "arrest/arrest.h"
#include "arrest/hdlc.h"
#include "arrest/proto.h"

int main(int argc, char **argv)
{
    long n = argc == 2 ? strtol(argv[1], NULL, 10) : 0;
    long i;
    if (n <= 0) {
        fprintf(stderr, "usage: record_hostile N\n");
        return 2;
    }
    for (i = 0; i < n; i++) {
        arrest_msg_t m;
        uint8_t payload[ARREST_PROTO_MAX], frame[64];
        arrest_err_t len, plen;
        m.id = ARREST_MSG_RSSI;
        m.u.rssi.sweep_id = (i % 2) ? 32768u : 1u;
        m.u.rssi.index = (uint16_t)(i % ARREST_SWEEP_BINS);
        m.u.rssi.flags = ARREST_RSSI_INDEX_IS_STEP;
        m.u.rssi.rssi_dbm = -60;
        m.u.rssi.lqi = 100;
        m.u.rssi.timestamp_ms = (uint32_t)(i * 5);
        plen = arrest_proto_encode(&m, payload, sizeof(payload));
        if (plen <= 0) {
            return 1;
        }
        len = arrest_hdlc_encode(ARREST_HDLC_DATA, (uint8_t)(i & ARREST_HDLC_SEQ_MASK), payload,
                                 (size_t)plen, frame, sizeof(frame));
        if (len <= 0 || fwrite(frame, 1, (size_t)len, stdout) != (size_t)len) {
            return 1;
        }
    }
    return fflush(stdout) == 0 ? 0 : 1;
}
