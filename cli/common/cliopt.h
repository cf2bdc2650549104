/*
 * One declarative option table per tool (docs/install.md, "Conventions"): each option's name,
 * short form, argument, default, range check and --help line are written once, in a cli_opt_t row.
 * From the table cli_opt_parse() makes the getopt_long table, sets the defaults, parses every
 * argument through the checked parsers of cliutil.h (same messages, exit 2) into the tool's
 * options struct, and cli_opt_help() prints the option lines of --help (the tool's prose,
 * sections and examples stay hand-written around them).
 */
#ifndef ARREST_CLI_CLIOPT_H
#define ARREST_CLI_CLIOPT_H

#include <getopt.h>
#include <stddef.h>
#include <stdio.h>

/** What an option takes and where it goes. */
typedef enum {
    CLI_FLAG,    /**< no argument: the int target is set to 1 */
    CLI_INT,     /**< an integer in [min, max] (cli_int_opt), into an integer of 1 to 8 bytes */
    CLI_REAL,    /**< a finite real, > lo (lo_open) or >= lo, and <= hi (cli_real_opt), a double */
    CLI_STRING,  /**< the argument itself, into a const char * */
    CLI_CHOICE,  /**< the index of the argument in choices (cli_choice), into an integer */
    CLI_CALL,    /**< call(): the tool's own parser of the argument */
    CLI_HELP,    /**< the tool's help, then exit 0 */
    CLI_VERSION  /**< the tool's version, then exit 0 */
} cli_opt_type_t;

struct cli_opt;

/** A tool's own parser of an option's argument: base is the options struct. */
typedef void (*cli_opt_call_t)(const char *prog, const struct cli_opt *opt, const char *arg,
                               void *base);

/** One option. A row names only what it needs (designated initializers); the rest is 0. */
typedef struct cli_opt {
    const char *name;        /**< long name without "--"; NULL ends the table */
    char short_name;         /**< -X, or 0 */
    const char *metavar;     /**< the argument in --help; NULL: the option takes none */
    const char *def;         /**< default: parsed into the target before the command line
                                  and shown as "[def]" in --help; NULL: none (the target
                                  stays 0 / NULL, the help text says what then) */
    const char *help;        /**< help text; '\n' starts a line indented under it */
    const char *section;     /**< a heading printed before this option in --help, or NULL */
    cli_opt_type_t type;
    size_t off, size;        /**< the target in the options struct: CLI_TO(type, field);
                                  none (size 0): the argument is checked, not stored */
    size_t seen;             /**< offset + 1 of an int set to 1 when the option is given
                                  (CLI_SEEN(type, field)); 0: none */
    long min, max;           /**< CLI_INT: the range [min, max] */
    double lo, hi;           /**< CLI_REAL: the range (hi = CLI_NO_MAX: no upper bound) */
    int lo_open;             /**< CLI_REAL: lo itself is refused */
    const char *const *choices; /**< CLI_CHOICE: the names, NULL-terminated */
    const char *const *choice_help; /**< CLI_CHOICE: what each name means, one text per name
                                         ('\n' continues it), listed under the help; NULL:
                                         the help text says it */
    cli_opt_call_t call;     /**< CLI_CALL */
} cli_opt_t;

/** The target of a row: .off and .size of field in the options struct T. */
#define CLI_TO(T, field) .off = offsetof(T, field), .size = sizeof(((T *)0)->field)
/** The int field of T set to 1 when the option is given. */
#define CLI_SEEN(T, field) .seen = offsetof(T, field) + 1

/** A tool: its name (messages), its table, its help and version printers. */
typedef struct {
    const char *prog;        /**< "arrest-x": the prefix of every message */
    const cli_opt_t *opts;   /**< the table, ended by a row whose name is NULL */
    void (*help)(void);      /**< prints --help on stdout (the parser exits 0 after it, or 1
                                  after a write error) */
    void (*version)(void);   /**< prints --version on stdout (likewise) */
    int help_col;            /**< the column of the help texts in --help */
    int operands;            /**< 0: an operand is a usage error; 1: the tool takes them */
    /** Options another module declares and parses (the publishing options of
     *  cli/publish/publish.h): their getopt_long entries, NULL-terminated, codes 1000 and up ... */
    const struct option *more;
    /** ... and their parser: 0 handled, -1 a bad argument (why: "--NAME: ..."), 1 not one of
     *  them. NULL: none. */
    int (*more_parse)(void *base, int code, const char *arg, char *why, size_t n);
} cli_tool_t;

/**
 * Set every default of the table in base, then parse argv: each given option's argument is
 * checked and stored (a bad one is a usage error, exit 2: "PROG: --NAME: what is wrong"), its
 * seen flag set. An unknown option, a missing argument and (operands 0) an operand are usage
 * errors too. Where not NULL, given[row] is set to 1 for every option given and text[row] is its
 * value as text: the (last) argument given, else the default (NULL without one); both arrays
 * have a place for every row.
 * @return the index in argv of the first operand (argc when there is none)
 */
int cli_opt_parse(const cli_tool_t *t, int argc, char **argv, void *base, unsigned char *given,
                  const char **text);

/** Parse arg as row o would (its type and range) into base; a usage error exits 2. */
void cli_opt_set(const char *prog, const cli_opt_t *o, const char *arg, void *base);

/** The option lines of --help, in the table's order, with the sections and "[default]"s. */
void cli_opt_help(const cli_tool_t *t, FILE *out);

/** The number of rows of a table. */
int cli_opt_count(const cli_opt_t *opts);

/** A row's range check alone: arg as a real or an integer of row o, or a usage error. */
double cli_opt_real(const char *prog, const cli_opt_t *o, const char *arg);
long cli_opt_int(const char *prog, const cli_opt_t *o, const char *arg);

#endif /* ARREST_CLI_CLIOPT_H */
