/*
 * The radio MCU's clock seen from the controller MCU: offset and drift between the two
 * millisecond clocks, estimated over the serial link, with a guaranteed error bound.
 *
 * Every RSSI record carries the radio clock at reception (arrest_msg_rssi_t.timestamp_ms). To
 * bin a record at the antenna angle of that instant (arrest_scan_record_at()), the controller
 * needs the radio time in its own clock. It sends probes (TIME_REQ: its clock t_c when the probe
 * was first handed to the link); the radio answers each with TIME_RESP, adding its clock t_r when
 * the probe was delivered to it; the answer reaches the controller at its clock t_a.
 *
 * Bound of one probe (causality, docs/firmware.md): the radio read its clock after the probe was
 * sent and before the answer arrived, so the offset theta = radio - controller satisfies
 *     t_r - t_a - 1 < theta < t_r - t_c + 1     (ms; the 1s are the two clocks' 1 ms resolution)
 * whatever the link did in between: retransmissions, duplicates, queueing only widen the interval
 * (t_a - t_c grows), never make it wrong.
 * Between probes the clocks drift apart by at most cfg.drift_ppm (both crystals' tolerance), so
 * an interval known at t_ref still holds at t widened by drift_ppm * |t - t_ref| on each side.
 * Each new probe's interval is intersected with the widened current one: the bound is the
 * tightest the probes so far allow. An empty intersection means a clock jumped (the radio reset):
 * the estimate restarts from the new probe (counted in resets).
 * The drift is estimated from the interval's centre now and at the first probe after a (re)start,
 * at least ARREST_CLOCK_DRIFT_BASE_MS apart: drift_ppm_est, good to +-drift_ppm_err.
 * The offset itself does not use the drift estimate: with probes every 100 ms the drift moves it
 * by less than 0.02 ms between probes, far below the 1 ms resolution.
 *
 * Integer arithmetic only; no state outside the struct; no platform callbacks (times are
 * arguments). sizeof(arrest_clock_t) = 88 bytes on a 32-bit MCU.
 *
 * Options (override with -D):
 *   ARREST_CLOCK_DRIFT_PPM   default relative drift bound, ppm (200: two 50 ppm crystals, x 2)
 *   ARREST_CLOCK_MAX_RTT_MS  default longest probe round trip used, ms (500)
 *   ARREST_CLOCK_MAX_AGE_MS  default age beyond which the estimate is not used, ms (5000)
 *
 * Layer: firmware (uses core, CANE, CAST and the platform callbacks).
 */
#ifndef ARREST_CLOCK_H
#define ARREST_CLOCK_H

#include <stdint.h>

#include "arrest/proto.h"
#include "arrest/types.h"

#ifndef ARREST_CLOCK_DRIFT_PPM
#define ARREST_CLOCK_DRIFT_PPM 200
#endif
#ifndef ARREST_CLOCK_MAX_RTT_MS
#define ARREST_CLOCK_MAX_RTT_MS 500
#endif
#ifndef ARREST_CLOCK_MAX_AGE_MS
#define ARREST_CLOCK_MAX_AGE_MS 5000
#endif
/** Shortest baseline of the drift estimate, ms. */
#define ARREST_CLOCK_DRIFT_BASE_MS 10000u

#ifdef __cplusplus
extern "C" {
#endif

/** Clock estimator configuration. */
typedef struct {
    uint32_t drift_ppm;  /**< bound of the relative drift, ppm, 0..10000 */
    uint32_t max_rtt_ms; /**< answers with a longer round trip are ignored, 1..60000 */
    uint32_t max_age_ms; /**< older estimates are not used (invalid), 1..3600000 */
} arrest_clock_config_t;

#define ARREST_CLOCK_CONFIG_INIT                                                                  \
    { ARREST_CLOCK_DRIFT_PPM, ARREST_CLOCK_MAX_RTT_MS, ARREST_CLOCK_MAX_AGE_MS }

/** Counters. */
typedef struct {
    uint32_t probes;    /**< TIME_REQ made */
    uint32_t answers;   /**< TIME_RESP used */
    uint32_t ignored;   /**< TIME_RESP not used: round trip negative or above max_rtt_ms */
    uint32_t resets;    /**< inconsistent answers (a clock jumped): estimate restarted */
} arrest_clock_stats_t;

/** An interval of the offset radio - controller, and the controller time it holds at. */
typedef struct {
    int64_t lo_us;  /**< the offset is > lo_us (microseconds) at t_ms */
    int64_t hi_us;  /**< ... and < hi_us (kept in us so that the drift widening of a 100 ms
                         heartbeat, 0.02 ms, is not rounded up to 1 ms) */
    uint32_t t_ms;  /**< controller time of the interval */
} arrest_clock_interval_t;

/** The estimator. Caller-owned; initialise with arrest_clock_init(). */
typedef struct {
    arrest_clock_config_t cfg;
    arrest_clock_interval_t cur;    /**< the offset now (at cur.t_ms) */
    arrest_clock_interval_t anchor; /**< the interval at the drift baseline's start */
    int32_t drift_ppm_est;   /**< drift estimate, ppm (radio faster: positive); 0 until known */
    uint32_t drift_ppm_err;  /**< its bound, ppm (0 until known) */
    uint16_t seq;            /**< seq of the next probe */
    uint8_t valid;           /**< 1 once an answer was used */
    uint8_t drift_known;     /**< 1 once drift_ppm_est is */
    arrest_clock_stats_t stats;
} arrest_clock_t;

/**
 * @brief Initialise the estimator (no estimate yet).
 * @param[out] clk the estimator (zeroed on error)
 * @param[in]  cfg configuration, copied (NULL: ARREST_CLOCK_CONFIG_INIT)
 * @return ARREST_OK, ARREST_ERR_NULL, ARREST_ERR_PARAM (a field outside its range)
 */
arrest_err_t arrest_clock_init(arrest_clock_t *clk, const arrest_clock_config_t *cfg);

/**
 * @brief Make a probe (TIME_REQ) stamped now. Hand it to the link at once; if the link refuses it,
 *        make a new one later (an old stamp only widens the bound).
 * @param[in]  now_ms controller clock
 * @param[out] msg    the TIME_REQ
 * @return ARREST_OK, ARREST_ERR_NULL
 */
arrest_err_t arrest_clock_probe(arrest_clock_t *clk, uint32_t now_ms, arrest_msg_t *msg);

/**
 * @brief The radio's answer to a probe (TIME_RESP), received at now_ms.
 * @return ARREST_OK (used); ARREST_ERR_NULL; ARREST_ERR_RANGE (ignored: the echoed stamp is in
 *         the future or older than max_rtt_ms; counted in stats.ignored)
 */
arrest_err_t arrest_clock_answer(arrest_clock_t *clk, const arrest_msg_time_resp_t *resp,
                                 uint32_t now_ms);

/**
 * @brief Offset bounds at now_ms: lo < radio - controller < hi (ms), the drift widening applied.
 * @return ARREST_OK; ARREST_ERR_NULL; ARREST_ERR_STATE (no estimate, or older than max_age_ms)
 */
arrest_err_t arrest_clock_offset(const arrest_clock_t *clk, uint32_t now_ms, int32_t *lo_ms,
                                 int32_t *hi_ms);

/**
 * @brief A radio clock reading (e.g. an RSSI record's timestamp_ms) in controller time.
 * @param[in]  t_radio_ms the reading (the radio's clock was in [t_radio_ms, t_radio_ms + 1))
 * @param[in]  now_ms     controller clock now (for the age of the estimate)
 * @param[out] t_ms       the controller time of that instant, the centre of its interval
 * @param[out] err_ms     bound: the instant was within t_ms +- err_ms (may be NULL)
 * @return ARREST_OK; ARREST_ERR_NULL; ARREST_ERR_STATE (as arrest_clock_offset())
 */
arrest_err_t arrest_clock_to_local(const arrest_clock_t *clk, uint32_t t_radio_ms,
                                   uint32_t now_ms, uint32_t *t_ms, uint32_t *err_ms);

#ifdef __cplusplus
}
#endif

#endif /* ARREST_CLOCK_H */
