/*
 * The xorshift64 generator of the parser checkers (csv_parse_check.c, trace_check.c): define
 * XORSHIFT_SEED, then include. Test code only.
 */
#ifndef ARREST_TEST_XORSHIFT_H
#define ARREST_TEST_XORSHIFT_H

#include <stdint.h>

static uint64_t x = XORSHIFT_SEED;

static uint64_t next(void)
{
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return x;
}

#endif
