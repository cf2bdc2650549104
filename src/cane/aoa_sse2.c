/*
 * The SSE2 kernels of the fast angle-of-arrival path (aoa_fast.c): the sample correlation for
 * every bearing at once and the scan of a stored cost curve, the same exact integers as the
 * portable code. Compiled only where SSE2 is (x86 hosts) and ARREST_NO_SIMD is not defined.
 */
#include "arrest/aoa.h"

#include <stddef.h>
#include <string.h>

#include "../core/mathx.h"
#include "aoa_priv.h"

#if AOA_SSE2
#include <emmintrin.h>
#endif

#if AOA_SSE2
/* the same as track_add() for b = 0 .. N-1 and track_end(), from a stored curve */
static void track_array(track_t *t, const uint64_t *a)
{
    uint32_t b;
    uint32_t arg = 0;
    uint64_t m[4];
    uint64_t best;
    int64_t sum = 0;
    uint32_t sh = t->sum_shift;
    /* four independent minima and one pass (N is a multiple of 8 here): no branch to mispredict,
     * no chain of dependent compares */
    m[0] = a[0];
    m[1] = a[1];
    m[2] = a[2];
    m[3] = a[3];
    for (b = 0; b < N; b += 4) {
        m[0] = a[b] < m[0] ? a[b] : m[0];
        m[1] = a[b + 1] < m[1] ? a[b + 1] : m[1];
        m[2] = a[b + 2] < m[2] ? a[b + 2] : m[2];
        m[3] = a[b + 3] < m[3] ? a[b + 3] : m[3];
        sum += (int64_t)((a[b] >> sh) + (a[b + 1] >> sh) + (a[b + 2] >> sh) + (a[b + 3] >> sh));
    }
    best = m[0] < m[1] ? m[0] : m[1];
    best = m[2] < best ? m[2] : best;
    best = m[3] < best ? m[3] : best;
    while (a[arg] != best) {
        arg++; /* the first minimum */
    }
    t->sum = sum;
    t->best = (int64_t)best;
    t->arg = arg;
    t->left = (int64_t)a[(arg + N - 1) % N];
    t->right = (int64_t)a[(arg + 1) % N];
    t->first = (int64_t)a[0];
    t->prev = (int64_t)a[N - 1];
    t->want_right = 0;
}

/* track_array() and, unless curve is NULL, curve[b] = a[b] >> shift */
void arrest_aoa_track_stored(track_t *t, const uint64_t *a, uint32_t shift, uint32_t *curve)
{
    uint32_t b;
#if ARREST_AOA_X86
    arrest_simd_t level = arrest_aoa_simd_level();
    if (level >= ARREST_SIMD_AVX2) {
        uint64_t best;
        memset(t, 0, offsetof(track_t, arg));
        if (level >= ARREST_SIMD_AVX512) {
            arrest_aoa_scan_avx512(a, t->sum_shift, shift, curve, &best, &t->arg, &t->sum);
        } else {
            arrest_aoa_scan_avx2(a, t->sum_shift, shift, curve, &best, &t->arg, &t->sum);
        }
        t->best = (int64_t)best;
        t->left = (int64_t)a[(t->arg + N - 1) % N];
        t->right = (int64_t)a[(t->arg + 1) % N];
        t->first = (int64_t)a[0];
        t->prev = (int64_t)a[N - 1];
        t->want_right = 0;
        return;
    }
#endif
    track_array(t, a);
    for (b = 0; b < N && curve != NULL; b++) {
        curve[b] = (uint32_t)(a[b] >> shift);
    }
}

/* The sample path for all bearings at once on a host with SSE2, the same exact integers: records
 * in pairs, each pair's two rows of e = g + 2 (-r') (int16: the caller checks 2 rmax < 2^15)
 * interleaved so that one pmaddwd gives e0^2 + e1^2 for four bearings (two pairs per pass where
 * they allow); the 32-bit lanes (unsigned, < 2^32) are added for at most `per` pairs (so that
 * they cannot overflow), then into the 64-bit costs:
 * c1 += the lanes, c2 += w[m] * the lanes (w NULL: c2 stays 0). c1 and c2 (16-byte aligned)
 * receive the N costs. */
void arrest_aoa_costs_all_sse2(const int16_t *gq, const uint32_t *rec, const uint16_t *cnt,
                               const uint32_t *w, uint32_t ncls, uint32_t per, uint64_t *c1,
                               uint64_t *c2)
{
    uint32_t tmp[N] __attribute__((aligned(16)));
    uint32_t m;
    uint32_t b;
    const uint32_t *p = rec;
    for (b = 0; b < N; b++) {
        c1[b] = 0;
        c2[b] = 0;
        tmp[b] = 0;
    }
    for (m = 0; m < ncls; m++) {
        uint32_t n = cnt[m];
        uint32_t done = 0;
        while (n > 0) {
            if (n >= 4 && done + 2 <= per) {
                /* two pairs in one pass: one read-modify-write of the lane sums */
                const int16_t *g0 = gq + (p[0] & 0xFFFFu);
                const int16_t *g1 = gq + (p[1] & 0xFFFFu);
                const int16_t *g2 = gq + (p[2] & 0xFFFFu);
                const int16_t *g3 = gq + (p[3] & 0xFFFFu);
                __m128i v0 = _mm_set1_epi16((int16_t)(p[0] >> 15));
                __m128i v1 = _mm_set1_epi16((int16_t)(p[1] >> 15));
                __m128i v2 = _mm_set1_epi16((int16_t)(p[2] >> 15));
                __m128i v3 = _mm_set1_epi16((int16_t)(p[3] >> 15));
                for (b = 0; b < N; b += 8) {
                    __m128i e0 = _mm_add_epi16(_mm_loadu_si128((const __m128i *)(const void *)(g0 + b)), v0);
                    __m128i e1 = _mm_add_epi16(_mm_loadu_si128((const __m128i *)(const void *)(g1 + b)), v1);
                    __m128i e2 = _mm_add_epi16(_mm_loadu_si128((const __m128i *)(const void *)(g2 + b)), v2);
                    __m128i e3 = _mm_add_epi16(_mm_loadu_si128((const __m128i *)(const void *)(g3 + b)), v3);
                    __m128i lo = _mm_unpacklo_epi16(e0, e1);
                    __m128i hi = _mm_unpackhi_epi16(e0, e1);
                    __m128i lo2 = _mm_unpacklo_epi16(e2, e3);
                    __m128i hi2 = _mm_unpackhi_epi16(e2, e3);
                    __m128i *t = (__m128i *)(void *)(tmp + b);
                    t[0] = _mm_add_epi32(t[0], _mm_add_epi32(_mm_madd_epi16(lo, lo), _mm_madd_epi16(lo2, lo2)));
                    t[1] = _mm_add_epi32(t[1], _mm_add_epi32(_mm_madd_epi16(hi, hi), _mm_madd_epi16(hi2, hi2)));
                }
                p += 4;
                n -= 4;
                done += 2;
            } else {
                uint32_t r0 = p[0];
                uint32_t r1 = n > 1 ? p[1] : 0;
                const int16_t *g0 = gq + (r0 & 0xFFFFu);
                const int16_t *g1 = gq + (r1 & 0xFFFFu);
                __m128i v0 = _mm_set1_epi16((int16_t)(r0 >> 15));
                __m128i v1 = _mm_set1_epi16((int16_t)(r1 >> 15));
                /* a lone last record pairs with a row of zeros */
                __m128i k1 = n > 1 ? _mm_set1_epi16(-1) : _mm_setzero_si128();
                for (b = 0; b < N; b += 8) {
                    __m128i e0 = _mm_add_epi16(_mm_loadu_si128((const __m128i *)(const void *)(g0 + b)), v0);
                    __m128i e1 = _mm_and_si128(
                        _mm_add_epi16(_mm_loadu_si128((const __m128i *)(const void *)(g1 + b)), v1), k1);
                    __m128i lo = _mm_unpacklo_epi16(e0, e1);
                    __m128i hi = _mm_unpackhi_epi16(e0, e1);
                    __m128i *t = (__m128i *)(void *)(tmp + b);
                    t[0] = _mm_add_epi32(t[0], _mm_madd_epi16(lo, lo));
                    t[1] = _mm_add_epi32(t[1], _mm_madd_epi16(hi, hi));
                }
                p += n > 1 ? 2 : 1;
                n -= n > 1 ? 2 : 1;
                done += 1;
            }
            if (done == per || n == 0) {
                /* c1 += tmp, c2 += w[m] tmp in 64-bit lanes (tmp < 2^32, w < 2^31) */
                __m128i wv = _mm_set1_epi32((int32_t)(w != NULL ? w[m] : 0));
                __m128i z = _mm_setzero_si128();
                for (b = 0; b < N; b += 4) {
                    __m128i t = _mm_load_si128((const __m128i *)(const void *)(tmp + b));
                    __m128i *d1 = (__m128i *)(void *)(c1 + b);
                    d1[0] = _mm_add_epi64(d1[0], _mm_unpacklo_epi32(t, z));
                    d1[1] = _mm_add_epi64(d1[1], _mm_unpackhi_epi32(t, z));
                    if (w != NULL) {
                        __m128i *d2 = (__m128i *)(void *)(c2 + b);
                        __m128i p02 = _mm_mul_epu32(t, wv);
                        __m128i p13 = _mm_mul_epu32(_mm_srli_epi64(t, 32), wv);
                        d2[0] = _mm_add_epi64(d2[0], _mm_unpacklo_epi64(p02, p13));
                        d2[1] = _mm_add_epi64(d2[1], _mm_unpackhi_epi64(p02, p13));
                    }
                    _mm_store_si128((__m128i *)(void *)(tmp + b), z);
                }
                done = 0;
            }
        }
    }
}
#endif
