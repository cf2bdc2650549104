/*
 * Fuzz target: arrest-replay's calibration loader, load_calibration() of cli/replay/replay.c (static
 * there: this file includes replay.c with its main renamed, so the function under test is the
 * shipped one, unedited). Trace reader -> per-sweep mean power and true_d_m -> pairwise eta
 * (arrest_eta_pairwise, Section VII-A).
 *
 * Invariants: the loader returns 0 or -1; on success eta is finite and > 0, P_ref finite, at
 * least one pair and two sweeps were used, and a tracker accepts the resulting channel (what
 * arrest-replay does next: a refusal there would be reported as a usage error, exit 2, for what
 * is a data problem).
 *
 * The publishing back ends are not linked: the stubs below stand in for cli/publish/publish.c, which
 * load_calibration() never calls.
 */
#define main replay_main
#include "../../cli/replay/replay.c"
#undef main

#include "fuzz_common.h"

void publish_opts_init(publish_opts_t *po, int listener)
{
    (void)listener;
    memset(po, 0, sizeof(*po));
}

int publish_opt(publish_opts_t *po, int code, const char *arg, char *why, size_t n)
{
    (void)po;
    (void)code;
    (void)arg;
    (void)why;
    (void)n;
    return 1;
}

int publish_opts_check(const publish_opts_t *po, char *why, size_t n)
{
    (void)po;
    (void)why;
    (void)n;
    return 0;
}

void publish_help(FILE *fp)
{
    (void)fp;
}

int publish_open(publisher_t *p, const publish_opts_t *po, int32_t method, int32_t strategy,
                 const char *prog)
{
    (void)p;
    (void)po;
    (void)method;
    (void)strategy;
    (void)prog;
    return 0;
}

void publish_row(publisher_t *p, const replay_row_t *row, const arrest_sweep_t *sw,
                 double t_first_s, double v_f_mps, double turn_deg, int obstacle)
{
    (void)p;
    (void)row;
    (void)sw;
    (void)t_first_s;
    (void)v_f_mps;
    (void)turn_deg;
    (void)obstacle;
}

int publish_close(publisher_t *p)
{
    (void)p;
    return 0;
}

static arrest_pattern_t fuzz_pattern;

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_keep_stderr();
    arrest_pattern_model(&fuzz_pattern);
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static arrest_tracker_t trk;
    arrest_tracker_config_t cfg;
    const char *path = fuzz_file(data, size);
    double eta = -1.0, pref = 0.0;
    int pairs = -1, nsweeps = -1;
    int rc = load_calibration(path, &eta, &pref, &pairs, &nsweeps);
    FUZZ_CHECK(rc == 0 || rc == -1);
    if (rc != 0) {
        return 0;
    }
    FUZZ_CHECK(isfinite(eta) && eta > 0.0 && isfinite(pref));
    FUZZ_CHECK(pairs >= 1 && nsweeps >= 2 && nsweeps <= CALIB_MAX_SWEEPS);
    FUZZ_CHECK(arrest_tracker_config_default(&cfg, ARREST_STRATEGY_PRAGMATIC) == ARREST_OK);
    cfg.pathloss.p_ref_dbm = (arrest_real_t)pref;
    cfg.pathloss.eta = (arrest_real_t)eta;
    cfg.pathloss.d_ref_m = ARREST_R(ARREST_D_REF_M);
    FUZZ_CHECK(arrest_tracker_init(&trk, &cfg, &fuzz_pattern) == ARREST_OK);
    return 0;
}
