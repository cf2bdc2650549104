/*
 * Antenna gain patterns on the sweep bins (Section V-B).
 */
#include "arrest/pattern.h"

#include <string.h>

#include "arrest/sweep.h"
#include "../core/mathx.h"

static void fill_zero(arrest_pattern_t *p)
{
    memset(p, 0, sizeof(*p));
}

/* Subtract the maximum, so that the pattern is 0 dB at its peak (g_abs of eq. (8)), then put it on
 * the 1/256 dB grid and build the integer tables of the fast correlation (aoa.c). */
static arrest_err_t normalise(arrest_pattern_t *p)
{
    return arrest_pattern_prepare(p);
}

/* The band of bins above the floor: the complement of the longest circular run of bins at the
 * pattern's minimum. The fast correlation of a dense sweep runs over the band only (the floor's
 * share is floor * sum(r')); for the model pattern the band is 87 of 200 bins. */
static void band(arrest_pattern_t *p)
{
    uint32_t n = ARREST_SWEEP_BINS;
    uint32_t j;
    uint32_t best_len = 0;
    uint32_t best_end = 0;
    uint32_t run = 0;
    int16_t f = p->g_q[0];
    for (j = 1; j < n; j++) {
        f = p->g_q[j] < f ? p->g_q[j] : f;
    }
    /* two laps find runs that wrap across the end of the array */
    for (j = 0; j < 2 * n; j++) {
        run = (p->g_q[j % n] == f) ? run + 1 : 0;
        if (run > best_len && run <= n) {
            best_len = run;
            best_end = j % n;
        }
    }
    p->floor_q = f;
    if (best_len >= n) {
        p->band_lo = 0; /* a flat pattern */
        p->band_len = 0;
    } else {
        p->band_lo = (uint16_t)((best_end + 1) % n);
        p->band_len = (uint16_t)(n - best_len);
    }
    for (j = 0; j < p->band_len; j++) {
        p->band_h[j] = (int16_t)(p->g_q[(p->band_lo + j) % n] - f);
    }
    for (; j < n + 8; j++) {
        p->band_h[j] = 0; /* the correlation reads whole blocks of 8 */
    }
}

arrest_err_t arrest_pattern_prepare(arrest_pattern_t *p)
{
    uint32_t j;
    arrest_real_t mx;
    int64_t acc = 0;
    if (p == NULL) {
        return ARREST_ERR_NULL;
    }
    for (j = 0; j < ARREST_SWEEP_BINS; j++) {
        if (!arrest_isfinite(p->g_db[j])) {
            fill_zero(p);
            return ARREST_ERR_NONFINITE;
        }
    }
    mx = p->g_db[0];
    for (j = 1; j < ARREST_SWEEP_BINS; j++) {
        if (p->g_db[j] > mx) {
            mx = p->g_db[j];
        }
    }
    for (j = 0; j < ARREST_SWEEP_BINS; j++) {
        arrest_real_t g = p->g_db[j] - mx;
        int32_t q;
        if (g < ARREST_R(-ARREST_PATTERN_FLOOR_DB)) {
            g = ARREST_R(-ARREST_PATTERN_FLOOR_DB);
        }
        /* round half away from zero; g <= 0 */
        q = -(int32_t)(ARREST_R(0.5) - g * ARREST_R(ARREST_PATTERN_Q));
        p->g_q[j] = (int16_t)q;
        /* exact in float: |q| < 2^15 */
        p->g_db[j] = (arrest_real_t)q / ARREST_R(ARREST_PATTERN_Q);
        p->g2_prefix[j] = acc;
        acc += (int64_t)q * q;
    }
    p->g2_prefix[ARREST_SWEEP_BINS] = acc;
    for (j = 0; j < ARREST_SWEEP_BINS; j++) {
        p->g_q[ARREST_SWEEP_BINS + j] = p->g_q[j];
    }
    band(p);
    /* a pattern without directivity gives no angle: refuse it rather than report a bearing
     * (docs/reliability.md, B1) */
    return p->band_len == 0 ? ARREST_ERR_FLAT : ARREST_OK;
}

arrest_real_t arrest_pattern_model_gain(arrest_real_t offset_deg)
{
    arrest_real_t x = arrest_wrap_deg(offset_deg) / ARREST_R(ARREST_PATTERN_MODEL_HPBW_DEG);
    arrest_real_t att = ARREST_R(12.0) * x * x;
    if (att > ARREST_R(ARREST_PATTERN_MODEL_FTB_DB)) {
        att = ARREST_R(ARREST_PATTERN_MODEL_FTB_DB);
    }
    return -att;
}

arrest_err_t arrest_pattern_model(arrest_pattern_t *p)
{
    uint32_t j;
    if (p == NULL) {
        return ARREST_ERR_NULL;
    }
    for (j = 0; j < ARREST_SWEEP_BINS; j++) {
        p->g_db[j] = arrest_pattern_model_gain(arrest_sweep_bin_angle(j));
    }
    return normalise(p);
}

arrest_real_t arrest_pattern_gain(const arrest_pattern_t *p, arrest_real_t offset_deg)
{
    arrest_real_t x;
    arrest_real_t f;
    int32_t j0;
    uint32_t a;
    uint32_t b;
    if (p == NULL || !arrest_isfinite(offset_deg)) {
        return ARREST_R(0.0);
    }
    x = (arrest_wrap_deg(offset_deg) + ARREST_R(180.0)) / ARREST_R(ARREST_SWEEP_STEP_DEG);
    j0 = (int32_t)RFLOOR(x);
    f = x - (arrest_real_t)j0;
    a = (uint32_t)(j0 % ARREST_SWEEP_BINS);
    b = (a + 1u) % ARREST_SWEEP_BINS;
    return p->g_db[a] + (p->g_db[b] - p->g_db[a]) * f;
}

static int32_t sum_q(const arrest_pattern_t *p)
{
    int32_t acc = 0;
    uint32_t j;
    for (j = 0; j < ARREST_SWEEP_BINS; j++) {
        acc += p->g_q[j];
    }
    return acc;
}

arrest_real_t arrest_pattern_mean(const arrest_pattern_t *p)
{
    if (p == NULL) {
        return ARREST_R(0.0);
    }
    /* exact: the integer table holds the gains in 1/256 dB */
    return (arrest_real_t)sum_q(p) /
           (arrest_real_t)(ARREST_PATTERN_Q * ARREST_SWEEP_BINS);
}
