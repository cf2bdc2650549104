/*
 * On-target test (QEMU mps2-an385, Cortex-M3): run the known-answer vectors through the
 * cross-compiled library, compare each with the host's value (kat_expected.h, generated in the
 * same make run): integers bit-exactly, reals within KAT_TOL_ABS + KAT_TOL_REL * |expected|.
 * Reports through semihosting; the exit code is the number of failures (0: pass).
 * With `-icount shift=0` SysTick counts 25 MHz ticks of 40 instructions each, so the timed
 * calls are reported in instructions.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "kat.h"
#include "kat_expected.h"

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

typedef struct {
    kat_sink_t sink;
    int idx;
    int failures;
    double worst_rel;
    uint32_t t0;
    const char *what;
} checker_t;

static const kat_expect_t *next_expected(checker_t *c, const char *name, int is_real)
{
    const kat_expect_t *e;
    if (c->idx >= KAT_N_EXPECTED) {
        printf("FAIL %s: more results than the host produced\n", name);
        c->failures++;
        return NULL;
    }
    e = &kat_expected[c->idx++];
    if (strcmp(e->name, name) != 0 || e->is_real != is_real) {
        printf("FAIL %s: the host has %s here\n", name, e->name);
        c->failures++;
        return NULL;
    }
    return e;
}

static void check_i(kat_sink_t *s, const char *name, int32_t v)
{
    checker_t *c = (checker_t *)s;
    const kat_expect_t *e = next_expected(c, name, 0);
    if (e == NULL) {
        return;
    }
    if (v != e->i) {
        printf("FAIL %-36s %ld, host %ld\n", name, (long)v, (long)e->i);
        c->failures++;
    } else {
        printf("ok   %-36s %ld\n", name, (long)v);
    }
}

static void check_r(kat_sink_t *s, const char *name, double v)
{
    checker_t *c = (checker_t *)s;
    const kat_expect_t *e = next_expected(c, name, 1);
    double diff;
    if (e == NULL) {
        return;
    }
    diff = fabs(v - e->r);
    if (e->r != 0.0 && diff / fabs(e->r) > c->worst_rel) {
        c->worst_rel = diff / fabs(e->r);
    }
    if (!(diff <= KAT_TOL_ABS + KAT_TOL_REL * fabs(e->r))) {
        printf("FAIL %-36s %.9g, host %.9g (diff %.3g)\n", name, v, e->r, diff);
        c->failures++;
    } else {
        printf("ok   %-36s %.9g%s\n", name, v, diff == 0.0 ? "" : " (within tolerance)");
    }
}

static void timing(kat_sink_t *s, const char *what, int begin)
{
    checker_t *c = (checker_t *)s;
    if (begin) {
        c->what = what;
        c->t0 = SYST_CVR;
    } else {
        uint32_t ticks = (c->t0 - SYST_CVR) & 0x00FFFFFFu; /* a 24-bit down counter */
        printf("time %-50s %lu instructions\n", c->what, (unsigned long)ticks * 40ul);
    }
}

int main(void)
{
    checker_t c;
    memset(&c, 0, sizeof(c));
    c.sink.i = check_i;
    c.sink.r = check_r;
    c.sink.mark = timing;
    SYST_RVR = 0x00FFFFFFu;
    SYST_CVR = 0;
    SYST_CSR = 5u; /* enable, processor clock, no interrupt */
    printf("libarrest on-target test (Cortex-M3, %s build): %d known answers\n",
           sizeof(double) == 8 && KAT_TOL_REL < 1e-6 ? "double" : "float", KAT_N_EXPECTED);
    kat_run(&c.sink);
    if (c.idx != KAT_N_EXPECTED) {
        printf("FAIL: %d results, the host produced %d\n", c.idx, KAT_N_EXPECTED);
        c.failures++;
    }
    printf("largest relative difference from the host: %.3g\n", c.worst_rel);
    printf("%s: %d of %d known answers differ\n", c.failures ? "FAIL" : "PASS", c.failures,
           KAT_N_EXPECTED);
    return c.failures > 100 ? 100 : c.failures;
}
