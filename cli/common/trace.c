/*
 * Trace reader: header, row validation, sweeps.
 */
#include "trace.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#define TRACE_PI 3.14159265358979323846

/* the column orders the writers emit (traces/FORMAT.md), each read by straight-line code
 * (std_fields): not one of them; the ten columns (arrest-synth, arrest-emulate's traces); the four
 * required ones (arrest-record); the four and one more that is not a known column (arrest-record
 * --lqi) */
enum { TRACE_STD_NONE = 0, TRACE_STD_TEN, TRACE_STD_FOUR, TRACE_STD_FOUR_MORE };

/* kind of a row's field: the known column k is kind k + 1; 0 any other field */
enum { K_OTHER = 0, K_T, K_SWEEP, K_ANGLE, K_RSSI, K_VF, K_TURN, K_OBSTACLE, K_TD, K_TA, K_TV, K_MANY };

static const char *known[10] = { "t_s", "sweep", "angle_deg", "rssi_dbm", "v_f_mps", "turn_deg",
                                 "obstacle", "true_d_m", "true_aoa_deg", "true_v_l_mps" };

static int *slot(trace_cols_t *c, int k)
{
    int *s[10];
    s[0] = &c->t; s[1] = &c->sweep; s[2] = &c->angle; s[3] = &c->rssi; s[4] = &c->vf;
    s[5] = &c->turn; s[6] = &c->obstacle; s[7] = &c->td; s[8] = &c->ta; s[9] = &c->tv;
    return s[k];
}

static int map_header(trace_reader_t *t, FILE *warn, const char *prog)
{
    csv_reader_t *r = &t->r;
    char unknown[512] = "";
    int i, k;
    for (k = 0; k < 10; k++) {
        *slot(&t->c, k) = -1;
    }
    for (i = 0; i < r->nfield; i++) {
        int found = 0;
        double dummy;
        if (csv_parse_double(r->field[i], &dummy) == 0) {
            return csv_fail(r, "missing header row: field %d is the number '%s' (expected a header "
                            "naming t_s,sweep,angle_deg,rssi_dbm)", i + 1, r->field[i]);
        }
        for (k = 0; k < 10; k++) {
            if (strcmp(r->field[i], known[k]) == 0) {
                if (*slot(&t->c, k) >= 0) {
                    return csv_fail(r, "column '%s' appears twice in the header", known[k]);
                }
                *slot(&t->c, k) = i;
                found = 1;
            }
        }
        if (!found && strlen(unknown) + strlen(r->field[i]) + 6 < sizeof(unknown)) {
            strcat(unknown, unknown[0] ? ", '" : "'");
            strcat(unknown, r->field[i]);
            strcat(unknown, "'");
        }
    }
    for (k = 0; k < 4; k++) {
        if (*slot(&t->c, k) < 0) {
            return csv_fail(r, "header lacks required column '%s' (need t_s,sweep,angle_deg,rssi_dbm)",
                            known[k]);
        }
    }
    if (unknown[0] && warn != NULL) {
        fprintf(warn, "%s: %s:%lu: warning: ignoring unknown column(s) %s\n", prog, r->name, r->line,
                unknown);
    }
    t->c.max_index = 0;
    for (k = 0; k < 10; k++) {
        if (*slot(&t->c, k) > t->c.max_index) {
            t->c.max_index = *slot(&t->c, k);
        }
    }
    t->has_truth = t->c.td >= 0 || t->c.ta >= 0 || t->c.tv >= 0;
    t->std = r->nfield == 10 ? TRACE_STD_TEN : r->nfield == 4 ? TRACE_STD_FOUR
             : r->nfield == 5 ? TRACE_STD_FOUR_MORE : TRACE_STD_NONE;
    for (k = 0; k < 10; k++) {
        /* the standard order (traces/FORMAT.md), or its first four and no other known column */
        int want = t->std == TRACE_STD_TEN || k < 4 ? k : -1;
        if (*slot(&t->c, k) != want) {
            t->std = TRACE_STD_NONE;
        }
    }
    memset(t->kind, K_OTHER, sizeof(t->kind));
    t->kind[CSV_MAX_FIELDS] = K_MANY;
    for (k = 0; k < 10; k++) {
        if (*slot(&t->c, k) >= 0) {
            t->kind[*slot(&t->c, k)] = (unsigned char)(k + 1);
        }
    }
    return 0;
}

int trace_open(trace_reader_t *t, const char *path, FILE *warn, const char *prog)
{
    int rc;
    memset(t, 0, offsetof(trace_reader_t, r)); /* csv_open clears r */
    t->prev_t = -INFINITY;
    t->prev_sweep = -1;
    if (csv_open(&t->r, path) != 0) {
        return -1;
    }
    rc = csv_next(&t->r);
    if (rc <= 0) {
        if (rc == 0) {
            csv_fail(&t->r, "empty trace (no header row)");
        }
        return -1;
    }
    return map_header(t, warn, prog);
}

void trace_close(trace_reader_t *t)
{
    csv_close(&t->r);
}

/* optional numeric field: empty means absent; returns 1 present, 0 absent, -1 error */
static int opt_field(csv_reader_t *r, int idx, const char *name, double *v)
{
    *v = 0.0;
    if (idx < 0 || r->field[idx][0] == '\0') {
        return 0;
    }
    return csv_field_double(r, idx, name, v) == 0 ? 1 : -1;
}

/* ---- the fast path of trace_next_row ----
 * A row is read straight from the line in the read block (not copied, not split). Every field is
 * scanned once: a number as the exact fast path of csv_parse_double takes it, or an integer; the
 * per-sweep fields and the slowly changing truth are compared with the same field of the row
 * before (a row mostly repeats them) and then not parsed again. Anything unusual (blanks, an
 * exponent, 16 digits, an empty required field, a failed check, ...) returns to the general path,
 * which reads the line again from the start and gives its result or its message. The line ends
 * with '\n' (or "\r\n"), a byte that ends every number, so the scanners need no bound. (Plain
 * digit loops: the lengths repeat from row to row, so their branches predict well and the next
 * field's address is known early; word-at-a-time digit scanning measured slower, its field ends
 * being a chain of dependent computations. ts_fast reads eight bytes at once only where it knows
 * how many digits to expect.)
 * The column orders the writers emit (traces/FORMAT.md: the ten columns, and arrest-record's
 * four required ones, with or without its lqi column) have straight-line code of their own, which
 * reads from the block without finding the line's end first (std_line: where the last field
 * ends; the block's NUL sentinel bounds every scanner). t_s is compared with the row before's
 * text up to its fraction's digits, which alone are then read (ts_fast). angle_deg and
 * true_aoa_deg, which take a few texts again and again but seldom the row before's, go through
 * direct-mapped tables of whole texts (with the angle's bin and the true angle's sin and cos);
 * v_f_mps..obstacle is compared as one span. A value is kept only once it has passed its
 * column's checks, so a repeated text needs none. Every kept result is what the general path
 * computes from the same bytes. */

static const double pow10d[16] = { 1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                   1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15 };

#if defined(__GNUC__)
#define TRACE_INLINE inline __attribute__((always_inline))
#else
#define TRACE_INLINE inline
#endif

/* csv_scan_decimal for a field of the line: the same acceptance and the same double whenever the
 * number has at most 15 digits in all; with more, csv_scan_decimal itself decides. */
static TRACE_INLINE const char *scan_number(const char *s, const char *end, double *out)
{
    const char *q = s;
    uint64_t m = 0;
    long nd;
    long frac = 0;
    int neg = 0;
    double v;
    if (*q == '-' || *q == '+') {
        neg = *q == '-';
        q++;
    }
    if (!((unsigned)(*q - '0') < 10u || (*q == '.' && (unsigned)(q[1] - '0') < 10u))) {
        return NULL;
    }
    {
        const char *d = q;
        m = 0;
        while ((unsigned)(*q - '0') < 10u) {
            m = m * 10u + (uint64_t)(*q - '0');
            q++;
        }
        nd = q - d;
    }
    if (*q == '.') {
        const char *f = ++q;
        while ((unsigned)(*q - '0') < 10u) {
            m = m * 10u + (uint64_t)(*q - '0');
            q++;
        }
        frac = q - f;
        nd += frac;
    }
    if (nd > 15) {
        return csv_scan_decimal(s, end, out); /* leading zeros do not count there */
    }
    v = (double)m / pow10d[frac];
    *out = neg ? -v : v;
    return q;
}

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__ && defined(__GNUC__)
#define TRACE_TS_MEMO 1
/* the eight bytes at p, the first in the lowest byte */
static TRACE_INLINE uint64_t load8(const char *p)
{
    uint64_t w;
    memcpy(&w, p, sizeof(w));
    return w;
}

/* 0x80 in each byte of w that is not an ASCII digit, 0 in the others: a byte below '0' keeps
 * (b | 0x80) - 0x30 under 0x80, one above '9' takes (b & 0x7F) + 0x46 to 0x80 or more, and a
 * byte of 0x80 or more is no digit; no byte borrows from or carries into its neighbour */
static TRACE_INLINE uint64_t nondigits(uint64_t w)
{
    const uint64_t hi = 0x8080808080808080ull;
    uint64_t below = ~((w | hi) - 0x3030303030303030ull);
    uint64_t above = (w & ~hi) + 0x4646464646464646ull;
    return (below | above | w) & hi;
}

/* the value of the n (1 to 7) ASCII digits in w's lowest bytes, the first the most significant:
 * moved to the top bytes (the bytes above them, shifted out, may have borrowed; the freed low
 * bytes are leading zeros), then pairs, quads and the eight combined (the lanes hold at most 99,
 * 9,999 and 99,999,999: no carry between lanes) */
static TRACE_INLINE uint64_t digits_value(uint64_t w, unsigned n)
{
    uint64_t v = (w - 0x3030303030303030ull) << (8u * (8u - n));
    v = (v * 10u + (v >> 8)) & 0x00FF00FF00FF00FFull;
    v = (v * 100u + (v >> 16)) & 0x0000FFFF0000FFFFull;
    return (v * 10000u + (v >> 32)) & 0xFFFFFFFFull;
}

/* t_s: consecutive rows' times mostly differ in their fraction's digits only. When the text at q
 * begins with the kept sign, integer digits and point and goes on with as many fraction digits
 * as the kept one (then a byte that is no digit), its value is the kept integer part and those
 * digits, as scan_number computes it: m = p + the fraction's digits, m / 10^frac. Otherwise
 * scan_number, and the text is kept when it has that form (at most 15 digits, 1 to 7 after the
 * point, the part before them at most 16 bytes). Reads 24 bytes from q (the read block has
 * CSV_READ_SLACK bytes after it). */
static TRACE_INLINE const char *ts_fast(trace_reader_t *t, const char *q, const char *e,
                                        double *out)
{
    trace_ts_memo_t *m = &t->ts;
    const char *end;
    const char *d;
    uint64_t a, b, w;
    uint32_t n, i;
    uint64_t ip = 0;
    double v;
    memcpy(&a, q, sizeof(a));
    memcpy(&b, q + 8, sizeof(b));
    if (m->len != 0 && (((a ^ m->w[0]) & m->mask[0]) | ((b ^ m->w[1]) & m->mask[1])) == 0) {
        uint64_t x;
        w = load8(q + m->len);
        x = nondigits(w);
        if (x != 0 && (uint32_t)__builtin_ctzll(x) >> 3 == m->frac) {
            v = (double)(m->p + digits_value(w, m->frac)) / pow10d[m->frac];
            *out = m->neg ? -v : v;
            return q + m->len + m->frac;
        }
    }
    end = scan_number(q, e, out);
    m->len = 0;
    if (end == NULL) {
        return NULL;
    }
    /* keep it when it is [+-]digits.digits of that form */
    d = q + (*q == '-' || *q == '+');
    for (i = 0; d + i < end && (unsigned)(d[i] - '0') < 10u; i++) {
        ip = ip * 10u + (uint64_t)(d[i] - '0');
    }
    n = (uint32_t)(end - (d + i + 1)); /* digits after the point */
    if (i == 0 || d + i >= end || d[i] != '.' || n < 1 || n > 7 || i + n > 15 ||
        (size_t)(d + i + 1 - q) > 16) {
        return end;
    }
    m->len = (uint32_t)(d + i + 1 - q);
    m->frac = n;
    m->neg = *q == '-';
    m->p = ip * (uint64_t)pow10d[n];
    m->mask[0] = m->len >= 8 ? ~0ull : (1ull << (8 * m->len)) - 1u;
    m->mask[1] = m->len <= 8 ? 0u : m->len == 16 ? ~0ull : (1ull << (8 * (m->len - 8))) - 1u;
    m->w[0] = a & m->mask[0];
    m->w[1] = b & m->mask[1];
    return end;
}
#else
#define TRACE_TS_MEMO 0
#endif

/* an unsigned integer of at most `most` digits (<= 10); NULL if none */
static TRACE_INLINE const char *scan_uint(const char *q, int most, uint64_t *out)
{
    const char *f = q;
    uint64_t u = 0;
    while ((unsigned)(*q - '0') < 10u && q - f < most) {
        u = u * 10u + (uint64_t)(*q - '0');
        q++;
    }
    if (q == f) {
        return NULL;
    }
    *out = u; /* (a digit after `most` of them fails as the field's end) */
    return q;
}

/* 1 when the field at q (the line ends at e) is exactly the text kept in m; reads up to 16 bytes
 * from q (the read block has CSV_READ_SLACK bytes after it). */
static TRACE_INLINE int memo_hit(const trace_field_memo_t *m, const char *q, const char *e)
{
    uint64_t a, b;
    if (m->len == 0) {
        return 0;
    }
    memcpy(&a, q, sizeof(a));
    memcpy(&b, q + 8, sizeof(b));
    if ((((a ^ m->w[0]) & m->mask[0]) | ((b ^ m->w[1]) & m->mask[1])) != 0) {
        return 0;
    }
    q += m->len;
    return q == e || *q == ',' || *q == '\n' || *q == '\r'; /* the caller checks what ends it */
}

static inline void memo_keep(trace_field_memo_t *m, const char *f, const char *q, double v, long l)
{
    size_t n = (size_t)(q - f);
    if (n == 0 || n > 15) {
        m->len = 0;
        return;
    }
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    /* the first n bytes from f (the read block has CSV_READ_SLACK bytes after it) */
    m->mask[0] = n >= 8 ? ~0ull : (1ull << (8 * n)) - 1u;
    m->mask[1] = n <= 8 ? 0u : (1ull << (8 * (n - 8))) - 1u;
    memcpy(&m->w[0], f, 8);
    memcpy(&m->w[1], f + 8, 8);
    m->w[0] &= m->mask[0];
    m->w[1] &= m->mask[1];
#else
    {
        unsigned char b[32];
        size_t j;
        for (j = 0; j < 16; j++) {
            b[j] = j < n ? (unsigned char)f[j] : 0u;
            b[16 + j] = j < n ? 0xFFu : 0u;
        }
        memcpy(m->w, b, 16);
        memcpy(m->mask, b + 16, 16);
    }
#endif
    m->len = n;
    m->v = v;
    m->l = l;
}

/* The optional columns outside their ranges (traces/FORMAT.md): the first as an index into
 * range_names (its column in trace_cols_t), or -1. A turn outside [-180, 180) is not a rotation
 * the tracker can apply (reliability R5); ground truth beyond the tracker's own limits would
 * overflow the sweep means and the errors (R7). */
static const char *const range_names[5][2] = {
    { "turn_deg", "outside [-180, 180)" }, { "v_f_mps", "beyond +-%g m/s" },
    { "true_d_m", "outside [0, %g] m" }, { "true_aoa_deg", "outside [-180, 180)" },
    { "true_v_l_mps", "beyond +-%g m/s" }
};

static int row_range(const trace_row_t *row)
{
    if (row->has_turn && !(row->turn >= -180.0 && row->turn < 180.0)) {
        return 0;
    }
    if (row->has_vf && !(fabs(row->vf) <= ARREST_V_LIMIT_MPS)) {
        return 1;
    }
    if (row->has_d && !(row->true_d >= 0.0 && row->true_d <= ARREST_D_LIMIT_M)) {
        return 2;
    }
    if (row->has_aoa && !(row->true_aoa >= -180.0 && row->true_aoa < 180.0)) {
        return 3;
    }
    if (row->has_vl && !(fabs(row->true_vl) <= ARREST_V_LIMIT_MPS)) {
        return 4;
    }
    return -1;
}

/* 1 when the optional column of kind K accepts V: the ranges of row_range, obstacle 0 or 1 (K is
 * a constant where this is inlined) */
static TRACE_INLINE int opt_in_range(int k, double v)
{
    switch (k) {
    case K_TURN:
    case K_TA:
        return v >= -180.0 && v < 180.0;
    case K_VF:
    case K_TV:
        return fabs(v) <= ARREST_V_LIMIT_MPS;
    case K_TD:
        return v >= 0.0 && v <= ARREST_D_LIMIT_M;
    default: /* K_OBSTACLE */
        return v == 0.0 || v == 1.0;
    }
}

/* The optional number field of kind K at q, compared with the row before first: *has 1 present,
 * 0 empty; returns the field's end, or NULL when it is not a number the fast path takes or is out
 * of its column's range. A value is kept for the next row only once it has passed the range
 * check, so a repeated field needs none. */
static TRACE_INLINE const char *opt_field_fast(trace_reader_t *t, int k, const char *q,
                                               const char *e, double *v, int *has)
{
    trace_field_memo_t *m = &t->memo[k];
    const char *f = q;
    if (memo_hit(m, q, e)) {
        *v = m->v;
        *has = 1;
        return q + m->len;
    }
    if (q == e || *q == ',') {
        *has = 0;
        return q;
    }
    q = scan_number(q, e, v);
    if (q == NULL || !opt_in_range(k, *v)) {
        return NULL;
    }
    memo_keep(m, f, q, *v, 0);
    *has = 1;
    return q;
}

/* the sweep id: the row before's text again, or an integer of at most 10 digits <= 2e9 */
static TRACE_INLINE const char *sweep_fast(trace_reader_t *t, const char *q, const char *e,
                                           trace_row_t *row)
{
    trace_field_memo_t *m = &t->memo[K_SWEEP];
    const char *f = q;
    uint64_t u;
    if (memo_hit(m, q, e)) {
        row->sweep = m->l;
        return q + m->len;
    }
    q = scan_uint(q, 10, &u);
    if (q == NULL || u > 2000000000u) {
        return NULL;
    }
    row->sweep = (long)u;
    memo_keep(m, f, q, 0.0, row->sweep);
    return q;
}

/* after a field: the next one's start, or NULL at the end of the line or an unexpected byte */
static TRACE_INLINE const char *next_field(const char *q)
{
    return q != NULL && *q == ',' ? q + 1 : NULL;
}

/* a field of no known column (its text is not read): its end, the comma or the end of the line
 * (e, or the first '\r' or '\n' where the line's end is not known yet); NULL at a NUL byte */
static TRACE_INLINE const char *other_field(const char *q, const char *e)
{
    while (q < e && *q != ',' && *q != '\n' && *q != '\r') {
        if (*q == '\0') {
            return NULL;
        }
        q++;
    }
    return q;
}

/* The field at q as a key of the text tables: its length up to the comma that ends it (1..7)
 * and its bytes zero-padded in *key; 0 when no comma follows within 8 bytes or the field is
 * empty. Reads 8 bytes from q. The bytes before the comma may run over the line's end: such a
 * text is never kept (a kept text is a number up to its comma), so it never matches. */
static TRACE_INLINE unsigned text_key(const char *q, uint64_t *key)
{
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__ && defined(__GNUC__)
    uint64_t w, x, z;
    unsigned n;
    memcpy(&w, q, sizeof(w));
    x = w ^ 0x2C2C2C2C2C2C2C2Cull; /* commas become zero bytes */
    /* the high bit of the lowest zero byte (higher flags may be false; the lowest is exact) */
    z = (x - 0x0101010101010101ull) & ~x & 0x8080808080808080ull;
    if (z == 0) {
        return 0;
    }
    n = (unsigned)__builtin_ctzll(z) >> 3;
    *key = w & ((1ull << (8u * n)) - 1u); /* n <= 7 */
    return n;
#else
    (void)q;
    *key = 0;
    return 0; /* no tables: every field parsed */
#endif
}

static TRACE_INLINE trace_text_memo_t *text_slot(trace_text_memo_t *tab, int bits, uint64_t key)
{
    return &tab[(key * 0x9E3779B97F4A7C15ull) >> (64 - bits)];
}

/* sin and cos of A degrees (in [-180, 180)), as the sweep's circular mean of the true angle takes
 * them: sin(A * pi / 180) and cos(A * pi / 180), computed once per value in the slot of its
 * hundredth of a degree (the writers' precision; the true angle drifts, so the slots in use stay
 * close together) and kept with the value's bits */
static void aoa_sincos(trace_reader_t *t, double a, double *s, double *c)
{
    long i = (long)(a * 100.0 + 18000.5);
    trace_sincos_t *e = &t->sincos[i < 0 ? 0 : i >= TRACE_SINCOS_SLOTS ? TRACE_SINCOS_SLOTS - 1 : i];
    uint64_t bits;
    memcpy(&bits, &a, sizeof(bits));
    if ((e->key ^ TRACE_SINCOS_EMPTY) != bits) {
        double x = a * TRACE_PI / 180.0;
        e->key = bits ^ TRACE_SINCOS_EMPTY;
        e->s = sin(x);
        e->c = cos(x);
    }
    *s = e->s;
    *c = e->c;
}

/* angle_deg, through the table of texts seen before: the value and its bin (row->bin1) */
static TRACE_INLINE const char *angle_fast(trace_reader_t *t, const char *q, const char *e,
                                           trace_row_t *row)
{
    uint64_t key = 0;
    unsigned n = text_key(q, &key);
    trace_text_memo_t *m = text_slot(t->angles, TRACE_ANGLE_BITS, key);
    const char *end;
    uint16_t bin;
    if (n != 0 && m->len == n && m->w == key) {
        row->angle_deg = m->v;
        row->bin1 = m->bin1;
        return q + n;
    }
    end = scan_number(q, e, &row->angle_deg);
    if (n == 0 || end != q + n) {
        return end; /* not kept; bin1 0: add_row bins it */
    }
    m->w = key;
    m->len = n;
    m->v = row->angle_deg;
    m->bin1 = arrest_sweep_bin_of((arrest_real_t)row->angle_deg, &bin) == ARREST_OK ? bin + 1u : 0u;
    row->bin1 = m->bin1;
    return end;
}

/* rssi_dbm: [-]digits within the radio's range */
static TRACE_INLINE const char *rssi_fast(const char *q, trace_row_t *row)
{
    uint64_t u;
    int neg = *q == '-';
    q = scan_uint(q + neg, 6, &u);
    if (q == NULL) {
        return NULL;
    }
    row->rssi_dbm = neg ? -(long)u : (long)u;
    if (row->rssi_dbm < ARREST_RSSI_MIN_DBM || row->rssi_dbm > ARREST_RSSI_MAX_DBM) {
        return NULL;
    }
    return q;
}

/* true_aoa_deg, through the table of texts seen before: the value, its sin and cos */
static TRACE_INLINE const char *aoa_fast(trace_reader_t *t, const char *q, const char *e,
                                         trace_row_t *row)
{
    uint64_t key = 0;
    unsigned n;
    trace_text_memo_t *m;
    const char *end;
    if (q == e || *q == ',') {
        return q;
    }
    n = text_key(q, &key);
    m = text_slot(t->aoas, TRACE_AOA_BITS, key);
    if (n != 0 && m->len == n && m->w == key) {
        row->true_aoa = m->v; /* kept only in range */
        row->aoa_sin = m->s;
        row->aoa_cos = m->c;
        row->has_sincos = 1;
        row->has_aoa = 1;
        return q + n;
    }
    end = scan_number(q, e, &row->true_aoa);
    if (end == NULL || !opt_in_range(K_TA, row->true_aoa)) {
        return NULL;
    }
    row->has_aoa = 1;
    if (n != 0 && end == q + n) {
        m->w = key;
        m->len = n;
        m->v = row->true_aoa;
        aoa_sincos(t, m->v, &m->s, &m->c);
        row->aoa_sin = m->s;
        row->aoa_cos = m->c;
        row->has_sincos = 1;
    }
    return end;
}

/* v_f_mps, turn_deg and obstacle of the standard order with the comma after them: the row
 * before's text again (one comparison of up to 32 bytes), or field by field, kept when all three
 * pass. Returns where true_d_m begins (which changes from row to row far more often: a field of
 * its own) or NULL. */
static TRACE_INLINE const char *span_fast(trace_reader_t *t, const char *q, const char *e,
                                          trace_row_t *row, double *obstacle)
{
    trace_span_memo_t *m = &t->span;
    const char *f = q;
    uint64_t w[4];
    size_t n;
    int j;
    memcpy(w, q, sizeof(w)); /* the read block has CSV_READ_SLACK bytes after it */
    if (m->len != 0 &&
        (((w[0] ^ m->w[0]) & m->mask[0]) | ((w[1] ^ m->w[1]) & m->mask[1]) |
         ((w[2] ^ m->w[2]) & m->mask[2]) | ((w[3] ^ m->w[3]) & m->mask[3])) == 0) {
        row->vf = m->vf;
        row->turn = m->turn;
        *obstacle = m->obstacle;
        row->has_vf = m->has_vf;
        row->has_turn = m->has_turn;
        row->has_obstacle = m->has_obstacle;
        return q + m->len;
    }
    q = next_field(opt_field_fast(t, K_VF, q, e, &row->vf, &row->has_vf));
    q = q ? next_field(opt_field_fast(t, K_TURN, q, e, &row->turn, &row->has_turn)) : NULL;
    q = q ? next_field(opt_field_fast(t, K_OBSTACLE, q, e, obstacle, &row->has_obstacle)) : NULL;
    n = q != NULL ? (size_t)(q - f) : 0;
    m->len = n <= 32 ? n : 0;
    if (m->len != 0) { /* the first n bytes from f (a text of numbers and commas, no line end) */
        for (j = 0; j < 4; j++) {
            size_t b = n > 8u * (size_t)j ? n - 8u * (size_t)j : 0;
            m->mask[j] = b >= 8 ? ~0ull : (1ull << (8 * b)) - 1u;
            m->w[j] = w[j] & m->mask[j];
        }
        m->vf = row->vf;
        m->turn = row->turn;
        m->obstacle = *obstacle;
        m->has_vf = row->has_vf;
        m->has_turn = row->has_turn;
        m->has_obstacle = row->has_obstacle;
    }
    return q;
}

/* The fields of a row in the standard column order (traces/FORMAT.md, what the writers emit):
 * straight-line code, no dispatch by column. Returns the end of the last field or NULL. */
static TRACE_INLINE const char *std_fields(trace_reader_t *t, const char *q, const char *e,
                                           trace_row_t *row, double *obstacle)
{
#if TRACE_TS_MEMO
    q = next_field(ts_fast(t, q, e, &row->t_s));
#else
    q = next_field(scan_number(q, e, &row->t_s));
#endif
    q = q ? next_field(sweep_fast(t, q, e, row)) : NULL;
    q = q ? next_field(angle_fast(t, q, e, row)) : NULL;
    q = q ? rssi_fast(q, row) : NULL;
    if (t->std == TRACE_STD_FOUR || q == NULL) {
        return q;
    }
    q = next_field(q);
    if (t->std == TRACE_STD_FOUR_MORE) {
        return q ? other_field(q, e) : NULL;
    }
    q = q ? span_fast(t, q, e, row, obstacle) : NULL;
    q = q ? next_field(opt_field_fast(t, K_TD, q, e, &row->true_d, &row->has_d)) : NULL;
    q = q ? next_field(aoa_fast(t, q, e, row)) : NULL;
    return q ? opt_field_fast(t, K_TV, q, e, &row->true_vl, &row->has_vl) : NULL;
}

/* The fields of a row in any column order, by the kind of each; returns the end of the last
 * field, or NULL when the row is not for the fast path. */
static const char *any_fields(trace_reader_t *t, const char *q, const char *e, trace_row_t *row,
                              double *obstacle)
{
    int i;
    for (i = 0;; i++) {
        switch (t->kind[i]) {
        case K_OTHER:
            q = other_field(q, e);
            break;
        case K_T:
#if TRACE_TS_MEMO
            q = ts_fast(t, q, e, &row->t_s);
#else
            q = scan_number(q, e, &row->t_s);
#endif
            break;
        case K_ANGLE:
            q = angle_fast(t, q, e, row);
            break;
        case K_SWEEP:
            q = sweep_fast(t, q, e, row);
            break;
        case K_RSSI:
            q = rssi_fast(q, row);
            break;
        case K_TA:
            q = aoa_fast(t, q, e, row);
            break;
        case K_VF:
            q = opt_field_fast(t, K_VF, q, e, &row->vf, &row->has_vf);
            break;
        case K_TURN:
            q = opt_field_fast(t, K_TURN, q, e, &row->turn, &row->has_turn);
            break;
        case K_OBSTACLE:
            q = opt_field_fast(t, K_OBSTACLE, q, e, obstacle, &row->has_obstacle);
            break;
        case K_TD:
            q = opt_field_fast(t, K_TD, q, e, &row->true_d, &row->has_d);
            break;
        case K_TV:
            q = opt_field_fast(t, K_TV, q, e, &row->true_vl, &row->has_vl);
            break;
        default: /* K_MANY: a field after the most a row may have */
            return NULL;
        }
        if (q == NULL || *q != ',') {
            break; /* the end of the line, or something a field cannot end with */
        }
        q++;
    }
    return i < t->c.max_index ? NULL : q;
}

/* The checks of a parsed row across fields and rows; 1 accepts it (the reader's state updated) */
static TRACE_INLINE int row_accept(trace_reader_t *t, trace_row_t *row, double obstacle)
{
    if (row->angle_deg < -180.0 || row->angle_deg >= 180.0 || row->t_s < t->prev_t ||
        row->sweep < t->prev_sweep) {
        return 0;
    }
    row->obstacle = row->has_obstacle && obstacle == 1.0;
    t->rows++;
    t->prev_t = row->t_s;
    t->prev_sweep = row->sweep;
    return 1;
}

/* Returns 1 with *row and the reader's state what the general path would have made of the line;
 * 0 (nothing changed but *row and the kept fields, which are exact) when the general path must
 * read it. */
static int fast_row(trace_reader_t *t, const char *p, size_t n, trace_row_t *row)
{
    const char *e = p + n - 1; /* the '\n' */
    const char *q;
    double obstacle = 0.0;
    if (n < 2 || *e != '\n' || t->r.at_start) {
        return 0; /* no end of line (last line, overlong), empty line, first line */
    }
    if (e[-1] == '\r') {
        e--;
    }
    if (e == p || (size_t)(e - p) > CSV_MAX_LINE || *p == ' ' || *p == '\t' || *p == '#') {
        return 0; /* blank, overlong, comment, or a first field to trim */
    }
    q = t->std ? std_fields(t, p, e, row, &obstacle) : any_fields(t, p, e, row, &obstacle);
    return q == e && row_accept(t, row, obstacle);
}

/* fast_row for the standard column order, straight from the read block: the line's end is where
 * the last field ends (no search for it first). The scanners stop at the sentinel byte after the
 * block's data (csv.h) at the latest. Returns the line's length with its end of line, which the
 * caller consumes, or 0 (nothing consumed; *row and the kept fields as for fast_row). */
static size_t std_line(trace_reader_t *t, trace_row_t *row)
{
    csv_reader_t *r = &t->r;
    const char *p = r->data + r->in_pos;
    const char *end = r->data + r->in_end; /* the sentinel, never a field's byte */
    const char *q;
    double obstacle = 0.0;
    size_t n;
    if (p == end) {
        return 0;
    }
    q = std_fields(t, p, end, row, &obstacle);
    if (q == NULL || (size_t)(q - p) > CSV_MAX_LINE) {
        return 0;
    }
    if (*q == '\n') {
        n = (size_t)(q - p) + 1;
    } else if (*q == '\r' && q[1] == '\n') {
        n = (size_t)(q - p) + 2;
    } else {
        return 0; /* the sentinel (a line over the block's end), or a byte no field ends with */
    }
    return row_accept(t, row, obstacle) ? n : 0;
}

/* csv_fail for the first optional column out of range (row_range), else 1. */
static int range_fail(trace_reader_t *t, const trace_row_t *row)
{
    const trace_cols_t *c = &t->c;
    const int col[5] = { c->turn, c->vf, c->td, c->ta, c->tv };
    const double lim[5] = { 0, ARREST_V_LIMIT_MPS, ARREST_D_LIMIT_M, 0, ARREST_V_LIMIT_MPS };
    char why[64];
    int k = row_range(row);
    if (k < 0) {
        return 1;
    }
    snprintf(why, sizeof(why), range_names[k][1], lim[k]);
    return csv_fail(&t->r, "%s %s %s", range_names[k][0], t->r.field[col[k]], why);
}

int trace_next_row(trace_reader_t *t, trace_row_t *row)
{
    csv_reader_t *r = &t->r;
    const trace_cols_t *c = &t->c;
    int rc;
    int prc;
    double v;
    static const trace_row_t zero_row;
    *row = zero_row; /* (memset here is a slow `rep stos` on x86) */
    if (t->std && !r->at_start && !t->general_only) {
        size_t n = std_line(t, row);
        if (n != 0) {
            r->in_pos += n; /* what csv_next_raw would have returned */
            r->line++;
            return 1;
        }
        *row = zero_row;
    }
    for (;;) {
        const char *line;
        size_t n;
        rc = csv_next_raw(r, &line, &n);
        if (rc <= 0) {
            return rc;
        }
        if (!t->general_only && fast_row(t, line, n, row)) {
            return 1;
        }
        rc = csv_cook(r, line, n);
        if (rc < 0) {
            return -1;
        }
        if (rc == 1) {
            break;
        }
    }
    *row = zero_row; /* fast_row may have filled some of it */
    t->rows++;
    if (r->nfield <= c->max_index) {
        return csv_fail(r, "expected %d fields as in the header, found %d", c->max_index + 1, r->nfield);
    }
    if (csv_field_double(r, c->t, "t_s", &row->t_s) != 0) {
        return -1;
    }
    if (csv_parse_long(r->field[c->sweep], 0, 2000000000L, &row->sweep) != 0) {
        return csv_fail(r, "column 'sweep': '%s' is not a non-negative integer", r->field[c->sweep]);
    }
    if (csv_field_double(r, c->angle, "angle_deg", &row->angle_deg) != 0) {
        return -1;
    }
    if (row->angle_deg < -180.0 || row->angle_deg >= 180.0) {
        return csv_fail(r, "angle_deg %s outside [-180, 180)", r->field[c->angle]);
    }
    prc = csv_parse_long(r->field[c->rssi], ARREST_RSSI_MIN_DBM, ARREST_RSSI_MAX_DBM, &row->rssi_dbm);
    if (prc != 0) {
        double dv;
        int drc = csv_parse_double(r->field[c->rssi], &dv);
        if (drc == -2) {
            return csv_fail(r, "column 'rssi_dbm': '%s' is not finite", r->field[c->rssi]);
        }
        if (prc == -2 || drc == 0) {
            return csv_fail(r, "rssi_dbm %s outside the radio range [%d, %d] dBm (or not an integer)",
                            r->field[c->rssi], ARREST_RSSI_MIN_DBM, ARREST_RSSI_MAX_DBM);
        }
        return csv_fail(r, "column 'rssi_dbm': '%s' is not an integer", r->field[c->rssi]);
    }
    if (row->t_s < t->prev_t) {
        return csv_fail(r, "t_s %s goes backwards (previous row %.9g)", r->field[c->t], t->prev_t);
    }
    if (row->sweep < t->prev_sweep) {
        return csv_fail(r, "sweep id %ld goes backwards (previous row %ld)", row->sweep, t->prev_sweep);
    }
    t->prev_t = row->t_s;
    t->prev_sweep = row->sweep;
    if ((row->has_vf = opt_field(r, c->vf, "v_f_mps", &row->vf)) < 0 ||
        (row->has_turn = opt_field(r, c->turn, "turn_deg", &row->turn)) < 0 ||
        (row->has_d = opt_field(r, c->td, "true_d_m", &row->true_d)) < 0 ||
        (row->has_aoa = opt_field(r, c->ta, "true_aoa_deg", &row->true_aoa)) < 0 ||
        (row->has_vl = opt_field(r, c->tv, "true_v_l_mps", &row->true_vl)) < 0 ||
        (row->has_obstacle = opt_field(r, c->obstacle, "obstacle", &v)) < 0) {
        return -1;
    }
    if (row->has_obstacle) {
        if (v != 0.0 && v != 1.0) {
            return csv_fail(r, "obstacle '%s' is not 0 or 1", r->field[c->obstacle]);
        }
        row->obstacle = v == 1.0;
    }
    return range_fail(t, row);
}

static int add_row(trace_reader_t *t, trace_sweep_t *s, const trace_row_t *row)
{
    arrest_err_t e;
    if (s->rows == 0) {
        memset(s, 0, sizeof(*s));
        s->id = row->sweep;
        arrest_sweep_init(&s->sw);
        s->t_first = row->t_s;
        s->has_vf = row->has_vf;
        s->vf = row->vf;
        s->has_turn = row->has_turn;
        s->turn = row->turn;
        s->obstacle = row->obstacle;
    }
    s->rows++;
    s->t_last = row->t_s;
    /* arrest_sweep_add is arrest_sweep_bin_of, then arrest_sweep_add_bin */
    e = row->bin1 != 0 ? arrest_sweep_add_bin(&s->sw, (uint16_t)(row->bin1 - 1u), (int16_t)row->rssi_dbm)
                       : arrest_sweep_add(&s->sw, (arrest_real_t)row->angle_deg, (int16_t)row->rssi_dbm);
    if (e != ARREST_OK) {
        return csv_fail(&t->r, "sample refused: %s", arrest_strerror(e));
    }
    if (row->has_d) {
        s->sum_d += row->true_d;
        s->n_d++;
    }
    if (row->has_aoa) {
        double sn = row->aoa_sin, cs = row->aoa_cos;
        if (!row->has_sincos) {
            aoa_sincos(t, row->true_aoa, &sn, &cs);
        }
        s->sum_s += sn;
        s->sum_c += cs;
        s->n_a++;
    }
    if (row->has_vl) {
        s->sum_v += row->true_vl;
        s->n_v++;
    }
    return 0;
}

int trace_next_sweep(trace_reader_t *t, trace_sweep_t *s)
{
    trace_row_t row;
    s->rows = 0;
    if (t->have_pending) {
        t->have_pending = 0;
        if (add_row(t, s, &t->pending) != 0) {
            return -1;
        }
    } else if (t->eof) {
        return 0;
    }
    for (;;) {
        int rc = trace_next_row(t, &row);
        if (rc < 0) {
            return -1;
        }
        if (rc == 0) {
            t->eof = 1;
            return s->rows > 0 ? 1 : 0;
        }
        if (s->rows > 0 && row.sweep != s->id) {
            t->pending = row;
            t->have_pending = 1;
            return 1;
        }
        if (add_row(t, s, &row) != 0) {
            return -1;
        }
    }
}

double trace_sweep_true_d(const trace_sweep_t *s)
{
    return s->n_d ? s->sum_d / (double)s->n_d : NAN;
}

double trace_sweep_true_aoa(const trace_sweep_t *s)
{
    return s->n_a ? atan2(s->sum_s, s->sum_c) * 180.0 / TRACE_PI : NAN;
}

double trace_sweep_true_vl(const trace_sweep_t *s)
{
    return s->n_v ? s->sum_v / (double)s->n_v : NAN;
}
