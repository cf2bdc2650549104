/* csv_parse_double's fast decimal path against strtod: bit-identical doubles on 3 million
 * decimals in the forms the tools read and write (%.3f, %.9g, %.17g, integers). Exit 0 if all
 * agree. Part of test-cli. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "csv.h"

int main(void)
{
    char b[64];
    unsigned long n = 0;
    unsigned long bad = 0;
    uint64_t x = 88172645463325252ull;
    int i;
    for (i = 0; i < 3000000; i++) {
        double v;
        double a;
        double c;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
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
    return bad != 0 || n < 2900000;
}
