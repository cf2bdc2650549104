/*
 * The first process of the emulated AVX-512 machine (scripts/avx512-emulated.sh): it mounts /dev
 * and /proc, sends everything to the serial port, prints which AVX flags the kernel reports,
 * runs each line of /cmds through /bin/sh (busybox) and prints its exit status, then ends the
 * emulator through its shutdown port (Bochs: the text "Shutdown" written to I/O port 0x8900).
 * Linux only, x86-64 only, built static; it is never part of the library or the tools.
 */
#define _GNU_SOURCE
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/io.h>
#include <sys/mount.h>
#include <sys/reboot.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

/* the flags of /proc/cpuinfo's first "flags" line that contain "avx", on one line */
static void print_avx_flags(void)
{
    static char line[8192]; /* a flags line is about 1,500 bytes */
    FILE *f = fopen("/proc/cpuinfo", "r");
    printf("== init: cpu flags:");
    while (f != NULL && fgets(line, sizeof(line), f) != NULL) {
        if (strncmp(line, "flags", 5) == 0) {
            char *t;
            for (t = strtok(line, " \t\n"); t != NULL; t = strtok(NULL, " \t\n")) {
                if (strstr(t, "avx") != NULL) {
                    printf(" %s", t);
                }
            }
            break;
        }
    }
    printf("\n");
    if (f != NULL) {
        fclose(f);
    }
}

static int run(const char *cmd)
{
    int st = 0;
    pid_t p = fork();
    if (p == 0) {
        execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
        _exit(127);
    }
    if (p < 0 || waitpid(p, &st, 0) < 0) {
        return 126;
    }
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

static void emulator_off(void)
{
    const char *s = "Shutdown";
    if (ioperm(0x8900, 1, 1) == 0) {
        for (; *s != '\0'; s++) {
            outb((unsigned char)*s, 0x8900);
        }
    }
    reboot(RB_POWER_OFF); /* where the port is not there */
}

int main(void)
{
    static char line[4096];
    FILE *f;
    int fd;
    mount("devtmpfs", "/dev", "devtmpfs", 0, NULL);
    mount("proc", "/proc", "proc", 0, NULL);
    fd = open("/dev/ttyS0", O_WRONLY);
    if (fd >= 0) {
        dup2(fd, 1);
        dup2(fd, 2);
    }
    setvbuf(stdout, NULL, _IONBF, 0);
    print_avx_flags();
    f = fopen("/cmds", "r");
    while (f != NULL && fgets(line, sizeof(line), f) != NULL) {
        line[strcspn(line, "\n")] = '\0';
        if (line[0] == '\0') {
            continue;
        }
        printf("== run: %s\n", line);
        printf("== exit: %d\n", run(line));
        tcdrain(1);
    }
    printf("== init: done\n");
    tcdrain(1);
    sleep(1); /* the serial port's last bytes */
    sync();
    emulator_off();
    return 0;
}
