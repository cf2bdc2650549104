/*
 * libarrest compile-time configuration.
 *
 * Every option below can be overridden with -D on the compiler command line; the defaults
 * reproduce the ARREST prototype (Ghosh, Tran, Krishnamachari, IEEE TMC 2019).
 *
 *   ARREST_USE_DOUBLE       define (to anything) to make arrest_real_t a double (default float)
 *   ARREST_SWEEP_BINS       antenna orientations per 360 degree sweep (default 200, 1.8 degrees
 *                           per step, the Nema 17 stepper of Table I). Must be even, 4..1024.
 *   ARREST_RSSI_MIN_DBM     smallest RSSI the library accepts (default -127 dBm)
 *   ARREST_RSSI_MAX_DBM     largest RSSI the library accepts (default 20 dBm)
 *   ARREST_AOA_MIN_VALID    fewest valid samples an angle estimate needs (default 2)
 *   ARREST_AOA_MARGIN_BINS  half-width, in bins, of the window around the best angle that the
 *                           "margin" quality figure excludes when it looks for a runner-up
 *                           (default ARREST_SWEEP_BINS / 10, i.e. 36 degrees at 200 bins)
 *   ARREST_MPC_MAX_K        largest window of the Multipath Angle Correction trigger (default 8)
 *   ARREST_V_LIMIT_MPS      largest own speed the tracker accepts, m/s (default 100): beyond it a
 *                           reported speed is an error, not a speed, and would overflow the state
 *   ARREST_D_LIMIT_M        largest distance observation the tracker uses, m (default 10000):
 *                           beyond it (an absurd calibration, a garbage observation) the period is
 *                           predict-only
 *   ARREST_CALIB_MIN_D_RATIO  calibration sweeps closer than this distance ratio form no pair
 *                           (default 1.1)
 *   ARREST_ETA_MAX          largest path-loss exponent a calibration may yield (default 10)
 *
 * Layer: core (uses libc/libm only).
 */
#ifndef ARREST_CONFIG_H
#define ARREST_CONFIG_H

#ifndef ARREST_SWEEP_BINS
#define ARREST_SWEEP_BINS 200
#endif

#if (ARREST_SWEEP_BINS % 2) != 0 || ARREST_SWEEP_BINS < 4 || ARREST_SWEEP_BINS > 1024
#error "ARREST_SWEEP_BINS must be even and within 4..1024"
#endif

/** Angular step between two bins, degrees. */
#define ARREST_SWEEP_STEP_DEG (360.0 / (double)ARREST_SWEEP_BINS)

#ifndef ARREST_RSSI_MIN_DBM
#define ARREST_RSSI_MIN_DBM (-127)
#endif
#ifndef ARREST_RSSI_MAX_DBM
#define ARREST_RSSI_MAX_DBM 20
#endif

#ifndef ARREST_AOA_MIN_VALID
#define ARREST_AOA_MIN_VALID 2
#endif

#ifndef ARREST_AOA_MARGIN_BINS
#define ARREST_AOA_MARGIN_BINS (ARREST_SWEEP_BINS / 10)
#endif

#ifndef ARREST_MPC_MAX_K
#define ARREST_MPC_MAX_K 8
#endif

#ifndef ARREST_V_LIMIT_MPS
#define ARREST_V_LIMIT_MPS 100.0
#endif

#ifndef ARREST_D_LIMIT_M
#define ARREST_D_LIMIT_M 10000.0
#endif

/* Calibration (arrest_eta_pairwise): two sweeps whose distances differ by less than this ratio
 * form no pair (10 %: at eta 2 their powers differ by 0.8 dB, below the sweep-mean noise, and
 * the pair's eta is noise divided by a near-zero log); an estimate above ARREST_ETA_MAX is not a
 * path-loss exponent (free space 2, obstructed indoor links up to about 6). */
#ifndef ARREST_CALIB_MIN_D_RATIO
#define ARREST_CALIB_MIN_D_RATIO 1.1
#endif

#ifndef ARREST_ETA_MAX
#define ARREST_ETA_MAX 10.0
#endif

#endif /* ARREST_CONFIG_H */
