/* csv_parse_double's fast decimal path against strtod: bit-identical doubles on 3 million
 * decimals in the forms the tools read and write (%.3f, %.9g, %.17g, integers). Then
 * csv_format_g against snprintf "%.*g" (precisions 9 and 17, the ones the tools print; 1..17 on
 * fewer values) and csv_format_long against "%ld": the same bytes on several million values,
 * among them floats widened to double (the float build's output), rounding ties, neighbours of
 * powers of ten and random bit patterns. Exit 0 if all agree. Part of test-cli. */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "csv.h"

#define XORSHIFT_SEED 88172645463325252ull
#include "xorshift.h"

static unsigned long nfmt;
static unsigned long badfmt;

static void check_g(double v, int prec)
{
    char a[64];
    char b[64];
    int n = csv_format_g(a, v, prec);
    int m = snprintf(b, sizeof(b), "%.*g", prec, v);
    nfmt++;
    if (n != m || strcmp(a, b) != 0) {
        if (badfmt++ < 10) {
            printf("csv_parse_check: csv_format_g(%a, %d) gives '%s' (%d), snprintf '%s' (%d)\n", v,
                   prec, a, n, b, m);
        }
    }
}

static void check_g_both(double v)
{
    check_g(v, 9);
    check_g(v, 17);
    check_g(-v, 9);
}

static void check_long(long v)
{
    char a[32];
    char b[32];
    int n = csv_format_long(a, v);
    int m = snprintf(b, sizeof(b), "%ld", v);
    nfmt++;
    if (n != m || strcmp(a, b) != 0) {
        if (badfmt++ < 10) {
            printf("csv_parse_check: csv_format_long(%ld) gives '%s', snprintf '%s'\n", v, a, b);
        }
    }
}

static double uniform(void)
{
    return (double)(next() >> 11) / 9007199254740992.0;
}

int main(void)
{
    char b[64];
    unsigned long n = 0;
    unsigned long bad = 0;
    int i;
    int k;
    for (i = 0; i < 3000000; i++) {
        double v;
        double a;
        double c;
        next();
        v = ((double)(x >> 11) / 9007199254740992.0 - 0.5) * pow(10.0, (double)((int)(x % 12u) - 4));
        switch (i % 4) {
        case 0: snprintf(b, sizeof(b), "%.3f", v); break;
        case 1: snprintf(b, sizeof(b), "%.9g", v); break;
        case 2: snprintf(b, sizeof(b), "%.17g", v); break;
        default: snprintf(b, sizeof(b), "%ld", (long)(v * 100.0)); break;
        }
        c = strtod(b, NULL);
        if (csv_parse_double(b, &a) == 0) {
            n++;
            if (memcmp(&a, &c, sizeof(a)) != 0) {
                if (bad++ < 5) {
                    printf("csv_parse_check: '%s' gives %.17g, strtod %.17g\n", b, a, c);
                }
            }
        }
    }
    printf("csv_parse_check: %lu decimals, %lu differ from strtod\n", n, bad);

    /* ---- csv_format_g, csv_format_long ---- */
    check_g_both(0.0);
    check_g_both(-0.0);
    check_g_both(INFINITY);
    check_g_both(NAN);
    check_g_both(DBL_MIN);
    check_g_both(DBL_MAX);
    check_g_both(nextafter(0.0, 1.0)); /* the smallest subnormal */
    check_g_both(1.0);
    for (i = 0; i < 1500000; i++) {
        /* the magnitudes of the replay's columns and beyond: 1e-16 .. 1e12 */
        double v = (uniform() - 0.5) * pow(10.0, (double)((int)(next() % 29u) - 16));
        check_g_both(v);
        check_g((double)(float)v, 9);  /* the float build's columns */
        check_g((double)(float)v, 17);
    }
    for (i = 0; i < 500000; i++) {
        /* any double: random bits (NaN, infinities, subnormals included) */
        double v;
        uint64_t bits = next();
        memcpy(&v, &bits, sizeof(v));
        check_g(v, 9);
        check_g(v, 17);
        check_g(v, (int)(next() % 17u) + 1);
    }
    for (i = 0; i < 500000; i++) {
        /* any float, widened */
        float f;
        uint32_t bits = (uint32_t)(next() >> 32);
        memcpy(&f, &bits, sizeof(f));
        check_g((double)f, 9);
        check_g((double)f, 17);
    }
    for (i = 0; i < 1000000; i++) {
        /* exact binary fractions with more digits than printed: rounding ties (to even) */
        int prec = (i & 1) ? 9 : 17;
        uint64_t lim = prec == 9 ? 10000000000ull : 1000000000000000000ull;
        uint64_t m = next() % lim;
        int j = (int)(next() % 12u);
        double v = ldexp((double)(m | 1u), -j);
        check_g(v, prec);
        check_g(-v, prec);
        check_g(v, (int)(next() % 17u) + 1);
    }
    for (k = -20; k <= 22; k++) {
        /* around the powers of ten: the exponent and the style change there */
        double p = pow(10.0, (double)k);
        double lo = p;
        double hi = p;
        int s;
        for (s = 0; s < 64; s++) {
            int prec;
            for (prec = 1; prec <= 17; prec++) {
                check_g(lo, prec);
                check_g(hi, prec);
                check_g(p * (1.0 - 5.0 * pow(10.0, -(double)prec - 1.0)), prec);
                check_g(p * (1.0 - 4.9 * pow(10.0, -(double)prec - 1.0)), prec);
            }
            lo = nextafter(lo, 0.0);
            hi = nextafter(hi, INFINITY);
        }
    }
    for (i = 0; i < 200000; i++) {
        /* small integers and integers near 2^53, as doubles */
        check_g_both((double)(int64_t)(next() % 2000001u) - 1000000.0);
        check_g_both((double)(next() >> 11));
    }
    check_long(0);
    check_long(LONG_MIN);
    check_long(LONG_MAX);
    check_long(-1);
    for (i = 0; i < 1000000; i++) {
        long v = (long)(int64_t)next() >> (next() % 64u);
        check_long(v);
    }
    printf("csv_parse_check: %lu numbers formatted, %lu differ from snprintf\n", nfmt, badfmt);
    return bad != 0 || n < 2900000 || badfmt != 0;
}
