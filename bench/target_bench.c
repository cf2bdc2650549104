/*
 * On-target benchmark (QEMU mps2-an385, Cortex-M3, soft float): instructions per decision period
 * of the tracker (fast AoA path, weighted method) in its default configuration (motion
 * compensation of a timed sweep, floor codes, the gate, the following behaviour; Pragmatic and
 * Blended) and in the paper's (arrest_tracker_config_paper, Pragmatic), and of the floating-point
 * reference AoA, for a full 200-bin sweep and for sparse patterns where the weighted method needs
 * both correlations (mean cluster <= mean gap) or, with clusters longer than their gaps, the basic
 * curve alone from many clusters (the band path or the sample path, whichever costs less: the cost
 * is largest where the two meet, about 165 valid bins). A last case gives the compensation a
 * motion that moves samples (a Leader crossing at v_L^max, 2 m away), two cases have two samples
 * in every bin (each bin's mean then needs a division), and the last one follows a 25 dB power
 * drop through the gate's rejections and re-initialisation; the last spans the RSSI range (the
 * integer terms at their largest: an AoA cost that depended on the values would show; the tracker
 * may gate such a sweep, so its period is not required to be the compensated one). With `-icount
 * shift=0` SysTick advances one 25 MHz tick per 40 instructions, so tick counts times 40 are
 * instruction counts (deterministic). Also checks on every pattern that the fast and the reference
 * estimates are the same, and that the default periods measured are the compensated ones.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "arrest/arrest.h"

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

/* BENCH_PROFILE=k builds the profile image of case k (bench/target_profile.sh): only its
 * default Blended period, with tic and toc out of line so that an instruction trace finds them */
#ifdef BENCH_PROFILE
#define BENCH_MARK __attribute__((noinline))
#else
#define BENCH_MARK
#endif

static uint32_t t0;
static BENCH_MARK void tic(void)
{
    t0 = SYST_CVR;
}
static BENCH_MARK unsigned long toc(void)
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

/* samples per kept bin: 1, or 2 (two beacons heard per step: every bin's mean is a division) */
static int reps = 1;
/* dB taken off every sample (the Leader's power drops: a distance jump) */
static int weaker = 0;
/* samples across the whole RSSI range: every kept bin near the floor, one near saturation (the
 * integer path's terms at their largest) */
static int wide = 0;

static void make_sweep(arrest_sweep_t *s, const arrest_pattern_t *p, double beta, int on, int off)
{
    uint32_t k;
    int r;
    arrest_sweep_init(s);
    for (k = 0; k < ARREST_SWEEP_BINS; k++) {
        arrest_real_t g = arrest_pattern_gain(p, (arrest_real_t)beta - arrest_sweep_bin_angle(k));
        for (r = 0; r < reps; r++) {
            int32_t v = (int32_t)floorf((float)g + 0.5f) - 55 - weaker + noise();
            if (wide) {
                v = k == 40u ? ARREST_RSSI_MAX_DBM - 1 : ARREST_RSSI_MIN_DBM + 3 + noise();
            }
            if (kept(k, on, off)) {
                arrest_sweep_add_bin(s, (uint16_t)k, (int16_t)v);
            }
        }
    }
}

static arrest_pattern_t pat;
static arrest_tracker_t trk;
static arrest_sweep_t sw;

/* One measured steady-state period: a first period initialises the state (the Leader at 33.3 deg),
 * the second, measured, sees it at 35.1 deg. timed: the sweep was taken over the last period
 * while the robots moved (arrest_tracker_step_timed). kind 1: the state is then given a Leader
 * 2 m away crossing at v_L^max, so that the compensation moves samples; kind 2: the Leader's power
 * drops by 25 dB from the second period on (a distance jump: the gate rejects, re-initialises,
 * then the filter follows at the new distance), JUMP_PERIODS periods measured, the largest
 * returned and every period's flags in *seen. The sweep is left as the tracker rewrote it. */
#define JUMP_PERIODS 8
static unsigned long period(const arrest_tracker_config_t *cfg, int on, int off, int timed,
                            int kind, arrest_tracker_result_t *res, uint32_t *seen)
{
    arrest_sweep_timing_t tm;
    unsigned long t;
    unsigned long worst = 0;
    int n;
    arrest_tracker_init(&trk, cfg, &pat);
    make_sweep(&sw, &pat, 33.3, on, off);
    arrest_tracker_step(&trk, &sw, ARREST_R(0.0), 0, res);
    if (kind == 1) {
        trk.d_post_prev = ARREST_R(2.0);
        trk.vl_xy[0] = ARREST_R(0.0);
        trk.vl_xy[1] = cfg->v_l_max_mps;
    }
    *seen = 0;
    weaker = kind == 2 ? 25 : 0;
    arrest_motion_timing_revolution(&tm, cfg->dt_s, ARREST_R(0.0), 0, 1);
    for (n = 0; n < (kind == 2 ? JUMP_PERIODS : 1); n++) {
        make_sweep(&sw, &pat, 35.1, on, off);
        tic();
        if (timed) {
            arrest_tracker_step_timed(&trk, &sw, &tm, res->v_f_cmd_mps, 0, res);
        } else {
            arrest_tracker_step(&trk, &sw, res->v_f_cmd_mps, 0, res);
        }
        t = toc();
        worst = t > worst ? t : worst;
        *seen |= res->flags;
    }
    weaker = 0;
    return worst;
}

static const struct {
    const char *name;
    int on, off, reps, kind;
} cases[] = {
    { "full 200-bin sweep", 200, 0, 1, 0 },
    { "sparse: 7 on / 15 off (bursty, ~30 deg gaps)", 7, 15, 1, 0 },
    { "sparse: 4 on / 6 off", 4, 6, 1, 0 },
    { "sparse: 2 on / 3 off", 2, 3, 1, 0 },
    { "sparse: 1 on / 1 off (100 clusters)", 1, 1, 1, 0 },
    { "sparse: 3 on / 1 off (clusters longer than gaps)", 3, 1, 1, 0 },
    { "sparse: 2 on / 1 off", 2, 1, 1, 0 },
    { "sparse: 5 on / 2 off", 5, 2, 1, 0 },
    { "sparse: 9 on / 2 off", 9, 2, 1, 0 },
    { "sparse: 9 on / 2 off, 3 samples per bin", 9, 2, 3, 0 },
    { "sparse: 12 on / 1 off", 12, 1, 1, 0 },
    { "sparse: 12 on / 1 off, 3 samples per bin", 12, 1, 3, 0 },
    { "sparse: 12 on / 1 off, 2 samples per bin", 12, 1, 2, 0 },
    { "sparse: 14 on / 1 off", 14, 1, 1, 0 },
    { "sparse: 20 on / 3 off", 20, 3, 1, 0 },
    { "sparse: 40 on / 2 off", 40, 2, 1, 0 },
    { "sparse: cluster lengths 1..13 + 9 (worst case)", 0, 0, 1, 0 },
    { "worst case, compensation moving samples", 0, 0, 1, 1 },
    { "full sweep, 2 samples per bin", 200, 0, 2, 0 },
    { "worst case, 2 samples per bin", 0, 0, 2, 0 },
    { "worst, 2 a bin, 25 dB drop (largest of 8)", 0, 0, 2, 2 },
    { "worst, 2 a bin, samples across the RSSI range", 0, 0, 2, 3 },
    { "worst case, 3 samples per bin", 0, 0, 3, 0 },
    { "worst, 3 a bin, 25 dB drop (largest of 8)", 0, 0, 3, 2 },
    { "worst case, 4 samples per bin", 0, 0, 4, 0 },
    { "worst case, 8 samples per bin", 0, 0, 8, 0 },
    { "worst case, 5 samples per bin", 0, 0, 5, 0 },
    { "worst case, 7 samples per bin", 0, 0, 7, 0 },
    { "worst case, 15 samples per bin", 0, 0, 15, 0 },
    { "worst case, 65 samples per bin", 0, 0, 65, 0 },
    { "worst case, 255 samples per bin", 0, 0, 255, 0 },
    { "sparse: 4 on / 3 off, 3 samples per bin", 4, 3, 3, 0 },
    { "sparse: 19 on / 17 off, 3 samples per bin", 19, 17, 3, 0 },
    { "sparse: 8 on / 5 off, 3 samples per bin", 8, 5, 3, 0 },
};

#ifdef BENCH_PROFILE
int main(void)
{
    arrest_tracker_config_t blended;
    arrest_tracker_result_t res;
    uint32_t seen;
    unsigned long t;
    SYST_RVR = 0x00FFFFFFu;
    SYST_CVR = 0;
    SYST_CSR = 5u;
    arrest_pattern_model(&pat);
    arrest_tracker_config_default(&blended, ARREST_STRATEGY_BLENDED);
    reps = cases[BENCH_PROFILE].reps;
    wide = cases[BENCH_PROFILE].kind == 3;
    lcg = 12345u;
    t = period(&blended, cases[BENCH_PROFILE].on, cases[BENCH_PROFILE].off, 1,
               cases[BENCH_PROFILE].kind, &res, &seen);
    printf("bench-target-profile: %s, default Blended: %lu instructions\n",
           cases[BENCH_PROFILE].name, t);
    return 0;
}
#else
int main(void)
{
    arrest_tracker_config_t cfg;
    arrest_tracker_config_t blended;
    arrest_tracker_config_t paper;
    unsigned i;
    int mismatches = 0;
    unsigned long worst = 0;
    unsigned long worst_paper = 0;
    SYST_RVR = 0x00FFFFFFu;
    SYST_CVR = 0;
    SYST_CSR = 5u;
    arrest_pattern_model(&pat);
    arrest_tracker_config_default(&cfg, ARREST_STRATEGY_PRAGMATIC);
    arrest_tracker_config_default(&blended, ARREST_STRATEGY_BLENDED);
    arrest_tracker_config_paper(&paper, ARREST_STRATEGY_PRAGMATIC);
    printf("bench-target: Cortex-M3 (QEMU mps2-an385, -icount), %s arrest_real_t, %d bins, gains %s\n",
           ARREST_REAL_IS_DOUBLE ? "double" : "float", ARREST_SWEEP_BINS, arrest_gains_builtin_design());
    printf("bench-target: period = one arrest_tracker_step; default = Pragmatic and Blended, timed "
           "sweep (compensated, gated, following); paper = arrest_tracker_config_paper\n");
    for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
        arrest_tracker_result_t res;
        arrest_aoa_result_t fast;
        arrest_aoa_result_t ref;
        arrest_aoa_config_t acfg = ARREST_AOA_CONFIG_INIT;
        unsigned long t_period, t_blend, t_paper, t_fast, t_ref;
        int kind = cases[i].kind;
        uint16_t moved;
        uint32_t seen;
        uint32_t seen_b;
        reps = cases[i].reps;
        wide = kind == 3;
        lcg = 12345u; /* every configuration sees the same sweeps */
        t_paper = period(&paper, cases[i].on, cases[i].off, 0, kind, &res, &seen);
        lcg = 12345u;
        t_blend = period(&blended, cases[i].on, cases[i].off, 1, kind, &res, &seen_b);
        if ((res.flags & ARREST_TRK_COMPENSATED) == 0 && kind != 3) {
            mismatches++; /* the measured period must be the compensated one */
        }
        lcg = 12345u;
        t_period = period(&cfg, cases[i].on, cases[i].off, 1, kind, &res, &seen);
        if (((res.flags & ARREST_TRK_COMPENSATED) == 0 && kind != 3) ||
            (kind == 2 && ((seen | seen_b) & (ARREST_TRK_GATED | ARREST_TRK_REINIT)) !=
                              (ARREST_TRK_GATED | ARREST_TRK_REINIT))) {
            mismatches++; /* the jump must have been gated and re-initialised */
        }
        moved = res.n_moved;
        /* the AoA timings: on the sweep the default tracker estimated from (rewritten) */
        worst = t_period > worst ? t_period : worst;
        worst = t_blend > worst ? t_blend : worst;
        worst_paper = t_paper > worst_paper ? t_paper : worst_paper;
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
        printf("bench-target: %-46s valid %3u clusters %3u blend %.2f moved %3u | period %7lu"
               " Blended %7lu paper %7lu | AoA fast %7lu | AoA reference %8lu | ratio %5.1fx |"
               " same estimate: %s\n",
               cases[i].name, (unsigned)fast.n_valid, (unsigned)fast.n_clusters, (double)fast.blend,
               (unsigned)moved, t_period, t_blend, t_paper, t_fast, t_ref,
               (double)t_ref / (double)t_fast, fast.aoa_deg == ref.aoa_deg ? "yes" : "NO");
    }
    printf("bench-target: instructions; target <= 250000 per period (about 2.6 ms at 96 MHz): %s "
           "(largest: default %lu, paper %lu)\n", worst <= 250000ul ? "met" : "NOT met", worst,
           worst_paper);
    printf("bench-target: second-round target <= 200000: %s\n",
           worst <= 200000ul ? "met" : "NOT met");
    return mismatches;
}
#endif
