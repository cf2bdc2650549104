/*
 * arrest-synth's random numbers: xoshiro256** (Blackman & Vigna 2018) seeded through splitmix64,
 * so that a seed gives the same stream on every machine and compiler. Integer arithmetic only,
 * except synth_rng_normal(), which needs log() and sqrt() (see its comment).
 *
 * Each physical process of the channel model draws from its own stream (synth_rng_seed's
 * `stream`), so that changing one process's parameters (e.g. the packet loss) leaves every other
 * process's draws, and hence the surviving samples, unchanged.
 */
#ifndef SYNTH_RNG_H
#define SYNTH_RNG_H

#include <stdint.h>

typedef struct {
    uint64_t s[4]; /**< xoshiro256** state, never all zero */
} synth_rng_t;

/** @brief Seed stream number `stream` of seed `seed`. Every (seed, stream) pair is distinct. */
void synth_rng_seed(synth_rng_t *r, uint64_t seed, uint64_t stream);

/** @brief Next 64 random bits. */
uint64_t synth_rng_next(synth_rng_t *r);

/** @brief Uniform in [0, 1): the top 53 bits, exact in double. */
double synth_rng_uniform(synth_rng_t *r);

/**
 * @brief Standard normal N(0, 1), Marsaglia's polar method (one value per call, the second of the
 *        pair is discarded so that each call's draws depend only on the stream).
 *
 * The only libm calls are log() and sqrt(); a last-ulp difference between two libms changes the
 * trace only if it moves a value across a rounding boundary of the printed output, which has
 * probability ~1e-13 per sample.
 */
double synth_rng_normal(synth_rng_t *r);

#endif /* SYNTH_RNG_H */
