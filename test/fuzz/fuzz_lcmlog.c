/*
 * Fuzz target: arrest-listen --lcm-log-read FILE, the LCM event-log reader of the tools:
 * publish_lcm_log_read() (cli/publish/publish_lcm.c: lcm_eventlog_* of liblcm, then the lcm-gen
 * decoders of msg/arrest_estimate.lcm and msg/arrest_sweep.lcm) with arrest-listen's own sinks
 * (on_estimate, on_sweep, track, report of cli/publish/listen.c, which this file includes with its main
 * renamed), on both channels.
 *
 * Invariants: the reader returns the number of messages handed over (each reached a sink, or was
 * refused as a malformed Sweep) or -1 with a message; the loss bookkeeping stays consistent.
 * No sanitizer report: B3 (unbounded rows), B10 (signed overflow in the loss count) and B11
 * (liblcm's reader crashing on a huge data length) were found here and are fixed; their inputs
 * are regression inputs.
 */
#include "fuzz_listen.h"

static void run(const char *path, int sweeps)
{
    static opts_t o;
    static listen_t ls;
    publish_sink_t sink;
    char err[600];
    long got;
    int i;
    memset(&o, 0, sizeof(o));
    publish_opts_init(&o.mw, 1);
    o.mw.sweeps = sweeps;
    o.log_read = path;
    memset(&ls, 0, sizeof(ls));
    ls.o = &o;
    replay_out_init(&ls.out, stdout, 0, 0, 1);
    n_robots = 0;
    too_many_robots = 0;
    sink.on_estimate = on_estimate;
    sink.on_sweep = on_sweep;
    sink.user = &ls;
    err[0] = '\0';
    got = publish_lcm_log_read(path, &o.mw, &sink, err, sizeof(err));
    if (got < 0) {
        FUZZ_CHECK(got == -1 && err[0] != '\0');
    } else if (!ls.write_error) {
        /* every message reached a sink, or was refused as malformed or out of order */
        FUZZ_CHECK(got == ls.n + (long)(ls.malformed + ls.disordered + ls.refused));
    }
    for (i = 0; i < n_robots; i++) {
        FUZZ_CHECK(robots[i].got >= 1 && robots[i].disorder < robots[i].got);
        FUZZ_CHECK(robots[i].first <= robots[i].last);
    }
    fuzz_report(sweeps ? "sweeps" : "estimates");
    replay_out_finish(&ls.out);
    clearerr(stdout);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size);
    run(path, 0);
    run(path, 1);
    return 0;
}
