/*
 * Fuzz target: arrest-listen --lcm's receive path for datagrams of LCM's UDP multicast format
 * (LC02 whole messages, LC03 fragments): cli/lcm_wire.c's validation and reassembly, then the
 * subscriber of cli/publish_lcm.c (channel match, the lcm-gen decoders) and arrest-listen's own
 * sinks (cli/listen.c, included with its main renamed), on the Estimate and the Sweep channel.
 * No socket: the subscription is opened with the URL "-" and fed through publish_lcm_feed().
 *
 * Input: a sequence of datagrams, each as [sender: 1 byte][length: 2 bytes, big endian][bytes];
 * a record cut short by the end of the input is fed with what is left. The sender byte selects
 * one of 256 source keys, so that the reassembly slots (one per sender) and their eviction run.
 *
 * Invariants: every datagram is counted once by the receiver; a whole message is at most
 * LCMW_MAX_MSG bytes on a NUL-terminated channel of at most LCMW_MAX_CHANNEL bytes; a short
 * message's payload lies inside its datagram; the listener handed over no more messages than
 * there were whole messages; the loss bookkeeping stays consistent. No sanitizer report: liblcm
 * 1.3.1 wrote out of bounds here (reliability R1), which is why this receiver exists.
 */
#include "fuzz_listen.h"
#include "lcm_wire.h"

/* The wire layer alone, with its own invariants. Returns the whole messages seen. */
static unsigned long run_wire(const uint8_t *data, size_t size)
{
    static lcmw_rx_t rx;
    unsigned long msgs = 0, fed = 0;
    size_t pos = 0;
    lcmw_init(&rx);
    while (pos < size) {
        size_t len, avail = size - pos - 1;
        uint64_t sender = data[pos];
        lcmw_msg_t m;
        int rc;
        len = avail >= 2 ? (size_t)data[pos + 1] << 8 | data[pos + 2] : 0;
        pos += avail >= 2 ? 3 : size - pos;
        len = len <= size - pos ? len : size - pos;
        rc = lcmw_feed(&rx, sender, data + pos, len, &m);
        fed++;
        FUZZ_CHECK(rc <= 1 && rc > 1 - LCMW_N_STATUS);
        if (rc == LCMW_MESSAGE) {
            msgs++;
            FUZZ_CHECK(m.size <= LCMW_MAX_MSG && m.sender == sender);
            FUZZ_CHECK(memchr(m.channel, 0, LCMW_MAX_CHANNEL + 1) != NULL);
            FUZZ_CHECK(m.channel[0] != '\0');
            if (len >= 4 && data[pos + 3] == 0x32) { /* LC02: the payload is in the datagram */
                FUZZ_CHECK(m.data >= data + pos && m.data + m.size <= data + pos + len);
            }
        }
        pos += len;
    }
    FUZZ_CHECK(rx.datagrams == fed);
    {
        unsigned long sum = 0;
        int i;
        for (i = 0; i < LCMW_N_STATUS; i++) {
            sum += rx.by_status[i];
        }
        FUZZ_CHECK(sum == fed && rx.by_status[0] == msgs);
    }
    return msgs;
}


static void run_listen(const uint8_t *data, size_t size, int sweeps, unsigned long msgs)
{
    static opts_t o;
    static listen_t ls;
    publish_sink_t sink;
    publish_lcm_rx_stats_t st;
    char err[600];
    void *sub;
    size_t pos = 0;
    int stop = 0, i;
    memset(&o, 0, sizeof(o));
    publish_opts_init(&o.mw, 1);
    o.mw.lcm = 1;
    o.mw.sweeps = sweeps;
    o.mw.lcm_url = "-";
    memset(&ls, 0, sizeof(ls));
    ls.o = &o;
    replay_out_init(&ls.out, stdout, 0, 0, 1);
    n_robots = 0;
    too_many_robots = 0;
    sink.on_estimate = on_estimate;
    sink.on_sweep = on_sweep;
    sink.user = &ls;
    sub = publish_lcm_sub_open(&o.mw, err, sizeof(err));
    FUZZ_CHECK(sub != NULL);
    while (pos < size && !stop) {
        size_t len, avail = size - pos - 1;
        uint64_t sender = data[pos];
        len = avail >= 2 ? (size_t)data[pos + 1] << 8 | data[pos + 2] : 0;
        pos += avail >= 2 ? 3 : size - pos;
        len = len <= size - pos ? len : size - pos;
        publish_lcm_feed(sub, sender, data + pos, len, &sink, &stop);
        pos += len;
    }
    publish_lcm_sub_stats(sub, &st);
    FUZZ_CHECK(st.other_channel + st.undecodable <= msgs);
    if (!ls.write_error) {
        FUZZ_CHECK((unsigned long)(ls.n + (long)ls.malformed + (long)ls.refused) <= msgs);
    }
    for (i = 0; i < n_robots; i++) {
        FUZZ_CHECK(robots[i].got >= 1 && robots[i].disorder < robots[i].got);
        FUZZ_CHECK(robots[i].first <= robots[i].last);
    }
    fuzz_report(sweeps ? "sweeps" : "estimates");
    report_lcm(sub);
    publish_lcm_sub_close(sub);
    replay_out_finish(&ls.out);
    clearerr(stdout);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    unsigned long msgs = run_wire(data, size);
    run_listen(data, size, 0, msgs);
    run_listen(data, size, 1, msgs);
    return 0;
}
