/*
 * arrest-radio-host: the controller MCU's end of the serial link, on a Linux host. It speaks the
 * same HDLC framing and stop-and-wait link as the controller (libarrest's hdlc, link and proto
 * modules: nothing is reimplemented here), ACKs the radio application's frames, decodes them
 * and prints the RSSI records as CSV. It can also send the controller's messages (SWEEP_START,
 * SWEEP_STOP, RADIO_CFG, RANGE_REQ) at given times, to drive the radio application through a
 * sweep or a ranging exchange without the mbed, and probe the radio's clock as the controller
 * does (TIME_REQ every --probe MS, answers through libarrest's clock estimator, arrest/clock.h).
 *
 * Serial line: a pseudo-terminal it creates (--pty LINK, for RIOT native: arrest_radio.elf
 * -c LINK), or a real serial device (--device /dev/ttyUSB0, for an OpenMote), 115200 8N1 raw.
 *
 * Output (stdout): CSV with a header, one row per RSSI record; every other message as a `#`
 * comment line. Diagnostics and the final counters go to stderr.
 *
 * Exit status: 0 success (for --count: that many records arrived), 1 runtime error or too few
 * records, 2 usage error.
 */
#define _XOPEN_SOURCE 700
#define _DEFAULT_SOURCE

#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <inttypes.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "arrest/clock.h"
#include "arrest/hdlc.h"
#include "arrest/link.h"
#include "arrest/proto.h"
#include "arrest/types.h"

#define PROG "arrest-radio-host"
#define VERSION ARREST_VERSION

#define EXIT_RUNTIME 1
#define EXIT_USAGE 2

#define MAX_AT 32

typedef struct {
    uint32_t at_ms;
    arrest_msg_t msg;
    int sent;
} sched_t;

typedef struct {
    int fd;
    uint32_t t0_ms;
    arrest_platform_t plat;
    arrest_link_t link;
    unsigned long records;
    unsigned long others;
    unsigned long bad;
    int quiet;
    long probe_ms;          /* 0: no TIME_REQ */
    uint32_t t_probe;
    int probed;
    arrest_clock_t clock;
    uint32_t rtt_min, rtt_max;
    unsigned long timed;    /* records converted to host time with a valid estimate */
    uint32_t err_max;       /* their largest bound, ms */
} host_t;

static volatile sig_atomic_t stop_flag;

static void on_signal(int sig)
{
    (void)sig;
    stop_flag = 1;
}

static uint32_t now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint32_t)((uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u);
}

static uint32_t plat_clock_ms(void *user)
{
    (void)user;
    return now_ms();
}

/* The link's boot nonce (arrest/link.h): /dev/urandom, else the clock and the process id. */
static uint32_t boot_nonce(void)
{
    uint32_t n = 0;
    int fd = open("/dev/urandom", O_RDONLY);
    if (fd < 0 || read(fd, &n, sizeof(n)) != (ssize_t)sizeof(n)) {
        n = (uint32_t)time(NULL) ^ (uint32_t)getpid() ^ now_ms();
    }
    if (fd >= 0) {
        close(fd);
    }
    return n;
}

static arrest_err_t plat_uart_write(void *user, const uint8_t *data, size_t len)
{
    host_t *h = user;
    while (len > 0) {
        ssize_t n = write(h->fd, data, len);
        if (n < 0) {
            if (errno == EINTR || errno == EAGAIN) {
                continue;
            }
            return ARREST_ERR_STATE;
        }
        data += n;
        len -= (size_t)n;
    }
    return ARREST_OK;
}

static const char *range_status(uint8_t s)
{
    static const char *const names[] = { "OK", "NO_RDY", "NO_PING", "BAD", "BUSY" };
    return s <= ARREST_RANGE_STATUS_MAX ? names[s] : "?";
}

/* A TIME_RESP: into the estimator; round trips kept for the summary. */
static void on_time(host_t *h, const arrest_msg_time_resp_t *r)
{
    uint32_t now = now_ms();
    uint32_t rtt = now - r->t_ctrl_ms;
    h->others++;
    if (arrest_clock_answer(&h->clock, r, now) != ARREST_OK) {
        return;
    }
    if (h->clock.stats.answers == 1u || rtt < h->rtt_min) {
        h->rtt_min = rtt;
    }
    if (rtt > h->rtt_max) {
        h->rtt_max = rtt;
    }
}

/* An RSSI record's reception time in host time, with its bound (the controller's binning). */
static void note_record(host_t *h, uint32_t t_radio)
{
    uint32_t t, err;
    if (h->probe_ms > 0 &&
        arrest_clock_to_local(&h->clock, t_radio, now_ms(), &t, &err) == ARREST_OK) {
        h->timed++;
        if (err > h->err_max) {
            h->err_max = err;
        }
    }
}

/* TIME_REQ every probe_ms, when the link takes it. */
static void probe_service(host_t *h)
{
    arrest_msg_t m;
    uint32_t now = now_ms();
    if (h->probe_ms <= 0 || (h->probed && now - h->t_probe < (uint32_t)h->probe_ms) ||
        arrest_link_busy(&h->link)) {
        return;
    }
    (void)arrest_clock_probe(&h->clock, now, &m);
    if (arrest_proto_link_send(&h->link, &m) == ARREST_OK) {
        h->t_probe = now;
        h->probed = 1;
    }
}

static void clock_report(const host_t *h)
{
    int32_t lo = 0, hi = 0;
    if (h->probe_ms <= 0) {
        return;
    }
    (void)arrest_clock_offset(&h->clock, now_ms(), &lo, &hi);
    fprintf(stderr,
            PROG ": clock: %" PRIu32 " probes, %" PRIu32 " answers (%" PRIu32 " ignored, %" PRIu32
                 " restarts), round trip %" PRIu32 "..%" PRIu32 " ms; offset radio - host in (%"
                 PRId32 ", %" PRId32 ") ms; drift %s%" PRId32 " +- %" PRIu32 " ppm; %lu records"
                 " timed, bound <= %" PRIu32 " ms\n",
            h->clock.stats.probes, h->clock.stats.answers, h->clock.stats.ignored,
            h->clock.stats.resets, h->rtt_min, h->rtt_max, lo, hi,
            h->clock.drift_known ? "" : "(not yet) ", h->clock.drift_ppm_est,
            h->clock.drift_ppm_err, h->timed, h->err_max);
}

static void deliver(void *user, const uint8_t *payload, uint16_t len)
{
    host_t *h = user;
    arrest_msg_t m;
    uint32_t t = now_ms() - h->t0_ms;
    if (arrest_proto_decode(payload, len, &m) != ARREST_OK) {
        h->bad++;
        fprintf(stderr, PROG ": undecodable message (%u bytes, version %u)\n", (unsigned)len,
                len > 0 ? (unsigned)payload[0] : 0u);
        return;
    }
    switch (m.id) {
    case ARREST_MSG_TIME_RESP:
        on_time(h, &m.u.time_resp);
        return;
    case ARREST_MSG_RSSI:
        h->records++;
        note_record(h, m.u.rssi.timestamp_ms);
        printf("%" PRIu32 ",%u,%u,%u,%d,%u,%" PRIu32 "\n", t, (unsigned)m.u.rssi.sweep_id,
               (unsigned)m.u.rssi.index, (unsigned)m.u.rssi.flags, (int)m.u.rssi.rssi_dbm,
               (unsigned)m.u.rssi.lqi, m.u.rssi.timestamp_ms);
        break;
    case ARREST_MSG_RANGE_RESULT:
        h->others++;
        printf("# %" PRIu32 " RANGE_RESULT req %u orientation %u status %s tdoa_us %" PRIu32 "\n",
               t, (unsigned)m.u.range_result.req_id, (unsigned)m.u.range_result.orientation,
               range_status(m.u.range_result.status), m.u.range_result.tdoa_us);
        break;
    case ARREST_MSG_STATUS:
        h->others++;
        if (m.u.status.source == ARREST_STATUS_SRC_COUNTER &&
            arrest_counter_name(m.u.status.state) != NULL) {
            printf("# %" PRIu32 " COUNTER %s %" PRIu32 "\n", t,
                   arrest_counter_name(m.u.status.state), m.u.status.value);
            break;
        }
        printf("# %" PRIu32 " STATUS source %u state %u err %" PRId32 " value %" PRIu32 "\n", t,
               (unsigned)m.u.status.source, (unsigned)m.u.status.state, m.u.status.err,
               m.u.status.value);
        break;
    default:
        h->others++;
        printf("# %" PRIu32 " message id %u (controller -> radio direction)\n", t,
               (unsigned)m.id);
        break;
    }
    if (!h->quiet) {
        fflush(stdout);
    }
}

/* ---------------------------------------------------------------------------------------- */
/* Command line                                                                             */

static void usage(FILE *out)
{
    fputs("Usage: " PROG " (--pty LINK | --device TTY) [OPTION]...\n"
          "Be the controller MCU's end of the ARREST serial link (HDLC, stop-and-wait, 115200\n"
          "8N1): ACK the radio application's frames, print its RSSI records as CSV.\n"
          "\n"
          "  -p, --pty LINK        create a pseudo-terminal and make LINK a symlink to it\n"
          "                        (RIOT native: arrest_radio.elf -c LINK)\n"
          "  -d, --device TTY      use a serial device instead (set to 115200 8N1, raw)\n"
          "  -r, --raw FILE        also write every byte received on the line to FILE\n"
          "  -n, --count N         exit after N RSSI records (exit 1 if --time ends first)\n"
          "  -t, --time S          exit after S seconds\n"
          "  -a, --at MS:MSG       send a controller message MS ms after the start; MSG is\n"
          "                          sweep:ID[:DURATION_MS]   SWEEP_START (200 steps, CCW)\n"
          "                          stop:ID                  SWEEP_STOP (done)\n"
          "                          cfg:CHANNEL[:DBM]        RADIO_CFG (default 7 dBm)\n"
          "                          range:REQ[:ORIENT[:MS]]  RANGE_REQ (ping wait MS)\n"
          "                        (repeatable, up to 32)\n"
          "  -c, --probe MS        send TIME_REQ every MS ms (the controller's heartbeat, 100) and\n"
          "                        report the radio clock estimate at exit\n"
          "  -h, --help            this help, then exit\n"
          "  -V, --version         version, then exit\n"
          "\n"
          "Output: CSV host_ms,sweep_id,index,flags,rssi_dbm,lqi,timestamp_ms; other messages\n"
          "as '#' lines. Counters on stderr at exit.\n",
          out);
}

static void usage_error(const char *msg, const char *arg)
{
    fprintf(stderr, PROG ": %s%s%s\n", msg, arg ? ": " : "", arg ? arg : "");
    fprintf(stderr, "Try '" PROG " --help' for more information.\n");
    exit(EXIT_USAGE);
}

static int parse_long(const char *s, long lo, long hi, long *out)
{
    char *end;
    long v;
    errno = 0;
    v = strtol(s, &end, 10);
    if (errno != 0 || end == s || *end != '\0' || v < lo || v > hi) {
        return -1;
    }
    *out = v;
    return 0;
}

/* MS:KIND[:A[:B[:C]]] */
static int parse_at(const char *spec, sched_t *s)
{
    char buf[96];
    char *field[5];
    long v[4] = { 0, 0, 0, 0 };
    long at;
    int n = 0;
    char *p;
    if (strlen(spec) >= sizeof(buf)) {
        return -1;
    }
    strcpy(buf, spec);
    for (p = buf; n < 5;) {
        field[n++] = p;
        p = strchr(p, ':');
        if (p == NULL) {
            break;
        }
        *p++ = '\0';
    }
    if (p != NULL || n < 3 || parse_long(field[0], 0, 86400000L, &at) != 0) {
        return -1;
    }
    for (int i = 2; i < n; i++) {
        if (parse_long(field[i], -128, 65535, &v[i - 2]) != 0) {
            return -1;
        }
    }
    memset(s, 0, sizeof(*s));
    s->at_ms = (uint32_t)at;
    if (strcmp(field[1], "sweep") == 0 && n <= 4) {
        s->msg.id = ARREST_MSG_SWEEP_START;
        s->msg.u.sweep_start.sweep_id = (uint16_t)v[0];
        s->msg.u.sweep_start.duration_ms = (uint16_t)(n == 4 ? v[1] : 2000);
        s->msg.u.sweep_start.steps = ARREST_SWEEP_BINS;
        s->msg.u.sweep_start.dir = 1;
    } else if (strcmp(field[1], "stop") == 0 && n == 3) {
        s->msg.id = ARREST_MSG_SWEEP_STOP;
        s->msg.u.sweep_stop.sweep_id = (uint16_t)v[0];
        s->msg.u.sweep_stop.reason = ARREST_SWEEP_STOP_DONE;
    } else if (strcmp(field[1], "cfg") == 0 && n <= 4) {
        s->msg.id = ARREST_MSG_RADIO_CFG;
        s->msg.u.radio_cfg.channel = (uint8_t)v[0];
        s->msg.u.radio_cfg.power_dbm = (int8_t)(n == 4 ? v[1] : 7);
    } else if (strcmp(field[1], "range") == 0 && n <= 5) {
        s->msg.id = ARREST_MSG_RANGE_REQ;
        s->msg.u.range_req.req_id = (uint16_t)v[0];
        s->msg.u.range_req.orientation = (uint8_t)v[1];
        s->msg.u.range_req.timeout_ms = (uint16_t)v[2];
    } else {
        return -1;
    }
    {
        uint8_t tmp[ARREST_PROTO_MAX];
        if (arrest_proto_encode(&s->msg, tmp, sizeof(tmp)) < 0) {
            return -1; /* a field out of range (channel 11..26 ...) */
        }
    }
    return 0;
}

/* ---------------------------------------------------------------------------------------- */
/* Serial line                                                                              */

static int set_raw(int fd)
{
    struct termios t;
    if (tcgetattr(fd, &t) != 0) {
        return -1;
    }
    cfmakeraw(&t);
    t.c_cflag |= CLOCAL | CREAD;
    cfsetispeed(&t, B115200);
    cfsetospeed(&t, B115200);
    return tcsetattr(fd, TCSANOW, &t);
}

/* A pty master plus a slave descriptor kept open (so the master never sees a hang-up while the
 * radio application is not running yet), the slave's name linked at `link`. */
static int open_pty(const char *link, int *slave_fd)
{
    int fd = posix_openpt(O_RDWR | O_NOCTTY);
    const char *name;
    if (fd < 0 || grantpt(fd) != 0 || unlockpt(fd) != 0 || (name = ptsname(fd)) == NULL) {
        return -1;
    }
    *slave_fd = open(name, O_RDWR | O_NOCTTY);
    if (*slave_fd < 0 || set_raw(*slave_fd) != 0) {
        return -1;
    }
    (void)unlink(link);
    if (symlink(name, link) != 0) {
        return -1;
    }
    fprintf(stderr, PROG ": serial line %s -> %s\n", link, name);
    return fd;
}

int main(int argc, char **argv)
{
    static const struct option longopts[] = {
        { "pty", required_argument, NULL, 'p' },   { "device", required_argument, NULL, 'd' },
        { "count", required_argument, NULL, 'n' }, { "time", required_argument, NULL, 't' },
        { "at", required_argument, NULL, 'a' },    { "raw", required_argument, NULL, 'r' },
        { "probe", required_argument, NULL, 'c' }, { "help", no_argument, NULL, 'h' },
        { "version", no_argument, NULL, 'V' },
        { NULL, 0, NULL, 0 }
    };
    const char *pty_link = NULL;
    const char *device = NULL;
    const char *raw_path = NULL;
    FILE *raw = NULL;
    long count = 0, seconds = 0, probe_ms = 0;
    sched_t sched[MAX_AT];
    int n_sched = 0;
    int slave_fd = -1;
    int opt;
    host_t h;
    arrest_link_config_t lcfg = ARREST_LINK_CONFIG_INIT;
    arrest_err_t err;
    struct sigaction sa;

    while ((opt = getopt_long(argc, argv, ":p:d:r:n:t:a:c:hV", longopts, NULL)) != -1) {
        switch (opt) {
        case 'p':
            pty_link = optarg;
            break;
        case 'd':
            device = optarg;
            break;
        case 'r':
            raw_path = optarg;
            break;
        case 'n':
            if (parse_long(optarg, 1, 100000000L, &count) != 0) {
                usage_error("invalid --count", optarg);
            }
            break;
        case 't':
            if (parse_long(optarg, 1, 86400L, &seconds) != 0) {
                usage_error("invalid --time", optarg);
            }
            break;
        case 'a':
            if (n_sched == MAX_AT) {
                usage_error("too many --at", NULL);
            }
            if (parse_at(optarg, &sched[n_sched]) != 0) {
                usage_error("invalid --at", optarg);
            }
            n_sched++;
            break;
        case 'c':
            if (parse_long(optarg, 1, 60000L, &probe_ms) != 0) {
                usage_error("invalid --probe", optarg);
            }
            break;
        case 'h':
            usage(stdout);
            return 0;
        case 'V':
            printf(PROG " " VERSION "\n");
            return 0;
        case ':':
            usage_error("option needs an argument", argv[optind - 1]);
            break;
        default:
            usage_error("unknown option", argv[optind - 1]);
            break;
        }
    }
    if (optind != argc) {
        usage_error("unexpected argument", argv[optind]);
    }
    if ((pty_link == NULL) == (device == NULL)) {
        usage_error("give exactly one of --pty and --device", NULL);
    }

    if (raw_path != NULL && (raw = fopen(raw_path, "wb")) == NULL) {
        fprintf(stderr, PROG ": %s: %s\n", raw_path, strerror(errno));
        return EXIT_RUNTIME;
    }
    memset(&h, 0, sizeof(h));
    h.probe_ms = probe_ms;
    (void)arrest_clock_init(&h.clock, NULL);
    if (pty_link != NULL) {
        h.fd = open_pty(pty_link, &slave_fd);
    } else {
        h.fd = open(device, O_RDWR | O_NOCTTY);
        if (h.fd >= 0 && set_raw(h.fd) != 0) {
            h.fd = -1;
        }
    }
    if (h.fd < 0) {
        fprintf(stderr, PROG ": %s: %s\n", pty_link ? pty_link : device, strerror(errno));
        return EXIT_RUNTIME;
    }
    h.plat.user = &h;
    h.plat.clock_ms = plat_clock_ms;
    h.plat.uart_write = plat_uart_write;
    lcfg.boot_nonce = boot_nonce();
    err = arrest_link_init(&h.link, &lcfg, &h.plat, deliver, &h);
    if (err != ARREST_OK) {
        fprintf(stderr, PROG ": link: %s\n", arrest_strerror(err));
        return EXIT_RUNTIME;
    }

    memset(&sa, 0, sizeof(sa));
    sa.sa_handler = on_signal;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    printf("host_ms,sweep_id,index,flags,rssi_dbm,lqi,timestamp_ms\n");
    fflush(stdout);
    h.t0_ms = now_ms();
    while (!stop_flag) {
        struct pollfd pfd = { h.fd, POLLIN, 0 };
        uint32_t t = now_ms() - h.t0_ms;
        int r;
        if (seconds > 0 && t >= (uint32_t)seconds * 1000u) {
            break;
        }
        if (count > 0 && h.records >= (unsigned long)count) {
            break;
        }
        r = poll(&pfd, 1, 2);
        if (r < 0 && errno != EINTR) {
            fprintf(stderr, PROG ": poll: %s\n", strerror(errno));
            return EXIT_RUNTIME;
        }
        if (r > 0 && (pfd.revents & POLLIN)) {
            uint8_t buf[256];
            ssize_t n = read(h.fd, buf, sizeof(buf));
            if (n > 0) {
                if (raw != NULL) {
                    fwrite(buf, 1, (size_t)n, raw);
                }
                (void)arrest_link_input(&h.link, buf, (size_t)n);
            }
        }
        (void)arrest_link_poll(&h.link);
        probe_service(&h);
        for (int i = 0; i < n_sched; i++) {
            if (!sched[i].sent && t >= sched[i].at_ms && !arrest_link_busy(&h.link)) {
                if (arrest_proto_link_send(&h.link, &sched[i].msg) == ARREST_OK) {
                    sched[i].sent = 1;
                    printf("# %" PRIu32 " sent message id %u\n", t, (unsigned)sched[i].msg.id);
                }
            }
        }
    }
    fflush(stdout);

    fprintf(stderr,
            PROG ": %lu RSSI records, %lu other messages, %lu undecodable; link: delivered %" PRIu32
                 " duplicates %" PRIu32 " gaps %" PRIu32 " acks sent %" PRIu32
                 " nacks sent %" PRIu32 "; tx acked %" PRIu32 " dropped %" PRIu32
                 "; framing: fcs %" PRIu32 " runts %" PRIu32 " overlong %" PRIu32
                 " noise %" PRIu32 " bytes\n",
            h.records, h.others, h.bad, h.link.stats.rx_delivered, h.link.stats.rx_duplicates,
            h.link.stats.rx_gaps, h.link.stats.tx_acks, h.link.stats.tx_nacks,
            h.link.stats.tx_acked, h.link.stats.tx_dropped, h.link.dec.stats.fcs_errors,
            h.link.dec.stats.runts, h.link.dec.stats.overlong, h.link.dec.stats.hunt_bytes);
    clock_report(&h);
    if (pty_link != NULL) {
        (void)unlink(pty_link);
        close(slave_fd);
    }
    close(h.fd);
    if (raw != NULL) {
        fclose(raw);
    }
    if (count > 0 && h.records < (unsigned long)count) {
        fprintf(stderr, PROG ": only %lu of %ld records\n", h.records, count);
        return EXIT_RUNTIME;
    }
    return 0;
}
