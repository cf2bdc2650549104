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

/* a bin index or a cluster length in the smallest type that holds it (stack: the cluster table) */
#if ARREST_SWEEP_BINS <= 255
typedef uint8_t bin_t;
#else
typedef uint16_t bin_t;
#endif

/* the pattern offset of bin k's record, (N/2 - k) mod N: bearing b meets it at g_q[b + offset] */
static inline uint32_t arrest_aoa_offset(uint32_t k)
{
    return k <= ARREST_SWEEP_BINS / 2 ? ARREST_SWEEP_BINS / 2 - k
                                      : ARREST_SWEEP_BINS + ARREST_SWEEP_BINS / 2 - k;
}

#if ARREST_AOA_X86
/* The band path's cost curve of a sweep without gaps, every bearing at once, from the bins' means
 * q7 and their maximum (r' = q7 - qmax must fit int16): a[b] = 4 sum r'^2 + g2sum
 * - 4 sum_k r'_k G[(b - k + N/2) mod N] with G = floor_q + h over the band (lenp a multiple of 8,
 * c = (N + N/2 - band_lo) mod N), the dot products in 32-bit partial sums of at most `chunk`
 * terms (a multiple of 8, > 0). rb (N entries) receives r' by bin. wide: AVX-512BW too. */
void arrest_aoa_band_full_avx2(const int16_t *h, uint32_t lenp, int16_t floor_q, int64_t g2sum,
                               const int32_t *q7, int32_t qmax, uint32_t c, uint32_t chunk,
                               int wide, int16_t *rb, uint64_t *a);

/* arrest_aoa_band_full_avx2() for a sweep with gaps (count[k] == 0: bin k missing, r' = 0 there,
 * whatever q7[k] holds) and without the sum G^2 over the samples, which the caller adds per
 * bearing: a[b] = 4 sum r'^2 - 4 sum_k r'_k G[(b - k + N/2) mod N]. */
void arrest_aoa_band_gaps_avx2(const int16_t *h, uint32_t lenp, int16_t floor_q,
                               const int32_t *q7, const uint16_t *count, int32_t qmax,
                               uint32_t c, uint32_t chunk, int wide, int16_t *rb, uint64_t *a);

/* The sum G^2 over a sweep's samples for every bearing, added to a[b]: cluster m (len[m] bins)
 * meets the pattern bins j0[m] + b - len[m] + 1 .. j0[m] + b (mod N) at bearing b, each adding
 * its g_q^2 (g2_prefix: the pattern's prefix sums of g_q^2, N + 1 entries). */
void arrest_aoa_gaps_g2_avx2(const int64_t *g2_prefix, const uint16_t *j0, const uint16_t *len,
                             uint32_t ncl, uint64_t *a);

/* The bins' means in 1/128 dB of a sweep whose every bin has one sample (q7 = 128 sum), and their
 * extremes; 0 (nothing written) when a bin has another count. */
int arrest_aoa_means_avx2(const int32_t *sum, const uint16_t *count, int32_t *q7, int32_t *qmin,
                          int32_t *qmax);

/* The bins' means in 1/128 dB of a sweep with gaps (n_valid < N): q7 = 128 sum where a bin has
 * one sample, round(128 sum / count) half away from zero where it has more (as the portable
 * code), 0 at the missing bins; their extremes; and the clusters on the circle in the order of
 * their starts from bin 0 (as the portable walk): start[i], len[i], *ncl of them. 0 (the caller
 * walks) when no bin starts a cluster. */
int arrest_aoa_clusters_avx2(const int32_t *sum, const uint16_t *count, int32_t *q7,
                             int32_t *qmin, int32_t *qmax, bin_t *start, bin_t *len,
                             uint32_t *ncl);

/* A stored curve's first minimum (best, arg), the sum of a[b] >> sh and, unless curve is NULL,
 * curve[b] = a[b] >> shift (the low 32 bits); every a[b] < 2^63. */
void arrest_aoa_scan_avx2(const uint64_t *a, uint32_t sh, uint32_t shift, uint32_t *curve,
                          uint64_t *best, uint32_t *arg, int64_t *sum);

/* The same with AVX-512F, on processors that have it. */
void arrest_aoa_scan_avx512(const uint64_t *a, uint32_t sh, uint32_t shift, uint32_t *curve,
                            uint64_t *best, uint32_t *arg, int64_t *sum);

/* The smallest stored[b] over the bins b more than `margin` bins (circularly) from `arg`,
 * UINT32_MAX when there is none; the scalar runner-up search of summarise_fast. */
uint32_t arrest_aoa_runner_avx2(const uint32_t *stored, uint32_t arg, uint32_t margin);

/* The sample correlation for every bearing at once (the contract of aoa.c's costs_all_sse2), from
 * the clusters start[c], len[c] (c < ncl) in ascending order of length, q7 the bins' means and
 * qmax their largest: c1[b] = sum of e^2 over the records, c2[b] = sum_m w[m] * (group m's e^2),
 * a group being the clusters of one length, w[m] not rising with m; at most `per` pairs of
 * records per 32-bit lane sum; w NULL leaves c2 at 0. */
void arrest_aoa_samples_avx2(const int16_t *gq, const int32_t *q7, int32_t qmax,
                             const bin_t *start, const bin_t *len, uint32_t ncl,
                             const uint32_t *w, uint32_t per, uint64_t *c1, uint64_t *c2);

/* The bearings the AVX-512 kernels compute: N rounded up to sixteen */
#define ARREST_AOA_WIDE_BINS ((ARREST_SWEEP_BINS + 15) / 16 * 16)

/* The same with AVX-512BW (sixteen bearings a vector), on processors that have it: c1 and c2
 * hold ARREST_AOA_WIDE_BINS entries, those past N being scratch. */
void arrest_aoa_samples_avx512(const int16_t *gq, const int32_t *q7, int32_t qmax,
                               const bin_t *start, const bin_t *len, uint32_t ncl,
                               const uint32_t *w, uint32_t per, uint64_t *c1, uint64_t *c2);
#endif

#endif
