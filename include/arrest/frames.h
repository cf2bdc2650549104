/*
 * Frames of reference (Section III, eq. (1)): the global frame R_G and the TrackBot's local frame
 * R_F[n] (origin at the TrackBot, x axis along its forward direction, counter-clockwise angles).
 * For tools, emulation and tests; the tracker itself works only in R_F.
 *
 * Layer: firmware (uses core, CANE, CAST and the platform callbacks).
 */
#ifndef ARREST_FRAMES_H
#define ARREST_FRAMES_H

#include "arrest/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A TrackBot pose in R_G: position (m) and theta_rot, the orientation of R_F in R_G (rad). */
typedef struct {
    arrest_real_t x;
    arrest_real_t y;
    arrest_real_t theta_rot;
} arrest_pose_t;

/** @brief eq. (1): a point given in R_F (x_rel, y_rel) to R_G. NULL outputs are skipped. */
void arrest_frame_to_global(const arrest_pose_t *f, arrest_real_t x_rel, arrest_real_t y_rel,
                            arrest_real_t *x, arrest_real_t *y);

/** @brief Inverse of eq. (1): a point in R_G to R_F. NULL outputs are skipped. */
void arrest_frame_to_local(const arrest_pose_t *f, arrest_real_t x, arrest_real_t y,
                           arrest_real_t *x_rel, arrest_real_t *y_rel);

/**
 * @brief theta_rel = atan2(y_rel, x_rel) (the paper's arctan(y/x), with the quadrant kept) and
 *        d = ||X_L^rel||_2.
 * @param[out] d_m       distance (may be NULL)
 * @param[out] theta_rad bearing in [-pi, pi) (may be NULL)
 */
void arrest_frame_polar(arrest_real_t x_rel, arrest_real_t y_rel, arrest_real_t *d_m,
                        arrest_real_t *theta_rad);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_FRAMES_H */
