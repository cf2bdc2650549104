/*
 * xorshift32 generator.
 */
#include "arrest/rng.h"

void arrest_rng_seed(arrest_rng_t *rng, uint32_t seed)
{
    /* one splitmix32-style scramble, so that nearby seeds give unrelated streams; xorshift's state
     * must never be 0 */
    uint32_t z = seed + 0x9E3779B9u;
    z = (z ^ (z >> 16)) * 0x85EBCA6Bu;
    z = (z ^ (z >> 13)) * 0xC2B2AE35u;
    z ^= z >> 16;
    if (rng != NULL) {
        rng->s = (z != 0u) ? z : 0x6D2B79F5u;
    }
}

uint32_t arrest_rng_next(arrest_rng_t *rng)
{
    uint32_t x;
    if (rng == NULL) {
        return 0u;
    }
    x = rng->s;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    rng->s = x;
    return x;
}

arrest_real_t arrest_rng_uniform(arrest_rng_t *rng)
{
    return (arrest_real_t)(arrest_rng_next(rng) >> 8) * ARREST_R(1.0 / 16777216.0);
}
