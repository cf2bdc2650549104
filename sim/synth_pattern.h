/*
 * arrest-synth's antenna pattern: gains in dB at strictly increasing offsets from boresight
 * (degrees, counter-clockwise, within [-180, 180]), linearly interpolated on the circle, in double
 * precision whatever the library's real type (so that traces do not depend on REAL).
 */
#ifndef SYNTH_PATTERN_H
#define SYNTH_PATTERN_H

#include <stddef.h>
#include <stdio.h>

typedef struct {
    double *angle_deg; /**< n offsets, strictly increasing, in [-180, 180] */
    double *gain_db;   /**< n gains, dB, normalised so that the largest is 0 */
    size_t n;          /**< >= 2 */
    double mean_db;    /**< mean gain over the ARREST_SWEEP_BINS bin offsets, dB */
} synth_pattern_t;

/**
 * @brief The library's built-in model antenna, arrest_pattern_model_gain(), tabulated at every
 *        whole degree from -180 to 180 and rounded to 0.001 dB. The rounding makes the table
 *        identical in the float and double builds (the model's values at whole degrees lie at
 *        least 1e-5 dB from a rounding boundary); linear interpolation between whole degrees
 *        differs from the model's parabola by at most 0.0007 dB.
 * @return 0, or -1 when out of memory
 */
int synth_pattern_model(synth_pattern_t *p);

/**
 * @brief Read a pattern file (traces/FORMAT.md, "Gain pattern files"): header `angle_deg,gain_db`,
 *        `#` comment lines, one `angle,gain` row per line.
 * @param[out] err message "FILE:LINE: what" (or "FILE: what") on failure
 * @return 0 on success, -1 on failure (err set, p empty)
 */
int synth_pattern_load(synth_pattern_t *p, const char *path, char *err, size_t errlen);

/** @brief Gain towards a source at offset_deg (any finite angle) from boresight, dB. */
double synth_pattern_gain(const synth_pattern_t *p, double offset_deg);

/** @brief Write the pattern in the pattern file format (no comment lines). @return 0 or -1 (I/O) */
int synth_pattern_write(const synth_pattern_t *p, FILE *f);

/** @brief Release the arrays. */
void synth_pattern_free(synth_pattern_t *p);

/** @brief x wrapped onto [-180, 180), exactly (fmod is exact); synth_wrap_deg() is the same. */
double synth_wrap_deg_fmod(double x);

/**
 * @brief x wrapped onto [-180, 180): synth_wrap_deg_fmod()'s value, without its call for
 *        x + 180 within (-360, 720), where fmod(y, 360) is y or y - 360, both exact.
 */
static inline double synth_wrap_deg(double x)
{
    double y = x + 180.0;
    if (y >= 0.0 && y < 360.0) {
        return y - 180.0;
    }
    if (y > -360.0 && y < 0.0) {
        double w = y + 360.0;
        return (w >= 360.0 ? w - 360.0 : w) - 180.0;
    }
    if (y >= 360.0 && y < 720.0) {
        return (y - 360.0) - 180.0;
    }
    return synth_wrap_deg_fmod(x);
}

#endif /* SYNTH_PATTERN_H */
