/*
 * record_mcu: an MCU holding a stored configuration (arrest/store.h) on a pseudo-terminal, for
 * arrest-record --config (test/cli/test_record_config.sh).
 *
 *   record_mcu FLASH_FILE [--broken-flash] -- arrest-record ARGS...
 *
 * Opens a pty, starts `arrest-record ARGS... SLAVE` on its slave end and answers CONFIG requests
 * on the master through the library's link and arrest_store_serve(), as the controller does. Its
 * two flash slots live in FLASH_FILE (created erased when missing, written back at the end);
 * --broken-flash makes every flash write fail. Exit status: arrest-record's.
 */
#define _XOPEN_SOURCE 600 /* posix_openpt, grantpt, unlockpt, ptsname */

#include <fcntl.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "pty_raw.h"
#include "../simflash.h"
#include "arrest/arrest.h"

static int mfd = -1;
static simflash_t flash;
static int broken;
static arrest_platform_t plat;
static arrest_link_t lnk;
static arrest_store_t store;
static uint32_t gen;

static uint32_t clock_cb(void *u)
{
    struct timespec ts;
    (void)u;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint32_t)(ts.tv_sec * 1000 + ts.tv_nsec / 1000000);
}

static arrest_err_t uart_cb(void *u, const uint8_t *d, size_t n)
{
    (void)u;
    return write(mfd, d, n) == (ssize_t)n ? ARREST_OK : ARREST_ERR_STATE;
}

static arrest_err_t f_read(void *u, uint32_t off, uint8_t *b, size_t n)
{
    (void)u;
    return simflash_read(&flash, off, b, n);
}

static arrest_err_t f_write(void *u, uint32_t off, const uint8_t *d, size_t n)
{
    (void)u;
    return broken ? ARREST_ERR_STATE : simflash_write(&flash, off, d, n);
}

static void deliver(void *u, const uint8_t *p, uint16_t len)
{
    arrest_msg_t m;
    arrest_msg_t a;
    (void)u;
    if (arrest_proto_decode(p, len, &m) != ARREST_OK || m.id != ARREST_MSG_CONFIG ||
        arrest_store_serve(&plat, &store, &gen, &m.u.config, &a) != ARREST_OK) {
        return;
    }
    (void)arrest_proto_link_send(&lnk, &a);
}

static int open_pty(char *slave, size_t n)
{
    return pty_open_raw(&mfd, slave, n, "record_mcu");
}

static int serve(pid_t child)
{
    uint8_t buf[256];
    int status;
    for (;;) {
        struct pollfd p = { 0, POLLIN, 0 };
        ssize_t k;
        p.fd = mfd;
        if (waitpid(child, &status, WNOHANG) == child) {
            return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
        }
        (void)poll(&p, 1, 5);
        while ((k = read(mfd, buf, sizeof(buf))) > 0) {
            (void)arrest_link_input(&lnk, buf, (size_t)k);
        }
        (void)arrest_link_poll(&lnk);
    }
}

int main(int argc, char **argv)
{
    char slave[256];
    int first = 2, rc, sfd;
    FILE *f;
    pid_t child;
    if (argc > 2 && strcmp(argv[2], "--broken-flash") == 0) {
        broken = 1;
        first = 3;
    }
    if (argc < first + 2 || strcmp(argv[first], "--") != 0) {
        fprintf(stderr, "usage: record_mcu FLASH_FILE [--broken-flash] -- arrest-record ARGS...\n");
        return 2;
    }
    first++;
    simflash_erase(&flash);
    if ((f = fopen(argv[1], "rb")) != NULL) {
        if (fread(flash.mem, 1, sizeof(flash.mem), f) != sizeof(flash.mem)) {
            simflash_erase(&flash);
        }
        fclose(f);
    }
    plat.clock_ms = clock_cb;
    plat.uart_write = uart_cb;
    plat.flash_read = f_read;
    plat.flash_write = f_write;
    (void)arrest_store_load(&plat, &store, &gen);
    if ((sfd = open_pty(slave, sizeof(slave))) < 0 ||
        arrest_link_init(&lnk, NULL, &plat, deliver, NULL) != ARREST_OK) {
        return 2;
    }
    child = pty_spawn(argv, first, argc, slave);
    if (child < 0) {
        return 2;
    }
    rc = serve(child);
    close(sfd);
    if ((f = fopen(argv[1], "wb")) == NULL ||
        fwrite(flash.mem, 1, sizeof(flash.mem), f) != sizeof(flash.mem) || fclose(f) != 0) {
        perror(argv[1]);
        return 2;
    }
    return rc;
}
