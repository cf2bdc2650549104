/* The radio MCU's clock seen from the controller (arrest/clock.h): the offset bounds always hold
 * the true offset, whatever the round trips did (long, asymmetric, retransmitted, duplicated),
 * they tighten with good probes, a clock jump restarts the estimate, the drift estimate holds
 * the true drift within its bound, and a radio reading converts to the controller instant within
 * the stated error.
 *
 * Model: true time tau in microseconds; controller clock C = floor(tau / 1000) ms; radio clock
 * R = floor(theta0 + (1 + rho) tau / 1000) ms, rho the radio's relative drift. */
#include "testutil.h"

#include "arrest/clock.h"

typedef struct {
    double theta0_ms; /* radio - controller at tau = 0 */
    double rho;       /* relative drift (1e-6 = 1 ppm) */
} clocks_t;

static uint32_t c_ms(double tau_us)
{
    return (uint32_t)(uint64_t)floor(tau_us / 1000.0);
}

static uint32_t r_ms(const clocks_t *k, double tau_us)
{
    return (uint32_t)(uint64_t)(int64_t)floor(k->theta0_ms + (1.0 + k->rho) * tau_us / 1000.0);
}

/* True offset radio - controller (continuous clocks) at tau. */
static double theta(const clocks_t *k, double tau_us)
{
    return k->theta0_ms + k->rho * tau_us / 1000.0;
}

/* One probe: sent at tau, stamped by the radio after d1 us, answered after d2 more. */
static arrest_err_t probe(arrest_clock_t *clk, const clocks_t *k, double tau, double d1,
                          double d2)
{
    arrest_msg_t req;
    arrest_msg_time_resp_t resp;
    assert_int_equal(arrest_clock_probe(clk, c_ms(tau), &req), ARREST_OK);
    assert_int_equal(req.id, ARREST_MSG_TIME_REQ);
    resp.seq = req.u.time_req.seq;
    resp.t_ctrl_ms = req.u.time_req.t_ctrl_ms;
    resp.t_radio_ms = r_ms(k, tau + d1);
    return arrest_clock_answer(clk, &resp, c_ms(tau + d1 + d2));
}

/* A round-trip leg: usually a few ms, sometimes retransmitted (+50 ms each), sometimes queued. */
static double leg_us(trng_t *r)
{
    double d = 1500.0 + 3000.0 * trng_uniform(r);
    double u = trng_uniform(r);
    if (u < 0.10) {
        d += 50000.0 * (double)(1 + trng_next(r) % 3);
    } else if (u < 0.20) {
        d += 150000.0 * trng_uniform(r);
    }
    return d;
}

static void check_contains(const arrest_clock_t *clk, const clocks_t *k, double tau,
                           double *width)
{
    int32_t lo, hi;
    double th = theta(k, tau);
    assert_int_equal(arrest_clock_offset(clk, c_ms(tau), &lo, &hi), ARREST_OK);
    if (!((double)lo < th + 1e-9 && th - 1e-9 < (double)hi)) {
        fail_msg("offset %.4f ms outside (%d, %d) at tau %.0f us", th, (int)lo, (int)hi, tau);
    }
    *width = (double)hi - (double)lo;
}

/* Random offsets, drifts within the bound, random legs: the bound always holds. */
static void test_bound_holds(void **state)
{
    trng_t r = { 1234 };
    int run;
    double worst_final = 0.0;
    (void)state;
    for (run = 0; run < 40; run++) {
        arrest_clock_t clk;
        clocks_t k;
        double tau = 1000.0 * (double)(trng_next(&r) % 100000);
        int i;
        double w = 0.0;
        k.theta0_ms = (double)(int64_t)(trng_next(&r) % 4000000000ull) - 2e9 +
                      trng_uniform(&r);
        k.rho = (trng_uniform(&r) * 2.0 - 1.0) * 190e-6; /* bound 200 ppm */
        assert_int_equal(arrest_clock_init(&clk, NULL), ARREST_OK);
        for (i = 0; i < 600; i++) {
            double d1 = leg_us(&r);
            double d2 = leg_us(&r);
            arrest_err_t e = probe(&clk, &k, tau, d1, d2);
            assert_true(e == ARREST_OK || e == ARREST_ERR_RANGE);
            tau += d1 + d2;
            if (clk.valid) {
                check_contains(&clk, &k, tau, &w);
                /* and later, between probes (drift widening) */
                check_contains(&clk, &k, tau + 90000.0, &w);
            }
            tau += 100000.0; /* the next heartbeat */
        }
        assert_int_equal(clk.stats.resets, 0);
        check_contains(&clk, &k, tau, &w);
        /* good probes (<= 4.5 ms each leg, both clocks 1 ms) keep it within a few ms */
        /* never wider than one good probe allows: legs <= 4.5 ms, 1 ms resolution at both
         * ends, 2 ms of rounding to whole ms here */
        if (w > 13.0) {
            fail_msg("run %d: final width %.0f ms", run, w);
        }
        if (w > worst_final) {
            worst_final = w;
        }
        /* drift estimate: known after 10 s, the truth within its bound */
        assert_int_equal(clk.drift_known, 1);
        assert_true(fabs((double)clk.drift_ppm_est - k.rho * 1e6) <=
                    (double)clk.drift_ppm_err + 1.0);
    }
    print_message("clock: worst final interval width %.0f ms over 40 runs\n", worst_final);
}

/* A radio reading converts to the controller instant within err_ms. */
static void test_to_local(void **state)
{
    trng_t r = { 99 };
    arrest_clock_t clk;
    clocks_t k = { 7777.25, 120e-6 };
    double tau = 5e6;
    int i;
    uint32_t worst = 0;
    uint32_t hist[16] = { 0 };
    uint32_t n = 0, acc = 0;
    unsigned med = 0;
    (void)state;
    assert_int_equal(arrest_clock_init(&clk, NULL), ARREST_OK);
    assert_int_equal(arrest_clock_to_local(&clk, 0, 0, &(uint32_t){ 0 }, NULL), ARREST_ERR_STATE);
    for (i = 0; i < 2000; i++) {
        double heard;
        uint32_t t, err;
        double d1 = leg_us(&r);
        double d2 = leg_us(&r);
        (void)probe(&clk, &k, tau, d1, d2);
        tau += d1 + d2 + 100000.0 * trng_uniform(&r) + 1000.0;
        if (!clk.valid) {
            continue;
        }
        /* a record heard up to 1 s ago, converted now */
        heard = tau - 1e6 * trng_uniform(&r);
        assert_int_equal(arrest_clock_to_local(&clk, r_ms(&k, heard), c_ms(tau), &t, &err),
                         ARREST_OK);
        if (fabs((double)t - heard / 1000.0) > (double)err + 1e-9) {
            fail_msg("heard at %.3f ms, converted %u +- %u", heard / 1000.0, (unsigned)t,
                     (unsigned)err);
        }
        if (err > worst) {
            worst = err;
        }
        hist[err < 15u ? err : 15u]++;
        n++;
    }
    while (med < 15u && (acc += hist[med]) < n / 2u) {
        med++;
    }
    /* one good probe (legs 1.5..4.5 ms) alone bounds it by 6 ms; most probes are good */
    assert_true(med <= 4u);
    assert_true(worst <= 250u); /* max_rtt_ms / 2 */
    print_message("clock: conversion bound median %u ms, worst %u ms over %u records\n", med,
                  (unsigned)worst, (unsigned)n);
}

/* A radio that resets (its clock restarts near 0) gives an empty intersection: restart. */
static void test_jump_restarts(void **state)
{
    arrest_clock_t clk;
    clocks_t k = { 500000.0, 0.0 };
    double tau = 1e6;
    int i;
    double w;
    (void)state;
    assert_int_equal(arrest_clock_init(&clk, NULL), ARREST_OK);
    for (i = 0; i < 20; i++, tau += 100000.0) {
        assert_int_equal(probe(&clk, &k, tau, 2000.0, 2000.0), ARREST_OK);
    }
    k.theta0_ms = -1000.0; /* the radio rebooted: its clock now reads about tau - 1 s */
    assert_int_equal(probe(&clk, &k, tau, 2000.0, 2000.0), ARREST_OK);
    assert_int_equal(clk.stats.resets, 1);
    check_contains(&clk, &k, tau + 4000.0, &w);
    assert_int_equal(clk.drift_known, 0);
}

/* Answers from the future or beyond max_rtt_ms are ignored; an old estimate is not used. */
static void test_ignored_and_age(void **state)
{
    arrest_clock_t clk;
    arrest_clock_config_t cfg = ARREST_CLOCK_CONFIG_INIT;
    arrest_msg_time_resp_t resp = { 0, 1000, 5000 };
    int32_t lo, hi;
    (void)state;
    assert_int_equal(arrest_clock_init(NULL, NULL), ARREST_ERR_NULL);
    cfg.max_rtt_ms = 0;
    assert_int_equal(arrest_clock_init(&clk, &cfg), ARREST_ERR_PARAM);
    cfg.max_rtt_ms = 100;
    assert_int_equal(arrest_clock_init(&clk, &cfg), ARREST_OK);
    assert_int_equal(arrest_clock_answer(&clk, &resp, 999), ARREST_ERR_RANGE);
    assert_int_equal(arrest_clock_answer(&clk, &resp, 1101), ARREST_ERR_RANGE);
    assert_int_equal(clk.stats.ignored, 2);
    assert_int_equal(arrest_clock_offset(&clk, 1100, &lo, &hi), ARREST_ERR_STATE);
    assert_int_equal(arrest_clock_answer(&clk, &resp, 1004), ARREST_OK);
    /* 5000 - 1004 - 1 < theta < 5000 - 1000 + 1 */
    assert_int_equal(arrest_clock_offset(&clk, 1004, &lo, &hi), ARREST_OK);
    assert_int_equal(lo, 3995);
    assert_int_equal(hi, 4001);
    /* 4 s later at 200 ppm: 0.8 ms -> 1 ms each side */
    assert_int_equal(arrest_clock_offset(&clk, 5004, &lo, &hi), ARREST_OK);
    assert_int_equal(lo, 3994);
    assert_int_equal(hi, 4002);
    assert_int_equal(arrest_clock_offset(&clk, 1004 + ARREST_CLOCK_MAX_AGE_MS + 1, &lo, &hi),
                     ARREST_ERR_STATE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bound_holds),
        cmocka_unit_test(test_to_local),
        cmocka_unit_test(test_jump_restarts),
        cmocka_unit_test(test_ignored_and_age),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
