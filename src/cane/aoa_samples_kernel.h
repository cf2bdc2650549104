/*
 * The sample correlation's kernel, written once for two vector widths: aoa_avx2.c includes this
 * file once for AVX2 (arrest_aoa_samples_avx2) and once for AVX-512BW (arrest_aoa_samples_avx512),
 * and test/test_aoa512.c once more with emulated AVX-512 operations (SIMDe), so that the wide
 * kernel's lanes are checked on a processor without AVX-512. Before each inclusion define:
 *
 *   SK_NAME      the function's name;          SK_SUFFIX  the suffix of its helpers' names
 *   SK_FN        attributes (target), for every function here
 *   SK_V         the vector type;              SK_W       its 32-bit lanes (8 or 16)
 *   SK_LOADU(p), SK_STOREU(p, v), SK_ZERO(), SK_SET1_32(x), SK_SET1_64(x)
 *   SK_ADD16, SK_ADD32, SK_ADD64 (a, b), SK_MADD16(a, b) (pmaddwd), SK_MULU32(a, b) (pmuludq),
 *   SK_SRLI64_32(a) (each 64-bit lane shifted right by 32),
 *   SK_LO64(a), SK_HI64(a): the low and high halves' 32-bit lanes zero-extended to 64 bits,
 *   SK_ORDER(ev, od, lo, hi): from the even bearings' (ev) and odd bearings' (od) 64-bit lanes of
 *   a block of SK_W bearings, the block's first (lo) and second (hi) halves in bearing order.
 *
 * The tables are built with 256-bit operations, SK256(op) on SK256_V and SK128(op) on SK128_V
 * (by default the intrinsics _mm256_op and _mm_op, AVX2; an emulation may name its own).
 *
 * For the AVX-512 width define instead SK512(op) (the 512-bit operation named _mm512_op, or an
 * emulation's of the same name), SK512_V (its vector type) and SK512_CVTEPU32_EPI64 (eight 32-bit
 * lanes zero-extended): the operations above follow from them here, so that the library's kernel
 * and the test's emulated one share all but the names.
 *
 * The file undefines them all at its end. Bearings are computed in blocks of SK_W: NP of them
 * (N rounded up to SK_W), so c1 and c2 hold NP entries, of which those past N are scratch.
 */
#ifndef SK256
#define SK256(op) _mm256_##op
#define SK256_V __m256i
#define SK128(op) _mm_##op
#define SK128_V __m128i
#endif
#ifdef SK512
#define SK_V SK512_V
#define SK_W 16
#define SK_LOADU(p) SK512(loadu_si512)(p)
#define SK_STOREU(p, v) SK512(storeu_si512)(p, v)
#define SK_ZERO() SK512(setzero_si512)()
#define SK_SET1_32(x) SK512(set1_epi32)(x)
#define SK_SET1_64(x) SK512(set1_epi64)(x)
#define SK_ADD16(a, b) SK512(add_epi16)(a, b)
#define SK_ADD32(a, b) SK512(add_epi32)(a, b)
#define SK_ADD64(a, b) SK512(add_epi64)(a, b)
#define SK_MADD16(a, b) SK512(madd_epi16)(a, b)
#define SK_MULU32(a, b) SK512(mul_epu32)(a, b)
#define SK_SRLI64_32(a) SK512(srli_epi64)(a, 32)
#define SK_LO64(a) SK512_CVTEPU32_EPI64(SK512(castsi512_si256)(a))
#define SK_HI64(a) SK512_CVTEPU32_EPI64(SK512(extracti64x4_epi64)(a, 1))
/* even 0 2 .. 14, odd 1 3 .. 15: interleaved by two two-source permutations */
#define SK_ORDER(ev, od, lo, hi)                                                                 \
    do {                                                                                         \
        (lo) = SK512(permutex2var_epi64)(ev, SK512(set_epi64)(11, 3, 10, 2, 9, 1, 8, 0), od);    \
        (hi) = SK512(permutex2var_epi64)(ev, SK512(set_epi64)(15, 7, 14, 6, 13, 5, 12, 4), od);  \
    } while (0)
#endif
#define SK_CAT2(a, b) a##_##b
#define SK_CAT(a, b) SK_CAT2(a, b)
#define SK_F(x) SK_CAT(x, SK_SUFFIX)
#define SK_NP ((N + SK_W - 1) / SK_W * SK_W)
/* the pair table pg and the lone table pl, each N + NP entries (a load at offset o < N of a block
 * of SK_W bearings from b < NP reads below o + NP) */
#define SK_TL (N + SK_NP)

/* The sample correlation by pairs of records of adjacent bins. Records k and k + 1 of a cluster
 * lie at pattern offsets o and o - 1 (mod N), so for bearing b their pattern values are
 * g[o + b] and g[o + b - 1]: pg[o + b] with pg[j] = g[j] | g[j - 1] << 16 (one 32-bit lane a
 * bearing). e = pg[o + b] + (v_a | v_b << 16) in 16-bit lanes and one pmaddwd e * e give
 * e_a^2 + e_b^2 for SK_W consecutive bearings from one load. A cluster of odd length leaves a
 * lone record, read from pl[j] = g[j] (the upper half 0) with v_b = 0. */
#ifndef ARREST_AOA_SAMPLE_PAIR_T
#define ARREST_AOA_SAMPLE_PAIR_T
typedef struct {
    const uint32_t *p; /* pg or pl + the first record's offset o */
    uint32_t v;        /* v_a | v_b << 16 (v_b 0 for a lone record) */
} sample_pair_t;
#endif

/* pg[j] = g_q[j] | g_q[j - 1] << 16 and pl[j] = pg[TL + j] = g_q[j] (as unsigned 16 bits) for
 * j in [0, 2N), g_q[-1] being g_q[2N - 1] (= g[N - 1]); both 0 in [2N, TL) */
static SK_FN void SK_F(pair_tables)(const int16_t *gq, uint32_t *pg)
{
    uint32_t *pl = pg + SK_TL;
    uint32_t j;
    for (j = 0; j < 8; j++) {
        uint32_t prev = j > 0 ? j - 1 : 2 * N - 1;
        pl[j] = (uint32_t)(uint16_t)gq[j];
        pg[j] = pl[j] | (uint32_t)(uint16_t)gq[prev] << 16;
    }
    for (j = 8; j < 2 * N; j += 8) {
        SK256_V a =
            SK256(cvtepu16_epi32)(SK128(loadu_si128)((const SK128_V *)(const void *)(gq + j)));
        SK256_V p = SK256(cvtepu16_epi32)(
            SK128(loadu_si128)((const SK128_V *)(const void *)(gq + j - 1)));
        SK256(storeu_si256)((SK256_V *)(void *)(pl + j), a);
        SK256(storeu_si256)((SK256_V *)(void *)(pg + j),
                            SK256(or_si256)(a, SK256(slli_epi32)(p, 16)));
    }
    for (j = 2 * N; j < SK_TL; j++) {
        pg[j] = 0;
        pl[j] = 0;
    }
}

/* vv[i] = v = -2 r' = 2 (qmax - q7[i mod N]) for i in [0, 2N), so that the records of a cluster
 * starting at bin s read vv[s + k] without a wrap (s + k <= 2N - 2: s < N, k < len <= N), and a
 * pair's v_a | v_b << 16 is the 32-bit word at vv + s + k (little-endian). v fits in int16 at
 * the bins of the clusters (the caller checks 2 rmax < 2^15; the other bins' entries, as those
 * of the bins without samples, are not read), so the signed pack is exact there. */
static SK_FN void SK_F(v_table)(const int32_t *q7, int32_t qmax, uint16_t *vv)
{
    SK256_V qm = SK256(set1_epi32)(qmax);
    uint32_t i;
    for (i = 0; i < N; i += 8) {
        SK256_V q = SK256(loadu_si256)((const SK256_V *)(const void *)(q7 + i));
        SK256_V v = SK256(slli_epi32)(SK256(sub_epi32)(qm, q), 1);
        SK128_V h =
            SK128(packs_epi32)(SK256(castsi256_si128)(v), SK256(extracti128_si256)(v, 1));
        SK128(storeu_si128)((SK128_V *)(void *)(vv + i), h);
        SK128(storeu_si128)((SK128_V *)(void *)(vv + N + i), h);
    }
}

/* The items of the clusters start[0 .. n - 1] of length len (records in bin order, v from
 * v_table()): each cluster's pairs, its lone last record when len is odd, the pattern offset of
 * bin i being (N/2 - i) mod N; tab = pg, tab + TL = pl. Returns their count. */
static SK_FN uint32_t SK_F(group_items)(const uint32_t *tab, const uint16_t *vv,
                                        const bin_t *start, uint32_t n, uint32_t len,
                                        sample_pair_t *it)
{
    sample_pair_t *q = it;
    uint32_t c;
    for (c = 0; c < n; c++) {
        const uint16_t *v = vv + start[c];
        const uint16_t *pairs_end = v + (len & ~1u);
        const uint32_t *p = tab + arrest_aoa_offset(start[c]);
        for (; v < pairs_end; v += 2) {
            memcpy(&q->v, v, sizeof(q->v));
            q->p = p;
            q++;
            p = p >= tab + 2 ? p - 2 : p + N - 2;
        }
        if (len & 1u) {
            q->p = p + SK_TL;
            q->v = *v;
            q++;
        }
    }
    return (uint32_t)(q - it);
}

/* t[0 .. NP - 1] += the e^2 lane sums of the n (1 to 4) items it[0 .. n - 1] */
static SK_FN __attribute__((always_inline)) inline void SK_F(pass_items)(uint32_t *t,
                                                                       const sample_pair_t *it,
                                                                       int n)
{
    const uint32_t *p0 = it[0].p;
    const uint32_t *p1 = n > 1 ? it[1].p : p0;
    const uint32_t *p2 = n > 2 ? it[2].p : p0;
    const uint32_t *p3 = n > 3 ? it[3].p : p0;
    SK_V v0 = SK_SET1_32((int)it[0].v);
    SK_V v1 = SK_SET1_32(n > 1 ? (int)it[1].v : 0);
    SK_V v2 = SK_SET1_32(n > 2 ? (int)it[2].v : 0);
    SK_V v3 = SK_SET1_32(n > 3 ? (int)it[3].v : 0);
    uint32_t b;
    for (b = 0; b < SK_NP; b += SK_W) {
        SK_V e0 = SK_ADD16(SK_LOADU(p0 + b), v0);
        SK_V acc = SK_ADD32(SK_LOADU(t + b), SK_MADD16(e0, e0));
        if (n > 1) {
            SK_V e1 = SK_ADD16(SK_LOADU(p1 + b), v1);
            acc = SK_ADD32(acc, SK_MADD16(e1, e1));
        }
        if (n > 2) {
            SK_V e2 = SK_ADD16(SK_LOADU(p2 + b), v2);
            acc = SK_ADD32(acc, SK_MADD16(e2, e2));
        }
        if (n > 3) {
            SK_V e3 = SK_ADD16(SK_LOADU(p3 + b), v3);
            acc = SK_ADD32(acc, SK_MADD16(e3, e3));
        }
        SK_STOREU(t + b, acc);
    }
}

/* c2 += wt * t in 64-bit lanes (c2 = when `first`): for each block of SK_W bearings b .. the
 * even ones at c2[b .. b + SK_W/2 - 1], the odd ones after them (pmuludq takes each 64-bit
 * lane's low half) */
static SK_FN void SK_F(weigh)(const uint32_t *t, uint32_t wt, uint64_t *c2, int first)
{
    SK_V wv = SK_SET1_64((long long)wt);
    uint32_t b;
    for (b = 0; b < SK_NP; b += SK_W) {
        SK_V s = SK_LOADU(t + b);
        SK_V ev = SK_MULU32(s, wv);
        SK_V od = SK_MULU32(SK_SRLI64_32(s), wv);
        if (!first) {
            ev = SK_ADD64(SK_LOADU(c2 + b), ev);
            od = SK_ADD64(SK_LOADU(c2 + b + SK_W / 2), od);
        }
        SK_STOREU(c2 + b, ev);
        SK_STOREU(c2 + b + SK_W / 2, od);
    }
}

/* c1 += t widened to 64 bits (c1 = when `first`); t cleared */
static SK_FN void SK_F(widen)(uint32_t *t, uint64_t *c1, int first)
{
    uint32_t b;
    for (b = 0; b < SK_NP; b += SK_W) {
        SK_V s = SK_LOADU(t + b);
        SK_V lo = SK_LO64(s);
        SK_V hi = SK_HI64(s);
        if (!first) {
            lo = SK_ADD64(SK_LOADU(c1 + b), lo);
            hi = SK_ADD64(SK_LOADU(c1 + b + SK_W / 2), hi);
        }
        SK_STOREU(c1 + b, lo);
        SK_STOREU(c1 + b + SK_W / 2, hi);
        SK_STOREU(t + b, SK_ZERO());
    }
}

/* The groups' items into t, at most `per` items in t's 32-bit lanes at a time (a segment): t is
 * the running sum T of the segment's groups, and eq. (10)'s sum_m w[m] S_m is, over a segment,
 * sum (w[m] - w[m + 1]) T at the end of each group m but its last and w[m] T at the segment's
 * end (T at group m's end is S_a + .. + S_m; the weights do not rise with m). Then c1 += T. */
SK_FN void SK_NAME(const int16_t *gq, const int32_t *q7, int32_t qmax, const bin_t *start,
                   const bin_t *len, uint32_t ncl, const uint32_t *w, uint32_t per, uint64_t *c1,
                   uint64_t *c2)
{
    uint32_t tab[2 * SK_TL];
    uint16_t vv[2 * N];
    uint32_t t[SK_NP];
    sample_pair_t it[N];
    uint32_t used = 0; /* items in t */
    int first1 = 1;    /* c1, c2 not yet written */
    int first2 = 1;
    uint32_t m = 0;
    uint32_t c0;
    uint32_t c1n;
    uint32_t b;
    SK_F(pair_tables)(gq, tab);
    SK_F(v_table)(q7, qmax, vv);
    memset(t, 0, sizeof(t));
    if (w == NULL) {
        memset(c2, 0, SK_NP * sizeof(c2[0]));
    }
    for (c0 = 0; c0 < ncl; c0 = c1n, m++) {
        /* group m: the clusters c0 .. c1n - 1 of equal length */
        uint32_t n;
        uint32_t k = 0;
        for (c1n = c0 + 1; c1n < ncl && len[c1n] == len[c0]; c1n++) {
        }
        n = SK_F(group_items)(tab, vv, start + c0, c1n - c0, len[c0], it);
        while (k < n) {
            uint32_t q = n - k < per - used ? n - k : per - used;
            uint32_t end = k + q;
            int more = end < n || c1n < ncl;
            for (; k + 4 <= end; k += 4) {
                SK_F(pass_items)(t, it + k, 4);
            }
            if (end - k == 3) {
                SK_F(pass_items)(t, it + k, 3);
            } else if (end - k == 2) {
                SK_F(pass_items)(t, it + k, 2);
            } else if (end - k == 1) {
                SK_F(pass_items)(t, it + k, 1);
            }
            k = end;
            used += q;
            if (used == per || !more) {
                /* the segment ends */
                if (w != NULL) {
                    SK_F(weigh)(t, w[m], c2, first2);
                    first2 = 0;
                }
                SK_F(widen)(t, c1, first1);
                first1 = 0;
                used = 0;
            } else if (k == n && w != NULL && w[m] != w[m + 1]) {
                SK_F(weigh)(t, w[m] - w[m + 1], c2, first2);
                first2 = 0;
            }
        }
    }
    for (b = 0; b < SK_NP && w != NULL; b += SK_W) {
        /* c2's bearings in order */
        SK_V lo;
        SK_V hi;
        SK_ORDER(SK_LOADU(c2 + b), SK_LOADU(c2 + b + SK_W / 2), lo, hi);
        SK_STOREU(c2 + b, lo);
        SK_STOREU(c2 + b + SK_W / 2, hi);
    }
}

#undef SK_CAT2
#undef SK_CAT
#undef SK_F
#undef SK_NP
#undef SK_TL
#undef SK_NAME
#undef SK_SUFFIX
#undef SK_FN
#undef SK_V
#undef SK_W
#undef SK_LOADU
#undef SK_STOREU
#undef SK_ZERO
#undef SK_SET1_32
#undef SK_SET1_64
#undef SK_ADD16
#undef SK_ADD32
#undef SK_ADD64
#undef SK_MADD16
#undef SK_MULU32
#undef SK_SRLI64_32
#undef SK_LO64
#undef SK_HI64
#undef SK_ORDER
#undef SK256
#undef SK256_V
#undef SK128
#undef SK128_V
#undef SK512
#undef SK512_V
#undef SK512_CVTEPU32_EPI64
