/*
 * A trace read by several threads (trace_par.h). The parts begin where a data row's sweep id
 * differs from the data row's before it, exactly where trace_next_sweep() ends a sweep; each
 * worker reads its part as a file of its own (csv_seek: the part's bytes only, its line numbers
 * from 0) with a reader opened on the same header, and then the first data row after it, as the
 * one reader would before returning the part's last sweep (with the checks of that row against
 * the part's last: t_s and the sweep id must not go backwards). A part that fails, or holds more
 * sweeps than its slot, sends the caller's reader to that part's first byte with the line number
 * and the state of the rows before it, and it reads the rest of the file itself.
 */
#include "trace_par.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

enum { PART_FREE, PART_BUSY, PART_DONE };

struct trace_par_part {
    int state;
    size_t k;                 /* the part this slot holds */
    int ok;                   /* 1: read to its end; 0: the caller's reader must read it */
    size_t n;                 /* its sweeps */
    trace_sweep_t *sw;        /* TRACE_PAR_CAP of them */
    unsigned long lines;      /* its lines */
    unsigned long rows;       /* its data rows */
    double last_t;            /* its last data row (when it has one) */
    long last_sweep;
};

struct trace_par_worker {
    trace_par_t *p;
    pthread_t th;
    trace_reader_t *tr;
    int running;
};

/* The sweep id of a data line of the trace, or -1 when the line is not a plain data row (a
 * comment, a blank line, a sweep field that is not 1-10 digits). */
static long line_sweep(const char *s, size_t n, int col)
{
    size_t i = 0;
    int f = 0;
    long id = 0;
    size_t d = 0;
    if (n == 0 || s[0] == '#' || s[0] == '\n' || s[0] == '\r') {
        return -1;
    }
    while (f < col && i < n) {
        if (s[i++] == ',') {
            f++;
        }
    }
    if (f < col) {
        return -1;
    }
    while (i < n && s[i] >= '0' && s[i] <= '9' && d < 10) {
        id = id * 10 + (s[i++] - '0');
        d++;
    }
    if (d == 0 || (i < n && s[i] != ',' && s[i] != '\n' && s[i] != '\r')) {
        return -1;
    }
    return id;
}

/* The first sweep boundary at or after byte `from` (and after byte `lo`), or 0 when none lies
 * within the next window: the start of a line whose data row's sweep id differs from the data
 * row's just before it (both plain rows). */
static unsigned long long find_bound(int fd, unsigned long long lo, unsigned long long from,
                                     unsigned long long size, int col, char *buf, size_t cap)
{
    unsigned long long at = from > lo + CSV_MAX_LINE + 2 ? from - (CSV_MAX_LINE + 2) : lo;
    ssize_t got = pread(fd, buf, cap, (off_t)at);
    size_t n = got > 0 ? (size_t)got : 0;
    size_t i = 0;
    long prev = -1;
    int have_prev = 0;
    if (at > lo) {
        /* skip to the first line start at or after `at` */
        const char *nl = memchr(buf, '\n', n);
        if (nl == NULL) {
            return 0;
        }
        i = (size_t)(nl - buf) + 1;
    }
    while (i < n) {
        const char *nl = memchr(buf + i, '\n', n - i);
        size_t len;
        long id;
        if (nl == NULL) {
            return 0; /* the window ends inside a line */
        }
        len = (size_t)(nl - (buf + i)) + 1;
        id = line_sweep(buf + i, len, col);
        if (at + i >= from && have_prev && id >= 0 && prev >= 0 && id != prev) {
            return at + i < size ? at + i : 0;
        }
        if (id >= 0 || (buf[i] != '#' && buf[i] != '\n' && buf[i] != '\r')) {
            prev = id; /* a line that is not a plain row leaves no boundary after it */
            have_prev = 1;
        }
        i += len;
    }
    return 0;
}

/* Read part k into slot q with the worker's reader. */
static void read_part(trace_par_t *p, trace_reader_t *tr, trace_par_part_t *q, size_t k)
{
    trace_row_t next;
    int rc;
    q->n = 0;
    q->ok = 0;
    q->rows = 0;
    tr->prev_t = -INFINITY;
    tr->prev_sweep = -1;
    tr->rows = 0;
    tr->have_pending = 0;
    tr->eof = 0;
    if (csv_seek(&tr->r, p->bound[k], 0, p->bound[k + 1]) != 0) {
        return;
    }
    for (;;) {
        if (q->n == TRACE_PAR_CAP) {
            return; /* more sweeps than the slot holds */
        }
        rc = trace_next_sweep(tr, &q->sw[q->n]);
        if (rc < 0) {
            return;
        }
        if (rc == 0) {
            break;
        }
        q->n++;
    }
    q->lines = tr->r.line;
    q->rows = tr->rows;
    if (q->n > 0) {
        q->last_t = tr->prev_t;
        q->last_sweep = tr->prev_sweep;
    }
    /* One reader returns a sweep only once it has read the next data row, and loses the sweep
     * when that row is refused: read it here too, beyond the part, after this part's rows (its
     * checks against them included: t_s and the sweep id must not go backwards). */
    tr->r.in_limit = 0;
    tr->r.in_eof = 0;
    if (trace_next_row(tr, &next) < 0) {
        return;
    }
    q->ok = 1;
}

static void *worker_main(void *arg)
{
    trace_par_worker_t *w = arg;
    trace_par_t *p = w->p;
    for (;;) {
        size_t k;
        trace_par_part_t *q;
        pthread_mutex_lock(&p->mu);
        while (!p->stop && p->next_claim < p->nparts &&
               p->slot[p->next_claim % (size_t)p->nslot].state != PART_FREE) {
            pthread_cond_wait(&p->cv, &p->mu);
        }
        if (p->stop || p->next_claim >= p->nparts) {
            pthread_mutex_unlock(&p->mu);
            return NULL;
        }
        k = p->next_claim++;
        q = &p->slot[k % (size_t)p->nslot];
        q->state = PART_BUSY;
        q->k = k;
        pthread_mutex_unlock(&p->mu);
        read_part(p, w->tr, q, k);
        pthread_mutex_lock(&p->mu);
        q->state = PART_DONE;
        pthread_cond_broadcast(&p->cv);
        pthread_mutex_unlock(&p->mu);
    }
}

static size_t part_bytes(void)
{
    const char *e = getenv("ARREST_TRACE_PART");
    long v = e != NULL ? strtol(e, NULL, 10) : 0;
    return v >= 1024 ? (size_t)v : (size_t)TRACE_PAR_PART;
}

/* The parts' bounds: from the end of the header to the end of the file, about part_bytes()
 * each. Returns the number of parts (1: not worth the threads). */
static size_t make_bounds(trace_par_t *p, unsigned long long start, unsigned long long size)
{
    size_t step = part_bytes();
    size_t most = (size_t)((size - start) / step) + 2;
    size_t cap = 4 * (size_t)CSV_MAX_LINE + step / 4 + 65536;
    char *buf = malloc(cap);
    unsigned long long at = start;
    size_t n = 0;
    p->bound = malloc(sizeof(p->bound[0]) * (most + 1));
    if (buf == NULL || p->bound == NULL) {
        free(buf);
        return 0;
    }
    p->bound[n++] = start;
    while (n < most && at + step < size) {
        unsigned long long b = find_bound(p->ser->r.fd, at, at + step, size, p->ser->c.sweep, buf,
                                          cap);
        if (b == 0) {
            at += step; /* no boundary in this window: the part grows by a step */
            continue;
        }
        p->bound[n++] = b;
        at = b;
    }
    p->bound[n] = size;
    free(buf);
    return n;
}

int trace_par_start(trace_par_t *p, trace_reader_t *ser, int nthreads, unsigned long long min_file)
{
    struct stat sb;
    int i;
    memset(p, 0, sizeof(*p));
    p->ser = ser;
    p->serial = 1;
    p->last_t = -INFINITY;
    p->last_sweep = -1;
    if (getenv("ARREST_TRACE_PART") != NULL) {
        min_file = 0; /* tests: small files in small parts */
    }
    if (nthreads <= 0 || ser->r.fp == NULL || ser->r.fp == stdin ||
        fstat(ser->r.fd, &sb) != 0 || !S_ISREG(sb.st_mode) ||
        (unsigned long long)sb.st_size < min_file || ser->c.sweep < 0) {
        return 0;
    }
    nthreads = nthreads > TRACE_PAR_MAX_THREADS ? TRACE_PAR_MAX_THREADS : nthreads;
    p->nparts = make_bounds(p, (unsigned long long)csv_tell(&ser->r),
                            (unsigned long long)sb.st_size);
    if (p->nparts < 2) {
        free(p->bound);
        p->bound = NULL;
        return 0;
    }
    p->nthreads = nthreads;
    p->nslot = 2 * nthreads;
    p->line = ser->r.line;
    p->slot = calloc((size_t)p->nslot, sizeof(p->slot[0]));
    p->worker = calloc((size_t)nthreads, sizeof(p->worker[0]));
    if (p->slot == NULL || p->worker == NULL || pthread_mutex_init(&p->mu, NULL) != 0) {
        free(p->slot);
        free(p->worker);
        free(p->bound);
        memset(p, 0, sizeof(*p));
        p->ser = ser;
        p->serial = 1;
        return -1;
    }
    pthread_cond_init(&p->cv, NULL);
    p->started = 1;
    p->serial = 0;
    for (i = 0; i < p->nslot; i++) {
        p->slot[i].sw = malloc(sizeof(trace_sweep_t) * TRACE_PAR_CAP);
        if (p->slot[i].sw == NULL) {
            trace_par_stop(p); /* (serial again: the caller's reader is where it was) */
            return -1;
        }
    }
    for (i = 0; i < nthreads; i++) {
        trace_par_worker_t *w = &p->worker[i];
        w->p = p;
        w->tr = malloc(sizeof(*w->tr));
        if (w->tr == NULL || trace_open(w->tr, ser->r.name, NULL, "") != 0) {
            if (w->tr != NULL) {
                trace_close(w->tr);
            }
            free(w->tr);
            w->tr = NULL;
            trace_par_stop(p);
            return -1;
        }
        if (pthread_create(&w->th, NULL, worker_main, w) != 0) {
            trace_close(w->tr);
            free(w->tr);
            w->tr = NULL;
            trace_par_stop(p);
            return -1;
        }
        w->running = 1;
    }
    return 0;
}

/* The caller's reader takes over at the first byte of part k, with the state of the rows before
 * it; the workers stop. */
static int go_serial(trace_par_t *p)
{
    trace_reader_t *t = p->ser;
    unsigned long long off = p->bound[p->cur];
    unsigned long line = p->line;
    unsigned long rows = p->rows;
    double last_t = p->last_t;
    long last_sweep = p->last_sweep;
    trace_par_stop(p);
    p->serial = 1;
    if (csv_seek(&t->r, off, line, 0) != 0) {
        return -1;
    }
    t->prev_t = last_t;
    t->prev_sweep = last_sweep;
    t->rows = rows;
    t->have_pending = 0;
    t->eof = 0;
    return 0;
}

int trace_par_next_sweep(trace_par_t *p, trace_sweep_t *s)
{
    for (;;) {
        trace_par_part_t *q;
        if (p->serial) {
            return trace_next_sweep(p->ser, s);
        }
        if (p->cur >= p->nparts) {
            p->ser->rows = p->rows;
            return 0;
        }
        q = &p->slot[p->cur % (size_t)p->nslot];
        pthread_mutex_lock(&p->mu);
        while (!(q->state == PART_DONE && q->k == p->cur)) {
            pthread_cond_wait(&p->cv, &p->mu);
        }
        pthread_mutex_unlock(&p->mu);
        if (p->pos == 0 && !q->ok) {
            if (go_serial(p) != 0) {
                return -1;
            }
            continue;
        }
        if (p->pos < q->n) {
            memcpy(s, &q->sw[p->pos++], sizeof(*s));
            p->rows_out += s->rows;
            p->ser->rows = p->rows + p->rows_out; /* (progress; exact at the end) */
            return 1;
        }
        /* the part is handed out: the next one */
        p->line += q->lines;
        p->rows += q->rows;
        if (q->rows > 0) {
            p->last_t = q->last_t;
            p->last_sweep = q->last_sweep;
        }
        p->cur++;
        p->pos = 0;
        p->rows_out = 0;
        pthread_mutex_lock(&p->mu);
        q->state = PART_FREE;
        pthread_cond_broadcast(&p->cv);
        pthread_mutex_unlock(&p->mu);
    }
}

long trace_par_tell(const trace_par_t *p)
{
    if (p->serial || p->bound == NULL) {
        return csv_tell(&p->ser->r);
    }
    return (long)p->bound[p->cur < p->nparts ? p->cur : p->nparts];
}

void trace_par_stop(trace_par_t *p)
{
    int i;
    if (p->started) {
        pthread_mutex_lock(&p->mu);
        p->stop = 1;
        pthread_cond_broadcast(&p->cv);
        pthread_mutex_unlock(&p->mu);
        for (i = 0; i < p->nthreads; i++) {
            trace_par_worker_t *w = &p->worker[i];
            if (w->running) {
                pthread_join(w->th, NULL);
                w->running = 0;
            }
            if (w->tr != NULL) {
                trace_close(w->tr);
                free(w->tr);
                w->tr = NULL;
            }
        }
        for (i = 0; i < p->nslot; i++) {
            free(p->slot[i].sw);
        }
        pthread_cond_destroy(&p->cv);
        pthread_mutex_destroy(&p->mu);
        p->started = 0;
    }
    free(p->slot);
    free(p->worker);
    p->slot = NULL;
    p->worker = NULL;
    free(p->bound);
    p->bound = NULL;
    p->serial = 1;
}
