/*
 * PRICE on the prototype: the movement translator (Section VI-A). The decision cycle that drives
 * it every period is arrest/cycle.h.
 *
 * Movement translator: a tracker command (turn_deg, v_f_cmd_mps for duration_s) becomes motor
 * on-times from a calibration:
 *   - rotation: skid steering at rot_duty (left side backwards for a counter-clockwise turn) for
 *     |turn| / rot_deg_per_s seconds, at most the rotation window (a 2 s pulse makes ~180 degrees,
 *     so rot_deg_per_s = 90);
 *   - translation: the distance v * duration_s driven within the translation window, at the
 *     speed v * duration_s / window; the duty for that speed comes from the piecewise-linear
 *     duty -> speed calibration (inverted). Above the fastest calibrated speed the distance is cut
 *     (ARREST_MOVE_SPEED_LIMITED); below the slowest non-zero calibrated speed, when the table
 *     does not start at (0, 0), the slowest speed is driven for a shorter time
 *     (ARREST_MOVE_SHORT_PULSE).
 *
 * Options (override with -D):
 *   ARREST_MOVE_CAL_MAX      points of the duty -> speed calibration table (default 8)
 *   ARREST_MOVE_OBSTACLE_MM  default obstacle distance, mm (100)
 *
 * Needs the platform callback motors_pwm (through the cycle).
 *
 * Layer: firmware (uses core, CAST's tracker result and the platform callbacks).
 */
#ifndef ARREST_MOVE_H
#define ARREST_MOVE_H

#include <stdint.h>

#include "arrest/platform.h"
#include "arrest/tracker.h"
#include "arrest/types.h"

#ifndef ARREST_MOVE_CAL_MAX
#define ARREST_MOVE_CAL_MAX 8
#endif
#ifndef ARREST_MOVE_OBSTACLE_MM
#define ARREST_MOVE_OBSTACLE_MM 100
#endif

#if ARREST_MOVE_CAL_MAX < 2 || ARREST_MOVE_CAL_MAX > 64
#error "ARREST_MOVE_CAL_MAX must be within 2..64"
#endif

#ifdef __cplusplus
extern "C" {
#endif

struct arrest_cycle_config; /* the decision cycle's windows: arrest/cycle.h */

/** Motor calibration of the chassis. */
typedef struct {
    arrest_real_t rot_deg_per_s; /**< chassis rotation rate at rot_duty, deg/s, > 0 (90) */
    int16_t rot_duty;            /**< duty of a rotation, permille, 1..1000 (1000) */
    uint16_t obstacle_mm;        /**< stop when the front range is below this, mm (100) */
    uint8_t n_points;            /**< points in the forward table, 2..ARREST_MOVE_CAL_MAX (2) */
    uint8_t reserved[3];
    /** forward table: duties, permille, strictly increasing, 0..1000 ({0, 1000}) */
    int16_t fwd_duty[ARREST_MOVE_CAL_MAX];
    /** forward table: speed at each duty, m/s, >= 0, strictly increasing ({0, 0.30}) */
    arrest_real_t fwd_speed_mps[ARREST_MOVE_CAL_MAX];
} arrest_move_calib_t;

/** Plan flags. */
#define ARREST_MOVE_TURN_LIMITED 0x01u  /**< the turn did not fit the rotation window: cut */
#define ARREST_MOVE_SPEED_LIMITED 0x02u /**< the distance needs more than the top speed: cut */
#define ARREST_MOVE_SHORT_PULSE 0x04u   /**< below the slowest calibrated speed: a shorter pulse */

/** Motor on-times for one period. */
typedef struct {
    uint32_t rot_on_ms;     /**< rotation pulse, ms (0: no rotation) */
    uint32_t fwd_on_ms;     /**< forward pulse, ms (0: no translation) */
    int16_t rot_duty;       /**< permille */
    int16_t fwd_duty;       /**< permille, both sides; negative: backwards */
    int8_t rot_dir;         /**< ARREST_DIR_CCW, ARREST_DIR_CW, 0 */
    uint8_t reserved[3];
    arrest_real_t turn_deg; /**< the turn this plan makes, degrees, counter-clockwise positive */
    arrest_real_t dist_m;   /**< the distance this plan drives, m; negative: backwards */
    uint32_t flags;         /**< ARREST_MOVE_* */
} arrest_move_plan_t;

/**
 * @brief The prototype's calibration (the defaults in the field comments).
 * @return ARREST_OK, ARREST_ERR_NULL
 */
arrest_err_t arrest_move_calib_default(arrest_move_calib_t *cal);

/**
 * @brief Check a calibration.
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_NONFINITE, ARREST_ERR_PARAM (a rule of the field
 *         comments broken)
 */
arrest_err_t arrest_move_calib_check(const arrest_move_calib_t *cal);

/**
 * @brief Forward speed at a duty: piecewise-linear in the table; 0 below the first duty, the top
 *        speed above the last; a negative duty drives backwards at minus the speed of its
 *        magnitude (reverse assumed as fast as forward).
 * @return the speed, m/s (0 for NULL)
 */
arrest_real_t arrest_move_speed(const arrest_move_calib_t *cal, int16_t duty);

/**
 * @brief Plan the motor on-times of one command.
 * @param[in]  cal        the calibration (checked)
 * @param[in]  cyc        the cycle timing (its windows bound the pulses)
 * @param[in]  turn_deg   chassis turn, degrees, counter-clockwise positive, finite
 * @param[in]  v_mps      speed the tracker asks for (0: no translation; negative: backwards,
 *                        the same plan with the duty negated)
 * @param[in]  duration_s for this long (the tracker's delta t), s, >= 0
 * @param[out] plan       the plan (a stop plan on error)
 * @return ARREST_OK; ARREST_ERR_NULL; ARREST_ERR_NONFINITE; ARREST_ERR_PARAM (calibration, or a
 *         zero translation window)
 */
arrest_err_t arrest_move_plan(const arrest_move_calib_t *cal, const struct arrest_cycle_config *cyc,
                              arrest_real_t turn_deg, arrest_real_t v_mps, arrest_real_t duration_s,
                              arrest_move_plan_t *plan);

/**
 * @brief arrest_move_plan() of a tracker command: res->turn_deg, res->v_f_cmd_mps for
 *        res->duration_s.
 * @return as arrest_move_plan()
 */
arrest_err_t arrest_move_plan_command(const arrest_move_calib_t *cal,
                                      const struct arrest_cycle_config *cyc,
                                      const arrest_tracker_result_t *res, arrest_move_plan_t *plan);

#ifdef __cplusplus
}
#endif

/* the decision cycle builds on the translator; code that includes this header gets both */
#include "arrest/cycle.h"

#endif /* ARREST_MOVE_H */
