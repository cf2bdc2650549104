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

#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

static void help(void)
{
    printf("Usage: arrest-synth --spin [OPTIONS]\n"
"Synthetic calibration spins (traces/FORMAT.md, docs/pattern.md): revolutions of the antenna\n"
"next to a Leader at a known bearing, alternating CCW/CW, for arrest-pattern.\n"
"  --seed N             random seed (default 1)\n"
"  --revs N             revolutions (default 4)\n"
"  --samples N          beacons per revolution before loss (default 75)\n"
"  --coverage-deg D     degrees turned per revolution, 30 .. 360 (default 345)\n"
"  --rev-s S            duration of a revolution, s (default 1)\n"
"  --bearing-deg B      Leader bearing in R_F, or 'random' (default random)\n"
"  --drift-deg D        std of a random change of the bearing between revolutions (default 0)\n"
"  --pattern P          asym (default: an asymmetric 18 dB front-to-back panel) | model |\n"
"                       a pattern file angle_deg,gain_db\n"
"  --rays LIST          multipath 'REL_DB:ANGLE_DEG,...' (offset from the Leader's bearing;\n"
"                       phases redrawn every revolution) or 'none' (default -9:115,-13:-150)\n"
"  --sigma-db S         per-sample shadowing std, dB (default 2)\n"
"  --level-dbm L        RSSI at boresight, dBm (default -50)\n"
"  --level-sigma-db S   per-revolution level change std, dB (default 1)\n"
"  --loss P             beacon loss probability (default 0.05)\n"
"  --dup P              probability that a row is written twice (default 0.02)\n"
"  --yaw-noise-deg S    std of the true orientation about the reported one (default 1)\n"
"  --dist-m M           TrackBot-Leader distance, m (true_d_m; default 2)\n"
"  --first-rev ccw|cw   direction of the first revolution (default ccw)\n"
"  -o, --output FILE    write to FILE (default standard output)\n"
"  --dump-pattern       write the pattern in use (pattern file format) and exit\n");
    exit(0);
}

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

static long int_opt(const char *name, const char *arg, long lo, long hi)
{
    double v = cli_real_opt(PROG, name, arg, (double)lo, 0, CLI_NO_MAX);
    if (v != floor(v) || v > (double)hi) {
        cli_usage_error(PROG, "--%s %s: an integer in [%ld, %ld]", name, arg, lo, hi);
    }
    return (long)v;
}

static double prob_opt(const char *name, const char *arg)
{
    double v = cli_real_opt(PROG, name, arg, 0.0, 0, CLI_NO_MAX);
    if (v >= 1.0) {
        cli_usage_error(PROG, "--%s %s: a probability below 1", name, arg);
    }
    return v;
}

static void parse(int argc, char **argv, spin_t *s)
{
    enum { O_SEED = 256, O_REVS, O_SAMPLES, O_COV, O_REVS_S, O_BEARING, O_DRIFT, O_PATTERN,
           O_RAYS, O_SIGMA, O_LEVEL, O_LSIGMA, O_LOSS, O_DUP, O_YAW, O_DIST, O_FIRST, O_DUMP };
    static const struct option lo[] = {
        { "seed", 1, NULL, O_SEED }, { "revs", 1, NULL, O_REVS }, { "samples", 1, NULL, O_SAMPLES },
        { "coverage-deg", 1, NULL, O_COV }, { "rev-s", 1, NULL, O_REVS_S },
        { "bearing-deg", 1, NULL, O_BEARING }, { "drift-deg", 1, NULL, O_DRIFT },
        { "pattern", 1, NULL, O_PATTERN }, { "rays", 1, NULL, O_RAYS },
        { "sigma-db", 1, NULL, O_SIGMA },
        { "level-dbm", 1, NULL, O_LEVEL }, { "level-sigma-db", 1, NULL, O_LSIGMA },
        { "loss", 1, NULL, O_LOSS }, { "dup", 1, NULL, O_DUP }, { "yaw-noise-deg", 1, NULL, O_YAW },
        { "dist-m", 1, NULL, O_DIST }, { "first-rev", 1, NULL, O_FIRST },
        { "dump-pattern", 0, NULL, O_DUMP }, { "output", 1, NULL, 'o' }, { "help", 0, NULL, 'h' },
        { NULL, 0, NULL, 0 }
    };
    int c;
    memset(s, 0, sizeof(*s));
    s->seed = 1;
    s->revs = 4;
    s->samples = 75;
    s->coverage = 345;
    s->rev_s = 1;
    s->bearing_random = 1;
    s->sigma = 2;
    s->level = -50;
    s->level_sigma = 1;
    s->loss = 0.05;
    s->dup = 0.02;
    s->yaw_noise = 1;
    s->dist = 2;
    s->pattern = "asym";
    s->rays = "-9:115,-13:-150";
    while ((c = getopt_long(argc, argv, "o:h", lo, NULL)) != -1) {
        switch (c) {
        case O_SEED: s->seed = (unsigned long long)int_opt("seed", optarg, 0, 2147483647L); break;
        case O_REVS: s->revs = int_opt("revs", optarg, 1, 10000); break;
        case O_SAMPLES: s->samples = int_opt("samples", optarg, 1, 100000); break;
        case O_COV:
            s->coverage = cli_real_opt(PROG, "coverage-deg", optarg, 30, 0, CLI_NO_MAX);
            if (s->coverage > 360) {
                cli_usage_error(PROG, "--coverage-deg %s: at most 360", optarg);
            }
            break;
        case O_REVS_S: s->rev_s = cli_real_opt(PROG, "rev-s", optarg, 0, 1, CLI_NO_MAX); break;
        case O_BEARING:
            s->bearing_random = strcmp(optarg, "random") == 0;
            if (!s->bearing_random) {
                s->bearing = cli_real_opt(PROG, "bearing-deg", optarg, -180, 0, CLI_NO_MAX);
                if (s->bearing >= 180) {
                    cli_usage_error(PROG, "--bearing-deg %s: in [-180, 180) or random", optarg);
                }
            }
            break;
        case O_DRIFT: s->drift = cli_real_opt(PROG, "drift-deg", optarg, 0, 0, CLI_NO_MAX); break;
        case O_PATTERN: s->pattern = optarg; break;
        case O_RAYS: s->rays = optarg; break;
        case O_SIGMA: s->sigma = cli_real_opt(PROG, "sigma-db", optarg, 0, 0, CLI_NO_MAX); break;
        case O_LEVEL:
            s->level = cli_real_opt(PROG, "level-dbm", optarg, -120, 0, CLI_NO_MAX);
            break;
        case O_LSIGMA:
            s->level_sigma = cli_real_opt(PROG, "level-sigma-db", optarg, 0, 0, CLI_NO_MAX);
            break;
        case O_LOSS: s->loss = prob_opt("loss", optarg); break;
        case O_DUP: s->dup = prob_opt("dup", optarg); break;
        case O_YAW:
            s->yaw_noise = cli_real_opt(PROG, "yaw-noise-deg", optarg, 0, 0, CLI_NO_MAX);
            break;
        case O_DIST: s->dist = cli_real_opt(PROG, "dist-m", optarg, 0, 1, CLI_NO_MAX); break;
        case O_FIRST:
            if (strcmp(optarg, "ccw") != 0 && strcmp(optarg, "cw") != 0) {
                cli_usage_error(PROG, "--first-rev %s: ccw or cw", optarg);
            }
            s->first_cw = strcmp(optarg, "cw") == 0;
            break;
        case O_DUMP: s->dump = 1; break;
        case 'o': s->output = optarg; break;
        case 'h': help(); break;
        default: cli_usage_error(PROG, "unknown option");
        }
    }
    if (optind != argc) {
        cli_usage_error(PROG, "unexpected argument '%s'", argv[optind]);
    }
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
