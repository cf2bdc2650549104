/*
 * The tracker's observation side beyond the paper (docs/model.md, "Motion during the scan" and
 * "Robust filter"): the predicted motion over the scan, the sweep rewrite, the innovation gate and
 * the Leader's velocity. Internal to the library: called by tracker.c only.
 */
#ifndef ARREST_OBSERVE_H
#define ARREST_OBSERVE_H

#include "arrest/tracker.h"

/** Verdicts of arrest_observe_gate(). */
#define ARREST_OBSERVE_USE 0    /* the observation is used */
#define ARREST_OBSERVE_GATED 1  /* rejected: predict only */
#define ARREST_OBSERVE_REINIT 2 /* rejected after reinit_after periods without one: re-initialise */

/* alpha = theta^[n-1] - turn made: the last estimate's bearing after the turn, rad. */
arrest_real_t arrest_observe_prior_bearing(const arrest_tracker_t *trk);

/* The predicted relative motion over the last period (eq. (M1)), from the last posterior at -dt. */
void arrest_observe_motion(const arrest_tracker_t *trk, arrest_real_t v_f, arrest_motion_t *m);

/* Floor codes out, then (motion_comp, a timing, a state) the sweep referred to its mid-time:
 * fills m, res->t_obs_s, res->n_dropped, res->n_moved and the flags. ARREST_OK or why the sweep
 * gives no observation. */
arrest_err_t arrest_observe_rewrite(arrest_tracker_t *trk, arrest_sweep_t *sw,
                                    const arrest_sweep_timing_t *tm, arrest_real_t v_f,
                                    arrest_motion_t *m, arrest_tracker_result_t *res);

/* The gate (eq. (M5)) of the observation made at res->t_obs_s against m; sets res->nis. */
int arrest_observe_gate(const arrest_tracker_t *trk, const arrest_motion_t *m,
                        arrest_tracker_result_t *res);

/* A used observation: the Leader's velocity updated from it (eq. (M6)), then the observation moved
 * from t_obs to the decision instant (eq. (M4)). With reinit, the velocity is unknown (0). */
void arrest_observe_use(arrest_tracker_t *trk, arrest_motion_t *m, arrest_real_t v_f, int reinit,
                        arrest_tracker_result_t *res);

/* No velocity update this period: the estimate carried into the frame after the turn. */
void arrest_observe_carry(arrest_tracker_t *trk);

#endif /* ARREST_OBSERVE_H */
