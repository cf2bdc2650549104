/*
 * A small seedable random generator (xorshift32, Marsaglia 2003) for the library's own
 * randomised decisions (Multipath Angle Correction), so that runs are reproducible bit for bit.
 * sizeof(arrest_rng_t) = 4.
 *
 * Layer: core (uses libc/libm only).
 */
#ifndef ARREST_RNG_H
#define ARREST_RNG_H

#include <stdint.h>

#include "arrest/types.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    uint32_t s; /**< state, never 0 */
} arrest_rng_t;

/** @brief Seed the generator; every seed (0 included) gives a valid, distinct stream. */
void arrest_rng_seed(arrest_rng_t *rng, uint32_t seed);

/** @brief Next 32 random bits. */
uint32_t arrest_rng_next(arrest_rng_t *rng);

/** @brief Uniform real in [0, 1) (24 random bits, exact in float and double). */
arrest_real_t arrest_rng_uniform(arrest_rng_t *rng);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_RNG_H */
