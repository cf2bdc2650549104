/*
 * libarrest: everything in one include.
 *
 * Layer: api (the umbrella header of every portable layer; applications only, never src/).
 */
#ifndef ARREST_ARREST_H
#define ARREST_ARREST_H

#include "arrest/aoa.h"
#include "arrest/config.h"
#include "arrest/distance.h"
#include "arrest/frames.h"
#include "arrest/gains.h"
#include "arrest/hdlc.h"
#include "arrest/link.h"
#include "arrest/lqg.h"
#include "arrest/move.h"
#include "arrest/pattern.h"
#include "arrest/platform.h"
#include "arrest/proto.h"
#include "arrest/ranging.h"
#include "arrest/rng.h"
#include "arrest/scan.h"
#include "arrest/speed.h"
#include "arrest/sweep.h"
#include "arrest/tracker.h"
#include "arrest/types.h"

/* ARREST_VERSION: arrest/types.h */

#endif /* ARREST_ARREST_H */
