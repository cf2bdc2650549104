/*
 * Following behaviour of the tracker, an extension beyond the paper (docs/model.md, "Following
 * behaviour"): the Leader position/velocity filter behind the filtered v_L^e, the bearing limit of
 * the turn discipline, the lost-Leader counters and the final command (arrival and hold, dead band,
 * decaying speed, stop, search). Private to the tracker; uses only the tracker's types.
 */
#ifndef ARREST_FOLLOW_H
#define ARREST_FOLLOW_H

#include "arrest/tracker.h"

/* Start (or restart) the Leader filter at the observed position (d, theta in rad), velocity 0. */
void arrest_follow_start(arrest_follow_t *f, arrest_real_t d_m, arrest_real_t th_rad);

/* Carry the filter over one period: the Leader moved with its velocity, the TrackBot turned by
 * turn_rad and then drove v_f * dt along its new heading. */
void arrest_follow_predict(arrest_follow_t *f, arrest_real_t turn_rad, arrest_real_t v_f,
                           arrest_real_t dt);

/* Update with an observed position; alpha and beta of the configuration. */
void arrest_follow_update(arrest_follow_t *f, const arrest_tracker_config_t *c, arrest_real_t d_m,
                          arrest_real_t th_rad);

/* Filtered v_L^e along the line of sight (m/s, > 0 away) and its variance ((m/s)^2). */
void arrest_follow_vl(const arrest_follow_t *f, const arrest_tracker_config_t *c,
                      arrest_real_t *v_los, arrest_real_t *var);

/* The observed bearing to use: th_obs limited to within the motion model's reach of the prior
 * bearing th_prior (both rad) at prior distance d_prior, and to poor_turn_deg for a poor sweep
 * (aoa NULL: an external observation, never poor); not limited when it agrees with the last
 * observation, itself limited: two sweeps in a row outweigh the prior. */
arrest_real_t arrest_follow_bearing(arrest_follow_t *f, const arrest_tracker_config_t *c,
                                    const arrest_aoa_result_t *aoa,
                                    arrest_real_t th_obs, arrest_real_t th_prior,
                                    arrest_real_t d_prior);

/* Blended: the weight of Pragmatic in [0, 1] from the significance of the filtered Leader speed
 * (its magnitude over its standard deviation: 0 up to 1, 1 from 2). */
arrest_real_t arrest_follow_weight(const arrest_follow_t *f, const arrest_tracker_config_t *c);

/* Count this period's miss (or reset on a usable observation) and judge the Leader static. */
void arrest_follow_count(arrest_follow_t *f, const arrest_tracker_config_t *c, int obs_ok);

/* The final command: mode, hold and dead band from the posterior distance d_post (m) and the
 * bearing th_post (rad) the LQG would turn to; lead_m (m, >= 0) is how much nearer the Leader is
 * if it stopped when last observed (the stop-safe limit); *turn_rad and *v are the LQG's command,
 * changed in place. Returns the arrest_mode_t. */
uint32_t arrest_follow_command(arrest_follow_t *f, const arrest_tracker_config_t *c,
                               arrest_real_t d_post, arrest_real_t th_post, arrest_real_t lead_m,
                               arrest_real_t *turn_rad, arrest_real_t *v);

#endif /* ARREST_FOLLOW_H */
