/*
 * Fuzz target: the stored configuration's record parser (arrest_store_decode), on any bytes,
 * and the two-slot loader (arrest_store_load) on the same bytes laid into both slots.
 *
 * Invariants: the result is OK, EMPTY, CORRUPT or RANGE only; on any error the settings are the
 * defaults (bit for bit); an accepted record holds every key within its range, re-encodes and
 * decodes again to the same settings; the loader agrees with the parser.
 */
#include "fuzz_common.h"

#include "arrest/store.h"

static const uint8_t *slot_data;
static size_t slot_len;

static arrest_err_t f_read(void *u, uint32_t off, uint8_t *buf, size_t len)
{
    size_t i;
    (void)u;
    (void)off;
    for (i = 0; i < len; i++) {
        buf[i] = i < slot_len ? slot_data[i] : 0xFFu; /* erased beyond the input */
    }
    return ARREST_OK;
}

static void check_ranges(const arrest_store_t *s)
{
    uint8_t k;
    for (k = 1; k < (uint8_t)ARREST_KEY_COUNT; k++) {
        const arrest_store_keyinfo_t *ki = arrest_store_key(k);
        double v = -1e300;
        FUZZ_CHECK(ki != NULL && arrest_store_get(s, k, &v) == ARREST_OK);
        FUZZ_CHECK(v >= ki->min && v <= ki->max);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    arrest_store_t s, d, t, l;
    uint8_t buf[ARREST_STORE_RECORD_MAX];
    uint32_t gen = 0, gen2 = 0, gen3 = 0;
    arrest_platform_t p;
    arrest_err_t e = arrest_store_decode(data, size, &s, &gen);
    arrest_err_t el;
    arrest_err_t n;
    arrest_store_default(&d);
    FUZZ_CHECK(e == ARREST_OK || e == ARREST_ERR_EMPTY || e == ARREST_ERR_CORRUPT ||
               e == ARREST_ERR_RANGE);
    if (e != ARREST_OK) {
        FUZZ_CHECK(memcmp(&s, &d, sizeof(s)) == 0 && gen == 0u);
    } else {
        check_ranges(&s);
        n = arrest_store_encode(&s, gen, buf, sizeof(buf));
        FUZZ_CHECK(n > 0);
        FUZZ_CHECK(arrest_store_decode(buf, (size_t)n, &t, &gen2) == ARREST_OK && gen2 == gen);
        FUZZ_CHECK(memcmp(&s, &t, sizeof(s)) == 0);
    }
    memset(&p, 0, sizeof(p));
    p.flash_read = f_read;
    slot_data = data;
    slot_len = size;
    el = arrest_store_load(&p, &l, &gen3);
    /* the loader reads ARREST_STORE_RECORD_MAX bytes of each slot: the input, cut or padded
     * with 0xFF (erased flash), decoded as such */
    (void)f_read(NULL, 0, buf, sizeof(buf));
    e = arrest_store_decode(buf, sizeof(buf), &s, &gen);
    FUZZ_CHECK((el == ARREST_OK) == (e == ARREST_OK));
    if (el == ARREST_OK) {
        FUZZ_CHECK(memcmp(&s, &l, sizeof(s)) == 0 && gen3 == gen);
    }
    if (el != ARREST_OK) {
        FUZZ_CHECK(memcmp(&l, &d, sizeof(l)) == 0);
    }
    return 0;
}
