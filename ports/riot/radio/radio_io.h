/*
 * The radio application's I/O beside the main thread (RIOT): the UART's bounded transmit ring,
 * drained by a low-priority thread, and the configuration flash (two pages through
 * periph_flashpage, behind arrest_platform_t's flash_read / flash_write).
 */
#ifndef ARREST_RADIO_IO_H
#define ARREST_RADIO_IO_H

#include <stddef.h>
#include <stdint.h>

#include "periph/uart.h"

#include "arrest/types.h"

/** Transmit ring, bytes (a power of two, tsrb): 6 record frames of the stop-and-wait link with
 *  their ACKs; a frame that does not fit is refused, never cut. */
#ifndef ARREST_RADIO_TX_RING
#define ARREST_RADIO_TX_RING 256
#endif

/** @brief Start the transmit thread on this UART (after uart_init). @return 0, or < 0 */
int radio_tx_start(uart_t dev);

/** @brief Queue a whole frame for the UART without waiting.
 *  @return ARREST_OK; ARREST_ERR_STATE (not enough room: nothing queued, counted; the link
 *          counts it in tx_uart_errors and sends the frame again after its timeout) */
arrest_err_t radio_tx_write(const uint8_t *data, size_t len);

/** @brief Frames the ring refused since boot. */
uint32_t radio_tx_drops(void);

/** @brief The most bytes the ring held at once since boot. */
unsigned radio_tx_high_water(void);

/** @brief 1 when the configuration pages exist and lie beyond the firmware image. */
int radio_flash_available(void);

/** @brief arrest_platform_t.flash_read over the two configuration pages. */
arrest_err_t radio_flash_read(void *user, uint32_t off, uint8_t *buf, size_t len);

/** @brief arrest_platform_t.flash_write: erases the slot's page, then programs the bytes. */
arrest_err_t radio_flash_write(void *user, uint32_t off, const uint8_t *data, size_t len);

#endif /* ARREST_RADIO_IO_H */
