/*
 * Internal: libm wrappers for arrest_real_t, so that float builds call the float functions
 * (no silent promotion to double) and double builds the double ones. Not installed.
 */
#ifndef ARREST_MATHX_H
#define ARREST_MATHX_H

#include <math.h>

#include "arrest/types.h"

#if ARREST_REAL_IS_DOUBLE
#define RSQRT(x) sqrt(x)
#define RSIN(x) sin(x)
#define RCOS(x) cos(x)
#define RATAN2(y, x) atan2((y), (x))
#define RLOG10(x) log10(x)
#define RPOW(x, y) pow((x), (y))
#define RFABS(x) fabs(x)
#define RFLOOR(x) floor(x)
#define RFMOD(x, y) fmod((x), (y))
#define RFREXP(x, e) frexp((x), (e))
#else
#define RSQRT(x) sqrtf(x)
#define RSIN(x) sinf(x)
#define RCOS(x) cosf(x)
#define RATAN2(y, x) atan2f((y), (x))
#define RLOG10(x) log10f(x)
#define RPOW(x, y) powf((x), (y))
#define RFABS(x) fabsf(x)
#define RFLOOR(x) floorf(x)
#define RFMOD(x, y) fmodf((x), (y))
#define RFREXP(x, e) frexpf((x), (e))
#endif

#endif /* ARREST_MATHX_H */
