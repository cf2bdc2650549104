/*
 * arrest-emulate: a concurrent scan's geometry and calibration samples, every bin of a revolution
 * at once (emu_scan.h). The portable loops spell out each bin's computation; the AVX2 code does
 * the same operations, in the same order, on four bins per instruction (IEEE operations per lane:
 * the same doubles; no FMA, which would round differently).
 */
#include "emu_scan.h"

#include <math.h>
#include <string.h>

#include "emu_fastmath.h"

#define NB ARREST_SWEEP_BINS
#define DEG (3.14159265358979323846 / 180.0)

#if (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__) && \
    !defined(ARREST_NO_SIMD) && NB % 4 == 0
#define EMU_SCAN_X86 1
#include <immintrin.h>
#define AVX2_FN __attribute__((target("avx2")))
#else
#define EMU_SCAN_X86 0
#endif

static int use_avx2; /* set by emu_scan_select() before any thread starts */
#if EMU_SCAN_X86
/* ((double)j + 0.5) / N of bin k's step j, counter-clockwise [0] and clockwise [1] revolutions:
 * the quotients of geo_bin(), once (emu_scan_select()) */
static double tau_frac[2][NB];
#endif

void emu_scan_select(int portable)
{
#if EMU_SCAN_X86
    int k;
    for (k = 0; k < NB; k++) {
        tau_frac[0][k] = ((double)k + 0.5) / (double)NB;
        tau_frac[1][k] = ((double)(k == 0 ? 0 : NB - k) + 0.5) / (double)NB;
    }
    __builtin_cpu_init();
    use_avx2 = !portable && __builtin_cpu_supports("avx2");
#else
    (void)portable;
    use_avx2 = 0;
#endif
}

int emu_scan_simd(void)
{
    return use_avx2;
}

/* ---- the portable loops ------------------------------------------------------------------ */

/* One bin's geometry (the per-bin computation): position, frame, emu_rel_bin() by selects. 1
 * when the rounding is certain, else 0 (the caller asks emu_rel_bin_xy()). */
static int geo_bin(const emu_scan_geo_t *g, int k, double *xr, double *yr, double *dk, int *rb)
{
    int j = g->odd ? (k == 0 ? 0 : NB - k) : k;
    double tau = ((double)j + 0.5) / (double)NB * g->dt_s;
    double fx = g->f0x + g->f0v * tau * g->cf;
    double fy = g->f0y + g->f0v * tau * g->sf;
    double lx = g->l0x + g->l0v * tau * g->cl;
    double ly = g->l0y + g->l0v * tau * g->sl;
    double dx = lx - fx;
    double dy = ly - fy;
    double x = g->cf * dx + g->sf * dy;
    double y = -g->sf * dx + g->cf * dy;
    /* emu_rel_bin(emu_atan2_approx(y, x) / deg, k): synth_wrap_deg() and emu_round_pos() for
     * their usual ranges */
    double beta = emu_atan2_approx(y, x) / DEG;
    double phi = -180.0 + (double)k * (360.0 / (double)NB);
    double yw = (beta - phi) + 180.0;
    double w1 = yw + 360.0;
    double w = (yw >= 0.0 && yw < 360.0) ? yw
                                          : (yw < 0.0 ? (w1 >= 360.0 ? w1 - 360.0 : w1)
                                                      : yw - 360.0);
    double q = ((w - 180.0) + 180.0) / (360.0 / (double)NB);
    int inr = yw > -360.0 && yw < 720.0 && q >= 0.0 && q < 1e9;
    double qc = inr ? q : 0.0;
    long t = (long)qc;
    long b = t + (qc - (double)t >= 0.5);
    double f = qc - (double)t; /* q - emu_floor(q) for q >= 0 */
    *rb = b == NB ? 0 : (int)b;
    *dk = sqrt(x * x + y * y);
    *xr = x;
    *yr = y;
    return inr && b <= NB && fabs(f - 0.5) >= EMU_BIN_MARGIN;
}

static int floor_bins(const int *sv, const unsigned char *ok, const double *lp,
                      const double *z, double sigma, double sens, double sat, int *rssi,
                      unsigned char *valid, unsigned char *redo)
{
    int nredo = 0;
    int k;
    for (k = 0; k < NB; k++) {
        double r = (double)sv[k] - lp[k] + sigma * z[k] + 0.5;
        int inr = r > -1e9 && r < 1e9;
        double rc = inr ? r : 0.0;
        double t = (double)(long)rc;
        double fl = t > rc ? t - 1.0 : t; /* emu_floor() */
        double f = rc - fl;
        int good = ok[k] && !(fl < sens);
        valid[k] = (unsigned char)good;
        rssi[k] = good ? (int)(fl > sat ? sat : fl) : 0;
        redo[k] = (unsigned char)(ok[k] &&
                                  !(inr && f >= EMU_FLOOR_MARGIN && f <= 1.0 - EMU_FLOOR_MARGIN));
        nredo += redo[k];
    }
    return nredo;
}

static int fill_bins(const int *rssi, const unsigned char *valid, int lo, int hi, int32_t *sum,
                     uint16_t *count)
{
    int nv = 0;
    int k;
    for (k = 0; k < NB; k++) {
        int v = rssi[k];
        v = v < lo ? lo : v;
        v = v > hi ? hi : v;
        sum[k] = valid[k] ? v : 0;
        count[k] = valid[k];
        nv += valid[k];
    }
    return nv;
}

/* ---- AVX2 ---------------------------------------------------------------------------------- */

#if EMU_SCAN_X86
/* m ? a : b per lane (m all ones or all zeros) */
static AVX2_FN __m256d sel(__m256d m, __m256d a, __m256d b)
{
    return _mm256_blendv_pd(b, a, m);
}

static AVX2_FN __m256d cmp_gt(__m256d a, __m256d b)
{
    return _mm256_cmp_pd(a, b, _CMP_GT_OQ);
}

static AVX2_FN __m256d cmp_ge(__m256d a, __m256d b)
{
    return _mm256_cmp_pd(a, b, _CMP_GE_OQ);
}

static AVX2_FN __m256d cmp_lt(__m256d a, __m256d b)
{
    return _mm256_cmp_pd(a, b, _CMP_LT_OQ);
}

#define C(v) _mm256_set1_pd(v)

/* the four bytes (0 or 1, lane 0 first) of a four-lane mask from movemask */
static const unsigned char mask_bytes[16][4] = {
    { 0, 0, 0, 0 }, { 1, 0, 0, 0 }, { 0, 1, 0, 0 }, { 1, 1, 0, 0 },
    { 0, 0, 1, 0 }, { 1, 0, 1, 0 }, { 0, 1, 1, 0 }, { 1, 1, 1, 0 },
    { 0, 0, 0, 1 }, { 1, 0, 0, 1 }, { 0, 1, 0, 1 }, { 1, 1, 0, 1 },
    { 0, 0, 1, 1 }, { 1, 0, 1, 1 }, { 0, 1, 1, 1 }, { 1, 1, 1, 1 }
};

/* emu_atan2_approx() on four lanes */
static AVX2_FN __m256d atan2_v(__m256d y, __m256d x)
{
    const __m256d sign = C(-0.0);
    const __m256d pi = C(3.14159265358979323846);
    __m256d ax = _mm256_andnot_pd(sign, x);
    __m256d ay = _mm256_andnot_pd(sign, y);
    __m256d gt = cmp_gt(ax, ay);
    __m256d mx = sel(gt, ax, ay);
    __m256d mn = sel(gt, ay, ax);
    __m256d t = _mm256_div_pd(mn, mx);
    __m256d t2 = _mm256_mul_pd(t, t);
    __m256d t4 = _mm256_mul_pd(t2, t2);
    __m256d p01 = _mm256_sub_pd(C(0.9999993356082612), _mm256_mul_pd(C(0.3332986084610091), t2));
    __m256d p23 = _mm256_sub_pd(C(0.19946566051627296), _mm256_mul_pd(C(0.13908630674356964), t2));
    __m256d p45 = _mm256_sub_pd(C(0.09642198761529948), _mm256_mul_pd(C(0.0559123328585665), t2));
    __m256d p67 =
        _mm256_sub_pd(C(0.021862955417685015), _mm256_mul_pd(C(0.0040545651725167695), t2));
    __m256d p = _mm256_mul_pd(
        _mm256_add_pd(_mm256_add_pd(p01, _mm256_mul_pd(t4, p23)),
                      _mm256_mul_pd(_mm256_mul_pd(t4, t4),
                                    _mm256_add_pd(p45, _mm256_mul_pd(t4, p67)))),
        t);
    __m256d p1 = sel(cmp_gt(ay, ax), _mm256_sub_pd(C(3.14159265358979323846 / 2.0), p), p);
    __m256d p2 = sel(cmp_lt(x, _mm256_setzero_pd()), _mm256_sub_pd(pi, p1), p1);
    return sel(cmp_lt(y, _mm256_setzero_pd()), _mm256_xor_pd(p2, sign), p2);
}

/* geo_bin() in three passes over the bins, four at a time: the Leader in the TrackBot's frame
 * (x, y, dk), the bearing (beta, degrees), the rounding (rb, the certain ones). Passes of short
 * chains let the core overlap many bins; one pass per bin would wait on its divisions. */
static AVX2_FN void geo_frame(const emu_scan_geo_t *g, double *xr, double *yr, double *dk)
{
    const __m256d f0v = C(g->f0v), l0v = C(g->l0v), cf = C(g->cf), sf = C(g->sf);
    const __m256d cl = C(g->cl), sl = C(g->sl), nsf = C(-g->sf), dt = C(g->dt_s);
    const double *tf = tau_frac[g->odd != 0];
    int k;
    for (k = 0; k < NB; k += 4) {
        __m256d tau = _mm256_mul_pd(_mm256_loadu_pd(tf + k), dt);
        __m256d fx = _mm256_add_pd(C(g->f0x), _mm256_mul_pd(_mm256_mul_pd(f0v, tau), cf));
        __m256d fy = _mm256_add_pd(C(g->f0y), _mm256_mul_pd(_mm256_mul_pd(f0v, tau), sf));
        __m256d lx = _mm256_add_pd(C(g->l0x), _mm256_mul_pd(_mm256_mul_pd(l0v, tau), cl));
        __m256d ly = _mm256_add_pd(C(g->l0y), _mm256_mul_pd(_mm256_mul_pd(l0v, tau), sl));
        __m256d dx = _mm256_sub_pd(lx, fx);
        __m256d dy = _mm256_sub_pd(ly, fy);
        __m256d x = _mm256_add_pd(_mm256_mul_pd(cf, dx), _mm256_mul_pd(sf, dy));
        __m256d y = _mm256_add_pd(_mm256_mul_pd(nsf, dx), _mm256_mul_pd(cf, dy));
        _mm256_storeu_pd(xr + k, x);
        _mm256_storeu_pd(yr + k, y);
        _mm256_storeu_pd(dk + k,
                         _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(x, x), _mm256_mul_pd(y, y))));
    }
}

static AVX2_FN void geo_bearing(const double *xr, const double *yr, double *beta)
{
    int k;
    for (k = 0; k < NB; k += 4) {
        /* the product with the reciprocal, not the quotient: beta only feeds the rounding,
         * whose margin (EMU_BIN_MARGIN, 1e-3 bins) is ten million times the difference (an ulp,
         * ~1e-14 bins); the rounding is then libm's as with geo_bin() */
        _mm256_storeu_pd(beta + k, _mm256_mul_pd(atan2_v(_mm256_loadu_pd(yr + k),
                                                         _mm256_loadu_pd(xr + k)),
                                                 C(180.0 / 3.14159265358979323846)));
    }
}

static AVX2_FN void geo_round(const double *beta, int *rb, unsigned char *redo)
{
    const __m256d half = C(0.5);
    const __m256d c180 = C(180.0);
    const __m256d c360 = C(360.0);
    const __m256d zero = _mm256_setzero_pd();
    int k;
    for (k = 0; k < NB; k += 4) {
        __m256d phi = _mm256_add_pd(
            C(-180.0), _mm256_mul_pd(_mm256_cvtepi32_pd(_mm_setr_epi32(k, k + 1, k + 2, k + 3)),
                                     C(360.0 / (double)NB)));
        __m256d yw = _mm256_add_pd(_mm256_sub_pd(_mm256_loadu_pd(beta + k), phi), c180);
        __m256d w1 = _mm256_add_pd(yw, c360);
        __m256d w1f = sel(cmp_ge(w1, c360), _mm256_sub_pd(w1, c360), w1);
        __m256d in = _mm256_and_pd(cmp_ge(yw, zero), cmp_lt(yw, c360));
        __m256d w = sel(in, yw, sel(cmp_lt(yw, zero), w1f, _mm256_sub_pd(yw, c360)));
        /* (the product with N / 360 as beta's above) */
        __m256d q =
            _mm256_mul_pd(_mm256_add_pd(_mm256_sub_pd(w, c180), c180), C((double)NB / 360.0));
        __m256d inr = _mm256_and_pd(_mm256_and_pd(cmp_gt(yw, C(-360.0)), cmp_lt(yw, C(720.0))),
                                    _mm256_and_pd(cmp_ge(q, zero), cmp_lt(q, C(1e9))));
        __m256d qc = _mm256_and_pd(inr, q);
        __m256d td = _mm256_cvtepi32_pd(_mm256_cvttpd_epi32(qc));
        __m256d f = _mm256_sub_pd(qc, td);
        __m256d bd = _mm256_add_pd(td, _mm256_and_pd(cmp_ge(f, half), C(1.0)));
        __m128i bi = _mm256_cvttpd_epi32(bd);
        __m256d fm = _mm256_andnot_pd(C(-0.0), _mm256_sub_pd(f, half));
        __m256d sure =
            _mm256_and_pd(_mm256_and_pd(inr, _mm256_cmp_pd(bd, C((double)NB), _CMP_LE_OQ)),
                          cmp_ge(fm, C(EMU_BIN_MARGIN)));
        bi = _mm_andnot_si128(_mm_cmpeq_epi32(bi, _mm_set1_epi32(NB)), bi);
        _mm_storeu_si128((__m128i *)(void *)(rb + k), bi);
        memcpy(redo + k, mask_bytes[~_mm256_movemask_pd(sure) & 15], 4);
    }
}

/* emu_log10_approx() on four lanes, times eta10 */
static AVX2_FN __m256d pathloss_4(__m256d v, __m256d eta10)
{
    const __m256d one = C(1.0);
    __m256i bits = _mm256_castpd_si256(v);
    __m256i eb = _mm256_and_si256(_mm256_srli_epi64(bits, 52), _mm256_set1_epi64x(0x7ff));
    __m256i bad = _mm256_or_si256(
        _mm256_cmpgt_epi64(_mm256_setzero_si256(), bits),
        _mm256_or_si256(_mm256_cmpeq_epi64(eb, _mm256_setzero_si256()),
                        _mm256_cmpeq_epi64(eb, _mm256_set1_epi64x(0x7ff))));
    __m256d m = _mm256_castsi256_pd(
        _mm256_or_si256(_mm256_and_si256(bits, _mm256_set1_epi64x(0x000fffffffffffffLL)),
                        _mm256_set1_epi64x(0x3ff0000000000000LL)));
    /* (double)(e - 1023), exact: 1.5 2^52 + e has the bits 0x4338... + e for |e| < 2^51 */
    __m256d ed = _mm256_sub_pd(
        _mm256_castsi256_pd(_mm256_add_epi64(_mm256_sub_epi64(eb, _mm256_set1_epi64x(1023)),
                                             _mm256_set1_epi64x(0x4338000000000000LL))),
        C(6755399441055744.0));
    __m256d hi = cmp_gt(m, C(1.4142135623730951));
    __m256d s, s2, s4, q, r;
    m = sel(hi, _mm256_mul_pd(m, C(0.5)), m);
    ed = _mm256_add_pd(ed, _mm256_and_pd(hi, one));
    s = _mm256_div_pd(_mm256_sub_pd(m, one), _mm256_add_pd(m, one));
    s2 = _mm256_mul_pd(s, s);
    s4 = _mm256_mul_pd(s2, s2);
    {
        /* emu_log10_approx()'s Estrin scheme: (A + s4 B) + s4^2 (C + s4 D) */
        __m256d qa = _mm256_add_pd(one, _mm256_mul_pd(s2, C(1.0 / 3.0)));
        __m256d qb = _mm256_add_pd(C(1.0 / 5.0), _mm256_mul_pd(s2, C(1.0 / 7.0)));
        __m256d qc = _mm256_add_pd(C(1.0 / 9.0), _mm256_mul_pd(s2, C(1.0 / 11.0)));
        __m256d qd = _mm256_add_pd(C(1.0 / 13.0), _mm256_mul_pd(s2, C(1.0 / 15.0)));
        q = _mm256_add_pd(_mm256_add_pd(qa, _mm256_mul_pd(s4, qb)),
                          _mm256_mul_pd(_mm256_mul_pd(s4, s4),
                                        _mm256_add_pd(qc, _mm256_mul_pd(s4, qd))));
    }
    r = _mm256_mul_pd(_mm256_add_pd(_mm256_mul_pd(_mm256_mul_pd(C(2.0), s), q),
                                    _mm256_mul_pd(ed, C(0.69314718055994530942))),
                      C(0.43429448190325182765));
    r = sel(_mm256_castsi256_pd(bad), C(NAN), r);
    return _mm256_mul_pd(eta10, r);
}

/* floor_bins() for bins k .. k + 3 */
static AVX2_FN int floor_4(const int *sv, const unsigned char *ok, const double *lp,
                           const double *z, __m256d sigma, __m256d sens, __m256d sat, int k,
                           int *rssi, unsigned char *valid, unsigned char *redo)
{
    const __m256d one = C(1.0);
    __m256d s = _mm256_cvtepi32_pd(_mm_loadu_si128((const __m128i *)(const void *)(sv + k)));
    __m256d r = _mm256_add_pd(_mm256_add_pd(_mm256_sub_pd(s, _mm256_loadu_pd(lp + k)),
                                            _mm256_mul_pd(sigma, _mm256_loadu_pd(z + k))),
                              C(0.5));
    __m256d inr = _mm256_and_pd(cmp_gt(r, C(-1e9)), cmp_lt(r, C(1e9)));
    __m256d rc = _mm256_and_pd(inr, r);
    __m256d td = _mm256_cvtepi32_pd(_mm256_cvttpd_epi32(rc));
    __m256d fl = sel(cmp_gt(td, rc), _mm256_sub_pd(td, one), td);
    __m256d f = _mm256_sub_pd(rc, fl);
    __m256d okm = _mm256_castsi256_pd(_mm256_set_epi64x(-(long long)(ok[k + 3] != 0),
                                                        -(long long)(ok[k + 2] != 0),
                                                        -(long long)(ok[k + 1] != 0),
                                                        -(long long)(ok[k] != 0)));
    __m256d good = _mm256_andnot_pd(cmp_lt(fl, sens), okm);
    __m256d rs = sel(cmp_gt(fl, sat), sat, fl);
    __m256d sure = _mm256_and_pd(_mm256_and_pd(inr, cmp_ge(f, C(EMU_FLOOR_MARGIN))),
                                 _mm256_cmp_pd(f, C(1.0 - EMU_FLOOR_MARGIN), _CMP_LE_OQ));
    _mm_storeu_si128((__m128i *)(void *)(rssi + k), _mm256_cvttpd_epi32(_mm256_and_pd(good, rs)));
    int mr = _mm256_movemask_pd(_mm256_andnot_pd(sure, okm));
    memcpy(valid + k, mask_bytes[_mm256_movemask_pd(good)], 4);
    memcpy(redo + k, mask_bytes[mr], 4);
    return mr;
}

static AVX2_FN void geometry_avx2(const emu_scan_geo_t *g, double *xr, double *yr, double *dk,
                                  int *rb, unsigned char *redo)
{
    double beta[NB];
    geo_frame(g, xr, yr, dk);
    geo_bearing(xr, yr, beta);
    geo_round(beta, rb, redo);
}

static AVX2_FN void pathloss_avx2(const double *ratio, double eta10, double *lp)
{
    int k;
    for (k = 0; k < NB; k += 4) {
        _mm256_storeu_pd(lp + k, pathloss_4(_mm256_loadu_pd(ratio + k), C(eta10)));
    }
}

static AVX2_FN int floor_avx2(const int *sv, const unsigned char *ok, const double *lp,
                              const double *z, double sigma, double sens, double sat, int *rssi,
                              unsigned char *valid, unsigned char *redo)
{
    int nredo = 0;
    int k;
    for (k = 0; k < NB; k += 4) {
        nredo += __builtin_popcount(
            (unsigned)floor_4(sv, ok, lp, z, C(sigma), C(sens), C(sat), k, rssi, valid, redo));
    }
    return nredo;
}

/* fill_bins() eight bins at a time */
static AVX2_FN int fill_avx2(const int *rssi, const unsigned char *valid, int lo, int hi,
                             int32_t *sum, uint16_t *count)
{
    const __m256i vlo = _mm256_set1_epi32(lo);
    const __m256i vhi = _mm256_set1_epi32(hi);
    int nv = 0;
    int k;
    for (k = 0; k + 8 <= NB; k += 8) {
        __m128i b8 = _mm_loadl_epi64((const __m128i *)(const void *)(valid + k));
        __m256i m = _mm256_sub_epi32(_mm256_setzero_si256(), _mm256_cvtepu8_epi32(b8));
        __m256i v = _mm256_loadu_si256((const __m256i *)(const void *)(rssi + k));
        v = _mm256_min_epi32(_mm256_max_epi32(v, vlo), vhi);
        _mm256_storeu_si256((__m256i *)(void *)(sum + k), _mm256_and_si256(v, m));
        _mm_storeu_si128((__m128i *)(void *)(count + k), _mm_cvtepu8_epi16(b8));
        nv += __builtin_popcount((unsigned)_mm256_movemask_ps(_mm256_castsi256_ps(m)));
    }
    for (; k < NB; k++) {
        int v = rssi[k] < lo ? lo : rssi[k];
        v = v > hi ? hi : v;
        sum[k] = valid[k] ? v : 0;
        count[k] = valid[k];
        nv += valid[k];
    }
    return nv;
}
#endif /* EMU_SCAN_X86 */

/* ---- the entry points ------------------------------------------------------------------------ */

void emu_scan_geometry(const emu_scan_geo_t *g, double *dk, int *rb)
{
    double xr[NB];
    double yr[NB];
    unsigned char redo[NB];
    int k;
#if EMU_SCAN_X86
    if (use_avx2) {
        geometry_avx2(g, xr, yr, dk, rb, redo);
    } else
#endif
    {
        for (k = 0; k < NB; k++) {
            redo[k] = (unsigned char)!geo_bin(g, k, &xr[k], &yr[k], &dk[k], &rb[k]);
        }
    }
    for (k = 0; k < NB; k++) {
        if (redo[k]) {
            rb[k] = emu_rel_bin_xy(yr[k], xr[k], k); /* libm's atan2 where it matters */
        }
    }
}

void emu_scan_pathloss(const double *ratio, double eta10, double *lp)
{
    int k;
#if EMU_SCAN_X86
    if (use_avx2) {
        pathloss_avx2(ratio, eta10, lp);
        return;
    }
#endif
    for (k = 0; k < NB; k++) {
        lp[k] = eta10 * emu_log10_approx(ratio[k]);
    }
}

int emu_scan_floor(const int *sv, const unsigned char *ok, const double *lp,
                   const double *z, double sigma, double sens, double sat, int *rssi,
                   unsigned char *valid, unsigned char *redo)
{
#if EMU_SCAN_X86
    if (use_avx2) {
        return floor_avx2(sv, ok, lp, z, sigma, sens, sat, rssi, valid, redo);
    }
#endif
    return floor_bins(sv, ok, lp, z, sigma, sens, sat, rssi, valid, redo);
}

int emu_scan_fill(const int *rssi, const unsigned char *valid, int lo, int hi, int32_t *sum,
                  uint16_t *count)
{
#if EMU_SCAN_X86
    if (use_avx2) {
        return fill_avx2(rssi, valid, lo, hi, sum, count);
    }
#endif
    return fill_bins(rssi, valid, lo, hi, sum, count);
}
