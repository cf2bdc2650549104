/* arrest-sizes: print the size of every caller-owned state struct of this build (docs/model.md). */
#include <stdio.h>
#include <stdlib.h>

#include "arrest/arrest.h"
#include "cliopt.h"
#include "cliutil.h"

#define PROG "arrest-sizes"

static void help(void);

static void version(void)
{
    printf("%s (libarrest) %s, %s arrest_real_t, %d bins\n", PROG, ARREST_VERSION,
           ARREST_REAL_IS_DOUBLE ? "double" : "float", ARREST_SWEEP_BINS);
}

static const cli_opt_t options[] = {
    { .name = "help", .short_name = 'h', .type = CLI_HELP, .help = "this help" },
    { .name = "version", .short_name = 'V', .type = CLI_VERSION, .help = "version" },
    { .name = NULL }
};

static const cli_tool_t tool = { .prog = PROG, .opts = options, .help = help,
                                  .version = version, .help_col = 19 };

static void help(void)
{
    printf("Usage: %s [OPTION]...\n"
           "Print the size in bytes of every caller-owned state struct of this build of\n"
           "libarrest (real type and bins as configured; docs/model.md).\n\n", PROG);
    cli_opt_help(&tool, stdout);
    printf("\nExit status: 0 success, 1 write error, 2 usage error.\n");
}

int main(int argc, char **argv)
{
    cli_opt_parse(&tool, argc, argv, NULL, NULL, NULL);
    cli_catch_signals();
    printf("libarrest %s, arrest_real_t = %s, %d bins\n", ARREST_VERSION,
           ARREST_REAL_IS_DOUBLE ? "double" : "float", ARREST_SWEEP_BINS);
    printf("%-26s %6zu bytes\n", "arrest_sweep_t", sizeof(arrest_sweep_t));
    printf("%-26s %6zu bytes\n", "arrest_pattern_t", sizeof(arrest_pattern_t));
    printf("%-26s %6zu bytes\n", "arrest_clusters_t", sizeof(arrest_clusters_t));
    printf("%-26s %6zu bytes\n", "arrest_aoa_result_t", sizeof(arrest_aoa_result_t));
    printf("%-26s %6zu bytes\n", "arrest_gains_t", sizeof(arrest_gains_t));
    printf("%-26s %6zu bytes\n", "arrest_lqg_t", sizeof(arrest_lqg_t));
    printf("%-26s %6zu bytes\n", "arrest_tracker_config_t", sizeof(arrest_tracker_config_t));
    printf("%-26s %6zu bytes\n", "arrest_tracker_t", sizeof(arrest_tracker_t));
    printf("%-26s %6zu bytes\n", "arrest_tracker_result_t", sizeof(arrest_tracker_result_t));
    if (fflush(stdout) != 0 || ferror(stdout)) {
        cli_write_error(PROG);
        return cli_exit_status(1);
    }
    return 0;
}
