/*
 * What distance.c and calib.c share. Private to src/cane/.
 *
 * Layer: CANE (uses core).
 */
#ifndef ARREST_CANE_DISTANCE_PRIV_H
#define ARREST_CANE_DISTANCE_PRIV_H

#include "arrest/distance.h"

/* ARREST_OK, ARREST_ERR_NONFINITE or ARREST_ERR_PARAM (eta or d_ref not > 0) for a path-loss
 * model. */
arrest_err_t arrest_pathloss_check(const arrest_pathloss_t *pl);

#endif
