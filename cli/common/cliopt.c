/*
 * The option tables of the tools (cliopt.h).
 */
#include "cliopt.h"

#include <getopt.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "cliutil.h"

#define MAX_OPTS 96

int cli_opt_count(const cli_opt_t *opts)
{
    int n = 0;
    while (opts[n].name != NULL) {
        n++;
    }
    return n;
}

double cli_opt_real(const char *prog, const cli_opt_t *o, const char *arg)
{
    return cli_real_opt(prog, o->name, arg, o->lo, o->lo_open, o->hi);
}

long cli_opt_int(const char *prog, const cli_opt_t *o, const char *arg)
{
    return cli_int_opt(prog, o->name, arg, o->min, o->max);
}

/* An integer into a target of its own width (int, long, uint64_t, an enum ...). */
static void store_int(const char *prog, const cli_opt_t *o, void *p, long v)
{
    switch (o->size) {
    case sizeof(int8_t): {
        int8_t x = (int8_t)v;
        memcpy(p, &x, sizeof(x));
        break;
    }
    case sizeof(int16_t): {
        int16_t x = (int16_t)v;
        memcpy(p, &x, sizeof(x));
        break;
    }
    case sizeof(int32_t): {
        int32_t x = (int32_t)v;
        memcpy(p, &x, sizeof(x));
        break;
    }
    case sizeof(int64_t): {
        int64_t x = (int64_t)v;
        memcpy(p, &x, sizeof(x));
        break;
    }
    default:
        fprintf(stderr, "%s: internal error: --%s: a %lu-byte integer\n", prog, o->name,
                (unsigned long)o->size);
        exit(1);
    }
}

void cli_opt_set(const char *prog, const cli_opt_t *o, const char *arg, void *base)
{
    char *p = (char *)base + o->off;
    if (o->size == 0 && o->type != CLI_CALL) { /* no target: the check alone */
        if (o->type == CLI_INT) {
            (void)cli_opt_int(prog, o, arg);
        } else if (o->type == CLI_REAL) {
            (void)cli_opt_real(prog, o, arg);
        } else if (o->type == CLI_CHOICE) {
            (void)cli_choice(prog, o->name, arg, o->choices);
        }
        return;
    }
    switch (o->type) {
    case CLI_FLAG:
        store_int(prog, o, p, 1);
        break;
    case CLI_INT:
        store_int(prog, o, p, cli_opt_int(prog, o, arg));
        break;
    case CLI_REAL: {
        double v = cli_opt_real(prog, o, arg);
        memcpy(p, &v, sizeof(v));
        break;
    }
    case CLI_STRING:
        memcpy(p, &arg, sizeof(arg));
        break;
    case CLI_CHOICE:
        store_int(prog, o, p, cli_choice(prog, o->name, arg, o->choices));
        break;
    case CLI_CALL:
        o->call(prog, o, arg, base);
        break;
    case CLI_HELP:
    case CLI_VERSION:
        break;
    }
}

/* The getopt_long table and short-option string of t (rows are told apart by 256 + row). */
static void make_getopt(const cli_tool_t *t, struct option *lo, char *shorts)
{
    int i;
    size_t k = 0;
    int n = cli_opt_count(t->opts);
    int m = 0;
    while (t->more != NULL && t->more[m].name != NULL) {
        m++;
    }
    if (n + m >= MAX_OPTS) {
        fprintf(stderr, "%s: internal error: more than %d options\n", t->prog, MAX_OPTS - 1);
        exit(1);
    }
    shorts[k++] = ':'; /* a missing argument is told from an unknown option */
    for (i = 0; i < n; i++) {
        const cli_opt_t *o = &t->opts[i];
        lo[i].name = o->name;
        lo[i].has_arg = o->metavar != NULL ? required_argument : no_argument;
        lo[i].flag = NULL;
        lo[i].val = 256 + i;
        if (o->short_name != 0) {
            shorts[k++] = o->short_name;
            if (o->metavar != NULL) {
                shorts[k++] = ':';
            }
        }
    }
    shorts[k] = '\0';
    for (i = 0; i < m; i++) {
        lo[n + i] = t->more[i]; /* their codes: 1000 and above */
    }
    memset(&lo[n + m], 0, sizeof(lo[n + m]));
}

/* The row of getopt's answer c: a long option's (256 + row) or a short one's. */
static int find_row(const cli_tool_t *t, int c)
{
    int i;
    if (c >= 256 && c < 256 + MAX_OPTS) {
        return c - 256;
    }
    for (i = 0; t->opts[i].name != NULL; i++) {
        if (t->opts[i].short_name == c) {
            return i;
        }
    }
    return -1;
}

static void bad_option(const cli_tool_t *t, int c, char **argv)
{
    if (optopt > 0 && optopt < 256) {
        if (c == ':') {
            cli_usage_error(t->prog, "option '-%c' needs an argument", optopt);
        }
        cli_usage_error(t->prog, "unknown option '-%c'", optopt);
    }
    if (c == ':') {
        cli_usage_error(t->prog, "option '%s' needs an argument", argv[optind - 1]);
    }
    cli_usage_error(t->prog, "unknown option '%s'", argv[optind - 1]);
}

static void set_defaults(const cli_tool_t *t, void *base, const char **text)
{
    int i;
    for (i = 0; t->opts[i].name != NULL; i++) {
        if (t->opts[i].def != NULL) {
            cli_opt_set(t->prog, &t->opts[i], t->opts[i].def, base);
        }
        if (text != NULL) {
            text[i] = t->opts[i].def;
        }
    }
}

int cli_opt_parse(const cli_tool_t *t, int argc, char **argv, void *base, unsigned char *given,
                  const char **text)
{
    static struct option lo[MAX_OPTS + 1];
    static char shorts[3 * MAX_OPTS + 2];
    int c;
    make_getopt(t, lo, shorts);
    set_defaults(t, base, text);
    opterr = 0;
#ifdef __GLIBC__
    optind = 0; /* glibc: a full re-initialisation (a second table in one process) */
#else
    optind = 1;
#endif
    while ((c = getopt_long(argc, argv, shorts, lo, NULL)) != -1) {
        int row = c == '?' || c == ':' ? -1 : find_row(t, c);
        const cli_opt_t *o;
        if (row < 0 && c >= 1000 && t->more_parse != NULL) {
            char why[512];
            int rc = t->more_parse(base, c, optarg, why, sizeof(why));
            if (rc < 0) {
                cli_usage_error(t->prog, "%s", why);
            }
            if (rc == 0) {
                continue;
            }
        }
        if (row < 0) {
            bad_option(t, c, argv);
        }
        o = &t->opts[row];
        if (o->type == CLI_HELP || o->type == CLI_VERSION) {
            (o->type == CLI_HELP ? t->help : t->version)();
            if (fflush(stdout) != 0 || ferror(stdout)) {
                cli_write_error(t->prog); /* nothing on a closed pipe: SIGPIPE's status */
                exit(cli_exit_status(1));
            }
            exit(0);
        }
        cli_opt_set(t->prog, o, optarg, base);
        if (o->seen != 0) {
            int one = 1;
            memcpy((char *)base + o->seen - 1, &one, sizeof(one));
        }
        if (given != NULL) {
            given[row] = 1;
        }
        if (text != NULL) {
            text[row] = optarg;
        }
    }
    if (!t->operands && optind < argc) {
        cli_usage_error(t->prog, "unexpected argument '%s'", argv[optind]);
    }
    return optind;
}

/* Help text, its continuation lines indented to col. */
static void put_indented(FILE *out, const char *s, int col)
{
    for (; *s != '\0'; s++) {
        fputc(*s, out);
        if (*s == '\n') {
            fprintf(out, "%*s", col, "");
        }
    }
}

/* The choices of o with what each means, one "NAME: TEXT" a line, continued 2 further in. */
static void put_choices(FILE *out, const cli_opt_t *o, int col)
{
    int i;
    for (i = 0; o->choice_help != NULL && o->choices[i] != NULL; i++) {
        fprintf(out, "%*s%s: ", col, "", o->choices[i]);
        put_indented(out, o->choice_help[i], col + 2);
        fputc('\n', out);
    }
}

void cli_opt_help(const cli_tool_t *t, FILE *out)
{
    const cli_opt_t *o;
    for (o = t->opts; o->name != NULL; o++) {
        char left[128];
        int n;
        if (o->section != NULL) {
            fprintf(out, "%s\n", o->section);
        }
        if (o->short_name != 0) {
            n = snprintf(left, sizeof(left), "  -%c, --%s", o->short_name, o->name);
        } else {
            n = snprintf(left, sizeof(left), "      --%s", o->name);
        }
        if (o->metavar != NULL && n > 0 && (size_t)n < sizeof(left)) {
            n += snprintf(left + n, sizeof(left) - (size_t)n, " %s", o->metavar);
        }
        fputs(left, out);
        if (n + 2 <= t->help_col) {
            fprintf(out, "%*s", t->help_col - n, "");
        } else {
            fprintf(out, "\n%*s", t->help_col, "");
        }
        put_indented(out, o->help != NULL ? o->help : "", t->help_col);
        if (o->def != NULL) {
            fprintf(out, " [%s]", o->def);
        }
        fputc('\n', out);
        put_choices(out, o, t->help_col);
    }
}
