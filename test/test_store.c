/* Stored configuration records (arrest/store.h). Reference records built by Python (struct +
 * zlib.crc32), not by the library: the defaults at generation 7, and a partial record with an
 * unknown key at generation 0xFFFFFFFF. */
#include "testutil.h"

#include "simflash.h"

#include "arrest/store.h"

static const uint8_t REC_DEFAULT[57] = {
    0x41, 0x52, 0x43, 0x46, 0x01, 0x00, 0x29, 0x00, 0x07, 0x00, 0x00, 0x00, 0x01, 0x04, 0x00,
    0x00, 0x20, 0xC2, 0x02, 0x04, 0x00, 0x00, 0x00, 0x40, 0x03, 0x01, 0x01, 0x04, 0x04, 0x00,
    0x00, 0x80, 0x3F, 0x05, 0x01, 0x00, 0x06, 0x01, 0x1A, 0x07, 0x01, 0x19, 0x08, 0x02, 0x01,
    0x00, 0x09, 0x02, 0x02, 0x00, 0x0A, 0x01, 0x00, 0x1D, 0xFE, 0x79, 0xA9
};

static const uint8_t REC_PARTIAL[44] = {
    0x41, 0x52, 0x43, 0x46, 0x01, 0x00, 0x1C, 0x00, 0xFF, 0xFF, 0xFF, 0xFF, 0x01, 0x04, 0x00,
    0x00, 0x5E, 0xC2, 0x02, 0x04, 0xCD, 0xCC, 0x2C, 0x40, 0x03, 0x01, 0x00, 0x06, 0x01, 0x0F,
    0x08, 0x02, 0x45, 0x4C, 0x63, 0x04, 0x39, 0x30, 0x00, 0x00, 0x55, 0xDD, 0xB4, 0x1B
};

static void test_crc32_check_value(void **state)
{
    (void)state;
    assert_int_equal(arrest_crc32((const uint8_t *)"123456789", 9), 0xCBF43926u);
}

static void test_encode_matches_reference(void **state)
{
    arrest_store_t s;
    uint8_t buf[ARREST_STORE_RECORD_MAX];
    (void)state;
    assert_int_equal(arrest_store_default(&s), ARREST_OK);
    assert_int_equal(arrest_store_encode(&s, 7u, buf, sizeof(buf)), (int)sizeof(REC_DEFAULT));
    assert_memory_equal(buf, REC_DEFAULT, sizeof(REC_DEFAULT));
    assert_int_equal(arrest_store_encode(&s, 7u, buf, sizeof(REC_DEFAULT) - 1u),
                     ARREST_ERR_NOSPACE);
}

static void test_decode_partial_and_unknown_key(void **state)
{
    arrest_store_t s;
    uint32_t gen = 0;
    (void)state;
    assert_int_equal(arrest_store_decode(REC_PARTIAL, sizeof(REC_PARTIAL), &s, &gen), ARREST_OK);
    assert_int_equal(gen, 0xFFFFFFFFu);
    assert_true(fabs((double)s.p_ref_dbm + 55.5) < 1e-6);
    assert_true(fabs((double)s.eta - 2.7) < 1e-6);
    assert_int_equal(s.strategy, 0);
    assert_int_equal(s.channel, 15);
    assert_int_equal(s.leader_addr, 0x4C45);
    /* not in the record: the defaults */
    assert_int_equal(s.ranging_channel, 25);
    assert_int_equal(s.trackbot_addr, 2);
    assert_true(fabs((double)s.standoff_m - 1.0) < 1e-6);
}

/* Every single-byte corruption of the record is refused (CRC-32 catches them all) and leaves the
 * defaults. */
static void test_every_byte_flip_refused(void **state)
{
    uint8_t buf[sizeof(REC_PARTIAL)];
    arrest_store_t s, d;
    size_t i;
    int bit;
    (void)state;
    arrest_store_default(&d);
    for (i = 0; i < sizeof(buf); i++) {
        for (bit = 0; bit < 8; bit++) {
            arrest_err_t e;
            memcpy(buf, REC_PARTIAL, sizeof(buf));
            buf[i] ^= (uint8_t)(1u << bit);
            e = arrest_store_decode(buf, sizeof(buf), &s, NULL);
            assert_true(e == ARREST_ERR_CORRUPT || e == ARREST_ERR_RANGE);
            assert_memory_equal(&s, &d, sizeof(s));
        }
    }
    /* truncated anywhere */
    for (i = 0; i < sizeof(REC_PARTIAL); i++) {
        assert_int_equal(arrest_store_decode(REC_PARTIAL, i, &s, NULL), ARREST_ERR_CORRUPT);
    }
}

/* A record with a valid CRC but a value out of range, a duplicate key, a wrong size, or an entry
 * running past the length: refused. */
static void put_crc(uint8_t *rec, size_t body)
{
    uint32_t c = arrest_crc32(rec, 12u + body);
    rec[12 + body] = (uint8_t)c;
    rec[13 + body] = (uint8_t)(c >> 8);
    rec[14 + body] = (uint8_t)(c >> 16);
    rec[15 + body] = (uint8_t)(c >> 24);
}

static void test_checked_fields(void **state)
{
    uint8_t r[32] = { 'A', 'R', 'C', 'F', 1, 0, 3, 0, 1, 0, 0, 0 };
    arrest_store_t s;
    (void)state;
    r[12] = ARREST_KEY_CHANNEL; r[13] = 1; r[14] = 27; /* channel 27: out of range */
    put_crc(r, 3);
    assert_int_equal(arrest_store_decode(r, 16 + 3, &s, NULL), ARREST_ERR_RANGE);
    r[14] = 26;
    put_crc(r, 3);
    assert_int_equal(arrest_store_decode(r, 16 + 3, &s, NULL), ARREST_OK);
    assert_int_equal(s.channel, 26);
    r[6] = 6; r[15] = ARREST_KEY_CHANNEL; r[16] = 1; r[17] = 20; /* twice */
    put_crc(r, 6);
    assert_int_equal(arrest_store_decode(r, 16 + 6, &s, NULL), ARREST_ERR_CORRUPT);
    r[6] = 4; r[12] = ARREST_KEY_CHANNEL; r[13] = 2; r[14] = 20; r[15] = 0; /* wrong size */
    put_crc(r, 4);
    assert_int_equal(arrest_store_decode(r, 16 + 4, &s, NULL), ARREST_ERR_CORRUPT);
    r[6] = 3; r[12] = 99; r[13] = 200; /* an unknown key's size past the length */
    put_crc(r, 3);
    assert_int_equal(arrest_store_decode(r, 16 + 3, &s, NULL), ARREST_ERR_CORRUPT);
    r[4] = 2; /* another version */
    assert_int_equal(arrest_store_decode(r, 16 + 3, &s, NULL), ARREST_ERR_CORRUPT);
}

static void test_set_ranges(void **state)
{
    arrest_store_t s;
    const arrest_store_keyinfo_t *k;
    double v;
    (void)state;
    arrest_store_default(&s);
    k = arrest_store_key_find("pathloss.eta");
    assert_non_null(k);
    assert_int_equal(arrest_store_set(&s, k->key, 2.5), ARREST_OK);
    assert_int_equal(arrest_store_set(&s, k->key, 9.0), ARREST_ERR_RANGE);
    assert_int_equal(arrest_store_set(&s, k->key, NAN), ARREST_ERR_NONFINITE);
    assert_int_equal(arrest_store_get(&s, k->key, &v), ARREST_OK);
    assert_true(fabs(v - 2.5) < 1e-6);
    assert_int_equal(arrest_store_set(&s, ARREST_KEY_CHANNEL, 20.5), ARREST_ERR_RANGE);
    assert_int_equal(arrest_store_set(&s, ARREST_KEY_STEPPER_INVERT, 2.0), ARREST_ERR_RANGE);
    assert_int_equal(arrest_store_set(&s, 0, 1.0), ARREST_ERR_PARAM);
    assert_int_equal(arrest_store_set(&s, ARREST_KEY_COUNT, 1.0), ARREST_ERR_PARAM);
    assert_null(arrest_store_key_find("no.such.key"));
}

/* Two flash slots: erased -> EMPTY; saves alternate; the newest valid wins; a corrupted newest
 * falls back to the older; both corrupted -> CORRUPT with the defaults. */
/* the flash callbacks of the platform: the shared simulated flash (test/simflash.h) */
static arrest_err_t f_read(void *u, uint32_t off, uint8_t *buf, size_t len)
{
    return simflash_read(u, off, buf, len);
}

static arrest_err_t f_write(void *u, uint32_t off, const uint8_t *d, size_t len)
{
    return simflash_write(u, off, d, len);
}

static void test_flash_slots(void **state)
{
    simflash_t f;
    arrest_platform_t p;
    arrest_store_t s, t;
    uint32_t gen = 0;
    (void)state;
    simflash_erase(&f);
    memset(&p, 0, sizeof(p));
    p.user = &f;
    p.flash_read = f_read;
    p.flash_write = f_write;
    assert_int_equal(arrest_store_load(&p, &s, &gen), ARREST_ERR_EMPTY);
    s.eta = ARREST_R(3.0);
    assert_int_equal(arrest_store_save(&p, &s, &gen), ARREST_OK);
    assert_int_equal(gen, 1);
    assert_int_equal(f.mem[0], 'A'); /* slot 0 first ... */
    assert_int_equal(f.mem[ARREST_STORE_SLOT], 0xFF);
    s.eta = ARREST_R(4.0);
    assert_int_equal(arrest_store_save(&p, &s, &gen), ARREST_OK);
    assert_int_equal(gen, 2);
    assert_int_equal(f.mem[ARREST_STORE_SLOT], 'A'); /* ... then slot 1, never over the newest */
    assert_int_equal(arrest_store_load(&p, &t, &gen), ARREST_OK);
    assert_int_equal(gen, 2);
    assert_true(fabs((double)t.eta - 4.0) < 1e-6);
    f.mem[ARREST_STORE_SLOT + 20] ^= 0x01u; /* the newest corrupted: the older one */
    assert_int_equal(arrest_store_load(&p, &t, &gen), ARREST_OK);
    assert_int_equal(gen, 1);
    assert_true(fabs((double)t.eta - 3.0) < 1e-6);
    f.mem[20] ^= 0x01u; /* both */
    assert_int_equal(arrest_store_load(&p, &t, &gen), ARREST_ERR_CORRUPT);
    assert_int_equal(gen, 0);
    assert_true(fabs((double)t.eta - 2.0) < 1e-6);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc32_check_value),
        cmocka_unit_test(test_encode_matches_reference),
        cmocka_unit_test(test_decode_partial_and_unknown_key),
        cmocka_unit_test(test_every_byte_flip_refused),
        cmocka_unit_test(test_checked_fields),
        cmocka_unit_test(test_set_ranges),
        cmocka_unit_test(test_flash_slots),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
