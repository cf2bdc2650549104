/*
 * Streaming CSV reader for the host tools.
 */
#include "csv.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

int csv_fail(csv_reader_t *r, const char *fmt, ...)
{
    char msg[CSV_MAX_LINE + 128];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof(msg), fmt, ap);
    va_end(ap);
    if (r->line > 0) {
        snprintf(r->err, sizeof(r->err), "%s:%lu: %s", r->name, r->line, msg);
    } else {
        snprintf(r->err, sizeof(r->err), "%s: %s", r->name, msg);
    }
    return -1;
}

/* read(2) into data[in_end ..), retrying on EINTR. Returns the count, 0 at end of file, -1 with
 * r->in_errno set. */
static long fill(csv_reader_t *r)
{
    for (;;) {
        size_t want = CSV_READ_BUF - r->in_end;
        ssize_t n;
        if (r->in_limit != 0) {
            unsigned long long at = r->in_base + r->in_end;
            unsigned long long left = r->in_limit > at ? r->in_limit - at : 0;
            want = left < want ? (size_t)left : want;
        }
        n = want > 0 ? read(r->fd, r->data + r->in_end, want) : 0;
        if (n > 0) {
            r->in_end += (size_t)n;
            r->data[r->in_end] = '\0'; /* the sentinel (csv.h) */
            return (long)n;
        }
        if (n == 0) {
            r->in_eof = 1;
            return 0;
        }
        if (errno != EINTR) {
            r->in_errno = errno;
            return -1;
        }
    }
}

int csv_open(csv_reader_t *r, const char *path)
{
    memset(r, 0, offsetof(csv_reader_t, data));
    r->data[0] = '\0'; /* the sentinel of an empty block */
    r->strict_eol = 1;
    r->at_start = 1;
    if (strcmp(path, "-") == 0) {
        r->fp = stdin;
        r->fd = fileno(stdin);
        r->name = "<stdin>";
        return 0;
    }
    r->name = path;
    r->fp = fopen(path, "rb");
    if (r->fp == NULL) {
        return csv_fail(r, "cannot open: %s", strerror(errno));
    }
    r->owns_fp = 1;
    r->fd = fileno(r->fp);
    /* fopen succeeds on a directory on Linux; reading it fails with EISDIR. The first block is
     * read now (the file is read with read(2) only, never through the FILE's buffer). */
    if (fill(r) < 0) {
        int e = r->in_errno;
        fclose(r->fp);
        r->fp = NULL;
        return csv_fail(r, "cannot read: %s", strerror(e));
    }
    return 0;
}

void csv_close(csv_reader_t *r)
{
    if (r->owns_fp && r->fp != NULL) {
        fclose(r->fp);
    }
    r->fp = NULL;
}

long csv_tell(const csv_reader_t *r)
{
    return (long)(r->in_base + r->in_pos);
}

int csv_seek(csv_reader_t *r, unsigned long long off, unsigned long line, unsigned long long limit)
{
    if (r->fp == NULL || r->fp == stdin || lseek(r->fd, (off_t)off, SEEK_SET) != (off_t)off) {
        return csv_fail(r, "cannot seek to byte %llu", off);
    }
    r->in_base = off;
    r->in_pos = 0;
    r->in_end = 0;
    r->data[0] = '\0';
    r->in_eof = 0;
    r->in_errno = 0;
    r->in_limit = limit;
    r->at_start = 0;
    r->line = line;
    return 0;
}

int csv_next_raw(csv_reader_t *r, const char **line, size_t *len)
{
    /* fgets(buf, sizeof(r->buf), fp) reads up to and including '\n', at most this many bytes */
    const size_t most = sizeof(r->buf) - 1;
    for (;;) {
        const char *s = r->data + r->in_pos;
        size_t avail = r->in_end - r->in_pos;
        const char *nl = memchr(s, '\n', avail < most ? avail : most);
        size_t n;
        if (nl != NULL) {
            n = (size_t)(nl - s) + 1;
        } else if (avail >= most) {
            n = most;
        } else if (r->in_eof && avail > 0) {
            n = avail; /* the last line, without end of line */
        } else if (r->in_eof) {
            return 0;
        } else {
            if (r->in_errno == 0) {
                /* keep the partial line, read the next block after it */
                if (r->in_pos > 0) {
                    memmove(r->data, s, avail);
                    r->in_base += r->in_pos;
                    r->in_pos = 0;
                    r->in_end = avail;
                    r->data[r->in_end] = '\0'; /* the sentinel, if nothing more comes */
                }
                if (fill(r) != -1) {
                    continue;
                }
            }
            /* as fgets: a read error loses the partial line */
            r->line++;
            return csv_fail(r, "read error: %s", strerror(r->in_errno));
        }
        r->in_pos += n;
        r->line++;
        *line = s;
        *len = n;
        return 1;
    }
}

static char *trim(char *s)
{
    char *e;
    while (*s == ' ' || *s == '\t') {
        s++;
    }
    e = s + strlen(s);
    while (e > s && (e[-1] == ' ' || e[-1] == '\t')) {
        *--e = '\0';
    }
    return s;
}

int csv_cook(csv_reader_t *r, const char *line, size_t n)
{
    char *p;
    size_t len;
    /* before anything that stops at a NUL (strlen): a NUL would otherwise cut the line short,
     * reported as a truncated last line or its rest silently dropped (reliability R8) */
    if (memchr(line, '\0', n) != NULL) {
        return csv_fail(r, "NUL byte in line");
    }
    memcpy(r->buf, line, n); /* n < sizeof(r->buf): the bytes fgets would have stored */
    r->buf[n] = '\0';
    len = strlen(r->buf);
    if (len == 0 || r->buf[len - 1] != '\n') {
        if (len > CSV_MAX_LINE + 1 || (!r->in_eof && len >= sizeof(r->buf) - 1)) {
            return csv_fail(r, "line longer than %d bytes", CSV_MAX_LINE);
        }
        if (r->strict_eol) {
            return csv_fail(r, "truncated last line (no end of line)");
        }
    } else {
        r->buf[--len] = '\0';
    }
    if (len > 0 && r->buf[len - 1] == '\r') {
        r->buf[--len] = '\0';
    }
    if (len > CSV_MAX_LINE) {
        return csv_fail(r, "line longer than %d bytes", CSV_MAX_LINE);
    }
    p = r->buf;
    if (r->at_start) {
        r->at_start = 0;
        if ((unsigned char)p[0] == 0xEF && (unsigned char)p[1] == 0xBB &&
            (unsigned char)p[2] == 0xBF) {
            p += 3; /* UTF-8 byte-order mark */
        }
    }
    {
        char *q = p;
        while (*q == ' ' || *q == '\t') {
            q++;
        }
        if (*q == '\0') {
            return 0; /* blank line */
        }
        if (*q == '#') {
            if (!r->have_comment) {
                snprintf(r->comment, sizeof(r->comment), "%s", q);
                r->have_comment = 1;
            }
            return 0;
        }
    }
    r->nfield = 0;
    for (;;) {
        char *c = strchr(p, ',');
        if (r->nfield == CSV_MAX_FIELDS) {
            return csv_fail(r, "more than %d fields", CSV_MAX_FIELDS);
        }
        if (c != NULL) {
            *c = '\0';
        }
        r->field[r->nfield++] = trim(p);
        if (c == NULL) {
            break;
        }
        p = c + 1;
    }
    return 1;
}

int csv_next(csv_reader_t *r)
{
    for (;;) {
        const char *line;
        size_t n;
        int rc = csv_next_raw(r, &line, &n);
        if (rc <= 0) {
            return rc;
        }
        rc = csv_cook(r, line, n);
        if (rc != 0) {
            return rc;
        }
    }
}

int csv_column(const csv_reader_t *r, const char *name)
{
    int i;
    for (i = 0; i < r->nfield; i++) {
        if (strcmp(r->field[i], name) == 0) {
            return i;
        }
    }
    return -1;
}

/* Exact fast path (Clinger): a decimal with at most 15 significant digits and at most 22 digits
 * after the point is m / 10^k with m < 2^53 and 10^k exact, so one correctly rounded division
 * gives the same double as strtod (csv_scan_decimal in csv.h). Returns 1 when it applied. */
static int fast_decimal(const char *s, double *out)
{
    const char *end = s + strlen(s);
    double v;
    const char *q = csv_scan_decimal(s, end, &v);
    if (q != end) {
        return 0; /* exponent or junk (or too many digits): leave it to strtod */
    }
    *out = v;
    return 1;
}

int csv_parse_double(const char *s, double *out)
{
    char *end;
    const char *q = s;
    double v;
    *out = 0.0;
    if (*q == '+' || *q == '-') {
        q++;
    }
    /* decimal digits and a point only: refuse hex, inf, nan and empty fields */
    if (!(isdigit((unsigned char)*q) || (*q == '.' && isdigit((unsigned char)q[1])))) {
        if (strncasecmp(q, "nan", 3) == 0 || strncasecmp(q, "inf", 3) == 0) {
            return -2;
        }
        return -1;
    }
    if (q[0] == '0' && (q[1] == 'x' || q[1] == 'X')) {
        return -1;
    }
    if (fast_decimal(s, out)) {
        return 0;
    }
    errno = 0;
    v = strtod(s, &end);
    if (end == s || *end != '\0') {
        return -1;
    }
    if (!isfinite(v)) {
        return -2;
    }
    *out = v;
    return 0;
}

int csv_parse_long(const char *s, long lo, long hi, long *out)
{
    char *end;
    long v;
    *out = 0;
    if (*s == '\0') {
        return -1;
    }
    errno = 0;
    v = strtol(s, &end, 10);
    if (end == s || *end != '\0') {
        return -1;
    }
    if (errno == ERANGE || v < lo || v > hi) {
        return -2;
    }
    *out = v;
    return 0;
}

int csv_field_double(csv_reader_t *r, int idx, const char *column, double *out)
{
    int rc = csv_parse_double(r->field[idx], out);
    if (rc == -1) {
        return csv_fail(r, "column '%s': '%s' is not a number", column, r->field[idx]);
    }
    if (rc == -2) {
        return csv_fail(r, "column '%s': '%s' is not finite", column, r->field[idx]);
    }
    return 0;
}

/* ---- exact %.Pg ---- */

#if defined(__SIZEOF_INT128__)
__extension__ typedef unsigned __int128 csv_u128;

/* |v| = m * 2^q (m < 2^53) times 10^s, s >= 0: the integer part in *ip, rounded half to even to
 * an integer in *rp (the remainder is exact). Returns 0, or -1 when 128 bits do not hold it. */
static int scaled(uint64_t m, int q, int s, uint64_t *ip, uint64_t *rp)
{
    static const uint64_t p10[20] = { 1ull, 10ull, 100ull, 1000ull, 10000ull, 100000ull, 1000000ull,
                                      10000000ull, 100000000ull, 1000000000ull, 10000000000ull,
                                      100000000000ull, 1000000000000ull, 10000000000000ull,
                                      100000000000000ull, 1000000000000000ull,
                                      10000000000000000ull, 100000000000000000ull,
                                      1000000000000000000ull, 10000000000000000000ull };
    csv_u128 x;
    if (s < 0 || s > 22) {
        return -1;
    }
    /* 10^s = 10^a * 10^b with a, b <= 11; m * 10^22 < 2^53 * 2^73.1 < 2^128 */
    x = (csv_u128)m * p10[s > 11 ? 11 : s];
    if (s > 11) {
        x *= p10[s - 11];
    }
    if (q >= 0) {
        if (q > 60 || (x >> (127 - q)) != 0) {
            return -1;
        }
        x <<= q;
        if ((x >> 64) != 0) {
            return -1;
        }
        *ip = (uint64_t)x;
        *rp = (uint64_t)x;
    } else {
        int k = -q;
        csv_u128 i, rem, half;
        if (k >= 127) {
            return -1;
        }
        i = x >> k;
        rem = x & ((((csv_u128)1) << k) - 1);
        half = ((csv_u128)1) << (k - 1);
        if ((i >> 64) != 0) {
            return -1;
        }
        *ip = (uint64_t)i;
        if (rem > half || (rem == half && (i & 1u) != 0)) {
            i++;
        }
        *rp = (uint64_t)i;
    }
    return 0;
}

static int format_g_exact(char *dst, double v, int prec)
{
    static const uint64_t p10[18] = { 1ull, 10ull, 100ull, 1000ull, 10000ull, 100000ull, 1000000ull,
                                      10000000ull, 100000000ull, 1000000000ull, 10000000000ull,
                                      100000000000ull, 1000000000000ull, 10000000000000ull,
                                      100000000000000ull, 1000000000000000ull,
                                      10000000000000000ull, 100000000000000000ull };
    uint64_t bits;
    uint64_t m;
    uint64_t ip = 0, n = 0;
    int bexp, q, b, e, i, last, tries;
    char dg[17];
    char *d = dst;
    memcpy(&bits, &v, sizeof(bits));
    bexp = (int)((bits >> 52) & 0x7ffu);
    m = bits & ((1ull << 52) - 1u);
    if (bexp == 0x7ff || prec < 1 || prec > 17) {
        return -1;
    }
    if (bits >> 63) {
        *d++ = '-';
    }
    if (bexp == 0) {
        if (m != 0) {
            return -1; /* subnormal */
        }
        *d++ = '0';
        *d = '\0';
        return (int)(d - dst);
    }
    m |= 1ull << 52;
    q = bexp - 1075;
    b = bexp - 1023; /* 2^b <= |v| < 2^(b+1) */
    /* first guess of floor(log10 |v|), within one of it; corrected below */
    e = b >= 0 ? (b * 78913) >> 18 : -(((-b) * 78913 + (1 << 18) - 1) >> 18);
    for (tries = 0;; tries++) {
        if (tries > 3 || scaled(m, q, prec - 1 - e, &ip, &n) != 0) {
            return -1;
        }
        if (ip >= p10[prec]) {
            e++;
        } else if (ip < p10[prec - 1]) {
            e--;
        } else {
            break;
        }
    }
    if (n == p10[prec]) { /* rounded up to the next power of ten */
        n = p10[prec - 1];
        e++;
    }
    for (i = prec - 1; i >= 0; i--) {
        dg[i] = (char)('0' + (int)(n % 10u));
        n /= 10u;
    }
    last = prec - 1;
    while (last > 0 && dg[last] == '0') {
        last--;
    }
    if (e < -4 || e >= prec) {
        int ae = e < 0 ? -e : e;
        *d++ = dg[0];
        if (last >= 1) {
            *d++ = '.';
            memcpy(d, dg + 1, (size_t)last);
            d += last;
        }
        *d++ = 'e';
        *d++ = e < 0 ? '-' : '+';
        if (ae >= 100) {
            *d++ = (char)('0' + ae / 100);
        }
        *d++ = (char)('0' + ae / 10 % 10);
        *d++ = (char)('0' + ae % 10);
    } else if (e >= 0) {
        memcpy(d, dg, (size_t)e + 1);
        d += e + 1;
        if (last > e) {
            *d++ = '.';
            memcpy(d, dg + e + 1, (size_t)(last - e));
            d += last - e;
        }
    } else {
        *d++ = '0';
        *d++ = '.';
        for (i = 0; i < -e - 1; i++) {
            *d++ = '0';
        }
        memcpy(d, dg, (size_t)last + 1);
        d += last + 1;
    }
    *d = '\0';
    return (int)(d - dst);
}
#endif

int csv_format_g(char *dst, double v, int prec)
{
#if defined(__SIZEOF_INT128__)
    int n = format_g_exact(dst, v, prec);
    if (n >= 0) {
        return n;
    }
#endif
    return snprintf(dst, 32, "%.*g", prec, v);
}

int csv_format_long(char *dst, long v)
{
    char tmp[24];
    int n = 0;
    char *d = dst;
    unsigned long u = (unsigned long)v;
    if (v < 0) {
        *d++ = '-';
        u = 0ul - u;
    }
    do {
        tmp[n++] = (char)('0' + (int)(u % 10u));
        u /= 10u;
    } while (u != 0);
    while (n > 0) {
        *d++ = tmp[--n];
    }
    *d = '\0';
    return (int)(d - dst);
}
