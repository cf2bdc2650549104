/* Message set: explicit little-endian layouts, round trips, length/version/field checks. */
#include "testutil.h"

#include "arrest/hdlc.h"
#include "arrest/platform.h"
#include "arrest/proto.h"

static void roundtrip(const arrest_msg_t *m)
{
    uint8_t buf[ARREST_PROTO_MAX + 4];
    arrest_msg_t back;
    arrest_err_t n = arrest_proto_encode(m, buf, sizeof(buf));
    assert_int_equal(n, (arrest_err_t)arrest_proto_size(m->id));
    assert_true((size_t)n <= ARREST_PROTO_MAX);
    assert_int_equal(buf[0], ARREST_PROTO_VERSION);
    assert_int_equal(buf[1], m->id);
    assert_int_equal(arrest_proto_decode(buf, (size_t)n, &back), ARREST_OK);
    assert_int_equal(back.id, m->id);
    /* compare field by field through a second encoding (the union has padding) */
    {
        uint8_t buf2[ARREST_PROTO_MAX + 4];
        assert_int_equal(arrest_proto_encode(&back, buf2, sizeof(buf2)), n);
        assert_memory_equal(buf, buf2, (size_t)n);
    }
    /* every other length is refused */
    {
        size_t len;
        for (len = 0; len <= sizeof(buf); len++) {
            if (len != (size_t)n) {
                assert_int_equal(arrest_proto_decode(buf, len, &back), ARREST_ERR_CORRUPT);
                assert_int_equal(back.id, 0);
            }
        }
    }
    /* a buffer one byte short is refused and not written */
    {
        uint8_t small[ARREST_PROTO_MAX];
        memset(small, 0xCC, sizeof(small));
        assert_int_equal(arrest_proto_encode(m, small, (size_t)n - 1u), ARREST_ERR_NOSPACE);
        assert_int_equal(small[0], 0xCC);
    }
}

/* Byte-exact layouts: the wire format of docs/firmware.md. */
static void test_layout_rssi(void **state)
{
    arrest_msg_t m;
    uint8_t buf[ARREST_PROTO_MAX];
    const uint8_t expect[14] = { 0x01, 0x03, 0x34, 0x12, 0xC7, 0x00, 0x01, 0xB5, 0xFF,
                                 0x6A, 0x04, 0x03, 0x02, 0x81 };
    arrest_msg_t back;
    (void)state;
    memset(&m, 0, sizeof(m));
    m.id = ARREST_MSG_RSSI;
    m.u.rssi.sweep_id = 0x1234;
    m.u.rssi.index = 199;
    m.u.rssi.flags = ARREST_RSSI_INDEX_IS_STEP;
    m.u.rssi.rssi_dbm = -75;
    m.u.rssi.lqi = 106;
    m.u.rssi.timestamp_ms = 0x81020304u;
    assert_int_equal(arrest_proto_encode(&m, buf, sizeof(buf)), 14);
    assert_memory_equal(buf, expect, 14);
    assert_int_equal(arrest_proto_decode(expect, 14, &back), ARREST_OK);
    assert_int_equal(back.u.rssi.rssi_dbm, -75);
    assert_int_equal(back.u.rssi.timestamp_ms, 0x81020304u);
    assert_int_equal(back.u.rssi.index, 199);
}

static void test_layout_status_negative(void **state)
{
    arrest_msg_t m;
    uint8_t buf[ARREST_PROTO_MAX];
    const uint8_t expect[12] = { 0x01, 0x07, 0x03, 0x02, 0xF4, 0xFF, 0xFF, 0xFF,
                                 0x78, 0x56, 0x34, 0x12 };
    arrest_msg_t back;
    (void)state;
    memset(&m, 0, sizeof(m));
    m.id = ARREST_MSG_STATUS;
    m.u.status.source = ARREST_STATUS_SRC_RANGING;
    m.u.status.state = 2;
    m.u.status.err = ARREST_ERR_TIMEOUT;
    m.u.status.value = 0x12345678u;
    assert_int_equal(arrest_proto_encode(&m, buf, sizeof(buf)), 12);
    assert_memory_equal(buf, expect, 12);
    assert_int_equal(arrest_proto_decode(expect, 12, &back), ARREST_OK);
    assert_int_equal(back.u.status.err, ARREST_ERR_TIMEOUT);
}

static void test_layout_sweep_start_cw(void **state)
{
    arrest_msg_t m;
    uint8_t buf[ARREST_PROTO_MAX];
    const uint8_t expect[9] = { 0x01, 0x01, 0x07, 0x00, 0xD0, 0x07, 0xC8, 0x00, 0xFF };
    (void)state;
    memset(&m, 0, sizeof(m));
    m.id = ARREST_MSG_SWEEP_START;
    m.u.sweep_start.sweep_id = 7;
    m.u.sweep_start.duration_ms = 2000;
    m.u.sweep_start.steps = 200;
    m.u.sweep_start.dir = ARREST_DIR_CW;
    assert_int_equal(arrest_proto_encode(&m, buf, sizeof(buf)), 9);
    assert_memory_equal(buf, expect, 9);
}

static void test_roundtrip_all(void **state)
{
    arrest_msg_t m;
    trng_t r = { 11 };
    int k;
    (void)state;
    for (k = 0; k < 200; k++) {
        memset(&m, 0, sizeof(m));
        m.id = (uint8_t)(1 + k % 10);
        switch (m.id) {
        case ARREST_MSG_SWEEP_START:
            m.u.sweep_start.sweep_id = (uint16_t)trng_next(&r);
            m.u.sweep_start.duration_ms = (uint16_t)trng_next(&r);
            m.u.sweep_start.steps = (uint16_t)trng_next(&r);
            m.u.sweep_start.dir = (k & 8) ? ARREST_DIR_CW : ARREST_DIR_CCW;
            break;
        case ARREST_MSG_SWEEP_STOP:
            m.u.sweep_stop.sweep_id = (uint16_t)trng_next(&r);
            m.u.sweep_stop.reason = (uint8_t)(k & 1);
            break;
        case ARREST_MSG_RSSI:
            m.u.rssi.sweep_id = (uint16_t)trng_next(&r);
            m.u.rssi.index = (uint16_t)trng_next(&r);
            m.u.rssi.flags = (uint8_t)trng_next(&r);
            m.u.rssi.rssi_dbm = (int16_t)((int32_t)(trng_next(&r) % 65536) - 32768);
            m.u.rssi.lqi = (uint8_t)trng_next(&r);
            m.u.rssi.timestamp_ms = (uint32_t)trng_next(&r);
            break;
        case ARREST_MSG_RADIO_CFG:
            m.u.radio_cfg.channel = (uint8_t)(11 + trng_next(&r) % 16);
            m.u.radio_cfg.power_dbm = (int8_t)((int)(trng_next(&r) % 256) - 128);
            break;
        case ARREST_MSG_RANGE_REQ:
            m.u.range_req.req_id = (uint16_t)trng_next(&r);
            m.u.range_req.orientation = (uint8_t)trng_next(&r);
            m.u.range_req.timeout_ms = (uint16_t)trng_next(&r);
            break;
        case ARREST_MSG_RANGE_RESULT:
            m.u.range_result.req_id = (uint16_t)trng_next(&r);
            m.u.range_result.orientation = (uint8_t)trng_next(&r);
            m.u.range_result.status = (uint8_t)(trng_next(&r) % (ARREST_RANGE_STATUS_MAX + 1));
            m.u.range_result.tdoa_us = (uint32_t)trng_next(&r);
            break;
        case ARREST_MSG_TIME_REQ:
            m.u.time_req.seq = (uint16_t)trng_next(&r);
            m.u.time_req.t_ctrl_ms = (uint32_t)trng_next(&r);
            break;
        case ARREST_MSG_TIME_RESP:
            m.u.time_resp.seq = (uint16_t)trng_next(&r);
            m.u.time_resp.t_ctrl_ms = (uint32_t)trng_next(&r);
            m.u.time_resp.t_radio_ms = (uint32_t)trng_next(&r);
            break;
        case ARREST_MSG_CONFIG:
            m.u.config.op = (uint8_t)(trng_next(&r) % 3);
            m.u.config.key = (uint8_t)trng_next(&r);
            m.u.config.status = (int8_t)(-(int)(trng_next(&r) % 128));
            m.u.config.value_bits = (uint32_t)trng_next(&r);
            m.u.config.generation = (uint32_t)trng_next(&r);
            break;
        default:
            m.u.status.source = (uint8_t)trng_next(&r);
            m.u.status.state = (uint8_t)trng_next(&r);
            m.u.status.err = (int32_t)((int64_t)(trng_next(&r) % 4294967296ull) - 2147483648ll);
            m.u.status.value = (uint32_t)trng_next(&r);
            break;
        }
        roundtrip(&m);
    }
    /* the extremes of the signed fields */
    memset(&m, 0, sizeof(m));
    m.id = ARREST_MSG_STATUS;
    m.u.status.err = INT32_MIN;
    roundtrip(&m);
    m.u.status.err = INT32_MAX;
    roundtrip(&m);
    memset(&m, 0, sizeof(m));
    m.id = ARREST_MSG_RSSI;
    m.u.rssi.rssi_dbm = INT16_MIN;
    roundtrip(&m);
}

static void test_every_message_fits_a_frame(void **state)
{
    uint8_t id;
    (void)state;
    for (id = 1; id <= 10; id++) {
        assert_true(arrest_proto_size(id) >= ARREST_PROTO_HDR);
        assert_true(arrest_proto_size(id) <= ARREST_PROTO_MAX);
    }
    assert_true(ARREST_PROTO_MAX <= ARREST_HDLC_MAX_PAYLOAD);
    assert_int_equal(arrest_proto_size(0), 0);
    assert_int_equal(arrest_proto_size(11), 0);
}

/* CONFIG bytes written out by hand: SET key 4 (standoff_m) to 2.5 (binary32 0x40200000); an
 * answer with a positive status is refused. */
static void test_config_bytes(void **state)
{
    const uint8_t expect[13] = { 0x01, 0x0A, 0x01, 0x04, 0x00, 0x00, 0x00, 0x20, 0x40,
                                 0x07, 0x00, 0x00, 0x00 };
    uint8_t buf[ARREST_PROTO_MAX];
    uint8_t bad[13];
    arrest_msg_t m;
    (void)state;
    memset(&m, 0, sizeof(m));
    m.id = ARREST_MSG_CONFIG;
    m.u.config.op = ARREST_CONFIG_SET;
    m.u.config.key = 4;
    m.u.config.value_bits = 0x40200000u;
    m.u.config.generation = 7;
    assert_int_equal(arrest_proto_encode(&m, buf, sizeof(buf)), 13);
    assert_memory_equal(buf, expect, 13);
    memcpy(bad, expect, sizeof(bad));
    bad[4] = 0x05; /* status +5 */
    assert_int_equal(arrest_proto_decode(bad, sizeof(bad), &m), ARREST_ERR_CORRUPT);
    bad[4] = 0x00;
    bad[2] = 0x03; /* op 3 */
    assert_int_equal(arrest_proto_decode(bad, sizeof(bad), &m), ARREST_ERR_CORRUPT);
}

/* TIME_RESP bytes written out by hand from the layout table of docs/firmware.md. */
static void test_time_bytes(void **state)
{
    const uint8_t expect[12] = { 0x01, 0x09, 0x34, 0x12, 0x04, 0x03, 0x02, 0x81,
                                 0xEF, 0xBE, 0xAD, 0xDE };
    const uint8_t req[8] = { 0x01, 0x08, 0x01, 0x00, 0x10, 0x27, 0x00, 0x00 };
    uint8_t buf[ARREST_PROTO_MAX];
    arrest_msg_t m;
    (void)state;
    memset(&m, 0, sizeof(m));
    m.id = ARREST_MSG_TIME_RESP;
    m.u.time_resp.seq = 0x1234;
    m.u.time_resp.t_ctrl_ms = 0x81020304u;
    m.u.time_resp.t_radio_ms = 0xDEADBEEFu;
    assert_int_equal(arrest_proto_encode(&m, buf, sizeof(buf)), 12);
    assert_memory_equal(buf, expect, 12);
    assert_int_equal(arrest_proto_decode(req, sizeof(req), &m), ARREST_OK);
    assert_int_equal(m.id, ARREST_MSG_TIME_REQ);
    assert_int_equal(m.u.time_req.seq, 1);
    assert_int_equal(m.u.time_req.t_ctrl_ms, 10000);
    assert_int_equal(arrest_proto_decode(req, 7, &m), ARREST_ERR_CORRUPT);
}

static void test_decode_rejects(void **state)
{
    uint8_t ok[4] = { 0x01, 0x04, 26, 7 }; /* RADIO_CFG channel 26, 7 dBm */
    uint8_t b[4];
    arrest_msg_t m;
    (void)state;
    assert_int_equal(arrest_proto_decode(ok, 4, &m), ARREST_OK);
    assert_int_equal(m.u.radio_cfg.channel, 26);
    assert_int_equal(m.u.radio_cfg.power_dbm, 7);
    memcpy(b, ok, 4);
    b[0] = 2; /* another version */
    assert_int_equal(arrest_proto_decode(b, 4, &m), ARREST_ERR_CORRUPT);
    memcpy(b, ok, 4);
    b[1] = 0x55; /* unknown id */
    assert_int_equal(arrest_proto_decode(b, 4, &m), ARREST_ERR_CORRUPT);
    memcpy(b, ok, 4);
    b[2] = 10; /* channel outside 11..26 */
    assert_int_equal(arrest_proto_decode(b, 4, &m), ARREST_ERR_CORRUPT);
    assert_int_equal(m.id, 0);
    assert_int_equal(arrest_proto_decode(ok, 1, &m), ARREST_ERR_CORRUPT);
    assert_int_equal(arrest_proto_decode(NULL, 4, &m), ARREST_ERR_NULL);
    assert_int_equal(arrest_proto_decode(ok, 4, NULL), ARREST_ERR_NULL);
    {
        uint8_t ss[9] = { 0x01, 0x01, 1, 0, 0xD0, 0x07, 0xC8, 0x00, 0x00 }; /* dir 0 */
        assert_int_equal(arrest_proto_decode(ss, 9, &m), ARREST_ERR_CORRUPT);
    }
    {
        uint8_t rr[10] = { 0x01, 0x06, 1, 0, 0, 9, 0, 0, 0, 0 }; /* status 9 */
        assert_int_equal(arrest_proto_decode(rr, 10, &m), ARREST_ERR_CORRUPT);
    }
}

/* Counter reports (STATUS source COUNTER): the bytes, the round robin, a refused send. */
typedef struct {
    arrest_msg_t got[8];
    int n;
    int refuse;
} ctr_sink_t;

static arrest_err_t ctr_send(void *user, const arrest_msg_t *m)
{
    ctr_sink_t *k = user;
    if (k->refuse) {
        return ARREST_ERR_STATE;
    }
    k->got[k->n++] = *m;
    return ARREST_OK;
}

static void test_counter_report(void **state)
{
    /* bins_missing (13) = 27: STATUS, source 6, state 13, err 0, value 27 */
    const uint8_t expect[12] = { 0x01, 0x07, 0x06, 0x0D, 0x00, 0x00, 0x00, 0x00,
                                 0x1B, 0x00, 0x00, 0x00 };
    arrest_counter_t ctr[3] = { { ARREST_CTR_BINS_MISSING, 27u },
                                { ARREST_CTR_LOG_DROPS, 5u },
                                { ARREST_CTR_INDEX_DRIFT, 1u } };
    arrest_counter_report_t rep;
    ctr_sink_t k;
    uint8_t buf[ARREST_PROTO_MAX];
    (void)state;
    memset(&k, 0, sizeof(k));
    assert_int_equal(arrest_counter_report_init(&rep, 0u), ARREST_ERR_PARAM);
    assert_int_equal(arrest_counter_report_init(NULL, 100u), ARREST_ERR_NULL);
    assert_int_equal(arrest_counter_report_init(&rep, 100u), ARREST_OK);
    assert_int_equal(arrest_counter_report_poll(&rep, 0u, ctr, 0u, ctr_send, &k),
                     ARREST_ERR_PARAM);
    assert_int_equal(arrest_counter_report_poll(&rep, 0u, NULL, 3u, ctr_send, &k),
                     ARREST_ERR_NULL);
    /* the clock near its wrap: intervals are unsigned differences */
    assert_int_equal(arrest_counter_report_poll(&rep, 0xFFFFFFF0u, ctr, 3u, ctr_send, &k), 1);
    assert_int_equal(arrest_proto_encode(&k.got[0], buf, sizeof(buf)), 12);
    assert_memory_equal(buf, expect, sizeof(expect));
    assert_int_equal(arrest_counter_report_poll(&rep, 0xFFFFFFF0u + 99u, ctr, 3u, ctr_send, &k),
                     0);
    assert_int_equal(arrest_counter_report_poll(&rep, 0xFFFFFFF0u + 100u, ctr, 3u, ctr_send, &k),
                     1);
    assert_int_equal(k.got[1].u.status.state, ARREST_CTR_LOG_DROPS);
    assert_int_equal(k.got[1].u.status.value, 5u);
    /* refused: the same counter at the next poll, not the one after */
    k.refuse = 1;
    assert_int_equal(arrest_counter_report_poll(&rep, 0xFFFFFFF0u + 200u, ctr, 3u, ctr_send, &k),
                     0);
    k.refuse = 0;
    ctr[2].value = 0u;
    assert_int_equal(arrest_counter_report_poll(&rep, 0xFFFFFFF0u + 201u, ctr, 3u, ctr_send, &k),
                     1);
    assert_int_equal(k.got[2].u.status.state, ARREST_CTR_INDEX_DRIFT);
    assert_int_equal(k.got[2].u.status.value, 0u);
    /* after a stall one report, not a burst; then round again to the first */
    ctr[0].value = 28u;
    assert_int_equal(arrest_counter_report_poll(&rep, 0xFFFFFFF0u + 2000u, ctr, 3u, ctr_send, &k),
                     1);
    assert_int_equal(arrest_counter_report_poll(&rep, 0xFFFFFFF0u + 2001u, ctr, 3u, ctr_send, &k),
                     0);
    assert_int_equal(k.got[3].u.status.state, ARREST_CTR_BINS_MISSING);
    assert_int_equal(k.got[3].u.status.value, 28u);
    assert_int_equal(k.n, 4);
    assert_int_equal(rep.sent, 4u);
    /* every id has its own name */
    {
        uint8_t i, j;
        assert_null(arrest_counter_name(0u));
        assert_null(arrest_counter_name((uint8_t)ARREST_CTR_COUNT));
        for (i = 1u; i < (uint8_t)ARREST_CTR_COUNT; i++) {
            assert_non_null(arrest_counter_name(i));
            for (j = 1u; j < i; j++) {
                assert_string_not_equal(arrest_counter_name(i), arrest_counter_name(j));
            }
        }
        assert_string_equal(arrest_counter_name(ARREST_CTR_BINS_MISSING), "bins_missing");
    }
}

static void test_encode_rejects(void **state)
{
    arrest_msg_t m;
    uint8_t buf[ARREST_PROTO_MAX];
    (void)state;
    memset(&m, 0, sizeof(m));
    m.id = 0x42;
    assert_int_equal(arrest_proto_encode(&m, buf, sizeof(buf)), ARREST_ERR_PARAM);
    m.id = ARREST_MSG_SWEEP_START;
    m.u.sweep_start.dir = 0;
    assert_int_equal(arrest_proto_encode(&m, buf, sizeof(buf)), ARREST_ERR_RANGE);
    m.id = ARREST_MSG_RADIO_CFG;
    m.u.radio_cfg.channel = 27;
    assert_int_equal(arrest_proto_encode(&m, buf, sizeof(buf)), ARREST_ERR_RANGE);
    m.id = ARREST_MSG_SWEEP_STOP;
    m.u.sweep_stop.reason = 2;
    assert_int_equal(arrest_proto_encode(&m, buf, sizeof(buf)), ARREST_ERR_RANGE);
    assert_int_equal(arrest_proto_encode(NULL, buf, sizeof(buf)), ARREST_ERR_NULL);
    assert_int_equal(arrest_proto_encode(&m, NULL, 9), ARREST_ERR_NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_time_bytes),
        cmocka_unit_test(test_layout_rssi),
        cmocka_unit_test(test_layout_status_negative),
        cmocka_unit_test(test_layout_sweep_start_cw),
        cmocka_unit_test(test_roundtrip_all),
        cmocka_unit_test(test_every_message_fits_a_frame),
        cmocka_unit_test(test_config_bytes),
        cmocka_unit_test(test_decode_rejects),
        cmocka_unit_test(test_encode_rejects),
        cmocka_unit_test(test_counter_report),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
