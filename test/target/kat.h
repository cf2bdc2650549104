/*
 * Known-answer vectors of the on-target test (test/target): one function that computes every
 * vector through the library and hands each value to a sink. The host generator (kat_gen.c)
 * prints them as the expected-values header; the bare-metal image (main.c) compares against it.
 * Both run the same code, so a difference is a difference of compiler, soft-float or libm.
 */
#ifndef ARREST_KAT_H
#define ARREST_KAT_H

#include <stdint.h>

typedef struct kat_sink kat_sink_t;

struct kat_sink {
    /** An integer result: compared bit-exactly. */
    void (*i)(kat_sink_t *s, const char *name, int32_t v);
    /** A real result: compared within the stated tolerance (KAT_TOL_REL, KAT_TOL_ABS). */
    void (*r)(kat_sink_t *s, const char *name, double v);
    /** Timing hook around a measured call (begin 1, end 0); may be NULL. */
    void (*mark)(kat_sink_t *s, const char *what, int begin);
};

/** The entry of the expected-values header. */
typedef struct {
    const char *name;
    int is_real;
    int32_t i;
    double r;
} kat_expect_t;

/* Tolerance of the real results, |got - expected| <= KAT_TOL_ABS + KAT_TOL_REL * |expected|:
 * the host (glibc libm, SSE) and the target (newlib libm, soft-float) differ by a few ulps in
 * log10/pow/sin/cos/atan2; the basic operations are IEEE on both. */
#ifdef ARREST_USE_DOUBLE
#define KAT_TOL_REL 1e-9
#define KAT_TOL_ABS 1e-9
#else
#define KAT_TOL_REL 1e-4
#define KAT_TOL_ABS 1e-5
#endif

/** Compute every vector. */
void kat_run(kat_sink_t *s);

#endif /* ARREST_KAT_H */
