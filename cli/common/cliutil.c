/*
 * Shared command-line helpers.
 */
#include "cliutil.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "csv.h"

void cli_usage_error(const char *prog, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "%s: ", prog);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\nTry '%s --help' for more information.\n", prog);
    exit(2);
}

int cli_check_int(const char *name, const char *arg, long lo, long hi, long *v, char *why,
                  size_t n)
{
    if (csv_parse_long(arg, lo, hi, v) != 0) {
        snprintf(why, n, "--%s: '%s' is not an integer in [%ld, %ld]", name, arg, lo, hi);
        return -1;
    }
    return 0;
}

int cli_check_real(const char *name, const char *arg, double lo, int lo_open, double hi,
                   double *v, char *why, size_t n)
{
    if (csv_parse_double(arg, v) != 0) {
        snprintf(why, n, "--%s: '%s' is not a finite number", name, arg);
        return -1;
    }
    if (lo_open ? !(*v > lo) : !(*v >= lo)) {
        snprintf(why, n, "--%s: %s must be %s %g", name, arg, lo_open ? ">" : ">=", lo);
        return -1;
    }
    if (!(*v <= hi)) {
        snprintf(why, n, "--%s: %s must be <= %g", name, arg, hi);
        return -1;
    }
    return 0;
}

long cli_int_opt(const char *prog, const char *name, const char *arg, long lo, long hi)
{
    char why[512];
    long v;
    if (cli_check_int(name, arg, lo, hi, &v, why, sizeof(why)) != 0) {
        cli_usage_error(prog, "%s", why);
    }
    return v;
}

double cli_real_opt(const char *prog, const char *name, const char *arg, double lo, int lo_open,
                    double hi)
{
    char why[512];
    double v;
    if (cli_check_real(name, arg, lo, lo_open, hi, &v, why, sizeof(why)) != 0) {
        cli_usage_error(prog, "%s", why);
    }
    return v;
}

volatile sig_atomic_t cli_interrupted;
static int broken_pipe;

static void on_signal(int sig)
{
    cli_interrupted = sig;
}

void cli_catch_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof(sa));
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
}

int cli_epipe(void)
{
    if (errno == EPIPE) {
        broken_pipe = 1;
        return 1;
    }
    return 0;
}

void cli_write_error(const char *prog)
{
    if (!cli_epipe()) {
        fprintf(stderr, "%s: write error on standard output: %s\n", prog,
                strerror(errno != 0 ? errno : EIO));
    }
}

int cli_exit_status(int status)
{
    if (broken_pipe) {
        sigset_t set;
        fflush(NULL);
        signal(SIGPIPE, SIG_DFL);
        sigemptyset(&set);
        sigaddset(&set, SIGPIPE);
        sigprocmask(SIG_UNBLOCK, &set, NULL);
        raise(SIGPIPE);
        /* not reached unless SIGPIPE cannot kill us: its number then */
        return 128 + SIGPIPE;
    }
    if (status == 0 && cli_interrupted != 0) {
        return 128 + (int)cli_interrupted;
    }
    return status;
}

const char *const cli_method_names[] = { "basic", "cluster", "weighted", NULL };
const char *const cli_strategy_names[] = { "optimistic", "pragmatic", "baseline", "blended", NULL };

int cli_choice(const char *prog, const char *opt, const char *arg, const char *const *choices)
{
    char list[256];
    size_t len = 0;
    int n = 0;
    int i;
    for (i = 0; choices[i] != NULL; i++) {
        if (strcmp(arg, choices[i]) == 0) {
            return i;
        }
        n++;
    }
    list[0] = '\0';
    for (i = 0; i < n && len < sizeof(list); i++) {
        int w = snprintf(list + len, sizeof(list) - len, "%s%s",
                         i == 0 ? "" : (i == n - 1 ? " or " : ", "), choices[i]);
        len += w > 0 ? (size_t)w : 0;
    }
    cli_usage_error(prog, "--%s: '%s' is not %s", opt, arg, list);
}
