/*
 * The radio application's UART transmit ring and configuration flash (radio_io.h).
 *
 * Transmit: the main thread copies each frame into a bounded ring (tsrb: one writer, one
 * reader) and returns; a thread of lower priority than main drains the ring into uart_write(),
 * which on the CC2538 waits for room in the UART's FIFO (~87 us per byte at 115200 baud). The
 * main thread preempts it whenever it has work, so it never waits for the line (before, it spent
 * ~1.7 ms in uart_write() per record frame, ~35 % of its time at 200 records/s).
 *
 * Flash: the two configuration slots (arrest/store.h, 2 x ARREST_STORE_SLOT bytes) in two flash
 * pages of their own, so that erasing one never touches the other. On boards with the flash in
 * the address space the pages are reserved at link time (FLASH_WRITABLE_INIT); on native (its
 * flash is a RAM array, zero at start, erasing to 0x00) the last two of its pages, erased at the
 * first use, the bytes kept inverted so that erased reads 0xFF as the store expects.
 */
#include <string.h>

#include "mutex.h"
#include "periph/flashpage.h"
#include "thread.h"
#include "tsrb.h"

#include "arrest/store.h"

#include "radio_io.h"

static uint8_t tx_buf[ARREST_RADIO_TX_RING];
static tsrb_t tx_rb = TSRB_INIT(tx_buf);
static mutex_t tx_signal = MUTEX_INIT_LOCKED; /* unlocked: bytes were queued */
static char tx_stack[THREAD_STACKSIZE_SMALL];
static uart_t tx_dev;
static uint32_t tx_drops;
static unsigned tx_high;

static void *tx_thread(void *arg)
{
    uint8_t chunk[16];
    int n;
    (void)arg;
    for (;;) {
        mutex_lock(&tx_signal); /* until radio_tx_write() queued something */
        while ((n = tsrb_get(&tx_rb, chunk, sizeof(chunk))) > 0) {
            uart_write(tx_dev, chunk, (size_t)n);
        }
    }
    return NULL;
}

int radio_tx_start(uart_t dev)
{
    kernel_pid_t pid;
    tx_dev = dev;
    pid = thread_create(tx_stack, sizeof(tx_stack), THREAD_PRIORITY_MAIN + 1, 0, tx_thread, NULL,
                        "arrest_tx");
    return pid > 0 ? 0 : -1;
}

arrest_err_t radio_tx_write(const uint8_t *data, size_t len)
{
    unsigned used;
    /* the main thread is the only writer: the room can only grow while we look */
    if (tsrb_free(&tx_rb) < len) {
        tx_drops++;
        return ARREST_ERR_STATE;
    }
    (void)tsrb_add(&tx_rb, data, len);
    used = tsrb_avail(&tx_rb);
    if (used > tx_high) {
        tx_high = used;
    }
    mutex_unlock(&tx_signal);
    return ARREST_OK;
}

uint32_t radio_tx_drops(void)
{
    return tx_drops;
}

unsigned radio_tx_high_water(void)
{
    return tx_high;
}

/* ------------------------------------------------------------------ configuration flash */

#ifdef MODULE_PERIPH_FLASHPAGE
#ifdef MODULE_PERIPH_FLASHPAGE_IN_ADDRESS_SPACE
FLASH_WRITABLE_INIT(arrest_config_pages, 2);
#define CFG_PAGE(slot) (flashpage_page(arrest_config_pages) + (slot))
#else
#define CFG_PAGE(slot) (FLASHPAGE_NUMOF - 2u + (slot))
static int cfg_erased;
#endif

/* The store expects erased flash to read 0xFF; native's erases to 0x00: its bytes are kept
 * inverted there (0 on the CC2538, whose flash erases to 0xFF). */
#define CFG_XOR ((uint8_t)(0xFFu ^ (unsigned)FLASHPAGE_ERASE_STATE))

/* A slot's image, aligned and padded for flashpage_write(). */
static uint32_t cfg_page_buf[ARREST_STORE_SLOT / 4u];

static void cfg_prepare(void)
{
#ifndef MODULE_PERIPH_FLASHPAGE_IN_ADDRESS_SPACE
    if (!cfg_erased) { /* native: its flash array starts zeroed, not erased */
        flashpage_erase(CFG_PAGE(0u));
        flashpage_erase(CFG_PAGE(1u));
        cfg_erased = 1;
    }
#endif
}

int radio_flash_available(void)
{
    return FLASHPAGE_SIZE >= ARREST_STORE_SLOT && ARREST_STORE_SLOT % FLASHPAGE_WRITE_BLOCK_SIZE == 0;
}

arrest_err_t radio_flash_read(void *user, uint32_t off, uint8_t *buf, size_t len)
{
    uint32_t slot = off / ARREST_STORE_SLOT;
    (void)user;
    if (!radio_flash_available() || slot > 1u ||
        len > ARREST_STORE_SLOT - off % ARREST_STORE_SLOT) {
        return ARREST_ERR_RANGE;
    }
    cfg_prepare();
    memcpy(buf, (const uint8_t *)flashpage_addr(CFG_PAGE(slot)) + off % ARREST_STORE_SLOT, len);
    for (size_t i = 0; CFG_XOR != 0u && i < len; i++) {
        buf[i] ^= CFG_XOR;
    }
    return ARREST_OK;
}

arrest_err_t radio_flash_write(void *user, uint32_t off, const uint8_t *data, size_t len)
{
    uint32_t slot = off / ARREST_STORE_SLOT;
    (void)user;
    if (!radio_flash_available() || slot > 1u || off % ARREST_STORE_SLOT != 0u ||
        len > ARREST_STORE_SLOT) {
        return ARREST_ERR_RANGE;
    }
    cfg_prepare();
    memset(cfg_page_buf, 0xFF, sizeof(cfg_page_buf));
    memcpy(cfg_page_buf, data, len);
    for (size_t i = 0; CFG_XOR != 0u && i < sizeof(cfg_page_buf); i++) {
        ((uint8_t *)cfg_page_buf)[i] ^= CFG_XOR;
    }
    flashpage_erase(CFG_PAGE(slot));
    flashpage_write(flashpage_addr(CFG_PAGE(slot)), cfg_page_buf, sizeof(cfg_page_buf));
    return ARREST_OK;
}
#else
int radio_flash_available(void)
{
    return 0;
}

arrest_err_t radio_flash_read(void *user, uint32_t off, uint8_t *buf, size_t len)
{
    (void)user;
    (void)off;
    (void)buf;
    (void)len;
    return ARREST_ERR_RANGE;
}

arrest_err_t radio_flash_write(void *user, uint32_t off, const uint8_t *data, size_t len)
{
    (void)user;
    (void)off;
    (void)data;
    (void)len;
    return ARREST_ERR_RANGE;
}
#endif
