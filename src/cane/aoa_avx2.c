/*
 * The fast AoA path's two correlations with AVX2, for x86-64 hosts whose processor has it
 * (aoa.c asks __builtin_cpu_supports and falls back to SSE2 or the portable code): the same
 * exact integers as the code they replace, sixteen bearings per instruction instead of eight; the
 * band correlation of full sweeps, the sample correlation and the cost curve's scan also with
 * AVX-512 where present. Compiled for any target;
 * functions carry target attributes, so the rest of the library keeps the baseline instruction
 * set. Elsewhere this file is empty.
 */
#include "aoa_simd.h"

#if ARREST_AOA_X86
#include <immintrin.h>
#include <string.h>

#define N ARREST_SWEEP_BINS
#define AVX2_FN __attribute__((target("avx2")))
#define AVX512_FN __attribute__((target("avx2,avx512f,avx512bw")))
/* r' pairs for every bearing block and band tap pair: N + lenp <= 2 N + 7 entries */
#define PLEN (2 * N + 80)
/* bearing blocks of eight summed per pass over the taps (five accumulators in registers) */
#define GROUP 5

static AVX2_FN __m256i loadu256(const void *p)
{
    return _mm256_loadu_si256((const __m256i *)p);
}

/* band_group(): x[0 .. 8 GROUP - 1] = base - 4 (the dot products of bearings b0 ..), eight
 * bearings a 256-bit accumulator, GROUP of them */
#define BG_NAME band_group
#define BG_FN AVX2_FN
#define BG_V __m256i
#define BG_ACC GROUP
#define BG_W 8
#define BG_ZERO() _mm256_setzero_si256()
#define BG_SET1(v) _mm256_set1_epi32(v)
#define BG_MADD_ADD(acc, p, h) _mm256_add_epi32(acc, _mm256_madd_epi16(loadu256(p), h))
#define BG_LO64(a) _mm256_cvtepi32_epi64(_mm256_castsi256_si128(a))
#define BG_HI64(a) _mm256_cvtepi32_epi64(_mm256_extracti128_si256(a, 1))
#define BG_ADD64(a, b) _mm256_add_epi64(a, b)
#define BG_COST(base, s) _mm256_sub_epi64(_mm256_set1_epi64x((long long)(base)), _mm256_slli_epi64(s, 2))
#define BG_STORE(p, v) _mm256_storeu_si256((__m256i *)(void *)(p), v)
#include "aoa_band_group.h"

/* band_group512(): the same with AVX-512BW, x[0 .. 63] for bearings b0 .., four blocks of sixteen */
#define BG_NAME band_group512
#define BG_FN AVX512_FN
#define BG_V __m512i
#define BG_ACC 4
#define BG_W 16
#define BG_ZERO() _mm512_setzero_si512()
#define BG_SET1(v) _mm512_set1_epi32(v)
#define BG_MADD_ADD(acc, p, h) _mm512_add_epi32(acc, _mm512_madd_epi16(_mm512_loadu_si512(p), h))
#define BG_LO64(a) _mm512_cvtepi32_epi64(_mm512_castsi512_si256(a))
#define BG_HI64(a) _mm512_cvtepi32_epi64(_mm512_extracti64x4_epi64(a, 1))
#define BG_ADD64(a, b) _mm512_add_epi64(a, b)
#define BG_COST(base, s) _mm512_sub_epi64(_mm512_set1_epi64((long long)(base)), _mm512_slli_epi64(s, 2))
#define BG_STORE(p, v) _mm512_storeu_si512(p, v)
#include "aoa_band_group.h"

/* Bearing b's dot product is the circular convolution sum_i h[i] R[(b + c - i) mod N] of the r'
 * by bin R. With Q[j] = R[(j + c - lenp) mod N] it reads Q[b + lenp - i], and with
 * pr[y] = Q[y] | Q[y - 1] << 16 one pmaddwd against the tap pair h[i] | h[i + 1] << 16 (i even)
 * adds both taps' products for eight consecutive bearings. */
static AVX2_FN void band_dots(const int16_t *h, uint32_t lenp, const int16_t *rb, uint32_t c,
                              uint32_t chunk, int64_t base, int wide, uint64_t *x)
{
    int16_t q[PLEN + N + 8];
    int32_t pr[PLEN];
    int32_t hp[(N + 8) / 2];
    uint32_t u = (c + 2 * N - lenp) % N;
    uint32_t j;
    uint32_t b;
    /* Q is R rotated by u, periodic; q[0] is a zero so that Q[-1] reads as 0 */
    q[0] = 0;
    memcpy(q + 1, rb + u, (N - u) * sizeof(q[0]));
    for (j = N - u; j < N + lenp; j += N) {
        memcpy(q + 1 + j, rb, N * sizeof(q[0]));
    }
    memset(q + 1 + N + lenp, 0, (PLEN + 7 - N - lenp) * sizeof(q[0])); /* past N only */
    for (j = 0; j < PLEN; j += 8) {
        __m128i a = _mm_loadu_si128((const __m128i *)(const void *)(q + 1 + j));
        __m128i d = _mm_loadu_si128((const __m128i *)(const void *)(q + j));
        _mm_storeu_si128((__m128i *)(void *)(pr + j), _mm_unpacklo_epi16(a, d));
        _mm_storeu_si128((__m128i *)(void *)(pr + j + 4), _mm_unpackhi_epi16(a, d));
    }
    memcpy(hp, h, lenp * sizeof(h[0]));
    b = 0;
    for (; wide && b + 64 <= N; b += 64) {
        band_group512(pr, hp, lenp / 2, chunk / 2, b, lenp, base, x + b);
    }
    for (; b + 8 * GROUP <= N; b += 8 * GROUP) {
        band_group(pr, hp, lenp / 2, chunk / 2, b, lenp, base, x + b);
    }
    if (b < N) {
        /* the last bearings, through a group that reads past them into the padded arrays */
        uint64_t xt[8 * GROUP];
        band_group(pr, hp, lenp / 2, chunk / 2, b, lenp, base, xt);
        memcpy(x + b, xt, (N - b) * sizeof(x[0]));
    }
}

/* r' = q7 - qmax by bin as int16 (the caller checks that it fits), sum r', 4 sum r'^2 */
static AVX2_FN void band_samples(const int32_t *q7, int32_t qmax, int16_t *rb, int64_t *sum_r,
                                 int64_t *const1)
{
    __m256i s = _mm256_setzero_si256();
    __m256i s2 = _mm256_setzero_si256();
    __m256i qm = _mm256_set1_epi32(qmax);
    uint32_t b;
    int64_t out[4];
    int64_t out2[4];
    for (b = 0; b < N; b += 8) {
        __m256i r = _mm256_sub_epi32(loadu256(q7 + b), qm);
        __m128i r16 = _mm_packs_epi32(_mm256_castsi256_si128(r), _mm256_extracti128_si256(r, 1));
        __m128i sq = _mm_madd_epi16(r16, r16); /* pairs of r'^2: < 2^31 */
        _mm_storeu_si128((__m128i *)(void *)(rb + b), r16);
        s = _mm256_add_epi64(s, _mm256_cvtepi32_epi64(_mm256_castsi256_si128(r)));
        s = _mm256_add_epi64(s, _mm256_cvtepi32_epi64(_mm256_extracti128_si256(r, 1)));
        s2 = _mm256_add_epi64(s2, _mm256_cvtepu32_epi64(sq));
    }
    _mm256_storeu_si256((__m256i *)(void *)out, s);
    _mm256_storeu_si256((__m256i *)(void *)out2, s2);
    *sum_r = out[0] + out[1] + out[2] + out[3];
    *const1 = 4 * (out2[0] + out2[1] + out2[2] + out2[3]);
}

AVX2_FN void arrest_aoa_band_full_avx2(const int16_t *h, uint32_t lenp, int16_t floor_q,
                                       int64_t g2sum, const int32_t *q7, int32_t qmax, uint32_t c,
                                       uint32_t chunk, int wide, int16_t *rb, uint64_t *a)
{
    int64_t sum_r;
    int64_t const1;
    band_samples(q7, qmax, rb, &sum_r, &const1);
    /* 4 sum R^2 + sum G^2 - 4 sum R G with G = floor + h over the band */
    band_dots(h, lenp, rb, c, chunk, const1 + g2sum - 4 * (int64_t)floor_q * sum_r, wide, a);
}

AVX2_FN void arrest_aoa_band_gaps_avx2(const int16_t *h, uint32_t lenp, int16_t floor_q,
                                       const int32_t *q7, const uint16_t *count, int32_t qmax,
                                       uint32_t c, uint32_t chunk, int wide, int16_t *rb,
                                       uint64_t *a)
{
    int32_t qz[N];
    int64_t sum_r;
    int64_t const1;
    uint32_t b;
    for (b = 0; b < N; b++) {
        qz[b] = count[b] > 0 ? q7[b] : qmax; /* r' = 0 where the bin is missing */
    }
    band_samples(qz, qmax, rb, &sum_r, &const1);
    band_dots(h, lenp, rb, c, chunk, const1 - 4 * (int64_t)floor_q * sum_r, wide, a);
}

/* a[b] += the sum of the terms t[off[i] + b], i < n, minus those of t[neg[i] + b], i < nn, for
 * every bearing b: sixteen bearings a pass over the terms, in four registers */
static AVX2_FN void add_shifted(const int64_t *t, const uint16_t *off, uint32_t n,
                                const uint16_t *neg, uint32_t nn, int64_t base, uint64_t *a)
{
    uint32_t b;
    uint32_t i;
    for (b = 0; b + 16 <= N; b += 16) {
        __m256i s0 = _mm256_set1_epi64x(base);
        __m256i s1 = s0, s2 = s0, s3 = s0;
        for (i = 0; i < n; i++) {
            const int64_t *q = t + off[i] + b;
            s0 = _mm256_add_epi64(s0, loadu256(q));
            s1 = _mm256_add_epi64(s1, loadu256(q + 4));
            s2 = _mm256_add_epi64(s2, loadu256(q + 8));
            s3 = _mm256_add_epi64(s3, loadu256(q + 12));
        }
        for (i = 0; i < nn; i++) {
            const int64_t *q = t + neg[i] + b;
            s0 = _mm256_sub_epi64(s0, loadu256(q));
            s1 = _mm256_sub_epi64(s1, loadu256(q + 4));
            s2 = _mm256_sub_epi64(s2, loadu256(q + 8));
            s3 = _mm256_sub_epi64(s3, loadu256(q + 12));
        }
        _mm256_storeu_si256((__m256i *)(void *)(a + b), _mm256_add_epi64(loadu256(a + b), s0));
        _mm256_storeu_si256((__m256i *)(void *)(a + b + 4),
                            _mm256_add_epi64(loadu256(a + b + 4), s1));
        _mm256_storeu_si256((__m256i *)(void *)(a + b + 8),
                            _mm256_add_epi64(loadu256(a + b + 8), s2));
        _mm256_storeu_si256((__m256i *)(void *)(a + b + 12),
                            _mm256_add_epi64(loadu256(a + b + 12), s3));
    }
    for (; b < N; b++) {
        int64_t v = base;
        for (i = 0; i < n; i++) {
            v += t[off[i] + b];
        }
        for (i = 0; i < nn; i++) {
            v -= t[neg[i] + b];
        }
        a[b] += (uint64_t)v;
    }
}

AVX2_FN void arrest_aoa_gaps_g2_avx2(const int64_t *g2_prefix, const uint16_t *j0,
                                     const uint16_t *len, uint32_t ncl, uint64_t *a)
{
    /* The sum of g^2 over the bins a sweep's clusters meet at bearing b. Cluster m meets the
     * pattern bins j0 - l + 1 .. j0 + b (mod N): with t the prefix sum over three turns, the
     * window t[j0 + 1 + N + b] - t[j0 + 1 + N - l + b] (no wrap for b < N). When the sweep misses
     * fewer bins than it has clusters twice over, the same sum is the whole turn's less the
     * missing bins' own terms, g^2 over two turns at j0 + 1 + b for each bin between clusters
     * (one load a bin instead of two a cluster). Exact integers either way. */
    int64_t t[3 * N + 1];
    uint16_t hi[N];
    uint16_t lo[N];
    uint32_t nval = 0;
    uint32_t i;
    uint32_t m;
    for (m = 0; m < ncl; m++) {
        nval += len[m];
    }
    if (N - nval < 2u * ncl) {
        /* g^2 over two turns; the missing bins follow each cluster up to the next one's start */
        uint32_t nm = 0;
        for (i = 0; i < N; i++) {
            t[i] = g2_prefix[i + 1] - g2_prefix[i];
        }
        memcpy(t + N, t, N * sizeof(t[0]));
        for (m = 0; m < ncl; m++) {
            /* the bins after cluster m meet the pattern bins before its window: j0 - l, ... */
            uint32_t next = m + 1 < ncl ? m + 1 : 0;
            uint32_t gap = ((uint32_t)j0[m] + 2u * N - len[m] - j0[next]) % N; /* bins between */
            uint32_t g;
            for (g = 0; g < gap; g++) {
                lo[nm++] = (uint16_t)(((uint32_t)j0[m] + 2u * N - len[m] - g) % N);
            }
        }
        add_shifted(t, lo, 0, lo, nm, g2_prefix[N], a);
        return;
    }
    for (i = 0; i < N; i++) {
        t[i] = g2_prefix[i];
        t[N + i] = g2_prefix[N] + g2_prefix[i];
        t[2 * N + i] = 2 * g2_prefix[N] + g2_prefix[i];
    }
    t[3 * N] = 3 * g2_prefix[N];
    for (m = 0; m < ncl; m++) {
        hi[m] = (uint16_t)((uint32_t)j0[m] + 1u + N);
        lo[m] = (uint16_t)((uint32_t)j0[m] + 1u + N - len[m]);
    }
    add_shifted(t, hi, ncl, lo, ncl, 0, a);
}

/* *qmin, *qmax: the smallest of lo's lanes and the largest of hi's */
static AVX2_FN void minmax_out(__m256i lo, __m256i hi, int32_t *qmin, int32_t *qmax)
{
    int32_t l[8];
    int32_t u[8];
    uint32_t i;
    _mm256_storeu_si256((__m256i *)(void *)l, lo);
    _mm256_storeu_si256((__m256i *)(void *)u, hi);
    for (i = 1; i < 8; i++) {
        l[0] = l[i] < l[0] ? l[i] : l[0];
        u[0] = u[i] > u[0] ? u[i] : u[0];
    }
    *qmin = l[0];
    *qmax = u[0];
}

AVX2_FN int arrest_aoa_means_avx2(const int32_t *sum, const uint16_t *count, int32_t *q7,
                                  int32_t *qmin, int32_t *qmax)
{
    __m256i one = _mm256_set1_epi16(1);
    __m256i ok = _mm256_set1_epi16(-1);
    __m256i lo = _mm256_set1_epi32(INT32_MAX);
    __m256i hi = _mm256_set1_epi32(INT32_MIN);
    uint32_t b;
    for (b = 0; b + 16 <= N; b += 16) {
        ok = _mm256_and_si256(ok, _mm256_cmpeq_epi16(loadu256(count + b), one));
    }
    for (; b < N; b++) {
        if (count[b] != 1) {
            return 0;
        }
    }
    if (_mm256_movemask_epi8(ok) != -1) {
        return 0;
    }
    for (b = 0; b < N; b += 8) {
        __m256i q = _mm256_slli_epi32(loadu256(sum + b), 7); /* one sample: 128 * sum */
        _mm256_storeu_si256((__m256i *)(void *)(q7 + b), q);
        lo = _mm256_min_epi32(lo, q);
        hi = _mm256_max_epi32(hi, q);
    }
    minmax_out(lo, hi, qmin, qmax);
    return 1;
}

AVX2_FN uint32_t arrest_aoa_runner_avx2(const uint32_t *stored, uint32_t arg, uint32_t margin)
{
    /* bin b is out when (b - (arg - margin)) mod N <= 2 margin */
    const __m256i step = _mm256_set1_epi32(8);
    const __m256i nn = _mm256_set1_epi32((int)N);
    const __m256i wide = _mm256_set1_epi32((int)(2 * margin)); /* < N: a signed compare */
    __m256i d = _mm256_sub_epi32(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
                                 _mm256_set1_epi32((int)((arg + N - margin) % N)));
    __m256i mn = _mm256_set1_epi32(-1);
    uint32_t m[8];
    uint32_t b;
    uint32_t i;
    for (b = 0; b < N; b += 8) {
        /* d = b - lo, brought into [0, N) */
        __m256i neg = _mm256_cmpgt_epi32(_mm256_setzero_si256(), d);
        __m256i dd = _mm256_add_epi32(d, _mm256_and_si256(neg, nn));
        __m256i keep = _mm256_cmpgt_epi32(dd, wide); /* more than margin away */
        __m256i v = _mm256_or_si256(loadu256(stored + b), _mm256_andnot_si256(keep, mn));
        mn = _mm256_min_epu32(mn, v);
        d = _mm256_add_epi32(d, step);
    }
    _mm256_storeu_si256((__m256i *)(void *)m, mn);
    for (i = 1; i < 8; i++) {
        m[0] = m[i] < m[0] ? m[i] : m[0];
    }
    return m[0];
}

#define WORDS ((N + 63) / 64)

/* m's bits by bin, one word per 64 bins: pv[k] = m[k - 1], nx[k] = m[k + 1] (circularly) */
static void neighbours(const uint64_t *m, uint64_t *pv, uint64_t *nx)
{
    const uint32_t top = (N - 1) % 64; /* bin N - 1 in the last word */
    uint32_t i;
    for (i = 0; i < WORDS; i++) {
        uint64_t below = i > 0 ? m[i - 1] >> 63 : (m[WORDS - 1] >> top) & 1u;
        uint64_t above = i + 1 < WORDS ? m[i + 1] << 63 : (m[0] & 1u) << top;
        pv[i] = (m[i] << 1) | below;
        nx[i] = (m[i] >> 1) | above;
    }
    pv[WORDS - 1] &= top == 63 ? ~0ull : (2ull << top) - 1u;
}

/* the set bits of m in ascending order into out; returns their number */
static uint32_t bits_of(const uint64_t *m, uint16_t *out)
{
    uint32_t n = 0;
    uint32_t i;
    for (i = 0; i < WORDS; i++) {
        uint64_t w = m[i];
        while (w != 0) {
            out[n++] = (uint16_t)(64 * i + (uint32_t)__builtin_ctzll(w));
            w &= w - 1u;
        }
    }
    return n;
}

AVX2_FN int arrest_aoa_clusters_avx2(const int32_t *sum, const uint16_t *count, int32_t *q7,
                                     int32_t *qmin, int32_t *qmax, bin_t *start, bin_t *len,
                                     uint32_t *ncl)
{
    const __m256i zero = _mm256_setzero_si256();
    const __m256i one = _mm256_set1_epi32(1);
    __m256i lo = _mm256_set1_epi32(INT32_MAX);
    __m256i hi = _mm256_set1_epi32(INT32_MIN);
    __m256i many = zero;
    uint64_t v[WORDS] = { 0 };
    uint64_t pv[WORDS];
    uint64_t nx[WORDS];
    uint16_t st[N / 2 + 1];
    uint16_t en[N / 2 + 1];
    uint32_t b;
    uint32_t n;
    uint32_t i;
    int32_t qlo;
    int32_t qhi;
    for (b = 0; b < N; b += 8) {
        __m128i c16 = _mm_loadu_si128((const __m128i *)(const void *)(count + b));
        __m256i c = _mm256_cvtepu16_epi32(c16);
        __m256i ok = _mm256_cmpgt_epi32(c, zero);
        __m256i single = _mm256_cmpeq_epi32(c, one);
        __m256i q = _mm256_and_si256(_mm256_slli_epi32(loadu256(sum + b), 7), single);
        many = _mm256_or_si256(many, _mm256_cmpgt_epi32(c, one));
        _mm256_storeu_si256((__m256i *)(void *)(q7 + b), q);
        lo = _mm256_min_epi32(lo, _mm256_blendv_epi8(lo, q, single));
        hi = _mm256_max_epi32(hi, _mm256_blendv_epi8(hi, q, single));
        v[b / 64] |= (uint64_t)(uint32_t)_mm256_movemask_ps(_mm256_castsi256_ps(ok)) << (b % 64);
    }
    minmax_out(lo, hi, &qlo, &qhi);
    if (!_mm256_testz_si256(many, many)) {
        /* the bins of several samples (a motion-compensated sweep): round(128 sum / count),
         * half away from zero, as the portable code (q7_of) */
        for (b = 0; b < N; b++) {
            if (count[b] > 1) {
                int64_t num = 256 * (int64_t)sum[b];
                int64_t den = 2 * (int64_t)count[b];
                int32_t q = (int32_t)(num >= 0 ? (num + den / 2) / den : -((-num + den / 2) / den));
                q7[b] = q;
                qlo = q < qlo ? q : qlo;
                qhi = q > qhi ? q : qhi;
            }
        }
    }
    neighbours(v, pv, nx);
    for (i = 0; i < WORDS; i++) {
        pv[i] = v[i] & ~pv[i]; /* cluster starts */
        nx[i] = v[i] & ~nx[i]; /* cluster ends */
    }
    n = bits_of(pv, st);
    if (n == 0 || bits_of(nx, en) != n) {
        return 0;
    }
    for (i = 0; i < n; i++) {
        /* a cluster through bin 0 (the first end comes before the first start) starts last */
        uint32_t e = en[0] >= st[0] ? en[i] : (i + 1 < n ? en[i + 1] : en[0] + N);
        start[i] = (bin_t)st[i];
        len[i] = (bin_t)(e - st[i] + 1u);
    }
    *ncl = n;
    *qmin = qlo;
    *qmax = qhi;
    return 1;
}

AVX2_FN void arrest_aoa_scan_avx2(const uint64_t *a, uint32_t sh, uint32_t shift, uint32_t *curve,
                                  uint64_t *best, uint32_t *arg, int64_t *sum)
{
    __m256i mn = loadu256(a);
    __m256i s = _mm256_setzero_si256();
    __m128i c1 = _mm_cvtsi32_si128((int)sh);
    __m128i c2 = _mm_cvtsi32_si128((int)shift);
    __m256i even = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
    uint64_t m[4];
    int64_t t[4];
    uint32_t b;
    uint32_t i;
    for (b = 0; b < N; b += 4) {
        __m256i v = loadu256(a + b);
        /* costs < 2^63: the signed compare orders them */
        mn = _mm256_blendv_epi8(mn, v, _mm256_cmpgt_epi64(mn, v));
        s = _mm256_add_epi64(s, _mm256_srl_epi64(v, c1));
        if (curve != NULL) {
            __m256i w = _mm256_permutevar8x32_epi32(_mm256_srl_epi64(v, c2), even);
            _mm_storeu_si128((__m128i *)(void *)(curve + b), _mm256_castsi256_si128(w));
        }
    }
    _mm256_storeu_si256((__m256i *)(void *)m, mn);
    _mm256_storeu_si256((__m256i *)(void *)t, s);
    for (i = 1; i < 4; i++) {
        m[0] = m[i] < m[0] ? m[i] : m[0];
    }
    *best = m[0];
    *sum = t[0] + t[1] + t[2] + t[3];
    mn = _mm256_set1_epi64x((long long)m[0]);
    for (b = 0; b < N; b += 4) {
        int k = _mm256_movemask_pd(_mm256_castsi256_pd(_mm256_cmpeq_epi64(loadu256(a + b), mn)));
        if (k != 0) {
            break;
        }
    }
    i = b; /* the first minimum is in this block */
    while (a[i] != m[0]) {
        i++;
    }
    *arg = i;
}

/* arrest_aoa_scan_avx512(): the same with AVX-512F */
#define SC_NAME arrest_aoa_scan_avx512
#define SC_FN AVX512_FN
#define SK512(op) _mm512_##op
#define SK512_V __m512i
#define SK256(op) _mm256_##op
#define SK256_V __m256i
#define SK128(op) _mm_##op
#define SK128_V __m128i
#include "aoa_scan512.h"
#undef SK512
#undef SK512_V
#undef SK256
#undef SK256_V
#undef SK128
#undef SK128_V

/* arrest_aoa_samples_avx2(): the sample correlation, eight bearings a 256-bit vector */
#define SK_NAME arrest_aoa_samples_avx2
#define SK_SUFFIX avx2
#define SK_FN AVX2_FN
#define SK_V __m256i
#define SK_W 8
#define SK_LOADU(p) loadu256(p)
#define SK_STOREU(p, v) _mm256_storeu_si256((__m256i *)(void *)(p), v)
#define SK_ZERO() _mm256_setzero_si256()
#define SK_SET1_32(x) _mm256_set1_epi32(x)
#define SK_SET1_64(x) _mm256_set1_epi64x(x)
#define SK_ADD16(a, b) _mm256_add_epi16(a, b)
#define SK_ADD32(a, b) _mm256_add_epi32(a, b)
#define SK_ADD64(a, b) _mm256_add_epi64(a, b)
#define SK_MADD16(a, b) _mm256_madd_epi16(a, b)
#define SK_MULU32(a, b) _mm256_mul_epu32(a, b)
#define SK_SRLI64_32(a) _mm256_srli_epi64(a, 32)
#define SK_LO64(a) _mm256_cvtepu32_epi64(_mm256_castsi256_si128(a))
#define SK_HI64(a) _mm256_cvtepu32_epi64(_mm256_extracti128_si256(a, 1))
/* even 0 2 4 6, odd 1 3 5 7: unpacked 0 1 | 4 5 and 2 3 | 6 7, then the halves recombined */
#define SK_ORDER(ev, od, lo, hi)                                          \
    do {                                                                  \
        __m256i ul_ = _mm256_unpacklo_epi64(ev, od);                      \
        __m256i uh_ = _mm256_unpackhi_epi64(ev, od);                      \
        (lo) = _mm256_permute2x128_si256(ul_, uh_, 0x20);                 \
        (hi) = _mm256_permute2x128_si256(ul_, uh_, 0x31);                 \
    } while (0)
#include "aoa_samples_kernel.h"

/* arrest_aoa_samples_avx512(): the same with AVX-512BW, sixteen bearings a 512-bit vector */
#define SK_NAME arrest_aoa_samples_avx512
#define SK_SUFFIX avx512
#define SK_FN AVX512_FN
#define SK512(op) _mm512_##op
#define SK512_V __m512i
#define SK512_CVTEPU32_EPI64 _mm512_cvtepu32_epi64
#include "aoa_samples_kernel.h"
#else
typedef int arrest_aoa_avx2_unused_t; /* ISO C: no empty translation unit */
#endif
