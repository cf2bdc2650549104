/*
 * The tools' option tables (cli/common/cliopt.c): a table gives the getopt table (long and short
 * forms, arguments), the defaults, the checked parsing (a refusal is exit 2 with the message of
 * cliutil.h), the seen flags and the --help lines. Expected texts are written out by hand here.
 */
#include <sys/wait.h>
#include <unistd.h>

#include "testutil.h"

#include "cliopt.h"
#include "cliutil.h"

typedef struct {
    int n;
    long big;
    uint64_t seed;
    double x;
    const char *name;
    int mode;
    int flag;
    int have_x;
    int twice;
} t_opts_t;

static const char *const modes[] = { "slow", "fast", "auto", NULL };
static const char *const modes_help[] = { "slowly", "quickly,\nwith care", "by itself" };

/* a CLI_CALL: the argument's length, times two */
static void twice_len(const char *prog, const cli_opt_t *opt, const char *arg, void *base)
{
    (void)prog;
    (void)opt;
    ((t_opts_t *)base)->twice = 2 * (int)strlen(arg);
}

static void t_help(void)
{
    printf("help text\n");
}

static void t_version(void)
{
    printf("t 1.0\n");
}

#define TO(f) CLI_TO(t_opts_t, f)

static const cli_opt_t t_table[] = {
    { .name = "count", .short_name = 'n', .metavar = "N", .def = "3", .type = CLI_INT, TO(n),
      .min = 1, .max = 10, .section = "Group:", .help = "how many" },
    { .name = "big", .metavar = "B", .def = "-5", .type = CLI_INT, TO(big), .min = -100,
      .max = 5000000000L, .help = "a long" },
    { .name = "seed", .metavar = "S", .def = "7", .type = CLI_INT, TO(seed), .max = 4000000000L,
      .help = "an unsigned 64-bit one" },
    { .name = "x", .metavar = "X", .def = "0.5", .type = CLI_REAL, TO(x),
      CLI_SEEN(t_opts_t, have_x), .lo_open = 1, .hi = 1.0, .help = "a real in (0, 1]" },
    { .name = "name", .short_name = 'o', .metavar = "FILE", .type = CLI_STRING, TO(name),
      .help = "a string, two lines:\nthe second" },
    { .name = "mode", .metavar = "M", .def = "auto", .type = CLI_CHOICE, .choices = modes,
      .choice_help = modes_help, TO(mode), .help = "how" },
    { .name = "flag", .short_name = 'f', .type = CLI_FLAG, TO(flag), .help = "a flag" },
    { .name = "a-rather-long-option", .metavar = "ARG", .type = CLI_CALL, .call = twice_len,
      .help = "its help on the next line" },
    { .name = "help", .short_name = 'h', .type = CLI_HELP, .help = "this help" },
    { .name = "version", .short_name = 'V', .type = CLI_VERSION, .help = "version" },
    { .name = "checked", .metavar = "R", .def = "2", .type = CLI_REAL, .lo = 1, .hi = 3,
      .help = "checked, not stored" },
    { .name = NULL }
};

static const cli_tool_t t_tool = { .prog = "t", .opts = t_table, .help = t_help,
                                  .version = t_version, .help_col = 24, .operands = 1 };
static const cli_tool_t t_tool_no_operands = { .prog = "t", .opts = t_table, .help = t_help,
                                  .version = t_version, .help_col = 24 };

/* options another module parses: --extra N (code 1000) adds N to twice, a negative N is refused */
static const struct option more_long[] = { { "extra", required_argument, NULL, 1000 },
                                           { NULL, 0, NULL, 0 } };

static int more_parse(void *base, int code, const char *arg, char *why, size_t n)
{
    long v;
    if (code != 1000) {
        return 1;
    }
    if (cli_check_int("extra", arg, 0, 100, &v, why, n) != 0) {
        return -1;
    }
    ((t_opts_t *)base)->twice += (int)v;
    return 0;
}

static const cli_tool_t t_tool_more = { .prog = "t", .opts = t_table, .help = t_help,
                                        .version = t_version, .help_col = 24, .more = more_long,
                                        .more_parse = more_parse };

static int parse(const cli_tool_t *t, int argc, const char **argv, t_opts_t *o,
                 unsigned char *given)
{
    memset(o, 0, sizeof(*o));
    return cli_opt_parse(t, argc, (char **)argv, o, given, NULL);
}

/* Nothing but the row's own fields is written: the struct around them stays as it was. */
static void test_text_and_untouched(void **state)
{
    const char *argv[] = { "t", "--checked", "2.5", "-n", "4", NULL };
    const char *text[16];
    unsigned char given[16] = { 0 };
    t_opts_t o;
    int i;
    (void)state;
    memset(&o, 0xA5, sizeof(o));
    o.name = NULL;
    o.twice = 0;
    assert_int_equal(cli_opt_parse(&t_tool, 5, (char **)argv, &o, given, text), 5);
    assert_string_equal(text[0], "4");        /* given */
    assert_string_equal(text[1], "-5");       /* the default */
    assert_null(text[4]);                     /* no default, not given */
    assert_string_equal(text[10], "2.5");
    assert_int_equal(given[10], 1);
    assert_int_equal(o.n, 4);
    assert_null(o.name);
    for (i = 0; i < (int)sizeof(o.have_x); i++) {
        assert_int_equal(((unsigned char *)&o.have_x)[i], 0xA5); /* not given: not set */
    }
}

static void test_defaults(void **state)
{
    const char *argv[] = { "t", NULL };
    unsigned char given[16] = { 0 };
    t_opts_t o;
    int i;
    (void)state;
    assert_int_equal(parse(&t_tool, 1, argv, &o, given), 1);
    assert_int_equal(o.n, 3);
    assert_true(o.big == -5);
    assert_true(o.seed == 7);
    assert_true(o.x == 0.5);
    assert_null(o.name);
    assert_int_equal(o.mode, 2);
    assert_int_equal(o.flag, 0);
    assert_int_equal(o.have_x, 0); /* a default is not "given" */
    assert_int_equal(o.twice, 0);
    for (i = 0; i < 16; i++) {
        assert_int_equal(given[i], 0);
    }
    assert_int_equal(cli_opt_count(t_table), 11);
}

static void test_given(void **state)
{
    const char *argv[] = { "t", "-n", "10", "--big=4000000000", "--seed", "3000000000", "--x",
                           "1", "-oout.csv", "--mode", "fast", "-f", "--a-rather-long-option",
                           "abc", "in1", "in2", NULL };
    unsigned char given[16] = { 0 };
    t_opts_t o;
    int first;
    (void)state;
    first = parse(&t_tool, 16, argv, &o, given);
    assert_int_equal(first, 14);
    assert_string_equal(argv[first], "in1");
    assert_int_equal(o.n, 10);
    assert_true(o.big == 4000000000L);
    assert_true(o.seed == 3000000000ULL);
    assert_true(o.x == 1.0);
    assert_string_equal(o.name, "out.csv");
    assert_int_equal(o.mode, 1);
    assert_int_equal(o.flag, 1);
    assert_int_equal(o.have_x, 1);
    assert_int_equal(o.twice, 6);
    assert_int_equal(given[0] + given[1] + given[2] + given[3] + given[4] + given[5] + given[6] +
                         given[7],
                     8);
    assert_int_equal(given[8] + given[9] + given[10], 0);
}

/* Everything fd gives until its end, as a string. */
static void read_all(int fd, char *buf, size_t n)
{
    size_t len = 0;
    ssize_t k;
    while (len + 1 < n && (k = read(fd, buf + len, n - 1 - len)) > 0) {
        len += (size_t)k;
    }
    buf[len] = '\0';
    close(fd);
}

/* Run the parser on argv in a child; its exit status and what it wrote on stderr and stdout. */
static int run_child(const cli_tool_t *t, int argc, const char **argv, char *err, size_t n_err,
                     char *out, size_t n_out)
{
    int pe[2];
    int po[2];
    int st;
    pid_t pid;
    assert_int_equal(pipe(pe), 0);
    assert_int_equal(pipe(po), 0);
    fflush(NULL);
    pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        t_opts_t o;
        dup2(pe[1], 2);
        dup2(po[1], 1);
        parse(t, argc, argv, &o, NULL);
        fflush(NULL);
        _exit(0);
    }
    close(pe[1]);
    close(po[1]);
    read_all(pe[0], err, n_err); /* both are small: no pipe fills while the other waits */
    read_all(po[0], out, n_out);
    assert_int_equal(waitpid(pid, &st, 0), pid);
    assert_true(WIFEXITED(st));
    return WEXITSTATUS(st);
}

static void refused(const cli_tool_t *t, const char *a1, const char *a2, const char *msg)
{
    const char *argv[] = { "t", a1, a2, NULL };
    char err[512];
    char out[512];
    char want[512];
    snprintf(want, sizeof(want), "t: %s\nTry 't --help' for more information.\n", msg);
    assert_int_equal(run_child(t, a2 != NULL ? 3 : 2, argv, err, sizeof(err), out, sizeof(out)),
                     2);
    assert_string_equal(err, want);
    assert_string_equal(out, "");
}

static void test_refusals(void **state)
{
    (void)state;
    refused(&t_tool, "-n", "11", "--count: '11' is not an integer in [1, 10]");
    refused(&t_tool, "--count", "1.5", "--count: '1.5' is not an integer in [1, 10]");
    refused(&t_tool, "--big", "5000000001", "--big: '5000000001' is not an integer in "
                                            "[-100, 5000000000]");
    refused(&t_tool, "--x", "0", "--x: 0 must be > 0");
    refused(&t_tool, "--x", "1.01", "--x: 1.01 must be <= 1");
    refused(&t_tool, "--x", "nan", "--x: 'nan' is not a finite number");
    refused(&t_tool, "--mode", "warp", "--mode: 'warp' is not slow, fast or auto");
    refused(&t_tool, "--bogus", NULL, "unknown option '--bogus'");
    refused(&t_tool, "-z", NULL, "unknown option '-z'");
    refused(&t_tool, "--count", NULL, "option '--count' needs an argument");
    refused(&t_tool, "-n", NULL, "option '-n' needs an argument");
    refused(&t_tool_no_operands, "-f", "extra", "unexpected argument 'extra'");
    refused(&t_tool, "--checked", "0.5", "--checked: 0.5 must be >= 1");
}

static void test_more(void **state)
{
    const char *argv[] = { "t", "--extra", "5", "-f", "--extra=7", NULL };
    t_opts_t o;
    (void)state;
    assert_int_equal(parse(&t_tool_more, 5, argv, &o, NULL), 5);
    assert_int_equal(o.twice, 12);
    assert_int_equal(o.flag, 1);
    refused(&t_tool_more, "--extra", "-1", "--extra: '-1' is not an integer in [0, 100]");
    refused(&t_tool, "--extra", "1", "unknown option '--extra'");
}

static void test_help_version_exit_0(void **state)
{
    const char *h[] = { "t", "-f", "--help", "--bogus", NULL };
    const char *v[] = { "t", "-V", NULL };
    char err[256];
    char out[256];
    (void)state;
    assert_int_equal(run_child(&t_tool, 4, h, err, sizeof(err), out, sizeof(out)), 0);
    assert_string_equal(out, "help text\n");
    assert_string_equal(err, "");
    assert_int_equal(run_child(&t_tool, 2, v, err, sizeof(err), out, sizeof(out)), 0);
    assert_string_equal(out, "t 1.0\n");
}

static void test_help_lines(void **state)
{
    static const char want[] =
        "Group:\n"
        "  -n, --count N         how many [3]\n"
        "      --big B           a long [-5]\n"
        "      --seed S          an unsigned 64-bit one [7]\n"
        "      --x X             a real in (0, 1] [0.5]\n"
        "  -o, --name FILE       a string, two lines:\n"
        "                        the second\n"
        "      --mode M          how [auto]\n"
        "                        slow: slowly\n"
        "                        fast: quickly,\n"
        "                          with care\n"
        "                        auto: by itself\n"
        "  -f, --flag            a flag\n"
        "      --a-rather-long-option ARG\n"
        "                        its help on the next line\n"
        "  -h, --help            this help\n"
        "  -V, --version         version\n"
        "      --checked R       checked, not stored [2]\n";
    char buf[2048];
    FILE *f = tmpfile();
    size_t n;
    (void)state;
    assert_non_null(f);
    cli_opt_help(&t_tool, f);
    rewind(f);
    n = fread(buf, 1, sizeof(buf) - 1, f);
    buf[n] = '\0';
    fclose(f);
    assert_string_equal(buf, want);
}

static void test_row_checks(void **state)
{
    (void)state;
    assert_true(cli_opt_real("t", &t_table[3], "0.25") == 0.25);
    assert_true(cli_opt_int("t", &t_table[0], "4") == 4);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_given),
        cmocka_unit_test(test_text_and_untouched),
        cmocka_unit_test(test_refusals),
        cmocka_unit_test(test_more),
        cmocka_unit_test(test_help_version_exit_0),
        cmocka_unit_test(test_help_lines),
        cmocka_unit_test(test_row_checks),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
