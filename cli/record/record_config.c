/*
 * arrest-record --config get KEY | set KEY=VALUE (record_config.h, docs/record.md): one CONFIG
 * message through the library's stop-and-wait link, the answer printed.
 */
#define _DEFAULT_SOURCE

#include <errno.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "arrest/arrest.h"
#include "record_config.h"

#define PROG "arrest-record"
#define ANSWER_MS 2000

static const char *const strategies[] = { "optimistic", "pragmatic", "baseline", "blended" };

typedef struct {
    int fd;
    int io_error;
    int answered;
    arrest_msg_config_t answer;
} cfg_io_t;

static uint32_t now_ms(void *u)
{
    struct timespec ts;
    (void)u;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint32_t)((unsigned long long)ts.tv_sec * 1000ull + (unsigned long long)ts.tv_nsec /
                      1000000ull);
}

static arrest_err_t write_all(void *u, const uint8_t *d, size_t n)
{
    cfg_io_t *io = u;
    while (n > 0) {
        ssize_t k = write(io->fd, d, n);
        if (k < 0 && (errno == EINTR || errno == EAGAIN)) {
            struct pollfd p = { io->fd, POLLOUT, 0 };
            (void)poll(&p, 1, 10);
            continue;
        }
        if (k <= 0) {
            io->io_error = errno != 0 ? errno : EIO;
            return ARREST_ERR_STATE;
        }
        d += k;
        n -= (size_t)k;
    }
    return ARREST_OK;
}

static void deliver(void *u, const uint8_t *p, uint16_t len)
{
    cfg_io_t *io = u;
    arrest_msg_t m;
    if (arrest_proto_decode(p, len, &m) == ARREST_OK && m.id == ARREST_MSG_CONFIG &&
        m.u.config.op == ARREST_CONFIG_ANSWER) {
        io->answer = m.u.config;
        io->answered = 1;
    }
}

/* KEY or KEY=VALUE into a request; 0, or 2 after a message. */
static int make_request(const char *op, const char *arg, arrest_msg_t *m,
                        const arrest_store_keyinfo_t **ki)
{
    char name[64];
    const char *eq = strchr(arg, '=');
    size_t n = eq != NULL ? (size_t)(eq - arg) : strlen(arg);
    int set = strcmp(op, "set") == 0;
    double v = 0.0;
    memset(m, 0, sizeof(*m));
    if (n >= sizeof(name) || (set != (eq != NULL))) {
        fprintf(stderr, "%s: --config %s needs %s\n", PROG, op, set ? "KEY=VALUE" : "KEY");
        return 2;
    }
    memcpy(name, arg, n);
    name[n] = '\0';
    *ki = arrest_store_key_find(name);
    if (*ki == NULL) {
        uint8_t k;
        fprintf(stderr, "%s: --config: unknown key '%s'; keys:", PROG, name);
        for (k = 1; k < (uint8_t)ARREST_KEY_COUNT; k++) {
            fprintf(stderr, " %s", arrest_store_key(k)->name);
        }
        fprintf(stderr, "\n");
        return 2;
    }
    if (set) {
        char *end;
        size_t i;
        v = strtod(eq + 1, &end);
        for (i = 0; (*ki)->key == ARREST_KEY_STRATEGY && i < 4; i++) {
            if (strcmp(eq + 1, strategies[i]) == 0) {
                v = (double)i;
                end = (char *)(uintptr_t)(eq + 1 + strlen(eq + 1));
            }
        }
        if (end == eq + 1 || *end != '\0') {
            fprintf(stderr, "%s: --config set %s: '%s' is not a number\n", PROG, name, eq + 1);
            return 2;
        }
        {
            arrest_store_t probe;
            (void)arrest_store_default(&probe);
            if (arrest_store_set(&probe, (*ki)->key, v) != ARREST_OK) {
                fprintf(stderr, "%s: --config set %s=%s: refused, outside [%g, %g]%s\n", PROG,
                        name, eq + 1, (*ki)->min, (*ki)->max,
                        (*ki)->integer ? " (an integer)" : "");
                return 2;
            }
        }
    }
    m->id = ARREST_MSG_CONFIG;
    m->u.config.op = set ? ARREST_CONFIG_SET : ARREST_CONFIG_GET;
    m->u.config.key = (*ki)->key;
    m->u.config.value_bits = arrest_store_value_bits(v);
    return 0;
}

/* Send and wait for the answer (the link retransmits); 0, or 1 after a message. */
static int exchange(cfg_io_t *io, arrest_link_t *link, const arrest_msg_t *m)
{
    uint32_t t0 = now_ms(NULL);
    if (arrest_proto_link_send(link, m) != ARREST_OK) {
        fprintf(stderr, "%s: --config: cannot send the request\n", PROG);
        return 1;
    }
    while (!io->answered && !io->io_error && now_ms(NULL) - t0 < ANSWER_MS) {
        struct pollfd p = { io->fd, POLLIN, 0 };
        uint8_t in[256];
        if (poll(&p, 1, 10) > 0) {
            ssize_t k = read(io->fd, in, sizeof(in));
            if (k > 0) {
                (void)arrest_link_input(link, in, (size_t)k);
            } else if (k == 0 || (errno != EAGAIN && errno != EINTR)) {
                io->io_error = k == 0 ? EIO : errno;
            }
        }
        (void)arrest_link_poll(link);
    }
    if (io->io_error) {
        fprintf(stderr, "%s: --config: %s\n", PROG, strerror(io->io_error));
        return 1;
    }
    if (!io->answered) {
        fprintf(stderr, "%s: --config: no answer within %d ms\n", PROG, ANSWER_MS);
        return 1;
    }
    return 0;
}

int record_config_check(const char *op, const char *arg)
{
    const arrest_store_keyinfo_t *ki = NULL;
    arrest_msg_t m;
    return make_request(op, arg, &m, &ki);
}

int record_config(int fd, const char *op, const char *arg, uint32_t boot_nonce)
{
    static cfg_io_t io;
    static arrest_link_t link;
    arrest_link_config_t lcfg = ARREST_LINK_CONFIG_INIT;
    arrest_platform_t plat;
    const arrest_store_keyinfo_t *ki = NULL;
    arrest_msg_t m;
    int rc = make_request(op, arg, &m, &ki);
    if (rc != 0) {
        return rc;
    }
    memset(&io, 0, sizeof(io));
    io.fd = fd;
    memset(&plat, 0, sizeof(plat));
    plat.user = &io;
    plat.clock_ms = now_ms;
    plat.uart_write = write_all;
    /* a new session on every run: with the same nonce as the run before, an MCU still running
     * would take the request for a stale frame of the old session and drop it */
    lcfg.boot_nonce = boot_nonce;
    if (arrest_link_init(&link, &lcfg, &plat, deliver, &io) != ARREST_OK) {
        return 1;
    }
    rc = exchange(&io, &link, &m);
    if (rc != 0) {
        return rc;
    }
    if (io.answer.status != ARREST_OK) {
        fprintf(stderr, "%s: --config %s %s: refused by the MCU: %s\n", PROG, op, arg,
                arrest_strerror(io.answer.status));
        return 1;
    }
    printf("%s=%.9g (generation %lu)\n", ki->name, arrest_store_bits_value(io.answer.value_bits),
           (unsigned long)io.answer.generation);
    return 0;
}
