/*
 * arrest-synth --spin (synth_spin.h). Model, per revolution r (docs/pattern.md):
 *   orientation phi(t) sweeps coverage degrees in rev-s seconds, CCW then CW back, alternately;
 *   beacons at times (j + u_j) rev-s / samples, u_j uniform in [-0.4, 0.4];
 *   the reported angle_deg is phi, the true orientation phi + N(0, yaw-noise);
 *   received amplitude a = 10^(g(beta - phi)/20) + sum_k 10^((rel_k + g(beta + th_k - phi))/20)
 *   e^(i psi_rk), psi_rk uniform, redrawn every revolution (people and the robot move);
 *   RSSI = round(level + L_r + 20 log10 |a| + N(0, sigma)), L_r ~ N(0, level-sigma), lost with
 *   probability loss or below the sensitivity, repeated with probability dup.
 * Synthetic: labelled so in the trace's first line, with every option to remake it.
 */
#include "synth_spin.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "arrest/arrest.h"
#include "cliopt.h"
#include "cliutil.h"
#include "synth_pattern.h"
#include "synth_rng.h"

#define PROG "arrest-synth --spin"
#define SPIN_PI 3.14159265358979323846
#define SPIN_MAX_RAYS 8

typedef struct {
    unsigned long long seed;
    long revs, samples;
    double coverage, rev_s, bearing, drift, sigma, level, level_sigma, loss, dup, yaw_noise, dist;
    int bearing_random, first_cw;
    const char *pattern, *rays, *output;
    double ray_db[SPIN_MAX_RAYS], ray_deg[SPIN_MAX_RAYS];
    int n_rays;
    int dump;
} spin_t;

static void help(void);

static void parse_rays(spin_t *s)
{
    const char *p = s->rays;
    s->n_rays = 0;
    if (strcmp(p, "none") == 0) {
        return;
    }
    for (;;) {
        char *e;
        if (s->n_rays == SPIN_MAX_RAYS) {
            cli_usage_error(PROG, "--rays %s: at most %d rays", s->rays, SPIN_MAX_RAYS);
        }
        s->ray_db[s->n_rays] = strtod(p, &e);
        if (e == p || *e != ':') {
            cli_usage_error(PROG, "--rays %s: expected REL_DB:ANGLE_DEG,...", s->rays);
        }
        p = e + 1;
        s->ray_deg[s->n_rays] = strtod(p, &e);
        if (e == p || (*e != ',' && *e != '\0') || !isfinite(s->ray_deg[s->n_rays]) ||
            s->ray_db[s->n_rays] < -100 || s->ray_db[s->n_rays] > 0) {
            cli_usage_error(PROG, "--rays %s: expected REL_DB:ANGLE_DEG,... (REL_DB in [-100, 0])",
                            s->rays);
        }
        s->n_rays++;
        if (*e == '\0') {
            break;
        }
        p = e + 1;
    }
}

/* a probability below 1 */
static void parse_prob(const char *prog, const cli_opt_t *opt, const char *arg, void *base)
{
    double v = cli_opt_real(prog, opt, arg);
    if (v >= 1.0) {
        cli_usage_error(prog, "--%s %s: a probability below 1", opt->name, arg);
    }
    memcpy((char *)base + opt->off, &v, sizeof(v));
}

/* a bearing in [-180, 180), or random */
static void parse_bearing(const char *prog, const cli_opt_t *opt, const char *arg, void *base)
{
    spin_t *s = base;
    s->bearing_random = strcmp(arg, "random") == 0;
    if (!s->bearing_random) {
        s->bearing = cli_opt_real(prog, opt, arg);
        if (s->bearing >= 180) {
            cli_usage_error(prog, "--bearing-deg %s: in [-180, 180) or random", arg);
        }
    }
}

static const char *const first_rev_names[] = { "ccw", "cw", NULL };

#define TO(f) CLI_TO(spin_t, f)
#define NONNEG(f) .type = CLI_REAL, TO(f), .hi = CLI_NO_MAX
#define PROB(f) .type = CLI_CALL, .call = parse_prob, TO(f), .hi = CLI_NO_MAX

static const cli_opt_t options[] = {
    { .name = "seed", .metavar = "N", .def = "1", .type = CLI_INT, TO(seed),
      .max = 2147483647L, .help = "random seed" },
    { .name = "revs", .metavar = "N", .def = "4", .type = CLI_INT, TO(revs), .min = 1,
      .max = 10000, .help = "revolutions" },
    { .name = "samples", .metavar = "N", .def = "75", .type = CLI_INT, TO(samples), .min = 1,
      .max = 100000, .help = "beacons per revolution before loss" },
    { .name = "coverage-deg", .metavar = "D", .def = "345", .type = CLI_REAL, TO(coverage),
      .lo = 30, .hi = 360, .help = "degrees turned per revolution, 30 .. 360" },
    { .name = "rev-s", .metavar = "S", .def = "1", .type = CLI_REAL, TO(rev_s), .lo_open = 1,
      .hi = CLI_NO_MAX, .help = "duration of a revolution, s" },
    { .name = "bearing-deg", .metavar = "B", .def = "random", .type = CLI_CALL,
      .call = parse_bearing, .lo = -180, .hi = CLI_NO_MAX,
      .help = "Leader bearing in R_F, or 'random'" },
    { .name = "drift-deg", .metavar = "D", .def = "0", NONNEG(drift),
      .help = "std of a random change of the bearing between revolutions" },
    { .name = "pattern", .metavar = "P", .def = "asym", .type = CLI_STRING, TO(pattern),
      .help = "asym (an asymmetric 18 dB front-to-back panel) | model |\n"
              "a pattern file angle_deg,gain_db" },
    { .name = "rays", .metavar = "LIST", .def = "-9:115,-13:-150", .type = CLI_STRING, TO(rays),
      .help = "multipath 'REL_DB:ANGLE_DEG,...' (offset from the Leader's bearing;\n"
              "phases redrawn every revolution) or 'none'" },
    { .name = "sigma-db", .metavar = "S", .def = "2", NONNEG(sigma),
      .help = "per-sample shadowing std, dB" },
    { .name = "level-dbm", .metavar = "L", .def = "-50", .type = CLI_REAL, TO(level), .lo = -120,
      .hi = CLI_NO_MAX, .help = "RSSI at boresight, dBm" },
    { .name = "level-sigma-db", .metavar = "S", .def = "1", NONNEG(level_sigma),
      .help = "per-revolution level change std, dB" },
    { .name = "loss", .metavar = "P", .def = "0.05", PROB(loss),
      .help = "beacon loss probability, in [0, 1)" },
    { .name = "dup", .metavar = "P", .def = "0.02", PROB(dup),
      .help = "probability that a row is written twice, in [0, 1)" },
    { .name = "yaw-noise-deg", .metavar = "S", .def = "1", NONNEG(yaw_noise),
      .help = "std of the true orientation about the reported one" },
    { .name = "dist-m", .metavar = "M", .def = "2", .type = CLI_REAL, TO(dist), .lo_open = 1,
      .hi = CLI_NO_MAX, .help = "TrackBot-Leader distance, m (true_d_m)" },
    { .name = "first-rev", .metavar = "ccw|cw", .def = "ccw", .type = CLI_CHOICE,
      .choices = first_rev_names, TO(first_cw), .help = "direction of the first revolution" },
    { .name = "output", .short_name = 'o', .metavar = "FILE", .type = CLI_STRING, TO(output),
      .help = "write to FILE [standard output]" },
    { .name = "dump-pattern", .type = CLI_FLAG, TO(dump),
      .help = "write the pattern in use (pattern file format) and exit" },
    { .name = "help", .short_name = 'h', .type = CLI_HELP, .help = "this help" },
    { .name = "version", .short_name = 'V', .type = CLI_VERSION, .help = "version" },
    { .name = NULL }
};

static void version(void)
{
    printf(PROG " (libarrest) %s\n", ARREST_VERSION);
}

static const cli_tool_t tool = { .prog = PROG, .opts = options, .help = help,
                                  .version = version, .help_col = 26 };

static void help(void)
{
    printf("Usage: arrest-synth --spin [OPTIONS]\n"
"Synthetic calibration spins (traces/FORMAT.md, docs/pattern.md): revolutions of the antenna\n"
"next to a Leader at a known bearing, alternating CCW/CW, for arrest-pattern.\n");
    cli_opt_help(&tool, stdout);
}

static void parse(int argc, char **argv, spin_t *s)
{
    memset(s, 0, sizeof(*s));
    cli_opt_parse(&tool, argc, argv, s, NULL, NULL);
    parse_rays(s);
}

/* The default asymmetric panel: a main lobe wider on its CCW side, two unequal side lobes and an
 * 18 dB back floor, in linear power, tabulated at 1 degree, rounded to 0.001 dB, maximum 0 dB. */
static int asym_pattern(synth_pattern_t *p)
{
    size_t i;
    double mx = -1e9;
    p->n = 361;
    p->angle_deg = malloc(p->n * sizeof(double));
    p->gain_db = malloc(p->n * sizeof(double));
    if (p->angle_deg == NULL || p->gain_db == NULL) {
        return -1;
    }
    for (i = 0; i < p->n; i++) {
        double x = -180.0 + (double)i;
        double sd = x < 0 ? 30.0 : 38.0;
        double pw = exp(-0.5 * (x / sd) * (x / sd)) +
                    pow(10.0, -1.1) * exp(-0.5 * ((x - 105.0) / 18.0) * ((x - 105.0) / 18.0)) +
                    pow(10.0, -1.5) * exp(-0.5 * ((x + 120.0) / 15.0) * ((x + 120.0) / 15.0)) +
                    pow(10.0, -1.8);
        p->angle_deg[i] = x;
        p->gain_db[i] = 10.0 * log10(pw);
        mx = p->gain_db[i] > mx ? p->gain_db[i] : mx;
    }
    for (i = 0; i < p->n; i++) {
        p->gain_db[i] = (double)llround((p->gain_db[i] - mx) * 1000.0) / 1000.0;
    }
    p->mean_db = 0;
    return 0;
}

static int load_pattern(const spin_t *s, synth_pattern_t *p)
{
    char err[600];
    memset(p, 0, sizeof(*p));
    if (strcmp(s->pattern, "asym") == 0) {
        return asym_pattern(p);
    }
    if (strcmp(s->pattern, "model") == 0) {
        return synth_pattern_model(p);
    }
    if (synth_pattern_load(p, s->pattern, err, sizeof(err)) != 0) {
        fprintf(stderr, "%s: %s\n", PROG, err);
        return -1;
    }
    return 0;
}

/* Received power of one beacon, dB relative to the level, the ray phases of its revolution. */
static double received_db(const spin_t *s, const synth_pattern_t *p, double beta, double phi,
                          const double *psi)
{
    double re = pow(10.0, synth_pattern_gain(p, beta - phi) / 20.0);
    double im = 0;
    int k;
    for (k = 0; k < s->n_rays; k++) {
        double gk = synth_pattern_gain(p, beta + s->ray_deg[k] - phi);
        double a = pow(10.0, (s->ray_db[k] + gk) / 20.0);
        re += a * cos(psi[k]);
        im += a * sin(psi[k]);
    }
    return 10.0 * log10(re * re + im * im + 1e-30);
}

static void echo(FILE *f, const spin_t *s)
{
    fprintf(f, "# arrest-trace 1 synthetic generator=\"arrest-synth --spin --seed %llu --revs %ld "
               "--samples %ld --coverage-deg %g --rev-s %g --bearing-deg ", s->seed, s->revs,
            s->samples, s->coverage, s->rev_s);
    if (s->bearing_random) {
        fprintf(f, "random");
    } else {
        fprintf(f, "%g", s->bearing);
    }
    fprintf(f, " --drift-deg %g --pattern %s --rays %s --sigma-db %g --level-dbm %g "
               "--level-sigma-db %g --loss %g --dup %g --yaw-noise-deg %g --dist-m %g "
               "--first-rev %s\"\n", s->drift, s->pattern, s->rays, s->sigma, s->level,
            s->level_sigma, s->loss, s->dup, s->yaw_noise, s->dist, s->first_cw ? "cw" : "ccw");
    fprintf(f, "# calibration spin: TrackBot and Leader standing still, the antenna turning; "
               "synthetic, not a measurement\n");
    fprintf(f, "t_s,sweep,angle_deg,rssi_dbm,v_f_mps,turn_deg,obstacle,true_d_m,true_aoa_deg,"
               "true_v_l_mps\n");
}

static int write_spins(FILE *f, const spin_t *s, const synth_pattern_t *p)
{
    synth_rng_t geo, noise, lossr, phase;
    double psi[SPIN_MAX_RAYS];
    double beta;
    double start;
    long r;
    synth_rng_seed(&geo, s->seed, 1);
    synth_rng_seed(&noise, s->seed, 2);
    synth_rng_seed(&lossr, s->seed, 3);
    synth_rng_seed(&phase, s->seed, 4);
    beta = s->bearing_random ? -180.0 + 360.0 * synth_rng_uniform(&geo) : s->bearing;
    start = -180.0 + 360.0 * synth_rng_uniform(&geo);
    echo(f, s);
    for (r = 0; r < s->revs; r++) {
        int cw = (int)((r + s->first_cw) % 2);
        double lv = s->level + s->level_sigma * synth_rng_normal(&geo);
        long j;
        int k;
        if (r > 0 && s->drift > 0) {
            beta = synth_wrap_deg(beta + s->drift * synth_rng_normal(&geo));
        }
        for (k = 0; k < s->n_rays; k++) {
            psi[k] = 2.0 * SPIN_PI * synth_rng_uniform(&phase);
        }
        for (j = 0; j < s->samples; j++) {
            double u = ((double)j + 0.5 + 0.8 * (synth_rng_uniform(&geo) - 0.5)) /
                       (double)s->samples;
            double turned = s->coverage * u;
            /* CCW revolutions turn from start up, CW ones back down to it */
            double phi = synth_wrap_deg(start + (cw ? s->coverage - turned : turned));
            double truephi;
            double y;
            long rssi;
            int copies;
            /* reported to 0.01 degree, and in [-180, 180) once rounded */
            phi = synth_wrap_deg(round(100.0 * phi) / 100.0);
            truephi = phi + s->yaw_noise * synth_rng_normal(&geo);
            y = lv + received_db(s, p, beta, truephi, psi) + s->sigma * synth_rng_normal(&noise);
            rssi = lround(y);
            copies = synth_rng_uniform(&lossr) < s->dup ? 2 : 1;
            if (synth_rng_uniform(&lossr) < s->loss || rssi < -97 || rssi > -10) {
                continue;
            }
            while (copies-- > 0) {
                fprintf(f, "%.4f,%ld,%.2f,%ld,0.000,0.00,0,%.3f,%.2f,0.000\n",
                        ((double)r + u) * s->rev_s, r, phi, rssi, s->dist,
                        synth_wrap_deg(beta) + 0.0);
            }
        }
    }
    return ferror(f) ? -1 : 0;
}

int synth_spin_main(int argc, char **argv)
{
    spin_t s;
    synth_pattern_t p;
    FILE *f = stdout;
    int rc;
    parse(argc, argv, &s);
    if (load_pattern(&s, &p) != 0) {
        return 1;
    }
    if (s.output != NULL && (f = fopen(s.output, "w")) == NULL) {
        perror(s.output);
        synth_pattern_free(&p);
        return 1;
    }
    rc = s.dump ? synth_pattern_write(&p, f) : write_spins(f, &s, &p);
    if (fflush(f) != 0 || ferror(f)) {
        rc = -1;
    }
    if (f != stdout && fclose(f) != 0) {
        rc = -1;
    }
    synth_pattern_free(&p);
    if (rc != 0) {
        fprintf(stderr, "%s: write error\n", PROG);
        return 1;
    }
    return 0;
}
