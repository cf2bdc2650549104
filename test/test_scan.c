/* Scan sequencing: one step per dwell slot, alternating revolutions, binning by the current step,
 * closing the sweep; fed to the AoA estimator as a check of the orientation convention. */
#include "testutil.h"

#include "arrest/platform.h"
#include "arrest/scan.h"

typedef struct {
    uint32_t now;
    int dir;            /* last DIR given */
    uint32_t dir_calls;
    uint32_t steps;
    int32_t pos;        /* physical position in steps, CCW positive */
    uint32_t step_t[4 * N]; /* when each step was made (first revolutions only) */
} fake_t;

static uint32_t f_clock(void *u)
{
    return ((fake_t *)u)->now;
}

static void f_dir(void *u, int dir)
{
    fake_t *f = u;
    f->dir = dir;
    f->dir_calls++;
}

static void f_step(void *u)
{
    fake_t *f = u;
    if (f->steps < 4 * N) {
        f->step_t[f->steps] = f->now;
    }
    f->steps++;
    f->pos += f->dir;
}

static void setup(fake_t *f, arrest_platform_t *p, arrest_antenna_t *a, arrest_scan_t *s,
                  const arrest_scan_config_t *cfg)
{
    memset(f, 0, sizeof(*f));
    memset(p, 0, sizeof(*p));
    p->user = f;
    p->clock_ms = f_clock;
    p->stepper_dir = f_dir;
    p->stepper_step = f_step;
    assert_int_equal(arrest_antenna_init(a, p, N / 2), ARREST_OK);
    assert_int_equal(arrest_scan_init(s, cfg, a), ARREST_OK);
}

/* RSSI of a fake beacon that tells which bin the antenna was at: -100 + bin % 100. */
static int16_t code_of_bin(uint32_t bin)
{
    return (int16_t)(-100 + (int32_t)(bin % 100u));
}

/* Run one revolution polling every ms; a sample every ms tagged with the physical bin. */
static void revolution(fake_t *f, arrest_scan_t *s, arrest_sweep_t *sw, uint32_t t0)
{
    uint32_t t;
    int closed = 0;
    f->now = t0;
    assert_int_equal(arrest_scan_start(s, sw, NULL), ARREST_OK);
    for (t = t0; !closed; t++) {
        arrest_err_t r;
        uint32_t phys;
        f->now = t;
        r = arrest_scan_poll(s);
        if (r == 1) {
            closed = 1;
            break;
        }
        assert_int_equal(r, ARREST_OK);
        phys = (uint32_t)(((f->pos + N / 2) % N + N) % N);
        assert_int_equal(s->ant->bin, phys);
        assert_int_equal(arrest_scan_rssi(s, code_of_bin(phys)), ARREST_OK);
        assert_true(t - t0 < 10 * ARREST_SCAN_DURATION_MS);
    }
    assert_int_equal(f->now - t0, ARREST_SCAN_DURATION_MS);
    assert_int_equal(s->state, ARREST_SCAN_DONE);
}

static void check_sweep_full(const arrest_sweep_t *sw)
{
    uint16_t b;
    assert_int_equal(sw->n_valid, N);
    for (b = 0; b < N; b++) {
        arrest_real_t v;
        assert_int_equal(arrest_sweep_value(sw, b, &v), ARREST_OK);
        assert_near(v, code_of_bin(b), 0);
    }
}

static void test_one_revolution(void **state)
{
    fake_t f;
    arrest_platform_t p;
    arrest_antenna_t a;
    arrest_scan_t s;
    arrest_sweep_t sw;
    uint32_t k;
    (void)state;
    setup(&f, &p, &a, &s, NULL);
    revolution(&f, &s, &sw, 1000);
    assert_int_equal(f.steps, N);
    assert_int_equal(f.pos, N); /* one full counter-clockwise turn */
    assert_int_equal(f.dir, ARREST_DIR_CCW);
    assert_int_equal(a.bin, N / 2);
    assert_int_equal(a.twist, N);
    /* one step per slot of T / N, at the first ms of the next slot, the N-th at T */
    for (k = 0; k < N; k++) {
        assert_int_equal(f.step_t[k], 1000u + ((k + 1u) * ARREST_SCAN_DURATION_MS + N - 1u) / N);
    }
    check_sweep_full(&sw);
    /* 2000 samples (one per ms), each bin gets T / N of them (+-1 when N does not divide T) */
    assert_int_equal(sw.n_samples, ARREST_SCAN_DURATION_MS);
    assert_int_equal(s.records, ARREST_SCAN_DURATION_MS);
    for (k = 0; k < N; k++) {
        assert_true(sw.count[k] >= ARREST_SCAN_DURATION_MS / N &&
                    sw.count[k] <= ARREST_SCAN_DURATION_MS / N + 1);
    }
    assert_int_equal(s.revolutions, 1);
}

/* Section VI-A: consecutive revolutions alternate; the wires never twist by more than a turn. */
static void test_alternating_revolutions(void **state)
{
    fake_t f;
    arrest_platform_t p;
    arrest_antenna_t a;
    arrest_scan_t s;
    arrest_sweep_t sw;
    int r;
    (void)state;
    setup(&f, &p, &a, &s, NULL);
    for (r = 0; r < 6; r++) {
        revolution(&f, &s, &sw, 5000u * (uint32_t)r);
        assert_int_equal(f.dir, (r % 2 == 0) ? ARREST_DIR_CCW : ARREST_DIR_CW);
        assert_int_equal(a.twist, (r % 2 == 0) ? N : 0);
        assert_int_equal(a.bin, N / 2);
        check_sweep_full(&sw); /* a clockwise revolution bins the same way */
    }
    assert_int_equal(f.dir_calls, 6);
    assert_int_equal(f.steps, 6 * N);
    assert_int_equal(f.pos, 0);
}

static void test_first_dir_cw(void **state)
{
    fake_t f;
    arrest_platform_t p;
    arrest_antenna_t a;
    arrest_scan_t s;
    arrest_sweep_t sw;
    arrest_scan_config_t cfg = ARREST_SCAN_CONFIG_INIT;
    arrest_msg_t m;
    (void)state;
    cfg.first_dir = ARREST_DIR_CW;
    cfg.duration_ms = 1000;
    setup(&f, &p, &a, &s, &cfg);
    assert_int_equal(arrest_scan_start(&s, &sw, &m), ARREST_OK);
    assert_int_equal(m.id, ARREST_MSG_SWEEP_START);
    assert_int_equal(m.u.sweep_start.dir, ARREST_DIR_CW);
    assert_int_equal(m.u.sweep_start.duration_ms, 1000);
    assert_int_equal(m.u.sweep_start.steps, N);
    assert_int_equal(m.u.sweep_start.sweep_id, 1);
    f.now = 1000;
    assert_int_equal(arrest_scan_poll(&s), 1);
    assert_int_equal(a.twist, -N);
    assert_int_equal(arrest_scan_stop_msg(&s, &m), ARREST_OK);
    assert_int_equal(m.u.sweep_stop.sweep_id, 1);
    assert_int_equal(m.u.sweep_stop.reason, ARREST_SWEEP_STOP_DONE);
}

/* A late poll makes every step that is due; the sweep still closes. */
static void test_late_poll(void **state)
{
    fake_t f;
    arrest_platform_t p;
    arrest_antenna_t a;
    arrest_scan_t s;
    arrest_sweep_t sw;
    (void)state;
    setup(&f, &p, &a, &s, NULL);
    assert_int_equal(arrest_scan_start(&s, &sw, NULL), ARREST_OK);
    f.now = 995;
    assert_int_equal(arrest_scan_poll(&s), ARREST_OK);
    assert_int_equal(f.steps, 995u * N / ARREST_SCAN_DURATION_MS);
    assert_int_equal(a.bin, (N / 2 + 995u * N / ARREST_SCAN_DURATION_MS) % N);
    f.now = 7000;
    assert_int_equal(arrest_scan_poll(&s), 1);
    assert_int_equal(f.steps, N);
    assert_int_equal(arrest_scan_poll(&s), ARREST_OK); /* closed once */
    assert_int_equal(s.revolutions, 1);
}

static void test_records(void **state)
{
    fake_t f;
    arrest_platform_t p;
    arrest_antenna_t a;
    arrest_scan_t s;
    arrest_sweep_t sw;
    arrest_msg_rssi_t rec;
    (void)state;
    setup(&f, &p, &a, &s, NULL);
    memset(&rec, 0, sizeof(rec));
    rec.rssi_dbm = -60;
    /* nothing binned outside a revolution */
    assert_int_equal(arrest_scan_rssi(&s, -60), ARREST_ERR_STATE);
    assert_int_equal(arrest_scan_record(&s, &rec), ARREST_ERR_STATE);
    assert_int_equal(arrest_scan_start(&s, &sw, NULL), ARREST_OK);
    assert_int_equal(arrest_scan_start(&s, &sw, NULL), ARREST_ERR_STATE);
    /* untagged: the current step */
    assert_int_equal(arrest_scan_record(&s, &rec), ARREST_OK);
    assert_int_equal(sw.count[N / 2], 1);
    /* tagged with this sweep, step given by the radio */
    rec.sweep_id = s.sweep_id;
    rec.flags = ARREST_RSSI_INDEX_IS_STEP;
    rec.index = 17;
    assert_int_equal(arrest_scan_record(&s, &rec), ARREST_OK);
    assert_int_equal(sw.count[17], 1);
    rec.index = N;
    assert_int_equal(arrest_scan_record(&s, &rec), ARREST_ERR_RANGE);
    /* a late record of the previous sweep */
    rec.index = 3;
    rec.sweep_id = (uint16_t)(s.sweep_id + 1u);
    assert_int_equal(arrest_scan_record(&s, &rec), ARREST_ERR_STATE);
    /* RSSI outside the library's range */
    assert_int_equal(arrest_scan_rssi(&s, ARREST_RSSI_MAX_DBM + 1), ARREST_ERR_RANGE);
    assert_int_equal(s.records, 2);
    assert_int_equal(s.rejected, 3);
    assert_int_equal(sw.n_samples, 2);
}

/* Aborted revolutions: the next one unwinds; the twist stays within one turn. */
static void test_abort_unwinds(void **state)
{
    fake_t f;
    arrest_platform_t p;
    arrest_antenna_t a;
    arrest_scan_t s;
    arrest_sweep_t sw;
    arrest_msg_t m;
    trng_t r = { 5 };
    int k;
    (void)state;
    setup(&f, &p, &a, &s, NULL);
    assert_int_equal(arrest_scan_abort(&s, &m), ARREST_ERR_STATE);
    for (k = 0; k < 50; k++) {
        assert_int_equal(arrest_scan_start(&s, &sw, NULL), ARREST_OK);
        f.now += (uint32_t)(trng_next(&r) % (2 * ARREST_SCAN_DURATION_MS));
        if (arrest_scan_poll(&s) != 1) {
            assert_int_equal(arrest_scan_abort(&s, &m), ARREST_OK);
            assert_int_equal(m.id, ARREST_MSG_SWEEP_STOP);
            assert_int_equal(m.u.sweep_stop.reason, ARREST_SWEEP_STOP_ABORT);
            assert_int_equal(s.state, ARREST_SCAN_IDLE);
        }
        assert_true(a.twist <= N && a.twist >= -N);
        assert_int_equal(f.pos, a.twist);
        assert_int_equal(a.bin, (uint16_t)(((N / 2 + a.twist) % N + N) % N));
    }
}

/* The scan's binning and the AoA estimator agree on the orientation convention: a Leader at
 * bearing beta, seen through the model pattern, is found at beta after either revolution. */
static void test_scan_feeds_aoa(void **state)
{
    fake_t f;
    arrest_platform_t p;
    arrest_antenna_t a;
    arrest_scan_t s;
    arrest_sweep_t sw;
    arrest_pattern_t pat;
    const double betas[4] = { 0.0, 45.0, -120.6, 171.0 };
    int k;
    int rev;
    (void)state;
    setup(&f, &p, &a, &s, NULL);
    arrest_pattern_model(&pat);
    for (k = 0; k < 4; k++) {
        for (rev = 0; rev < 2; rev++) {
            arrest_aoa_result_t res;
            uint32_t t0 = f.now + 10;
            uint32_t t;
            f.now = t0;
            assert_int_equal(arrest_scan_start(&s, &sw, NULL), ARREST_OK);
            for (t = t0; arrest_scan_poll(&s) != 1; t++) {
                double phi = (double)arrest_sweep_bin_angle(a.bin);
                double v = floor(synth_rssi(&pat, -50.0, betas[k], phi) + 0.5);
                if (t % 10 == 5) { /* one beacon per slot */
                    assert_int_equal(arrest_scan_rssi(&s, (int16_t)v), ARREST_OK);
                }
                f.now = t + 1;
            }
            assert_int_equal(sw.n_valid, N);
            assert_int_equal(arrest_aoa_estimate(&sw, &pat, NULL, &res), ARREST_OK);
            assert_near(res.aoa_deg, betas[k], STEP / 2 + 1e-3);
        }
    }
}

static void test_bad_args(void **state)
{
    arrest_platform_t p;
    arrest_antenna_t a;
    arrest_scan_t s;
    arrest_scan_config_t cfg = ARREST_SCAN_CONFIG_INIT;
    fake_t f;
    (void)state;
    memset(&p, 0, sizeof(p));
    assert_int_equal(arrest_antenna_init(&a, &p, 0), ARREST_ERR_NULL);
    p.user = &f;
    p.stepper_dir = f_dir;
    p.stepper_step = f_step;
    assert_int_equal(arrest_antenna_init(&a, &p, N), ARREST_ERR_RANGE);
    assert_int_equal(arrest_antenna_init(&a, &p, 0), ARREST_OK);
    assert_int_equal(arrest_scan_init(&s, NULL, &a), ARREST_ERR_NULL); /* no clock */
    p.clock_ms = f_clock;
    cfg.duration_ms = 0;
    assert_int_equal(arrest_scan_init(&s, &cfg, &a), ARREST_ERR_PARAM);
    cfg.duration_ms = 2000;
    cfg.first_dir = 0;
    assert_int_equal(arrest_scan_init(&s, &cfg, &a), ARREST_ERR_PARAM);
    assert_int_equal(arrest_antenna_step(&a, 0, 1), ARREST_ERR_PARAM);
    assert_int_equal(arrest_antenna_step(NULL, 1, 1), ARREST_ERR_NULL);
    assert_int_equal(arrest_antenna_next_dir(NULL, ARREST_DIR_CW), ARREST_DIR_CW);
    assert_int_equal(arrest_scan_poll(NULL), ARREST_ERR_NULL);
    assert_int_equal(arrest_scan_rssi(NULL, 0), ARREST_ERR_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_one_revolution),
        cmocka_unit_test(test_alternating_revolutions),
        cmocka_unit_test(test_first_dir_cw),
        cmocka_unit_test(test_late_poll),
        cmocka_unit_test(test_records),
        cmocka_unit_test(test_abort_unwinds),
        cmocka_unit_test(test_scan_feeds_aoa),
        cmocka_unit_test(test_bad_args),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
