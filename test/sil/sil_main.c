/*
 * arrest-sil: the controller's application logic in the loop with a simulated radio MCU and the
 * emulator's world (docs/firmware.md, "Software in the loop").
 *
 *   arrest-sil [--seed N] [--runs R] [--periods P] [--vl-max V] [--vf-max V] [--env NAME]
 *              [--cal-error F] [--min-p P] [--log] [--fault NAME]
 *
 * Without --fault: R runs of P decision periods (seeds N .. N+R-1), one summary line per run and
 * a pooled line: P(d <= 5 m) over the decisions, the distance's mean, P90 and maximum, the
 * samples per sweep; exit 1 when the pooled P(d <= 5 m) is below --min-p (default 0).
 * With --fault: one of the fault tests (sil_faults.c), exit 1 when it fails.
 * Exit 2: usage.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sil_faults.h"
#include "sil_rig.h"

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a;
    double y = *(const double *)b;
    return (x > y) - (x < y);
}

static void usage(void)
{
    fprintf(stderr, "usage: arrest-sil [--seed N] [--runs R] [--periods P] [--vl-max V] "
                    "[--vf-max V] [--env NAME] [--cal-error F] [--min-p P] [--log] "
                    "[--fault NAME]\n");
    exit(2);
}

static double num(const char *opt, const char *arg, double lo, double hi)
{
    char *end;
    double v;
    if (arg == NULL) {
        fprintf(stderr, "arrest-sil: %s needs a value\n", opt);
        usage();
    }
    v = strtod(arg, &end);
    if (*end != '\0' || end == arg || !(v >= lo && v <= hi)) {
        fprintf(stderr, "arrest-sil: %s: '%s' is not a number within [%g, %g]\n", opt, arg, lo,
                hi);
        usage();
    }
    return v;
}

typedef struct {
    sil_params_t p;
    uint64_t seed;
    long runs;
    long periods;
    double min_p;
    int log;
    const char *fault;
} opts_t;

static void parse(int argc, char **argv, opts_t *o)
{
    int i;
    memset(o, 0, sizeof(*o));
    o->p.vl_max_mps = 1.0;
    o->p.vf_max_mps = 1.8;
    o->p.watchdog_ms = 500u;
    o->p.env = "open";
    o->p.scan_ms = 600u;
    o->p.rotate_ms = 300u;
    o->p.translate_ms = 1000u;
    o->seed = 1;
    o->runs = 1;
    o->periods = 300;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--log") == 0) {
            o->log = 1;
            continue;
        }
        if (strcmp(a, "--seed") == 0) {
            o->seed = (uint64_t)num(a, v, 0, 1e9);
        } else if (strcmp(a, "--runs") == 0) {
            o->runs = (long)num(a, v, 1, 1000);
        } else if (strcmp(a, "--periods") == 0) {
            o->periods = (long)num(a, v, 1, 4000);
        } else if (strcmp(a, "--vl-max") == 0) {
            o->p.vl_max_mps = num(a, v, 0.01, 10);
        } else if (strcmp(a, "--vf-max") == 0) {
            o->p.vf_max_mps = num(a, v, 0.01, 10);
        } else if (strcmp(a, "--cal-error") == 0) {
            o->p.cal_error = num(a, v, -0.5, 0.5);
        } else if (strcmp(a, "--scan-ms") == 0) {
            o->p.scan_ms = (uint32_t)num(a, v, 500, 10000);
        } else if (strcmp(a, "--rotate-ms") == 0) {
            o->p.rotate_ms = (uint32_t)num(a, v, 200, 10000);
        } else if (strcmp(a, "--translate-ms") == 0) {
            o->p.translate_ms = (uint32_t)num(a, v, 200, 10000);
        } else if (strcmp(a, "--min-p") == 0) {
            o->min_p = num(a, v, 0, 1);
        } else if (strcmp(a, "--env") == 0 && v != NULL) {
            o->p.env = v;
        } else if (strcmp(a, "--fault") == 0 && v != NULL) {
            o->fault = v;
        } else {
            fprintf(stderr, "arrest-sil: unknown option or missing value: %s\n", a);
            usage();
        }
        i++;
    }
}

/* One run's figures; the true distances are appended to pool. */
static int run_one(const opts_t *o, uint64_t seed, sil_rig_t *g, double *pool, long *n_pool)
{
    emu_setup_t leader;
    synth_config_t chan;
    synth_pattern_t spat;
    sil_stats_t *s = &g->st;
    double sorted[4096];
    uint32_t n;
    memset(&leader, 0, sizeof(leader));
    leader.init_dist_m = 3.0;
    leader.leader_speed_min_frac = 0.5;
    leader.leader_turn_prob = 0.3;
    leader.leader_max_turn_deg = 90.0;
    leader.leader_reverse_prob = 0.05;
    if (synth_pattern_model(&spat) != 0) {
        return -1;
    }
    g->log = o->log ? stderr : NULL;
    simflash_erase(&g->flash); /* erased: the build's settings */
    if (sil_rig_init(g, &o->p, seed, &leader, &chan, &spat) != 0) {
        synth_pattern_free(&spat);
        return -1;
    }
    sil_rig_run(g, (uint32_t)o->periods, (uint32_t)o->periods * 10000u);
    synth_pattern_free(&spat);
    n = s->decisions < 4096u ? s->decisions : 4096u;
    if (n == 0u) {
        fprintf(stderr, "arrest-sil: seed %llu: no decision made\n", (unsigned long long)seed);
        return -1;
    }
    memcpy(sorted, s->dist, n * sizeof(double));
    memcpy(pool + *n_pool, s->dist, n * sizeof(double));
    *n_pool += (long)n;
    qsort(sorted, n, sizeof(double), cmp_double);
    printf("{\"seed\": %llu, \"decisions\": %u, \"p_within_5m\": %.4f, \"d_mean_m\": %.3f, "
           "\"d_p90_m\": %.3f, \"d_max_m\": %.3f, \"p_within_5m_time\": %.4f, "
           "\"samples_per_sweep\": %.1f, \"records\": %u, \"radio_queue_drops\": %u, "
           "\"link_drops\": %u, \"skipped_bins\": %u, \"wdt_resets\": %u, \"odometer_m\": %.1f}\n",
           (unsigned long long)seed, (unsigned)s->decisions, (double)s->within / s->decisions,
           s->d_sum / s->decisions, sorted[(n * 9u) / 10u], s->d_max,
           (double)s->samples_within / (double)(s->samples ? s->samples : 1u),
           (double)s->valid_sum / s->decisions, (unsigned)g->ctl.records_in,
           (unsigned)g->radio.queue_drops, (unsigned)g->ctl.link_drops,
           (unsigned)g->ctl.cycle.scan.skipped, (unsigned)s->wdt_resets, g->world.odo_m);
    return 0;
}

static int nominal(const opts_t *o)
{
    sil_rig_t *g = calloc(1, sizeof(*g));
    double *pool = calloc((size_t)o->runs * 4096u, sizeof(double));
    long n_pool = 0;
    long r;
    long within = 0;
    double sum = 0.0;
    if (g == NULL || pool == NULL) {
        fprintf(stderr, "arrest-sil: out of memory\n");
        return 1;
    }
    for (r = 0; r < o->runs; r++) {
        if (run_one(o, o->seed + (uint64_t)r, g, pool, &n_pool) != 0) {
            return 1;
        }
    }
    qsort(pool, (size_t)n_pool, sizeof(double), cmp_double);
    for (r = 0; r < n_pool; r++) {
        within += pool[r] <= 5.0;
        sum += pool[r];
    }
    printf("{\"pooled\": true, \"runs\": %ld, \"seeds\": \"%llu-%llu\", \"v_l_max_mps\": %g, "
           "\"env\": \"%s\", \"decisions\": %ld, \"p_within_5m\": %.4f, \"d_mean_m\": %.3f, "
           "\"d_p50_m\": %.3f, \"d_p90_m\": %.3f, \"d_p99_m\": %.3f, \"d_max_m\": %.3f}\n",
           o->runs, (unsigned long long)o->seed, (unsigned long long)(o->seed + o->runs - 1),
           o->p.vl_max_mps, o->p.env, n_pool, (double)within / n_pool, sum / n_pool,
           pool[n_pool / 2], pool[(n_pool * 9) / 10], pool[(n_pool * 99) / 100],
           pool[n_pool - 1]);
    free(g);
    free(pool);
    if ((double)within / n_pool < o->min_p) {
        fprintf(stderr, "arrest-sil: P(d <= 5 m) %.4f below %.4f\n", (double)within / n_pool,
                o->min_p);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    opts_t o;
    parse(argc, argv, &o);
    if (o.fault != NULL) {
        return sil_fault_run(o.fault, &o.p, o.seed, o.log);
    }
    return nominal(&o);
}
