/*
 * A pseudo-terminal for the simulated MCUs of the recorder's tests (record_mcu.c, record_radio.c):
 * both ends raw before arrest-record opens the slave (no echo of the MCU's bytes), the master
 * non-blocking. Returns the slave's fd (kept open: its settings stay until the recorder sets its
 * own) with its path in slave and the master in *mfd; -1 with a message on stderr.
 */
#ifndef ARREST_TEST_PTY_RAW_H
#define ARREST_TEST_PTY_RAW_H

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

static int pty_open_raw(int *mfd, char *slave, size_t n, const char *who)
{
    struct termios t;
    int sfd;
    *mfd = posix_openpt(O_RDWR | O_NOCTTY);
    if (*mfd < 0 || grantpt(*mfd) != 0 || unlockpt(*mfd) != 0 || ptsname(*mfd) == NULL) {
        fprintf(stderr, "%s: pty: cannot open one\n", who);
        return -1;
    }
    snprintf(slave, n, "%s", ptsname(*mfd));
    sfd = open(slave, O_RDWR | O_NOCTTY);
    if (sfd < 0 || tcgetattr(sfd, &t) != 0) {
        perror(slave);
        return -1;
    }
    t.c_iflag = 0;
    t.c_oflag = 0;
    t.c_lflag = 0;
    t.c_cflag = CS8 | CREAD | CLOCAL;
    t.c_cc[VMIN] = 1;
    t.c_cc[VTIME] = 0;
    tcsetattr(sfd, TCSANOW, &t);
    fcntl(*mfd, F_SETFL, O_NONBLOCK);
    return sfd;
}

/* Start the recorder: argv[first .. argc - 1] with the pty's slave path as its last argument, in
 * a child process; its pid (-1 when fork fails; 127 is the child's status when exec fails). */
static pid_t pty_spawn(char **argv, int first, int argc, char *slave)
{
    char **cargv = calloc((size_t)(argc - first + 2), sizeof(*cargv));
    pid_t child;
    int i;
    if (cargv == NULL) {
        return -1;
    }
    for (i = first; i < argc; i++) {
        cargv[i - first] = argv[i];
    }
    cargv[argc - first] = slave;
    child = fork();
    if (child == 0) {
        execv(cargv[0], cargv);
        perror(cargv[0]);
        _exit(127);
    }
    free(cargv);
    return child;
}

#endif /* ARREST_TEST_PTY_RAW_H */
