/*
 * Shared helpers of the unit tests: cmocka includes, a test-side random generator (independent of
 * the library's), synthetic sweeps from a pattern, and a tiny closed-loop world.
 * Header-only; every function is static.
 */
#ifndef ARREST_TESTUTIL_H
#define ARREST_TESTUTIL_H

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "arrest/arrest.h"

#define N ARREST_SWEEP_BINS
#define STEP ARREST_SWEEP_STEP_DEG

/* Tolerance for comparing reals computed by the library: tighter in double builds. */
#if ARREST_REAL_IS_DOUBLE
#define TOL_REL 1e-12
#else
#define TOL_REL 1e-5
#endif

#define assert_near(a, b, tol)                                                                    \
    do {                                                                                          \
        double a_ = (double)(a), b_ = (double)(b), t_ = (double)(tol);                            \
        if (!(fabs(a_ - b_) <= t_)) {                                                             \
            fail_msg("%s = %.12g, expected %s = %.12g within %.3g", #a, a_, #b, b_, t_);          \
        }                                                                                         \
    } while (0)

/* Test-side generator (splitmix64), so that tests do not depend on the library's rng. */
typedef struct {
    uint64_t s;
} trng_t;

static inline uint64_t trng_next(trng_t *r)
{
    uint64_t z = (r->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static inline double trng_uniform(trng_t *r)
{
    return (double)(trng_next(r) >> 11) * (1.0 / 9007199254740992.0);
}

static inline double trng_normal(trng_t *r)
{
    double u1 = trng_uniform(r);
    double u2 = trng_uniform(r);
    if (u1 < 1e-300) {
        u1 = 1e-300;
    }
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

static inline double wrap180(double a)
{
    a = fmod(a + 180.0, 360.0);
    if (a < 0) {
        a += 360.0;
    }
    return a - 180.0;
}

static inline double angdiff(double a, double b)
{
    return fabs(wrap180(a - b));
}

/* An asymmetric test pattern with integer dB values: a triangular main lobe falling 1 dB per bin
 * (so that every shift changes the match by at least 1 dB, even after integer RSSI rounding),
 * a shoulder on the counter-clockwise side only, and a flat back at -25 dB. An estimator with the
 * wrong sign of the shift mirrors the shoulder and misses. */
static inline void test_pattern_asym(arrest_pattern_t *p)
{
    arrest_real_t g[N];
    int32_t j;
    for (j = 0; j < N; j++) {
        int32_t off = j - N / 2; /* bins from boresight, CCW positive */
        int32_t v = -(off < 0 ? -off : off);
        if (off >= 12 && off <= 30) {
            v += 6;
        }
        if (v < -25) {
            v = -25;
        }
        g[j] = (arrest_real_t)v;
    }
    assert_int_equal(arrest_pattern_set(p, g, N), ARREST_OK);
}

/* Expected RSSI at antenna orientation phi for a Leader at bearing beta, power p0 at boresight. */
static inline double synth_rssi(const arrest_pattern_t *p, double p0, double beta, double phi)
{
    return p0 + (double)arrest_pattern_gain(p, (arrest_real_t)(beta - phi));
}

/* A sweep of a Leader at bearing beta: every bin whose keep[] is nonzero (keep NULL: all),
 * RSSI = round(p0 + g(beta - phi) + sigma * noise), clipped to the library's RSSI range. */
static inline void synth_sweep(arrest_sweep_t *s, const arrest_pattern_t *p, double p0, double beta,
                        double sigma, const uint8_t *keep, trng_t *r)
{
    uint32_t k;
    arrest_sweep_init(s);
    for (k = 0; k < N; k++) {
        double v;
        if (keep != NULL && !keep[k]) {
            continue;
        }
        v = synth_rssi(p, p0, beta, (double)arrest_sweep_bin_angle(k));
        if (sigma > 0 && r != NULL) {
            v += sigma * trng_normal(r);
        }
        v = floor(v + 0.5);
        if (v < ARREST_RSSI_MIN_DBM) {
            v = ARREST_RSSI_MIN_DBM;
        }
        if (v > ARREST_RSSI_MAX_DBM) {
            v = ARREST_RSSI_MAX_DBM;
        }
        assert_int_equal(arrest_sweep_add_bin(s, (uint16_t)k, (int16_t)v), ARREST_OK);
    }
}

/* Bursty loss mask: alternate kept clusters and lost gaps with the given mean lengths (bins),
 * lengths uniform in [1, 2*mean-1], random phase. */
static inline void burst_mask(uint8_t *keep, double mean_cluster, double mean_gap, trng_t *r)
{
    uint32_t k = (uint32_t)(trng_uniform(r) * N);
    uint32_t done = 0;
    int on = trng_uniform(r) < 0.5;
    while (done < N) {
        double m = on ? mean_cluster : mean_gap;
        uint32_t len = 1u + (uint32_t)(trng_uniform(r) * (2.0 * m - 1.0));
        uint32_t i;
        for (i = 0; i < len && done < N; i++, done++) {
            keep[(k + i) % N] = (uint8_t)on;
        }
        k = (k + len) % N;
        on = !on;
    }
}

/* A closed-loop world in R_G: the TrackBot pose and the Leader position. */
typedef struct {
    arrest_pose_t bot;
    double lx, ly;
} world_t;

static inline void world_relative(const world_t *w, double *d, double *bearing_deg)
{
    arrest_real_t xr, yr, dd, th;
    arrest_frame_to_local(&w->bot, (arrest_real_t)w->lx, (arrest_real_t)w->ly, &xr, &yr);
    arrest_frame_polar(xr, yr, &dd, &th);
    *d = (double)dd;
    *bearing_deg = (double)th * 180.0 / 3.14159265358979323846;
}

/* PRICE of the emulation: turn, then drive forward for dt. */
static inline void world_move_bot(world_t *w, const arrest_tracker_result_t *res)
{
    double th = (double)w->bot.theta_rot + (double)res->turn_deg * 3.14159265358979323846 / 180.0;
    double s = (double)res->v_f_cmd_mps * (double)res->duration_s;
    w->bot.theta_rot = (arrest_real_t)th;
    w->bot.x = (arrest_real_t)((double)w->bot.x + s * cos(th));
    w->bot.y = (arrest_real_t)((double)w->bot.y + s * sin(th));
}

#endif /* ARREST_TESTUTIL_H */
