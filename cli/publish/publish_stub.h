/*
 * The functions every publishing back end has, for a build without its middleware: each says
 * "this build has no WHAT; install PACKAGES and rebuild" and fails (publish.h, MIDDLEWARE=0).
 * PUBLISH_STUBS(dds, "Cyclone DDS", PUBLISH_DDS_PACKAGES) in publish_dds.c defines
 * publish_dds_available, _open, _estimate, _sweep, _sub_open, _sub_poll and _sub_close; the
 * functions whose signatures differ between back ends stay with the back end.
 */
#ifndef ARREST_CLI_PUBLISH_STUB_H
#define ARREST_CLI_PUBLISH_STUB_H

#include <stdio.h>

#include "publish.h"

#define PUBLISH_STUBS(MW, WHAT, PACKAGES)                                                         \
    static void *none(char *err, size_t n)                                                        \
    {                                                                                             \
        snprintf(err, n, "this build has no " WHAT "; install %s and rebuild (make tools)",     \
                 PACKAGES);                                                                       \
        return NULL;                                                                              \
    }                                                                                             \
    static int failed(char *err, size_t n)                                                        \
    {                                                                                             \
        none(err, n);                                                                             \
        return -1;                                                                                \
    }                                                                                             \
    int publish_##MW##_available(void) { return 0; }                                             \
    void *publish_##MW##_open(const publish_opts_t *o, char *err, size_t n)                      \
    {                                                                                             \
        (void)o;                                                                                  \
        return none(err, n);                                                                      \
    }                                                                                             \
    int publish_##MW##_estimate(void *h, const publish_estimate_t *m, char *err, size_t n)       \
    {                                                                                             \
        return (void)h, (void)m, failed(err, n);                                                  \
    }                                                                                             \
    int publish_##MW##_sweep(void *h, const publish_sweep_t *m, char *err, size_t n)             \
    {                                                                                             \
        return (void)h, (void)m, failed(err, n);                                                  \
    }                                                                                             \
    void *publish_##MW##_sub_open(const publish_opts_t *o, char *err, size_t n)                  \
    {                                                                                             \
        (void)o;                                                                                  \
        return none(err, n);                                                                      \
    }                                                                                             \
    long publish_##MW##_sub_poll(void *s, double timeout_s, const publish_sink_t *sink,          \
                                 int *stop, char *err, size_t n)                                  \
    {                                                                                             \
        (void)s;                                                                                  \
        (void)timeout_s;                                                                          \
        (void)sink;                                                                               \
        (void)stop;                                                                               \
        return failed(err, n);                                                                    \
    }                                                                                             \
    void publish_##MW##_sub_close(void *s) { (void)s; }

#endif /* ARREST_CLI_PUBLISH_STUB_H */
