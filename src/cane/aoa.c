/*
 * Angle of arrival by pattern correlation: eq. (8) normalisation, eq. (9) basic, eq. (10)
 * clustering, eq. (11) weighted average (docs/model.md, "Angle of arrival"). This file holds what
 * every implementation shares (preconditions, a curve's quality figures, eq. (11)'s blend and the
 * result), the run-time choice of the host's SIMD level, and arrest_aoa_estimate(). The
 * implementations: aoa_ref.c (the floating-point reference, the yardstick), aoa_fast.c (the exact
 * integer path the tracker uses, portable C), aoa_sse2.c and aoa_avx2.c (its host SIMD kernels).
 */
#include "arrest/aoa.h"

#include <stddef.h>
#include <string.h>

#include "../core/mathx.h"
#include "aoa_priv.h"

/* Preconditions shared by the cost curve and the estimate. */
arrest_err_t arrest_aoa_check_sweep(const arrest_sweep_t *sweep, arrest_real_t *max_dbm)
{
    arrest_real_t lo;
    arrest_err_t err;
    if (sweep->n_valid == 0) {
        return ARREST_ERR_EMPTY;
    }
    if (sweep->n_valid < ARREST_AOA_MIN_VALID) {
        return ARREST_ERR_TOO_FEW;
    }
    err = arrest_sweep_extrema(sweep, &lo, max_dbm);
    if (err != ARREST_OK) {
        return err;
    }
    if (!(*max_dbm > lo)) {
        return ARREST_ERR_FLAT;
    }
    return ARREST_OK;
}

static arrest_real_t clamp01(arrest_real_t x)
{
    return x < ARREST_R(0.0) ? ARREST_R(0.0) : (x > ARREST_R(1.0) ? ARREST_R(1.0) : x);
}

/* A curve's contrast, margin and (refined) angle from its minimum at bin best, its mean, its
 * runner-up (when have_runner) and the minimum's two neighbours cm, cp, all in the curve's own
 * unit; shared by the reference and the fast path. */
void arrest_aoa_figures(curve_summary_t *s, uint32_t best, arrest_real_t cmin, arrest_real_t cmean,
                        int have_runner, arrest_real_t runner, int refine, arrest_real_t cm,
                        arrest_real_t cp)
{
    s->best = best;
    s->contrast = clamp01((cmean > ARREST_R(0.0)) ? (cmean - cmin) / cmean : ARREST_R(0.0));
    s->margin = ARREST_R(0.0);
    if (have_runner && cmean > cmin) {
        s->margin = clamp01((runner - cmin) / (cmean - cmin));
    }
    s->angle_deg = arrest_sweep_bin_angle(best);
    if (refine) {
        /* vertex of the parabola through the minimum and its two neighbours (on the circle) */
        arrest_real_t den = cm - ARREST_R(2.0) * cmin + cp;
        if (den > ARREST_R(0.0)) {
            arrest_real_t off = ARREST_R(0.5) * (cm - cp) / den;
            off = off > ARREST_R(0.5) ? ARREST_R(0.5) : off;
            off = off < ARREST_R(-0.5) ? ARREST_R(-0.5) : off;
            s->angle_deg = arrest_wrap_deg(s->angle_deg + off * ARREST_R(ARREST_SWEEP_STEP_DEG));
        }
    }
}

arrest_real_t arrest_aoa_blend_deg(arrest_real_t theta1_deg, arrest_real_t theta2_deg,
                                   arrest_real_t a)
{
    return arrest_wrap_deg(theta2_deg + a * arrest_wrap_deg(theta1_deg - theta2_deg));
}

static void fill_result(arrest_aoa_result_t *res, const curve_summary_t *s)
{
    res->cost_min = s->cmin;
    res->cost_mean = s->cmean;
    res->contrast = s->contrast;
    res->margin = s->margin;
}

static const arrest_aoa_config_t def_cfg = ARREST_AOA_CONFIG_INIT;

/* The estimators' common start: res cleared, NULL arguments refused, the default configuration */
arrest_err_t arrest_aoa_begin(arrest_aoa_result_t *res, const arrest_sweep_t *sweep,
                              const arrest_pattern_t *pattern, const arrest_aoa_config_t **cfg)
{
    if (res == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(res, 0, sizeof(*res));
    if (sweep == NULL || pattern == NULL) {
        return ARREST_ERR_NULL;
    }
    if (*cfg == NULL) {
        *cfg = &def_cfg;
    }
    return ARREST_OK;
}

int arrest_aoa_cfg_valid(const arrest_aoa_config_t *cfg)
{
    return (cfg->method == ARREST_AOA_BASIC || cfg->method == ARREST_AOA_CLUSTER ||
            cfg->method == ARREST_AOA_WEIGHTED) &&
           (cfg->metric == ARREST_METRIC_L2SQ || cfg->metric == ARREST_METRIC_L1);
}

/* eq. (11): the method's angle and figures from the two curves' summaries; a = lambda_a / mu_a */
void arrest_aoa_finish(arrest_aoa_result_t *res, const arrest_aoa_config_t *cfg, int need1,
                       int need2, arrest_real_t a, const curve_summary_t *s1,
                       const curve_summary_t *s2)
{
    if (cfg->method == ARREST_AOA_BASIC || (need1 && !need2)) {
        res->blend = ARREST_R(1.0);
        res->aoa_deg = s1->angle_deg;
        fill_result(res, s1);
    } else if (cfg->method == ARREST_AOA_CLUSTER) {
        res->blend = ARREST_R(0.0);
        res->aoa_deg = s2->angle_deg;
        fill_result(res, s2);
    } else {
        res->blend = a;
        res->aoa_deg = arrest_aoa_blend_deg(s1->angle_deg, s2->angle_deg, a);
        /* quality figures of the curve that carries more weight */
        fill_result(res, (a >= ARREST_R(0.5)) ? s1 : s2);
    }
}

#if ARREST_AOA_X86
static arrest_simd_t simd_want = ARREST_SIMD_AUTO;

/* the implementation in effect: the one asked for, or the best the processor has */
arrest_simd_t arrest_aoa_simd_level(void)
{
    arrest_simd_t best = ARREST_SIMD_SSE2;
    if (__builtin_cpu_supports("avx2")) {
        best = ARREST_SIMD_AVX2;
        if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw")) {
            best = ARREST_SIMD_AVX512;
        }
    }
    return (simd_want == ARREST_SIMD_AUTO || simd_want > best) ? best : simd_want;
}
#endif

arrest_simd_t arrest_aoa_simd(arrest_simd_t want)
{
#if ARREST_AOA_X86
    simd_want = want;
    return arrest_aoa_simd_level();
#else
    (void)want;
    return ARREST_SIMD_PORTABLE;
#endif
}
