/*
 * libarrest basic types: the real type, error codes, angle helpers.
 *
 * Layer: core (uses libc/libm only).
 */
#ifndef ARREST_TYPES_H
#define ARREST_TYPES_H

#include <stddef.h>
#include <stdint.h>

#include "arrest/config.h"

/** The library's version, the one every tool reports. */
#define ARREST_VERSION "0.1.0"

#ifdef __cplusplus
extern "C" {
#endif

#ifdef ARREST_USE_DOUBLE
typedef double arrest_real_t;
#define ARREST_REAL_IS_DOUBLE 1
#else
typedef float arrest_real_t;
#define ARREST_REAL_IS_DOUBLE 0
#endif

/** A literal of the library's real type: ARREST_R(0.5). */
#define ARREST_R(x) ((arrest_real_t)(x))

#define ARREST_PI ARREST_R(3.14159265358979323846)

/**
 * Error code. 0 is success, named negative codes are failures, positive values are counts.
 * After any failure every output argument is in a documented, finite state.
 */
typedef int32_t arrest_err_t;

#define ARREST_OK 0
/** A required pointer argument was NULL. */
#define ARREST_ERR_NULL (-1)
/** An argument lies outside its documented range (angle not in [-180, 180), bin index, RSSI). */
#define ARREST_ERR_RANGE (-2)
/** An argument is NaN or infinite. */
#define ARREST_ERR_NONFINITE (-3)
/** The sweep holds no valid sample. */
#define ARREST_ERR_EMPTY (-4)
/** The sweep holds fewer valid samples than the method needs (ARREST_AOA_MIN_VALID). */
#define ARREST_ERR_TOO_FEW (-5)
/** All valid samples carry the same RSSI (or all gains of a pattern are equal): no angle information. */
#define ARREST_ERR_FLAT (-6)
/** A configuration parameter is invalid (non-positive dt or v_F^max, unknown method...). */
#define ARREST_ERR_PARAM (-7)
/** Calibration impossible: d(0) <= d_ref, no two distinct distances, or a non-positive eta. */
#define ARREST_ERR_CALIB (-8)
/** A counter would overflow (too many samples in one bin). */
#define ARREST_ERR_OVERFLOW (-9)
/** A buffer is too small for the data (frame longer than the decoder's bound...). */
#define ARREST_ERR_NOSPACE (-10)
/** Received data failed an integrity check (CRC, length, version). */
#define ARREST_ERR_CORRUPT (-11)
/** An operation timed out (retries exhausted). */
#define ARREST_ERR_TIMEOUT (-12)
/** The call is not valid in the current state. */
#define ARREST_ERR_STATE (-13)

/**
 * @brief Name and one-line description of an error code.
 * @param[in] err an arrest_err_t
 * @return a static string, never NULL ("unknown error" for codes not listed above)
 */
const char *arrest_strerror(arrest_err_t err);

/**
 * @brief Wrap an angle in degrees onto [-180, 180).
 * @param[in] deg any finite angle
 * @return the equivalent angle in [-180, 180); NaN in gives NaN out
 */
arrest_real_t arrest_wrap_deg(arrest_real_t deg);

/**
 * @brief Wrap an angle in radians onto [-pi, pi).
 */
arrest_real_t arrest_wrap_rad(arrest_real_t rad);

/** @brief Degrees to radians. */
arrest_real_t arrest_deg2rad(arrest_real_t deg);

/** @brief Radians to degrees. */
arrest_real_t arrest_rad2deg(arrest_real_t rad);

/** @brief 1 if x is finite (neither NaN nor infinite), else 0. */
int arrest_isfinite(arrest_real_t x);

/*
 * ABI guard. The layout of every state struct depends on arrest_real_t and ARREST_SWEEP_BINS, so
 * a program must be built with the same configuration as the library it links. The library
 * defines one symbol whose name spells its configuration; arrest/arrest.h makes every program
 * reference the symbol of the program's own configuration. A mismatch then fails at link time:
 *   undefined reference to `arrest_abi_needs_libarrest_built_with_real_double_and_200_bins'
 * (a program built with -DARREST_USE_DOUBLE against a float library). Use the flags of
 * `pkg-config --cflags arrest`, or rebuild the library (make REAL=double).
 */
#define ARREST_ABI_CAT_(a, b) a##b
#define ARREST_ABI_CAT(a, b) ARREST_ABI_CAT_(a, b)
#ifdef ARREST_USE_DOUBLE
#define ARREST_ABI_REAL_ real_double_and_
#else
#define ARREST_ABI_REAL_ real_float_and_
#endif
/** The configuration's symbol, e.g. arrest_abi_needs_libarrest_built_with_real_float_and_200_bins */
#define ARREST_ABI_SYMBOL                                                                       \
    ARREST_ABI_CAT(ARREST_ABI_CAT(ARREST_ABI_CAT(arrest_abi_needs_libarrest_built_with_,        \
                                                 ARREST_ABI_REAL_), ARREST_SWEEP_BINS), _bins)
/** Defined by the library (src/types.c) for the configuration it was built with. */
extern const int ARREST_ABI_SYMBOL;

#ifdef __cplusplus
}
#endif

#endif /* ARREST_TYPES_H */
