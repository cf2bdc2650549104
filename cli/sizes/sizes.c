/* arrest-sizes: print the size of every caller-owned state struct of this build (docs/model.md). */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>

#include "arrest/arrest.h"
#include "cliutil.h"

#define PROG "arrest-sizes"

static void parse_opts(int argc, char **argv)
{
    static const struct option lo[] = {
        { "help", no_argument, NULL, 'h' }, { "version", no_argument, NULL, 'V' },
        { NULL, 0, NULL, 0 }
    };
    int c;
    opterr = 0;
    while ((c = getopt_long(argc, argv, "hV", lo, NULL)) != -1) {
        if (c == 'h') {
            printf("Usage: %s [OPTION]...\n"
                   "Print the size in bytes of every caller-owned state struct of this build of\n"
                   "libarrest (real type and bins as configured; docs/model.md).\n\n"
                   "  -h, --help     this help\n  -V, --version  version\n\n"
                   "Exit status: 0 success, 1 write error, 2 usage error.\n", PROG);
            exit(cli_exit_status(fflush(stdout) != 0 ? 1 : 0));
        }
        if (c == 'V') {
            printf("%s (libarrest) %s, %s arrest_real_t, %d bins\n", PROG, ARREST_VERSION,
                   ARREST_REAL_IS_DOUBLE ? "double" : "float", ARREST_SWEEP_BINS);
            exit(0);
        }
        cli_usage_error(PROG, "option '%s' is unknown", argv[optind - 1]);
    }
    if (optind < argc) {
        cli_usage_error(PROG, "unexpected argument '%s'", argv[optind]);
    }
}

int main(int argc, char **argv)
{
    parse_opts(argc, argv);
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
