/*
 * What the angle-of-arrival files (aoa.c, aoa_ref.c, aoa_fast.c, aoa_sse2.c, aoa_avx2.c) share:
 * sizes, the summary of a cost curve, the online tracker of a curve, the helpers every
 * implementation uses and the SIMD kernels' entry points. Private to src/cane/.
 *
 * Layer: CANE (uses core).
 */
#ifndef ARREST_CANE_AOA_PRIV_H
#define ARREST_CANE_AOA_PRIV_H

#include "arrest/aoa.h"
#include "aoa_simd.h"

#define N ARREST_SWEEP_BINS
#define NC (ARREST_SWEEP_BINS / 2)
/* distinct cluster lengths of one sweep: the sample path runs on sweeps with gaps, where every
 * cluster is followed by at least one missing bin, so NCLS lengths need 1 + 2 + ... + NCLS bins
 * and NCLS gaps, NCLS (NCLS + 3) / 2 bins in all (a sweep without gaps is one cluster) */
#if ARREST_SWEEP_BINS < 209
#define NCLS 18
#elif ARREST_SWEEP_BINS < 560
#define NCLS 32
#else
#error "NCLS in aoa_priv.h must grow with ARREST_SWEEP_BINS"
#endif

/* The SSE2 kernels (aoa_sse2.c) exist where SSE2 does and the bins come in blocks of 8. */
#if defined(__SSE2__) && !defined(ARREST_NO_SIMD) && ARREST_SWEEP_BINS % 8 == 0
#define AOA_SSE2 1
#else
#define AOA_SSE2 0
#endif

/* A cost curve's minimum, angle and quality figures. */
typedef struct {
    uint32_t best;
    arrest_real_t angle_deg;
    arrest_real_t cmin;
    arrest_real_t cmean;
    arrest_real_t contrast;
    arrest_real_t margin;
} curve_summary_t;

/* One cost curve followed online: exact argmin, sum, and the minimum's two neighbours (for the
 * parabolic refinement), without storing the curve. */
typedef struct {
    int64_t best;
    int64_t left;
    int64_t right;
    int64_t first;
    int64_t prev;
    int64_t sum;
    uint32_t arg;
    uint32_t sum_shift; /* the sum adds c >> sum_shift, so that N costs <= bound cannot overflow */
    int want_right;
} track_t;

/* Preconditions shared by the cost curve and the estimate. */
arrest_err_t arrest_aoa_check_sweep(const arrest_sweep_t *sweep, arrest_real_t *max_dbm);

/* A curve's contrast, margin and (refined) angle (aoa.c). */
void arrest_aoa_figures(curve_summary_t *s, uint32_t best, arrest_real_t cmin, arrest_real_t cmean,
                        int have_runner, arrest_real_t runner, int refine, arrest_real_t cm,
                        arrest_real_t cp);

/* The estimators' common start: res cleared, NULL arguments refused, the default configuration. */
arrest_err_t arrest_aoa_begin(arrest_aoa_result_t *res, const arrest_sweep_t *sweep,
                              const arrest_pattern_t *pattern, const arrest_aoa_config_t **cfg);

/* 1 when the method and the metric are known. */
int arrest_aoa_cfg_valid(const arrest_aoa_config_t *cfg);

/* eq. (11): the method's angle and figures from the two curves' summaries; a = lambda_a / mu_a. */
void arrest_aoa_finish(arrest_aoa_result_t *res, const arrest_aoa_config_t *cfg, int need1,
                       int need2, arrest_real_t a, const curve_summary_t *s1,
                       const curve_summary_t *s2);

#if ARREST_AOA_X86
/* The implementation in effect: the one asked for (arrest_aoa_simd), or the best the processor
 * has. */
arrest_simd_t arrest_aoa_simd_level(void);
#define AOA_LEVEL() arrest_aoa_simd_level()
/* a sweep without gaps whose bins have one sample each: the means with AVX2 */
#define AOA_MEANS_FAST(sw, q, lo, hi)                       \
    (arrest_aoa_simd_level() >= ARREST_SIMD_AVX2 &&        \
     arrest_aoa_means_avx2((sw)->sum, (sw)->count, q, lo, hi))
/* a sweep with gaps whose valid bins have one sample each: the means and clusters with AVX2 */
#define AOA_CLUSTERS_FAST(sw, q, lo, hi, st, ln, n)                         \
    (arrest_aoa_simd_level() >= ARREST_SIMD_AVX2 &&                         \
     arrest_aoa_clusters_avx2((sw)->sum, (sw)->count, q, lo, hi, st, ln, n))
#else
#define AOA_MEANS_FAST(sw, q, lo, hi) 0
#define AOA_CLUSTERS_FAST(sw, q, lo, hi, st, ln, n) 0
#define AOA_LEVEL() ARREST_SIMD_SSE2 /* SSE2 without the GNU built-ins: compiled in, always taken */
#endif

#if AOA_SSE2
/* A stored curve a[0..N-1] tracked as track_add() would, and unless curve is NULL
 * curve[b] = a[b] >> shift (aoa_sse2.c; AVX2 where in effect). */
void arrest_aoa_track_stored(track_t *t, const uint64_t *a, uint32_t shift, uint32_t *curve);

/* The sample correlation for every bearing at once (aoa_sse2.c): c1 += the lanes,
 * c2 += w[m] * the lanes (w NULL: c2 stays 0); c1, c2 16-byte aligned, N costs each. */
void arrest_aoa_costs_all_sse2(const int16_t *gq, const uint32_t *rec, const uint16_t *cnt,
                               const uint32_t *w, uint32_t ncls, uint32_t per, uint64_t *c1,
                               uint64_t *c2);
#endif

#endif
