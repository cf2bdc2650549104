/*
 * A stored curve's scan (arrest_aoa_scan_avx2()'s contract) with AVX-512F, written once for the
 * library (aoa_avx2.c: SK512(op) = _mm512_op) and for test/test_aoa512.c (SIMDe's emulated
 * operations, so that it is checked on processors without AVX-512). Before inclusion define
 * SC_NAME, SC_FN (attributes), SK512(op) and SK512_V, SK256(op) and SK256_V, SK128(op) and
 * SK128_V (the operations on 512-, 256- and 128-bit vectors of that name); the file undefines
 * SC_NAME and SC_FN. Eight costs a vector (N a multiple of 8): the unsigned 64-bit minimum and
 * the curve's truncation to 32 bits are one instruction each, where AVX2 takes a compare and a
 * blend, and a shift and a permutation.
 */
SC_FN void SC_NAME(const uint64_t *a, uint32_t sh, uint32_t shift, uint32_t *curve,
                   uint64_t *best, uint32_t *arg, int64_t *sum)
{
    SK512_V mn = SK512(loadu_si512)(a);
    SK512_V s = SK512(setzero_si512)();
    SK128_V c1 = SK128(cvtsi32_si128)((int)sh);
    SK128_V c2 = SK128(cvtsi32_si128)((int)shift);
    uint64_t m[8];
    int64_t t[8];
    int64_t total = 0;
    uint32_t b;
    uint32_t i;
    for (b = 0; b < N; b += 8) {
        SK512_V v = SK512(loadu_si512)(a + b);
        mn = SK512(min_epu64)(mn, v);
        s = SK512(add_epi64)(s, SK512(srl_epi64)(v, c1));
        if (curve != NULL) {
            SK256(storeu_si256)((SK256_V *)(void *)(curve + b),
                                SK512(cvtepi64_epi32)(SK512(srl_epi64)(v, c2)));
        }
    }
    SK512(storeu_si512)(m, mn);
    SK512(storeu_si512)(t, s);
    for (i = 0; i < 8; i++) {
        m[0] = m[i] < m[0] ? m[i] : m[0];
        total += t[i];
    }
    *best = m[0];
    *sum = total;
    mn = SK512(set1_epi64)((long long)m[0]);
    for (b = 0; b < N; b += 8) {
        if (SK512(cmpeq_epi64_mask)(SK512(loadu_si512)(a + b), mn) != 0) {
            break;
        }
    }
    i = b; /* the first minimum is in this block */
    while (a[i] != m[0]) {
        i++;
    }
    *arg = i;
}

#undef SC_NAME
#undef SC_FN
