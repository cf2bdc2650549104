/*
 * The part the arrest-listen fuzz targets share (fuzz_lcmlog.c, fuzz_lcmudp.c): cli/publish/
 * listen.c included with its main renamed, and stdout to /dev/null. Include once, first, from the
 * target's .c file. (The Sweep sink is on_sweep itself: it prints at most
 * LISTEN_MAX_SWEEP_SAMPLES rows per message, so no Sweep needs skipping for speed.)
 */
#ifndef ARREST_FUZZ_LISTEN_H
#define ARREST_FUZZ_LISTEN_H

#define main listen_main
#include "../../cli/publish/listen.c"
#undef main

#include "fuzz_common.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_keep_stderr();
    if (freopen("/dev/null", "w", stdout) == NULL) {
        abort();
    }
    return 0;
}

/* The loss report without --count and --end-sweep, and with both (the lines of the tail). */
static void fuzz_report(const char *what)
{
    opts_t ro;
    memset(&ro, 0, sizeof(ro));
    ro.end_sweep = -1;
    report(what, &ro, 0);
    ro.end_sweep = 1000;
    ro.count = 5;
    report(what, &ro, 1);
}

#endif /* ARREST_FUZZ_LISTEN_H */
