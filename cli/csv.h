/*
 * Streaming CSV reader shared by the host tools: one line at a time from a fixed buffer (constant
 * memory), `#` comment lines and blank lines skipped, a UTF-8 byte-order mark and CRLF line ends
 * accepted, overlong lines and a last line without end of line refused. Every error message has
 * the form "FILE:LINE: what is wrong". Also the locale-independent number parsers.
 */
#ifndef ARREST_CLI_CSV_H
#define ARREST_CLI_CSV_H

#include <stdio.h>

/** Longest accepted line, bytes, without the end of line. */
#define CSV_MAX_LINE 4096
/** Most fields in one row. */
#define CSV_MAX_FIELDS 64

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
} csv_reader_t;

/* Open PATH ("-" = stdin). Returns 0, or -1 with r->err set. */
int csv_open(csv_reader_t *r, const char *path);
void csv_close(csv_reader_t *r);

/* Read the next data row into r->field[0 .. r->nfield-1]. Returns 1 for a row, 0 at end of
 * file, -1 on error (r->err set). Comment and blank lines are skipped. */
int csv_next(csv_reader_t *r);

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

#endif /* ARREST_CLI_CSV_H */
