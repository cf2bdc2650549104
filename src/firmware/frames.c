/*
 * eq. (1) and theta_rel.
 */
#include "arrest/frames.h"

#include <stddef.h>

#include "../core/mathx.h"

void arrest_frame_to_global(const arrest_pose_t *f, arrest_real_t x_rel, arrest_real_t y_rel,
                            arrest_real_t *x, arrest_real_t *y)
{
    arrest_real_t c;
    arrest_real_t s;
    if (f == NULL) {
        return;
    }
    c = RCOS(f->theta_rot);
    s = RSIN(f->theta_rot);
    if (x != NULL) {
        *x = c * x_rel - s * y_rel + f->x;
    }
    if (y != NULL) {
        *y = s * x_rel + c * y_rel + f->y;
    }
}

void arrest_frame_to_local(const arrest_pose_t *f, arrest_real_t x, arrest_real_t y,
                           arrest_real_t *x_rel, arrest_real_t *y_rel)
{
    arrest_real_t c;
    arrest_real_t s;
    arrest_real_t dx;
    arrest_real_t dy;
    if (f == NULL) {
        return;
    }
    c = RCOS(f->theta_rot);
    s = RSIN(f->theta_rot);
    dx = x - f->x;
    dy = y - f->y;
    /* the rotation's inverse is its transpose */
    if (x_rel != NULL) {
        *x_rel = c * dx + s * dy;
    }
    if (y_rel != NULL) {
        *y_rel = -s * dx + c * dy;
    }
}

void arrest_frame_polar(arrest_real_t x_rel, arrest_real_t y_rel, arrest_real_t *d_m,
                        arrest_real_t *theta_rad)
{
    if (d_m != NULL) {
        *d_m = RSQRT(x_rel * x_rel + y_rel * y_rel);
    }
    if (theta_rad != NULL) {
        *theta_rad = arrest_wrap_rad(RATAN2(y_rel, x_rel));
    }
}
