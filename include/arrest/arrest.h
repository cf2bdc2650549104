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
#include "arrest/cycle.h"
#include "arrest/pattern.h"
#include "arrest/platform.h"
#include "arrest/proto.h"
#include "arrest/ranging.h"
#include "arrest/rng.h"
#include "arrest/antenna.h"
#include "arrest/scan.h"
#include "arrest/store.h"
#include "arrest/speed.h"
#include "arrest/sweep.h"
#include "arrest/tracker.h"
#include "arrest/types.h"

/* ARREST_VERSION: arrest/types.h */

/* Every program that includes this header references the ABI symbol of its configuration
 * (arrest/types.h): linking it against a library built otherwise fails, naming the cause.
 * Define ARREST_NO_ABI_GUARD to leave it out (not recommended). */
#if defined(__GNUC__) && !defined(ARREST_NO_ABI_GUARD)
static const int *const arrest_abi_guard_ __attribute__((used)) = &ARREST_ABI_SYMBOL;
#endif

#endif /* ARREST_ARREST_H */
