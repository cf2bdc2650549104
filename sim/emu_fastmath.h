/*
 * arrest-emulate's screened approximations (docs/performance.md, "Emulation and studies"): an
 * atan2 and a log10 that are far cheaper than libm's and accurate to a known bound. The emulator
 * uses them only where the exact value feeds a rounding (a calibration pool's relative-angle bin,
 * the floor of an interpolated sample): when the approximate argument of that rounding lies
 * farther from its step than the bound allows to matter, the rounding is the same as with libm's
 * value; otherwise the emulator recomputes with libm. The results are therefore those of libm,
 * bit for bit; test_emu_fastmath measures the bounds against libm.
 */
#ifndef ARREST_SIM_EMU_FASTMATH_H
#define ARREST_SIM_EMU_FASTMATH_H

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "arrest/arrest.h"
#include "synth_pattern.h"

/** Bound on |emu_atan2_approx(y, x) - atan2(y, x)|, rad (measured max 3.8e-8: test_emu_fastmath) */
#define EMU_ATAN2_ERR 1e-7
/** Bound on |emu_log10_approx(y) - log10(y)| / max(1, |log10(y)|) (measured: test_emu_fastmath) */
#define EMU_LOG10_ERR 1e-13

/**
 * @brief atan2(y, x) within EMU_ATAN2_ERR for finite (x, y) not both zero; NaN for (0, 0).
 *        An odd polynomial of degree 15 in min/max(|x|, |y|) on [0, 1] (least squares with
 *        equalised error), then the octant.
 */
static inline double emu_atan2_approx(double y, double x)
{
    const double pi = 3.14159265358979323846;
    double ax = fabs(x);
    double ay = fabs(y);
    double mx = ax > ay ? ax : ay;
    double mn = ax > ay ? ay : ax;
    double t = mn / mx;
    double t2 = t * t;
    double t4 = t2 * t2;
    /* Estrin's scheme: a short chain of dependent operations */
    double p01 = 0.9999993356082612 - 0.3332986084610091 * t2;
    double p23 = 0.19946566051627296 - 0.13908630674356964 * t2;
    double p45 = 0.09642198761529948 - 0.0559123328585665 * t2;
    double p67 = 0.021862955417685015 - 0.0040545651725167695 * t2;
    double p = (p01 + t4 * p23 + (t4 * t4) * (p45 + t4 * p67)) * t;
    /* the octant by selects, not branches: the signs of a scan's bearings change from bin to bin */
    double p1 = ay > ax ? pi / 2.0 - p : p;
    double p2 = x < 0.0 ? pi - p1 : p1;
    return y < 0.0 ? -p2 : p2;
}

/**
 * @brief log10(y) within EMU_LOG10_ERR (relative, absolute below 1) for positive normal finite
 *        y; NaN otherwise. The exponent from the bits, the mantissa in [sqrt(1/2), sqrt(2)) by
 *        ln m = 2 atanh(s), s = (m - 1) / (m + 1), to s^15.
 */
static inline double emu_log10_approx(double y)
{
    const double ln2 = 0.69314718055994530942;
    const double log10e = 0.43429448190325182765;
    uint64_t bits;
    int e, hi;
    double m, s, s2, s4, q;
    memcpy(&bits, &y, sizeof(bits));
    e = (int)((bits >> 52) & 0x7ff);
    if ((bits >> 63) != 0 || e == 0 || e == 0x7ff) {
        return NAN;
    }
    e -= 1023;
    bits = (bits & UINT64_C(0x000fffffffffffff)) | UINT64_C(0x3ff0000000000000);
    memcpy(&m, &bits, sizeof(m));
    /* by selects: ratios near 1 fall on either side from bin to bin */
    hi = m > 1.4142135623730951;
    m = hi ? m * 0.5 : m;
    e += hi;
    s = (m - 1.0) / (m + 1.0);
    s2 = s * s;
    s4 = s2 * s2;
    /* Estrin's scheme */
    q = (1.0 + s2 * (1.0 / 3.0)) + s4 * (1.0 / 5.0 + s2 * (1.0 / 7.0)) +
        (s4 * s4) * ((1.0 / 9.0 + s2 * (1.0 / 11.0)) + s4 * (1.0 / 13.0 + s2 * (1.0 / 15.0)));
    return (2.0 * s * q + (double)e * ln2) * log10e;
}

/** lround(x) for 0 <= x < 2^52 without the call (x - floor(x) is exact there), else lround() */
static inline long emu_round_pos(double x)
{
    long t;
    if (!(x >= 0.0 && x < 4503599627370496.0)) {
        return lround(x);
    }
    t = (long)x;
    return t + (x - (double)t >= 0.5);
}

/** floor(x) but for the sign of a zero result, without the call for |x| < 2^52 */
static inline double emu_floor(double x)
{
    double t;
    if (!(x > -4503599627370496.0 && x < 4503599627370496.0)) {
        return floor(x);
    }
    t = (double)(long)x;
    return t > x ? t - 1.0 : t;
}

/**
 * @brief The calibration pool's relative-angle bin (Section VII-A) of bearing beta_deg seen at
 *        antenna bin k: round((wrap(beta - phi_k) + 180) / step) on the circle.
 * @param[out] q the value rounded
 */
static inline int emu_rel_bin(double beta_deg, int k, double *q)
{
    const int nb = ARREST_SWEEP_BINS;
    double phi = -180.0 + (double)k * (360.0 / (double)nb);
    double w = synth_wrap_deg(beta_deg - phi);
    long b;
    *q = (w + 180.0) / (360.0 / (double)nb);
    b = emu_round_pos(*q);
    return (int)(b >= 0 && b < nb ? b : (b == nb ? 0 : ((b % nb) + nb) % nb));
}

/** How far (bins) an approximate q must lie from its rounding step: 1e-3 bins is 3.1e-5 rad,
 *  300 times EMU_ATAN2_ERR (the chain's own rounding adds ~1e-13 bins) */
#define EMU_BIN_MARGIN 1e-3
/** How far (dB) an approximate sample must lie from an integer to decide its floor */
#define EMU_FLOOR_MARGIN 1e-6
/** How far (bins) q of bin 0 must lie from its rounding step for the other bins to follow it:
 *  q_k = q_0 - k (mod the bins) up to the chain's rounding, ~1e-13 bins */
#define EMU_SNAP_MARGIN 1e-6

/**
 * @brief emu_rel_bin() of the bearing atan2(yr, xr) (wrapped), decided by emu_atan2_approx()
 *        where that is certain, by libm's atan2() elsewhere: the bin of libm's bearing.
 */
static inline int emu_rel_bin_xy(double yr, double xr, int k)
{
    const double deg = 3.14159265358979323846 / 180.0;
    double q;
    int b = emu_rel_bin(emu_atan2_approx(yr, xr) / deg, k, &q);
    double f = q - emu_floor(q);
    if (fabs(f - 0.5) >= EMU_BIN_MARGIN) {
        return b; /* NaN (xr = yr = 0) fails the test */
    }
    return emu_rel_bin(synth_wrap_deg(atan2(yr, xr) / deg), k, &q);
}

/**
 * @brief emu_rel_bin() of one bearing at every antenna bin (a snapshot): bin 0's, then
 *        (b_0 - k) mod the bins where q_0 is clear of its rounding step, emu_rel_bin() per bin
 *        otherwise.
 * @param[out] rb ARREST_SWEEP_BINS bins
 */
static inline void emu_rel_bins_snapshot(double beta_deg, int *rb)
{
    double q;
    int b0 = emu_rel_bin(beta_deg, 0, &q);
    double f = q - emu_floor(q);
    int k;
    if (fabs(f - 0.5) >= EMU_SNAP_MARGIN) {
        for (k = 0; k < ARREST_SWEEP_BINS; k++) {
            rb[k] = b0 - k < 0 ? b0 - k + ARREST_SWEEP_BINS : b0 - k;
        }
        return;
    }
    for (k = 0; k < ARREST_SWEEP_BINS; k++) {
        rb[k] = emu_rel_bin(beta_deg, k, &q);
    }
}

#endif /* ARREST_SIM_EMU_FASTMATH_H */
