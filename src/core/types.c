/*
 * Angle helpers and the finiteness test (the error strings: strerror.c).
 */
#include "arrest/types.h"

#include <string.h>

#include "mathx.h"

/* the ABI symbol of this build's configuration (arrest/types.h) */
const int ARREST_ABI_SYMBOL = 1;

int arrest_isfinite(arrest_real_t x)
{
    /* finite: the exponent field is not all ones (IEEE 754 binary32 or binary64); a test of the
     * bits, so no dependence on isfinite()'s behaviour under -ffast-math, and no floating-point
     * operation (a soft-float subtraction and comparison on an MCU without an FPU) */
#if ARREST_REAL_IS_DOUBLE
    uint64_t b;
    memcpy(&b, &x, sizeof(b));
    return (b & 0x7FF0000000000000ull) != 0x7FF0000000000000ull;
#else
    uint32_t b;
    memcpy(&b, &x, sizeof(b));
    return (b & 0x7F800000u) != 0x7F800000u;
#endif
}

arrest_real_t arrest_wrap_deg(arrest_real_t deg)
{
    arrest_real_t r = RFMOD(deg + ARREST_R(180.0), ARREST_R(360.0));
    if (r < ARREST_R(0.0)) {
        r += ARREST_R(360.0);
    }
    r -= ARREST_R(180.0);
    /* fmod of values just below a multiple of 360 can round up to 180 */
    if (r >= ARREST_R(180.0)) {
        r -= ARREST_R(360.0);
    }
    return r;
}

arrest_real_t arrest_wrap_rad(arrest_real_t rad)
{
    const arrest_real_t two_pi = ARREST_R(2.0) * ARREST_PI;
    arrest_real_t r = RFMOD(rad + ARREST_PI, two_pi);
    if (r < ARREST_R(0.0)) {
        r += two_pi;
    }
    r -= ARREST_PI;
    if (r >= ARREST_PI) {
        r -= two_pi;
    }
    return r;
}

arrest_real_t arrest_deg2rad(arrest_real_t deg)
{
    return deg * (ARREST_PI / ARREST_R(180.0));
}

arrest_real_t arrest_rad2deg(arrest_real_t rad)
{
    return rad * (ARREST_R(180.0) / ARREST_PI);
}
