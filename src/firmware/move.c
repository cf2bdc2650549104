/*
 * PRICE: the movement translator (command -> motor on-times), Section VI-A.
 */
#include "arrest/move.h"
#include "arrest/cycle.h"

#include <string.h>

#include "../core/mathx.h"


arrest_err_t arrest_move_calib_default(arrest_move_calib_t *cal)
{
    if (cal == NULL) {
        return ARREST_ERR_NULL;
    }
    memset(cal, 0, sizeof(*cal));
    /* Section VI-A: one 2 s pulse turns the chassis by about 180 degrees */
    cal->rot_deg_per_s = ARREST_R(90.0);
    cal->rot_duty = ARREST_DUTY_FULL;
    cal->obstacle_mm = ARREST_MOVE_OBSTACLE_MM;
    /* top speed 30 cm/s (Section VI-A), assumed linear in the duty until measured */
    cal->n_points = 2;
    cal->fwd_duty[0] = 0;
    cal->fwd_speed_mps[0] = ARREST_R(0.0);
    cal->fwd_duty[1] = ARREST_DUTY_FULL;
    cal->fwd_speed_mps[1] = ARREST_R(0.30);
    return ARREST_OK;
}

arrest_err_t arrest_move_calib_check(const arrest_move_calib_t *cal)
{
    uint32_t i;
    if (cal == NULL) {
        return ARREST_ERR_NULL;
    }
    if (!arrest_isfinite(cal->rot_deg_per_s)) {
        return ARREST_ERR_NONFINITE;
    }
    if (cal->n_points < 2u || cal->n_points > ARREST_MOVE_CAL_MAX ||
        !(cal->rot_deg_per_s > ARREST_R(0.0)) || cal->rot_duty < 1 ||
        cal->rot_duty > ARREST_DUTY_FULL) {
        return ARREST_ERR_PARAM;
    }
    for (i = 0; i < cal->n_points; i++) {
        if (!arrest_isfinite(cal->fwd_speed_mps[i])) {
            return ARREST_ERR_NONFINITE;
        }
        if (cal->fwd_duty[i] < 0 || cal->fwd_duty[i] > ARREST_DUTY_FULL ||
            cal->fwd_speed_mps[i] < ARREST_R(0.0)) {
            return ARREST_ERR_PARAM;
        }
        if (i > 0 && (cal->fwd_duty[i] <= cal->fwd_duty[i - 1] ||
                      !(cal->fwd_speed_mps[i] > cal->fwd_speed_mps[i - 1]))) {
            return ARREST_ERR_PARAM;
        }
    }
    return ARREST_OK;
}

/* The forward table at a duty >= 0 (cal checked by the caller). */
static arrest_real_t forward_speed(const arrest_move_calib_t *cal, int16_t duty)
{
    uint32_t i;
    uint32_t n = cal->n_points;
    if (duty < cal->fwd_duty[0]) {
        return ARREST_R(0.0); /* below the first point the motors do not turn the wheels */
    }
    if (duty >= cal->fwd_duty[n - 1u]) {
        return cal->fwd_speed_mps[n - 1u];
    }
    for (i = 1; i < n; i++) {
        if (duty < cal->fwd_duty[i]) {
            arrest_real_t d0 = (arrest_real_t)cal->fwd_duty[i - 1u];
            arrest_real_t d1 = (arrest_real_t)cal->fwd_duty[i];
            arrest_real_t f = ((arrest_real_t)duty - d0) / (d1 - d0);
            return cal->fwd_speed_mps[i - 1u] +
                   f * (cal->fwd_speed_mps[i] - cal->fwd_speed_mps[i - 1u]);
        }
    }
    return cal->fwd_speed_mps[n - 1u];
}

arrest_real_t arrest_move_speed(const arrest_move_calib_t *cal, int16_t duty)
{
    if (cal == NULL || cal->n_points < 2u || cal->n_points > ARREST_MOVE_CAL_MAX) {
        return ARREST_R(0.0);
    }
    if (duty < 0) {
        /* backwards: as fast as forwards at the same duty (assumed, docs/firmware.md) */
        return -forward_speed(cal, duty < -ARREST_DUTY_FULL ? (int16_t)ARREST_DUTY_FULL
                                                             : (int16_t)-duty);
    }
    return forward_speed(cal, duty);
}

/* The inverse of arrest_move_speed on the table, rounded to a whole permille (v within the
 * table's speeds). */
static int16_t duty_for_speed(const arrest_move_calib_t *cal, arrest_real_t v)
{
    uint32_t n = cal->n_points;
    uint32_t i;
    for (i = 1; i < n; i++) {
        if (v <= cal->fwd_speed_mps[i]) {
            arrest_real_t v0 = cal->fwd_speed_mps[i - 1u];
            arrest_real_t v1 = cal->fwd_speed_mps[i];
            arrest_real_t d0 = (arrest_real_t)cal->fwd_duty[i - 1u];
            arrest_real_t d1 = (arrest_real_t)cal->fwd_duty[i];
            arrest_real_t d = d0 + (v - v0) / (v1 - v0) * (d1 - d0);
            return (int16_t)RFLOOR(d + ARREST_R(0.5));
        }
    }
    return cal->fwd_duty[n - 1u];
}

/* ms of a duration in seconds, rounded, capped at cap (x >= 0). */
static uint32_t to_ms(arrest_real_t s, uint32_t cap)
{
    arrest_real_t ms = s * ARREST_R(1000.0);
    if (!(ms < (arrest_real_t)cap)) {
        return cap;
    }
    return (uint32_t)(ms + ARREST_R(0.5));
}

static void stop_plan(arrest_move_plan_t *plan)
{
    memset(plan, 0, sizeof(*plan));
}

arrest_err_t arrest_move_plan(const arrest_move_calib_t *cal, const arrest_cycle_config_t *cyc,
                              arrest_real_t turn_deg, arrest_real_t v_mps, arrest_real_t duration_s,
                              arrest_move_plan_t *plan)
{
    arrest_err_t err;
    arrest_real_t a;
    arrest_real_t dist;
    arrest_real_t win_s;
    uint32_t n;
    if (plan == NULL) {
        return ARREST_ERR_NULL;
    }
    stop_plan(plan);
    if (cal == NULL || cyc == NULL) {
        return ARREST_ERR_NULL;
    }
    err = arrest_move_calib_check(cal);
    if (err != ARREST_OK) {
        return err;
    }
    if (!arrest_isfinite(turn_deg) || !arrest_isfinite(v_mps) || !arrest_isfinite(duration_s)) {
        return ARREST_ERR_NONFINITE;
    }
    if (cyc->translate_ms == 0u) {
        return ARREST_ERR_PARAM;
    }
    n = cal->n_points;

    /* rotation: on-time = |turn| / rate, within the window */
    a = RFABS(turn_deg);
    if (a > ARREST_R(0.0)) {
        arrest_real_t need_ms = a / cal->rot_deg_per_s * ARREST_R(1000.0);
        plan->rot_on_ms = to_ms(a / cal->rot_deg_per_s, cyc->rotate_ms);
        if (need_ms > (arrest_real_t)cyc->rotate_ms + ARREST_R(0.5)) {
            plan->flags |= ARREST_MOVE_TURN_LIMITED;
        }
        if (plan->rot_on_ms > 0u) {
            plan->rot_dir = (int8_t)((turn_deg > ARREST_R(0.0)) ? ARREST_DIR_CCW : ARREST_DIR_CW);
            plan->rot_duty = cal->rot_duty;
            plan->turn_deg = (arrest_real_t)plan->rot_dir * cal->rot_deg_per_s *
                             ((arrest_real_t)plan->rot_on_ms * ARREST_R(0.001));
        }
    }

    /* translation: the distance of the command, within the window; a negative speed backs the
     * chassis away (the same plan, both sides' duties negated) */
    dist = (v_mps != ARREST_R(0.0) && duration_s > ARREST_R(0.0)) ? RFABS(v_mps) * duration_s
                                                                   : ARREST_R(0.0);
    win_s = (arrest_real_t)cyc->translate_ms * ARREST_R(0.001);
    if (dist > ARREST_R(0.0)) {
        arrest_real_t v_need = dist / win_s;
        arrest_real_t v_top = cal->fwd_speed_mps[n - 1u];
        arrest_real_t v_low = cal->fwd_speed_mps[0];
        if (v_need >= v_top) {
            if (v_need > v_top * ARREST_R(1.0001)) {
                plan->flags |= ARREST_MOVE_SPEED_LIMITED;
            }
            plan->fwd_duty = cal->fwd_duty[n - 1u];
            plan->fwd_on_ms = cyc->translate_ms;
        } else if (v_low > ARREST_R(0.0) && v_need < v_low) {
            /* slower than the motors go: the slowest speed, for a shorter time */
            plan->flags |= ARREST_MOVE_SHORT_PULSE;
            plan->fwd_duty = cal->fwd_duty[0];
            plan->fwd_on_ms = to_ms(dist / v_low, cyc->translate_ms);
        } else {
            plan->fwd_duty = duty_for_speed(cal, v_need);
            plan->fwd_on_ms = cyc->translate_ms;
        }
        plan->dist_m = arrest_move_speed(cal, plan->fwd_duty) *
                       ((arrest_real_t)plan->fwd_on_ms * ARREST_R(0.001));
        if (plan->dist_m <= ARREST_R(0.0)) {
            plan->fwd_duty = 0; /* rounded into the dead zone: no translation */
            plan->fwd_on_ms = 0;
            plan->dist_m = ARREST_R(0.0);
        } else if (v_mps < ARREST_R(0.0)) {
            plan->fwd_duty = (int16_t)-plan->fwd_duty;
            plan->dist_m = -plan->dist_m;
        }
    }
    return ARREST_OK;
}

arrest_err_t arrest_move_plan_command(const arrest_move_calib_t *cal,
                                      const arrest_cycle_config_t *cyc,
                                      const arrest_tracker_result_t *res, arrest_move_plan_t *plan)
{
    if (res == NULL) {
        if (plan != NULL) {
            stop_plan(plan);
        }
        return ARREST_ERR_NULL;
    }
    return arrest_move_plan(cal, cyc, res->turn_deg, res->v_f_cmd_mps, res->duration_s, plan);
}
