/*
 * A simulated flash for the stored configuration (arrest/store.h), shared by the test rigs: two
 * slots of ARREST_STORE_SLOT bytes, erased to 0xFF; a write erases the slot it starts in, then
 * programs the bytes (as the ports' flash_write callbacks do). Reads and writes outside it:
 * ARREST_ERR_RANGE.
 */
#ifndef ARREST_TEST_SIMFLASH_H
#define ARREST_TEST_SIMFLASH_H

#include <string.h>

#include "arrest/store.h"

typedef struct {
    uint8_t mem[2 * ARREST_STORE_SLOT];
    uint32_t writes; /* successful writes */
} simflash_t;

static inline void simflash_erase(simflash_t *f)
{
    memset(f->mem, 0xFF, sizeof(f->mem));
    f->writes = 0;
}

static inline arrest_err_t simflash_read(const simflash_t *f, uint32_t off, uint8_t *buf,
                                         size_t len)
{
    if (off > sizeof(f->mem) || len > sizeof(f->mem) - off) {
        return ARREST_ERR_RANGE;
    }
    memcpy(buf, f->mem + off, len);
    return ARREST_OK;
}

static inline arrest_err_t simflash_write(simflash_t *f, uint32_t off, const uint8_t *data,
                                          size_t len)
{
    uint32_t slot = off / ARREST_STORE_SLOT;
    if (slot > 1u || len > ARREST_STORE_SLOT - (off - slot * ARREST_STORE_SLOT)) {
        return ARREST_ERR_RANGE;
    }
    memset(f->mem + slot * ARREST_STORE_SLOT, 0xFF, ARREST_STORE_SLOT);
    memcpy(f->mem + off, data, len);
    f->writes++;
    return ARREST_OK;
}

#endif /* ARREST_TEST_SIMFLASH_H */
