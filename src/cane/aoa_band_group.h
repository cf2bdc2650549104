/*
 * The band correlation's inner kernel, written once for two vector widths: aoa_avx2.c includes
 * this file once for AVX2 (band_group) and once for AVX-512BW (band_group512), each time with
 * BG_NAME, BG_FN (target attribute), BG_V (vector type), BG_ACC (accumulators kept in registers),
 * BG_W (32-bit lanes a vector) and the vector operations BG_ZERO, BG_SET1, BG_MADD_ADD, BG_LO64,
 * BG_HI64, BG_ADD64, BG_COST, BG_STORE defined; it undefines them all at its end.
 *
 * x[0 .. BG_ACC BG_W - 1] = base - 4 (the dot products of bearings b0 ..): tap pair t of bearing b
 * meets pr[b + lenp - 2 t]; the taps in chunks of cpair pairs, whose 32-bit sums (<= 0, exact)
 * cannot overflow before they are widened into the 64-bit sums.
 */
static BG_FN void BG_NAME(const int32_t *pr, const int32_t *hp, uint32_t npair, uint32_t cpair,
                          uint32_t b0, uint32_t lenp, int64_t base, uint64_t *x)
{
    BG_V s[2 * BG_ACC];
    BG_V a[BG_ACC];
    uint32_t k;
    uint32_t p0;
    for (k = 0; k < 2 * BG_ACC; k++) {
        s[k] = BG_ZERO();
    }
    for (p0 = 0; p0 < npair; p0 += cpair) {
        uint32_t pend = npair - p0 < cpair ? npair : p0 + cpair;
        uint32_t p;
        for (k = 0; k < BG_ACC; k++) {
            a[k] = BG_ZERO();
        }
        for (p = p0; p < pend; p++) {
            BG_V hv = BG_SET1(hp[p]);
            const int32_t *src = pr + b0 + lenp - 2 * p;
#pragma GCC unroll 8
            for (k = 0; k < BG_ACC; k++) {
                a[k] = BG_MADD_ADD(a[k], src + BG_W * k, hv);
            }
        }
        for (k = 0; k < BG_ACC; k++) {
            s[2 * k] = BG_ADD64(s[2 * k], BG_LO64(a[k]));
            s[2 * k + 1] = BG_ADD64(s[2 * k + 1], BG_HI64(a[k]));
        }
    }
    for (k = 0; k < 2 * BG_ACC; k++) {
        BG_STORE(x + BG_W / 2 * k, BG_COST(base, s[k]));
    }
}

#undef BG_NAME
#undef BG_FN
#undef BG_V
#undef BG_ACC
#undef BG_W
#undef BG_ZERO
#undef BG_SET1
#undef BG_MADD_ADD
#undef BG_LO64
#undef BG_HI64
#undef BG_ADD64
#undef BG_COST
#undef BG_STORE
