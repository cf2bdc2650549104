/*
 * Stored configuration: the settings a robot keeps across resets (path loss, strategy, stand-off,
 * gains design, radio channels and addresses, stepper direction) as versioned, CRC-protected
 * records in flash, with compiled-in defaults (docs/firmware.md, "Stored configuration").
 *
 * Record (little-endian, at most ARREST_STORE_RECORD_MAX bytes):
 *   0  magic "ARCF" (4 bytes)      8  generation, u32 (the newer of two valid slots wins)
 *   4  version, u8 (1)            12  entries: key u8, size u8, value (size bytes), repeated
 *   5  reserved, u8 (0)           12 + length: CRC-32 (IEEE 802.3, reflected) of bytes 0 .. 11 +
 *   6  length of the entries, u16      length, u32
 * Values: reals as IEEE-754 binary32 bits, integers as they are. Every known key must have its
 * exact size and lie in its range; an unknown key (a later minor addition) is skipped; a key seen
 * twice, a length beyond the buffer, a wrong magic, version or CRC make the whole record corrupt.
 *
 * Flash: two slots of ARREST_STORE_SLOT bytes at offsets 0 and ARREST_STORE_SLOT behind the
 * platform's flash_read / flash_write callbacks (flash_write erases what it writes). A save goes
 * to the slot not holding the newest valid record, so a reset during a write keeps the old one.
 *
 * No heap, no stdio, no text parsing (host tools turn text into values: arrest_store_key_find()).
 *
 * Layer: firmware (uses core and the platform callbacks).
 */
#ifndef ARREST_STORE_H
#define ARREST_STORE_H

#include <stddef.h>
#include <stdint.h>

#include "arrest/platform.h"
#include "arrest/proto.h"
#include "arrest/types.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ARREST_STORE_VERSION 1u
#define ARREST_STORE_HEADER 12u
#define ARREST_STORE_RECORD_MAX 128u
#define ARREST_STORE_SLOT 256u

/** Keys. The numbers are part of the record format: never reuse one. */
typedef enum {
    ARREST_KEY_P_REF_DBM = 1,       /**< path loss: sweep-average RSSI at 1 m, dBm, [-120, 0] */
    ARREST_KEY_ETA = 2,             /**< path-loss exponent, [1, 8] */
    ARREST_KEY_STRATEGY = 3,        /**< arrest_strategy_t, 0..3 */
    ARREST_KEY_STANDOFF_M = 4,      /**< following stand-off d*, m, [0, 20] */
    ARREST_KEY_GAINS_DESIGN = 5,    /**< 0: the compiled-in design; 1 emulation, 2 prototype */
    ARREST_KEY_CHANNEL = 6,         /**< tracking channel, 11..26 */
    ARREST_KEY_RANGING_CHANNEL = 7, /**< ranging channel, 11..26 */
    ARREST_KEY_LEADER_ADDR = 8,     /**< the Leader's short address, 0..0xFFFE */
    ARREST_KEY_TRACKBOT_ADDR = 9,   /**< the TrackBot's short address, 0..0xFFFE */
    ARREST_KEY_STEPPER_INVERT = 10, /**< 1: the stepper is wired the other way, 0..1 */
    ARREST_KEY_COUNT = 11           /**< one past the last key */
} arrest_store_key_t;

/** The stored settings. */
typedef struct {
    arrest_real_t p_ref_dbm;
    arrest_real_t eta;
    arrest_real_t standoff_m;
    uint8_t strategy;
    uint8_t gains_design;
    uint8_t channel;
    uint8_t ranging_channel;
    uint16_t leader_addr;
    uint16_t trackbot_addr;
    uint8_t stepper_invert;
    uint8_t reserved[3];
} arrest_store_t;

/** A key's name, unit and range, for tools. */
typedef struct {
    const char *name;  /**< e.g. "pathloss.eta" */
    uint8_t key;       /**< arrest_store_key_t */
    uint8_t integer;   /**< 1: an integer value */
    double min;
    double max;
} arrest_store_keyinfo_t;

/** @brief The compiled-in defaults (the prototype's values: -40 dBm, eta 2, Pragmatic, 1 m,
 *         compiled-in gains, channels 26 and 25, addresses 0x0001 and 0x0002, not inverted). */
arrest_err_t arrest_store_default(arrest_store_t *s);

/** @brief The key's description (NULL for an unknown key). */
const arrest_store_keyinfo_t *arrest_store_key(uint8_t key);

/** @brief The key with this name (NULL if none). */
const arrest_store_keyinfo_t *arrest_store_key_find(const char *name);

/**
 * @brief Set one value, refused when out of range (nothing changed).
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_PARAM (unknown key), ARREST_ERR_NONFINITE,
 *         ARREST_ERR_RANGE (outside the key's range, or not an integer where one is needed)
 */
arrest_err_t arrest_store_set(arrest_store_t *s, uint8_t key, double value);

/** @brief One value. @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_PARAM (unknown key) */
arrest_err_t arrest_store_get(const arrest_store_t *s, uint8_t key, double *value);

/**
 * @brief Encode a record.
 * @return its length in bytes; ARREST_ERR_NULL; ARREST_ERR_NOSPACE (cap too small);
 *         ARREST_ERR_RANGE (a value outside its range)
 */
arrest_err_t arrest_store_encode(const arrest_store_t *s, uint32_t generation, uint8_t *buf,
                                 size_t cap);

/**
 * @brief Decode and check a record (untrusted bytes: every length is checked first).
 * @param[out] s           the settings: the defaults overwritten by the record's keys; the
 *                         defaults alone on any error
 * @param[out] generation  may be NULL
 * @return ARREST_OK; ARREST_ERR_NULL; ARREST_ERR_EMPTY (erased flash: all 0xFF); ARREST_ERR_CORRUPT
 *         (magic, version, length, CRC, a duplicate key, a known key's size); ARREST_ERR_RANGE (a
 *         value outside its range)
 */
arrest_err_t arrest_store_decode(const uint8_t *buf, size_t len, arrest_store_t *s,
                                 uint32_t *generation);

/**
 * @brief Load the newest valid record of the two slots.
 * @param[out] s           as arrest_store_decode(): the defaults when no slot is valid
 * @param[out] generation  its generation (0 with the defaults); may be NULL
 * @return ARREST_OK; ARREST_ERR_NULL (no flash callbacks); ARREST_ERR_EMPTY (both slots erased:
 *         the defaults, no warning due); ARREST_ERR_CORRUPT / ARREST_ERR_RANGE (no slot valid and
 *         at least one not erased: the defaults, warn); or the flash_read error
 */
arrest_err_t arrest_store_load(const arrest_platform_t *p, arrest_store_t *s,
                               uint32_t *generation);

/**
 * @brief Save as the next generation into the slot not holding the newest valid record.
 * @param[in,out] generation  in: the loaded generation; out: the saved one
 * @return ARREST_OK; ARREST_ERR_NULL; the encode or flash_write error; ARREST_ERR_CORRUPT (read
 *         back differs)
 */
arrest_err_t arrest_store_save(const arrest_platform_t *p, const arrest_store_t *s,
                               uint32_t *generation);

/**
 * @brief Serve a CONFIG request from the serial link: GET answers the key's value; SET checks the
 *        value (range), saves the record as the next generation (arrest_store_save()) and only
 *        then takes it into *s (it is in force from the next start of the application).
 * @param[in,out] s           the settings in force (the loaded record or the defaults)
 * @param[in,out] generation  the stored generation
 * @param[in]     req         the request (op GET or SET)
 * @param[out]    answer      an ARREST_MSG_CONFIG answer: status, the key's value now, generation
 * @return ARREST_OK (answer made, whatever its status); ARREST_ERR_NULL; ARREST_ERR_PARAM (the
 *         request is an answer: no answer is made)
 */
arrest_err_t arrest_store_serve(const arrest_platform_t *p, arrest_store_t *s,
                                uint32_t *generation, const arrest_msg_config_t *req,
                                arrest_msg_t *answer);

/** @brief A value as binary32 bits and back (the CONFIG message's value field). */
uint32_t arrest_store_value_bits(double value);
double arrest_store_bits_value(uint32_t bits);

/** @brief CRC-32 (IEEE 802.3, reflected, initial and final xor 0xFFFFFFFF; "123456789" gives
 *         0xCBF43926). */
uint32_t arrest_crc32(const uint8_t *data, size_t len);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_STORE_H */
