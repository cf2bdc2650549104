/*
 * bench_host: estimator throughput on this machine, computation only (sweeps already in memory).
 * For each workload: the median of RUNS timed runs of the fast path and of the floating-point
 * reference, sweeps per second, and their ratio measured in the same run.
 * Usage: bench_host [RUNS]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "arrest/arrest.h"

#define NSW 512

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmpd(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static uint64_t rs = 0x9E3779B97F4A7C15ull;
static double urand(void)
{
    rs ^= rs << 13;
    rs ^= rs >> 7;
    rs ^= rs << 17;
    return (double)(rs >> 11) * (1.0 / 9007199254740992.0);
}

/* workloads: full 200-bin sweeps; bursty sparse sweeps with clusters smaller than gaps */
static void make_sweeps(arrest_sweep_t *sw, const arrest_pattern_t *p, int sparse)
{
    int i;
    uint32_t k;
    for (i = 0; i < NSW; i++) {
        double beta = -180.0 + 360.0 * urand();
        int on = 1;
        int left = 1 + (int)(urand() * 12);
        arrest_sweep_init(&sw[i]);
        for (k = 0; k < ARREST_SWEEP_BINS; k++) {
            double v = -55.0 + (double)arrest_pattern_gain(p, (arrest_real_t)(beta - (double)arrest_sweep_bin_angle(k)));
            v += 2.0 * (urand() + urand() + urand() - 1.5);
            if (sparse) {
                if (--left == 0) {
                    on = !on;
                    left = on ? 1 + (int)(urand() * 12) : 1 + (int)(urand() * 24);
                }
                if (!on) {
                    continue;
                }
            }
            arrest_sweep_add_bin(&sw[i], (uint16_t)k, (int16_t)floor(v + 0.5));
        }
    }
}

typedef arrest_err_t (*est_fn)(const arrest_sweep_t *, const arrest_pattern_t *, const arrest_aoa_config_t *,
                               arrest_aoa_result_t *);

static arrest_aoa_work_t work;
static arrest_err_t fast(const arrest_sweep_t *s, const arrest_pattern_t *p, const arrest_aoa_config_t *c,
                         arrest_aoa_result_t *r)
{
    return arrest_aoa_estimate_ws(s, p, c, &work, r);
}

static double run(est_fn f, const arrest_sweep_t *sw, const arrest_pattern_t *p, int reps, double *sink)
{
    arrest_aoa_config_t cfg = ARREST_AOA_CONFIG_INIT;
    arrest_aoa_result_t res;
    double t0 = now();
    int r, i;
    for (r = 0; r < reps; r++) {
        for (i = 0; i < NSW; i++) {
            f(&sw[i], p, &cfg, &res);
            *sink += (double)res.aoa_deg;
        }
    }
    return (double)(reps * NSW) / (now() - t0);
}

int main(int argc, char **argv)
{
    static arrest_sweep_t sw[NSW];
    arrest_pattern_t p;
    int runs = argc > 1 ? atoi(argv[1]) : 5;
    int w;
    double sink = 0;
    arrest_pattern_model(&p);
    printf("bench_host: %s arrest_real_t, %d bins, %d runs each, median sweeps/s (weighted method)\n",
           ARREST_REAL_IS_DOUBLE ? "double" : "float", ARREST_SWEEP_BINS, runs);
    for (w = 0; w < 2; w++) {
        double f[32], r[32];
        int i;
        make_sweeps(sw, &p, w);
        for (i = 0; i < runs && i < 32; i++) {
            f[i] = run(fast, sw, &p, 20, &sink);
            r[i] = run(arrest_aoa_estimate_ref, sw, &p, 2, &sink);
        }
        qsort(f, (size_t)i, sizeof(double), cmpd);
        qsort(r, (size_t)i, sizeof(double), cmpd);
        printf("  %-28s fast %10.0f sweeps/s   reference %9.0f sweeps/s   ratio %.1fx   target >= 300000: %s\n",
               w ? "sparse (clusters < gaps)" : "full 200-bin", f[i / 2], r[i / 2], f[i / 2] / r[i / 2],
               f[i / 2] >= 300000.0 ? "met" : "NOT met");
    }
    return sink == 12345.678 ? 1 : 0;
}
