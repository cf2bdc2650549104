/*
 * Known-answer vectors run on the host and on the Cortex-M3 target: HDLC (CRC, the committed
 * vectors of the independent Python implementation, the stream rules), the message set, the link
 * over a deterministic lossy line, the scan, the sweep's mean, AoA on a built-in synthetic sweep,
 * distance, the LQG and tracker steps, ranging distance, the movement translator, the clock
 * estimator and the decision cycle with records binned by reception time.
 * C99, no heap, no stdio: the same source builds for both.
 */
#include "kat.h"

#include <string.h>

#include "arrest/arrest.h"
#include "arrest/clock.h"
#include "arrest/hdlc.h"
#include "arrest/link.h"
#include "arrest/move.h"
#include "arrest/platform.h"
#include "arrest/proto.h"
#include "arrest/ranging.h"
#include "arrest/scan.h"

#include "vectors/hdlc_vectors.h"

#define R(x) ((double)(x))

static void mark(kat_sink_t *s, const char *what, int begin)
{
    if (s->mark != NULL) {
        s->mark(s, what, begin);
    }
}

/* ------------------------------------------------------------------ HDLC */

static void kat_hdlc(kat_sink_t *s)
{
    static uint8_t out[ARREST_HDLC_ENCODED_MAX(ARREST_HDLC_MAX_PAYLOAD)];
    arrest_hdlc_decoder_t d;
    uint16_t all = ARREST_HDLC_FCS_INIT;
    int32_t mismatch = 0;
    int32_t events = 0;
    size_t i;
    size_t e = 0;
    s->i(s, "hdlc.crc_check_123456789", arrest_hdlc_fcs((const uint8_t *)"123456789", 9));
    for (i = 0; i < HDLC_VEC_N_CRC; i++) {
        const hdlc_vec_crc_t *v = &hdlc_vec_crc[i];
        mismatch += arrest_hdlc_fcs(v->data, v->len) != v->crc;
    }
    s->i(s, "hdlc.crc_vector_mismatches", mismatch);
    mismatch = 0;
    for (i = 0; i < HDLC_VEC_N_FRAMES; i++) {
        const hdlc_vec_frame_t *v = &hdlc_vec_frames[i];
        arrest_err_t n = arrest_hdlc_encode((arrest_hdlc_kind_t)v->kind, v->seq,
                                            v->payload_len ? v->payload : NULL, v->payload_len,
                                            out, sizeof(out));
        size_t k;
        if (n != (arrest_err_t)v->frame_len || memcmp(out, v->frame, v->frame_len) != 0) {
            mismatch++;
        }
        for (k = 0; n > 0 && k < (size_t)n; k++) {
            all = arrest_hdlc_fcs_update(all, out[k]);
        }
    }
    s->i(s, "hdlc.frame_vector_mismatches", mismatch);
    s->i(s, "hdlc.all_frames_fcs", all);
    mismatch = 0;
    arrest_hdlc_decoder_init(&d);
    mark(s, "hdlc decode of the vector stream (437 bytes)", 1);
    for (i = 0; i < HDLC_VEC_STREAM_LEN; i++) {
        arrest_hdlc_frame_t f;
        arrest_err_t r = arrest_hdlc_feed(&d, hdlc_vec_stream[i], &f);
        if (r != ARREST_OK) {
            events++;
            if (e >= HDLC_VEC_N_EVENTS || hdlc_vec_events[e].at != i ||
                hdlc_vec_events[e].result != r ||
                (r == 1 && (f.len != hdlc_vec_events[e].payload_len ||
                            (f.len && memcmp(f.payload, hdlc_vec_events[e].payload, f.len))))) {
                mismatch++;
            }
            e++;
        }
    }
    mark(s, NULL, 0);
    s->i(s, "hdlc.stream_events", events);
    s->i(s, "hdlc.stream_event_mismatches", mismatch + (int32_t)(e != HDLC_VEC_N_EVENTS));
    s->i(s, "hdlc.stream_overlong", (int32_t)d.stats.overlong);
    s->i(s, "hdlc.stream_fcs_errors", (int32_t)d.stats.fcs_errors);
}

/* ------------------------------------------------------------------ messages */

static void kat_proto(kat_sink_t *s)
{
    uint8_t buf[ARREST_PROTO_MAX];
    arrest_msg_t m;
    uint16_t fcs = ARREST_HDLC_FCS_INIT;
    int32_t bad = 0;
    uint8_t id;
    for (id = 1; id <= 7; id++) {
        arrest_msg_t back;
        arrest_err_t n;
        int32_t k;
        memset(&m, 0, sizeof(m));
        m.id = id;
        m.u.rssi.sweep_id = (uint16_t)(0xA5F0u + id); /* the first field of most messages */
        if (id == ARREST_MSG_SWEEP_START) {
            m.u.sweep_start.duration_ms = 2000;
            m.u.sweep_start.steps = 200;
            m.u.sweep_start.dir = ARREST_DIR_CW;
        } else if (id == ARREST_MSG_RSSI) {
            m.u.rssi.index = 123;
            m.u.rssi.rssi_dbm = -87;
            m.u.rssi.lqi = 200;
            m.u.rssi.timestamp_ms = 0xDEADBEEFu;
        } else if (id == ARREST_MSG_RADIO_CFG) {
            m.u.radio_cfg.channel = 25;
            m.u.radio_cfg.power_dbm = -7;
        } else if (id == ARREST_MSG_RANGE_RESULT) {
            m.u.range_result.status = ARREST_RANGE_OK;
            m.u.range_result.tdoa_us = 10241;
        } else if (id == ARREST_MSG_STATUS) {
            m.u.status.err = ARREST_ERR_CORRUPT;
            m.u.status.value = 0x80000001u;
        }
        n = arrest_proto_encode(&m, buf, sizeof(buf));
        if (n <= 0 || arrest_proto_decode(buf, (size_t)n, &back) != ARREST_OK || back.id != id) {
            bad++;
            continue;
        }
        for (k = 0; k < n; k++) {
            fcs = arrest_hdlc_fcs_update(fcs, buf[k]);
        }
    }
    s->i(s, "proto.roundtrip_failures", bad);
    s->i(s, "proto.all_bytes_fcs", fcs);
}

/* ------------------------------------------------------------------ link over a lossy line */

typedef struct {
    uint8_t b[2048];
    size_t head, tail;
    uint32_t n_writes;
} kpipe_t;

typedef struct {
    uint32_t *now;
    kpipe_t *out;
    uint32_t delivered;
    uint32_t sum;
} kend_t;

static uint32_t k_clock(void *u)
{
    return *((kend_t *)u)->now;
}

static arrest_err_t k_write(void *u, const uint8_t *data, size_t len)
{
    kend_t *e = u;
    kpipe_t *p = e->out;
    size_t i;
    p->n_writes++;
    if (p->n_writes % 7 == 3) {
        return ARREST_OK; /* every 7th write lost */
    }
    for (i = 0; i < len; i++) {
        uint8_t b = data[i];
        if (p->n_writes % 5 == 1 && i == len / 2) {
            b ^= 0x10; /* every 5th write damaged */
        }
        if (p->tail - p->head < sizeof(p->b)) {
            p->b[p->tail % sizeof(p->b)] = b;
            p->tail++;
        }
    }
    return ARREST_OK;
}

static void k_deliver(void *u, const uint8_t *payload, uint16_t len)
{
    kend_t *e = u;
    uint16_t i;
    e->delivered++;
    for (i = 0; i < len; i++) {
        e->sum = e->sum * 31u + payload[i];
    }
}

static void k_drain(kpipe_t *p, arrest_link_t *to)
{
    while (p->head != p->tail) {
        uint8_t b = p->b[p->head % sizeof(p->b)];
        p->head++;
        (void)arrest_link_input(to, &b, 1);
    }
}

static void kat_link(kat_sink_t *s)
{
    static kpipe_t ab;
    static kpipe_t ba;
    static arrest_link_t la;
    static arrest_link_t lb;
    uint32_t now = 0;
    kend_t ea;
    kend_t eb;
    arrest_platform_t pa;
    arrest_platform_t pb;
    arrest_link_config_t cfg = ARREST_LINK_CONFIG_INIT;
    uint32_t sent = 0;
    uint32_t t;
    memset(&ab, 0, sizeof(ab));
    memset(&ba, 0, sizeof(ba));
    memset(&pa, 0, sizeof(pa));
    memset(&pb, 0, sizeof(pb));
    memset(&ea, 0, sizeof(ea));
    memset(&eb, 0, sizeof(eb));
    ea.now = eb.now = &now;
    ea.out = &ab;
    eb.out = &ba;
    pa.user = &ea;
    pb.user = &eb;
    pa.clock_ms = pb.clock_ms = k_clock;
    pa.uart_write = pb.uart_write = k_write;
    cfg.max_retries = 10;
    (void)arrest_link_init(&la, &cfg, &pa, k_deliver, &ea);
    (void)arrest_link_init(&lb, &cfg, &pb, k_deliver, &eb);
    for (t = 0; t < 20000 && (sent < 40 || arrest_link_busy(&la)); t++) {
        now = t;
        k_drain(&ab, &lb);
        k_drain(&ba, &la);
        (void)arrest_link_poll(&la);
        (void)arrest_link_poll(&lb);
        if (!arrest_link_busy(&la) && sent < 40) {
            uint8_t pl[ARREST_PROTO_MAX];
            uint32_t k;
            for (k = 0; k < sizeof(pl); k++) {
                pl[k] = (uint8_t)(sent * 13u + k * 0x7Du);
            }
            (void)arrest_link_send(&la, pl, 1u + sent % sizeof(pl));
            sent++;
        }
    }
    s->i(s, "link.delivered", (int32_t)eb.delivered);
    s->i(s, "link.payload_hash", (int32_t)eb.sum);
    s->i(s, "link.tx_retries", (int32_t)la.stats.tx_retries);
    s->i(s, "link.tx_dropped", (int32_t)la.stats.tx_dropped);
    s->i(s, "link.rx_duplicates", (int32_t)lb.stats.rx_duplicates);
    s->i(s, "link.rx_fcs_errors", (int32_t)lb.dec.stats.fcs_errors);
    s->i(s, "link.finished_ms", (int32_t)t);
}

/* ------------------------------------------------------------------ scan */

typedef struct {
    uint32_t now;
    int dir;
    int32_t pos;
} kstep_t;

static uint32_t ks_clock(void *u)
{
    return ((kstep_t *)u)->now;
}

static void ks_dir(void *u, int d)
{
    ((kstep_t *)u)->dir = d;
}

static void ks_step(void *u)
{
    kstep_t *k = u;
    k->pos += k->dir;
}

static void kat_scan(kat_sink_t *s)
{
    static arrest_sweep_t sw;
    kstep_t k;
    arrest_platform_t p;
    arrest_antenna_t a;
    arrest_scan_t sc;
    uint32_t h = 0;
    uint32_t i;
    int rev;
    memset(&k, 0, sizeof(k));
    memset(&p, 0, sizeof(p));
    p.user = &k;
    p.clock_ms = ks_clock;
    p.stepper_dir = ks_dir;
    p.stepper_step = ks_step;
    (void)arrest_antenna_init(&a, &p, ARREST_SWEEP_BINS / 2);
    (void)arrest_scan_init(&sc, NULL, &a);
    for (rev = 0; rev < 2; rev++) {
        (void)arrest_scan_start(&sc, &sw, NULL);
        for (;;) {
            if (arrest_scan_poll(&sc) == 1) {
                break;
            }
            if (k.now % 7 == 0) {
                (void)arrest_scan_rssi(&sc, (int16_t)(-30 - (int32_t)(a.bin % 61u)));
            }
            k.now++;
        }
        for (i = 0; i < ARREST_SWEEP_BINS; i++) {
            h = h * 33u + (uint32_t)sw.sum[i] + sw.count[i];
        }
    }
    s->i(s, "scan.sweep_hash", (int32_t)h);
    s->i(s, "scan.n_valid", sw.n_valid);
    s->i(s, "scan.twist", a.twist);
    s->i(s, "scan.end_ms", (int32_t)k.now);
}

/* ------------------------------------------------------------------ AoA, distance, tracker */

static int16_t round_dbm(arrest_real_t x)
{
    return (int16_t)((int32_t)(x + ARREST_R(300.5)) - 300);
}

/* The built-in synthetic sweep: the model pattern seen from a Leader at bearing beta, at mean
 * power p_mean, integer noise in [-2, 2] dB from the library's generator, and (if lossy) every
 * seventh bin plus a 20-bin gap missing. */
static void synth(arrest_sweep_t *sw, const arrest_pattern_t *pat, arrest_real_t beta,
                  arrest_real_t p_mean, uint32_t seed, int lossy)
{
    arrest_rng_t rng;
    arrest_real_t g_mean = arrest_pattern_mean(pat);
    uint32_t k;
    arrest_rng_seed(&rng, seed);
    (void)arrest_sweep_init(sw);
    for (k = 0; k < ARREST_SWEEP_BINS; k++) {
        arrest_real_t phi = arrest_sweep_bin_angle(k);
        int32_t noise = (int32_t)(arrest_rng_next(&rng) % 5u) - 2;
        arrest_real_t v;
        if (lossy && (k % 7u == 3u || (k >= 40u && k < 60u))) {
            continue;
        }
        v = p_mean - g_mean + arrest_pattern_gain(pat, beta - phi) + (arrest_real_t)noise;
        (void)arrest_sweep_add_bin(sw, (uint16_t)k, round_dbm(v));
    }
}

/* A sweep of random clusters from bin k on: on_min + (0 .. on_span - 1) bins on, 1 .. off_span
 * off, the model pattern seen from bearing beta at -50 dBm with integer noise; sweep n % 4 == 1
 * spans the whole RSSI range (samples at -126 dBm and one at +19), n % 4 == 2 has up to three
 * samples a bin. */
static void random_clusters(arrest_sweep_t *sw, const arrest_pattern_t *pat, arrest_rng_t *rng,
                            uint32_t n, arrest_real_t beta, uint32_t k, uint32_t on_min,
                            uint32_t on_span, uint32_t off_span)
{
    (void)arrest_sweep_init(sw);
    while (k < ARREST_SWEEP_BINS) {
        uint32_t on = on_min + arrest_rng_next(rng) % on_span;
        uint32_t off = 1u + arrest_rng_next(rng) % off_span;
        for (; on > 0 && k < ARREST_SWEEP_BINS; on--, k++) {
            arrest_real_t g = arrest_pattern_gain(pat, beta - arrest_sweep_bin_angle(k));
            uint32_t reps = n % 4u == 2u ? 1u + arrest_rng_next(rng) % 3u : 1u;
            for (; reps > 0; reps--) {
                int32_t v = (int32_t)(g - ARREST_R(50.0)) + (int32_t)(arrest_rng_next(rng) % 5u) - 2;
                if (n % 4u == 1u) {
                    v = k == 40u ? 19 : -126 + (int32_t)(arrest_rng_next(rng) % 3u);
                }
                (void)arrest_sweep_add_bin(sw, (uint16_t)k, (int16_t)v);
            }
        }
        k += off;
    }
}

/* The sample path of the fast AoA (sweeps with gaps, many cluster lengths), which the Cortex-M3
 * runs through its own assembly loop: 16 sweeps of random clusters (1..13 bins on, 1..20 off),
 * some spanning the whole RSSI range (samples at -126 dBm and one at +19), some with up to three
 * samples a bin, the weighted and the cluster method; per sweep both curves' bins (exact) and the
 * reported minimum cost. */
static const char *const aoas_basic[16] = {
    "aoas.basic.00",
    "aoas.basic.01",
    "aoas.basic.02",
    "aoas.basic.03",
    "aoas.basic.04",
    "aoas.basic.05",
    "aoas.basic.06",
    "aoas.basic.07",
    "aoas.basic.08",
    "aoas.basic.09",
    "aoas.basic.10",
    "aoas.basic.11",
    "aoas.basic.12",
    "aoas.basic.13",
    "aoas.basic.14",
    "aoas.basic.15",
};
static const char *const aoas_cluster[16] = {
    "aoas.cluster.00",
    "aoas.cluster.01",
    "aoas.cluster.02",
    "aoas.cluster.03",
    "aoas.cluster.04",
    "aoas.cluster.05",
    "aoas.cluster.06",
    "aoas.cluster.07",
    "aoas.cluster.08",
    "aoas.cluster.09",
    "aoas.cluster.10",
    "aoas.cluster.11",
    "aoas.cluster.12",
    "aoas.cluster.13",
    "aoas.cluster.14",
    "aoas.cluster.15",
};
static const char *const aoas_cmin[16] = {
    "aoas.cmin.00",
    "aoas.cmin.01",
    "aoas.cmin.02",
    "aoas.cmin.03",
    "aoas.cmin.04",
    "aoas.cmin.05",
    "aoas.cmin.06",
    "aoas.cmin.07",
    "aoas.cmin.08",
    "aoas.cmin.09",
    "aoas.cmin.10",
    "aoas.cmin.11",
    "aoas.cmin.12",
    "aoas.cmin.13",
    "aoas.cmin.14",
    "aoas.cmin.15",
};


/* The band path of the fast AoA (the basic curve of a dense sweep with gaps: clusters longer
 * than the gaps), which the Cortex-M3 runs four bearings at a time through its own assembly
 * loop: 16 sweeps of random clusters (4..20 bins on, 1..4 off), some spanning the whole RSSI range
 * (the correlation's 32-bit partial sums then cover a few bins each), some with up to three
 * samples a bin; per sweep a hash of the stored curve (every bearing's cost, exact) and the
 * reported minimum cost. */
static const char *const aoab_curve[16] = {
    "aoab.curve.00", "aoab.curve.01", "aoab.curve.02", "aoab.curve.03",
    "aoab.curve.04", "aoab.curve.05", "aoab.curve.06", "aoab.curve.07",
    "aoab.curve.08", "aoab.curve.09", "aoab.curve.10", "aoab.curve.11",
    "aoab.curve.12", "aoab.curve.13", "aoab.curve.14", "aoab.curve.15",
};
static const char *const aoab_cmin[16] = {
    "aoab.cmin.00", "aoab.cmin.01", "aoab.cmin.02", "aoab.cmin.03",
    "aoab.cmin.04", "aoab.cmin.05", "aoab.cmin.06", "aoab.cmin.07",
    "aoab.cmin.08", "aoab.cmin.09", "aoab.cmin.10", "aoab.cmin.11",
    "aoab.cmin.12", "aoab.cmin.13", "aoab.cmin.14", "aoab.cmin.15",
};

/* The two layouts' sweeps (band: 1, the sample records: 0) and their known answers. */
static void kat_aoa_random(kat_sink_t *s, const arrest_pattern_t *pat, int band)
{
    static arrest_sweep_t sw;
    static arrest_aoa_work_t work;
    arrest_rng_t rng;
    uint32_t n;
    for (n = 0; n < 16u; n++) {
        arrest_aoa_config_t cfg = ARREST_AOA_CONFIG_INIT;
        arrest_aoa_result_t res;
        arrest_real_t beta =
            (arrest_real_t)(int32_t)(n * (band ? 53u : 47u) % 360u) - ARREST_R(180.0);
        uint32_t h = 0;
        uint32_t b;
        arrest_rng_seed(&rng, (band ? 300u : 100u) + n);
        if (band) {
            random_clusters(&sw, pat, &rng, n, beta, arrest_rng_next(&rng) % 4u, 4u, 17u, 4u);
        } else {
            random_clusters(&sw, pat, &rng, n, beta, 0, 1u, 13u, 20u);
        }
        cfg.method = !band && n % 4u == 3u ? ARREST_AOA_CLUSTER : ARREST_AOA_WEIGHTED;
        (void)arrest_aoa_estimate_ws(&sw, pat, &cfg, &work, &res);
        if (band) {
            for (b = 0; b < ARREST_SWEEP_BINS; b++) {
                h = h * 31u + work.curve[b];
            }
            s->i(s, aoab_curve[n], (int32_t)(h & 0x7FFFFFFFu));
            s->r(s, aoab_cmin[n], R(res.cost_min));
        } else {
            s->i(s, aoas_basic[n], (int32_t)(res.basic_deg * ARREST_R(10.0)));
            s->i(s, aoas_cluster[n], (int32_t)(res.cluster_deg * ARREST_R(10.0)));
            s->r(s, aoas_cmin[n], R(res.cost_min));
        }
    }
}

static void kat_aoa_distance(kat_sink_t *s, const arrest_pattern_t *pat)
{
    static arrest_sweep_t sw;
    arrest_aoa_result_t res;
    arrest_pathloss_t pl;
    arrest_real_t d;
    arrest_real_t p;
    arrest_real_t eta;
    arrest_real_t pref;
    const arrest_real_t dk[4] = { ARREST_R(1.0), ARREST_R(2.0), ARREST_R(4.0), ARREST_R(8.0) };
    const arrest_real_t pk[4] = { ARREST_R(-40.0), ARREST_R(-46.9), ARREST_R(-53.1),
                                  ARREST_R(-58.8) };
    arrest_err_t err;

    synth(&sw, pat, ARREST_R(37.8), ARREST_R(-52.0), 7u, 1);
    s->i(s, "aoa.n_valid", sw.n_valid);
    mark(s, "arrest_aoa_estimate (weighted, 200 bins)", 1);
    err = arrest_aoa_estimate(&sw, pat, NULL, &res);
    mark(s, NULL, 0);
    s->i(s, "aoa.err", err);
    s->r(s, "aoa.aoa_deg", R(res.aoa_deg));
    s->r(s, "aoa.basic_deg", R(res.basic_deg));
    s->r(s, "aoa.cluster_deg", R(res.cluster_deg));
    s->r(s, "aoa.blend", R(res.blend));
    s->r(s, "aoa.contrast", R(res.contrast));
    s->r(s, "aoa.margin", R(res.margin));
    s->r(s, "aoa.cost_min", R(res.cost_min));
    s->i(s, "aoa.n_clusters", res.n_clusters);
    {
        arrest_aoa_config_t cfg = ARREST_AOA_CONFIG_INIT;
        cfg.method = ARREST_AOA_BASIC;
        cfg.refine = 1;
        (void)arrest_aoa_estimate(&sw, pat, &cfg, &res);
        s->r(s, "aoa.basic_refined_deg", R(res.aoa_deg));
    }

    pl.p_ref_dbm = ARREST_R(-40.0);
    pl.eta = ARREST_R(2.2);
    pl.d_ref_m = ARREST_R(1.0);
    (void)arrest_pathloss_distance(&pl, ARREST_R(-52.5), &d);
    s->r(s, "dist.pathloss_m_at_-52.5", R(d));
    (void)arrest_pathloss_distance(&pl, ARREST_R(-71.0), &d);
    s->r(s, "dist.pathloss_m_at_-71", R(d));
    (void)arrest_pathloss_power(&pl, ARREST_R(3.7), &p);
    s->r(s, "dist.power_dbm_at_3.7", R(p));
    (void)arrest_distance_observe(&pl, &sw, NULL, ARREST_R(0.0), &d, &p);
    s->r(s, "dist.sweep_d_m", R(d));
    s->r(s, "dist.sweep_p_dbm", R(p));
    (void)arrest_distance_observe(&pl, &sw, pat, ARREST_R(37.8), &d, &p);
    s->r(s, "dist.sweep_compensated_d_m", R(d));
    err = arrest_eta_pairwise(dk, pk, 4, ARREST_R(1.0), &eta, &pref);
    s->i(s, "dist.eta_pairs", err);
    s->r(s, "dist.eta", R(eta));
    s->r(s, "dist.p_ref", R(pref));
}

static void kat_lqg(kat_sink_t *s)
{
    arrest_lqg_t q;
    arrest_gains_t g;
    const arrest_real_t x0[3] = { ARREST_R(4.0), ARREST_R(0.3), ARREST_R(0.5) };
    const arrest_real_t obs[3] = { ARREST_R(3.5), ARREST_R(0.1), ARREST_R(0.45) };
    arrest_real_t turn;
    (void)arrest_gains_builtin(ARREST_STRATEGY_PRAGMATIC, &g);
    (void)arrest_lqg_init(&q, g.dt_s, x0);
    q.u[ARREST_S_V] = ARREST_R(0.2);
    (void)arrest_lqg_predict(&q);
    s->r(s, "lqg.prior_d", R(q.x[0]));
    s->r(s, "lqg.prior_v", R(q.x[1]));
    s->r(s, "lqg.prior_th", R(q.x[2]));
    (void)arrest_lqg_update(&q, &g, obs);
    s->r(s, "lqg.post_d", R(q.x[0]));
    s->r(s, "lqg.post_v", R(q.x[1]));
    s->r(s, "lqg.post_th", R(q.x[2]));
    (void)arrest_lqg_rotate(&q, &turn);
    (void)arrest_lqg_control(&q, &g);
    s->r(s, "lqg.turn_rad", R(turn));
    s->r(s, "lqg.u_v", R(q.u[1]));
    s->r(s, "lqg.u_th", R(q.u[2]));
}

static void kat_tracker(kat_sink_t *s, const arrest_pattern_t *pat)
{
    static const char *const names[5][6] = {
        { "trk0.turn_deg", "trk0.v_cmd", "trk0.d_obs", "trk0.aoa_obs", "trk0.x_post_d",
          "trk0.x_post_v" },
        { "trk1.turn_deg", "trk1.v_cmd", "trk1.d_obs", "trk1.aoa_obs", "trk1.x_post_d",
          "trk1.x_post_v" },
        { "trk2.turn_deg", "trk2.v_cmd", "trk2.d_obs", "trk2.aoa_obs", "trk2.x_post_d",
          "trk2.x_post_v" },
        { "trk3.turn_deg", "trk3.v_cmd", "trk3.d_obs", "trk3.aoa_obs", "trk3.x_post_d",
          "trk3.x_post_v" },
        { "trk4.turn_deg", "trk4.v_cmd", "trk4.d_obs", "trk4.aoa_obs", "trk4.x_post_d",
          "trk4.x_post_v" },
    };
    static arrest_tracker_t trk;
    static arrest_sweep_t sw;
    arrest_tracker_config_t cfg;
    arrest_tracker_result_t res;
    arrest_pose_t bot = { ARREST_R(0.0), ARREST_R(0.0), ARREST_R(0.0) };
    arrest_real_t lx = ARREST_R(3.0);
    arrest_real_t ly = ARREST_R(1.0);
    arrest_real_t v_f = ARREST_R(0.0);
    int32_t flags = 0;
    int n;
    (void)arrest_tracker_config_default(&cfg, ARREST_STRATEGY_PRAGMATIC);
    (void)arrest_tracker_init(&trk, &cfg, pat);
    for (n = 0; n < 5; n++) {
        arrest_real_t xr;
        arrest_real_t yr;
        arrest_real_t d;
        arrest_real_t th;
        arrest_real_t p;
        arrest_real_t heading;
        arrest_frame_to_local(&bot, lx, ly, &xr, &yr);
        arrest_frame_polar(xr, yr, &d, &th);
        (void)arrest_pathloss_power(&cfg.pathloss, d, &p);
        synth(&sw, pat, arrest_rad2deg(th), p, 100u + (uint32_t)n, n == 2);
        if (n == 0) {
            mark(s, "arrest_tracker_step (Pragmatic, full sweep)", 1);
        }
        (void)arrest_tracker_step(&trk, &sw, v_f, 0, &res);
        if (n == 0) {
            mark(s, NULL, 0);
        }
        s->r(s, names[n][0], R(res.turn_deg));
        s->r(s, names[n][1], R(res.v_f_cmd_mps));
        s->r(s, names[n][2], R(res.d_obs_m));
        s->r(s, names[n][3], R(res.aoa_obs_deg));
        s->r(s, names[n][4], R(res.x_post[0]));
        s->r(s, names[n][5], R(res.x_post[1]));
        flags |= (int32_t)res.flags << (4 * n);
        
/* PRICE of the emulation: turn, then drive; the Leader walks along y */
        heading = bot.theta_rot + arrest_deg2rad(res.turn_deg);
        bot.theta_rot = heading;
        arrest_frame_to_global(&bot, res.v_f_cmd_mps * res.duration_s, ARREST_R(0.0), &xr, &yr);
        bot.x = xr;
        bot.y = yr;
        ly += ARREST_R(0.4);
        v_f = res.v_f_cmd_mps;
    }
    s->i(s, "trk.flags", flags);
}

/* ------------------------------------------------------------------ ranging, movement */

static void kat_ranging_move(kat_sink_t *s)
{
    arrest_ranging_config_t rc;
    arrest_move_calib_t cal;
    arrest_cycle_config_t cyc = ARREST_CYCLE_CONFIG_INIT;
    arrest_move_plan_t plan;
    arrest_real_t d;
    arrest_real_t lat;
    const arrest_real_t dk[3] = { ARREST_R(0.5), ARREST_R(1.5), ARREST_R(3.0) };
    const uint32_t tk[3] = { 2960, 5872, 10241 };
    (void)arrest_ranging_config_default(&rc);
    rc.latency_us = ARREST_R(1500.0);
    s->i(s, "rng.err", arrest_ranging_distance(&rc, 10241, &d));
    s->r(s, "rng.distance_m", R(d));
    s->i(s, "rng.cal_n", arrest_ranging_calibrate(dk, tk, 3, rc.c_sound_mps, &lat));
    s->r(s, "rng.latency_us", R(lat));
    (void)arrest_move_calib_default(&cal);
    (void)arrest_move_plan(&cal, &cyc, ARREST_R(-77.7), ARREST_R(0.083), ARREST_R(4.0), &plan);
    s->i(s, "move.rot_on_ms", (int32_t)plan.rot_on_ms);
    s->i(s, "move.rot_dir", plan.rot_dir);
    s->i(s, "move.fwd_duty", plan.fwd_duty);
    s->i(s, "move.fwd_on_ms", (int32_t)plan.fwd_on_ms);
    s->r(s, "move.turn_deg", R(plan.turn_deg));
    s->r(s, "move.dist_m", R(plan.dist_m));
}

/* ------------------------------------------------------------------ clock, cycle */

/* Deterministic probes: legs of 1..12 ms (every 9th +50 ms), radio clock = 1.00015 * controller
 * + 987654 ms. */
static uint32_t kc_radio(uint32_t t_ctrl_ms)
{
    return 987654u + t_ctrl_ms + (uint32_t)((uint64_t)t_ctrl_ms * 15u / 100000u);
}

static void kat_clock(kat_sink_t *s)
{
    arrest_clock_t clk;
    arrest_msg_t m;
    arrest_msg_time_resp_t resp;
    uint32_t t = 5000;
    uint32_t x = 12345;
    uint32_t i;
    uint32_t tl = 0;
    uint32_t err = 0;
    int32_t lo = 0;
    int32_t hi = 0;
    (void)arrest_clock_init(&clk, NULL);
    for (i = 0; i < 300; i++) {
        uint32_t d1, d2;
        x = x * 1103515245u + 12345u;
        d1 = 1u + (x >> 16) % 12u + ((i % 9u == 4u) ? 50u : 0u);
        d2 = 1u + (x >> 24) % 12u;
        (void)arrest_clock_probe(&clk, t, &m);
        resp.seq = m.u.time_req.seq;
        resp.t_ctrl_ms = m.u.time_req.t_ctrl_ms;
        resp.t_radio_ms = kc_radio(t + d1);
        (void)arrest_clock_answer(&clk, &resp, t + d1 + d2);
        t += d1 + d2 + 100u;
    }
    s->i(s, "clk.offset_err", arrest_clock_offset(&clk, t, &lo, &hi));
    s->i(s, "clk.lo_ms", lo);
    s->i(s, "clk.hi_ms", hi);
    s->i(s, "clk.drift_ppm", clk.drift_ppm_est);
    s->i(s, "clk.drift_err_ppm", (int32_t)clk.drift_ppm_err);
    s->i(s, "clk.to_local_err", arrest_clock_to_local(&clk, kc_radio(t - 700u), t, &tl, &err));
    s->i(s, "clk.to_local_ms", (int32_t)(tl - t));
    s->i(s, "clk.to_local_bound", (int32_t)err);
}

typedef struct {
    uint32_t now;
    int dir;
    uint32_t steps;
    int16_t motor_l;
    uint32_t motor_events;
    arrest_msg_time_resp_t resp;
    int resp_due;
    uint32_t sends;
} kcyc_t;

static uint32_t kcy_clock(void *u)
{
    return ((kcyc_t *)u)->now;
}

static void kcy_dir(void *u, int d)
{
    ((kcyc_t *)u)->dir = d;
}

static void kcy_step(void *u)
{
    ((kcyc_t *)u)->steps++;
}

static void kcy_motors(void *u, int16_t l, int16_t r)
{
    kcyc_t *k = u;
    (void)r;
    k->motor_l = l;
    k->motor_events++;
}

static arrest_err_t kcy_send(void *u, const arrest_msg_t *m)
{
    kcyc_t *k = u;
    k->sends++;
    if (m->id == ARREST_MSG_TIME_REQ) {
        k->resp.seq = m->u.time_req.seq;
        k->resp.t_ctrl_ms = m->u.time_req.t_ctrl_ms;
        k->resp.t_radio_ms = kc_radio(k->now + 2u);
        k->resp_due = 1;
    }
    return ARREST_OK;
}

/* Two periods of the decision cycle; the radio answers each probe 2 ms after it was sent and
 * reports a beacon every 9 ms, delivered 40 ms after it was heard (a retransmission's delay);
 * from 13.4 s it falls silent: a link stop, and no motor pulse in the third period. */
static void kat_cycle(kat_sink_t *s, const arrest_pattern_t *pat)
{
    static arrest_tracker_t trk;
    static arrest_cycle_t cyc;
    static kcyc_t k;
    arrest_tracker_config_t tc;
    arrest_cycle_config_t cc = ARREST_CYCLE_CONFIG_INIT;
    arrest_platform_t p;
    arrest_antenna_t a;
    arrest_msg_t m;
    uint32_t h = 0;
    uint32_t i;
    memset(&k, 0, sizeof(k));
    memset(&p, 0, sizeof(p));
    k.now = 1000;
    p.user = &k;
    p.clock_ms = kcy_clock;
    p.stepper_dir = kcy_dir;
    p.stepper_step = kcy_step;
    p.motors_pwm = kcy_motors;
    (void)arrest_antenna_init(&a, &p, ARREST_SWEEP_BINS / 2);
    (void)arrest_tracker_config_default(&tc, ARREST_STRATEGY_BASELINE);
    tc.dt_s = ARREST_R(4.0);
    tc.v_f_max_mps = ARREST_R(0.10);
    s->i(s, "cyc.trk_init", arrest_tracker_init(&trk, &tc, pat));
    cc.grace_ms = 100;
    s->i(s, "cyc.init", arrest_cycle_init(&cyc, &cc, NULL, &a, &trk, kcy_send, &k));
    (void)arrest_cycle_start(&cyc);
    for (; k.now < 1000u + 12000u + 2100u; k.now++) {
        uint32_t rel = k.now - 1000u;
        int quiet = rel >= 14000u - 600u; /* the radio falls silent in the third period */
        (void)arrest_cycle_poll(&cyc);
        if (k.resp_due && !quiet) {
            memset(&m, 0, sizeof(m));
            m.id = ARREST_MSG_TIME_RESP;
            m.u.time_resp = k.resp;
            k.resp_due = 0;
            (void)arrest_cycle_message(&cyc, &m);
        }
        if (!quiet && k.now % 9u == 0u && k.now >= 1040u) {
            uint32_t heard = k.now - 40u;
            memset(&m, 0, sizeof(m));
            m.id = ARREST_MSG_RSSI;
            m.u.rssi.sweep_id = cyc.scan.sweep_id;
            m.u.rssi.rssi_dbm = (int16_t)(-40 - (int32_t)((heard / 10u) % 37u));
            m.u.rssi.timestamp_ms = kc_radio(heard);
            (void)arrest_cycle_message(&cyc, &m);
        }
        if (rel == 2100u || rel == 8100u) {
            for (i = 0; i < ARREST_SWEEP_BINS; i++) {
                h = h * 33u + (uint32_t)cyc.sweep.sum[i] + cyc.sweep.count[i];
            }
        }
    }
    s->i(s, "cyc.sweep_hash", (int32_t)h);
    s->i(s, "cyc.timed", (int32_t)cyc.scan.timed);
    s->i(s, "cyc.untimed", (int32_t)cyc.untimed);
    s->i(s, "cyc.periods", (int32_t)cyc.periods);
    s->i(s, "cyc.steps", (int32_t)k.steps);
    s->i(s, "cyc.link_stops", (int32_t)cyc.link_stops);
    s->i(s, "cyc.motor_events", (int32_t)k.motor_events);
    s->i(s, "cyc.motor_l_end", k.motor_l);
    s->i(s, "cyc.sends", (int32_t)k.sends);
    s->r(s, "cyc.turn_deg", R(cyc.res.turn_deg));
    s->r(s, "cyc.aoa_obs", R(cyc.res.aoa_obs_deg));
}

/* The sweep's mean power against the plain floating-point expression, bit for bit, on this
 * machine's own arithmetic (the target's soft-float division against the integer quotients of
 * arrest_sweep_mean): 200 sweeps of every count 1..63 and some larger, sums of every magnitude.
 * Reports the number of sweeps whose mean differs (0). */
static void kat_sweep_mean(kat_sink_t *s)
{
    static arrest_sweep_t sw;
    uint32_t x = 2463534242u;
    int32_t bad = 0;
    uint32_t n;
    uint32_t k;
    for (n = 0; n < 200u; n++) {
        arrest_real_t acc = ARREST_R(0.0);
        arrest_real_t got;
        memset(&sw, 0, sizeof(sw));
        for (k = 0; k < ARREST_SWEEP_BINS; k++) {
            uint32_t c;
            int32_t v;
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            c = (k + n) % 7u == 0 ? 0u : (n % 4u == 3u) ? 1u + x % 65535u : 1u + (x + k) % 63u;
            v = -(int32_t)((x >> 7) >> (x % 24u)) % (1 << 24);
            if (c == 0) {
                continue;
            }
            sw.sum[k] = v;
            sw.count[k] = (uint16_t)c;
            sw.n_valid++;
            acc += (arrest_real_t)v / (arrest_real_t)c;
        }
        (void)arrest_sweep_mean(&sw, &got);
        bad += got == acc / (arrest_real_t)sw.n_valid ? 0 : 1;
    }
    s->i(s, "sweep.mean_differs", bad);
}

void kat_run(kat_sink_t *s)
{
    static arrest_pattern_t pat;
    s->i(s, "cfg.sweep_bins", ARREST_SWEEP_BINS);
    s->i(s, "cfg.real_is_double", ARREST_REAL_IS_DOUBLE);
    s->i(s, "cfg.hdlc_max_frame", ARREST_HDLC_MAX_FRAME);
    (void)arrest_pattern_model(&pat);
    kat_hdlc(s);
    kat_proto(s);
    kat_link(s);
    kat_scan(s);
    kat_sweep_mean(s);
    kat_aoa_distance(s, &pat);
    kat_aoa_random(s, &pat, 0);
    kat_aoa_random(s, &pat, 1);
    kat_lqg(s);
    kat_tracker(s, &pat);
    kat_ranging_move(s);
    kat_clock(s);
    kat_cycle(s, &pat);
}
