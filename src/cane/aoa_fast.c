/*
 * The fast exact integer path of the angle of arrival (arrest_aoa_estimate_ws), the one the
 * tracker runs: the sweep's means in 1/128 dB, its clusters, then the cost curves of eq. (9) and
 * (10) in exact integers by one of two layouts (the band layout for dense sweeps, the sample
 * records grouped by cluster length otherwise), tracked online for their argmin and figures. The
 * portable C is what the Cortex-M3 runs, except the two layouts' correlations, which ARMv7-M
 * cores run in assembly (costs_at4, dot4_chunk); on x86 hosts both layouts, the means, the
 * clusters and the curve scans go through aoa_sse2.c and aoa_avx2.c, chosen at run time; all with
 * the same integers.
 */
#include "arrest/aoa.h"

#include <stddef.h>
#include <string.h>

#include "../core/mathx.h"
#include "aoa_priv.h"

/* The ARMv7-M assembly loops (costs_at4, dot4_chunk) want 13 registers: an optimising build (an
 * unoptimised one keeps the frame pointer, and takes the portable loops) */
#if defined(__GNUC__) && defined(__thumb2__) && defined(__ARM_ARCH_7M__) && defined(__OPTIMIZE__)
#define AOA_ARMV7M_ASM 1
#else
#define AOA_ARMV7M_ASM 0
#endif

#if defined(__GNUC__)
#define AOA_NOINLINE __attribute__((noinline)) /* its own registers: inlined, it spills */
#define AOA_INLINE inline __attribute__((always_inline))
#else
#define AOA_NOINLINE
#define AOA_INLINE inline
#endif

/* sum_{i<n} h[i] * r[i] for n a multiple of 8, in 32-bit partial sums of at most `chunk` terms (a
 * multiple of 8, more than 0, chosen so that they cannot overflow: band_chunk()). Written as the
 * plain loop that compilers vectorise where the target has SIMD (SSE2, NEON); elsewhere
 * dot_band4() does four bearings at once. Define ARREST_NO_SIMD to take the portable code
 * everywhere (make test runs the unit tests so, to cover the Cortex-M3's paths). */
#if (defined(__SSE2__) || defined(__ARM_NEON) || defined(__ALTIVEC__)) && !defined(ARREST_NO_SIMD)
#define AOA_VECTOR_LOOP 1
static int64_t dot_band(const int16_t *h, const int16_t *r, uint32_t n, uint32_t chunk)
{
    int64_t x = 0;
    uint32_t i;
    while (n > 0) {
        uint32_t m = n < chunk ? n : chunk;
        int32_t s = 0;
        for (i = 0; i < (m & ~7u); i++) {
            s += (int32_t)h[i] * r[i];
        }
        x += s;
        h += m;
        r += m;
        n -= m;
    }
    return x;
}
#else
#define AOA_VECTOR_LOOP 0
#endif

/* c >> s for 0 <= c < 2^63 and s <= 31, in 32-bit halves: the general 64-bit shift sequence
 * also handles shifts of 32 or more, which do not occur here. The costs' bounds are nv emax2 <
 * 2^56 (emax2 <= 2^48) and D ncl emax2 <= 2^62 (weight_den()), so shift_for() gives at most 31
 * and track_init() at most 7. */
static uint64_t shr31(uint64_t c, uint32_t s)
{
    uint32_t lo = (uint32_t)c;
    uint32_t hi = (uint32_t)(c >> 32);
    return (uint64_t)(hi >> s) << 32 | (lo >> s | hi << (31 - s) << 1);
}

static void track_init(track_t *t, uint64_t bound)
{
    memset(t, 0, sizeof(*t));
    t->best = INT64_MAX;
    while ((bound >> t->sum_shift) > (uint64_t)INT64_MAX / N) {
        t->sum_shift++;
    }
}

static AOA_INLINE void track_add(track_t *t, uint32_t b, int64_t c)
{
    if (t->want_right) {
        t->right = c;
        t->want_right = 0;
    }
    if (b == 0) {
        t->first = c;
    }
    if (c < t->best) {
        t->best = c;
        t->arg = b;
        t->left = t->prev; /* for b = 0 fixed at the end */
        t->want_right = 1;
    }
    t->prev = c;
    t->sum += t->sum_shift == 0 ? c : (int64_t)shr31((uint64_t)c, t->sum_shift);
}

static void track_end(track_t *t)
{
    if (t->arg == 0) {
        t->left = t->prev; /* cost at N - 1 */
    }
    if (t->want_right) {
        t->right = t->first; /* best at N - 1: its right neighbour is bin 0 */
    }
}

/* Quality figures of a tracked curve. `stored` (the curve >> shift) gives the runner-up for the
 * margin; unit converts a cost to dB^2 per unit weight. */
static void summarise_fast(const track_t *t, const uint32_t *stored, uint32_t shift, int refine,
                           arrest_real_t unit, curve_summary_t *s)
{
    uint32_t b;
    uint32_t runner = UINT32_MAX;
    arrest_real_t cmin = (arrest_real_t)t->best;
    arrest_real_t cmean = (arrest_real_t)t->sum * (arrest_real_t)((int64_t)1 << t->sum_shift) /
                          (arrest_real_t)N;
    int have_runner = stored != NULL && N > 2 * ARREST_AOA_MARGIN_BINS + 1;
    if (have_runner) {
        /* the bins more than ARREST_AOA_MARGIN_BINS from the minimum: arg + M + 1 on, N - 2M - 1
         * of them round the circle */
        uint32_t n = N - 2 * ARREST_AOA_MARGIN_BINS - 1;
#if AOA_SSE2 && ARREST_AOA_X86
        if (arrest_aoa_simd_level() >= ARREST_SIMD_AVX2) {
            runner = arrest_aoa_runner_avx2(stored, t->arg, ARREST_AOA_MARGIN_BINS);
            n = 0;
        }
#endif
        for (b = (t->arg + ARREST_AOA_MARGIN_BINS + 1) % N; b < N && n > 0; b++, n--) {
            runner = stored[b] < runner ? stored[b] : runner;
        }
        for (b = 0; n > 0; b++, n--) {
            runner = stored[b] < runner ? stored[b] : runner;
        }
    }
    arrest_aoa_figures(s, t->arg, cmin, cmean, have_runner,
                       (arrest_real_t)((uint64_t)runner << shift), refine, (arrest_real_t)t->left,
                       (arrest_real_t)t->right);
    s->cmin = cmin * unit;
    s->cmean = cmean * unit;
}

/* (inlined in the two cluster walks: a call per valid bin cost the Cortex-M3 8 instructions) */
static AOA_INLINE int32_t q7_of(const arrest_sweep_t *sweep, uint32_t i)
{
    /* round(128 * sum / count), half away from zero */
    int32_t num = 256 * sweep->sum[i];
    int32_t den = 2 * (int32_t)sweep->count[i];
    if (den == 2) {
        return 128 * sweep->sum[i]; /* one sample: no division */
    }
    return (num >= 0) ? (num + den / 2) / den : -((-num + den / 2) / den);
}

/* The costs of two neighbouring bearings b, b + 1 from the packed sample records (one pass over
 * the records serves both: each record is loaded and unpacked once, and the per-group work is
 * shared). The records come in groups (clusters of one length L_m, ascending); T_m, the running
 * sum of (2 r' - g)^2 up to the end of group m, gives eq. (9)'s cost c1 = T_M and eq. (10)'s
 * c2 = sum_m w_m (T_m - T_(m-1)) = sum_m dw[m] T_m with dw[m] = w_m - w_(m+1) >= 0
 * (w_(M+1) = 0), one multiply per group and bearing (skipped when dw is NULL). A record is
 * (-r') << 16 | offset with r' in 1/128 dB, and g0 the pattern row of bearing b (g0 + 1 that of
 * b + 1; g_q holds the pattern twice, so b + 1 = N reads inside it), so
 * e = g0[offset] + 2 (-r') = g - 2 r' in 1/256 dB, |e| < 2^16, e^2 < 2^31. Unrolled by four with
 * each group's remainder entered in the middle of the loop (Duff's device): the compiler at -Os
 * would not unroll, and a remainder loop per group costs more than the group's samples when the
 * clusters are short. c[0], c[1]: c1, c2 of b; c[2], c[3]: those of b + 1. */
#define AOA_STEP2()                                                \
    do {                                                           \
        uint32_t r_ = *p++;                                        \
        uint32_t o_ = r_ & 0xFFFFu;                                \
        int32_t n_ = (int32_t)(r_ >> 15);                          \
        int32_t e0_ = g0[o_] + n_;                                 \
        int32_t e1_ = g1[o_] + n_;                                 \
        t0 += (int64_t)e0_ * e0_;                                  \
        t1 += (int64_t)e1_ * e1_;                                  \
    } while (0)

#if !AOA_ARMV7M_ASM
static AOA_NOINLINE void costs_at2(const int16_t *g0, const uint32_t *rec, const uint16_t *cnt,
                                   const uint32_t *dw, uint32_t ncls, int64_t c[4])
{
    const int16_t *g1 = g0 + 1;
    const uint32_t *p = rec;
    int64_t t0 = 0;
    int64_t t1 = 0;
    uint32_t m;
    c[1] = 0;
    c[3] = 0;
    for (m = 0; m < ncls; m++) {
        uint32_t n = cnt[m]; /* >= 1: a group is never empty */
        const uint32_t *end = p + n;
        switch (n & 3u) {
        case 0:
            do {
                AOA_STEP2();
                /* fall through */
            case 3:
                AOA_STEP2();
                /* fall through */
            case 2:
                AOA_STEP2();
                /* fall through */
            case 1:
                AOA_STEP2();
            } while (p != end);
            break;
        default:
            break;
        }
        if (dw != NULL) {
            /* through memory: the unrolled loop above needs every register */
            c[1] = (int64_t)((uint64_t)c[1] + (uint64_t)t0 * dw[2 * m]);
            c[3] = (int64_t)((uint64_t)c[3] + (uint64_t)t1 * dw[2 * m]);
        }
    }
    c[0] = t0;
    c[2] = t1;
}
#endif
#undef AOA_STEP2

#if AOA_ARMV7M_ASM
/* one record for the four bearings: e = g[offset + j] + 2 (-r'), T_j += e^2 */
#define AOA_REC4 \
    "ldr %[r], [%[p]], #4\n\t" \
    "uxth %[q], %[r]\n\t" \
    "add %[q], %[g], %[q], lsl #1\n\t" \
    "ldrsh %[e], [%[q]]\n\t" \
    "add %[e], %[e], %[r], lsr #15\n\t" \
    "smlal %[t0l], %[t0h], %[e], %[e]\n\t" \
    "ldrsh %[e], [%[q], #2]\n\t" \
    "add %[e], %[e], %[r], lsr #15\n\t" \
    "smlal %[t1l], %[t1h], %[e], %[e]\n\t" \
    "ldrsh %[e], [%[q], #4]\n\t" \
    "add %[e], %[e], %[r], lsr #15\n\t" \
    "smlal %[t2l], %[t2h], %[e], %[e]\n\t" \
    "ldrsh %[e], [%[q], #6]\n\t" \
    "add %[e], %[e], %[r], lsr #15\n\t" \
    "smlal %[t3l], %[t3h], %[e], %[e]\n\t"
/* The same costs for four bearings b .. b + 3 a pass, on ARMv7-M in assembly (the compiler keeps
 * part of the state on the stack): the four 64-bit running sums T of eq. (9) in eight registers
 * (one multiply-accumulate per record and bearing, as costs_at2), the groups walked inside the
 * loop (their counts, weights and the costs through memory operands), and eq. (10)'s
 * c2 += dw[m] T_m as one 32 x 32 + 64 multiply-accumulate plus one multiply per bearing and group
 * (T dw modulo 2^64; dw is never NULL: zeros when that curve is not needed). Every register holds
 * a value of the loop: the per-group work of two bearings is shared by four. ncls >= 1 and every
 * group has a record (arrest_aoa_estimate_ws refuses a sweep without a cluster); c[2 j],
 * c[2 j + 1]: c1, c2 of bearing b + j. */
#define AOA_NB 4
static AOA_NOINLINE void costs_at4(const int16_t *g0, const uint32_t *rec, const uint32_t *grp,
                                   int64_t c[8])
{
    const uint32_t *p = rec;
    const uint32_t *grpp = grp;
    int64_t *cp = c;
    uint32_t t0l;
    uint32_t t0h;
    uint32_t t1l;
    uint32_t t1h;
    uint32_t t2l;
    uint32_t t2h;
    uint32_t t3l;
    uint32_t t3h;
    uint32_t r_;
    uint32_t q_;
    uint32_t e_;
    uint32_t end_;
    c[1] = 0;
    c[3] = 0;
    c[5] = 0;
    c[7] = 0;
    /* volatile: its results are the stores to c, which the outputs do not show */
    __asm__ volatile(
        "mov %[t0l], #0\n\t"
        "mov %[t0h], %[t0l]\n\t"
        "mov %[t1l], %[t0l]\n\t"
        "mov %[t1h], %[t0l]\n\t"
        "mov %[t2l], %[t0l]\n\t"
        "mov %[t2h], %[t0l]\n\t"
        "mov %[t3l], %[t0l]\n\t"
        "mov %[t3h], %[t0l]\n\t"
        "1:\n\t"
        "ldr %[q], %[grpp]\n\t"
        "ldr %[r], [%[q]], #8\n\t"
        "cmp %[r], #0\n\t"
        "beq 5f\n\t"
        "str %[q], %[grpp]\n\t"
        "add %[end], %[p], %[r], lsl #2\n\t"
        "tst %[r], #1\n\t"
        "bne 3f\n\t"
        "2:\n\t"
        AOA_REC4
        "3:\n\t"
        AOA_REC4
        "cmp %[p], %[end]\n\t"
        "bne 2b\n\t"
        "ldr %[q], %[grpp]\n\t"
        "ldr %[e], [%[q], #-4]\n\t"
        "ldr %[q], %[cp]\n\t"
        "ldrd %[r], %[end], [%[q], #8]\n\t"
        "umlal %[r], %[end], %[t0l], %[e]\n\t"
        "mla %[end], %[t0h], %[e], %[end]\n\t"
        "strd %[r], %[end], [%[q], #8]\n\t"
        "ldrd %[r], %[end], [%[q], #24]\n\t"
        "umlal %[r], %[end], %[t1l], %[e]\n\t"
        "mla %[end], %[t1h], %[e], %[end]\n\t"
        "strd %[r], %[end], [%[q], #24]\n\t"
        "ldrd %[r], %[end], [%[q], #40]\n\t"
        "umlal %[r], %[end], %[t2l], %[e]\n\t"
        "mla %[end], %[t2h], %[e], %[end]\n\t"
        "strd %[r], %[end], [%[q], #40]\n\t"
        "ldrd %[r], %[end], [%[q], #56]\n\t"
        "umlal %[r], %[end], %[t3l], %[e]\n\t"
        "mla %[end], %[t3h], %[e], %[end]\n\t"
        "strd %[r], %[end], [%[q], #56]\n\t"
        "b 1b\n\t"
        "5:\n\t"
        "ldr %[q], %[cp]\n\t"
        "strd %[t0l], %[t0h], [%[q], #0]\n\t"
        "strd %[t1l], %[t1h], [%[q], #16]\n\t"
        "strd %[t2l], %[t2h], [%[q], #32]\n\t"
        "strd %[t3l], %[t3h], [%[q], #48]"
        : [p] "+r"(p), [t0l] "=&r"(t0l), [t0h] "=&r"(t0h), [t1l] "=&r"(t1l), [t1h] "=&r"(t1h),
          [t2l] "=&r"(t2l), [t2h] "=&r"(t2h), [t3l] "=&r"(t3l), [t3h] "=&r"(t3h),
          [r] "=&r"(r_), [q] "=&r"(q_), [e] "=&r"(e_), [end] "=&r"(end_), [grpp] "+m"(grpp)
        : [g] "r"(g0), [cp] "m"(cp)
        : "cc", "memory");
}
#undef AOA_REC4
/* The band path (the basic curve only) when it costs less than the sample path. Here (measured
 * by make bench-target with each path forced) the band path takes about 38,400 instructions plus
 * 325 a band bin (its correlation, four bearings at a time) and 600 a missing bin (its g^2 taken
 * off the whole pattern's), the sample path about 22,000 plus 845 a valid bin: the band path when
 * 656 + 13 band_len + 24 (N - nv) < 34 nv (the same in units of 25 instructions). */
#define AOA_BAND_CHEAPER(band_len, ncl, nv) \
    (656u + 13u * (band_len) + 24u * (N - (nv)) < 34u * (nv))
/* the group table grp (fast_t): the weight differences are zeros when eq. (10)'s curve is not
 * needed (the multiply-accumulates of zeros cost less than a test per group and pass) */
#define AOA_COSTS(g, rec, cnt, dw, grp, ncls, c) costs_at4(g, rec, grp, c)
#else
#define AOA_NB 2
#define AOA_COSTS(g, rec, cnt, dw, grp, ncls, c) costs_at2(g, rec, cnt, dw, ncls, c)
/* the band path when it costs less than the sample path (the costs of the x86 paths) */
#define AOA_BAND_CHEAPER(band_len, ncl, nv) (3u * (band_len) + 12u * (ncl) < 5u * (nv))
#endif

#define AOA_STEP(TERM)                                            \
    do {                                                          \
        uint32_t r_ = *p++;                                       \
        int32_t e_ = gb[r_ & 0xFFFFu] + (int32_t)(r_ >> 15);      \
        t += TERM(e_);                                            \
    } while (0)
#define AOA_ABS(e) ((int64_t)((e) < 0 ? -(e) : (e)))

/* the same for the L1 metric, |e| per term, not unrolled (a non-default option: small code) */
static void costs_at_l1(const int16_t *gb, const uint32_t *rec, const uint16_t *cnt,
                        const uint32_t *dw, uint32_t ncls, int64_t *c1, int64_t *c2)
{
    const uint32_t *p = rec;
    int64_t t = 0;
    uint64_t a2 = 0;
    uint32_t m;
    for (m = 0; m < ncls; m++) {
        uint32_t n = cnt[m];
        while (n-- > 0) {
            AOA_STEP(AOA_ABS);
        }
        if (dw != NULL) {
            a2 += (uint64_t)t * dw[2 * m];
        }
    }
    *c1 = t;
    *c2 = (int64_t)a2;
}
#undef AOA_ABS
#undef AOA_STEP

/* smallest right shift that brings every value <= bound below 2^32 */
static uint32_t shift_for(uint64_t bound)
{
    uint32_t s = 0;
    while ((bound >> s) >= 0xFFFFFFFFull) {
        s++;
    }
    return s;
}

/* eq. (10)'s weights 1/L for the cluster lengths L of the sweep as integers D / L over a common
 * denominator D: exact (D = the least common multiple of the lengths) when D * ncl * emax2 stays
 * below 2^62, so that no weighted cost can overflow (the usual case); otherwise D is the largest
 * power of two that keeps that bound and each weight is rounded down. */
static int64_t weight_den(const uint16_t *len_of, uint32_t ncls, uint32_t ncl, uint64_t emax2)
{
    uint64_t limit = ((uint64_t)1 << 62) / ((uint64_t)ncl * emax2);
    if (limit > ((uint64_t)1 << 31)) {
        limit = (uint64_t)1 << 31; /* the weights are 32-bit */
    }
    uint64_t d = 1;
    uint32_t m;
    for (m = 0; m < ncls && d <= limit; m++) {
        uint32_t x = (uint32_t)d; /* d <= limit <= 2^31 here */
        uint32_t y = len_of[m];
        while (y != 0) {
            uint32_t t = x % y;
            x = y;
            y = t;
        }
        d = (uint64_t)((uint32_t)d / x) * len_of[m]; /* d <= 2^31 here: a 32-bit division */
    }
    if (d <= limit) {
        return (int64_t)d;
    }
    d = 1;
    while (2 * d <= limit) {
        d *= 2;
    }
    return (int64_t)d;
}

/* the band path's missing bins at most: their offsets take the bytes of the sample path's group
 * table, which the band path does not use, and not the costs after it */
#define AOA_OM (sizeof(uint32_t) * (2 * NCLS + 1) / sizeof(bin_t))

/* What the steps of one fast estimate share. */
typedef struct {
    /* what is live at each step shares the storage (the estimate's stack frame is the deepest
     * part of the tracker's) */
    union {
        struct {
            bin_t start[NC]; /* per cluster: first bin */
            bin_t len[NC];   /* per cluster: length */
        } cl;                /* the clusters, until the costs (sample path: until the records) */
        struct {
            /* per group m: grp[2 m] its samples, grp[2 m + 1] eq. (10)'s weight D / length less
             * the next group's (0 when that curve is not needed); grp[2 ncls] = 0 */
            uint32_t grp[2 * NCLS + 1];
            int64_t c[8];      /* c1, c2 of bearings b .. b + 3 */
        } sp;                  /* the sample path, once its records are made */
        struct {
            curve_summary_t s1;
            curve_summary_t s2;
        } sum;                 /* the curves' figures, after the costs */
        bin_t om[AOA_OM];      /* the band path: the missing bins' pattern offsets (below
                                  sp.c, which the band path's costs use) */
    } u;
    int32_t *q7;        /* the bins' means in 1/128 dB, in the curve's space until the costs */
    int32_t qmax;
    int32_t qmin;
    int32_t rmax;       /* r' >= -rmax (eq. (8)), 1/128 dB */
    int32_t gmax;       /* the pattern >= -gmax, 1/256 dB */
    uint32_t nv;
    uint32_t ncl;
    uint64_t emax2;     /* the largest term, e^2 (L2) or |e| (L1) */
    uint32_t shift;
    uint32_t shift2;
    int64_t wden;
    int need1;
    int need2;
    int store2;
    int l1;
    track_t t1;
    track_t t2;
} fast_t;

/* The bins' means in 1/128 dB and their extremes; the clusters on the circle, walked from a
 * cluster start (as arrest_sweep_clusters). */
static void fast_clusters(const arrest_sweep_t *sweep, fast_t *f)
{
    int32_t *q7 = f->q7;
    uint32_t k;
    if (f->nv == N && AOA_MEANS_FAST(sweep, q7, &f->qmin, &f->qmax)) {
        f->u.cl.start[0] = 0;
        f->u.cl.len[0] = (bin_t)N;
        f->ncl = 1;
    } else if (f->nv > 0 && !(f->nv < N && AOA_CLUSTERS_FAST(sweep, q7, &f->qmin, &f->qmax,
                                                             f->u.cl.start, f->u.cl.len,
                                                             &f->ncl))) {
        /* (a sweep without gaps: no bin starts a cluster, and the walk from bin 0 makes one
         * cluster of N) */
        uint32_t start = 0;
        uint32_t i;
        int prev_valid = 0; /* bin start - 1 is missing */
        while (start < N && !(sweep->count[start] > 0 && sweep->count[(start + N - 1) % N] == 0)) {
            start++;
        }
        i = start < N ? start : 0; /* (no cluster start: n_valid disagrees with the counts) */
        for (k = 0; k < N; k++) {
            int valid = sweep->count[i] > 0;
            if (valid) {
                int32_t q = q7_of(sweep, i);
                q7[i] = q;
                f->qmax = q > f->qmax ? q : f->qmax;
                f->qmin = q < f->qmin ? q : f->qmin;
                if (!prev_valid) {
                    f->u.cl.start[f->ncl] = (bin_t)i;
                    f->u.cl.len[f->ncl] = 0;
                    f->ncl++;
                }
                f->u.cl.len[f->ncl - 1]++;
            }
            prev_valid = valid;
            i = (i + 1 == N) ? 0 : i + 1;
        }
    }
}

#if ARREST_AOA_X86
/* The band path with AVX2 (or AVX-512BW): every bearing's correlation at once; with gaps, the
 * sum G^2 of the samples per bearing, cluster by cluster from windows of the prefix sum. */
static AOA_NOINLINE void band_simd(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                                   fast_t *f, arrest_aoa_work_t *work, uint32_t lenp,
                                   uint32_t chunk)
{
    uint64_t a1[N];
    uint16_t j0[NC];
    uint16_t len[NC];
    uint32_t c = (uint32_t)(N + N / 2 - pattern->band_lo) % N;
    int wide = arrest_aoa_simd_level() >= ARREST_SIMD_AVX512;
    uint32_t m;
    if (f->nv == N) {
        arrest_aoa_band_full_avx2(pattern->band_h, lenp, pattern->floor_q, pattern->g2_prefix[N],
                                  f->q7, f->qmax,
                                  c, chunk, wide, work->s.rr, a1);
        arrest_aoa_track_stored(&f->t1, a1, f->shift, work->curve);
        return;
    }
    arrest_aoa_band_gaps_avx2(pattern->band_h, lenp, pattern->floor_q, f->q7, sweep->count,
                              f->qmax, c, chunk, wide, work->s.rr, a1);
    for (m = 0; m < f->ncl; m++) {
        /* cluster m at bearing b meets the pattern bins j0 - l + 1 .. j0, j0 = J + b (mod N) */
        j0[m] = (uint16_t)((uint32_t)(N + N / 2 - f->u.cl.start[m]) % N);
        len[m] = (uint16_t)f->u.cl.len[m];
    }
    arrest_aoa_gaps_g2_avx2(pattern->g2_prefix, j0, len, f->ncl, a1);
    arrest_aoa_track_stored(&f->t1, a1, f->shift, work->curve);
}
#endif

#if AOA_ARMV7M_ASM
#define AOA_DOT4_ASM 1
/* s[j] = sum_{i<m} h[i] * r[i + 3 - j] for j < 4 and m > 0 a multiple of 4, in 32-bit sums, on
 * ARMv7-M in assembly: per four bins four loads (the bins' h and the one new r value each) and
 * sixteen multiply-accumulates, the window of four r values rotating through w0..w3, both
 * pointers advanced by the first loads (the compiler's loop takes four instructions more). */
static AOA_INLINE void dot4_chunk(const int16_t *h, const int16_t *r, uint32_t m, int32_t *s)
{
    const int16_t *he = h + m;
    const int16_t *rp = r + 3;
    uint32_t s0;
    uint32_t s1;
    uint32_t s2;
    uint32_t s3;
    uint32_t w0;
    uint32_t w1;
    uint32_t w2;
    uint32_t w3;
    uint32_t v;
    __asm__("ldrsh %[w0], [%[rp], #-6]\n\t"
            "ldrsh %[w1], [%[rp], #-4]\n\t"
            "ldrsh %[w2], [%[rp], #-2]\n\t"
            "mov %[s0], #0\n\t"
            "mov %[s1], %[s0]\n\t"
            "mov %[s2], %[s0]\n\t"
            "mov %[s3], %[s0]\n\t"
            "1:\n\t"
            "ldrsh %[v], [%[h]], #8\n\t"
            "ldrsh %[w3], [%[rp]], #8\n\t"
            "mla %[s3], %[v], %[w0], %[s3]\n\t"
            "mla %[s2], %[v], %[w1], %[s2]\n\t"
            "mla %[s1], %[v], %[w2], %[s1]\n\t"
            "mla %[s0], %[v], %[w3], %[s0]\n\t"
            "ldrsh %[v], [%[h], #-6]\n\t"
            "ldrsh %[w0], [%[rp], #-6]\n\t"
            "mla %[s3], %[v], %[w1], %[s3]\n\t"
            "mla %[s2], %[v], %[w2], %[s2]\n\t"
            "mla %[s1], %[v], %[w3], %[s1]\n\t"
            "mla %[s0], %[v], %[w0], %[s0]\n\t"
            "ldrsh %[v], [%[h], #-4]\n\t"
            "ldrsh %[w1], [%[rp], #-4]\n\t"
            "mla %[s3], %[v], %[w2], %[s3]\n\t"
            "mla %[s2], %[v], %[w3], %[s2]\n\t"
            "mla %[s1], %[v], %[w0], %[s1]\n\t"
            "mla %[s0], %[v], %[w1], %[s0]\n\t"
            "ldrsh %[v], [%[h], #-2]\n\t"
            "ldrsh %[w2], [%[rp], #-2]\n\t"
            "mla %[s3], %[v], %[w3], %[s3]\n\t"
            "mla %[s2], %[v], %[w0], %[s2]\n\t"
            "mla %[s1], %[v], %[w1], %[s1]\n\t"
            "mla %[s0], %[v], %[w2], %[s0]\n\t"
            "cmp %[h], %[he]\n\t"
            "bne 1b"
            : [h] "+r"(h), [rp] "+r"(rp), [s0] "=&r"(s0), [s1] "=&r"(s1), [s2] "=&r"(s2),
              [s3] "=&r"(s3), [w0] "=&r"(w0), [w1] "=&r"(w1), [w2] "=&r"(w2), [w3] "=&r"(w3),
              [v] "=&r"(v)
            : [he] "r"(he)
            : "cc", "memory");
    s[0] = (int32_t)s0;
    s[1] = (int32_t)s1;
    s[2] = (int32_t)s2;
    s[3] = (int32_t)s3;
}
#else
#define AOA_DOT4_ASM 0
#endif

/* one bin of dot_band4()'s portable loop: h[i] times the window a (bearing 3) .. d (bearing 0),
 * d first loaded with r[i + 3] */
#define AOA_DOT4_STEP(i, a, b, c, d) \
    do {                             \
        int32_t v_ = h[i];           \
        d = r[(i) + 3];              \
        s3 += v_ * (a);              \
        s2 += v_ * (b);              \
        s1 += v_ * (c);              \
        s0 += v_ * (d);              \
    } while (0)

/* x[2 j] = sum_{i<n} h[i] * r[i + 3 - j] for j < 4: the band's correlation at four neighbouring
 * bearings, in 32-bit partial sums of at most `chunk` terms as dot_band() (chunk > 0: the band
 * path is not taken otherwise). Without SIMD in one pass: each h[i] and each r value is loaded
 * once for four products (a window of four r values rotates through the registers), about 1.6
 * instructions a product on the Cortex-M3 against 3.6 for one bearing at a time. */
static AOA_NOINLINE void dot_band4(const int16_t *h, const int16_t *r, uint32_t n, uint32_t chunk,
                                   int64_t *x)
{
#if AOA_VECTOR_LOOP
    uint32_t j;
    for (j = 0; j < 4; j++) {
        x[2 * j] = dot_band(h, r + 3 - j, n, chunk);
    }
#elif AOA_DOT4_ASM
    x[0] = x[2] = x[4] = x[6] = 0;
    while (n > 0) {
        uint32_t m = n < chunk ? n : chunk;
        int32_t s[4];
        dot4_chunk(h, r, m, s);
        x[0] += s[0];
        x[2] += s[1];
        x[4] += s[2];
        x[6] += s[3];
        h += m;
        r += m;
        n -= m;
    }
#else
    int32_t r0 = r[0];
    int32_t r1 = r[1];
    int32_t r2 = r[2];
    int32_t r3;
    x[0] = x[2] = x[4] = x[6] = 0;
    while (n > 0) {
        uint32_t m = n < chunk ? n : chunk;
        const int16_t *he = h + m;
        int32_t s0 = 0;
        int32_t s1 = 0;
        int32_t s2 = 0;
        int32_t s3 = 0;
        /* r0, r1, r2 hold r[0], r[1], r[2] on entry to each step of four; step i loads h[i] and
         * r[i + 3] into the register that r[i - 1] left */
        while (h < he) {
            AOA_DOT4_STEP(0, r0, r1, r2, r3);
            AOA_DOT4_STEP(1, r1, r2, r3, r0);
            AOA_DOT4_STEP(2, r2, r3, r0, r1);
            AOA_DOT4_STEP(3, r3, r0, r1, r2);
            h += 4;
            r += 4;
        }
        x[0] += s0;
        x[2] += s1;
        x[4] += s2;
        x[6] += s3;
        n -= m;
    }
#endif
}
#undef AOA_DOT4_STEP

/* e[2 j] = sum_{m<n} g[o[m] + j]^2 for j < 4: the missing bins' g^2 at four neighbouring bearings
 * (its own function: a tight loop with its sums in registers) */
static AOA_NOINLINE void sum_sq4(const int16_t *g, const bin_t *o, uint32_t n, int64_t *e)
{
    int64_t s0 = 0;
    int64_t s1 = 0;
    int64_t s2 = 0;
    int64_t s3 = 0;
    const bin_t *end = o + n;
    while (o < end) {
        const int16_t *q = g + *o++;
        int32_t v = q[0];
        s0 += (int64_t)v * v;
        v = q[1];
        s1 += (int64_t)v * v;
        v = q[2];
        s2 += (int64_t)v * v;
        v = q[3];
        s3 += (int64_t)v * v;
    }
    e[0] = s0;
    e[2] = s1;
    e[4] = s2;
    e[6] = s3;
}

/* The band path's partial sums: every product h * r' is in [-gmax * rmax, 0] (gmax, rmax > 0),
 * so sums of `chunk` terms fit 32 bits; a multiple of 8, 0 when not even 8 do (the band path is
 * then not taken). */
static uint32_t band_chunk(const fast_t *f)
{
    uint64_t maxprod = (uint64_t)f->gmax * (uint64_t)f->rmax;
    uint32_t chunk = (uint32_t)(((uint64_t)INT32_MAX / maxprod) & ~(uint64_t)7u);
    return chunk > 0xFFFFu ? 0xFFF8u : chunk;
}

/* Basic curve only, dense sweep: the cross-correlation runs over the pattern's band above its
 * floor, the floor's share being floor * sum(R). The samples are laid out by bin (0 where
 * missing); sum G^2 is the whole pattern's less the missing bins' terms, and
 * 4 sum R^2 + sum G^2 - 4 sum R G = sum (2R - G)^2, the same exact integers as the sample path
 * (R in 1/128 dB, G in 1/256 dB). The layout: rr the samples in reverse, twice over, and om the
 * missing bins' pattern offsets (as a record's; the clusters are not needed after this, and om
 * shares their storage). Returns the missing bins' count; *base what every bearing's cost
 * shares, 4 sum R^2 + sum G^2 (the whole pattern's) - 4 floor sum R. */
static AOA_NOINLINE uint32_t band_prep(const arrest_sweep_t *sweep,
                                       const arrest_pattern_t *pattern, fast_t *f, int16_t *rr,
                                       int64_t *base)
{
    const int32_t *q7 = f->q7;
    int32_t sum_r = 0; /* |r| <= rmax < 2^15 a bin */
    uint64_t sum_r2 = 0;
    uint32_t k;
    uint32_t nm = 0;
    for (k = 0; k < N; k++) {
        int32_t r = (sweep->count[k] > 0) ? q7[k] - f->qmax : 0;
        sum_r += r;
        sum_r2 += (uint32_t)(r * r);
        rr[N - 1 - k] = (int16_t)r;
        if (sweep->count[k] == 0) {
            f->u.om[nm++] = (bin_t)arrest_aoa_offset(k);
        }
    }
    for (k = N; k < 2 * N + 8; k++) {
        rr[k] = rr[k - N];
    }
    *base = 4 * (int64_t)sum_r2 + pattern->g2_prefix[N] - 4 * ((int64_t)pattern->floor_q * sum_r);
    return nm;
}

/* The band layout's costs of bearings b .. b + 3 (b a multiple of 4) into c[2 j], c[2 j + 1]
 * holding the missing bins' g^2 on the way. Bearing b meets the samples from
 * k0 = (b + N + N/2 - band_lo) mod N on: band bin band_lo + i meets sample k0 - i, which is
 * rr[N - 1 - k0 + i], so the four bearings read rr from N - 1 - k0 - 3 on (N further on where
 * that is negative: rr holds the samples twice, and the reads end by 2N + 2). */
static AOA_INLINE void band_costs4(const arrest_pattern_t *pattern, const fast_t *f,
                                   const int16_t *rr, uint32_t b, uint32_t chunk, uint32_t nm,
                                   int64_t base, int64_t *c)
{
    uint32_t lo = N - 1 - (b + N + N / 2 - (uint32_t)pattern->band_lo) % N;
    uint32_t j;
    lo = lo < 3 ? lo + N : lo;
    dot_band4(pattern->band_h, &rr[lo - 3], ((uint32_t)pattern->band_len + 7u) & ~7u, chunk, c);
    sum_sq4(&pattern->g_q[b], f->u.om, nm, c + 1);
    for (j = 0; j < 8; j += 2) {
        c[j] = base - c[j + 1] - 4 * c[j];
    }
}

/* The clusters sorted by length in place (an insertion sort, stable: clusters of one length keep
 * their order; the sample path's records and pairs are made from them, the last use of the
 * clusters' storage). A group is then a run of equal lengths. */
static void sort_clusters(fast_t *f)
{
    bin_t *st = f->u.cl.start;
    bin_t *ln = f->u.cl.len;
    uint32_t c;
    for (c = 1; c < f->ncl; c++) {
        bin_t l = ln[c];
        bin_t s0 = st[c];
        uint32_t i = c;
        for (; i > 0 && ln[i - 1] > l; i--) {
            ln[i] = ln[i - 1];
            st[i] = st[i - 1];
        }
        ln[i] = l;
        st[i] = s0;
    }
}

/* One record per valid sample, grouped by cluster length (ascending): (-r') << 16 | offset. The
 * groups' lengths and sample counts; returns the number of groups. */
static uint32_t fast_records(fast_t *f, uint32_t *rec, uint16_t *cls_len, uint16_t *cls_cnt)
{
    const bin_t *st = f->u.cl.start;
    const bin_t *ln = f->u.cl.len;
    uint32_t m = 0; /* the group of cluster c (the sweep has a cluster: arrest_aoa_estimate_ws) */
    uint32_t c;
    uint32_t k;
    sort_clusters(f);
    cls_len[0] = ln[0];
    cls_cnt[0] = 0;
    for (c = 0; c < f->ncl; c++) {
        uint32_t len = ln[c];
        uint32_t bin = st[c];
        if (len != cls_len[m]) {
            cls_len[++m] = (uint16_t)len;
            cls_cnt[m] = 0;
        }
        cls_cnt[m] = (uint16_t)(cls_cnt[m] + len);
        for (k = 0; k < len; k++) {
            uint32_t rneg = (uint32_t)(f->qmax - f->q7[bin]);
            /* pattern index of (beta_b - phi_bin) = b + (N/2 - bin) mod N */
            uint32_t off = arrest_aoa_offset(bin);
            *rec++ = (rneg << 16) | off;
            bin = (bin + 1 == N) ? 0 : bin + 1;
        }
    }
    return m + 1;
}

#if AOA_SSE2
/* The curves of the costs every bearing at once gave: tracked, and the reported one stored. */
static void track_costs(fast_t *f, arrest_aoa_work_t *work, const uint64_t *a1, const uint64_t *a2)
{
    if (f->need1) {
        arrest_aoa_track_stored(&f->t1, a1, f->shift, f->store2 ? NULL : work->curve);
    }
    if (f->need2) {
        arrest_aoa_track_stored(&f->t2, a2, f->shift2, f->store2 ? work->curve : NULL);
    }
}

/* Pairs of records per 32-bit lane sum of the SIMD correlations: each adds at most 2 emax2. */
static uint32_t pairs_per_sum(const fast_t *f)
{
    uint64_t per = (uint64_t)UINT32_MAX / (2 * f->emax2);
    return per > 0xFFFFu ? 0xFFFFu : (uint32_t)per;
}

/* Every bearing's costs at once with SSE2, the same exact integers as costs_at(). */
static void fast_samples_simd(const arrest_pattern_t *pattern, fast_t *f, arrest_aoa_work_t *work,
                              const uint16_t *cls_cnt, const uint32_t *cls_w, uint32_t ncls)
{
    uint64_t a1[N] __attribute__((aligned(16)));
    uint64_t a2[N] __attribute__((aligned(16)));
    arrest_aoa_costs_all_sse2(pattern->g_q, work->s.rec, cls_cnt, f->need2 ? cls_w : NULL, ncls,
                              pairs_per_sum(f), a1, a2);
    track_costs(f, work, a1, a2);
}
#endif

#if ARREST_AOA_X86
/* The sample path with AVX2 or AVX-512BW (hosts only: the records of the other paths are not
 * made). The clusters in ascending order of length, the groups of equal length and eq. (10)'s
 * weights as fast_costs() computes them, then the correlation straight from the clusters
 * (arrest_aoa_samples_avx2, arrest_aoa_samples_avx512). */
static AOA_NOINLINE void fast_samples_avx2(const arrest_pattern_t *pattern, fast_t *f,
                                           arrest_aoa_work_t *work)
{
    uint64_t a1[ARREST_AOA_WIDE_BINS] __attribute__((aligned(64)));
    uint64_t a2[ARREST_AOA_WIDE_BINS] __attribute__((aligned(64)));
    uint16_t cls_len[NCLS] = { 0 };
    uint32_t cls_w[NCLS];
    uint32_t ncls = 0;
    uint32_t c;
    uint32_t m;
    sort_clusters(f);
    for (c = 0; c < f->ncl; c++) {
        if (c == 0 || f->u.cl.len[c] != f->u.cl.len[c - 1]) {
            cls_len[ncls++] = f->u.cl.len[c];
        }
    }
    if (f->need2) {
        f->wden = weight_den(cls_len, ncls, f->ncl, f->emax2);
        for (m = 0; m < ncls; m++) {
            cls_w[m] = (uint32_t)(f->wden / cls_len[m]);
        }
        f->shift2 = shift_for((uint64_t)f->ncl * (uint64_t)f->wden * f->emax2);
        track_init(&f->t2, (uint64_t)f->ncl * (uint64_t)f->wden * f->emax2);
    }
    if (arrest_aoa_simd_level() >= ARREST_SIMD_AVX512) {
        arrest_aoa_samples_avx512(pattern->g_q, f->q7, f->qmax, f->u.cl.start, f->u.cl.len,
                                  f->ncl, f->need2 ? cls_w : NULL, pairs_per_sum(f), a1, a2);
    } else {
        arrest_aoa_samples_avx2(pattern->g_q, f->q7, f->qmax, f->u.cl.start, f->u.cl.len,
                                f->ncl, f->need2 ? cls_w : NULL, pairs_per_sum(f), a1, a2);
    }
    track_costs(f, work, a1, a2);
}
#endif

/* The costs of every bearing, four (AOA_NB) a pass, by the band layout (band_prep(),
 * band_costs4()) or by the sample records: for every bearing the partial sums S_m of the groups
 * give eq. (9)'s cost sum_m S_m and eq. (10)'s cost D * sum_m S_m / L_m (costs_at4, costs_at2,
 * arrest_aoa_costs_all_sse2); tracked, and the reported curve stored. chunk: the band path's
 * 32-bit partial sums' length (band_chunk()), 0 for the sample path. */
/* (not inlined: its frame stays off the estimate's; docs/performance.md) */
static AOA_NOINLINE void fast_costs(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                                    fast_t *f, arrest_aoa_work_t *work, uint32_t chunk)
{
    uint16_t cls_len[NCLS]; /* per group of equal cluster length: the length */
    uint16_t cls_cnt[NCLS]; /* per group: its samples */
    uint32_t *grp = f->u.sp.grp; /* (the clusters' storage, once the records are made) */
#if AOA_SSE2
    uint32_t cls_w[NCLS];   /* per group: eq. (10)'s weight D / length */
#endif
    uint32_t *rec = work->s.rec;
    uint32_t ncls = 0;
    uint32_t m;
    uint32_t b;
    uint32_t nb;
    uint32_t nm = 0;
    int64_t base = 0;
    if (chunk > 0) {
#if ARREST_AOA_X86
        if (arrest_aoa_simd_level() >= ARREST_SIMD_AVX2) {
            band_simd(sweep, pattern, f, work, ((uint32_t)pattern->band_len + 7u) & ~7u, chunk);
            return;
        }
#endif
        nm = band_prep(sweep, pattern, f, work->s.rr, &base);
    } else {
#if ARREST_AOA_X86
        if (!f->l1 && 2 * f->rmax < 32768 && arrest_aoa_simd_level() >= ARREST_SIMD_AVX2) {
            fast_samples_avx2(pattern, f, work);
            return;
        }
#endif
        ncls = fast_records(f, rec, cls_len, cls_cnt);
        if (f->need2) {
            f->wden = weight_den(cls_len, ncls, f->ncl, f->emax2);
            for (m = 0; m < ncls; m++) {
                /* the weights fall with the length, also when rounded down (wden <= 2^31: the
                 * division in 32 bits, one instruction instead of a 64-bit library call) */
                uint32_t d = (uint32_t)f->wden;
                grp[2 * m + 1] = d / cls_len[m] - (m + 1 < ncls ? d / cls_len[m + 1] : 0u);
#if AOA_SSE2
                cls_w[m] = (uint32_t)(f->wden / cls_len[m]);
#endif
            }
            /* c2 <= sum over clusters of L * emax2 * D / L = ncl * D * emax2 */
            f->shift2 = shift_for((uint64_t)f->ncl * (uint64_t)f->wden * f->emax2);
            track_init(&f->t2, (uint64_t)f->ncl * (uint64_t)f->wden * f->emax2);
        }
#if AOA_SSE2
        if (!f->l1 && 2 * f->rmax < 32768 && AOA_LEVEL() >= ARREST_SIMD_SSE2) {
            fast_samples_simd(pattern, f, work, cls_cnt, cls_w, ncls);
            return;
        }
#endif
        for (m = 0; m < ncls; m++) {
            grp[2 * m] = cls_cnt[m];
            grp[2 * m + 1] = f->need2 ? grp[2 * m + 1] : 0u;
        }
        grp[2 * ncls] = 0;
    }
    for (b = 0; b < N; b += nb) {
        /* c[2 j], c[2 j + 1]: eq. (9)'s and eq. (10)'s costs of bearing b0 + j; the last pass
         * of an N not a multiple of AOA_NB starts at N - AOA_NB and keeps the bearings from b */
        int64_t *c = f->u.sp.c;
        uint32_t b0 = b;
        uint32_t j;
        nb = 1;
        if (chunk > 0) {
            band_costs4(pattern, f, work->s.rr, b, chunk, nm, base, c);
            nb = 4;
        } else if (f->l1) {
            costs_at_l1(&pattern->g_q[b], rec, cls_cnt, f->need2 ? grp + 1 : NULL, ncls, &c[0],
                        &c[1]);
        } else {
            b0 = b + AOA_NB <= N ? b : N - AOA_NB;
            AOA_COSTS(&pattern->g_q[b0], rec, cls_cnt, f->need2 ? grp + 1 : NULL, grp, ncls, c);
            nb = b0 + AOA_NB - b;
        }
        for (j = b - b0; j < b - b0 + nb; j++) {
            if (f->need1) {
                track_add(&f->t1, b0 + j, c[2 * j]);
            }
            if (f->need2) {
                track_add(&f->t2, b0 + j, c[2 * j + 1]);
            }
            work->curve[b0 + j] = f->store2 ? (uint32_t)shr31((uint64_t)c[2 * j + 1], f->shift2)
                                            : (uint32_t)shr31((uint64_t)c[2 * j], f->shift);
        }
    }
}

/* Which curves eq. (11) needs, the integer bounds, the trackers. */
static void fast_plan(const arrest_pattern_t *pattern, const arrest_aoa_config_t *cfg, fast_t *f,
                      arrest_real_t lam, arrest_real_t mu, arrest_real_t *a)
{
    /* eq. (11): theta^1 alone when lambda_a > mu_a (this includes a sweep without gaps) */
    f->need1 = cfg->method != ARREST_AOA_CLUSTER;
    f->need2 = cfg->method == ARREST_AOA_CLUSTER ||
               (cfg->method == ARREST_AOA_WEIGHTED && !(lam > mu));
    if (f->need1 && f->need2) {
        *a = lam / mu;
    }
    /* the curve whose figures are reported is stored for its runner-up */
    f->store2 = f->need2 && !(f->need1 && *a >= ARREST_R(0.5));
    /* r' = r - max(r) (eq. (8)) in 1/128 dB: r' >= -rmax; the pattern >= floor_q = -gmax */
    f->rmax = f->qmax - f->qmin;
    f->gmax = -(int32_t)pattern->floor_q;
    /* |2 r' - g| <= max(2 rmax, gmax): both are <= 0 */
    f->emax2 = (uint64_t)(2 * f->rmax > f->gmax ? 2 * f->rmax : f->gmax);
    f->emax2 = f->l1 ? f->emax2 : f->emax2 * f->emax2;
    f->shift = shift_for((uint64_t)f->nv * f->emax2);
    track_init(&f->t1, (uint64_t)f->nv * f->emax2);
    track_init(&f->t2, 0);
}

/* Back to dB^2 (dB for L1) per unit weight, as the reference reports (costs are in
 * (1/256 dB)^2, 1/256 dB); the figures of each curve. */
static void fast_summaries(const fast_t *f, const arrest_aoa_config_t *cfg,
                           const arrest_aoa_work_t *work, arrest_aoa_result_t *res,
                           curve_summary_t *s1, curve_summary_t *s2)
{
    /* 1/256 or 1/65536, constants (exact) */
    arrest_real_t unit = f->l1 ? ARREST_R(1.0 / 256.0) : ARREST_R(1.0 / 65536.0);
    if (f->need1) {
        summarise_fast(&f->t1, f->store2 ? NULL : work->curve, f->shift, cfg->refine,
                       unit / (arrest_real_t)f->nv, s1);
        res->basic_deg = s1->angle_deg;
    }
    if (f->need2) {
        /* t2 runs on c2 = D * sum_m S_m / L_m */
        arrest_real_t u2 = unit / (arrest_real_t)f->wden / (arrest_real_t)f->ncl;
        summarise_fast(&f->t2, f->store2 ? work->curve : NULL, f->shift2, cfg->refine, u2, s2);
        res->cluster_deg = s2->angle_deg;
    }
}

arrest_err_t arrest_aoa_estimate_ws(const arrest_sweep_t *sweep, const arrest_pattern_t *pattern,
                                    const arrest_aoa_config_t *cfg, arrest_aoa_work_t *work,
                                    arrest_aoa_result_t *res)
{
    fast_t f;
    arrest_real_t step = ARREST_R(ARREST_SWEEP_STEP_DEG);
    arrest_real_t lam;
    arrest_real_t mu;
    arrest_real_t a = ARREST_R(1.0);
    arrest_real_t dummy;
    arrest_err_t err;

    err = arrest_aoa_begin(res, sweep, pattern, &cfg);
    if (err != ARREST_OK) {
        return err;
    }
    if (work == NULL) {
        return ARREST_ERR_NULL;
    }
    if (!arrest_aoa_cfg_valid(cfg)) {
        return ARREST_ERR_PARAM;
    }
    f.l1 = cfg->metric == ARREST_METRIC_L1;
    f.nv = sweep->n_valid;
    f.ncl = 0;
    f.qmax = INT32_MIN;
    f.qmin = INT32_MAX;
    f.wden = 1;
    f.shift2 = 0;
    f.q7 = (int32_t *)work->curve;
    fast_clusters(sweep, &f);
    res->n_valid = (uint16_t)f.nv;
    res->n_clusters = (uint16_t)f.ncl;
    lam = f.ncl ? (arrest_real_t)f.nv / (arrest_real_t)f.ncl : ARREST_R(0.0);
    mu = (f.ncl && f.nv < N) ? (arrest_real_t)(N - f.nv) / (arrest_real_t)f.ncl : ARREST_R(0.0);
    res->mean_cluster_deg = lam * step;
    res->mean_gap_deg = mu * step;
    if (f.nv == 0 || f.ncl == 0) {
        return ARREST_ERR_EMPTY; /* ncl 0: n_valid counts samples the bins do not hold */
    }
    if (f.nv < ARREST_AOA_MIN_VALID) {
        return ARREST_ERR_TOO_FEW;
    }
    if (f.qmax == f.qmin) {
        /* equal on the 1/128 dB grid: flat unless the means differ by less than that, which
         * the floating-point check decides, as in the reference */
        err = arrest_aoa_check_sweep(sweep, &dummy);
        if (err != ARREST_OK) {
            return err;
        }
    }
    fast_plan(pattern, cfg, &f, lam, mu, &a);
    /* the band path (its layout holds up to AOA_OM missing bins and 16-bit samples) by its 32-bit
     * sums' length, the sample path by 0 */
    fast_costs(sweep, pattern, &f, work,
               !f.l1 && !f.need2 && AOA_BAND_CHEAPER((uint32_t)pattern->band_len, f.ncl, f.nv) &&
                       N - f.nv <= AOA_OM && f.rmax < 32768
                   ? band_chunk(&f)
                   : 0u);
    track_end(&f.t1);
    track_end(&f.t2);
    memset(&f.u.sum, 0, sizeof(f.u.sum));
    fast_summaries(&f, cfg, work, res, &f.u.sum.s1, &f.u.sum.s2);
    arrest_aoa_finish(res, cfg, f.need1, f.need2, a, &f.u.sum.s1, &f.u.sum.s2);
    return ARREST_OK;
}
