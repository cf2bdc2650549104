#!/usr/bin/env python3
"""Independent reference for arrest-pattern (numpy only; shares no code with the C tool).

Learning: one penalised least-squares problem instead of the tool's kernel smoothing,
    y_i = c_r(i) + g(o_i) + e_i,   g on a 1-degree circular grid, linear between points,
    minimise  sum_i e_i^2 + lam * sum_k (g[k-1] - 2 g[k] + g[k+1])^2   (circular),
with lam chosen by leave-one-revolution-out prediction error over a grid, gaps filled by the
penalty itself (a periodic smoothing spline), maximum normalised to 0 dB.
Angle of arrival: eq. (8)-(11) of the paper written again from the text (200 bins of 1.8 degrees,
r' = r - max r, sum of squares, clustered weights 1/|Lambda|, blend lambda_a/mu_a on the circle).

Usage: pattern_ref.py CALIB.csv [MORE.csv ...]  -> JSON on stdout: lambda, the learnt pattern,
the per-revolution leave-one-out angle errors, and their mean/P90/max of absolute values.
Module use: load(), learn(), loo(), estimate(), angle_errors().
"""
import csv
import json
import math
import sys

import numpy as np

NG = 360            # learnt pattern grid, 1 degree
NB = 200            # sweep bins
STEP = 360.0 / NB
LAMBDAS = [10.0 ** e for e in range(0, 7)]


def wrap(x):
    return (np.asarray(x, dtype=float) + 180.0) % 360.0 - 180.0


def load(paths):
    """Revolutions as dicts: phi, beta, y (arrays), bearing (circular mean)."""
    revs = []
    for fi, path in enumerate(paths):
        with open(path, newline="") as f:
            rows = [r for r in f if r.strip() and not r.startswith("#")]
        rd = csv.DictReader(rows)
        cur = None
        for row in rd:
            key = (fi, int(row["sweep"]))
            if cur is None or cur["key"] != key:
                cur = {"key": key, "phi": [], "beta": [], "y": []}
                revs.append(cur)
            cur["phi"].append(float(row["angle_deg"]))
            cur["beta"].append(float(row["true_aoa_deg"]))
            cur["y"].append(float(row["rssi_dbm"]))
    out = []
    for r in revs:
        if len(r["y"]) < 20 or min(r["y"]) == max(r["y"]):
            continue
        phi, beta, y = (np.array(r[k]) for k in ("phi", "beta", "y"))
        b = np.radians(beta)
        mean = math.degrees(math.atan2(np.sin(b).sum(), np.cos(b).sum()))
        out.append({"phi": phi, "beta": beta, "y": y, "off": wrap(beta - phi),
                    "bearing": float(wrap(mean))})
    return out


def _interp_rows(off):
    x = (wrap(off) + 180.0) % 360.0
    k = np.floor(x).astype(int) % NG
    f = x - np.floor(x)
    return k, (k + 1) % NG, f


def learn(revs, lam):
    """Pattern (NG gains, max 0) and levels from the revolutions given."""
    nr = len(revs)
    n = NG + nr
    ata = np.zeros((n, n))
    aty = np.zeros(n)
    for j, r in enumerate(revs):
        k0, k1, f = _interp_rows(r["off"])
        cols = [k0, k1, np.full(len(f), NG + j)]
        vals = [1.0 - f, f, np.ones(len(f))]
        for ca, va in zip(cols, vals):
            aty += np.bincount(ca, weights=va * r["y"], minlength=n)
            for cb, vb in zip(cols, vals):
                np.add.at(ata, (ca, cb), va * vb)
    d = np.zeros((NG, NG))
    for k in range(NG):
        d[k, (k - 1) % NG] += 1.0
        d[k, k] -= 2.0
        d[k, (k + 1) % NG] += 1.0
    ata[:NG, :NG] += lam * d.T @ d
    ata[:NG, :NG] += 1e-9  # gauge: the constant shared by g and every level
    x = np.linalg.solve(ata, aty)
    g = x[:NG] - x[:NG].max()
    return g, x[NG:] + x[:NG].max()


def gain(g, off):
    k0, k1, f = _interp_rows(off)
    return g[k0] * (1.0 - f) + g[k1] * f


def choose_lambda(revs):
    if len(revs) < 2:
        return 1e3
    best = None
    for lam in LAMBDAS:
        sse = 0.0
        for i, r in enumerate(revs):
            g, _ = learn(revs[:i] + revs[i + 1:], lam)
            e = r["y"] - gain(g, r["off"])
            sse += float(((e - e.mean()) ** 2).sum())
        if best is None or sse < best[0]:
            best = (sse, lam)
    return best[1]


def clusters(valid):
    """Cluster size per valid bin, mean cluster and gap lengths (bins), on the circle."""
    size = np.zeros(NB)
    if valid.all():
        size[:] = NB
        return size, float(NB), 0.0
    start = int(np.argmin(valid))  # a missing bin: runs do not wrap past it
    runs, cur = [], [valid[start], 0, []]
    for t in range(NB):
        b = (start + t) % NB
        if valid[b] != cur[0]:
            runs.append(cur)
            cur = [valid[b], 0, []]
        cur[1] += 1
        cur[2].append(b)
    runs.append(cur)
    cl = [r for r in runs if r[0]]
    gaps = [r for r in runs if not r[0]]
    for r in cl:
        size[r[2]] = r[1]
    lam_a = np.mean([r[1] for r in cl]) if cl else 0.0
    mu_a = np.mean([r[1] for r in gaps]) if gaps else 0.0
    return size, float(lam_a), float(mu_a)


def estimate(phi, y, g):
    """Bearing by eq. (8)-(11) from samples at orientations phi, pattern g (NG grid)."""
    b = np.rint((wrap(phi) + 180.0) / STEP).astype(int) % NB
    s = np.bincount(b, weights=y, minlength=NB)
    c = np.bincount(b, minlength=NB)
    valid = c > 0
    r = np.where(valid, s / np.maximum(c, 1), 0.0)
    rp = r - r[valid].max()
    gb = np.interp(-180.0 + STEP * np.arange(NB), np.arange(-180, 181), np.append(g, g[0]))
    gb = np.round(gb * 256.0) / 256.0  # the library keeps the pattern on a 1/256 dB grid
    size, lam_a, mu_a = clusters(valid)
    k = np.nonzero(valid)[0]
    cand = np.arange(NB)
    gi = (cand[:, None] - k[None, :] + NB // 2) % NB
    sq = (rp[k][None, :] - gb[gi]) ** 2
    c1 = sq.mean(axis=1)
    w = 1.0 / size[k]
    c2 = (sq * w[None, :]).sum(axis=1) / w.sum()
    t1 = -180.0 + STEP * int(np.argmin(c1))
    if lam_a > mu_a:
        return t1
    t2 = -180.0 + STEP * int(np.argmin(c2))
    a = lam_a / mu_a
    return float(wrap(t2 + a * wrap(t1 - t2)))


def angle_errors(revs, g):
    return [float(wrap(estimate(wrap(r["bearing"] - r["off"]), r["y"], g) - r["bearing"]))
            for r in revs]


def loo(revs, lam):
    errs = []
    for i, r in enumerate(revs):
        g, _ = learn(revs[:i] + revs[i + 1:], lam)
        errs.append(angle_errors([r], g)[0])
    return errs


def summary(errs):
    a = np.sort(np.abs(errs))
    k = max(int(math.ceil(0.9 * len(a))) - 1, 0)
    return {"n": len(a), "mean_abs_deg": float(a.mean()), "p90_abs_deg": float(a[k]),
            "max_abs_deg": float(a[-1])}


def main(paths):
    revs = load(paths)
    lam = choose_lambda(revs)
    g, _ = learn(revs, lam)
    errs = loo(revs, lam) if len(revs) > 1 else []
    out = {"lambda": lam, "pattern": [float(v) for v in g], "loo_errors_deg": errs}
    if errs:
        out["loo"] = summary(errs)
    json.dump(out, sys.stdout)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main(sys.argv[1:])
