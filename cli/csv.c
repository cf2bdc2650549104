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

int csv_open(csv_reader_t *r, const char *path)
{
    memset(r, 0, sizeof(*r));
    r->strict_eol = 1;
    r->at_start = 1;
    if (strcmp(path, "-") == 0) {
        r->fp = stdin;
        r->name = "<stdin>";
        return 0;
    }
    r->name = path;
    r->fp = fopen(path, "rb");
    if (r->fp == NULL) {
        return csv_fail(r, "cannot open: %s", strerror(errno));
    }
    r->owns_fp = 1;
    {
        /* fopen succeeds on a directory on Linux; reading it fails with EISDIR */
        int c = fgetc(r->fp);
        if (c == EOF && ferror(r->fp)) {
            int e = errno;
            fclose(r->fp);
            r->fp = NULL;
            return csv_fail(r, "cannot read: %s", strerror(e));
        }
        if (c != EOF) {
            ungetc(c, r->fp);
        }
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

int csv_next(csv_reader_t *r)
{
    for (;;) {
        char *p;
        size_t len;
        if (fgets(r->buf, (int)sizeof(r->buf), r->fp) == NULL) {
            if (ferror(r->fp)) {
                r->line++;
                return csv_fail(r, "read error: %s", strerror(errno));
            }
            return 0;
        }
        r->line++;
        len = strlen(r->buf);
        if (len == 0 || r->buf[len - 1] != '\n') {
            if (len > CSV_MAX_LINE + 1 || (!feof(r->fp) && len >= sizeof(r->buf) - 1)) {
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
        if (memchr(p, '\0', len - (size_t)(p - r->buf)) != NULL && strlen(p) < len - (size_t)(p - r->buf)) {
            return csv_fail(r, "NUL byte in line");
        }
        {
            char *q = p;
            while (*q == ' ' || *q == '\t') {
                q++;
            }
            if (*q == '\0') {
                continue; /* blank line */
            }
            if (*q == '#') {
                if (!r->have_comment) {
                    snprintf(r->comment, sizeof(r->comment), "%s", q);
                    r->have_comment = 1;
                }
                continue;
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
 * gives the same double as strtod. Returns 1 when it applied. */
static int fast_decimal(const char *s, double *out)
{
    static const double pow10[23] = { 1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                      1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                      1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22 };
    const char *q = s;
    uint64_t m = 0;
    int digits = 0;
    int frac = 0;
    int neg = 0;
    if (*q == '-' || *q == '+') {
        neg = *q == '-';
        q++;
    }
    while (*q >= '0' && *q <= '9') {
        if (m != 0 || *q != '0') {
            digits++;
        }
        m = m * 10u + (uint64_t)(*q - '0');
        q++;
        if (digits > 15) {
            return 0;
        }
    }
    if (*q == '.') {
        q++;
        while (*q >= '0' && *q <= '9') {
            if (m != 0 || *q != '0') {
                digits++;
            }
            m = m * 10u + (uint64_t)(*q - '0');
            frac++;
            q++;
            if (digits > 15 || frac > 22) {
                return 0;
            }
        }
    }
    if (*q != '\0') {
        return 0; /* exponent or junk: leave it to strtod */
    }
    *out = (double)m / pow10[frac];
    if (neg) {
        *out = -*out;
    }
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
