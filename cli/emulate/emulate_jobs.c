/*
 * arrest-emulate -j N (emulate_jobs.h): worker processes, their temporary files, the merge.
 */
#include "emulate_jobs.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cliutil.h"

#define PROG "arrest-emulate"

/* One item's place in its worker's files: its index, the bytes of each stream, its periods. */
typedef struct {
    long item;
    long len[EMU_JOB_STREAMS];
    long periods;
} job_rec_t;

/* A worker's temporary files: the streams and the index of its items. */
typedef struct {
    FILE *f[EMU_JOB_STREAMS];
    FILE *index;
    pid_t pid;
} worker_t;

/* The worker's part: items w, w + n, ...; each one's lengths into the index. Never returns. */
static void worker(int w, int n, long n_items, emu_job_fn fn, void *ctx, worker_t *wk)
{
    long i;
    int rc = 0;
    for (i = w; i < n_items && rc == 0 && !cli_interrupted; i += n) {
        job_rec_t r;
        long at[EMU_JOB_STREAMS];
        int k;
        for (k = 0; k < EMU_JOB_STREAMS; k++) {
            at[k] = ftell(wk->f[k]);
        }
        r.periods = 0;
        rc = fn(ctx, i, wk->f, &r.periods);
        if (rc != 0 || cli_interrupted) {
            break; /* the item is not whole: not in the index */
        }
        r.item = i;
        for (k = 0; k < EMU_JOB_STREAMS; k++) {
            if (fflush(wk->f[k]) != 0) {
                rc = 1;
            }
            r.len[k] = ftell(wk->f[k]) - at[k];
        }
        if (rc == 0 && fwrite(&r, sizeof(r), 1, wk->index) != 1) {
            rc = 1;
        }
    }
    if (fflush(wk->index) != 0) {
        rc = 1;
    }
    if (rc != 0) {
        fprintf(stderr, PROG ": worker %d: %s\n", w, rc == 1 ? "failed" : "stopped");
    }
    _exit(rc != 0 ? 1 : 0);
}

/* Copy len bytes from src to dst (NULL: skip them). 0 or -1. */
static int copy_bytes(FILE *src, FILE *dst, long len)
{
    char buf[65536];
    while (len > 0) {
        size_t m = len < (long)sizeof(buf) ? (size_t)len : sizeof(buf);
        if (fread(buf, 1, m, src) != m) {
            return -1;
        }
        if (dst != NULL && fwrite(buf, 1, m, dst) != m) {
            return -1;
        }
        len -= (long)m;
    }
    return 0;
}

/* Items in order from the workers' files, until the first one that is missing. */
static int merge(worker_t *wk, int n, long n_items, FILE *const *dst, long *periods)
{
    long i;
    int k;
    int w;
    for (w = 0; w < n; w++) {
        rewind(wk[w].index);
        for (k = 0; k < EMU_JOB_STREAMS; k++) {
            rewind(wk[w].f[k]);
        }
    }
    for (i = 0; i < n_items; i++) {
        job_rec_t r;
        worker_t *x = &wk[i % n];
        if (fread(&r, sizeof(r), 1, x->index) != 1 || r.item != i) {
            return -1;
        }
        for (k = 0; k < EMU_JOB_STREAMS; k++) {
            if (copy_bytes(x->f[k], dst[k], r.len[k]) != 0) {
                fprintf(stderr, PROG ": temporary file: read or write error\n");
                return -2;
            }
        }
        *periods += r.periods;
    }
    return 0;
}

static void close_worker(worker_t *x)
{
    int k;
    for (k = 0; k < EMU_JOB_STREAMS; k++) {
        if (x->f[k] != NULL) {
            fclose(x->f[k]);
        }
    }
    if (x->index != NULL) {
        fclose(x->index);
    }
}

/* Start worker w: its files, then the process. 0 or -1 (nothing started). */
static int start_worker(int w, int n, long n_items, emu_job_fn fn, void *ctx, worker_t *x)
{
    int k;
    for (k = 0; k < EMU_JOB_STREAMS; k++) {
        if ((x->f[k] = tmpfile()) == NULL) {
            return -1;
        }
    }
    if ((x->index = tmpfile()) == NULL) {
        return -1;
    }
    x->pid = fork();
    if (x->pid == 0) {
        worker(w, n, n_items, fn, ctx, x);
    }
    return x->pid < 0 ? -1 : 0;
}

int emu_jobs_run(int jobs, long n_items, emu_job_fn fn, void *ctx, FILE *const *dst,
                 long *periods)
{
    worker_t *wk;
    int failed = 0;
    int w;
    int rc;
    *periods = 0;
    fflush(NULL); /* nothing buffered is written twice by the children */
    wk = calloc((size_t)jobs, sizeof(*wk));
    if (wk == NULL) {
        fprintf(stderr, PROG ": out of memory\n");
        return 1;
    }
    for (w = 0; w < jobs; w++) {
        wk[w].pid = -1;
        if (start_worker(w, jobs, n_items, fn, ctx, &wk[w]) != 0) {
            fprintf(stderr, PROG ": cannot start worker %d: %s\n", w, strerror(errno));
            failed = 1;
            break;
        }
    }
    for (w = 0; w < jobs; w++) {
        int st;
        while (wk[w].pid > 0 && waitpid(wk[w].pid, &st, 0) < 0 && errno == EINTR) {
        }
        if (wk[w].pid > 0 && !(WIFEXITED(st) && WEXITSTATUS(st) == 0)) {
            failed = 1;
        }
    }
    rc = failed ? 1 : 0;
    if (merge(wk, jobs, n_items, dst, periods) != 0 && rc == 0) {
        rc = cli_interrupted ? 2 : 1;
    }
    for (w = 0; w < jobs; w++) {
        close_worker(&wk[w]);
    }
    free(wk);
    return rc;
}
