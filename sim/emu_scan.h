/*
 * arrest-emulate: a sweep from the calibration pool, every bin of a revolution at once: a
 * concurrent scan's geometry and path loss, every scan's floors and sums (docs/performance.md,
 * "Emulation: a revolution's bins at once"). The values are those of the per-bin computation bit
 * for bit: the same operations in the same order, selects instead of branches, and
 * libm's decision wherever a screened approximation of emu_fastmath.h is not certain. AVX2 (four
 * bins per instruction) on x86-64 CPUs that have it, portable loops elsewhere; emu_scan_select()
 * chooses, and test_emu_scan compares the two with each other and with the per-bin computation.
 */
#ifndef ARREST_SIM_EMU_SCAN_H
#define ARREST_SIM_EMU_SCAN_H

#include <stdint.h>

#include "arrest/arrest.h"

/** Both robots' straight segments over the revolution (the last period) */
typedef struct {
    double f0x, f0y, f0v; /* the TrackBot at the revolution's start (m), its speed (m/s) */
    double l0x, l0y, l0v; /* the Leader */
    double cf, sf;        /* cosine and sine of the TrackBot's heading */
    double cl, sl;        /* of the Leader's heading */
    double dt_s;          /* the revolution's duration */
    int odd;              /* 1: a clockwise revolution (an odd period: bin k at step N - k) */
} emu_scan_geo_t;

/**
 * @brief Choose the code: 0 the fastest this CPU runs, 1 the portable loops. Call it before
 *        any thread uses this module (arrest-emulate: at start, 1 when ARREST_EMU_PORTABLE is
 *        set). Without a call, the portable loops.
 */
void emu_scan_select(int portable);

/** @return 1 when the AVX2 code is in use, else 0 */
int emu_scan_simd(void);

/**
 * @brief Distance and relative-angle bin of every bin of the revolution: the robots at bin k's
 *        step time tau = ((j + 0.5) / N) dt, the Leader in the TrackBot's frame (x, y), then
 *        dk[k] = sqrt(x^2 + y^2) and rb[k] = emu_rel_bin_xy(y, x, k).
 * @param[out] dk, rb  ARREST_SWEEP_BINS entries each
 */
void emu_scan_geometry(const emu_scan_geo_t *g, double *dk, int *rb);

/** @brief lp[k] = eta10 * emu_log10_approx(ratio[k]) for the ARREST_SWEEP_BINS bins */
void emu_scan_pathloss(const double *ratio, double eta10, double *lp);

/**
 * @brief The received samples of the bins: where ok[k], r = floor((sv[k] - lp[k]) + sigma z[k]
 *        + 0.5), valid when r >= sens, rssi = min(r, sat); elsewhere (a lost slot) invalid with
 *        rssi 0. redo[k] = 1 where ok[k] but the floor lies within EMU_FLOOR_MARGIN of the sum
 *        (lp is approximate) or the sum outside (-1e9, 1e9): the caller decides those bins with
 *        libm's path loss.
 * @return the number of bins with redo[k] = 1
 */
int emu_scan_floor(const int *sv, const unsigned char *ok, const double *lp,
                   const double *z, double sigma, double sens, double sat, int *rssi,
                   unsigned char *valid, unsigned char *redo);

/**
 * @brief A sweep's sums and counts from one sample a bin at most (what arrest_sweep_add_bin()
 *        makes of them, without its checks): sum[k] = rssi[k] clamped to [lo, hi] where
 *        valid[k], else 0; count[k] = valid[k] (0 or 1).
 * @return the number of valid bins
 */
int emu_scan_fill(const int *rssi, const unsigned char *valid, int lo, int hi, int32_t *sum,
                  uint16_t *count);

#endif /* ARREST_SIM_EMU_SCAN_H */
