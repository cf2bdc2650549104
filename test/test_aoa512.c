/*
 * The AVX-512 kernels beside the AVX2 ones, against plain scalar computations of their contracts.
 *
 * The sample correlation's kernel (src/cane/aoa_samples_kernel.h) at both widths against a plain
 * scalar computation of its contract: c1[b] = the sum over the records of e^2, e = g_q[o + b] +
 * 2 (qmax - q7[bin]), o the record's pattern offset; c2[b] = sum_m w[m] * (group m's e^2) (modulo
 * 2^64, as the kernel's 64-bit sums). Random clusters, means, patterns, weights and segment sizes
 * `per` down to one pair a segment.
 *
 * The scan of a stored curve (src/cane/aoa_scan512.h against arrest_aoa_scan_avx2): its first
 * minimum, the sum of a >> sh and the curve a >> shift.
 *
 * The AVX-512 kernels are compiled here once more with SIMDe's portable implementations of the
 * AVX-512 operations, so that their lanes, the sample kernel's blocks of sixteen bearings past N
 * and its interleaving of the even and odd bearings are checked on a processor without AVX-512
 * (this file's emulated copies are the same source as the library's, in SIMDe's names). The
 * library's own kernels run too: AVX2 where the processor has it, AVX-512 where it has
 * AVX-512F and AVX-512BW (the library asks for both).
 */
#include "testutil.h"

#include "arrest/arrest.h"
#include "../src/cane/aoa_simd.h"

#if ARREST_AOA_X86
/* every function of this file has the default target, so SIMDe's 512-bit vectors pass by value
 * alike everywhere here; clang warns of the ABI they would have with AVX-512 enabled */
#if defined(__clang__)
#pragma clang diagnostic ignored "-Wpsabi"
#endif
#include <simde/x86/avx512.h>

/* _mm512_cvtepu32_epi64, which this SIMDe release lacks: the eight lanes widened one by one */
static simde__m512i emu_cvtepu32_epi64(simde__m256i a)
{
    uint32_t x[8];
    uint64_t y[8];
    int i;
    simde_mm256_storeu_si256((simde__m256i *)(void *)x, a);
    for (i = 0; i < 8; i++) {
        y[i] = x[i];
    }
    return simde_mm512_loadu_si512(y);
}

#define SK512(op) simde_mm512_##op
#define SK512_V simde__m512i
#define SK256(op) simde_mm256_##op
#define SK256_V simde__m256i
#define SK128(op) simde_mm_##op
#define SK128_V simde__m128i
#define SC_NAME emu_scan512
#define SC_FN /* the default target, as below */
void emu_scan512(const uint64_t *a, uint32_t sh, uint32_t shift, uint32_t *curve, uint64_t *best,
                 uint32_t *arg, int64_t *sum);
#include "../src/cane/aoa_scan512.h"

#define SK_NAME emu_samples512
#define SK_SUFFIX emu512
#define SK_FN /* the default target: SIMDe's functions take their vectors by value */
#define SK512_CVTEPU32_EPI64 emu_cvtepu32_epi64
void emu_samples512(const int16_t *gq, const int32_t *q7, int32_t qmax, const bin_t *start,
                    const bin_t *len, uint32_t ncl, const uint32_t *w, uint32_t per, uint64_t *c1,
                    uint64_t *c2);
#include "../src/cane/aoa_samples_kernel.h"

#define WIDE ARREST_AOA_WIDE_BINS
#define MAXCL (N / 2)

typedef struct {
    int16_t gq[2 * N];
    int32_t q7[N];
    int32_t qmax;
    bin_t start[MAXCL];
    bin_t len[MAXCL];
    uint32_t ncl;
    uint32_t w[MAXCL + 1]; /* a group's weight; one past the last group read, as the library */
    int weighted;
    uint32_t per;
} case_t;

static uint32_t urange(trng_t *r, uint32_t lo, uint32_t hi)
{
    return lo + (uint32_t)(trng_next(r) % (uint64_t)(hi - lo + 1));
}

/* Random clusters that do not overlap, sorted by length (stable), as the library passes them;
 * now and then one cluster of every bin */
static void make_clusters(case_t *c, trng_t *r)
{
    uint32_t target = urange(r, 1, MAXCL);
    uint32_t maxlen = trng_next(r) % 3 == 0 ? N : urange(r, 1, 16);
    uint32_t bin = urange(r, 0, N - 1);
    uint32_t used = 0;
    uint32_t i;
    uint32_t j;
    c->ncl = 0;
    if (trng_next(r) % 40 == 0) {
        /* every bin in one cluster */
        c->start[0] = (bin_t)bin;
        c->len[0] = (bin_t)N;
        c->ncl = 1;
        return;
    }
    while (c->ncl < target) {
        uint32_t gap = urange(r, 1, 6);
        uint32_t l = urange(r, 1, maxlen);
        if (used + gap + l > N) {
            break;
        }
        c->start[c->ncl] = (bin_t)((bin + gap) % N);
        c->len[c->ncl] = (bin_t)l;
        c->ncl++;
        used += gap + l;
        bin = (bin + gap + l) % N;
    }
    if (c->ncl == 0) {
        c->start[0] = (bin_t)bin;
        c->len[0] = (bin_t)urange(r, 1, N - 1);
        c->ncl = 1;
    }
    for (i = 1; i < c->ncl; i++) {
        bin_t s = c->start[i];
        bin_t l = c->len[i];
        for (j = i; j > 0 && c->len[j - 1] > l; j--) {
            c->start[j] = c->start[j - 1];
            c->len[j] = c->len[j - 1];
        }
        c->start[j] = s;
        c->len[j] = l;
    }
}

static void make_case(case_t *c, trng_t *r)
{
    /* |e| <= max(G, V) < 32768: g in [-G, 0], v = 2 (qmax - q7) in [0, V] */
    uint32_t gmax = urange(r, 1, 32767);
    uint32_t vmax = urange(r, 0, 32767);
    uint64_t e = gmax > vmax ? gmax : vmax;
    uint64_t per = (uint64_t)UINT32_MAX / (2 * e * e);
    uint32_t i;
    uint32_t m;
    uint32_t wt = (uint32_t)trng_next(r);
    make_clusters(c, r);
    for (i = 0; i < N; i++) {
        c->gq[i] = (int16_t)-(int32_t)urange(r, 0, gmax);
    }
    for (i = 0; i < N; i++) {
        c->gq[N + i] = c->gq[i];
    }
    c->qmax = (int32_t)urange(r, 0, 100000) - 50000;
    for (i = 0; i < N; i++) {
        c->q7[i] = c->qmax - (int32_t)urange(r, 0, vmax / 2);
    }
    per = per > 0xFFFF ? 0xFFFF : per;
    c->per = trng_next(r) % 2 ? (uint32_t)per : urange(r, 1, (uint32_t)per);
    c->weighted = (int)(trng_next(r) % 4 != 0);
    for (m = 0; m <= MAXCL; m++) {
        c->w[m] = wt;
        wt -= trng_next(r) % 2 ? 0 : urange(r, 0, wt);
    }
}

/* the contract, one record at a time in 64 bits */
static void scalar_costs(const case_t *c, uint64_t *c1, uint64_t *c2)
{
    uint32_t cl;
    uint32_t m = 0;
    memset(c1, 0, N * sizeof(c1[0]));
    memset(c2, 0, N * sizeof(c2[0]));
    for (cl = 0; cl < c->ncl; cl++) {
        uint32_t k;
        if (cl > 0 && c->len[cl] != c->len[cl - 1]) {
            m++;
        }
        for (k = 0; k < c->len[cl]; k++) {
            uint32_t bin = (c->start[cl] + k) % N;
            uint32_t o = arrest_aoa_offset(bin);
            int32_t v = 2 * (c->qmax - c->q7[bin]);
            uint32_t b;
            for (b = 0; b < N; b++) {
                int64_t e = (int64_t)c->gq[o + b] + v;
                uint64_t e2 = (uint64_t)(e * e);
                c1[b] += e2;
                c2[b] += c->weighted ? (uint64_t)c->w[m] * e2 : 0;
            }
        }
    }
}

typedef void (*kernel_fn)(const int16_t *, const int32_t *, int32_t, const bin_t *, const bin_t *,
                          uint32_t, const uint32_t *, uint32_t, uint64_t *, uint64_t *);

static void check_kernel(const char *name, kernel_fn fn, const case_t *c, const uint64_t *r1,
                         const uint64_t *r2, int t)
{
    uint64_t c1[WIDE];
    uint64_t c2[WIDE];
    uint32_t b;
    memset(c1, 0xA5, sizeof(c1));
    memset(c2, 0x5A, sizeof(c2));
    fn(c->gq, c->q7, c->qmax, c->start, c->len, c->ncl, c->weighted ? c->w : NULL, c->per, c1,
       c2);
    for (b = 0; b < N; b++) {
        if (c1[b] != r1[b] || c2[b] != r2[b]) {
            fail_msg("%s, case %d (%u clusters, per %u, %s): bearing %u: c1 %llu c2 %llu, the "
                     "contract c1 %llu c2 %llu",
                     name, t, (unsigned)c->ncl, (unsigned)c->per,
                     c->weighted ? "weighted" : "unweighted", (unsigned)b,
                     (unsigned long long)c1[b], (unsigned long long)c2[b],
                     (unsigned long long)r1[b], (unsigned long long)r2[b]);
        }
    }
}

static void test_kernels(void **state)
{
    static case_t c;
    uint64_t r1[N];
    uint64_t r2[N];
    trng_t r = { 20261218 };
    int have_avx2 = __builtin_cpu_supports("avx2");
    int have_512 = have_avx2 && __builtin_cpu_supports("avx512f") &&
                   __builtin_cpu_supports("avx512bw");
    int t;
    int ncases = 3000;
    unsigned long records = 0;
    (void)state;
    for (t = 0; t < ncases; t++) {
        uint32_t k;
        make_case(&c, &r);
        scalar_costs(&c, r1, r2);
        check_kernel("emulated AVX-512", emu_samples512, &c, r1, r2, t);
        if (have_avx2) {
            check_kernel("AVX2", arrest_aoa_samples_avx2, &c, r1, r2, t);
        }
        if (have_512) {
            check_kernel("AVX-512", arrest_aoa_samples_avx512, &c, r1, r2, t);
        }
        for (k = 0; k < c.ncl; k++) {
            records += c.len[k];
        }
    }
    print_message("%d cases, %lu records: the emulated AVX-512 kernel equals the contract; the "
                  "library's AVX2 kernel %s; its AVX-512 kernel %s\n",
                  ncases, records, have_avx2 ? "too" : "not run (no AVX2 here)",
                  have_512 ? "too" : "not run (no AVX-512BW here)");
}
typedef void (*scan_fn)(const uint64_t *, uint32_t, uint32_t, uint32_t *, uint64_t *, uint32_t *,
                        int64_t *);

static void check_scan(const char *name, scan_fn fn, const uint64_t *a, uint32_t sh,
                       uint32_t shift, int with_curve, int t)
{
    uint32_t curve[N];
    uint64_t best = 1;
    uint32_t arg = N;
    int64_t sum = -1;
    uint64_t rbest = a[0];
    uint32_t rarg = 0;
    uint64_t rsum = 0;
    uint32_t b;
    memset(curve, 0xA5, sizeof(curve));
    for (b = 0; b < N; b++) {
        if (a[b] < rbest) {
            rbest = a[b];
            rarg = b;
        }
        rsum += a[b] >> sh;
    }
    fn(a, sh, shift, with_curve ? curve : NULL, &best, &arg, &sum);
    if (best != rbest || arg != rarg || (uint64_t)sum != rsum) {
        fail_msg("%s, scan %d: minimum %llu at %u, sum %lld; the contract %llu at %u, sum %llu",
                 name, t, (unsigned long long)best, (unsigned)arg, (long long)sum,
                 (unsigned long long)rbest, (unsigned)rarg, (unsigned long long)rsum);
    }
    for (b = 0; b < N && with_curve; b++) {
        if (curve[b] != (uint32_t)(a[b] >> shift)) {
            fail_msg("%s, scan %d: curve[%u] = %u, the contract %u", name, t, (unsigned)b,
                     (unsigned)curve[b], (unsigned)(uint32_t)(a[b] >> shift));
        }
    }
}

/* the scan of a stored curve: random costs below 2^63 (their sum of a >> sh too), ties of the
 * minimum at random places, every shift */
static void test_scan(void **state)
{
    uint64_t a[N];
    trng_t r = { 63 };
    int have_avx2 = __builtin_cpu_supports("avx2");
    int have_512 = have_avx2 && __builtin_cpu_supports("avx512f") &&
                   __builtin_cpu_supports("avx512bw"); /* as the library's choice of path */
    int t;
    int ncases = 20000;
    (void)state;
    for (t = 0; t < ncases; t++) {
        uint32_t bits = urange(&r, 1, 63);
        uint32_t sh = bits + 8 > 63 ? urange(&r, bits + 8 - 63, 63) : urange(&r, 0, 63);
        uint32_t shift = urange(&r, 0, 63);
        uint32_t ties = urange(&r, 0, 4);
        uint64_t lo = (uint64_t)1 << (bits - 1);
        uint32_t b;
        for (b = 0; b < N; b++) {
            a[b] = trng_next(&r) >> (64 - bits);
        }
        while (ties-- > 0) {
            a[urange(&r, 0, N - 1)] = lo >> urange(&r, 0, bits - 1);
        }
        check_scan("emulated AVX-512", emu_scan512, a, sh, shift, t % 3 != 0, t);
        if (have_avx2) {
            check_scan("AVX2", arrest_aoa_scan_avx2, a, sh, shift, t % 3 != 0, t);
        }
        if (have_512) {
            check_scan("AVX-512", arrest_aoa_scan_avx512, a, sh, shift, t % 3 != 0, t);
        }
    }
    print_message("%d scans: the emulated AVX-512 kernel equals the contract; the library's AVX2 "
                  "kernel %s; its AVX-512 kernel %s\n",
                  ncases, have_avx2 ? "too" : "not run (no AVX2 here)",
                  have_512 ? "too" : "not run (no AVX-512BW here)");
}
#else
static void test_kernels(void **state)
{
    (void)state;
    print_message("no x86 SIMD kernels in this build\n");
    skip();
}

static void test_scan(void **state)
{
    (void)state;
    print_message("no x86 SIMD kernels in this build\n");
    skip();
}
#endif

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kernels),
        cmocka_unit_test(test_scan),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
