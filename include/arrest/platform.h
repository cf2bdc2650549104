/*
 * The platform: every piece of hardware the firmware modules touch, as one struct of callbacks
 * plus a user pointer (the lcm-lite pattern). The library never touches a UART, a GPIO, a timer or
 * a radio itself; a port (ports/riot, ports/mbed, a host simulation, a test) fills this struct.
 *
 * Each module documents which callbacks it needs and checks them at init (ARREST_ERR_NULL when
 * one is missing); callbacks a module does not use may stay NULL. Every callback receives `user`
 * as its first argument. Callbacks are called from the thread that calls the module's functions,
 * never from inside an interrupt the library would own (it owns none).
 *
 * Units: time in milliseconds from an arbitrary origin, wrapping at 2^32 (the modules compare
 * times by unsigned difference, so a wrap is harmless for intervals under 24 days); duties in
 * permille of full scale, signed (+1000 = full forward); ranges in millimetres.
 *
 * sizeof(arrest_platform_t) = 11 pointers (44 bytes on a 32-bit MCU).
 *
 * Layer: firmware (uses core, CANE, CAST and the platform callbacks).
 */
#ifndef ARREST_PLATFORM_H
#define ARREST_PLATFORM_H

#include <stddef.h>
#include <stdint.h>

#include "arrest/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Stepper rotation direction: counter-clockwise (positive angles, bin index up). */
#define ARREST_DIR_CCW 1
/** Stepper rotation direction: clockwise (bin index down). */
#define ARREST_DIR_CW (-1)

/** Full-scale PWM duty, permille. */
#define ARREST_DUTY_FULL 1000

/** The platform callbacks. Zero-initialise, then fill what the modules in use need. */
typedef struct {
    void *user; /**< passed to every callback */

    /** Monotonic clock, ms (wraps at 2^32). Needed by link, scan, ranging, move. */
    uint32_t (*clock_ms)(void *user);

    /** Set the stepper driver's DIR pin: ARREST_DIR_CCW or ARREST_DIR_CW. Scan, ranging. */
    void (*stepper_dir)(void *user, int dir);
    /** One STEP pulse (one ARREST_SWEEP_STEP_DEG of antenna rotation). Scan, ranging. */
    void (*stepper_step)(void *user);

    /**
     * Write bytes to the serial line between the radio MCU and the controller MCU (115200 8N1 on
     * the prototype). May block until queued. Link.
     * @return ARREST_OK, or a negative code (the link counts it and relies on retransmission)
     */
    arrest_err_t (*uart_write)(void *user, const uint8_t *data, size_t len);

    /** Tune the 802.15.4 radio to a channel (11..26). Ranging (radio MCU side). */
    arrest_err_t (*radio_channel)(void *user, uint8_t channel);
    /** Set the radio's transmit power, dBm. Ranging (radio MCU side). */
    arrest_err_t (*radio_power)(void *user, int8_t power_dbm);
    /** Send one radio packet (the REQ and GO packets of the TDoA exchange). Ranging. */
    arrest_err_t (*radio_send)(void *user, const uint8_t *data, size_t len);

    /**
     * Drive the chassis motors: left and right side duties, permille, -1000..1000 (negative =
     * backwards); 0, 0 stops. Move.
     */
    void (*motors_pwm)(void *user, int16_t left_permille, int16_t right_permille);

    /**
     * Front ultrasonic range finder (HC-SR04 on the prototype), mm.
     * @return ARREST_OK with *range_mm set, or a negative code when no echo / no reading
     */
    arrest_err_t (*ultrasonic_mm)(void *user, uint16_t *range_mm);

    /** Read an ADC channel (raw counts), e.g. battery voltage or an analog range sensor. */
    arrest_err_t (*adc_read)(void *user, uint8_t channel, uint16_t *raw);

    /** Read len bytes at offset of the configuration flash area (2 x ARREST_STORE_SLOT bytes;
     *  erased bytes read 0xFF). Store. */
    arrest_err_t (*flash_read)(void *user, uint32_t offset, uint8_t *buf, size_t len);
    /** Erase what the range covers and write len bytes at offset (within one slot). Store. */
    arrest_err_t (*flash_write)(void *user, uint32_t offset, const uint8_t *data, size_t len);

    /** The antenna platform's index (home) sensor: 1 while it sees its mark, else 0. Optional;
     *  antenna (arrest_antenna_set_index()). */
    int (*index_read)(void *user);
} arrest_platform_t;

/** Capability bits for arrest_platform_missing(). */
#define ARREST_PLAT_CLOCK 0x001u
#define ARREST_PLAT_STEPPER 0x002u /**< stepper_dir and stepper_step */
#define ARREST_PLAT_UART 0x004u
#define ARREST_PLAT_RADIO_CFG 0x008u /**< radio_channel and radio_power */
#define ARREST_PLAT_RADIO_SEND 0x010u
#define ARREST_PLAT_MOTORS 0x020u
#define ARREST_PLAT_ULTRASONIC 0x040u
#define ARREST_PLAT_ADC 0x080u
#define ARREST_PLAT_FLASH 0x100u /**< flash_read and flash_write */
#define ARREST_PLAT_INDEX 0x200u

/**
 * @brief Which of the capabilities in `need` the platform lacks (a NULL callback).
 * @param[in] p    the platform (NULL lacks everything)
 * @param[in] need ARREST_PLAT_* bits
 * @return the missing bits, 0 when all are present
 */
static inline uint32_t arrest_platform_missing(const arrest_platform_t *p, uint32_t need)
{
    uint32_t have = 0;
    if (p == NULL) {
        return need;
    }
    have |= (p->clock_ms != NULL) ? ARREST_PLAT_CLOCK : 0u;
    have |= (p->stepper_dir != NULL && p->stepper_step != NULL) ? ARREST_PLAT_STEPPER : 0u;
    have |= (p->uart_write != NULL) ? ARREST_PLAT_UART : 0u;
    have |= (p->radio_channel != NULL && p->radio_power != NULL) ? ARREST_PLAT_RADIO_CFG : 0u;
    have |= (p->radio_send != NULL) ? ARREST_PLAT_RADIO_SEND : 0u;
    have |= (p->motors_pwm != NULL) ? ARREST_PLAT_MOTORS : 0u;
    have |= (p->ultrasonic_mm != NULL) ? ARREST_PLAT_ULTRASONIC : 0u;
    have |= (p->adc_read != NULL) ? ARREST_PLAT_ADC : 0u;
    have |= (p->flash_read != NULL && p->flash_write != NULL) ? ARREST_PLAT_FLASH : 0u;
    have |= (p->index_read != NULL) ? ARREST_PLAT_INDEX : 0u;
    return need & ~have;
}

#ifdef __cplusplus
}
#endif

#endif /* ARREST_PLATFORM_H */
