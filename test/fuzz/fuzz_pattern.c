/*
 * Fuzz target: the gain-pattern reader (cli/common/patternfile.c: angle_deg,gain_db files resampled onto
 * the sweep bins), then the fast and the reference AoA estimators with the pattern it built.
 *
 * Invariants: a loaded pattern is normalised (max exactly 0 dB, every gain finite and within
 * [-ARREST_PATTERN_FLOOR_DB, 0], not all equal), its integer tables match its gains; a refused file leaves a
 * message naming the file; both estimators either succeed with finite figures (angle in
 * [-180, 180), contrast and margin in [0, 1]) or fail with a documented code.
 */
#include <math.h>

#include "fuzz_common.h"
#include "patternfile.h"

#include "arrest/arrest.h"

static arrest_sweep_t sweeps[3];

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    arrest_pattern_t model;
    uint32_t k;
    (void)argc;
    (void)argv;
    fuzz_keep_stderr();
    arrest_pattern_model(&model);
    /* a full sweep of a Leader at 30 degrees, one with gaps, one nearly flat */
    for (k = 0; k < 3; k++) {
        arrest_sweep_init(&sweeps[k]);
    }
    for (k = 0; k < ARREST_SWEEP_BINS; k++) {
        arrest_real_t phi = arrest_sweep_bin_angle(k);
        double g = (double)arrest_pattern_gain(&model, ARREST_R(30.0) - phi);
        int16_t r = (int16_t)lrint(-50.0 + g);
        arrest_sweep_add_bin(&sweeps[0], (uint16_t)k, r);
        if ((k / 7) % 3 != 0) {
            arrest_sweep_add_bin(&sweeps[1], (uint16_t)k, r);
        }
        arrest_sweep_add_bin(&sweeps[2], (uint16_t)k, (int16_t)(k == 17 ? -60 : -61));
    }
    return 0;
}

static void check_aoa(arrest_err_t e, const arrest_aoa_result_t *r)
{
    if (e != ARREST_OK) {
        FUZZ_CHECK(e == ARREST_ERR_FLAT || e == ARREST_ERR_TOO_FEW || e == ARREST_ERR_EMPTY);
        return;
    }
    FUZZ_CHECK(arrest_isfinite(r->aoa_deg) && r->aoa_deg >= ARREST_R(-180.0) &&
               r->aoa_deg < ARREST_R(180.0));
    FUZZ_CHECK(arrest_isfinite(r->cost_min) && arrest_isfinite(r->cost_mean));
    /* B1 (fixed): the contrast of a flat cost curve fell a rounding error below 0 */
    FUZZ_CHECK(r->contrast >= ARREST_R(0.0) && r->contrast <= ARREST_R(1.0));
    FUZZ_CHECK(r->margin >= ARREST_R(0.0) && r->margin <= ARREST_R(1.0));
    FUZZ_CHECK(arrest_isfinite(r->blend) && arrest_isfinite(r->basic_deg) &&
               arrest_isfinite(r->cluster_deg));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static arrest_pattern_t p;
    static arrest_aoa_work_t work;
    char err[8192];
    const char *path = fuzz_file(data, size);
    arrest_real_t mx = ARREST_R(-1e9), mn = ARREST_R(1e9);
    uint32_t k;
    int64_t acc = 0;

    memset(&p, 0, sizeof(p));
    if (patternfile_load(path, &p, err, sizeof(err)) != 0) {
        FUZZ_CHECK(strncmp(err, path, strlen(path)) == 0);
        return 0;
    }
    FUZZ_CHECK(p.g2_prefix[0] == 0);
    for (k = 0; k < ARREST_SWEEP_BINS; k++) {
        arrest_real_t g = p.g_db[k];
        FUZZ_CHECK(arrest_isfinite(g));
        FUZZ_CHECK(g <= ARREST_R(0.0) && g >= ARREST_R(-ARREST_PATTERN_FLOOR_DB));
        FUZZ_CHECK((double)p.g_q[k] == (double)g * ARREST_PATTERN_Q);
        acc += (int64_t)p.g_q[k] * p.g_q[k];
        FUZZ_CHECK(p.g2_prefix[k + 1] == acc);
        mx = g > mx ? g : mx;
        mn = g < mn ? g : mn;
    }
    FUZZ_CHECK(mx == ARREST_R(0.0));
    FUZZ_CHECK(mn < ARREST_R(0.0)); /* a pattern without directivity is refused (ARREST_ERR_FLAT) */
    for (k = 0; k < 3; k++) {
        static const arrest_aoa_config_t cfgs[3] = {
            { ARREST_AOA_WEIGHTED, ARREST_METRIC_L2SQ, 0 },
            { ARREST_AOA_CLUSTER, ARREST_METRIC_L2SQ, 1 },
            { ARREST_AOA_BASIC, ARREST_METRIC_L1, 1 },
        };
        arrest_aoa_result_t fast, ref;
        arrest_err_t ef = arrest_aoa_estimate_ws(&sweeps[k], &p, &cfgs[k], &work, &fast);
        arrest_err_t er = arrest_aoa_estimate_ref(&sweeps[k], &p, &cfgs[k], &ref);
        check_aoa(ef, &fast);
        check_aoa(er, &ref);
        FUZZ_CHECK(ef == er);
    }
    return 0;
}
