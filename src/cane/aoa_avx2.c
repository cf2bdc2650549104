/*
 * The fast AoA path's two correlations with AVX2, for x86-64 hosts whose processor has it
 * (aoa.c asks __builtin_cpu_supports and falls back to SSE2 or the portable code): the same
 * exact integers as the code they replace, sixteen bearings per instruction instead of eight.
 * Compiled for any target; functions carry the avx2 target attribute, so the rest of the library
 * keeps the baseline instruction set. Elsewhere this file is empty.
 */
#include "aoa_simd.h"

#if ARREST_AOA_X86
#include <immintrin.h>
#include <string.h>

#define N ARREST_SWEEP_BINS
#define AVX2_FN __attribute__((target("avx2")))
/* r' pairs for every bearing block and band tap pair: N + lenp <= 2 N + 7 entries */
#define PLEN (2 * N + 8 * GROUP + 8)
/* bearing blocks of eight summed per pass over the taps (five accumulators in registers) */
#define GROUP 5

static AVX2_FN __m256i loadu256(const void *p)
{
    return _mm256_loadu_si256((const __m256i *)p);
}

/* the 32-bit partial sums (<= 0, exact) widened into the 64-bit sums s[0], s[1] */
static AVX2_FN void widen(__m256i acc, __m256i *s)
{
    s[0] = _mm256_add_epi64(s[0], _mm256_cvtepi32_epi64(_mm256_castsi256_si128(acc)));
    s[1] = _mm256_add_epi64(s[1], _mm256_cvtepi32_epi64(_mm256_extracti128_si256(acc, 1)));
}

/* x[b0 .. b0 + 8 GROUP - 1]: tap pair t of bearing b meets pr[b + lenp - 2 t]; the taps in
 * chunks of cpair pairs, whose 32-bit sums cannot overflow */
static AVX2_FN void band_group(const int32_t *pr, const int32_t *hp, uint32_t npair,
                               uint32_t cpair, uint32_t b0, uint32_t lenp, int64_t *x)
{
    __m256i s[2 * GROUP];
    uint32_t k;
    uint32_t p0;
    for (k = 0; k < 2 * GROUP; k++) {
        s[k] = _mm256_setzero_si256();
    }
    for (p0 = 0; p0 < npair; p0 += cpair) {
        __m256i a0 = _mm256_setzero_si256();
        __m256i a1 = a0;
        __m256i a2 = a0;
        __m256i a3 = a0;
        __m256i a4 = a0;
        uint32_t pend = npair - p0 < cpair ? npair : p0 + cpair;
        uint32_t p;
        for (p = p0; p < pend; p++) {
            __m256i hv = _mm256_set1_epi32(hp[p]);
            const int32_t *src = pr + b0 + lenp - 2 * p;
            a0 = _mm256_add_epi32(a0, _mm256_madd_epi16(loadu256(src), hv));
            a1 = _mm256_add_epi32(a1, _mm256_madd_epi16(loadu256(src + 8), hv));
            a2 = _mm256_add_epi32(a2, _mm256_madd_epi16(loadu256(src + 16), hv));
            a3 = _mm256_add_epi32(a3, _mm256_madd_epi16(loadu256(src + 24), hv));
            a4 = _mm256_add_epi32(a4, _mm256_madd_epi16(loadu256(src + 32), hv));
        }
        widen(a0, &s[0]);
        widen(a1, &s[2]);
        widen(a2, &s[4]);
        widen(a3, &s[6]);
        widen(a4, &s[8]);
    }
    for (k = 0; k < 2 * GROUP; k++) {
        _mm256_storeu_si256((__m256i *)(void *)(x + b0 + 4 * k), s[k]);
    }
}

/* Bearing b's sum is the circular convolution sum_i h[i] R[(b + c - i) mod N] of the r' by bin,
 * R[bin] = rr[N - 1 - bin]. With Q[j] = R[(j + c - lenp) mod N] it reads Q[b + lenp - i], and
 * with pr[y] = Q[y] | Q[y - 1] << 16 one pmaddwd against the tap pair h[i] | h[i + 1] << 16
 * (i even) adds both taps' products for eight consecutive bearings. */
AVX2_FN void arrest_aoa_band_avx2(const int16_t *h, uint32_t lenp, const int16_t *rr, uint32_t c,
                                  uint32_t chunk, int64_t *x)
{
    uint16_t q[PLEN];
    int32_t pr[PLEN];
    int32_t hp[(N + 8) / 2];
    uint32_t nq = N + lenp;
    uint32_t u = (c + 2 * N - lenp) % N;
    uint32_t j;
    uint32_t b;
    for (j = 0; j < nq; j++) {
        q[j] = (uint16_t)rr[N - 1 - u];
        u = (u + 1 == N) ? 0 : u + 1;
    }
    pr[0] = 0;
    for (j = nq; j < PLEN; j++) {
        q[j] = 0; /* read by the last group only for bearings past N */
    }
    for (j = 1; j < PLEN; j++) {
        pr[j] = (int32_t)((uint32_t)q[j] | (uint32_t)q[j - 1] << 16);
    }
    memcpy(hp, h, lenp * sizeof(h[0]));
    for (b = 0; b + 8 * GROUP <= N; b += 8 * GROUP) {
        band_group(pr, hp, lenp / 2, chunk / 2, b, lenp, x);
    }
    if (b < N) {
        /* the last bearings, through a group that reads past them into the padded arrays */
        int64_t xt[8 * GROUP];
        band_group(pr, hp, lenp / 2, chunk / 2, b, lenp, xt);
        memcpy(x + b, xt, (N - b) * sizeof(x[0]));
    }
}

/* One pass of the sample correlation over the bearings [0, nb16 * 16) in blocks of sixteen and
 * [nb16 * 16, N) in a block of eight: lane sums tmp += (e_a^2 + e_b^2) for the record pairs of
 * rows g[0..2np-1] (row k: e = g[k][b] + v[k]; mask 0 drops the second row of a lone record).
 * The 256-bit blocks keep their sums in the order of unpack/madd: bearings 0-3, 8-11, 4-7, 12-15
 * (undone once at the end); the 128-bit block in bearing order. */
static AVX2_FN void pass_pairs(uint32_t *tmp, const int16_t *const *g, const int16_t *v, int np,
                               int mask)
{
    uint32_t b;
    __m256i va = _mm256_set1_epi16(v[0]);
    __m256i vb = _mm256_set1_epi16(v[1]);
    __m256i vc = _mm256_set1_epi16(np > 1 ? v[2] : 0);
    __m256i vd = _mm256_set1_epi16(np > 1 ? v[3] : 0);
    __m256i km = mask ? _mm256_set1_epi16(-1) : _mm256_setzero_si256();
    for (b = 0; b + 16 <= N; b += 16) {
        __m256i e0 = _mm256_add_epi16(loadu256(g[0] + b), va);
        __m256i e1 = _mm256_and_si256(_mm256_add_epi16(loadu256(g[1] + b), vb), km);
        __m256i lo = _mm256_unpacklo_epi16(e0, e1);
        __m256i hi = _mm256_unpackhi_epi16(e0, e1);
        __m256i s0 = _mm256_madd_epi16(lo, lo);
        __m256i s1 = _mm256_madd_epi16(hi, hi);
        __m256i *t = (__m256i *)(void *)(tmp + b);
        if (np > 1) {
            __m256i e2 = _mm256_add_epi16(loadu256(g[2] + b), vc);
            __m256i e3 = _mm256_add_epi16(loadu256(g[3] + b), vd);
            __m256i lo2 = _mm256_unpacklo_epi16(e2, e3);
            __m256i hi2 = _mm256_unpackhi_epi16(e2, e3);
            s0 = _mm256_add_epi32(s0, _mm256_madd_epi16(lo2, lo2));
            s1 = _mm256_add_epi32(s1, _mm256_madd_epi16(hi2, hi2));
        }
        _mm256_storeu_si256(t, _mm256_add_epi32(loadu256(t), s0));
        _mm256_storeu_si256(t + 1, _mm256_add_epi32(loadu256(t + 1), s1));
    }
    if (b < N) {
        /* N % 16 == 8: the last eight bearings */
        __m128i e0 = _mm_add_epi16(_mm_loadu_si128((const __m128i *)(const void *)(g[0] + b)),
                                   _mm256_castsi256_si128(va));
        __m128i e1 = _mm_and_si128(
            _mm_add_epi16(_mm_loadu_si128((const __m128i *)(const void *)(g[1] + b)),
                          _mm256_castsi256_si128(vb)),
            _mm256_castsi256_si128(km));
        __m128i lo = _mm_unpacklo_epi16(e0, e1);
        __m128i hi = _mm_unpackhi_epi16(e0, e1);
        __m128i s0 = _mm_madd_epi16(lo, lo);
        __m128i s1 = _mm_madd_epi16(hi, hi);
        __m128i *t = (__m128i *)(void *)(tmp + b);
        if (np > 1) {
            __m128i e2 = _mm_add_epi16(_mm_loadu_si128((const __m128i *)(const void *)(g[2] + b)),
                                       _mm256_castsi256_si128(vc));
            __m128i e3 = _mm_add_epi16(_mm_loadu_si128((const __m128i *)(const void *)(g[3] + b)),
                                       _mm256_castsi256_si128(vd));
            __m128i lo2 = _mm_unpacklo_epi16(e2, e3);
            __m128i hi2 = _mm_unpackhi_epi16(e2, e3);
            s0 = _mm_add_epi32(s0, _mm_madd_epi16(lo2, lo2));
            s1 = _mm_add_epi32(s1, _mm_madd_epi16(hi2, hi2));
        }
        _mm_storeu_si128(t, _mm_add_epi32(_mm_loadu_si128(t), s0));
        _mm_storeu_si128(t + 1, _mm_add_epi32(_mm_loadu_si128(t + 1), s1));
    }
}

/* c1 += tmp, c2 += w tmp in 64-bit lanes (tmp < 2^32, w < 2^31), tmp cleared; the order of tmp */
static AVX2_FN void flush(uint32_t *tmp, uint32_t w, int weighted, uint64_t *c1, uint64_t *c2)
{
    uint32_t b;
    __m256i wv = _mm256_set1_epi64x((long long)w);
    for (b = 0; b < N; b += 8) {
        __m256i t = loadu256(tmp + b);
        __m256i lo = _mm256_cvtepu32_epi64(_mm256_castsi256_si128(t));
        __m256i hi = _mm256_cvtepu32_epi64(_mm256_extracti128_si256(t, 1));
        __m256i *d1 = (__m256i *)(void *)(c1 + b);
        _mm256_storeu_si256(d1, _mm256_add_epi64(loadu256(d1), lo));
        _mm256_storeu_si256(d1 + 1, _mm256_add_epi64(loadu256(d1 + 1), hi));
        if (weighted) {
            __m256i *d2 = (__m256i *)(void *)(c2 + b);
            _mm256_storeu_si256(d2, _mm256_add_epi64(loadu256(d2), _mm256_mul_epu32(lo, wv)));
            _mm256_storeu_si256(d2 + 1,
                                _mm256_add_epi64(loadu256(d2 + 1), _mm256_mul_epu32(hi, wv)));
        }
        _mm256_storeu_si256((__m256i *)(void *)(tmp + b), _mm256_setzero_si256());
    }
}

/* bearing order from the 256-bit blocks' order: swap bearings 4-7 and 8-11 of each block */
static void unpermute(uint64_t *c)
{
    uint32_t b;
    uint32_t i;
    for (b = 0; b + 16 <= N; b += 16) {
        for (i = 4; i < 8; i++) {
            uint64_t s = c[b + i];
            c[b + i] = c[b + i + 4];
            c[b + i + 4] = s;
        }
    }
}

AVX2_FN void arrest_aoa_samples_avx2(const int16_t *gq, const uint32_t *rec, const uint16_t *cnt,
                                     const uint32_t *w, uint32_t ncls, uint32_t per, uint64_t *c1,
                                     uint64_t *c2)
{
    uint32_t tmp[N];
    uint32_t m;
    const uint32_t *p = rec;
    memset(tmp, 0, sizeof(tmp));
    memset(c1, 0, N * sizeof(c1[0]));
    memset(c2, 0, N * sizeof(c2[0]));
    for (m = 0; m < ncls; m++) {
        uint32_t n = cnt[m];
        uint32_t done = 0;
        while (n > 0) {
            const int16_t *g[4];
            int16_t v[4];
            uint32_t take = (n >= 4 && done + 2 <= per) ? 4u : (n > 1 ? 2u : 1u);
            uint32_t i;
            for (i = 0; i < 4; i++) {
                uint32_t r = i < take ? p[i] : 0u;
                g[i] = gq + (r & 0xFFFFu);
                v[i] = (int16_t)(r >> 15);
            }
            /* two pairs in one pass, one pair, or a lone last record paired with zeros */
            pass_pairs(tmp, g, v, take == 4 ? 2 : 1, take != 1);
            p += take;
            n -= take;
            done += take == 4 ? 2u : 1u;
            if (done == per || n == 0) {
                flush(tmp, w != NULL ? w[m] : 0u, w != NULL, c1, c2);
                done = 0;
            }
        }
    }
    unpermute(c1);
    unpermute(c2);
}
#else
typedef int arrest_aoa_avx2_unused_t; /* ISO C: no empty translation unit */
#endif
