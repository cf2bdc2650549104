/*
 * The paper's forms that the default tracker does not call, in a module of their own so that a
 * firmware image running the defaults does not carry them: the paper's configuration of the
 * tracker (Sections V, VII-B, IX-E: the defaults with every extension beyond the paper switched
 * off) and eq. (13) with the Leader's reference point on the x axis (the tracker calls the general
 * form, arrest_speed_pragmatic_xy).
 */
#include "arrest/speed.h"
#include "arrest/tracker.h"

#include <string.h>

#include "extensions.h"

arrest_err_t arrest_tracker_config_paper(arrest_tracker_config_t *cfg, arrest_strategy_t strategy)
{
    arrest_err_t err = arrest_tracker_config_default(cfg, strategy);
    if (err != ARREST_OK) {
        return err;
    }
    if (strategy == ARREST_STRATEGY_BLENDED) {
        memset(cfg, 0, sizeof(*cfg));
        return ARREST_ERR_PARAM; /* not in the paper */
    }
    arrest_tracker_extensions(cfg, 0);
    return ARREST_OK;
}

arrest_err_t arrest_speed_pragmatic(arrest_real_t d_m, arrest_real_t theta_rad, arrest_real_t d_e,
                                    arrest_real_t v_f, arrest_real_t dt, arrest_speed_obs_t *out)
{
    return arrest_speed_pragmatic_xy(d_m, theta_rad, d_e, ARREST_R(0.0), v_f, dt, out);
}
