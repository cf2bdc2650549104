/*
 * Motion-aware sensing: sample times, the sweep referred to one instant, floor codes, the gate
 * (an extension beyond the paper, docs/model.md "Motion during the scan").
 */
#include "arrest/motion.h"

#include <string.h>

#include "../core/mathx.h"

#define NB ARREST_SWEEP_BINS

arrest_real_t arrest_motion_mid_time(const arrest_sweep_timing_t *tm)
{
    return tm->t_first_s + ARREST_R(0.5) * (arrest_real_t)(NB - 1) * tm->step_s;
}

void arrest_motion_at(const arrest_motion_t *m, arrest_real_t t_s, arrest_real_t *d_m,
                      arrest_real_t *bearing_rad)
{
    arrest_real_t x = m->x_m + m->vx_mps * (t_s - m->t0_s);
    arrest_real_t y = m->y_m + m->vy_mps * (t_s - m->t0_s);
    *d_m = RSQRT(x * x + y * y);
    *bearing_rad = RATAN2(y, x);
}

static int motion_valid(const arrest_sweep_timing_t *tm, const arrest_motion_t *m)
{
    return arrest_isfinite(tm->t_first_s) && arrest_isfinite(tm->step_s) &&
           arrest_isfinite(m->x_m) && arrest_isfinite(m->y_m) && arrest_isfinite(m->vx_mps) &&
           arrest_isfinite(m->vy_mps) && arrest_isfinite(m->t0_s);
}

/* Steps between two knots of the correction: exact geometry at the knots, linear in between
 * (integer arithmetic), so that a revolution costs a few trigonometric evaluations, not 200. */
#define KNOT_STEPS 100u

/* atan2 to about 0.25 degrees (a seventh of a bin): |a| <= 1 folded, atan(a) ~= a (pi/4 +
 * 0.273 (1 - |a|)); cheap on an MCU without an FPU, and only the knots' bin shifts use it. */
static arrest_real_t atan2_bins(arrest_real_t y, arrest_real_t x)
{
    const arrest_real_t pi = ARREST_R(3.14159265358979);
    arrest_real_t ax = RFABS(x);
    arrest_real_t ay = RFABS(y);
    arrest_real_t a;
    arrest_real_t r;
    if (ax < ARREST_R(1e-12) && ay < ARREST_R(1e-12)) {
        return ARREST_R(0.0);
    }
    a = ay <= ax ? ay / ax : ax / ay;
    r = a * (ARREST_R(0.7853981634) + ARREST_R(0.273) * (ARREST_R(1.0) - a));
    r = ay <= ax ? r : ARREST_R(0.5) * pi - r;
    r = x < ARREST_R(0.0) ? pi - r : r;
    return y < ARREST_R(0.0) ? -r : r;
}

/* ln x for x > 0 (normal) to about 2e-5: x = m 2^e, m in [0.5, 1), ln m by the atanh series. */
static arrest_real_t ln_fast(arrest_real_t x)
{
    int e = 0;
    arrest_real_t u;
    arrest_real_t u2;
    x = RFREXP(x, &e); /* exact: the same m and e as halving or doubling x until m is in range */
    u = (x - ARREST_R(1.0)) / (x + ARREST_R(1.0));
    u2 = u * u;
    return (arrest_real_t)e * ARREST_R(0.6931471806) +
           ARREST_R(2.0) * u *
               (ARREST_R(1.0) +
                u2 * (ARREST_R(1.0 / 3.0) + u2 * (ARREST_R(0.2) + u2 * ARREST_R(1.0 / 7.0))));
}

/* The correction of one sample time: bins to move (1/256 bin) and dB per sample (1/256 dB), the
 * bin shift unwrapped against `near` (the previous knot's). eq. (M2): the antenna angle at which
 * the Leader at its reference bearing gives the same relative angle, the angle from r(t) to
 * r_ref; eq. (M3): the power it would have had at the reference distance. */
static void knot(const arrest_motion_t *m, arrest_real_t t, arrest_real_t xr, arrest_real_t yr,
                 arrest_real_t eta, arrest_real_t d_min, int32_t near, int32_t *shift, int32_t *corr)
{
    arrest_real_t x = m->x_m + m->vx_mps * (t - m->t0_s);
    arrest_real_t y = m->y_m + m->vy_mps * (t - m->t0_s);
    arrest_real_t q2 = x * x + y * y;
    arrest_real_t r2 = xr * xr + yr * yr;
    arrest_real_t sh = atan2_bins(x * yr - y * xr, x * xr + y * yr) *
                       ARREST_R(256.0 * 180.0 / 3.14159265358979 / ARREST_SWEEP_STEP_DEG);
    int32_t q = (int32_t)RFLOOR(sh + ARREST_R(0.5));
    q2 = q2 < d_min * d_min ? d_min * d_min : q2;
    r2 = r2 < d_min * d_min ? d_min * d_min : r2;
    while (q - near > 128 * NB) {
        q -= 256 * NB;
    }
    while (near - q > 128 * NB) {
        q += 256 * NB;
    }
    *shift = q;
    /* 10 eta log10(d / d_ref) = 5 eta ln(d^2 / d_ref^2) / ln 10, in 1/256 dB */
    *corr = (int32_t)RFLOOR(ARREST_R(1280.0 / 2.302585093) * eta * ln_fast(q2 / r2) +
                            ARREST_R(0.5));
}

#if ARREST_PREDICTED_BRANCHES
/* trunc(d f / span) for f = 0, 1, 2, ... by increments (no division per step): |d| f / span =
 * qd f + floor(rd f / span) with qd, rd the quotient and remainder of |d| / span, the floor
 * kept as q and the remainder acc, which grows by rd < span a step, wrapping at most once */
typedef struct {
    int32_t q;   /* floor(|d| f / span) */
    int32_t acc; /* (rd f) mod span */
    int32_t qd, rd, span, neg;
} lin_t;

static void lin_init(lin_t *l, int32_t d, int32_t span)
{
    int32_t ad = d < 0 ? -d : d; /* |d| <= 2^24: the knots' differences (1/256 bin, 1/256 dB) */
    l->q = 0;
    l->acc = 0;
    l->qd = ad / span;
    l->rd = ad % span;
    l->span = span;
    l->neg = d < 0;
}

static int32_t lin_value(const lin_t *l)
{
    return l->neg ? -l->q : l->q;
}

/* floor(a / 256) for any sign, without a branch: a - (a mod 256) is a multiple of 256 (int32_t is
 * two's complement, so a & 255 is a mod 256 in [0, 255]) */
static int32_t floor256(int32_t a)
{
    return (a - (a & 255)) / 256;
}

static void lin_step(lin_t *l)
{
    int32_t wrap;
    l->acc += l->rd;
    wrap = l->acc >= l->span;
    l->acc -= wrap ? l->span : 0;
    l->q += l->qd + wrap;
}

/* segment() below on a core that predicts branches (mathx.h): the interpolations by lin_t, the
 * bins in their order of the revolution by increments, the empty bins by masks (they add
 * nothing: floor256(128) = 0), the floors by floor256(). The same sums and counts. */
static uint16_t segment(const arrest_sweep_t *sweep, const arrest_sweep_timing_t *tm, uint32_t ja,
                        uint32_t jb, const int32_t a[2], const int32_t b[2], uint32_t *sum,
                        uint32_t *cnt)
{
    int32_t span = jb > ja ? (int32_t)(jb - ja) : 1;
    int32_t dir = tm->dir > 0 ? 1 : -1;
    int32_t k = (int32_t)(tm->dir > 0 ? (tm->first_bin + ja) % NB : (tm->first_bin + NB - ja) % NB);
    uint32_t nmoved = 0;
    uint32_t j;
    lin_t l0;
    lin_t l1;
    lin_init(&l0, b[0] - a[0], span);
    lin_init(&l1, b[1] - a[1], span);
    for (j = ja; j <= jb; j++) {
        int32_t c = (int32_t)sweep->count[k];
        int32_t keep = -(int32_t)(c != 0); /* all ones for a bin with samples */
        int32_t sh = a[0] + lin_value(&l0);
        int32_t cr = a[1] + lin_value(&l1);
        int32_t to = (k + floor256(sh + 128)) % NB;
        to += to < 0 ? NB : 0;
        nmoved += (uint32_t)(keep & (to != k));
        sum[to] = (uint32_t)((int32_t)sum[to] + (sweep->sum[k] & keep) + floor256(cr * c + 128));
        cnt[to] += (uint32_t)c;
        lin_step(&l0);
        lin_step(&l1);
        k += dir;
        k = k == NB ? 0 : (k < 0 ? NB - 1 : k);
    }
    return (uint16_t)nmoved;
}
#else
/* floor(a / 256) for any sign: one arithmetic shift where the compiler shifts a negative number
 * so (>> of a negative value is implementation-defined; every compiler here does), else by the
 * quotient. (Not floor256() above on purpose: test_predicted compares the two loops, and two ways
 * of flooring let it catch a fault in either.) */
static int32_t div256(int32_t a)
{
    return (-1 >> 1) == -1 ? a >> 8 : (a >= 0 ? a / 256 : -((-a + 255) / 256));
}

/* Refer the samples of the steps [ja, jb] (bins of tm) into sum/cnt by the corrections linear
 * between the knots (sa, ca) at ja and (sb, cb) at jb; returns the samples' bins moved. */
static uint16_t segment(const arrest_sweep_t *sweep, const arrest_sweep_timing_t *tm, uint32_t ja,
                        uint32_t jb, const int32_t a[2], const int32_t b[2], uint32_t *sum,
                        uint32_t *cnt)
{
    int32_t span = jb > ja ? (int32_t)(jb - ja) : 1;
    uint16_t nmoved = 0;
    uint32_t j;
    for (j = ja; j <= jb; j++) {
        uint32_t k = tm->dir > 0 ? (tm->first_bin + j) % NB : (tm->first_bin + NB - j) % NB;
        int32_t c = (int32_t)sweep->count[k];
        int32_t f = (int32_t)(j - ja);
        int32_t sh;
        int32_t cr;
        uint32_t to;
        if (c == 0) {
            continue;
        }
        sh = a[0] + (b[0] - a[0]) * f / span;
        cr = a[1] + (b[1] - a[1]) * f / span;
        to = (uint32_t)(((int32_t)k + div256(sh + 128)) % NB + NB) % NB;
        nmoved = (uint16_t)(nmoved + (to != k));
        sum[to] = (uint32_t)((int32_t)sum[to] + sweep->sum[k] + div256(cr * c + 128));
        cnt[to] += (uint32_t)c;
    }
    return nmoved;
}
#endif

arrest_err_t arrest_motion_rewrite(arrest_sweep_t *sweep, const arrest_sweep_timing_t *tm,
                                   const arrest_motion_t *m, arrest_real_t eta,
                                   arrest_real_t t_ref_s, arrest_real_t d_min_m,
                                   arrest_aoa_work_t *scratch, uint16_t *moved)
{
    /* the new sums and counts in the workspace: curve[] as int32 sums, s.rec[] as counts */
    uint32_t *sum;
    uint32_t *cnt;
    arrest_real_t xr;
    arrest_real_t yr;
    uint32_t ja;
    uint32_t k;
    int32_t a[2];
    int32_t b[2];
    uint16_t nmoved = 0;
    if (sweep == NULL || tm == NULL || m == NULL || scratch == NULL) {
        return ARREST_ERR_NULL;
    }
    if (!motion_valid(tm, m) || !arrest_isfinite(eta) || !arrest_isfinite(t_ref_s) ||
        !arrest_isfinite(d_min_m)) {
        return ARREST_ERR_NONFINITE;
    }
    if (!(eta > ARREST_R(0.0)) || !(d_min_m > ARREST_R(0.0)) || tm->first_bin >= NB ||
        (tm->dir != 1 && tm->dir != -1)) {
        return ARREST_ERR_PARAM;
    }
    sum = scratch->curve;
    cnt = scratch->s.rec;
    memset(sum, 0, sizeof(scratch->curve));
    memset(cnt, 0, sizeof(scratch->s.rec));
    xr = m->x_m + m->vx_mps * (t_ref_s - m->t0_s);
    yr = m->y_m + m->vy_mps * (t_ref_s - m->t0_s);
    knot(m, tm->t_first_s, xr, yr, eta, d_min_m, 0, &b[0], &b[1]);
    for (ja = 0; ja < NB - 1u; ja += KNOT_STEPS) {
        uint32_t jb = ja + KNOT_STEPS < NB - 1u ? ja + KNOT_STEPS : NB - 1u;
        a[0] = b[0];
        a[1] = b[1];
        knot(m, tm->t_first_s + (arrest_real_t)jb * tm->step_s, xr, yr, eta, d_min_m, a[0], &b[0],
             &b[1]);
        /* the knot step jb belongs to the next segment, except the last */
        nmoved = (uint16_t)(nmoved + segment(sweep, tm, ja, jb == NB - 1u ? jb : jb - 1u, a, b,
                                             sum, cnt));
    }
    sweep->n_valid = 0;
    for (k = 0; k < NB; k++) {
        /* a bin holds at most 65535 samples (arrest_sweep_add_bin) */
        uint32_t c = cnt[k] > UINT16_MAX ? UINT16_MAX : cnt[k];
        sweep->sum[k] = c == cnt[k] ? (int32_t)sum[k]
                                    : (int32_t)((int64_t)(int32_t)sum[k] * c / cnt[k]);
        sweep->count[k] = (uint16_t)c;
        sweep->n_valid = (uint16_t)(sweep->n_valid + (c > 0));
    }
    if (moved != NULL) {
        *moved = nmoved;
    }
    return ARREST_OK;
}

arrest_err_t arrest_motion_drop_codes(arrest_sweep_t *sweep, int16_t floor_dbm, int16_t sat_dbm,
                                      uint16_t *dropped, uint16_t *saturated)
{
    uint32_t k;
    uint16_t nd = 0;
    uint16_t ns = 0;
    if (sweep == NULL) {
        return ARREST_ERR_NULL;
    }
#if ARREST_PREDICTED_BRANCHES
    {
        /* every bin by selects (mathx.h), without a branch: a dropped bin's count and sum masked
         * to 0, the samples it held summed */
        uint32_t gone = 0;
        uint32_t nd32 = 0;
        uint32_t ns32 = 0;
        for (k = 0; k < NB; k++) {
            int32_t c = (int32_t)sweep->count[k];
            int32_t s = sweep->sum[k];
            int32_t in = c != 0;
            int32_t drop = in & (s <= (int32_t)floor_dbm * c);
            int32_t keep = drop - 1; /* all ones for a bin kept */
            ns32 += (uint32_t)(in & !drop & (s >= (int32_t)sat_dbm * c));
            nd32 += (uint32_t)drop;
            gone += (uint32_t)(c & -drop);
            sweep->sum[k] = s & keep;
            sweep->count[k] = (uint16_t)(c & keep);
        }
        sweep->n_samples -= gone;
        sweep->n_valid = (uint16_t)(sweep->n_valid - nd32);
        nd = (uint16_t)nd32;
        ns = (uint16_t)ns32;
    }
#else
    for (k = 0; k < NB; k++) {
        int32_t c = (int32_t)sweep->count[k];
        if (c == 0) {
            continue;
        }
        if (sweep->sum[k] <= (int32_t)floor_dbm * c) {
            sweep->n_samples -= (uint32_t)c;
            sweep->sum[k] = 0;
            sweep->count[k] = 0;
            sweep->n_valid--;
            nd++;
        } else if (sweep->sum[k] >= (int32_t)sat_dbm * c) {
            ns++;
        }
    }
#endif
    if (dropped != NULL) {
        *dropped = nd;
    }
    if (saturated != NULL) {
        *saturated = ns;
    }
    return ARREST_OK;
}

arrest_real_t arrest_motion_nis(arrest_real_t d_obs_m, arrest_real_t th_obs_rad,
                                arrest_real_t d_pred_m, arrest_real_t th_pred_rad,
                                arrest_real_t sigma_rho, arrest_real_t sigma_theta,
                                arrest_real_t s_m, arrest_real_t d_min_m)
{
    arrest_real_t dp;
    arrest_real_t r;
    arrest_real_t nd;
    arrest_real_t nt;
    if (!arrest_isfinite(d_obs_m) || !arrest_isfinite(th_obs_rad) || !arrest_isfinite(d_pred_m) ||
        !arrest_isfinite(th_pred_rad) || !arrest_isfinite(sigma_rho) ||
        !arrest_isfinite(sigma_theta) || !arrest_isfinite(s_m) || !arrest_isfinite(d_min_m) ||
        !(d_obs_m > ARREST_R(0.0)) || !(sigma_rho > ARREST_R(0.0)) ||
        !(sigma_theta >= ARREST_R(0.0)) || !(s_m >= ARREST_R(0.0)) || !(d_min_m > ARREST_R(0.0))) {
        return ARREST_R(-1.0);
    }
    dp = d_pred_m < d_min_m ? d_min_m : d_pred_m;
    r = s_m / dp;
    /* ln(d_obs / d_pred) as ln(10) log10(): the one logarithm mathx.h has */
    nd = ARREST_R(2.302585093) * RLOG10(d_obs_m / dp);
    nt = arrest_wrap_rad(th_obs_rad - th_pred_rad);
    nd = nd * nd / (sigma_rho * sigma_rho + r * r);
    return sigma_theta > ARREST_R(0.0) ? nd + nt * nt / (sigma_theta * sigma_theta + r * r) : nd;
}
