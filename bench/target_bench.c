/*
 * On-target benchmark (QEMU mps2-an385, Cortex-M3, soft float): instructions per decision period
 * of the tracker (fast AoA path, weighted method, Pragmatic) and of the floating-point reference
 * AoA, for a full 200-bin sweep and for sparse patterns where the weighted method needs both
 * correlations (mean cluster <= mean gap). With `-icount shift=0` SysTick advances one 25 MHz tick
 * per 40 instructions, so tick counts times 40 are instruction counts (deterministic).
 * Also checks on every pattern that the fast and the reference estimates are the same.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "arrest/arrest.h"

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

static uint32_t t0;
static void tic(void)
{
    t0 = SYST_CVR;
}
static unsigned long toc(void)
{
    return (unsigned long)((t0 - SYST_CVR) & 0x00FFFFFFu) * 40ul;
}

static uint32_t lcg = 12345u;
static int32_t noise(void)
{
    lcg = lcg * 1664525u + 1013904223u;
    return (int32_t)((lcg >> 16) % 5u) - 2; /* -2..2 dB */
}

/* Which bins a pattern keeps: on > 0: runs of `on` valid bins and `off` missing ones; on == 0:
 * clusters of every length 1, 2, ..., 13 and one of 9 (100 valid samples in 14 clusters, 13
 * distinct lengths), each followed by a gap of about 7 bins: the most expensive pattern for the
 * sample path (the most valid samples, 100, for which eq. (11) needs both curves, and the most
 * groups of equal cluster length that 100 samples allow). */
static int kept(uint32_t k, int on, int off)
{
    static const int lens[14] = { 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 9 };
    uint32_t pos = 0;
    int c;
    if (on > 0) {
        return off == 0 || (int)(k % (uint32_t)(on + off)) < on;
    }
    for (c = 0; c < 14; c++) {
        uint32_t gap = (c < 2) ? 8u : 7u; /* 2 * 8 + 12 * 7 = 100 missing bins */
        if (k < pos + (uint32_t)lens[c]) {
            return k >= pos;
        }
        pos += (uint32_t)lens[c] + gap;
    }
    return 0;
}

static void make_sweep(arrest_sweep_t *s, const arrest_pattern_t *p, double beta, int on, int off)
{
    uint32_t k;
    arrest_sweep_init(s);
    for (k = 0; k < ARREST_SWEEP_BINS; k++) {
        arrest_real_t g = arrest_pattern_gain(p, (arrest_real_t)beta - arrest_sweep_bin_angle(k));
        int32_t v = (int32_t)floorf((float)g + 0.5f) - 55 + noise();
        if (!kept(k, on, off)) {
            continue;
        }
        arrest_sweep_add_bin(s, (uint16_t)k, (int16_t)v);
    }
}

static arrest_pattern_t pat;
static arrest_tracker_t trk;
static arrest_sweep_t sw;

int main(void)
{
    static const struct {
        const char *name;
        int on, off;
    } cases[] = {
        { "full 200-bin sweep", 200, 0 },
        { "sparse: 7 on / 15 off (bursty, ~30 deg gaps)", 7, 15 },
        { "sparse: 4 on / 6 off", 4, 6 },
        { "sparse: 2 on / 3 off", 2, 3 },
        { "sparse: 1 on / 1 off (100 clusters)", 1, 1 },
        { "sparse: cluster lengths 1..13 + 9 (worst case)", 0, 0 },
    };
    arrest_tracker_config_t cfg;
    unsigned i;
    int mismatches = 0;
    unsigned long worst = 0;
    SYST_RVR = 0x00FFFFFFu;
    SYST_CVR = 0;
    SYST_CSR = 5u;
    arrest_pattern_model(&pat);
    arrest_tracker_config_default(&cfg, ARREST_STRATEGY_PRAGMATIC);
    cfg.pathloss.p_ref_dbm = ARREST_R(-40.0);
    cfg.pathloss.eta = ARREST_R(2.0);
    printf("bench-target: Cortex-M3 (QEMU mps2-an385, -icount), %s arrest_real_t, %d bins, gains %s\n",
           ARREST_REAL_IS_DOUBLE ? "double" : "float", ARREST_SWEEP_BINS, arrest_gains_builtin_design());
    for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
        arrest_tracker_result_t res;
        arrest_sweep_timing_t tm;
        arrest_aoa_result_t fast;
        arrest_aoa_result_t ref;
        arrest_aoa_config_t acfg = ARREST_AOA_CONFIG_INIT;
        unsigned long t_period, t_fast, t_ref;
        arrest_tracker_init(&trk, &cfg, &pat);
        make_sweep(&sw, &pat, 33.3, cases[i].on, cases[i].off);
        /* a first period initialises the state; the second is the measured steady-state one */
        arrest_tracker_step(&trk, &sw, ARREST_R(0.0), 0, &res);
        make_sweep(&sw, &pat, 35.1, cases[i].on, cases[i].off);
        /* the default tracker on a sweep taken over the last period while the TrackBot drove:
         * floor codes, motion compensation (the rewrite), the gate, the Leader's velocity */
        arrest_motion_timing_revolution(&tm, cfg.dt_s, ARREST_R(0.0), 0, 1);
        tic();
        arrest_tracker_step_timed(&trk, &sw, &tm, res.v_f_cmd_mps, 0, &res);
        t_period = toc();
        if ((res.flags & ARREST_TRK_COMPENSATED) == 0) {
            mismatches++; /* the measured period must be the compensated one */
        }
        make_sweep(&sw, &pat, 35.1, cases[i].on, cases[i].off); /* the AoA timings: as measured */
        worst = t_period > worst ? t_period : worst;
        tic();
        arrest_aoa_estimate_ws(&sw, &pat, &acfg, &trk.aoa_work, &fast);
        t_fast = toc();
        tic();
        arrest_aoa_estimate_ref(&sw, &pat, &acfg, &ref);
        t_ref = toc();
        if (fast.aoa_deg != ref.aoa_deg || fast.basic_deg != ref.basic_deg ||
            fast.cluster_deg != ref.cluster_deg) {
            mismatches++;
        }
        printf("bench-target: %-46s valid %3u clusters %3u blend %.2f | period %8lu | AoA fast %8lu"
               " | AoA reference %9lu | ratio %5.1fx | same estimate: %s\n",
               cases[i].name, (unsigned)fast.n_valid, (unsigned)fast.n_clusters, (double)fast.blend,
               t_period, t_fast, t_ref, (double)t_ref / (double)t_fast,
               fast.aoa_deg == ref.aoa_deg ? "yes" : "NO");
    }
    printf("bench-target: instructions; target <= 250000 per period (about 2.6 ms at 96 MHz): %s "
           "(largest %lu)\n", worst <= 250000ul ? "met" : "NOT met", worst);
    return mismatches;
}
