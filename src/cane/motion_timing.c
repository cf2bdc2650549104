/*
 * The timing of a sweep's samples, for the code that takes the sweep (firmware, emulator): one
 * revolution's timing and a bin's sample time (in their own module: the tracker only reads the
 * timing it is given).
 */
#include "arrest/motion.h"

#include <string.h>

#include "../core/mathx.h"

#define NB ARREST_SWEEP_BINS

arrest_err_t arrest_motion_timing_revolution(arrest_sweep_timing_t *tm, arrest_real_t duration_s,
                                             arrest_real_t end_s, uint16_t first_bin, int dir)
{
    if (tm == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(tm, 0, sizeof(*tm));
    if (!arrest_isfinite(duration_s) || !arrest_isfinite(end_s)) {
        return ARREST_ERR_NONFINITE;
    }
    if (duration_s < ARREST_R(0.0) || first_bin >= NB || (dir != 1 && dir != -1)) {
        return ARREST_ERR_PARAM;
    }
    tm->step_s = duration_s / (arrest_real_t)NB;
    tm->t_first_s = end_s - duration_s + ARREST_R(0.5) * tm->step_s;
    tm->first_bin = first_bin;
    tm->dir = (int8_t)dir;
    return ARREST_OK;
}

arrest_real_t arrest_motion_bin_time(const arrest_sweep_timing_t *tm, uint32_t bin)
{
    uint32_t b = bin % NB;
    uint32_t j = tm->dir > 0 ? (b + NB - tm->first_bin) % NB : (tm->first_bin + NB - b) % NB;
    return tm->t_first_s + (arrest_real_t)j * tm->step_s;
}
