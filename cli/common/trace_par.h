/*
 * A trace read by several threads: a regular file cut into parts at sweep boundaries, each part
 * parsed by a worker with a reader of its own (trace.c), the sweeps handed back in the file's
 * order. The result is that of trace_next_sweep() on the whole file, sweep for sweep, bit for
 * bit: anything a part cannot decide alone (an error, a row that goes backwards across two parts,
 * a part with more sweeps than its buffer holds) is read again, from the start of that part to the
 * end of the file, by the caller's own reader, which gives the same sweeps and the same message.
 * Constant memory: at most 2 x threads parts in flight.
 */
#ifndef ARREST_CLI_TRACE_PAR_H
#define ARREST_CLI_TRACE_PAR_H

#include <pthread.h>

#include "trace.h"

/** Smallest file worth the threads, bytes (a smaller one is read by the caller's reader). */
#define TRACE_PAR_MIN_FILE (8u * 1024u * 1024u)
/** Bytes of a part. The environment's ARREST_TRACE_PART overrides it, and then a file of any size
 * is read in parts (tests). */
#define TRACE_PAR_PART (1024u * 1024u)
/** Most sweeps a part holds; a part with more is read by the caller's reader. */
#define TRACE_PAR_CAP 1024u
/** Most worker threads. */
#define TRACE_PAR_MAX_THREADS 8

typedef struct trace_par_part trace_par_part_t;
typedef struct trace_par_worker trace_par_worker_t;

typedef struct {
    trace_reader_t *ser;          /* the caller's reader: the header, the name, the fallback */
    int nthreads;
    int nslot;
    unsigned long long *bound;    /* part k is [bound[k], bound[k + 1]) */
    size_t nparts;
    trace_par_part_t *slot;       /* nslot parts in flight: part k in slot k % nslot */
    trace_par_worker_t *worker;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    size_t next_claim;            /* the next part a worker takes */
    size_t cur;                   /* the part being handed out */
    size_t pos;                   /* its next sweep */
    unsigned long line;           /* lines before part cur */
    unsigned long rows;           /* data rows before part cur */
    unsigned long rows_out;       /* those of the sweeps of part cur handed out */
    double last_t;                /* the last row before part cur (-inf: none) */
    long last_sweep;
    int stop;
    int serial;                   /* 1: the caller's reader reads the rest */
    int started;
} trace_par_t;

/* Start reading the trace that SER has opened (its header read, nothing else; the workers open
 * the file it names) with NTHREADS worker threads, when it is a regular file of at least MIN_FILE
 * bytes (arrest-replay: TRACE_PAR_MIN_FILE; 0: any size) and NTHREADS > 0; otherwise every
 * sweep comes from SER. Returns 0, or -1 when the
 * threads cannot be started (nothing started; SER reads on). */
int trace_par_start(trace_par_t *p, trace_reader_t *ser, int nthreads, unsigned long long min_file);

/* As trace_next_sweep(p->ser, s): 1 a sweep, 0 the end, -1 an error (p->ser->r.err). After the
 * end or an error, p->ser->rows counts the data rows read, as trace_next_sweep leaves it. */
int trace_par_next_sweep(trace_par_t *p, trace_sweep_t *s);

/* Bytes of the trace read so far (progress). */
long trace_par_tell(const trace_par_t *p);

/* Stop and join the workers, free what trace_par_start took (SER stays open). */
void trace_par_stop(trace_par_t *p);

#endif /* ARREST_CLI_TRACE_PAR_H */
