/*
 * arrest-emulate: the statistics of the following behaviour (docs/emulation.md, "Following
 * behaviour figures"): periods with the Leader stopped (settling, hold), with the Leader moving
 * (turns, distance to the stand-off) and the blackouts (reacquisition, drift).
 */
#ifndef ARREST_CLI_EMULATE_FOLLOW_H
#define ARREST_CLI_EMULATE_FOLLOW_H

#include <stddef.h>

#include "emulate_sim.h"
#include "stats.h"

#define EMU_SETTLE_TOL_M 0.3 /* |d - d*| of a settled TrackBot */
#define EMU_REACQ_PERIODS 5  /* reacquired within this many periods of the beacons' return */
#define EMU_REACQ_DEG 40.0   /* ... with a bearing error below this */

typedef struct {
    double standoff_m;
    double dt_s;
    double vf_max_mps;
    /* Leader stopped */
    long stop_periods;
    stats_vec_t settle; /* periods to settle, one per stop (censored at the stop's length) */
    long after;       /* stop periods from the settling one on */
    long within;      /* ... with |d - d*| <= EMU_SETTLE_TOL_M */
    long v_zero;      /* ... with a zero speed command */
    long turn45;      /* ... turning by more than 45 deg */
    int in_stop;
    long stop_k;
    int settled;
    /* Leader moving */
    long moving;
    long turn90;
    long turn90_ahead; /* ... of them with the Leader truly within 90 deg of the heading */
    double err_sum;
    /* blackouts */
    int in_dark;
    double drift_m;
    double max_drift_m;
    long events;
    long reacquired;
    long since;       /* periods since the beacons returned, -1: not waiting */
} emu_follow_t;

void emu_follow_reset(emu_follow_t *f, double standoff_m, double dt_s, double vf_max_mps);
void emu_follow_step(emu_follow_t *f, const emu_step_t *st);
/** Close what a run leaves open (a stop in progress, a reacquisition not yet decided); sorts
 *  the settling times. */
void emu_follow_end_run(emu_follow_t *f);
/** --pool: add a's events to p. @return 0, -1 out of memory */
int emu_follow_merge(emu_follow_t *p, const emu_follow_t *a);
void emu_follow_free(emu_follow_t *f);
/**
 * @brief The JSON members ,"standoff_m":..,"stopped":{..}|null,"moving":{..}|null,
 *        "blackout":{..}|null into buf.
 */
void emu_follow_json(const emu_follow_t *f, char *buf, size_t len);

#endif /* ARREST_CLI_EMULATE_FOLLOW_H */
