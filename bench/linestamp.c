/* linestamp: count the lines of stdin, hash its bytes and time their arrival (bench/bench_publish.sh).
 *
 * Usage: linestamp [OUTFILE]    (default: standard output)
 * Reads stdin until EOF without storing it and writes one line:
 *     LINES FNV1A64 T_ROW1_NS T_LAST_NS T_EOF_NS
 * LINES: newlines read; FNV1A64: 64-bit FNV-1a hash of every byte (two streams with the same hash
 * and count are, for a benchmark's purposes, the same bytes); T_ROW1_NS: CLOCK_MONOTONIC when the
 * second newline arrived (the first data row after a CSV header), T_LAST_NS: when the last
 * newline arrived, T_EOF_NS: at end of file; 0 where it did not happen. CLOCK_MONOTONIC is the
 * same clock in every process of the machine, so stamps of two linestamps can be subtracted.
 * Resolution is one read(2): what the writer flushed at once arrives at once.
 */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <time.h>
#include <unistd.h>

static long long now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (long long)ts.tv_sec * 1000000000LL + ts.tv_nsec;
}

int main(int argc, char **argv)
{
    static unsigned char buf[1 << 16];
    uint64_t h = 1469598103934665603ULL;
    unsigned long long lines = 0;
    long long t_row1 = 0, t_last = 0, t_eof;
    FILE *out = stdout;

    if (argc > 2) {
        fprintf(stderr, "usage: linestamp [OUTFILE]\n");
        return 2;
    }
    for (;;) {
        ssize_t n = read(0, buf, sizeof buf);
        long long t;
        ssize_t i;
        unsigned long long before = lines;
        if (n < 0) {
            if (errno == EINTR) {
                continue;
            }
            perror("linestamp: read");
            return 1;
        }
        if (n == 0) {
            break;
        }
        for (i = 0; i < n; i++) {
            h = (h ^ buf[i]) * 1099511628211ULL;
            if (buf[i] == '\n') {
                lines++;
            }
        }
        if (lines != before) {
            t = now_ns();
            if (before < 2 && lines >= 2) {
                t_row1 = t;
            }
            t_last = t;
        }
    }
    t_eof = now_ns();
    if (argc == 2 && (out = fopen(argv[1], "w")) == NULL) {
        perror(argv[1]);
        return 1;
    }
    fprintf(out, "%llu %016llx %lld %lld %lld\n", lines, (unsigned long long)h, t_row1, t_last, t_eof);
    return fclose(out) == 0 ? 0 : 1;
}
