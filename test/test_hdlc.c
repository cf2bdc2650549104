/* HDLC framing: CRC-16/X.25, byte stuffing, the bounded decoder, against the vectors of the
 * independent Python implementation (test/vectors/hdlc_gen.py). */
#include "testutil.h"

#include "arrest/hdlc.h"

#include "vectors/hdlc_vectors.h"

#if ARREST_HDLC_MAX_FRAME != HDLC_VEC_MAX_FRAME
#error "test/vectors/hdlc_vectors.h was generated for another ARREST_HDLC_MAX_FRAME"
#endif

static void test_crc_check_value(void **state)
{
    (void)state;
    assert_int_equal(arrest_hdlc_fcs((const uint8_t *)"123456789", 9), 0x906E);
    assert_int_equal(arrest_hdlc_fcs(NULL, 0), 0x0000);
    assert_int_equal(arrest_hdlc_fcs(NULL, 3), 0x0000);
}

static void test_crc_vectors(void **state)
{
    size_t i;
    (void)state;
    for (i = 0; i < HDLC_VEC_N_CRC; i++) {
        const hdlc_vec_crc_t *v = &hdlc_vec_crc[i];
        uint16_t reg = ARREST_HDLC_FCS_INIT;
        size_t k;
        assert_int_equal(arrest_hdlc_fcs(v->data, v->len), v->crc);
        /* the running register over data + FCS (low byte first) ends at the good residue */
        for (k = 0; k < v->len; k++) {
            reg = arrest_hdlc_fcs_update(reg, v->data[k]);
        }
        reg = arrest_hdlc_fcs_update(reg, (uint8_t)(v->crc & 0xFF));
        reg = arrest_hdlc_fcs_update(reg, (uint8_t)(v->crc >> 8));
        assert_int_equal(reg, ARREST_HDLC_FCS_GOOD);
    }
}

/* Put-byte callback collecting into a bounded buffer. */
typedef struct {
    uint8_t buf[ARREST_HDLC_ENCODED_MAX(ARREST_HDLC_MAX_PAYLOAD)];
    size_t n;
    size_t fail_at; /* fail when n reaches this (SIZE_MAX: never) */
} collect_t;

static arrest_err_t collect_put(void *user, uint8_t b)
{
    collect_t *c = user;
    if (c->n == c->fail_at) {
        return ARREST_ERR_NOSPACE;
    }
    if (c->n >= sizeof(c->buf)) {
        return ARREST_ERR_NOSPACE;
    }
    c->buf[c->n++] = b;
    return ARREST_OK;
}

static void test_encode_vectors(void **state)
{
    size_t i;
    (void)state;
    for (i = 0; i < HDLC_VEC_N_FRAMES; i++) {
        const hdlc_vec_frame_t *v = &hdlc_vec_frames[i];
        uint8_t out[ARREST_HDLC_ENCODED_MAX(ARREST_HDLC_MAX_PAYLOAD)];
        collect_t c;
        arrest_err_t n;
        n = arrest_hdlc_encoded_len((arrest_hdlc_kind_t)v->kind, v->seq,
                                    v->payload_len ? v->payload : NULL, v->payload_len);
        assert_int_equal(n, v->frame_len);
        n = arrest_hdlc_encode((arrest_hdlc_kind_t)v->kind, v->seq,
                               v->payload_len ? v->payload : NULL, v->payload_len, out,
                               sizeof(out));
        assert_int_equal(n, v->frame_len);
        assert_memory_equal(out, v->frame, v->frame_len);
        memset(&c, 0, sizeof(c));
        c.fail_at = SIZE_MAX;
        n = arrest_hdlc_encode_cb((arrest_hdlc_kind_t)v->kind, v->seq,
                                  v->payload_len ? v->payload : NULL, v->payload_len, collect_put,
                                  &c);
        assert_int_equal(n, v->frame_len);
        assert_int_equal(c.n, v->frame_len);
        assert_memory_equal(c.buf, v->frame, v->frame_len);
    }
}

static void test_decode_vectors(void **state)
{
    size_t i;
    (void)state;
    for (i = 0; i < HDLC_VEC_N_FRAMES; i++) {
        const hdlc_vec_frame_t *v = &hdlc_vec_frames[i];
        arrest_hdlc_decoder_t d;
        arrest_hdlc_frame_t f;
        size_t k;
        int got = 0;
        arrest_hdlc_decoder_init(&d);
        for (k = 0; k < v->frame_len; k++) {
            arrest_err_t r = arrest_hdlc_feed(&d, v->frame[k], &f);
            if (k + 1 < v->frame_len) {
                assert_int_equal(r, ARREST_OK);
            } else {
                assert_int_equal(r, 1);
                got = 1;
            }
        }
        assert_true(got);
        assert_int_equal(f.kind, v->kind);
        assert_int_equal(f.seq, v->seq);
        assert_int_equal(f.len, v->payload_len);
        if (v->payload_len) {
            assert_memory_equal(f.payload, v->payload, v->payload_len);
        } else {
            assert_null(f.payload);
        }
        assert_int_equal(f.ctrl, arrest_hdlc_ctrl((arrest_hdlc_kind_t)v->kind, v->seq));
        /* the FCS as sent: the two bytes before the closing flag, low first (unescaped) */
        {
            uint8_t body[ARREST_HDLC_MAX_FRAME];
            body[0] = ARREST_HDLC_ADDRESS;
            body[1] = f.ctrl;
            memcpy(&body[2], v->payload, v->payload_len);
            assert_int_equal(f.fcs, arrest_hdlc_fcs(body, 2u + v->payload_len));
        }
        assert_int_equal(d.stats.frames, 1);
    }
}

/* The stream of every receive case: each event at the byte the independent model says. */
static void test_decode_stream(void **state)
{
    arrest_hdlc_decoder_t d;
    size_t i;
    size_t e = 0;
    (void)state;
    arrest_hdlc_decoder_init(&d);
    for (i = 0; i < HDLC_VEC_STREAM_LEN; i++) {
        arrest_hdlc_frame_t f;
        arrest_err_t r = arrest_hdlc_feed(&d, hdlc_vec_stream[i], &f);
        if (e < HDLC_VEC_N_EVENTS && hdlc_vec_events[e].at == i) {
            const hdlc_vec_event_t *v = &hdlc_vec_events[e];
            assert_int_equal(r, v->result);
            if (r == 1) {
                assert_int_equal(f.kind, v->kind);
                assert_int_equal(f.seq, v->seq);
                assert_int_equal(f.len, v->payload_len);
                if (v->payload_len) {
                    assert_memory_equal(f.payload, v->payload, v->payload_len);
                }
            } else {
                assert_int_equal(f.len, 0);
                assert_null(f.payload);
            }
            e++;
        } else {
            assert_int_equal(r, ARREST_OK);
        }
    }
    assert_int_equal(e, HDLC_VEC_N_EVENTS);
    /* counters: 3 hunt bytes; 5 good frames + 1 U-frame; one each of FCS, runt, abort, address;
     * two overlong */
    assert_int_equal(d.stats.bytes, HDLC_VEC_STREAM_LEN);
    assert_int_equal(d.stats.hunt_bytes, 3);
    assert_int_equal(d.stats.frames, 7);
    assert_int_equal(d.stats.fcs_errors, 1);
    assert_int_equal(d.stats.runts, 1);
    assert_int_equal(d.stats.aborts, 1);
    assert_int_equal(d.stats.bad_address, 1);
    assert_int_equal(d.stats.overlong, 2);
}

/* Regression (ANRGUSC/iris-riot sys/net/link_layer/hdlc): the prototype's receive path copied
 * every byte between two flags into a fixed buffer and wrote past it on a long frame. Here an
 * overlong frame, of plain and of escaped bytes, never touches memory beyond the decoder, is
 * reported once, and the next frame decodes. */
static void test_overlong_frame_bounded(void **state)
{
    struct {
        uint8_t before[32];
        arrest_hdlc_decoder_t d;
        uint8_t after[32];
    } g;
    uint8_t good[ARREST_HDLC_ENCODED_MAX(3)];
    const uint8_t pl[3] = { 0xAB, 0x7E, 0xCD };
    arrest_hdlc_frame_t f;
    int pass;
    size_t i;
    (void)state;
    memset(&g, 0xA5, sizeof(g));
    arrest_hdlc_decoder_init(&g.d);
    for (pass = 0; pass < 2; pass++) {
        int nospace = 0;
        arrest_err_t n;
        assert_int_equal(arrest_hdlc_feed(&g.d, ARREST_HDLC_FLAG, &f), ARREST_OK);
        for (i = 0; i < 10 * ARREST_HDLC_MAX_FRAME; i++) {
            arrest_err_t r;
            if (pass == 0) {
                r = arrest_hdlc_feed(&g.d, (uint8_t)(0x30 + (i % 7)), &f);
            } else {
                r = arrest_hdlc_feed(&g.d, (i % 2) ? 0x5E : ARREST_HDLC_ESCAPE, &f);
            }
            if (r == ARREST_ERR_NOSPACE) {
                nospace++;
            } else {
                assert_int_equal(r, ARREST_OK);
            }
            assert_true(g.d.len <= ARREST_HDLC_MAX_FRAME);
        }
        assert_int_equal(nospace, 1);
        /* the closing flag reports nothing more and opens the next frame */
        assert_int_equal(arrest_hdlc_feed(&g.d, ARREST_HDLC_FLAG, &f), ARREST_OK);
        n = arrest_hdlc_encode(ARREST_HDLC_DATA, 2, pl, sizeof(pl), good, sizeof(good));
        assert_true(n > 0);
        for (i = 1; i < (size_t)n; i++) { /* its opening flag was the one just fed */
            arrest_err_t r = arrest_hdlc_feed(&g.d, good[i], &f);
            assert_int_equal(r, (i + 1 == (size_t)n) ? 1 : ARREST_OK);
        }
        assert_int_equal(f.len, 3);
        assert_memory_equal(f.payload, pl, 3);
    }
    for (i = 0; i < sizeof(g.before); i++) {
        assert_int_equal(g.before[i], 0xA5);
        assert_int_equal(g.after[i], 0xA5);
    }
    assert_int_equal(g.d.stats.overlong, 2);
}

/* Exactly ARREST_HDLC_MAX_FRAME bytes fit; one more does not. */
static void test_frame_length_limit(void **state)
{
    uint8_t pl[ARREST_HDLC_MAX_PAYLOAD + 1];
    uint8_t out[ARREST_HDLC_ENCODED_MAX(ARREST_HDLC_MAX_PAYLOAD + 1)];
    arrest_hdlc_decoder_t d;
    arrest_hdlc_frame_t f;
    arrest_err_t n;
    arrest_err_t r = ARREST_OK;
    size_t i;
    (void)state;
    for (i = 0; i < sizeof(pl); i++) {
        pl[i] = (uint8_t)(i * 37u);
    }
    n = arrest_hdlc_encode(ARREST_HDLC_DATA, 1, pl, ARREST_HDLC_MAX_PAYLOAD, out, sizeof(out));
    assert_true(n > 0);
    arrest_hdlc_decoder_init(&d);
    for (i = 0; i < (size_t)n; i++) {
        r = arrest_hdlc_feed(&d, out[i], &f);
    }
    assert_int_equal(r, 1);
    assert_int_equal(f.len, ARREST_HDLC_MAX_PAYLOAD);
    /* the encoder refuses a payload the peer's decoder could not take */
    assert_int_equal(arrest_hdlc_encode(ARREST_HDLC_DATA, 1, pl, ARREST_HDLC_MAX_PAYLOAD + 1, out,
                                        sizeof(out)),
                     ARREST_ERR_NOSPACE);
    assert_int_equal(arrest_hdlc_encoded_len(ARREST_HDLC_DATA, 1, pl, ARREST_HDLC_MAX_PAYLOAD + 1),
                     ARREST_ERR_NOSPACE);
}

/* The encoder never writes past cap, and writes nothing when the frame does not fit. */
static void test_encoder_bound(void **state)
{
    uint8_t pl[16];
    uint8_t out[64];
    arrest_err_t need;
    size_t cap;
    (void)state;
    memset(pl, ARREST_HDLC_FLAG, sizeof(pl)); /* every byte escaped */
    need = arrest_hdlc_encoded_len(ARREST_HDLC_DATA, 3, pl, sizeof(pl));
    assert_true(need > 2 * 16);
    for (cap = 0; cap < (size_t)need; cap++) {
        memset(out, 0xEE, sizeof(out));
        assert_int_equal(arrest_hdlc_encode(ARREST_HDLC_DATA, 3, pl, sizeof(pl), out, cap),
                         ARREST_ERR_NOSPACE);
        assert_int_equal(out[0], 0xEE);
    }
    memset(out, 0xEE, sizeof(out));
    assert_int_equal(arrest_hdlc_encode(ARREST_HDLC_DATA, 3, pl, sizeof(pl), out, (size_t)need),
                     need);
    assert_int_equal(out[need], 0xEE);
    assert_true((size_t)need <= ARREST_HDLC_ENCODED_MAX(sizeof(pl)));
}

static void test_encoder_bad_args(void **state)
{
    uint8_t out[32];
    uint8_t pl[2] = { 1, 2 };
    collect_t c;
    (void)state;
    assert_int_equal(arrest_hdlc_encode(ARREST_HDLC_DATA, 8, pl, 2, out, sizeof(out)),
                     ARREST_ERR_RANGE);
    /* S-frames may carry a payload (the link's ACKs echo the frame they acknowledge) */
    assert_true(arrest_hdlc_encode(ARREST_HDLC_ACK, 1, pl, 2, out, sizeof(out)) > 0);
    assert_int_equal(arrest_hdlc_encode(ARREST_HDLC_OTHER, 1, NULL, 0, out, sizeof(out)),
                     ARREST_ERR_PARAM);
    assert_int_equal(arrest_hdlc_encode(ARREST_HDLC_DATA, 1, NULL, 2, out, sizeof(out)),
                     ARREST_ERR_NULL);
    assert_int_equal(arrest_hdlc_encode(ARREST_HDLC_DATA, 1, pl, 2, NULL, 32), ARREST_ERR_NULL);
    assert_int_equal(arrest_hdlc_encode_cb(ARREST_HDLC_DATA, 1, pl, 2, NULL, NULL),
                     ARREST_ERR_NULL);
    /* a failing put aborts and its code comes back */
    memset(&c, 0, sizeof(c));
    c.fail_at = 3;
    assert_int_equal(arrest_hdlc_encode_cb(ARREST_HDLC_DATA, 1, pl, 2, collect_put, &c),
                     ARREST_ERR_NOSPACE);
    assert_int_equal(c.n, 3);
    assert_int_equal(arrest_hdlc_feed(NULL, 0, NULL), ARREST_ERR_NULL);
    assert_int_equal(arrest_hdlc_decoder_init(NULL), ARREST_ERR_NULL);
}

/* Wire compatibility with yahdlc's control bytes (the prototype's peer). */
static void test_control_bytes(void **state)
{
    (void)state;
    assert_int_equal(arrest_hdlc_ctrl(ARREST_HDLC_DATA, 0), 0x10);
    assert_int_equal(arrest_hdlc_ctrl(ARREST_HDLC_DATA, 5), 0x1A);
    assert_int_equal(arrest_hdlc_ctrl(ARREST_HDLC_ACK, 5), 0xA1);
    assert_int_equal(arrest_hdlc_ctrl(ARREST_HDLC_NACK, 7), 0xE9);
}

/* Every single-bit error in a frame is caught (CRC-16 detects all 1- and 2-bit errors). */
static void test_single_bit_errors_detected(void **state)
{
    const uint8_t pl[8] = { 0x01, 0x7E, 0x22, 0x7D, 0x44, 0x55, 0x66, 0x77 };
    uint8_t out[ARREST_HDLC_ENCODED_MAX(8)];
    arrest_err_t n = arrest_hdlc_encode(ARREST_HDLC_DATA, 4, pl, sizeof(pl), out, sizeof(out));
    size_t byte;
    int bit;
    (void)state;
    assert_true(n > 0);
    for (byte = 1; byte + 1 < (size_t)n; byte++) {
        for (bit = 0; bit < 8; bit++) {
            uint8_t bad[sizeof(out)];
            arrest_hdlc_decoder_t d;
            arrest_hdlc_frame_t f;
            size_t i;
            memcpy(bad, out, (size_t)n);
            bad[byte] ^= (uint8_t)(1u << bit);
            arrest_hdlc_decoder_init(&d);
            for (i = 0; i < (size_t)n; i++) {
                assert_int_not_equal(arrest_hdlc_feed(&d, bad[i], &f), 1);
            }
            /* a closing flag in case the flip made the frame end early or late */
            assert_int_not_equal(arrest_hdlc_feed(&d, ARREST_HDLC_FLAG, &f), 1);
            assert_int_equal(d.stats.frames, 0);
        }
    }
}

/* Random payloads round-trip, back to back with shared flags. */
static void test_random_roundtrip(void **state)
{
    trng_t r = { 42 };
    arrest_hdlc_decoder_t d;
    int k;
    (void)state;
    arrest_hdlc_decoder_init(&d);
    for (k = 0; k < 2000; k++) {
        uint8_t pl[ARREST_HDLC_MAX_PAYLOAD];
        uint8_t out[ARREST_HDLC_ENCODED_MAX(ARREST_HDLC_MAX_PAYLOAD)];
        size_t len = (size_t)(trng_next(&r) % (ARREST_HDLC_MAX_PAYLOAD + 1));
        uint8_t seq = (uint8_t)(trng_next(&r) & 7u);
        arrest_hdlc_frame_t f;
        arrest_err_t n;
        int got = 0;
        size_t i;
        for (i = 0; i < len; i++) {
            /* bias towards the special bytes */
            uint64_t x = trng_next(&r);
            pl[i] = (x % 4 == 0)   ? ARREST_HDLC_FLAG
                    : (x % 4 == 1) ? ARREST_HDLC_ESCAPE
                                   : (uint8_t)(x >> 8);
        }
        n = arrest_hdlc_encode(ARREST_HDLC_DATA, seq, len ? pl : NULL, len, out, sizeof(out));
        assert_true(n > 0);
        for (i = (k == 0) ? 0 : 1; i < (size_t)n; i++) { /* share the previous closing flag */
            arrest_err_t res = arrest_hdlc_feed(&d, out[i], &f);
            if (res == 1) {
                got++;
                assert_int_equal(f.seq, seq);
                assert_int_equal(f.len, len);
                if (len) {
                    assert_memory_equal(f.payload, pl, len);
                }
            } else {
                assert_int_equal(res, ARREST_OK);
            }
        }
        assert_int_equal(got, 1);
    }
    assert_int_equal(d.stats.frames, 2000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc_check_value),
        cmocka_unit_test(test_crc_vectors),
        cmocka_unit_test(test_encode_vectors),
        cmocka_unit_test(test_decode_vectors),
        cmocka_unit_test(test_decode_stream),
        cmocka_unit_test(test_overlong_frame_bounded),
        cmocka_unit_test(test_frame_length_limit),
        cmocka_unit_test(test_encoder_bound),
        cmocka_unit_test(test_encoder_bad_args),
        cmocka_unit_test(test_control_bytes),
        cmocka_unit_test(test_single_bit_errors_detected),
        cmocka_unit_test(test_random_roundtrip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
