#!/usr/bin/python3
"""The estimator a researcher would write with numpy instead of the library: eq. (8)-(11), the
weighted method with the sum of squares (the library's default), every sweep of a batch at once,
the circular correlations by FFT (float64). Used by bench_host as the peer measured in the same
run; not part of the library.

Usage: aoa_numpy_peer.py FILE REPS
FILE (written by bench_host): int32 N, int32 B, float64 g[N] (the pattern, dB),
float64 mean[B][N] (bin means, dBm; NaN where missing), float64 ref[B] (the reference's estimates).
Prints: sweeps/s of one timed run of REPS passes over the batch, then how many of the B estimates
equal the reference's (to 1e-3 degree) and B.
"""
import sys
import time

import numpy as np


def runs_on_circle(m):
    """Length of the circular run of valid bins each valid bin is in (0 where missing)."""
    b, n = m.shape
    mm = np.concatenate([m, m, np.zeros((b, 1), dtype=bool)], axis=1).ravel()
    starts = mm & ~np.concatenate([[False], mm[:-1]])
    rid = np.cumsum(starts)
    lens = np.bincount(rid, weights=mm)
    per = (lens[rid] * mm).reshape(b, 2 * n + 1)
    # a run that wraps round the end is whole in one of the two copies of each bin
    return np.minimum(np.maximum(per[:, :n], per[:, n:2 * n]), n)


def wrap(x):
    return (x + 180.0) % 360.0 - 180.0


def estimate(mean, gf, g2f, n):
    m = ~np.isnan(mean)
    nv = m.sum(axis=1)
    r = np.where(m, mean - np.nanmax(mean, axis=1, keepdims=True), 0.0)  # eq. (8)
    runs = runs_on_circle(m)
    w = np.where(m, 1.0 / np.maximum(runs, 1), 0.0)
    mf = m.astype(float)
    ncl = np.maximum((m & ~np.roll(m, 1, axis=1)).sum(axis=1), 1)
    ncl = np.where(nv == n, 1, ncl)
    fr, fm = np.fft.rfft(r), np.fft.rfft(mf)
    fwr, fw = np.fft.rfft(w * r), np.fft.rfft(w)
    # c[b] = sum_k w_k (r_k - g[(b - k + N/2) mod N])^2, a circular convolution shifted by N/2
    c1 = np.fft.irfft(-2.0 * fr * gf + fm * g2f, n) + (r * r).sum(axis=1, keepdims=True)
    c2 = np.fft.irfft(-2.0 * fwr * gf + fw * g2f, n) + (w * r * r).sum(axis=1, keepdims=True)
    c1 = np.roll(c1, -(n // 2), axis=1) / nv[:, None]                     # eq. (9)
    c2 = np.roll(c2, -(n // 2), axis=1) / w.sum(axis=1, keepdims=True)   # eq. (10)
    step = 360.0 / n
    t1 = -180.0 + step * np.argmin(c1, axis=1)
    t2 = -180.0 + step * np.argmin(c2, axis=1)
    lam = nv / ncl
    mu = (n - nv) / ncl
    both = ~(lam > mu)
    a = np.where(both, lam / np.where(mu > 0, mu, 1.0), 1.0)
    return np.where(both, wrap(t2 + a * wrap(t1 - t2)), t1)               # eq. (11)


def main():
    path, reps = sys.argv[1], int(sys.argv[2])
    with open(path, "rb") as f:
        n, b = (int(x) for x in np.fromfile(f, dtype=np.int32, count=2))
        g = np.fromfile(f, dtype=np.float64, count=n)
        mean = np.fromfile(f, dtype=np.float64, count=n * b).reshape(b, n)
        ref = np.fromfile(f, dtype=np.float64, count=b)
    gf, g2f = np.fft.rfft(g), np.fft.rfft(g * g)  # the pattern's spectra: computed once
    est = estimate(mean, gf, g2f, n)
    t0 = time.perf_counter()
    for _ in range(reps):
        est = estimate(mean, gf, g2f, n)
    dt = time.perf_counter() - t0
    agree = int(np.sum(np.abs(wrap(est - ref)) < 1e-3))
    print("%.0f %d %d" % (reps * b / dt, agree, b))


if __name__ == "__main__":
    main()
