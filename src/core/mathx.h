/*
 * Internal: libm wrappers for arrest_real_t, so that float builds call the float functions
 * (no silent promotion to double) and double builds the double ones. Not installed.
 */
#ifndef ARREST_MATHX_H
#define ARREST_MATHX_H

#include <math.h>

#include "arrest/types.h"

/* 1 on cores that predict branches (x86 and AArch64 hosts): a bin loop whose branch depends on
 * data that falls at random (a sweep's empty bins) loses more to mispredictions than a few selects
 * cost, so such loops take selects there. 0 elsewhere (Cortex-M3: no prediction, and the
 * instructions are what counts), where they skip the empty bins. The results are the same. */
#ifndef ARREST_PREDICTED_BRANCHES /* (test_predicted compiles the other code too) */
#if defined(__x86_64__) || defined(__i386__) || defined(__aarch64__)
#define ARREST_PREDICTED_BRANCHES 1
#else
#define ARREST_PREDICTED_BRANCHES 0
#endif
#endif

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
