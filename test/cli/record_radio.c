/*
 * record_radio: a simulated radio MCU on a pseudo-terminal, for arrest-record --scan
 * (test/cli/test_record_scan.sh), in real time.
 *
 *   record_radio [OPTIONS] -- arrest-record ARGS...
 *
 * Opens a pty, starts `arrest-record ARGS... SLAVE` on its slave end and plays the radio on the
 * master, as the RIOT port does: its own millisecond clock (CLOCK_MONOTONIC + offset, running
 * drift ppm fast), Poisson beacons (--rate per second) while a sweep is open (SWEEP_START ..
 * SWEEP_STOP), each an RSSI record (sample counter, no step index) stamped with that clock, a
 * 32-record queue (new records dropped when full), TIME_REQ answered at delivery and sent before
 * queued records, everything through the library's stop-and-wait link. The line to the recorder
 * is impaired: --loss P frames (data and ACKs) lost, --dup P doubled, --damage P a bit flipped
 * (NACK); --pause MS: the radio's loop stalls that long once, 3 s in (the queue fills).
 *
 * After --seconds S it stops arrest-record with SIGINT and compares the trace (--trace, written
 * with --lqi) with the truth: the step log (--steplog, arrest-record's antenna) at the moment each
 * beacon was heard. Prints the bin error histogram and what arrival-time binning would have
 * given (the step at the first good write of the record's frame). Exit 0 when every row is within
 * 1 bin, at least --min-rows rows were written and arrival binning was off by at least
 * --arrival-min bins somewhere; 1 otherwise; 2 usage or setup errors.
 */
#define _XOPEN_SOURCE 600 /* posix_openpt, grantpt, unlockpt, ptsname */

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "pty_raw.h"
#include "arrest/arrest.h"
#include "arrest/link.h"
#include "arrest/proto.h"
#include "arrest/rng.h"

#define QUEUE 32
#define MAX_REC 40000
#define MAX_STEPS 200000
#define N ARREST_SWEEP_BINS
#define HOME_BIN (N / 2) /* arrest-record's antenna starts there */

static struct {
    double seconds, rate, loss, dup, damage, pause_ms, offset_ms, drift_ppm;
    long min_rows, arrival_min;
    unsigned seed;
    const char *trace, *steplog;
} opt = { 8.0, 150.0, 0.0, 0.0, 0.0, 0.0, 123456.0, 150.0, 100, 0, 1, NULL, NULL };

typedef struct {
    uint32_t ts;       /* radio clock stamp */
    uint8_t lqi;       /* with ts: the key of the row */
    double heard_ms;   /* true time (CLOCK_MONOTONIC ms) */
    double arrived_ms; /* first good write of its frame (0: none yet) */
} truth_t;

static truth_t truth[MAX_REC];
static long n_truth;
static arrest_msg_rssi_t q[QUEUE];
static long q_idx[QUEUE]; /* truth index of each queued record */
static int q_head, q_len;
static long queue_drops, writes_lost, writes_dup, writes_damaged;
static int mfd = -1;
static arrest_rng_t rng;
static arrest_link_t link_;
static arrest_platform_t plat;
static long sending = -1; /* truth index of the record on the link */
static int sweep_active;
static uint16_t sweep_id, counter;
static int resp_pending;
static arrest_msg_time_resp_t resp;

static double mono_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1000.0 + 1e-6 * (double)ts.tv_nsec;
}

static uint32_t radio_ms(double t)
{
    return (uint32_t)(uint64_t)floor(opt.offset_ms + t * (1.0 + opt.drift_ppm * 1e-6));
}

static uint32_t clock_cb(void *user)
{
    (void)user;
    return radio_ms(mono_ms());
}

static double uni(void)
{
    return (double)arrest_rng_uniform(&rng);
}

static void write_all(const uint8_t *d, size_t n)
{
    while (n > 0) {
        ssize_t k = write(mfd, d, n);
        if (k < 0 && errno == EINTR) {
            continue;
        }
        if (k <= 0) {
            return; /* the recorder went away */
        }
        d += k;
        n -= (size_t)k;
    }
}

/* Every frame the radio writes, impaired. A data frame's control byte (never escaped) has bit 0
 * clear; its first good write is when the record arrives. */
static arrest_err_t uart_cb(void *user, const uint8_t *d, size_t n)
{
    uint8_t buf[ARREST_HDLC_ENCODED_MAX(ARREST_HDLC_MAX_PAYLOAD)];
    double u = uni();
    int data = n > 2 && (d[2] & 1u) == 0u;
    (void)user;
    if (u < opt.loss) {
        writes_lost++;
        return ARREST_OK;
    }
    if (u < opt.loss + opt.damage && n > 4 && n <= sizeof(buf)) {
        memcpy(buf, d, n);
        buf[3] ^= 0x04; /* one bit inside the frame: its FCS fails (0x7E/0x7D never made) */
        if (buf[3] != 0x7E && buf[3] != 0x7D && d[3] != 0x7D) {
            write_all(buf, n);
            writes_damaged++;
            return ARREST_OK;
        }
    }
    write_all(d, n);
    if (data && sending >= 0 && truth[sending].arrived_ms == 0.0) {
        truth[sending].arrived_ms = mono_ms();
    }
    if (uni() < opt.dup) {
        write_all(d, n);
        writes_dup++;
    }
    return ARREST_OK;
}

static void deliver(void *user, const uint8_t *p, uint16_t len)
{
    arrest_msg_t m;
    (void)user;
    if (arrest_proto_decode(p, len, &m) != ARREST_OK) {
        return;
    }
    if (m.id == ARREST_MSG_SWEEP_START) {
        sweep_active = 1;
        sweep_id = m.u.sweep_start.sweep_id;
    } else if (m.id == ARREST_MSG_SWEEP_STOP && m.u.sweep_stop.sweep_id == sweep_id) {
        sweep_active = 0;
    } else if (m.id == ARREST_MSG_TIME_REQ) {
        resp.seq = m.u.time_req.seq;
        resp.t_ctrl_ms = m.u.time_req.t_ctrl_ms;
        resp.t_radio_ms = clock_cb(NULL);
        resp_pending = 1;
    }
}

static void hear(double t)
{
    arrest_msg_rssi_t *r;
    if (!sweep_active || n_truth >= MAX_REC) {
        return;
    }
    counter++;
    if (q_len == QUEUE) {
        queue_drops++;
        return;
    }
    r = &q[(q_head + q_len) % QUEUE];
    memset(r, 0, sizeof(*r));
    r->sweep_id = sweep_id;
    r->index = counter;
    r->flags = 0;
    r->rssi_dbm = (int16_t)(-40 - (int)(counter % 50u));
    r->lqi = (uint8_t)(n_truth & 0xFF);
    r->timestamp_ms = radio_ms(t);
    truth[n_truth].ts = r->timestamp_ms;
    truth[n_truth].lqi = r->lqi;
    truth[n_truth].heard_ms = t;
    q_idx[(q_head + q_len) % QUEUE] = n_truth++;
    q_len++;
}

static void send_next(void)
{
    arrest_msg_t m;
    if (arrest_link_busy(&link_)) {
        return;
    }
    memset(&m, 0, sizeof(m));
    if (resp_pending) {
        m.id = (uint8_t)ARREST_MSG_TIME_RESP;
        m.u.time_resp = resp;
        sending = -1;
    } else if (q_len > 0) {
        m.id = (uint8_t)ARREST_MSG_RSSI;
        m.u.rssi = q[q_head];
        sending = q_idx[q_head];
    } else {
        return;
    }
    if (arrest_proto_link_send(&link_, &m) == ARREST_OK) {
        if (m.id == (uint8_t)ARREST_MSG_TIME_RESP) {
            resp_pending = 0;
        } else {
            q_head = (q_head + 1) % QUEUE;
            q_len--;
        }
    }
}

/* ---------------------------------------------------------------- the check ---- */

static double step_t[MAX_STEPS];
static int step_bin[MAX_STEPS];
static long n_steps;

static int load_steps(void)
{
    FILE *f = fopen(opt.steplog, "r");
    double t;
    unsigned sw, bin;
    if (f == NULL) {
        perror(opt.steplog);
        return -1;
    }
    while (n_steps < MAX_STEPS && fscanf(f, "%lf %u %u", &t, &sw, &bin) == 3) {
        step_t[n_steps] = t;
        step_bin[n_steps++] = (int)bin;
    }
    fclose(f);
    return 0;
}

/* The antenna's bin at time t (the last step at or before t). */
static int bin_at(double t)
{
    long lo = 0, hi = n_steps; /* first step after t */
    while (lo < hi) {
        long mid = (lo + hi) / 2;
        if (step_t[mid] <= t) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    return lo == 0 ? HOME_BIN : step_bin[lo - 1];
}

static int bin_dist(int a, int b)
{
    int d = ((a - b) % N + N) % N;
    return d > N / 2 ? N - d : d;
}

static int check(void)
{
    FILE *f = fopen(opt.trace, "r");
    char line[256];
    long rows = 0, hist[3] = { 0, 0, 0 }, unmatched = 0, arr_max = 0, arr_ge2 = 0, i;
    if (f == NULL || load_steps() != 0) {
        perror(opt.trace);
        return 2;
    }
    while (fgets(line, sizeof(line), f) != NULL) {
        double ts, ang;
        long sw;
        int rssi, lqi, b, e;
        if (line[0] == '#' || line[0] == 't' ||
            sscanf(line, "%lf,%ld,%lf,%d,%d", &ts, &sw, &ang, &rssi, &lqi) != 5) {
            continue;
        }
        rows++;
        b = (int)lround((ang + 180.0) / (360.0 / N)) % N;
        for (i = n_truth - 1; i >= 0; i--) {
            if (truth[i].ts == (uint32_t)(uint64_t)llround(ts * 1000.0) && truth[i].lqi == lqi) {
                break;
            }
        }
        if (i < 0) {
            unmatched++;
            continue;
        }
        e = bin_dist(b, bin_at(truth[i].heard_ms));
        hist[e > 2 ? 2 : e]++;
        if (e >= 2) {
            line[strcspn(line, "\n")] = '\0';
            fprintf(stderr, "record_radio: row %s: %d bins off (heard at %.3f ms, arrived %.1f ms "
                    "later; the antenna at bin %d)\n", line, e, truth[i].heard_ms,
                    truth[i].arrived_ms - truth[i].heard_ms, bin_at(truth[i].heard_ms));
        }
        if (truth[i].arrived_ms > 0.0) {
            int a = bin_dist(bin_at(truth[i].arrived_ms), bin_at(truth[i].heard_ms));
            arr_max = a > arr_max ? a : arr_max;
            arr_ge2 += a >= 2;
        }
    }
    fclose(f);
    printf("record_radio: heard %ld records, queue drops %ld, writes lost %ld, doubled %ld, "
           "damaged %ld; %ld antenna steps\n", n_truth + queue_drops, queue_drops, writes_lost,
           writes_dup, writes_damaged, n_steps);
    printf("record_radio: rows %ld (unmatched %ld): bin error 0: %ld, 1: %ld, >= 2: %ld; "
           "arrival-time binning: max %ld bins, >= 2 bins for %ld rows\n", rows, unmatched,
           hist[0], hist[1], hist[2], arr_max, arr_ge2);
    return (hist[2] == 0 && unmatched == 0 && rows >= opt.min_rows && arr_max >= opt.arrival_min)
               ? 0 : 1;
}

/* ---------------------------------------------------------------- main ---- */

static int usage(void)
{
    fprintf(stderr, "usage: record_radio [--seconds S] [--rate R] [--loss P] [--dup P] "
            "[--damage P] [--pause MS] [--offset MS] [--drift PPM] [--seed N] [--min-rows N] "
            "[--arrival-min BINS] --trace FILE --steplog FILE -- arrest-record ARGS...\n");
    return 2;
}

static int parse(int argc, char **argv)
{
    static const struct {
        const char *name;
        double *v;
    } reals[] = {
        { "--seconds", &opt.seconds }, { "--rate", &opt.rate }, { "--loss", &opt.loss },
        { "--dup", &opt.dup }, { "--damage", &opt.damage }, { "--pause", &opt.pause_ms },
        { "--offset", &opt.offset_ms }, { "--drift", &opt.drift_ppm },
    };
    int i;
    for (i = 1; i + 1 < argc && strcmp(argv[i], "--") != 0; i += 2) {
        const char *k = argv[i], *v = argv[i + 1];
        size_t j;
        int found = 0;
        for (j = 0; j < sizeof(reals) / sizeof(reals[0]); j++) {
            if (strcmp(k, reals[j].name) == 0) {
                *reals[j].v = atof(v);
                found = 1;
            }
        }
        if (strcmp(k, "--seed") == 0) {
            opt.seed = (unsigned)atol(v);
        } else if (strcmp(k, "--min-rows") == 0) {
            opt.min_rows = atol(v);
        } else if (strcmp(k, "--arrival-min") == 0) {
            opt.arrival_min = atol(v);
        } else if (strcmp(k, "--trace") == 0) {
            opt.trace = v;
        } else if (strcmp(k, "--steplog") == 0) {
            opt.steplog = v;
        } else if (!found) {
            return -1;
        }
    }
    if (i >= argc || strcmp(argv[i], "--") != 0 || i + 1 >= argc || opt.trace == NULL ||
        opt.steplog == NULL) {
        return -1;
    }
    return i + 1;
}

static int open_pty(char *slave, size_t n)
{
    return pty_open_raw(&mfd, slave, n, "record_radio");
}

static void run(pid_t child)
{
    double t_start = mono_ms(), t_next = t_start, t_pause = t_start + 3000.0;
    uint8_t buf[512];
    int status;
    (void)child;
    while (mono_ms() - t_start < opt.seconds * 1000.0) {
        struct pollfd p = { 0, POLLIN, 0 };
        double now = mono_ms();
        int paused = opt.pause_ms > 0 && now >= t_pause && now < t_pause + opt.pause_ms;
        ssize_t k;
        p.fd = mfd;
        while (t_next <= now) {
            hear(t_next); /* heard at its own instant, stamped with the radio's clock of then */
            t_next += -log(1.0 - uni()) * 1000.0 / opt.rate;
        }
        if (waitpid(child, &status, WNOHANG) == child) {
            fprintf(stderr, "record_radio: arrest-record ended early\n");
            exit(1);
        }
        if (paused) {
            (void)poll(NULL, 0, 1);
            continue;
        }
        (void)poll(&p, 1, 1);
        while ((k = read(mfd, buf, sizeof(buf))) > 0) {
            arrest_link_input(&link_, buf, (size_t)k);
        }
        (void)arrest_link_poll(&link_);
        send_next();
    }
}

int main(int argc, char **argv)
{
    char slave[256];
    int first, status, sfd;
    pid_t child;
    if ((first = parse(argc, argv)) < 0) {
        return usage();
    }
    arrest_rng_seed(&rng, opt.seed);
    if ((sfd = open_pty(slave, sizeof(slave))) < 0) {
        return 2;
    }
    plat.clock_ms = clock_cb;
    plat.uart_write = uart_cb;
    if (arrest_link_init(&link_, NULL, &plat, deliver, NULL) != ARREST_OK) {
        return 2;
    }
    child = pty_spawn(argv, first, argc, slave);
    if (child < 0) {
        return 2;
    }
    run(child);
    kill(child, SIGINT);
    waitpid(child, &status, 0);
    close(sfd);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 130) {
        fprintf(stderr, "record_radio: arrest-record did not end with 130 after SIGINT\n");
        return 1;
    }
    return check();
}
