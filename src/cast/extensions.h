/*
 * The switches of the tracker's extensions beyond the paper (docs/model.md), on in the default
 * configuration, off in the paper's: stand-off, following behaviour, motion compensation, the
 * robust filter's gate and floor/saturation codes, the plausibility limit of v_F. Private to the
 * tracker (tracker.c, tracker_paper.c), inlined in each: one copy of the list, no call.
 */
#ifndef ARREST_EXTENSIONS_H
#define ARREST_EXTENSIONS_H

#include "arrest/tracker.h"

static inline void arrest_tracker_extensions(arrest_tracker_config_t *cfg, uint8_t on)
{
    cfg->standoff_m = on ? ARREST_R(1.0) : ARREST_R(0.0);
    cfg->follow = on;
    cfg->motion_comp = on;
    cfg->gate = on;
    cfg->drop_codes = on;
    cfg->v_f_limit_x = on ? ARREST_R(2.0) : ARREST_R(0.0);
}

#endif /* ARREST_EXTENSIONS_H */
