/*
 * Where the antenna points: stepping it and keeping its bin and twist.
 */
#include "arrest/antenna.h"

#include <string.h>

arrest_err_t arrest_antenna_init(arrest_antenna_t *ant, const arrest_platform_t *plat,
                                 uint16_t home_bin)
{
    if (ant == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(ant, 0, sizeof(*ant));
    if (arrest_platform_missing(plat, ARREST_PLAT_STEPPER) != 0u) {
        return ARREST_ERR_NULL;
    }
    if (home_bin >= ARREST_SWEEP_BINS) {
        return ARREST_ERR_RANGE;
    }
    ant->plat = plat;
    ant->bin = home_bin;
    ant->index_bin = ARREST_ANTENNA_NO_INDEX;
    return ARREST_OK;
}

arrest_err_t arrest_antenna_set_index(arrest_antenna_t *ant, uint16_t bin, uint8_t tol)
{
    if (ant == NULL || ant->plat == NULL) {
        return ARREST_ERR_NULL;
    }
    if (bin != ARREST_ANTENNA_NO_INDEX) {
        if (bin >= ARREST_SWEEP_BINS) {
            return ARREST_ERR_RANGE;
        }
        if (ant->plat->index_read == NULL) {
            return ARREST_ERR_NULL;
        }
        ant->index_level = (uint8_t)(ant->plat->index_read(ant->plat->user) != 0);
    }
    ant->index_bin = bin;
    ant->index_tol = tol;
    return ARREST_OK;
}

/* After a step: a rising edge of the index sensor is a sighting of the mark. */
static void index_check(arrest_antenna_t *ant)
{
    uint8_t lvl = (uint8_t)(ant->plat->index_read(ant->plat->user) != 0);
    if (lvl && !ant->index_level) {
        int32_t off = (int32_t)ant->bin - (int32_t)ant->index_bin;
        if (off >= ARREST_SWEEP_BINS / 2) {
            off -= ARREST_SWEEP_BINS;
        } else if (off < -(ARREST_SWEEP_BINS / 2)) {
            off += ARREST_SWEEP_BINS;
        }
        ant->index_seen++;
        ant->index_offset = (int16_t)off;
        ant->index_drift = (uint8_t)(off > (int32_t)ant->index_tol ||
                                     off < -(int32_t)ant->index_tol);
        ant->index_drifts += ant->index_drift;
    }
    ant->index_level = lvl;
}

arrest_err_t arrest_antenna_step(arrest_antenna_t *ant, int dir, uint32_t n)
{
    uint32_t i;
    if (ant == NULL || ant->plat == NULL) {
        return ARREST_ERR_NULL;
    }
    if (dir != ARREST_DIR_CCW && dir != ARREST_DIR_CW) {
        return ARREST_ERR_PARAM;
    }
    if (n == 0) {
        return ARREST_OK;
    }
    if (ant->dir != dir) {
        ant->plat->stepper_dir(ant->plat->user, dir);
        ant->dir = (int8_t)dir;
    }
    for (i = 0; i < n; i++) {
        ant->plat->stepper_step(ant->plat->user);
        if (dir == ARREST_DIR_CCW) {
            ant->bin = (uint16_t)((ant->bin + 1u) % (uint32_t)ARREST_SWEEP_BINS);
            ant->twist++;
        } else {
            ant->bin = (uint16_t)((ant->bin + (uint32_t)ARREST_SWEEP_BINS - 1u) %
                                  (uint32_t)ARREST_SWEEP_BINS);
            ant->twist--;
        }
        ant->steps++;
        if (ant->index_bin != ARREST_ANTENNA_NO_INDEX) {
            index_check(ant);
        }
    }
    return ARREST_OK;
}

int arrest_antenna_next_dir(const arrest_antenna_t *ant, int preferred)
{
    if (ant != NULL && ant->twist > 0) {
        return ARREST_DIR_CW;
    }
    if (ant != NULL && ant->twist < 0) {
        return ARREST_DIR_CCW;
    }
    return (preferred == ARREST_DIR_CW) ? ARREST_DIR_CW : ARREST_DIR_CCW;
}
