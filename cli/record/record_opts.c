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


static void help(void)
{
    size_t i;
    printf("Usage: %s [OPTIONS] DEVICE|FILE|-\n"
"Decode the radio MCU's framed serial stream (HDLC frames, link sequence numbers, the message set\n"
"of docs/firmware.md) and write an RSSI trace (traces/FORMAT.md, \"arrest-trace 1\"), one row per\n"
"RSSI record as it arrives; or, with --track, feed the records to the tracker and print per-sweep\n"
"estimates (the columns of arrest-replay). DEVICE is a serial terminal (configured raw, 8N1, no\n"
"flow control); FILE a capture or a pipe; - standard input.\n"
"\n"
"Input:\n"
"  -b, --baud RATE        line speed of a terminal (default %ld)\n"
"      --no-ack           do not acknowledge frames on a terminal (listening on a tapped line);\n"
"                         files and pipes are never acknowledged\n"
"      --duration S       stop after S seconds (wall clock)\n"
"  -n, --max-frames N     stop after N good frames\n"
"Output:\n"
"  -o, --output FILE      write to FILE instead of standard output\n"
"      --lqi              add an lqi column to the trace (readers ignore unknown columns)\n"
"      --stats-interval S counters on stderr every S seconds (default 60; 0: only the total)\n"
"  -q, --quiet            no periodic counters, no summary (errors are still reported)\n"
"Reception-time binning (a terminal, acknowledged):\n"
"      --scan MS          take the controller's place for the scan: revolutions of MS ms\n"
"                         (200..60000; 2000 on the prototype) with SWEEP_START / SWEEP_STOP,\n"
"                         TIME_REQ every 100 ms, and every record at the antenna step of its\n"
"                         reception time (the radio's clock, estimated over the link)\n"
"      --step-log FILE    with --scan: one line per antenna step (t_ms sweep bin, CLOCK_MONOTONIC\n"
"                         ms) to FILE or a FIFO read by a stepper driver\n"
"Stored configuration of the MCU on the line (instead of a trace; a terminal):\n"
"      --config get KEY   print KEY=VALUE and the record's generation\n"
"      --config set KEY=VALUE   set and save it (in force from the MCU's next start); refused\n"
"                         when out of range, here or by the MCU (keys: docs/firmware.md,\n"
"                         \"Stored configuration\"); strategy also by name\n"
"Live tracking (instead of a trace):\n"
"      --track            per-sweep estimates on the output, as arrest-replay prints them\n"
"      --eta E --pref DBM   the channel (path-loss exponent, sweep-average power at 1 m), or\n"
"      --d0 M --pref DBM    initial distance: eta from the first sweep by eq. (7)\n"
"      --pattern FILE     antenna gain pattern angle_deg,gain_db (default: the built-in model)\n"
"      --method M         basic | cluster | weighted (default weighted)\n"
"      --strategy S       optimistic | pragmatic | baseline | blended (default blended)\n"
"      --format F         csv (default) | jsonl\n"
"      --save FILE        also write the trace to FILE\n"
"  -h, --help             this help;  -V, --version  version\n"
"\n"
"Supported rates:",
           PROG, DEFAULT_BAUD);
    for (i = 0; i < sizeof(bauds) / sizeof(bauds[0]); i++) {
        printf(" %ld", bauds[i].baud);
    }
    printf("\n"
"Counters (stderr, key=value): bytes frames records rows crc framing noise duplicates replays\n"
"lost gaps skipped_steps malformed unknown late unplaced other acks clock_back id_jumps; with\n"
"--scan also timed untimed outside probes answers clock_err_max_ms (docs/record.md).\n"
"Exit status: 0 success (end of input, --duration, --max-frames), 1 runtime error (unreadable\n"
"device, read or write error), 2 usage error, 130 interrupted (SIGINT), 143 terminated\n"
"(SIGTERM).\n");
    exit(0);
}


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

void rec_parse_opts(int argc, char **argv, opts_t *o)
{
    enum { O_NOACK = 256, O_DURATION, O_STATS, O_LQI, O_TRACK, O_ETA, O_PREF, O_D0, O_PATTERN,
           O_METHOD, O_STRATEGY, O_FORMAT, O_SAVE, O_SCAN, O_STEPLOG, O_CONFIG };
    static const struct option lo[] = {
        { "baud", required_argument, NULL, 'b' },
        { "no-ack", no_argument, NULL, O_NOACK },
        { "duration", required_argument, NULL, O_DURATION },
        { "max-frames", required_argument, NULL, 'n' },
        { "output", required_argument, NULL, 'o' },
        { "lqi", no_argument, NULL, O_LQI },
        { "stats-interval", required_argument, NULL, O_STATS },
        { "quiet", no_argument, NULL, 'q' },
        { "track", no_argument, NULL, O_TRACK },
        { "eta", required_argument, NULL, O_ETA },
        { "pref", required_argument, NULL, O_PREF },
        { "d0", required_argument, NULL, O_D0 },
        { "pattern", required_argument, NULL, O_PATTERN },
        { "method", required_argument, NULL, O_METHOD },
        { "strategy", required_argument, NULL, O_STRATEGY },
        { "format", required_argument, NULL, O_FORMAT },
        { "save", required_argument, NULL, O_SAVE },
        { "scan", required_argument, NULL, O_SCAN },
        { "step-log", required_argument, NULL, O_STEPLOG },
        { "config", required_argument, NULL, O_CONFIG },
        { "help", no_argument, NULL, 'h' },
        { "version", no_argument, NULL, 'V' },
        { NULL, 0, NULL, 0 }
    };
    static const arrest_aoa_config_t aoa = ARREST_AOA_CONFIG_INIT;
    int have_format = 0, have_est_opt = 0;
    long v;
    int c;
    memset(o, 0, sizeof(*o));
    o->baud = DEFAULT_BAUD;
    o->stats_interval = 60.0;
    o->aoa = aoa;
    o->strategy = ARREST_STRATEGY_BLENDED;
    opterr = 0;
    while ((c = getopt_long(argc, argv, ":b:n:o:qhV", lo, NULL)) != -1) {
        switch (c) {
        case 'h':
            help();
            break;
        case 'V':
            printf("%s (libarrest) %s, %s arrest_real_t, %d bins, protocol version %u\n", PROG,
                   ARREST_VERSION, ARREST_REAL_IS_DOUBLE ? "double" : "float", ARREST_SWEEP_BINS,
                   (unsigned)ARREST_PROTO_VERSION);
            printf("trace format: arrest-trace 1\n");
            exit(0);
        case 'b':
            v = cli_int_opt(PROG, "baud", optarg, 1, 100000000L);
            if (rec_find_baud(v) == NULL) {
                usage_error("--baud: %ld is not a supported rate (see --help)", v);
            }
            o->baud = v;
            o->have_baud = 1;
            break;
        case O_NOACK: o->no_ack = 1; break;
        case O_DURATION:
            o->duration = cli_real_opt(PROG, "duration", optarg, 0.0, 1, CLI_NO_MAX);
            o->have_duration = 1;
            break;
        case 'n':
            o->max_frames = (unsigned long)cli_int_opt(PROG, "max-frames", optarg, 1, 2000000000L);
            break;
        case 'o': o->output = optarg; break;
        case O_LQI: o->lqi = 1; break;
        case O_STATS:
            o->stats_interval = cli_real_opt(PROG, "stats-interval", optarg, 0.0, 0, CLI_NO_MAX);
            break;
        case 'q': o->quiet = 1; break;
        case O_TRACK: o->track = 1; break;
        case O_ETA:
            o->eta = cli_real_opt(PROG, "eta", optarg, 0.0, 1, CLI_NO_MAX);
            o->have_eta = 1;
            break;
        case O_PREF:
            o->pref = cli_real_opt(PROG, "pref", optarg, -1e9, 0, CLI_NO_MAX);
            o->have_pref = 1;
            break;
        case O_D0:
            o->d0 = cli_real_opt(PROG, "d0", optarg, 0.0, 1, CLI_NO_MAX);
            o->have_d0 = 1;
            break;
        case O_PATTERN: o->pattern = optarg; have_est_opt = 1; break;
        case O_METHOD:
            have_est_opt = 1;
            o->aoa.method = cli_parse_method(PROG, optarg);
            break;
        case O_STRATEGY:
            have_est_opt = 1;
            o->strategy = cli_parse_strategy(PROG, optarg);
            break;
        case O_FORMAT:
            have_format = 1;
            o->jsonl = cli_choice(PROG, "format", optarg, fmt_choices);
            break;
        case O_SAVE: o->save = optarg; break;
        case O_SCAN: o->scan_ms = cli_int_opt(PROG, "scan", optarg, 200, 60000L); break;
        case O_STEPLOG: o->step_log = optarg; break;
        case O_CONFIG:
            o->config_op = config_choices[cli_choice(PROG, "config", optarg, config_choices)];
            break;
        case ':':
            if (optopt != 0) {
                usage_error("option '-%c' needs an argument", optopt);
            }
            usage_error("option '%s' needs an argument", argv[optind - 1]);
        case '?':
        default:
            if (optopt != 0) {
                usage_error("unknown option '-%c'", optopt);
            }
            usage_error("unknown option '%s'", argv[optind - 1]);
        }
    }
    take_positionals(o, argc, argv);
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
        if (o->have_eta || o->have_pref || o->have_d0 || have_est_opt || have_format) {
            usage_error("--eta, --pref, --d0, --pattern, --method, --strategy and --format need "
                        "--track");
        }
        if (o->save != NULL) {
            usage_error("--save needs --track (without it the trace goes to --output)");
        }
    }
}

