/*
 * xoshiro256** and splitmix64, after the public-domain reference code of Blackman and Vigna
 * (https://prng.di.unimi.it/).
 */
#include "synth_rng.h"

#include <math.h>

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += UINT64_C(0x9E3779B97F4A7C15));
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    return z ^ (z >> 31);
}

static uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

void synth_rng_seed(synth_rng_t *r, uint64_t seed, uint64_t stream)
{
    /* the stream number is hashed on its own first, so that (seed, stream) and
     * (seed + 1, stream - 1) do not share a state */
    uint64_t h = stream;
    uint64_t x = seed ^ splitmix64(&h);
    int i;
    for (i = 0; i < 4; i++) {
        r->s[i] = splitmix64(&x);
    }
    if ((r->s[0] | r->s[1] | r->s[2] | r->s[3]) == 0) {
        r->s[0] = UINT64_C(1); /* the one forbidden state; splitmix64 practically never gives it */
    }
}

uint64_t synth_rng_next(synth_rng_t *r)
{
    uint64_t *s = r->s;
    uint64_t result = rotl(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

double synth_rng_uniform(synth_rng_t *r)
{
    return (double)(synth_rng_next(r) >> 11) * (1.0 / 9007199254740992.0);
}

double synth_rng_normal(synth_rng_t *r)
{
    double u;
    double v;
    double s;
    do {
        u = 2.0 * synth_rng_uniform(r) - 1.0;
        v = 2.0 * synth_rng_uniform(r) - 1.0;
        s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    return u * sqrt(-2.0 * log(s) / s);
}
