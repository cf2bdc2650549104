/*
 * Sweep binning, mean and extremes (Section V-B; per-bin values and the clusters: sweep_stats.c).
 */
#include "arrest/sweep.h"

#include <limits.h>
#include <string.h>

#include "../core/mathx.h"

#if ARREST_PREDICTED_BRANCHES && defined(__SSE2__) && !defined(ARREST_NO_SIMD)
#include <emmintrin.h>
#define SWEEP_SSE2 1
#else
#define SWEEP_SSE2 0
#endif

arrest_err_t arrest_sweep_init(arrest_sweep_t *sweep)
{
    if (sweep == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(sweep, 0, sizeof(*sweep));
    return ARREST_OK;
}

arrest_err_t arrest_sweep_bin_of(arrest_real_t angle_deg, uint16_t *bin)
{
    if (bin == NULL) {
        return ARREST_ERR_NULL;
    }
    *bin = 0;
    if (!arrest_isfinite(angle_deg)) {
        return ARREST_ERR_NONFINITE;
    }
    if (angle_deg < ARREST_R(-180.0) || angle_deg >= ARREST_R(180.0)) {
        return ARREST_ERR_RANGE;
    }
    {
        /* nearest bin; the +0.5 makes exact bin angles robust to rounding of the step */
        arrest_real_t x = (angle_deg + ARREST_R(180.0)) / ARREST_R(ARREST_SWEEP_STEP_DEG);
        /* x + 0.5 > 0: the conversion's truncation is the floor (no libm call per sample) */
        int32_t i = (int32_t)(x + ARREST_R(0.5));
        if (i >= ARREST_SWEEP_BINS) {
            i -= ARREST_SWEEP_BINS;
        }
        if (i < 0) {
            i = 0;
        }
        *bin = (uint16_t)i;
    }
    return ARREST_OK;
}

arrest_real_t arrest_sweep_bin_angle(uint32_t bin)
{
    int32_t i = (int32_t)(bin % (uint32_t)ARREST_SWEEP_BINS);
    /* (360 i - 180 N) / N: an exact integer numerator and one correctly rounded division, so the
     * result is the real type's nearest value to the true angle, without double arithmetic */
    return (arrest_real_t)(360 * i - 180 * ARREST_SWEEP_BINS) / (arrest_real_t)ARREST_SWEEP_BINS;
}

arrest_err_t arrest_sweep_add_bin(arrest_sweep_t *sweep, uint16_t bin, int16_t rssi_dbm)
{
    if (sweep == NULL) {
        return ARREST_ERR_NULL;
    }
    if (bin >= ARREST_SWEEP_BINS || rssi_dbm < ARREST_RSSI_MIN_DBM || rssi_dbm > ARREST_RSSI_MAX_DBM) {
        return ARREST_ERR_RANGE;
    }
    if (sweep->count[bin] == UINT16_MAX || sweep->n_samples == UINT32_MAX) {
        return ARREST_ERR_OVERFLOW;
    }
    if (sweep->count[bin] == 0) {
        sweep->n_valid++;
    }
    sweep->count[bin]++;
    sweep->sum[bin] += rssi_dbm;
    sweep->n_samples++;
    return ARREST_OK;
}

arrest_err_t arrest_sweep_add(arrest_sweep_t *sweep, arrest_real_t angle_deg, int16_t rssi_dbm)
{
    uint16_t bin;
    arrest_err_t err;
    if (sweep == NULL) {
        return ARREST_ERR_NULL;
    }
    err = arrest_sweep_bin_of(angle_deg, &bin);
    if (err != ARREST_OK) {
        return err;
    }
    return arrest_sweep_add_bin(sweep, bin, rssi_dbm);
}

/* The sum over the bins of sum[i] / count[i] when every valid bin holds one or two samples and
 * |sum[i]| <= 2^23 / ARREST_SWEEP_BINS (the usual sweeps): every mean is then a multiple of 1/2,
 * every partial sum of them one of magnitude at most 2^23, which arrest_real_t represents
 * exactly, so the floating-point sum in any order is half the integer sum of the doubled means:
 * one conversion instead of two conversions, a division and an addition per bin (about 120
 * instructions per bin on a core without an FPU). Without predicted branches (the Cortex-M3)
 * also 4 and 8 samples a bin, in eighths (below). Returns 0 (acc untouched) otherwise. */
static int sum_small(const arrest_sweep_t *sweep, arrest_real_t *acc)
{
    const int32_t lim = (int32_t)(((int32_t)1 << 23) / ARREST_SWEEP_BINS);
    uint32_t i;
#if ARREST_PREDICTED_BRANCHES
    /* by selects (mathx.h): the sum wraps harmlessly in uint32 until `bad` discards it */
    uint32_t u = 0;
    uint32_t bad = 0;
    i = 0;
#if SWEEP_SSE2
    {
        /* eight bins at a time: the same sum, lane by lane, and the same tests */
        const __m128i vlim = _mm_set1_epi32(lim);
        const __m128i vnlim = _mm_set1_epi32(-lim);
        const __m128i one16 = _mm_set1_epi16(1);
        const __m128i two16 = _mm_set1_epi16(2);
        const __m128i zero = _mm_setzero_si128();
        __m128i acc4 = zero;
        __m128i bad4 = zero;
        for (; i + 8 <= ARREST_SWEEP_BINS; i += 8) {
            __m128i n = _mm_loadu_si128((const __m128i *)(const void *)(sweep->count + i));
            __m128i in16 = _mm_xor_si128(_mm_cmpeq_epi16(n, zero), _mm_set1_epi16(-1));
            __m128i gt2 = _mm_xor_si128(_mm_cmpeq_epi16(_mm_subs_epu16(n, two16), zero),
                                        _mm_set1_epi16(-1));
            __m128i eq1 = _mm_cmpeq_epi16(n, one16);
            {
                /* the 16-bit masks widened to the two halves' 32-bit lanes */
                __m128i in_lo = _mm_unpacklo_epi16(in16, in16);
                __m128i in_hi = _mm_unpackhi_epi16(in16, in16);
                __m128i gt_lo = _mm_unpacklo_epi16(gt2, gt2);
                __m128i gt_hi = _mm_unpackhi_epi16(gt2, gt2);
                __m128i e1_lo = _mm_unpacklo_epi16(eq1, eq1);
                __m128i e1_hi = _mm_unpackhi_epi16(eq1, eq1);
                __m128i v_lo = _mm_loadu_si128((const __m128i *)(const void *)(sweep->sum + i));
                __m128i v_hi =
                    _mm_loadu_si128((const __m128i *)(const void *)(sweep->sum + i + 4));
                __m128i out_lo = _mm_or_si128(_mm_cmpgt_epi32(v_lo, vlim),
                                              _mm_cmplt_epi32(v_lo, vnlim));
                __m128i out_hi = _mm_or_si128(_mm_cmpgt_epi32(v_hi, vlim),
                                              _mm_cmplt_epi32(v_hi, vnlim));
                bad4 = _mm_or_si128(bad4, _mm_and_si128(in_lo, _mm_or_si128(gt_lo, out_lo)));
                bad4 = _mm_or_si128(bad4, _mm_and_si128(in_hi, _mm_or_si128(gt_hi, out_hi)));
                /* (v & in) << (n == 1): v once where the bin is in, once more where n == 1 */
                acc4 = _mm_add_epi32(acc4, _mm_add_epi32(_mm_and_si128(v_lo, in_lo),
                                                         _mm_and_si128(v_lo, e1_lo)));
                acc4 = _mm_add_epi32(acc4, _mm_add_epi32(_mm_and_si128(v_hi, in_hi),
                                                         _mm_and_si128(v_hi, e1_hi)));
            }
        }
        {
            uint32_t l[4];
            uint32_t b[4];
            _mm_storeu_si128((__m128i *)(void *)l, acc4);
            _mm_storeu_si128((__m128i *)(void *)b, bad4);
            u = l[0] + l[1] + l[2] + l[3];
            bad = b[0] | b[1] | b[2] | b[3];
        }
    }
#endif
    for (; i < ARREST_SWEEP_BINS; i++) {
        int32_t v = sweep->sum[i];
        uint32_t n = sweep->count[i];
        uint32_t in = n != 0u;
        bad |= in & ((n > 2u) | (v > lim) | (v < -lim));
        u += ((uint32_t)v & (0u - in)) << (n == 1u);
    }
    if (bad) {
        return 0;
    }
    /* |t| <= 2^24: back to a signed value without an out-of-range conversion */
    *acc = (u <= 0x7FFFFFFFu ? (arrest_real_t)(int32_t)u : -(arrest_real_t)(int32_t)(0u - u)) *
           ARREST_R(0.5);
    return 1;
#else
    /* here also 4 and 8 samples a bin: the means are multiples of 1/8, their sum 8 times an
     * integer of magnitude at most 2^24 when every 8 sum[i] / count[i] is at most 2 lim (for one
     * sample a bin a quarter of the range above; only sums beyond any RSSI a radio reports) */
    int32_t t = 0;
    for (i = 0; i < ARREST_SWEEP_BINS; i++) {
        int32_t v = sweep->sum[i];
        uint32_t n = sweep->count[i];
        int32_t e;
        int32_t w;
        if (n == 0) {
            continue;
        }
        /* 8 / count for counts 1, 2, 4, 8 (nibble count - 1 of the constant), 0 for the others */
        e = n <= 8u ? (int32_t)((0x10002048u >> (4u * n - 4u)) & 15u) : 0;
        /* (a caller's sweep may hold any sum: bounded before the product, which then fits) */
        if (e == 0 || v > 2 * lim || v < -2 * lim) {
            return 0;
        }
        w = v * e;
        if (w > 2 * lim || w < -2 * lim) {
            return 0;
        }
        t += w;
    }
    *acc = (arrest_real_t)t * ARREST_R(0.125);
    return 1;
#endif
}

#if !ARREST_REAL_IS_DOUBLE && defined(__GNUC__) && UINT_MAX == 0xFFFFFFFFu
/* (float)s / (float)n, for 0 < |s| < 2^24 (exact as a float) and 1 <= n < 2^16: the correctly
 * rounded quotient, as IEEE division gives it, by two 32-bit integer divisions (instructions on
 * cores that have them; the soft-float division takes about 120). The numerator normalised to
 * bit 31, A = |s| 2^la, makes q = A / n 16 bits or more; with l its leading zeros and r the
 * remainder (r 2^l < 2^32), t = q 2^l + (r 2^l) / n is A 2^l / n rounded down to 32 bits, bit 31
 * set. Its top 24 bits are the significand and the next one rounds it to nearest: no quotient is
 * a tie, since one that ends at its 25th bit is an odd T over a power of two with T >= 2^24, and
 * T would divide s < 2^24. So a set 25th bit (with a remainder, then, below it) rounds up. */
static float quot_small(int32_t s, uint32_t n)
{
    uint32_t a = s < 0 ? (uint32_t)-s : (uint32_t)s;
    uint32_t la = (uint32_t)__builtin_clz(a);
    uint32_t num = a << la;
    uint32_t q = num / n;
    uint32_t l = (uint32_t)__builtin_clz(q); /* 0 .. 16 */
    uint32_t t = (q << l) + ((num - q * n) << l) / n;
    uint32_t m = (t >> 8) + ((t >> 7) & 1u);
    uint32_t bits;
    float f;
    /* s / n = m 2^(8 - l - la), m in [2^23, 2^24]: the exponent field 31 - l - la + 127, less one
     * for m's leading bit (a carry to 2^24 moves into the exponent) */
    bits = ((157u - l - la) << 23) + m;
    bits |= (uint32_t)s & 0x80000000u; /* s's sign */
    memcpy(&f, &bits, sizeof(f));
    return f;
}
/* (0 < |s| < 2^24: s + 2^24 - 1 in [0, 2^25 - 2], less the 2^24 - 1 of s = 0) */
#define QUOT_SMALL_OK(s, n) \
    ((n) != 0u && (uint32_t)(s) + 0xFFFFFFu < 0x1FFFFFFu && (s) != 0)
#else
#define quot_small(s, n) ((arrest_real_t)(s) / (arrest_real_t)(n))
#define QUOT_SMALL_OK(s, n) 0
#endif

arrest_err_t arrest_sweep_mean(const arrest_sweep_t *sweep, arrest_real_t *mean_dbm)
{
    uint32_t i;
    arrest_real_t acc = ARREST_R(0.0);
    if (sweep == NULL || mean_dbm == NULL) {
        return ARREST_ERR_NULL;
    }
    *mean_dbm = ARREST_R(0.0);
    if (sweep->n_valid == 0) {
        return ARREST_ERR_EMPTY;
    }
    if (!sum_small(sweep, &acc)) {
        for (i = 0; i < ARREST_SWEEP_BINS; i++) {
            if (QUOT_SMALL_OK(sweep->sum[i], sweep->count[i])) {
                acc += quot_small(sweep->sum[i], sweep->count[i]);
            } else if (sweep->count[i] > 0) {
                acc += (arrest_real_t)sweep->sum[i] / (arrest_real_t)sweep->count[i];
            }
        }
    }
    *mean_dbm = acc / (arrest_real_t)sweep->n_valid;
    return ARREST_OK;
}

arrest_err_t arrest_sweep_extrema(const arrest_sweep_t *sweep, arrest_real_t *min_dbm,
                                  arrest_real_t *max_dbm)
{
    uint32_t i;
    int first = 1;
    arrest_real_t lo = ARREST_R(0.0);
    arrest_real_t hi = ARREST_R(0.0);
    if (sweep == NULL || min_dbm == NULL || max_dbm == NULL) {
        return ARREST_ERR_NULL;
    }
    *min_dbm = ARREST_R(0.0);
    *max_dbm = ARREST_R(0.0);
    if (sweep->n_valid == 0) {
        return ARREST_ERR_EMPTY;
    }
    for (i = 0; i < ARREST_SWEEP_BINS; i++) {
        if (sweep->count[i] > 0) {
            arrest_real_t v = (arrest_real_t)sweep->sum[i] / (arrest_real_t)sweep->count[i];
            if (first || v < lo) {
                lo = v;
            }
            if (first || v > hi) {
                hi = v;
            }
            first = 0;
        }
    }
    *min_dbm = lo;
    *max_dbm = hi;
    return ARREST_OK;
}
