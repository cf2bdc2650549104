/*
 * Small pieces every host tool shares (STYLE.md, CLI conventions).
 */
#ifndef ARREST_CLI_CLIUTIL_H
#define ARREST_CLI_CLIUTIL_H

/* "PROG: message" and "Try 'PROG --help' for more information." on stderr, then exit(2). */
void cli_usage_error(const char *prog, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3), noreturn))
#endif
    ;

/* Parse a finite number option value > lo (lo_open) or >= lo; a usage error otherwise. */
double cli_num_opt(const char *prog, const char *name, const char *arg, double lo, int lo_open);

/* The checked parsers of every tool's numeric options (csv_parse_long / csv_parse_double: whole
 * string, locale-independent, no silent conversion): an integer in [lo, hi] (no fraction, no
 * exponent: "1.7" and "1e20" are refused), a finite real in [lo, hi]; a usage error (exit 2)
 * otherwise. */
long cli_int_opt(const char *prog, const char *name, const char *arg, long lo, long hi);
double cli_real_opt(const char *prog, const char *name, const char *arg, double lo, double hi);

#include <signal.h>

#include "arrest/aoa.h"
#include "arrest/speed.h"

/* The index of arg in the NULL-terminated list choices; otherwise a usage error
 * "--OPT: 'ARG' is not A or B" (A, B or C ...). */
int cli_choice(const char *prog, const char *opt, const char *arg, const char *const *choices);

/* --method basic|cluster|weighted and --strategy optimistic|pragmatic|baseline; a usage error
 * otherwise. */
arrest_aoa_method_t cli_parse_method(const char *prog, const char *arg);
arrest_strategy_t cli_parse_strategy(const char *prog, const char *arg);

/* Set by SIGINT/SIGTERM once cli_catch_signals() ran: long loops stop at a row boundary. */
extern volatile sig_atomic_t cli_interrupted;

/* Ignore SIGPIPE (a closed reader then shows as a write error, EPIPE, reported with a message)
 * and turn SIGINT/SIGTERM into cli_interrupted. */
void cli_catch_signals(void);

#endif /* ARREST_CLI_CLIUTIL_H */
