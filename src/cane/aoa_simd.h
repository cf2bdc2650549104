/*
 * Internal: the x86-64 SIMD kernels of the fast AoA path (aoa_avx2.c), chosen at run time by
 * aoa.c. Each computes exactly the integers of the portable code it replaces. Not installed.
 */
#ifndef ARREST_AOA_SIMD_H
#define ARREST_AOA_SIMD_H

#include "arrest/aoa.h"

#if (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__) && defined(__SSE2__) && \
    !defined(ARREST_NO_SIMD) && ARREST_SWEEP_BINS % 8 == 0
#define ARREST_AOA_X86 1
#else
#define ARREST_AOA_X86 0
#endif

#if ARREST_AOA_X86
/* The band correlation for every bearing b < N at once: x[b] = sum_{i < lenp} h[i] rr[s_b + i]
 * with s_b = N - 1 - ((b + c) mod N) (rr as in arrest_aoa_work_t, lenp a multiple of 8), in
 * 32-bit partial sums of at most `chunk` terms (a multiple of 8, > 0). */
void arrest_aoa_band_avx2(const int16_t *h, uint32_t lenp, const int16_t *rr, uint32_t c,
                          uint32_t chunk, int64_t *x);

/* The sample correlation for every bearing at once (the contract of aoa.c's costs_all_sse2):
 * c1[b] = sum of e^2 over the records, c2[b] = sum_m w[m] * (group m's e^2), at most `per`
 * pairs of records per 32-bit lane sum; w NULL leaves c2 at 0. */
void arrest_aoa_samples_avx2(const int16_t *gq, const uint32_t *rec, const uint16_t *cnt,
                             const uint32_t *w, uint32_t ncls, uint32_t per, uint64_t *c1,
                             uint64_t *c2);
#endif

#endif
