/*
 * MCAP recordings of the Estimate and Sweep messages (arrest-replay --mcap, arrest-listen --mcap;
 * docs/mcap.md): one channel per message, JSON messages described by a JSON Schema, the
 * combination Foxglove and the `mcap` libraries decode without any extra package.
 *
 * The fields come from the X-lists of publish.h, so a field added to the messages appears in the
 * recording and its schema without an edit here. Reals are written with 17 significant digits
 * (they read back as the same double); NaN and infinities, which JSON cannot carry, as null.
 */
#include "publish.h"

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mcap.h"

enum { KIND_I32, KIND_I64, KIND_F64 };

typedef struct {
    const char *name;
    size_t off;
    int kind;
} field_t;

#define EST_FIELD(f) { #f, offsetof(publish_estimate_t, f), sizeof(((publish_estimate_t *)0)->f) },
#define SWEEP_FIELD(f) { #f, offsetof(publish_sweep_t, f), sizeof(((publish_sweep_t *)0)->f) },
/* kind holds the size until classify() runs */
static field_t est_fields[] = { PUBLISH_ESTIMATE_FIELDS(EST_FIELD) };
static field_t sweep_fields[] = { PUBLISH_SWEEP_FIELDS(SWEEP_FIELD) };
#define N_EST (sizeof(est_fields) / sizeof(est_fields[0]))
#define N_SWEEP (sizeof(sweep_fields) / sizeof(sweep_fields[0]))

/* The messages' fields are int32_t, int64_t or double. An 8-byte field is told apart by storing
 * 0.5 into it: a double keeps it, an integer truncates it to 0. */
static volatile double half = 0.5;
static void classify(field_t *f, size_t n, const unsigned char *probe)
{
    size_t i;
    static const unsigned char zero[8];
    for (i = 0; i < n; i++) {
        size_t size = (size_t)f[i].kind;
        f[i].kind = size == 4 ? KIND_I32 : memcmp(probe + f[i].off, zero, 8) != 0 ? KIND_F64
                                                                                   : KIND_I64;
    }
}

static void classify_fields(void)
{
    static int done;
    static publish_estimate_t e;
    static publish_sweep_t s;
    if (done) {
        return;
    }
#define EST_PROBE(f) e.f = half;
#define SWEEP_PROBE(f) s.f = half;
    PUBLISH_ESTIMATE_FIELDS(EST_PROBE)
    PUBLISH_SWEEP_FIELDS(SWEEP_PROBE)
    classify(est_fields, N_EST, (const unsigned char *)&e);
    classify(sweep_fields, N_SWEEP, (const unsigned char *)&s);
    done = 1;
}

/* ---- JSON text ---- */

typedef struct {
    char buf[24576]; /* a Sweep: 600 array values of at most 24 characters, and the scalars */
    size_t len;
    int overflow;
} text_t;

static void add(text_t *t, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void add(text_t *t, const char *fmt, ...)
{
    va_list ap;
    int k;
    if (t->overflow) {
        return;
    }
    va_start(ap, fmt);
    k = vsnprintf(t->buf + t->len, sizeof(t->buf) - t->len, fmt, ap);
    va_end(ap);
    if (k < 0 || (size_t)k >= sizeof(t->buf) - t->len) {
        t->overflow = 1;
        return;
    }
    t->len += (size_t)k;
}

static void add_real(text_t *t, double v)
{
    if (isfinite(v)) {
        add(t, "%.17g", v);
    } else {
        add(t, "null");
    }
}

static void add_fields(text_t *t, const field_t *f, size_t n, const void *msg)
{
    const unsigned char *p = msg;
    size_t i;
    for (i = 0; i < n; i++) {
        int32_t i32;
        int64_t i64;
        double d;
        add(t, "%s\"%s\":", i == 0 ? "" : ",", f[i].name);
        if (f[i].kind == KIND_I32) {
            memcpy(&i32, p + f[i].off, sizeof(i32));
            add(t, "%ld", (long)i32);
        } else if (f[i].kind == KIND_I64) {
            memcpy(&i64, p + f[i].off, sizeof(i64));
            add(t, "%lld", (long long)i64);
        } else {
            memcpy(&d, p + f[i].off, sizeof(d));
            add_real(t, d);
        }
    }
}

/* JSON Schema of one message. Foxglove's reader takes one type per property (no type lists):
 * reals are "number", and their null (NaN) is said in the description. */
static void add_schema(text_t *t, const char *title, const field_t *f, size_t n, int sweep)
{
    size_t i;
    add(t, "{\"title\":\"%s\",\"description\":\"libarrest %s message (msg/arrest.idl); a null "
        "real is NaN: not available\",\"type\":\"object\",\"properties\":{", title,
        sweep ? "Sweep" : "Estimate");
    for (i = 0; i < n; i++) {
        add(t, "%s\"%s\":{\"type\":\"%s\"}", i == 0 ? "" : ",", f[i].name,
            f[i].kind == KIND_F64 ? "number" : "integer");
    }
    if (sweep) {
        add(t, ",\"count\":{\"type\":\"array\",\"items\":{\"type\":\"integer\"},"
            "\"minItems\":%d,\"maxItems\":%d}", PUBLISH_BINS, PUBLISH_BINS);
        add(t, ",\"rssi_sum_dbm\":{\"type\":\"array\",\"items\":{\"type\":\"integer\"},"
            "\"minItems\":%d,\"maxItems\":%d}", PUBLISH_BINS, PUBLISH_BINS);
        add(t, ",\"rssi_dbm\":{\"type\":\"array\",\"items\":{\"type\":\"number\"},"
            "\"minItems\":%d,\"maxItems\":%d}", PUBLISH_BINS, PUBLISH_BINS);
    }
    add(t, "},\"required\":[");
    for (i = 0; i < n; i++) {
        add(t, "%s\"%s\"", i == 0 ? "" : ",", f[i].name);
    }
    add(t, "%s]}", sweep ? ",\"count\",\"rssi_sum_dbm\",\"rssi_dbm\"" : "");
}

/* ---- the recorder ---- */

enum { SCHEMA_ESTIMATE = 1, SCHEMA_SWEEP = 2, CHANNEL_ESTIMATE = 1, CHANNEL_SWEEP = 2 };

typedef struct {
    mcap_writer_t *w;
    uint32_t seq_estimate, seq_sweep;
    text_t t;
} recorder_t;

static int declare(recorder_t *r, char *err, size_t n)
{
    r->t.len = 0;
    add_schema(&r->t, PUBLISH_MCAP_ESTIMATE_SCHEMA, est_fields, N_EST, 0);
    if (r->t.overflow || mcap_schema(r->w, SCHEMA_ESTIMATE, PUBLISH_MCAP_ESTIMATE_SCHEMA,
                                     "jsonschema", r->t.buf, r->t.len, err, n) != 0) {
        return -1;
    }
    r->t.len = 0;
    add_schema(&r->t, PUBLISH_MCAP_SWEEP_SCHEMA, sweep_fields, N_SWEEP, 1);
    if (r->t.overflow || mcap_schema(r->w, SCHEMA_SWEEP, PUBLISH_MCAP_SWEEP_SCHEMA, "jsonschema",
                                     r->t.buf, r->t.len, err, n) != 0) {
        return -1;
    }
    if (mcap_channel(r->w, CHANNEL_ESTIMATE, SCHEMA_ESTIMATE, PUBLISH_MCAP_ESTIMATE_TOPIC, "json",
                     err, n) != 0) {
        return -1;
    }
    return mcap_channel(r->w, CHANNEL_SWEEP, SCHEMA_SWEEP, PUBLISH_MCAP_SWEEP_TOPIC, "json", err,
                        n);
}

void *publish_mcap_open(const char *path, const char *library, char *err, size_t n)
{
    recorder_t *r = calloc(1, sizeof(*r));
    if (r == NULL) {
        snprintf(err, n, "out of memory");
        return NULL;
    }
    classify_fields();
    r->w = mcap_open(path, "", library, err, n);
    if (r->w == NULL) {
        free(r);
        return NULL;
    }
    if (declare(r, err, n) != 0) {
        if (r->t.overflow) {
            snprintf(err, n, "schema text too long");
        }
        mcap_abort(r->w);
        free(r);
        return NULL;
    }
    return r;
}

/* Log and publish time: the message's own time (trace time), not the wall clock. */
static uint64_t stamp(int64_t t_ns)
{
    return t_ns > 0 ? (uint64_t)t_ns : 0u;
}

/* The message text: its scalar fields, then (Sweep) the arrays added by the caller. */
static void text_begin(recorder_t *r, const field_t *f, size_t n, const void *msg)
{
    r->t.len = 0;
    r->t.overflow = 0;
    add(&r->t, "{");
    add_fields(&r->t, f, n, msg);
}

static int text_write(recorder_t *r, uint16_t channel, uint32_t *seq, int64_t t_ns, char *err,
                      size_t n)
{
    add(&r->t, "}");
    if (r->t.overflow) {
        snprintf(err, n, "message text too long");
        return -1;
    }
    return mcap_message(r->w, channel, (*seq)++, stamp(t_ns), stamp(t_ns), r->t.buf, r->t.len,
                        err, n);
}

int publish_mcap_estimate(void *h, const publish_estimate_t *m, char *err, size_t n)
{
    recorder_t *r = h;
    text_begin(r, est_fields, N_EST, m);
    return text_write(r, CHANNEL_ESTIMATE, &r->seq_estimate, m->t_ns, err, n);
}

static void add_ints(text_t *t, const char *name, const int32_t *v)
{
    int k;
    add(t, ",\"%s\":[", name);
    for (k = 0; k < PUBLISH_BINS; k++) {
        add(t, "%s%ld", k ? "," : "", (long)v[k]);
    }
    add(t, "]");
}

int publish_mcap_sweep(void *h, const publish_sweep_t *m, char *err, size_t n)
{
    recorder_t *r = h;
    int k;
    text_begin(r, sweep_fields, N_SWEEP, m);
    add_ints(&r->t, "count", m->count);
    add_ints(&r->t, "rssi_sum_dbm", m->rssi_sum_dbm);
    add(&r->t, ",\"rssi_dbm\":[");
    for (k = 0; k < PUBLISH_BINS; k++) {
        add(&r->t, "%s", k ? "," : "");
        add_real(&r->t, m->rssi_dbm[k]);
    }
    add(&r->t, "]");
    return text_write(r, CHANNEL_SWEEP, &r->seq_sweep, m->t_ns, err, n);
}

int publish_mcap_close(void *h, char *err, size_t n)
{
    recorder_t *r = h;
    int rc = mcap_close(r->w, err, n);
    free(r);
    return rc;
}

void publish_mcap_abort(void *h)
{
    recorder_t *r = h;
    if (r != NULL) {
        mcap_abort(r->w);
        free(r);
    }
}
