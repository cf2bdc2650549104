/*
 * bench_host: estimator throughput on this machine, computation only (sweeps already in memory).
 * For each workload, RUNS timed runs, alternating: the floating-point reference, the fast path on
 * every implementation of its correlations this processor has (portable, SSE2, AVX2, ...), and,
 * when a peer command is given, the numpy batched-FFT estimator of the same method
 * (bench/aoa_numpy_peer.py) on the same sweeps. Prints medians of sweeps/s and the medians of the
 * per-run ratios, so that the ratios hold on a shared, noisy machine.
 * Usage: bench_host [RUNS [PEER_COMMAND SCRATCH_DIR]]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "arrest/arrest.h"

#define NSW 512
#define MAXRUNS 32
#define TARGET 500000.0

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

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof(double), cmpd);
    return (n % 2) ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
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

static arrest_aoa_work_t work;
static double ref_deg[NSW];

/* one timed run: sweeps/s; agree (if not NULL) counts estimates equal to the reference's */
static double run(int fast, const arrest_sweep_t *sw, const arrest_pattern_t *p, int reps,
                  int *agree, double *sink)
{
    arrest_aoa_config_t cfg = ARREST_AOA_CONFIG_INIT;
    arrest_aoa_result_t res;
    double t0 = now();
    double t1;
    int r, i;
    for (r = 0; r < reps; r++) {
        for (i = 0; i < NSW; i++) {
            if (fast) {
                arrest_aoa_estimate_ws(&sw[i], p, &cfg, &work, &res);
            } else {
                arrest_aoa_estimate_ref(&sw[i], p, &cfg, &res);
            }
            *sink += (double)res.aoa_deg;
            if (agree != NULL && r == 0 && (double)res.aoa_deg == ref_deg[i]) {
                (*agree)++;
            }
        }
    }
    t1 = now();
    return (double)(reps * NSW) / (t1 - t0);
}

/* the sweeps, the pattern and the reference's estimates for the numpy peer */
static int dump(const char *path, const arrest_sweep_t *sw, const arrest_pattern_t *p)
{
    int32_t hdr[2] = { ARREST_SWEEP_BINS, NSW };
    FILE *f = fopen(path, "wb");
    uint32_t k;
    int i;
    if (f == NULL) {
        return -1;
    }
    fwrite(hdr, sizeof(hdr), 1, f);
    for (k = 0; k < ARREST_SWEEP_BINS; k++) {
        double g = (double)p->g_db[k];
        fwrite(&g, sizeof(g), 1, f);
    }
    for (i = 0; i < NSW; i++) {
        for (k = 0; k < ARREST_SWEEP_BINS; k++) {
            double m = sw[i].count[k] ? (double)sw[i].sum[k] / (double)sw[i].count[k] : NAN;
            fwrite(&m, sizeof(m), 1, f);
        }
    }
    fwrite(ref_deg, sizeof(ref_deg), 1, f);
    return fclose(f) == 0 ? 0 : -1;
}

/* one timed run of the peer: sweeps/s (0 on failure), its agreement with the reference */
static double run_peer(const char *cmd, const char *file, int *agree)
{
    char line[4096];
    double rate = 0.0;
    int n = 0;
    FILE *f;
    snprintf(line, sizeof(line), "%s %s 20", cmd, file);
    f = popen(line, "r");
    if (f == NULL) {
        return 0.0;
    }
    if (fgets(line, sizeof(line), f) == NULL || sscanf(line, "%lf %d %d", &rate, agree, &n) != 3) {
        rate = 0.0;
    }
    return pclose(f) == 0 ? rate : 0.0;
}

static const char *const path_name[] = { "auto", "portable", "SSE2", "AVX2", "AVX-512" };

int main(int argc, char **argv)
{
    static arrest_sweep_t sw[NSW];
    arrest_pattern_t p;
    int runs = argc > 1 ? atoi(argv[1]) : 5;
    const char *peer = argc > 3 ? argv[2] : NULL;
    const char *dir = argc > 3 ? argv[3] : NULL;
    int level;
    int best = (int)arrest_aoa_simd(ARREST_SIMD_AUTO);
    int w;
    int fail = 0;
    double sink = 0;
    runs = runs < 1 ? 1 : (runs > MAXRUNS ? MAXRUNS : runs);
    arrest_pattern_model(&p);
    printf("bench_host: %s arrest_real_t, %d bins, %d runs each, weighted method, L2; medians of "
           "sweeps/s and of same-run ratios; path in use by default: %s\n",
           ARREST_REAL_IS_DOUBLE ? "double" : "float", ARREST_SWEEP_BINS, runs, path_name[best]);
    for (w = 0; w < 2; w++) {
        double ref[MAXRUNS], fast[5][MAXRUNS], ratio[5][MAXRUNS], np[MAXRUNS], npr[MAXRUNS];
        int agree[5] = { 0 };
        int np_agree = 0;
        int have_peer = peer != NULL;
        char file[4096];
        arrest_aoa_config_t cfg = ARREST_AOA_CONFIG_INIT;
        arrest_aoa_result_t res;
        int i;
        make_sweeps(sw, &p, w);
        for (i = 0; i < NSW; i++) {
            arrest_aoa_estimate_ref(&sw[i], &p, &cfg, &res);
            ref_deg[i] = (double)res.aoa_deg;
        }
        if (have_peer) {
            snprintf(file, sizeof(file), "%s/sweeps_%d.bin", dir, w);
            have_peer = dump(file, sw, &p) == 0;
        }
        for (i = 0; i < runs; i++) {
            ref[i] = run(0, sw, &p, 2, NULL, &sink);
            for (level = ARREST_SIMD_PORTABLE; level <= best; level++) {
                arrest_aoa_simd((arrest_simd_t)level);
                fast[level][i] = run(1, sw, &p, 20, i == 0 ? &agree[level] : NULL, &sink);
                ratio[level][i] = fast[level][i] / ref[i];
            }
            arrest_aoa_simd(ARREST_SIMD_AUTO);
            if (have_peer) {
                int a = 0;
                np[i] = run_peer(peer, file, &a);
                npr[i] = fast[best][i] / (np[i] > 0.0 ? np[i] : 1.0);
                np_agree = a;
                have_peer = np[i] > 0.0;
            }
        }
        printf("  %s: reference %.0f sweeps/s\n", w ? "sparse (clusters < gaps)" : "full 200-bin",
               median(ref, runs));
        for (level = ARREST_SIMD_PORTABLE; level <= best; level++) {
            double m = median(fast[level], runs);
            const char *verdict = m >= TARGET ? "  target >= 500000: met"
                                              : "  target >= 500000: NOT met";
            printf("    fast, %-9s %9.0f sweeps/s  %5.1fx the reference  same estimate %d of %d"
                   "%s\n",
                   path_name[level], m, median(ratio[level], runs), agree[level], NSW,
                   level == best ? verdict : "");
            fail |= agree[level] != NSW;
        }
        if (have_peer) {
            printf("    numpy batched-FFT peer (same method, float64) %.0f sweeps/s; same "
                   "estimate as the reference %d of %d; fast (%s) / peer %.1fx\n",
                   median(np, runs), np_agree, NSW, path_name[best], median(npr, runs));
        } else if (peer != NULL) {
            printf("    numpy peer: failed to run (%s)\n", peer);
        }
    }
    return fail || sink == 12345.678 ? 1 : 0;
}
