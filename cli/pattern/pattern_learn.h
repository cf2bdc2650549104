/*
 * arrest-pattern's numerics: the antenna's gain pattern learnt from calibration spins
 * (docs/pattern.md). A revolution r at a known bearing gives samples y_i = c_r + g(o_i) + noise,
 * o_i = wrap(beta_i - phi_i) the Leader's offset from boresight (traces/FORMAT.md), c_r the
 * revolution's unknown level (distance, transmit power). The fit alternates
 *     g(x) = a  of  min_{a,b} sum_i K(x - o_i) (y_i - c_r(i) - a - b (o_i - x))^2
 *            (local linear regression, Gaussian kernel K on the circle)
 *     c_r  = mean_{i in r} (y_i - g(o_i))
 * on a 1-degree grid, interpolates on the circle where no sample lies within half the kernel's
 * width, and normalises the maximum to 0 dB. Double precision, heap-owned sample arrays (a host
 * tool), independent of the library's real type.
 */
#ifndef ARREST_CLI_PATTERN_LEARN_H
#define ARREST_CLI_PATTERN_LEARN_H

#include <stddef.h>

#include "arrest/arrest.h"

/** Points of a learnt pattern: offsets -180 + k degrees, k = 0 .. 359. */
#define PLEARN_N 360
/** Fewest samples a revolution must have to take part. */
#define PLEARN_MIN_SAMPLES 20
/** A learnt pattern with less than this between its maximum and minimum has no directivity, dB. */
#define PLEARN_MIN_RANGE_DB 3.0
/** Largest RSSI range accepted within one revolution at a fixed distance, dB. */
#define PLEARN_MAX_RANGE_DB 60.0

/** One received beacon of a calibration spin. */
typedef struct {
    double phi_deg;  /**< antenna orientation in R_F */
    double beta_deg; /**< Leader bearing in R_F (0 while unknown) */
    double off_deg;  /**< wrap(beta - phi): the Leader's offset from boresight */
    double rssi_dbm;
    size_t rev;      /**< index of its revolution */
} plearn_sample_t;

/** One revolution (one sweep of a calibration trace). */
typedef struct {
    int file;             /**< index of its calibration file */
    long sweep;           /**< sweep id in that file */
    unsigned long line;   /**< line of its first row */
    size_t first, n;      /**< its samples: first .. first + n - 1 */
    double bearing_deg;   /**< circular mean of the bearings (known), or the learnt alignment */
    double level_db;      /**< c_r of the fit over every revolution */
    double span_deg;      /**< 360 minus the largest gap between its offsets */
    double resid_db;      /**< RMS of y - c_r - g(o) against the pattern of every revolution */
    double loo_err_deg;   /**< leave-one-out angle error (estimate - bearing), when loo_ok */
    int loo_ok;           /**< 1: the tracker's correlation gave an estimate */
} plearn_rev_t;

/** A calibration set. */
typedef struct {
    plearn_sample_t *s;
    size_t ns;
    plearn_rev_t *rev;
    size_t nrev;
    double smooth_deg; /**< full width at half maximum of the Gaussian kernel, degrees */
} plearn_set_t;

/** Summary of the leave-one-revolution-out angle errors (absolute values), degrees. */
typedef struct {
    size_t n;       /**< revolutions with an estimate */
    size_t failed;  /**< revolutions the correlation refused */
    double mean_abs, p90_abs, max_abs, mean_signed;
} plearn_loo_t;

/** @brief x wrapped onto [-180, 180). */
double plearn_wrap(double x);

/**
 * @brief Fit the pattern and the levels over every revolution except `skip` (-1: none).
 * @param[out] g        PLEARN_N gains, dB, maximum 0
 * @param[out] level    set->nrev levels c_r (entry `skip` untouched); may be NULL
 * @param[out] covered  PLEARN_N flags: 1 estimated, 0 interpolated; may be NULL
 * @return 0, or -1 when no sample is left
 */
int plearn_fit(const plearn_set_t *set, long skip, double *g, double *level,
               unsigned char *covered);

/** @brief Gain at any offset by linear interpolation on the 1-degree grid, dB. */
double plearn_gain(const double *g, double off_deg);

/** @brief Fill each revolution's span. */
void plearn_spans(plearn_set_t *set);

/** @brief Levels and RMS residuals of every revolution against g. */
void plearn_residuals(plearn_set_t *set, const double *g);

/**
 * @brief The library's pattern from a learnt one (resampled onto the sweep bins).
 * @return the library's code (ARREST_ERR_FLAT for a flat pattern)
 */
arrest_err_t plearn_to_pattern(const double *g, arrest_pattern_t *p);

/**
 * @brief Angle error of the tracker's correlation (default configuration) on revolution r with
 *        pattern p: the samples re-expressed at the revolution's mean bearing, the estimate minus
 *        that bearing. @return 0, or -1 when the correlation refused the sweep
 */
int plearn_rev_error(const plearn_set_t *set, size_t r, const arrest_pattern_t *p, double *err);

/** @brief Leave-one-revolution-out errors into each revolution, and their summary. */
void plearn_loo(plearn_set_t *set, plearn_loo_t *sum);

/**
 * @brief Unknown but fixed bearing: align the revolutions among themselves (each one's rotation
 *        fitted to the pattern of all), then rotate so that the learnt maximum is at offset 0.
 *        Sets every bearing_deg and off_deg.
 */
void plearn_align(plearn_set_t *set);

/** Folds of the cross-validation that chooses the smoothing. */
#define PLEARN_CV_FOLDS 10

/**
 * @brief Choose the smoothing among `cand` by cross-validation over revolutions: the revolutions
 *        split into min(nrev, PLEARN_CV_FOLDS) folds, each fold's residual (its own levels fitted)
 *        against the pattern learnt from the others; the smallest total wins. Sets
 *        set->smooth_deg. Needs 2 revolutions or more (otherwise cand[0]).
 * @return the smoothing chosen, degrees
 */
double plearn_choose_smooth(plearn_set_t *set, const double *cand, int nc);

/** Fit of a pattern to a set at a rotation (--check). */
typedef struct {
    double rms0;       /**< RMS residual as given (rotation 0), dB */
    double best_rot;   /**< rotation of the best fit, degrees: g(o + rot) */
    double rms_best;   /**< its RMS residual, dB */
} plearn_fitq_t;

/** @brief RMS residuals of pattern g (levels fitted per revolution) at every rotation. */
void plearn_fit_quality(const plearn_set_t *set, const double *g, plearn_fitq_t *q);

#endif /* ARREST_CLI_PATTERN_LEARN_H */
