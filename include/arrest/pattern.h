/*
 * The antenna's normalised gain pattern g (Section V-B), on the sweep's bins: g_db[j] is the gain,
 * in dB relative to the pattern's maximum (so max = 0 dB), towards a source seen at the offset
 * -180 + j * ARREST_SWEEP_STEP_DEG degrees from boresight, counter-clockwise positive.
 * Boresight is bin ARREST_SWEEP_BINS / 2. Patterns need not be symmetric.
 *
 * The gains are kept on a grid of 1/256 dB (ARREST_PATTERN_Q), far below any measurement's
 * accuracy, so that the integer correlation of aoa.c is exact; the float reference computes on the
 * same values. Gains below -ARREST_PATTERN_FLOOR_DB are clipped to it.
 *
 * sizeof(arrest_pattern_t) = ARREST_SWEEP_BINS * (sizeof(arrest_real_t) + 4 + 8 + 2) + 32
 * (3632 bytes at 200 float bins). Fill it only through the functions below (or call
 * arrest_pattern_prepare() after editing g_db by hand).
 *
 * Layer: CANE (uses core).
 */
#ifndef ARREST_PATTERN_H
#define ARREST_PATTERN_H

#include <stdint.h>

#include "arrest/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Peak gain of the built-in model antenna (Rosewill RNX-AD7D, 2.4 GHz mode, Table I), dBi. */
#define ARREST_PATTERN_MODEL_PEAK_DBI 5.0
/** Half-power beam width of the built-in model antenna, degrees (Table I). */
#define ARREST_PATTERN_MODEL_HPBW_DEG 70.0
/** Front-to-back ratio assumed by the built-in model, dB (not given by the data sheet). */
#define ARREST_PATTERN_MODEL_FTB_DB 15.0

/** Gain grid of the pattern: 1/ARREST_PATTERN_Q dB. */
#define ARREST_PATTERN_Q 256
/** Lowest gain kept, dB below the peak (the integer tables are int16 in 1/256 dB). */
#define ARREST_PATTERN_FLOOR_DB 120

/** A normalised gain pattern on the sweep bins, with the integer tables of the fast correlation. */
typedef struct {
    arrest_real_t g_db[ARREST_SWEEP_BINS];    /**< dB, in [-ARREST_PATTERN_FLOOR_DB, 0], max exactly 0 */
    int16_t g_q[2 * ARREST_SWEEP_BINS];       /**< g_db * ARREST_PATTERN_Q, exactly; twice over
                                                   (g_q[j + N] = g_q[j]) so that a correlation
                                                   reads g_q[b + offset] without a modulo */
    int64_t g2_prefix[ARREST_SWEEP_BINS + 1]; /**< g2_prefix[i] = sum_{j<i} g_q[j]^2 */
    int16_t band_h[ARREST_SWEEP_BINS + 8];    /**< g_q - floor_q over the band, in band order,
                                                   then zeros to a multiple of 8 */
    int16_t floor_q;                          /**< the pattern's lowest value, 1/256 dB */
    uint16_t band_lo;                         /**< first bin of the band (the bins above the floor) */
    uint16_t band_len;                        /**< bins in the band: the complement of the longest
                                                   circular run at floor_q */
    uint16_t reserved;
} arrest_pattern_t;

/**
 * @brief Normalise g_db (max 0 dB), put it on the 1/256 dB grid, clip at the floor and rebuild the
 *        integer tables. The set/resample/model functions call it; call it yourself only after
 *        writing g_db directly.
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_NONFINITE (pattern zeroed), ARREST_ERR_FLAT
 *         (all gains equal: the tables are built, but the pattern carries no angle information)
 */
arrest_err_t arrest_pattern_prepare(arrest_pattern_t *p);

/**
 * @brief Set the pattern from ARREST_SWEEP_BINS gains (any dB reference) and normalise so that
 *        the maximum is 0 dB.
 * @param[out] p    the pattern (all 0 dB on error)
 * @param[in]  g_db n gains, g_db[j] at offset -180 + j * step from boresight
 * @param[in]  n    must equal ARREST_SWEEP_BINS
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_PARAM (n), ARREST_ERR_NONFINITE,
 *         ARREST_ERR_FLAT (all gains equal: no directivity, no angle of arrival)
 */
arrest_err_t arrest_pattern_set(arrest_pattern_t *p, const arrest_real_t *g_db, uint32_t n);

/**
 * @brief Set the pattern from a measured pattern at any angular resolution, by linear
 *        interpolation on the circle onto the bins, then normalise.
 * @param[out] p         the pattern (all 0 dB on error)
 * @param[in]  angle_deg n offsets from boresight, degrees, counter-clockwise, strictly
 *                       increasing, within [-180, 180] (a point at 180 and one at -180 may both appear)
 * @param[in]  gain_db   n gains, dB (any reference)
 * @param[in]  n         number of points, >= 2
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_PARAM (n < 2 or angles not strictly increasing),
 *         ARREST_ERR_RANGE (angle outside [-180, 180]), ARREST_ERR_NONFINITE, ARREST_ERR_FLAT
 *         (no directivity)
 */
arrest_err_t arrest_pattern_resample(arrest_pattern_t *p, const arrest_real_t *angle_deg,
                                     const arrest_real_t *gain_db, uint32_t n);

/**
 * @brief Gain of the built-in model antenna towards a source at offset_deg from boresight, dB
 *        relative to the peak.
 *
 * A model of the specification in Table I (2.4 GHz directional panel, 5 dBi, 70 degree HPBW), not a
 * measurement: the parabolic-in-dB azimuth pattern of 3GPP TR 36.814 Table A.2.1.1-2,
 * g(x) = -min(12 (x / HPBW)^2, FTB), with HPBW = 70 degrees and an assumed front-to-back ratio
 * FTB = 15 dB. It is 3 dB down at +-35 degrees.
 */
arrest_real_t arrest_pattern_model_gain(arrest_real_t offset_deg);

/** @brief Fill p with the built-in model pattern sampled at the bins. @return ARREST_OK, ARREST_ERR_NULL */
arrest_err_t arrest_pattern_model(arrest_pattern_t *p);

/**
 * @brief Pattern gain at any offset, dB, by linear interpolation between bins on the circle.
 * @param[in] p          the pattern
 * @param[in] offset_deg offset from boresight, any finite angle (wrapped)
 * @return the gain in dB; 0 for NULL p or a non-finite angle
 */
arrest_real_t arrest_pattern_gain(const arrest_pattern_t *p, arrest_real_t offset_deg);

/** @brief Mean of the pattern over the bins, dB (the mean gain of a full sweep). 0 for NULL. */
arrest_real_t arrest_pattern_mean(const arrest_pattern_t *p);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_PATTERN_H */
