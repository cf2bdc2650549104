/*
 * Small pieces every host tool shares (the conventions of docs/install.md, "Conventions").
 */
#ifndef ARREST_CLI_CLIUTIL_H
#define ARREST_CLI_CLIUTIL_H

#include <math.h>
#include <stddef.h>

/* "PROG: message" and "Try 'PROG --help' for more information." on stderr, then exit(2). */
void cli_usage_error(const char *prog, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3), noreturn))
#endif
    ;

/* The one checked parser of every tool's numeric options (csv_parse_long / csv_parse_double:
 * the whole string, locale-independent, no silent conversion). An integer must lie in [lo, hi]
 * (no fraction, no exponent: "1.7" and "1e20" are refused); a real must be finite, > lo
 * (lo_open) or >= lo, and <= hi (CLI_NO_MAX: no upper bound). The check_ forms return 0, or -1
 * with "--NAME: what is wrong" in why (for tools that collect errors); the _opt forms make that
 * a usage error (exit 2). */
#define CLI_NO_MAX HUGE_VAL
int cli_check_int(const char *name, const char *arg, long lo, long hi, long *v, char *why,
                  size_t n);
int cli_check_real(const char *name, const char *arg, double lo, int lo_open, double hi,
                   double *v, char *why, size_t n);
long cli_int_opt(const char *prog, const char *name, const char *arg, long lo, long hi);
double cli_real_opt(const char *prog, const char *name, const char *arg, double lo, int lo_open,
                    double hi);

#include <signal.h>

#include "arrest/aoa.h"
#include "arrest/speed.h"

/* The index of arg in the NULL-terminated list choices; otherwise a usage error
 * "--OPT: 'ARG' is not A or B" (A, B or C ...). */
int cli_choice(const char *prog, const char *opt, const char *arg, const char *const *choices);

/* The names of arrest_aoa_method_t (basic, cluster, weighted) and of arrest_strategy_t
 * (optimistic, pragmatic, baseline, blended), in the enums' order, NULL-terminated: the
 * choices of every tool's --method and --strategy. */
extern const char *const cli_method_names[];
extern const char *const cli_strategy_names[];

/* ---- signals and closed pipes, as coreutils behave (docs/install.md, "Conventions") ---- */

/* The signal (SIGINT or SIGTERM) that asked to stop, once cli_catch_signals() ran; 0 before.
 * Long loops stop at a row boundary, the tool finishes its files and exits cli_exit_status(). */
extern volatile sig_atomic_t cli_interrupted;

/* Catch SIGINT/SIGTERM into cli_interrupted and ignore SIGPIPE: a closed reader then shows as
 * EPIPE on a write, so that the tool can still finish its other files (an MCAP recording, a
 * DDS writer) before it exits with SIGPIPE's status through cli_exit_status(). */
void cli_catch_signals(void);

/* 1 if errno is EPIPE (the reader of a pipe went away): remembered for cli_exit_status(), and
 * nothing is to be printed about it. 0 otherwise. */
int cli_epipe(void);

/* "PROG: write error on standard output: REASON" on stderr, or nothing for EPIPE (cli_epipe). */
void cli_write_error(const char *prog);

/* The exit status of a tool that finished with status: after an EPIPE it dies of SIGPIPE itself
 * (default action restored, signal raised: the shell sees 128 + SIGPIPE = 141, quietly); after
 * SIGINT or SIGTERM a status of 0 becomes 128 + the signal (130, 143); else status. */
int cli_exit_status(int status);

#endif /* ARREST_CLI_CLIUTIL_H */
