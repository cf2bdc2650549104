/*
 * MCAP writer (mcap.h). Record layouts: https://mcap.dev/spec (little-endian integers, strings
 * and byte arrays with a uint32 length, maps with a uint32 byte length).
 */
#include "mcap.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

enum {
    OP_HEADER = 0x01, OP_FOOTER = 0x02, OP_SCHEMA = 0x03, OP_CHANNEL = 0x04, OP_MESSAGE = 0x05,
    OP_CHUNK = 0x06, OP_MESSAGE_INDEX = 0x07, OP_CHUNK_INDEX = 0x08, OP_STATISTICS = 0x0B,
    OP_SUMMARY_OFFSET = 0x0E, OP_DATA_END = 0x0F
};

static const unsigned char MAGIC[8] = { 0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n' };

/* A growable byte buffer; oom is sticky. */
typedef struct {
    unsigned char *p;
    size_t len, cap;
    int oom;
} buf_t;

typedef struct {
    uint64_t log_time, offset;
} index_entry_t;

typedef struct {
    uint16_t id, schema_id;
    char *topic, *encoding;
    uint64_t count;
    index_entry_t *idx; /* this chunk's message index */
    size_t n_idx, cap_idx;
} channel_t;

typedef struct {
    uint16_t id;
    char *name, *encoding;
    unsigned char *data;
    size_t len;
} schema_t;

typedef struct {
    uint64_t start, end, offset, length, mi_length, size;
    uint16_t n_mi;
    uint16_t mi_channel[MCAP_MAX_CHANNELS];
    uint64_t mi_offset[MCAP_MAX_CHANNELS];
} chunk_index_t;

struct mcap_writer {
    FILE *fp;
    char *path, *tmp;
    uint64_t off;      /* bytes written to the file */
    uint32_t crc;      /* running CRC of the data section (then of the summary) */
    int io_errno;      /* first write error */
    schema_t schema[MCAP_MAX_SCHEMAS];
    channel_t chan[MCAP_MAX_CHANNELS];
    int n_schema, n_chan;
    buf_t chunk;       /* records of the open chunk */
    uint64_t c_start, c_end;
    unsigned long c_msgs;
    chunk_index_t *ci;
    size_t n_ci, cap_ci;
    uint64_t msgs, t_start, t_end;
};

uint32_t mcap_crc32(uint32_t crc, const void *data, size_t len)
{
    static uint32_t table[256];
    static int ready;
    const unsigned char *p = data;
    size_t i;
    if (!ready) {
        uint32_t k, c;
        int j;
        for (k = 0; k < 256; k++) {
            c = k;
            for (j = 0; j < 8; j++) {
                c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
            }
            table[k] = c;
        }
        ready = 1;
    }
    crc = ~crc;
    for (i = 0; i < len; i++) {
        crc = table[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
    }
    return ~crc;
}

/* ---- buffers ---- */

static void put(buf_t *b, const void *data, size_t len)
{
    if (b->oom) {
        return;
    }
    if (b->len + len > b->cap) {
        size_t cap = b->cap ? b->cap : 1024;
        unsigned char *p;
        while (cap < b->len + len) {
            cap *= 2;
        }
        p = realloc(b->p, cap);
        if (p == NULL) {
            b->oom = 1;
            return;
        }
        b->p = p;
        b->cap = cap;
    }
    memcpy(b->p + b->len, data, len);
    b->len += len;
}

static void put_le(buf_t *b, uint64_t v, int bytes)
{
    unsigned char le[8];
    int i;
    for (i = 0; i < bytes; i++) {
        le[i] = (unsigned char)(v >> (8 * i));
    }
    put(b, le, (size_t)bytes);
}

static void put_u8(buf_t *b, unsigned v) { put_le(b, v, 1); }
static void put_u16(buf_t *b, uint16_t v) { put_le(b, v, 2); }
static void put_u32(buf_t *b, uint32_t v) { put_le(b, v, 4); }
static void put_u64(buf_t *b, uint64_t v) { put_le(b, v, 8); }

static void put_str(buf_t *b, const char *s)
{
    size_t n = strlen(s);
    put_u32(b, (uint32_t)n);
    put(b, s, n);
}

/* Opcode and a length placeholder; rec_end() fills the length in. */
static size_t rec_begin(buf_t *b, unsigned op)
{
    size_t mark;
    put_u8(b, op);
    mark = b->len;
    put_u64(b, 0);
    return mark;
}

static void rec_end(buf_t *b, size_t mark)
{
    uint64_t len = (uint64_t)(b->len - mark - 8);
    int i;
    if (b->oom) {
        return;
    }
    for (i = 0; i < 8; i++) {
        b->p[mark + (size_t)i] = (unsigned char)(len >> (8 * i));
    }
}

/* ---- file output ---- */

static void out(mcap_writer_t *w, const void *data, size_t len)
{
    if (w->io_errno == 0 && len > 0 && fwrite(data, 1, len, w->fp) != len) {
        w->io_errno = errno != 0 ? errno : EIO;
    }
    w->crc = mcap_crc32(w->crc, data, len);
    w->off += len;
}

/* Write a finished buffer and empty it. */
static int out_buf(mcap_writer_t *w, buf_t *b, char *err, size_t n)
{
    if (b->oom) {
        snprintf(err, n, "out of memory");
        return -1;
    }
    out(w, b->p, b->len);
    b->len = 0;
    if (w->io_errno != 0) {
        snprintf(err, n, "%s: %s", w->tmp, strerror(w->io_errno));
        return -1;
    }
    return 0;
}

static char *dup_str(const char *s)
{
    char *d = malloc(strlen(s) + 1);
    if (d != NULL) {
        strcpy(d, s);
    }
    return d;
}

static void free_writer(mcap_writer_t *w)
{
    int i;
    for (i = 0; i < w->n_schema; i++) {
        free(w->schema[i].name);
        free(w->schema[i].encoding);
        free(w->schema[i].data);
    }
    for (i = 0; i < w->n_chan; i++) {
        free(w->chan[i].topic);
        free(w->chan[i].encoding);
        free(w->chan[i].idx);
    }
    free(w->chunk.p);
    free(w->ci);
    free(w->path);
    free(w->tmp);
    free(w);
}

mcap_writer_t *mcap_open(const char *path, const char *profile, const char *library, char *err,
                         size_t n)
{
    mcap_writer_t *w = calloc(1, sizeof(*w));
    buf_t b = { NULL, 0, 0, 0 };
    size_t mark;
    if (w == NULL || (w->path = dup_str(path)) == NULL ||
        (w->tmp = malloc(strlen(path) + 32)) == NULL) {
        snprintf(err, n, "out of memory");
        if (w != NULL) {
            free_writer(w);
        }
        return NULL;
    }
    sprintf(w->tmp, "%s.tmp-%ld", path, (long)getpid());
    w->fp = fopen(w->tmp, "wb");
    if (w->fp == NULL) {
        snprintf(err, n, "%s: %s", w->tmp, strerror(errno));
        free_writer(w);
        return NULL;
    }
    put(&b, MAGIC, sizeof(MAGIC));
    mark = rec_begin(&b, OP_HEADER);
    put_str(&b, profile);
    put_str(&b, library);
    rec_end(&b, mark);
    if (out_buf(w, &b, err, n) != 0) {
        free(b.p);
        mcap_abort(w);
        return NULL;
    }
    free(b.p);
    return w;
}

static void put_schema(buf_t *b, const schema_t *s)
{
    size_t mark = rec_begin(b, OP_SCHEMA);
    put_u16(b, s->id);
    put_str(b, s->name);
    put_str(b, s->encoding);
    put_u32(b, (uint32_t)s->len);
    put(b, s->data, s->len);
    rec_end(b, mark);
}

static void put_channel(buf_t *b, const channel_t *c)
{
    size_t mark = rec_begin(b, OP_CHANNEL);
    put_u16(b, c->id);
    put_u16(b, c->schema_id);
    put_str(b, c->topic);
    put_str(b, c->encoding);
    put_u32(b, 0); /* no metadata */
    rec_end(b, mark);
}

int mcap_schema(mcap_writer_t *w, uint16_t id, const char *name, const char *encoding,
                const void *data, size_t len, char *err, size_t n)
{
    schema_t *s;
    buf_t b = { NULL, 0, 0, 0 };
    int rc;
    if (id == 0 || w->n_schema == MCAP_MAX_SCHEMAS || len > 0xFFFFFFFFu) {
        snprintf(err, n, "schema %u: bad id, too many schemas or too large", (unsigned)id);
        return -1;
    }
    s = &w->schema[w->n_schema];
    s->id = id;
    s->len = len;
    s->name = dup_str(name);
    s->encoding = dup_str(encoding);
    s->data = malloc(len > 0 ? len : 1);
    w->n_schema++;
    if (s->name == NULL || s->encoding == NULL || s->data == NULL) {
        snprintf(err, n, "out of memory");
        return -1;
    }
    memcpy(s->data, data, len);
    put_schema(&b, s);
    rc = out_buf(w, &b, err, n);
    free(b.p);
    return rc;
}

int mcap_channel(mcap_writer_t *w, uint16_t id, uint16_t schema_id, const char *topic,
                 const char *message_encoding, char *err, size_t n)
{
    channel_t *c;
    buf_t b = { NULL, 0, 0, 0 };
    int rc;
    if (w->n_chan == MCAP_MAX_CHANNELS) {
        snprintf(err, n, "channel %u: too many channels", (unsigned)id);
        return -1;
    }
    c = &w->chan[w->n_chan];
    memset(c, 0, sizeof(*c));
    c->id = id;
    c->schema_id = schema_id;
    c->topic = dup_str(topic);
    c->encoding = dup_str(message_encoding);
    w->n_chan++;
    if (c->topic == NULL || c->encoding == NULL) {
        snprintf(err, n, "out of memory");
        return -1;
    }
    put_channel(&b, c);
    rc = out_buf(w, &b, err, n);
    free(b.p);
    return rc;
}

/* Write the open chunk, then one Message Index record per channel that has messages in it. */
static int flush_chunk(mcap_writer_t *w, char *err, size_t n)
{
    buf_t b = { NULL, 0, 0, 0 };
    chunk_index_t ci;
    size_t mark, k;
    int i, rc = 0;
    if (w->c_msgs == 0) {
        return 0;
    }
    if (w->chunk.oom) {
        snprintf(err, n, "out of memory");
        return -1;
    }
    memset(&ci, 0, sizeof(ci));
    ci.start = w->c_start;
    ci.end = w->c_end;
    ci.offset = w->off;
    ci.size = w->chunk.len;
    /* the record's length covers the records that follow the header fields */
    put_u8(&b, OP_CHUNK);
    put_u64(&b, 8 + 8 + 8 + 4 + 4 + 8 + (uint64_t)w->chunk.len);
    put_u64(&b, w->c_start);
    put_u64(&b, w->c_end);
    put_u64(&b, (uint64_t)w->chunk.len);
    put_u32(&b, mcap_crc32(0, w->chunk.p, w->chunk.len));
    put_str(&b, ""); /* no compression */
    put_u64(&b, (uint64_t)w->chunk.len);
    rc = out_buf(w, &b, err, n);
    if (rc == 0) {
        out(w, w->chunk.p, w->chunk.len);
        ci.length = w->off - ci.offset;
    }
    for (i = 0; rc == 0 && i < w->n_chan; i++) {
        channel_t *c = &w->chan[i];
        uint64_t start = w->off;
        if (c->n_idx == 0) {
            continue;
        }
        mark = rec_begin(&b, OP_MESSAGE_INDEX);
        put_u16(&b, c->id);
        put_u32(&b, (uint32_t)(c->n_idx * 16));
        for (k = 0; k < c->n_idx; k++) {
            put_u64(&b, c->idx[k].log_time);
            put_u64(&b, c->idx[k].offset);
        }
        rec_end(&b, mark);
        rc = out_buf(w, &b, err, n);
        ci.mi_channel[ci.n_mi] = c->id;
        ci.mi_offset[ci.n_mi++] = start;
        ci.mi_length += w->off - start;
        c->n_idx = 0;
    }
    free(b.p);
    if (rc == 0 && w->io_errno != 0) {
        snprintf(err, n, "%s: %s", w->tmp, strerror(w->io_errno));
        rc = -1;
    }
    if (rc == 0 && w->n_ci == w->cap_ci) {
        size_t cap = w->cap_ci ? 2 * w->cap_ci : 16;
        chunk_index_t *p = realloc(w->ci, cap * sizeof(*p));
        if (p == NULL) {
            snprintf(err, n, "out of memory");
            return -1;
        }
        w->ci = p;
        w->cap_ci = cap;
    }
    if (rc == 0) {
        w->ci[w->n_ci++] = ci;
    }
    w->chunk.len = 0;
    w->c_msgs = 0;
    return rc;
}

static channel_t *find_channel(mcap_writer_t *w, uint16_t id)
{
    int i;
    for (i = 0; i < w->n_chan; i++) {
        if (w->chan[i].id == id) {
            return &w->chan[i];
        }
    }
    return NULL;
}

static int add_index(channel_t *c, uint64_t log_time, uint64_t offset)
{
    if (c->n_idx == c->cap_idx) {
        size_t cap = c->cap_idx ? 2 * c->cap_idx : 64;
        index_entry_t *p = realloc(c->idx, cap * sizeof(*p));
        if (p == NULL) {
            return -1;
        }
        c->idx = p;
        c->cap_idx = cap;
    }
    c->idx[c->n_idx].log_time = log_time;
    c->idx[c->n_idx++].offset = offset;
    return 0;
}

int mcap_message(mcap_writer_t *w, uint16_t channel_id, uint32_t sequence, uint64_t log_time,
                 uint64_t publish_time, const void *data, size_t len, char *err, size_t n)
{
    channel_t *c = find_channel(w, channel_id);
    size_t mark;
    if (c == NULL) {
        snprintf(err, n, "message on undeclared channel %u", (unsigned)channel_id);
        return -1;
    }
    if (add_index(c, log_time, (uint64_t)w->chunk.len) != 0) {
        snprintf(err, n, "out of memory");
        return -1;
    }
    mark = rec_begin(&w->chunk, OP_MESSAGE);
    put_u16(&w->chunk, channel_id);
    put_u32(&w->chunk, sequence);
    put_u64(&w->chunk, log_time);
    put_u64(&w->chunk, publish_time);
    put(&w->chunk, data, len);
    rec_end(&w->chunk, mark);
    if (w->c_msgs == 0 || log_time < w->c_start) {
        w->c_start = log_time;
    }
    if (w->c_msgs == 0 || log_time > w->c_end) {
        w->c_end = log_time;
    }
    if (w->msgs == 0 || log_time < w->t_start) {
        w->t_start = log_time;
    }
    if (w->msgs == 0 || log_time > w->t_end) {
        w->t_end = log_time;
    }
    w->c_msgs++;
    w->msgs++;
    c->count++;
    return w->chunk.len >= MCAP_CHUNK_BYTES ? flush_chunk(w, err, n) : 0;
}

static void put_chunk_index(buf_t *b, const chunk_index_t *ci)
{
    size_t mark = rec_begin(b, OP_CHUNK_INDEX);
    uint16_t k;
    put_u64(b, ci->start);
    put_u64(b, ci->end);
    put_u64(b, ci->offset);
    put_u64(b, ci->length);
    put_u32(b, (uint32_t)ci->n_mi * 10u);
    for (k = 0; k < ci->n_mi; k++) {
        put_u16(b, ci->mi_channel[k]);
        put_u64(b, ci->mi_offset[k]);
    }
    put_u64(b, ci->mi_length);
    put_str(b, "");
    put_u64(b, ci->size); /* compressed = uncompressed: no compression */
    put_u64(b, ci->size);
    rec_end(b, mark);
}

static void put_statistics(buf_t *b, const mcap_writer_t *w)
{
    size_t mark = rec_begin(b, OP_STATISTICS);
    int i;
    put_u64(b, w->msgs);
    put_u16(b, (uint16_t)w->n_schema);
    put_u32(b, (uint32_t)w->n_chan);
    put_u32(b, 0); /* attachments */
    put_u32(b, 0); /* metadata */
    put_u32(b, (uint32_t)w->n_ci);
    put_u64(b, w->t_start);
    put_u64(b, w->t_end);
    put_u32(b, (uint32_t)w->n_chan * 10u);
    for (i = 0; i < w->n_chan; i++) {
        put_u16(b, w->chan[i].id);
        put_u64(b, w->chan[i].count);
    }
    rec_end(b, mark);
}

/* The summary section, its Summary Offset records (group positions in the file) and the Footer,
 * whose CRC covers the summary and the footer's fields before the CRC. */
static int write_summary(mcap_writer_t *w, char *err, size_t n)
{
    buf_t b = { NULL, 0, 0, 0 };
    size_t g_start[4], g_len[4], k;
    static const unsigned g_op[4] = { OP_SCHEMA, OP_CHANNEL, OP_STATISTICS, OP_CHUNK_INDEX };
    uint64_t summary_start = w->off, offsets_start;
    size_t mark;
    int i, n_groups = w->n_ci > 0 ? 4 : 3, rc;
    g_start[0] = b.len;
    for (i = 0; i < w->n_schema; i++) {
        put_schema(&b, &w->schema[i]);
    }
    g_len[0] = b.len - g_start[0];
    g_start[1] = b.len;
    for (i = 0; i < w->n_chan; i++) {
        put_channel(&b, &w->chan[i]);
    }
    g_len[1] = b.len - g_start[1];
    g_start[2] = b.len;
    put_statistics(&b, w);
    g_len[2] = b.len - g_start[2];
    g_start[3] = b.len;
    for (k = 0; k < w->n_ci; k++) {
        put_chunk_index(&b, &w->ci[k]);
    }
    g_len[3] = b.len - g_start[3];
    offsets_start = summary_start + (uint64_t)b.len;
    for (i = 0; i < n_groups; i++) {
        mark = rec_begin(&b, OP_SUMMARY_OFFSET);
        put_u8(&b, g_op[i]);
        put_u64(&b, summary_start + (uint64_t)g_start[i]);
        put_u64(&b, (uint64_t)g_len[i]);
        rec_end(&b, mark);
    }
    w->crc = 0;
    rc = out_buf(w, &b, err, n);
    if (rc == 0) {
        put_u8(&b, OP_FOOTER);
        put_u64(&b, 8 + 8 + 4);
        put_u64(&b, summary_start);
        put_u64(&b, offsets_start);
        out(w, b.p, b.len);
        b.len = 0;
        put_u32(&b, w->crc);
        put(&b, MAGIC, sizeof(MAGIC));
        rc = out_buf(w, &b, err, n);
    }
    free(b.p);
    return rc;
}

int mcap_close(mcap_writer_t *w, char *err, size_t n)
{
    buf_t b = { NULL, 0, 0, 0 };
    size_t mark;
    int rc = flush_chunk(w, err, n);
    if (rc == 0) {
        uint32_t data_crc = w->crc; /* magic up to here */
        mark = rec_begin(&b, OP_DATA_END);
        put_u32(&b, data_crc);
        rec_end(&b, mark);
        rc = out_buf(w, &b, err, n);
        free(b.p);
    }
    if (rc == 0) {
        rc = write_summary(w, err, n);
    }
    if (rc == 0 && (fflush(w->fp) != 0 || ferror(w->fp))) {
        snprintf(err, n, "%s: %s", w->tmp, strerror(errno != 0 ? errno : EIO));
        rc = -1;
    }
    if (rc != 0) {
        mcap_abort(w);
        return -1;
    }
    if (fclose(w->fp) != 0) {
        w->fp = NULL;
        snprintf(err, n, "%s: %s", w->tmp, strerror(errno));
        mcap_abort(w);
        return -1;
    }
    w->fp = NULL;
    if (rename(w->tmp, w->path) != 0) {
        snprintf(err, n, "%s: cannot rename to %s: %s", w->tmp, w->path, strerror(errno));
        mcap_abort(w);
        return -1;
    }
    free_writer(w);
    return 0;
}

void mcap_abort(mcap_writer_t *w)
{
    if (w == NULL) {
        return;
    }
    if (w->fp != NULL) {
        fclose(w->fp);
    }
    remove(w->tmp);
    free_writer(w);
}
