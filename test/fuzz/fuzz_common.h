/*
 * Shared helpers of the libFuzzer targets (test/fuzz/fuzz_*.c, docs/reliability.md).
 *
 * The host readers under test take a file path (csv_open, read_problem, lcm_eventlog_create), so
 * each input is written to one scratch file per process and its path handed over: the file is
 * unlinked as soon as it is created and named /proc/self/fd/N, so that nothing is left behind
 * however the process ends (libFuzzer's exits skip atexit handlers). FUZZ_CHECK is
 * the harness's own assertion: a broken invariant aborts, which libFuzzer reports as a crash and
 * saves the input.
 */
#ifndef ARREST_FUZZ_COMMON_H
#define ARREST_FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* The real stderr, kept by fuzz_keep_stderr() before libFuzzer's -close_fd_mask=2 silences the
 * readers' own messages: FUZZ_CHECK reports there. */
static int fuzz_err_fd = 2;

#define FUZZ_CHECK(cond)                                                                          \
    do {                                                                                          \
        if (!(cond)) {                                                                            \
            dprintf(fuzz_err_fd, "%s:%d: fuzz invariant failed: %s\n", __FILE__, __LINE__,        \
                    #cond);                                                                       \
            abort();                                                                              \
        }                                                                                         \
    } while (0)

/* ARREST_FUZZ_STRICT=1 in the environment (run.sh --known sets it): also check the invariants
 * that reported, unfixed bugs break (FUZZ_KNOWN_BUG, docs/reliability.md). Without it a harness
 * steers around them, so that fuzzing keeps finding new problems instead of the known one. */
static int fuzz_strict;

#define FUZZ_KNOWN_BUG(cond)                                                                      \
    do {                                                                                          \
        if (fuzz_strict) {                                                                        \
            FUZZ_CHECK(cond);                                                                     \
        }                                                                                         \
    } while (0)

/* Call from LLVMFuzzerInitialize (libFuzzer runs it before it closes stderr). */
static inline void fuzz_keep_stderr(void)
{
    const char *s = getenv("ARREST_FUZZ_STRICT");
    int fd = dup(2);
    if (fd >= 0) {
        fuzz_err_fd = fd;
    }
    fuzz_strict = s != NULL && s[0] == '1';
}

static char fuzz_file_path[256];
static int fuzz_file_fd = -1;

/* A scratch file in $TMPDIR (or /tmp), already unlinked; *path gets its /proc/self/fd name. */
static inline int fuzz_scratch(char *path, size_t size)
{
    const char *dir = getenv("TMPDIR");
    int fd;
    snprintf(path, size, "%s/arrest-fuzz-XXXXXX", dir != NULL && dir[0] != '\0' ? dir : "/tmp");
    fd = mkstemp(path);
    if (fd < 0) {
        perror("fuzz: mkstemp");
        abort();
    }
    unlink(path);
    snprintf(path, size, "/proc/self/fd/%d", fd);
    return fd;
}

/* Write the input to this process's scratch file and return its path. */
static inline const char *fuzz_file(const uint8_t *data, size_t size)
{
    size_t done = 0;
    if (fuzz_file_fd < 0) {
        fuzz_file_fd = fuzz_scratch(fuzz_file_path, sizeof(fuzz_file_path));
    }
    if (ftruncate(fuzz_file_fd, 0) != 0) {
        perror("fuzz: ftruncate");
        abort();
    }
    while (done < size) {
        ssize_t n = pwrite(fuzz_file_fd, data + done, size - done, (off_t)done);
        if (n <= 0) {
            perror("fuzz: pwrite");
            abort();
        }
        done += (size_t)n;
    }
    return fuzz_file_path;
}

/* A little-endian reader over the fuzz input: past the end it yields zeros. */
typedef struct {
    const uint8_t *p;
    size_t n, i;
} fuzz_in_t;

static inline uint8_t fuzz_u8(fuzz_in_t *in)
{
    return in->i < in->n ? in->p[in->i++] : 0;
}

static inline uint16_t fuzz_u16(fuzz_in_t *in)
{
    uint16_t lo = fuzz_u8(in);
    return (uint16_t)(lo | (uint16_t)(fuzz_u8(in) << 8));
}

static inline uint32_t fuzz_u32(fuzz_in_t *in)
{
    uint32_t lo = fuzz_u16(in);
    return lo | ((uint32_t)fuzz_u16(in) << 16);
}

static inline int fuzz_more(const fuzz_in_t *in)
{
    return in->i < in->n;
}

#endif /* ARREST_FUZZ_COMMON_H */
