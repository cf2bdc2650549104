/*
 * Stored configuration: versioned, CRC-protected records (arrest/store.h).
 */
#include "arrest/store.h"

#include <math.h>
#include <string.h>

static const uint8_t MAGIC[4] = { 'A', 'R', 'C', 'F' };

/* Name, key, integer, range. The order is the keys' order (entry k - 1 is key k). */
static const arrest_store_keyinfo_t KEYS[ARREST_KEY_COUNT - 1] = {
    { "pathloss.p_ref_dbm", ARREST_KEY_P_REF_DBM, 0, -120.0, 0.0 },
    { "pathloss.eta", ARREST_KEY_ETA, 0, 1.0, 8.0 },
    { "strategy", ARREST_KEY_STRATEGY, 1, 0.0, 3.0 },
    { "standoff_m", ARREST_KEY_STANDOFF_M, 0, 0.0, 20.0 },
    { "gains.design", ARREST_KEY_GAINS_DESIGN, 1, 0.0, 2.0 },
    { "radio.channel", ARREST_KEY_CHANNEL, 1, 11.0, 26.0 },
    { "radio.ranging_channel", ARREST_KEY_RANGING_CHANNEL, 1, 11.0, 26.0 },
    { "radio.leader_addr", ARREST_KEY_LEADER_ADDR, 1, 0.0, 65534.0 },
    { "radio.trackbot_addr", ARREST_KEY_TRACKBOT_ADDR, 1, 0.0, 65534.0 },
    { "stepper.invert", ARREST_KEY_STEPPER_INVERT, 1, 0.0, 1.0 },
};

uint32_t arrest_crc32(const uint8_t *data, size_t len)
{
    uint32_t crc = 0xFFFFFFFFu;
    size_t i;
    int b;
    if (data == NULL) {
        return 0u;
    }
    for (i = 0; i < len; i++) {
        crc ^= data[i];
        for (b = 0; b < 8; b++) {
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
        }
    }
    return crc ^ 0xFFFFFFFFu;
}

arrest_err_t arrest_store_default(arrest_store_t *s)
{
    if (s == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(s, 0, sizeof(*s));
    s->p_ref_dbm = ARREST_R(-40.0);
    s->eta = ARREST_R(2.0);
    s->standoff_m = ARREST_R(1.0);
    s->strategy = 1u; /* ARREST_STRATEGY_PRAGMATIC */
    s->gains_design = 0u;
    s->channel = 26u;
    s->ranging_channel = 25u;
    s->leader_addr = 0x0001u;
    s->trackbot_addr = 0x0002u;
    s->stepper_invert = 0u;
    return ARREST_OK;
}

const arrest_store_keyinfo_t *arrest_store_key(uint8_t key)
{
    if (key == 0u || key >= (uint8_t)ARREST_KEY_COUNT) {
        return NULL;
    }
    return &KEYS[key - 1u];
}

const arrest_store_keyinfo_t *arrest_store_key_find(const char *name)
{
    size_t i;
    if (name == NULL) {
        return NULL;
    }
    for (i = 0; i < sizeof(KEYS) / sizeof(KEYS[0]); i++) {
        if (strcmp(KEYS[i].name, name) == 0) {
            return &KEYS[i];
        }
    }
    return NULL;
}

/* Keys with a real value (the others are integers). */
static int is_real(uint8_t key)
{
    return key == ARREST_KEY_P_REF_DBM || key == ARREST_KEY_ETA || key == ARREST_KEY_STANDOFF_M;
}

static arrest_real_t *real_field(arrest_store_t *s, uint8_t key)
{
    switch (key) {
    case ARREST_KEY_P_REF_DBM: return &s->p_ref_dbm;
    case ARREST_KEY_ETA: return &s->eta;
    default: return &s->standoff_m;
    }
}

static arrest_real_t real_value(const arrest_store_t *s, uint8_t key)
{
    switch (key) {
    case ARREST_KEY_P_REF_DBM: return s->p_ref_dbm;
    case ARREST_KEY_ETA: return s->eta;
    default: return s->standoff_m;
    }
}

static arrest_err_t set_int(arrest_store_t *s, uint8_t key, uint32_t v)
{
    switch (key) {
    case ARREST_KEY_STRATEGY: s->strategy = (uint8_t)v; break;
    case ARREST_KEY_GAINS_DESIGN: s->gains_design = (uint8_t)v; break;
    case ARREST_KEY_CHANNEL: s->channel = (uint8_t)v; break;
    case ARREST_KEY_RANGING_CHANNEL: s->ranging_channel = (uint8_t)v; break;
    case ARREST_KEY_LEADER_ADDR: s->leader_addr = (uint16_t)v; break;
    case ARREST_KEY_TRACKBOT_ADDR: s->trackbot_addr = (uint16_t)v; break;
    case ARREST_KEY_STEPPER_INVERT: s->stepper_invert = (uint8_t)v; break;
    default: return ARREST_ERR_PARAM;
    }
    return ARREST_OK;
}

static uint32_t get_int(const arrest_store_t *s, uint8_t key)
{
    switch (key) {
    case ARREST_KEY_STRATEGY: return s->strategy;
    case ARREST_KEY_GAINS_DESIGN: return s->gains_design;
    case ARREST_KEY_CHANNEL: return s->channel;
    case ARREST_KEY_RANGING_CHANNEL: return s->ranging_channel;
    case ARREST_KEY_LEADER_ADDR: return s->leader_addr;
    case ARREST_KEY_TRACKBOT_ADDR: return s->trackbot_addr;
    default: return s->stepper_invert;
    }
}

arrest_err_t arrest_store_set(arrest_store_t *s, uint8_t key, double value)
{
    const arrest_store_keyinfo_t *k = arrest_store_key(key);
    if (s == NULL) {
        return ARREST_ERR_NULL;
    }
    if (k == NULL) {
        return ARREST_ERR_PARAM;
    }
    if (!isfinite(value)) {
        return ARREST_ERR_NONFINITE;
    }
    if (value < k->min || value > k->max || (k->integer && floor(value) != value)) {
        return ARREST_ERR_RANGE;
    }
    if (is_real(key)) {
        *real_field(s, key) = (arrest_real_t)value;
        return ARREST_OK;
    }
    return set_int(s, key, (uint32_t)value);
}

arrest_err_t arrest_store_get(const arrest_store_t *s, uint8_t key, double *value)
{
    if (s == NULL || value == NULL) {
        return ARREST_ERR_NULL;
    }
    if (arrest_store_key(key) == NULL) {
        return ARREST_ERR_PARAM;
    }
    *value = is_real(key) ? (double)real_value(s, key) : (double)get_int(s, key);
    return ARREST_OK;
}

/* ------------------------------------------------------------------ encoding */

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)((v >> 8) & 0xFFu);
    p[2] = (uint8_t)((v >> 16) & 0xFFu);
    p[3] = (uint8_t)(v >> 24);
}

static uint32_t get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) |
           ((uint32_t)p[3] << 24);
}

/* The value of a key: 4 bytes for reals (binary32 bits), 2 for addresses, 1 otherwise. */
static uint8_t value_size(uint8_t key)
{
    if (is_real(key)) {
        return 4u;
    }
    return (key == ARREST_KEY_LEADER_ADDR || key == ARREST_KEY_TRACKBOT_ADDR) ? 2u : 1u;
}

static size_t put_entry(const arrest_store_t *s, uint8_t key, uint8_t *p)
{
    uint8_t n = value_size(key);
    double v = 0.0;
    p[0] = key;
    p[1] = n;
    (void)arrest_store_get(s, key, &v);
    if (n == 4u) {
        put_u32(p + 2, arrest_store_value_bits(v));
    } else {
        uint32_t u = (uint32_t)v;
        p[2] = (uint8_t)(u & 0xFFu);
        if (n == 2u) {
            p[3] = (uint8_t)(u >> 8);
        }
    }
    return 2u + n;
}

arrest_err_t arrest_store_encode(const arrest_store_t *s, uint32_t generation, uint8_t *buf,
                                 size_t cap)
{
    size_t pos = ARREST_STORE_HEADER;
    uint8_t key;
    if (s == NULL || buf == NULL) {
        return ARREST_ERR_NULL;
    }
    for (key = 1u; key < (uint8_t)ARREST_KEY_COUNT; key++) {
        double v = 0.0;
        arrest_store_t probe = *s;
        (void)arrest_store_get(s, key, &v);
        if (arrest_store_set(&probe, key, v) != ARREST_OK) {
            return ARREST_ERR_RANGE;
        }
        pos += 2u + value_size(key);
    }
    if (cap < pos + 4u) {
        return ARREST_ERR_NOSPACE;
    }
    memcpy(buf, MAGIC, 4);
    buf[4] = (uint8_t)ARREST_STORE_VERSION;
    buf[5] = 0u;
    buf[6] = (uint8_t)((pos - ARREST_STORE_HEADER) & 0xFFu);
    buf[7] = (uint8_t)((pos - ARREST_STORE_HEADER) >> 8);
    put_u32(buf + 8, generation);
    pos = ARREST_STORE_HEADER;
    for (key = 1u; key < (uint8_t)ARREST_KEY_COUNT; key++) {
        pos += put_entry(s, key, buf + pos);
    }
    put_u32(buf + pos, arrest_crc32(buf, pos));
    return (arrest_err_t)(pos + 4u);
}

/* One entry's value, checked against its key (the entry fits: the caller checked). */
static arrest_err_t take_entry(arrest_store_t *s, uint8_t key, uint8_t n, const uint8_t *v)
{
    double x;
    if (n != value_size(key)) {
        return ARREST_ERR_CORRUPT;
    }
    if (n == 4u) {
        uint32_t bits = get_u32(v);
        float f;
        memcpy(&f, &bits, sizeof(f));
        x = (double)f;
    } else {
        x = (double)((uint32_t)v[0] | (n == 2u ? ((uint32_t)v[1] << 8) : 0u));
    }
    return arrest_store_set(s, key, x) == ARREST_OK ? ARREST_OK : ARREST_ERR_RANGE;
}

static arrest_err_t decode_entries(const uint8_t *p, size_t len, arrest_store_t *s)
{
    uint32_t seen = 0u;
    size_t pos = 0;
    while (pos < len) {
        uint8_t key;
        uint8_t n;
        arrest_err_t err;
        if (len - pos < 2u || len - pos - 2u < p[pos + 1u]) {
            return ARREST_ERR_CORRUPT; /* an entry runs past the record */
        }
        key = p[pos];
        n = p[pos + 1u];
        if (arrest_store_key(key) != NULL) {
            if ((seen >> key) & 1u) {
                return ARREST_ERR_CORRUPT;
            }
            seen |= 1u << key;
            err = take_entry(s, key, n, p + pos + 2u);
            if (err != ARREST_OK) {
                return err;
            }
        }
        pos += 2u + n; /* unknown keys: skipped */
    }
    return ARREST_OK;
}

static int erased(const uint8_t *buf, size_t len)
{
    size_t i;
    for (i = 0; i < len; i++) {
        if (buf[i] != 0xFFu) {
            return 0;
        }
    }
    return 1;
}

arrest_err_t arrest_store_decode(const uint8_t *buf, size_t len, arrest_store_t *s,
                                 uint32_t *generation)
{
    size_t body;
    arrest_err_t err;
    if (s == NULL) {
        return ARREST_ERR_NULL;
    }
    (void)arrest_store_default(s);
    if (generation != NULL) {
        *generation = 0u;
    }
    if (buf == NULL) {
        return ARREST_ERR_NULL;
    }
    if (len >= ARREST_STORE_HEADER && erased(buf, ARREST_STORE_HEADER)) {
        return ARREST_ERR_EMPTY;
    }
    if (len < ARREST_STORE_HEADER + 4u || memcmp(buf, MAGIC, 4) != 0 ||
        buf[4] != (uint8_t)ARREST_STORE_VERSION) {
        return ARREST_ERR_CORRUPT;
    }
    body = (size_t)buf[6] | ((size_t)buf[7] << 8);
    if (body > len - ARREST_STORE_HEADER - 4u ||
        arrest_crc32(buf, ARREST_STORE_HEADER + body) !=
            get_u32(buf + ARREST_STORE_HEADER + body)) {
        return ARREST_ERR_CORRUPT;
    }
    err = decode_entries(buf + ARREST_STORE_HEADER, body, s);
    if (err != ARREST_OK) {
        (void)arrest_store_default(s);
        return err;
    }
    if (generation != NULL) {
        *generation = get_u32(buf + 8);
    }
    return ARREST_OK;
}

/* ------------------------------------------------------------------ flash slots */

/* Both slots decoded; returns the index of the newest valid one, or -1. */
static int newest(const arrest_platform_t *p, arrest_store_t st[2], uint32_t gen[2],
                  arrest_err_t err[2])
{
    uint8_t buf[ARREST_STORE_RECORD_MAX];
    int i;
    for (i = 0; i < 2; i++) {
        err[i] = p->flash_read(p->user, (uint32_t)i * ARREST_STORE_SLOT, buf, sizeof(buf));
        if (err[i] == ARREST_OK) {
            err[i] = arrest_store_decode(buf, sizeof(buf), &st[i], &gen[i]);
        }
    }
    if (err[0] == ARREST_OK && err[1] == ARREST_OK) {
        /* generations compared modulo 2^32 */
        return (int32_t)(gen[1] - gen[0]) > 0 ? 1 : 0;
    }
    return err[0] == ARREST_OK ? 0 : (err[1] == ARREST_OK ? 1 : -1);
}

arrest_err_t arrest_store_load(const arrest_platform_t *p, arrest_store_t *s,
                               uint32_t *generation)
{
    arrest_store_t st[2];
    uint32_t gen[2] = { 0u, 0u };
    arrest_err_t err[2];
    int i;
    if (s == NULL) {
        return ARREST_ERR_NULL;
    }
    (void)arrest_store_default(s);
    if (generation != NULL) {
        *generation = 0u;
    }
    if (p == NULL || p->flash_read == NULL) {
        return ARREST_ERR_NULL;
    }
    i = newest(p, st, gen, err);
    if (i >= 0) {
        *s = st[i];
        if (generation != NULL) {
            *generation = gen[i];
        }
        return ARREST_OK;
    }
    if (err[0] == ARREST_ERR_EMPTY && err[1] == ARREST_ERR_EMPTY) {
        return ARREST_ERR_EMPTY;
    }
    return err[0] != ARREST_ERR_EMPTY ? err[0] : err[1];
}

arrest_err_t arrest_store_save(const arrest_platform_t *p, const arrest_store_t *s,
                               uint32_t *generation)
{
    uint8_t buf[ARREST_STORE_RECORD_MAX];
    uint8_t back[ARREST_STORE_RECORD_MAX];
    arrest_store_t st[2];
    uint32_t gen[2] = { 0u, 0u };
    arrest_err_t err[2];
    arrest_err_t n;
    uint32_t off;
    int i;
    if (p == NULL || s == NULL || generation == NULL || p->flash_read == NULL ||
        p->flash_write == NULL) {
        return ARREST_ERR_NULL;
    }
    i = newest(p, st, gen, err);
    off = (i == 0) ? ARREST_STORE_SLOT : 0u; /* never over the newest valid record */
    n = arrest_store_encode(s, *generation + 1u, buf, sizeof(buf));
    if (n < 0) {
        return n;
    }
    n = p->flash_write(p->user, off, buf, (size_t)n);
    if (n != ARREST_OK) {
        return n;
    }
    n = p->flash_read(p->user, off, back, sizeof(back));
    if (n != ARREST_OK || arrest_store_decode(back, sizeof(back), &st[0], &gen[0]) != ARREST_OK ||
        gen[0] != *generation + 1u) {
        return ARREST_ERR_CORRUPT;
    }
    *generation = gen[0];
    return ARREST_OK;
}

/* ------------------------------------------------------------------ over the link */

uint32_t arrest_store_value_bits(double value)
{
    float f = (float)value;
    uint32_t bits;
    memcpy(&bits, &f, sizeof(bits));
    return bits;
}

double arrest_store_bits_value(uint32_t bits)
{
    float f;
    memcpy(&f, &bits, sizeof(f));
    return (double)f;
}

arrest_err_t arrest_store_serve(const arrest_platform_t *p, arrest_store_t *s,
                                uint32_t *generation, const arrest_msg_config_t *req,
                                arrest_msg_t *answer)
{
    arrest_err_t st = ARREST_OK;
    double v = 0.0;
    if (s == NULL || generation == NULL || req == NULL || answer == NULL) {
        return ARREST_ERR_NULL;
    }
    if (req->op != ARREST_CONFIG_GET && req->op != ARREST_CONFIG_SET) {
        return ARREST_ERR_PARAM;
    }
    if (req->op == ARREST_CONFIG_SET) {
        arrest_store_t next = *s;
        uint32_t gen = *generation;
        st = arrest_store_set(&next, req->key, arrest_store_bits_value(req->value_bits));
        if (st == ARREST_OK) {
            st = arrest_store_save(p, &next, &gen);
        }
        if (st == ARREST_OK) {
            *s = next;
            *generation = gen;
        }
    }
    if (st == ARREST_OK) {
        st = arrest_store_get(s, req->key, &v);
    } else {
        (void)arrest_store_get(s, req->key, &v);
    }
    memset(answer, 0, sizeof(*answer));
    answer->id = (uint8_t)ARREST_MSG_CONFIG;
    answer->u.config.op = ARREST_CONFIG_ANSWER;
    answer->u.config.key = req->key;
    answer->u.config.status = (int8_t)(st < -127 ? -127 : st);
    answer->u.config.value_bits = arrest_store_value_bits(v);
    answer->u.config.generation = *generation;
    return ARREST_OK;
}
