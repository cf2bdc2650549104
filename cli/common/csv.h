/*
 * Streaming CSV reader shared by the host tools: one line at a time from a fixed buffer (constant
 * memory), `#` comment lines and blank lines skipped, a UTF-8 byte-order mark and CRLF line ends
 * accepted, overlong lines and a last line without end of line refused. Every error message has
 * the form "FILE:LINE: what is wrong". Also the locale-independent number parsers and an exact
 * number formatter (the same bytes as printf's %.Pg).
 *
 * The input is read with read(2) in blocks of CSV_READ_BUF bytes (returning what is available, so
 * a live pipe is not held back); lines are cut from the block exactly as fgets() into a buffer of
 * CSV_MAX_LINE + 3 bytes would cut them, so every line number and message is what it was with
 * fgets.
 */
#ifndef ARREST_CLI_CSV_H
#define ARREST_CLI_CSV_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/** Longest accepted line, bytes, without the end of line. */
#define CSV_MAX_LINE 4096
/** Most fields in one row. */
#define CSV_MAX_FIELDS 64
/** Size of the block read at once, bytes (at least CSV_MAX_LINE + 3). */
#define CSV_READ_BUF (256 * 1024)
/** Bytes after the block that may be read (never used) by word-wise field comparisons. The first
 * of them, data[in_end], is a NUL sentinel once anything was read: a scanner of the block's
 * bytes that stops at a NUL stops before the end of the data read. */
#define CSV_READ_SLACK 32

typedef struct {
    FILE *fp;
    const char *name;          /* file name for messages ("-" shows as "<stdin>") */
    unsigned long line;        /* number of the line last read, counting from 1 */
    int owns_fp;
    int at_start;              /* the next byte is the first of the file (BOM check) */
    int strict_eol;            /* 1: a last line without end of line is an error */
    char buf[CSV_MAX_LINE + 3];
    int nfield;
    char *field[CSV_MAX_FIELDS];
    char comment[CSV_MAX_LINE + 3]; /* the first comment line of the file, if any */
    int have_comment;
    char err[CSV_MAX_LINE + 256];
    /* the read block: bytes [in_pos, in_end) of data are not yet consumed */
    int fd;
    int in_eof;                /* read(2) returned 0: no more input */
    int in_errno;              /* errno of a failed read(2), 0 if none */
    size_t in_pos, in_end;
    unsigned long long in_base; /* file offset of data[0] */
    unsigned long long in_limit; /* 0, or the file offset where this reader's input ends (csv_seek) */
    char data[CSV_READ_BUF + CSV_READ_SLACK]; /* last: csv_open does not clear it */
} csv_reader_t;

/* Open PATH ("-" = stdin). Returns 0, or -1 with r->err set. */
int csv_open(csv_reader_t *r, const char *path);
void csv_close(csv_reader_t *r);

/* Read the next data row into r->field[0 .. r->nfield-1]. Returns 1 for a row, 0 at end of
 * file, -1 on error (r->err set). Comment and blank lines are skipped. */
int csv_next(csv_reader_t *r);

/* csv_next() in two steps, for readers with a fast path of their own (trace.c).
 * csv_next_raw: the next line exactly as fgets() would return it (its end of line included, no
 * NUL added), valid until the next call; r->line counts it. Returns 1, 0 at end of file, -1 on a
 * read error (r->err set).
 * csv_cook: what csv_next does with that line: checks, comment, blank, fields (copied to r->buf).
 * Returns 1 a row, 0 a comment or blank line (read the next), -1 an error (r->err set). */
int csv_next_raw(csv_reader_t *r, const char **line, size_t *len);
int csv_cook(csv_reader_t *r, const char *line, size_t len);

/* Bytes of the input consumed so far (the position after the last line read). */
long csv_tell(const csv_reader_t *r);

/* Go on reading a regular file at byte OFF, as if LINE lines came before it, and end the input at
 * byte LIMIT (0: at the end of the file): for readers of one part of a file (trace_par.c).
 * Returns 0, or -1 (r->err set) when the file cannot seek there. */
int csv_seek(csv_reader_t *r, unsigned long long off, unsigned long line, unsigned long long limit);

/* Set r->err to "FILE:LINE: <printf message>" and return -1. */
int csv_fail(csv_reader_t *r, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Index of column NAME among the header fields, or -1. */
int csv_column(const csv_reader_t *r, const char *name);

/* Parse a decimal number (no hex, no inf/nan). Returns 0 ok, -1 not a number, -2 not finite. */
int csv_parse_double(const char *s, double *out);

/* Parse an integer in [lo, hi]. Returns 0 ok, -1 not an integer, -2 out of range. */
int csv_parse_long(const char *s, long lo, long hi, long *out);

/* Parse field IDX of the current row as a finite number, with a message naming COLUMN on
 * failure. Returns 0 or -1 (r->err set). */
int csv_field_double(csv_reader_t *r, int idx, const char *column, double *out);

/* The exact fast path of csv_parse_double, on [s, end): [+-]digits[.digits] with at most 15
 * significant digits and 22 after the point, m / 10^k in one correctly rounded division (the
 * same double as strtod). Returns a pointer to the first byte after the number (which may be
 * `end` or any other byte; the caller decides whether that ends the field), or NULL when the
 * text is not such a number (no digit, too many digits): then only strtod knows. Never reads at
 * or beyond `end`. */
static inline const char *csv_scan_decimal(const char *s, const char *end, double *out)
{
    static const double pow10[23] = { 1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                      1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                      1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22 };
    const char *q = s;
    uint64_t m = 0;
    int digits = 0;
    int frac = 0;
    int neg = 0;
    double v;
    if (q < end && (*q == '-' || *q == '+')) {
        neg = *q == '-';
        q++;
    }
    /* as csv_parse_double: a digit first, or a point followed by a digit */
    if (!(q < end && ((unsigned)(*q - '0') < 10u ||
                      (*q == '.' && q + 1 < end && (unsigned)(q[1] - '0') < 10u)))) {
        return NULL;
    }
    while (q < end && (unsigned)(*q - '0') < 10u) {
        if (m != 0 || *q != '0') {
            digits++;
        }
        m = m * 10u + (uint64_t)(*q - '0');
        q++;
        if (digits > 15) {
            return NULL;
        }
    }
    if (q < end && *q == '.') {
        q++;
        while (q < end && (unsigned)(*q - '0') < 10u) {
            if (m != 0 || *q != '0') {
                digits++;
            }
            m = m * 10u + (uint64_t)(*q - '0');
            frac++;
            q++;
            if (digits > 15 || frac > 22) {
                return NULL;
            }
        }
    }
    v = (double)m / pow10[frac];
    *out = neg ? -v : v;
    return q;
}

/* Format V as printf's "%.<prec>g" does (prec 1..17), byte for byte, into DST (at least 32
 * bytes); returns the length, the string NUL-terminated. Exact integer arithmetic where it
 * applies (about 1e-14 <= |v| < 10^prec), snprintf otherwise. */
int csv_format_g(char *dst, double v, int prec);

/* Decimal of a signed integer (printf's %ld); returns the length. DST at least 24 bytes. */
int csv_format_long(char *dst, long v);

#endif /* ARREST_CLI_CSV_H */
