/*
 * arrest-record: its options (record_opts.h).
 */
#define _DEFAULT_SOURCE /* CRTSCTS, IXANY and the higher baud rates of <termios.h> (glibc) */

#include "record_opts.h"

#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cliopt.h"
#include "cliutil.h"
#include "record_config.h"

#define PROG "arrest-record"
static const char *const fmt_choices[] = { "csv", "jsonl", NULL };
static const char *const config_choices[] = { "get", "set", NULL };
#define usage_error(...) cli_usage_error(PROG, __VA_ARGS__)

/* ---------------------------------------------------------------- options ---- */

static const baud_t bauds[] = {
    { 1200, B1200 },       { 2400, B2400 },     { 4800, B4800 },     { 9600, B9600 },
    { 19200, B19200 },     { 38400, B38400 },
#ifdef B57600
    { 57600, B57600 },
#endif
#ifdef B115200
    { 115200, B115200 },
#endif
#ifdef B230400
    { 230400, B230400 },
#endif
#ifdef B460800
    { 460800, B460800 },
#endif
#ifdef B500000
    { 500000, B500000 },
#endif
#ifdef B921600
    { 921600, B921600 },
#endif
#ifdef B1000000
    { 1000000, B1000000 },
#endif
#ifdef B2000000
    { 2000000, B2000000 },
#endif
};


static void help(void);

const baud_t *rec_find_baud(long b)
{
    size_t i;
    for (i = 0; i < sizeof(bauds) / sizeof(bauds[0]); i++) {
        if (bauds[i].baud == b) {
            return &bauds[i];
        }
    }
    return NULL;
}

/* KEY[=VALUE] with --config, then the one input argument. */
static void take_positionals(opts_t *o, int argc, char **argv)
{
    if (o->config_op != NULL) {
        if (optind != argc - 2) {
            usage_error("--config %s needs %s and DEVICE", o->config_op,
                        strcmp(o->config_op, "set") == 0 ? "KEY=VALUE" : "KEY");
        }
        o->config_arg = argv[optind++];
    }
    if (optind != argc - 1) {
        usage_error(optind >= argc ? "missing DEVICE, FILE or - argument"
                                   : "more than one input argument");
    }
    o->input = argv[optind];
}

/* --baud: an integer, one of the supported rates */
static void parse_baud(const char *prog, const cli_opt_t *opt, const char *arg, void *base)
{
    opts_t *o = base;
    long v = cli_opt_int(prog, opt, arg);
    if (rec_find_baud(v) == NULL) {
        usage_error("--baud: %ld is not a supported rate (see --help)", v);
    }
    o->baud = v;
}

static void version(void)
{
    printf("%s (libarrest) %s, %s arrest_real_t, %d bins, protocol version %u\n", PROG,
           ARREST_VERSION, ARREST_REAL_IS_DOUBLE ? "double" : "float", ARREST_SWEEP_BINS,
           (unsigned)ARREST_PROTO_VERSION);
    printf("trace format: arrest-trace 1\n");
}

#define TO(f) CLI_TO(opts_t, f)
#define SEEN(f) CLI_SEEN(opts_t, f)

/* The options, in the order of --help. */
static const cli_opt_t options[] = {
    { .name = "baud", .short_name = 'b', .metavar = "RATE", .def = "115200", .section = "Input:",
      .type = CLI_CALL, .call = parse_baud, SEEN(have_baud), .min = 1, .max = 100000000L,
      .help = "line speed of a terminal (the supported rates below)" },
    { .name = "no-ack", .type = CLI_FLAG, TO(no_ack),
      .help = "do not acknowledge frames on a terminal (listening on a tapped line);\n"
              "files and pipes are never acknowledged" },
    { .name = "duration", .metavar = "S", .type = CLI_REAL, TO(duration), SEEN(have_duration),
      .lo_open = 1, .hi = CLI_NO_MAX, .help = "stop after S seconds (wall clock), > 0" },
    { .name = "max-frames", .short_name = 'n', .metavar = "N", .type = CLI_INT, TO(max_frames),
      .min = 1, .max = 2000000000L, .help = "stop after N good frames" },
    { .name = "output", .short_name = 'o', .metavar = "FILE", .type = CLI_STRING, TO(output),
      .section = "Output:", .help = "write to FILE instead of standard output" },
    { .name = "lqi", .type = CLI_FLAG, TO(lqi),
      .help = "add an lqi column to the trace (readers ignore unknown columns)" },
    { .name = "stats-interval", .metavar = "S", .def = "60", .type = CLI_REAL,
      TO(stats_interval), .hi = CLI_NO_MAX,
      .help = "counters on stderr every S seconds (0: only the total)" },
    { .name = "quiet", .short_name = 'q', .type = CLI_FLAG, TO(quiet),
      .help = "no periodic counters, no summary (errors are still reported)" },
    { .name = "scan", .metavar = "MS", .type = CLI_INT, TO(scan_ms), .min = 200, .max = 60000L,
      .section = "Reception-time binning (a terminal, acknowledged):",
      .help = "take the controller's place for the scan: revolutions of MS ms\n"
              "(200..60000; 2000 on the prototype) with SWEEP_START / SWEEP_STOP,\n"
              "TIME_REQ every 100 ms, and every record at the antenna step of its\n"
              "reception time (the radio's clock, estimated over the link)" },
    { .name = "step-log", .metavar = "FILE", .type = CLI_STRING, TO(step_log),
      .help = "with --scan: one line per antenna step (t_ms sweep bin,\n"
              "CLOCK_MONOTONIC ms) to FILE or a FIFO read by a stepper driver" },
    { .name = "config", .metavar = "get|set", .type = CLI_CHOICE, .choices = config_choices,
      TO(config), SEEN(have_config),
      .section = "Stored configuration of the MCU on the line (instead of a trace; a terminal):",
      .help = "get KEY: print KEY=VALUE and the record's generation; set KEY=VALUE:\n"
              "set and save it (in force from the MCU's next start); refused\n"
              "when out of range, here or by the MCU (keys: docs/firmware.md,\n"
              "\"Stored configuration\"); strategy also by name" },
    { .name = "track", .type = CLI_FLAG, TO(track),
      .section = "Live tracking (instead of a trace):",
      .help = "per-sweep estimates on the output, as arrest-replay prints them" },
    { .name = "eta", .metavar = "E", .type = CLI_REAL, TO(eta), SEEN(have_eta), .lo_open = 1,
      .hi = CLI_NO_MAX,
      .help = "the channel's path-loss exponent, > 0, with --pref; or --d0" },
    { .name = "pref", .metavar = "DBM", .type = CLI_REAL, TO(pref), SEEN(have_pref), .lo = -1e9,
      .hi = CLI_NO_MAX, .help = "the sweep-average received power at 1 m, dBm" },
    { .name = "d0", .metavar = "M", .type = CLI_REAL, TO(d0), SEEN(have_d0), .lo_open = 1,
      .hi = CLI_NO_MAX,
      .help = "initial distance, m, with --pref: eta from the first sweep by eq. (7)" },
    { .name = "pattern", .metavar = "FILE", .type = CLI_STRING, TO(pattern), SEEN(have_est_opt),
      .help = "antenna gain pattern angle_deg,gain_db [the built-in model]" },
    { .name = "method", .metavar = "M", .def = "weighted", .type = CLI_CHOICE,
      .choices = cli_method_names, TO(aoa.method), SEEN(have_est_opt),
      .help = "basic | cluster | weighted" },
    { .name = "strategy", .metavar = "S", .def = "blended", .type = CLI_CHOICE,
      .choices = cli_strategy_names, TO(strategy), SEEN(have_est_opt),
      .help = "optimistic | pragmatic | baseline | blended" },
    { .name = "format", .metavar = "F", .def = "csv", .type = CLI_CHOICE, .choices = fmt_choices,
      TO(jsonl), SEEN(have_format), .help = "csv | jsonl" },
    { .name = "save", .metavar = "FILE", .type = CLI_STRING, TO(save),
      .help = "also write the trace to FILE" },
    { .name = "help", .short_name = 'h', .type = CLI_HELP, .help = "this help" },
    { .name = "version", .short_name = 'V', .type = CLI_VERSION, .help = "version" },
    { .name = NULL }
};

static const cli_tool_t tool = { .prog = PROG, .opts = options, .help = help,
                                  .version = version, .help_col = 25, .operands = 1 };

static void help(void)
{
    size_t i;
    printf("Usage: %s [OPTIONS] DEVICE|FILE|-\n"
"Decode the radio MCU's framed serial stream (HDLC frames, link sequence numbers, the message set\n"
"of docs/firmware.md) and write an RSSI trace (traces/FORMAT.md, \"arrest-trace 1\"), one row per\n"
"RSSI record as it arrives; or, with --track, feed the records to the tracker and print per-sweep\n"
"estimates (the columns of arrest-replay). DEVICE is a serial terminal (configured raw, 8N1, no\n"
"flow control); FILE a capture or a pipe; - standard input.\n"
"\n", PROG);
    cli_opt_help(&tool, stdout);
    printf("\nSupported rates:");
    for (i = 0; i < sizeof(bauds) / sizeof(bauds[0]); i++) {
        printf(" %ld", bauds[i].baud);
    }
    printf("\n"
"Counters (stderr, key=value): bytes frames records rows crc framing noise duplicates replays\n"
"lost gaps skipped_steps malformed unknown late unplaced other acks clock_back id_jumps; with\n"
"--scan also timed untimed imprecise outside probes answers clock_err_max_ms (docs/record.md).\n"
"Exit status: 0 success (end of input, --duration, --max-frames), 1 runtime error (unreadable\n"
"device, read or write error), 2 usage error, 130 interrupted (SIGINT), 143 terminated\n"
"(SIGTERM).\n");
}

/* The checks that need every option. */
static void check_opts(const opts_t *o)
{
    if (o->step_log != NULL && o->scan_ms == 0) {
        usage_error("--step-log needs --scan");
    }
    if (o->scan_ms != 0 && o->no_ack) {
        usage_error("--scan sends to the radio: not with --no-ack");
    }
    if (o->track) {
        if (!(o->have_pref && (o->have_d0 || o->have_eta))) {
            usage_error("--track needs a calibration: --eta E --pref DBM, or --d0 M --pref DBM");
        }
        if (o->have_d0 && o->have_eta) {
            usage_error("--d0 and --eta exclude each other");
        }
        if (o->have_d0 && o->d0 <= ARREST_D_REF_M) {
            usage_error("--d0 %g must exceed the reference distance %g m (eq. (7))", o->d0,
                        ARREST_D_REF_M);
        }
        if (o->lqi && o->save == NULL) {
            usage_error("--lqi applies to the trace: with --track, give --save FILE");
        }
    } else {
        if (o->have_eta || o->have_pref || o->have_d0 || o->have_est_opt || o->have_format) {
            usage_error("--eta, --pref, --d0, --pattern, --method, --strategy and --format need "
                        "--track");
        }
        if (o->save != NULL) {
            usage_error("--save needs --track (without it the trace goes to --output)");
        }
    }
}

void rec_parse_opts(int argc, char **argv, opts_t *o)
{
    static const arrest_aoa_config_t aoa = ARREST_AOA_CONFIG_INIT;
    memset(o, 0, sizeof(*o));
    o->aoa = aoa; /* the library's settings; --method sets one of them */
    optind = cli_opt_parse(&tool, argc, argv, o, NULL, NULL);
    if (o->have_config) {
        o->config_op = config_choices[o->config];
    }
    take_positionals(o, argc, argv);
    check_opts(o);
}

