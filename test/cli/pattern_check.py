#!/usr/bin/env python3
"""Numerical checks of arrest-pattern against the true pattern and against the independent
reference (pattern_ref.py). Synthetic spins from arrest-synth --spin; every figure printed.

Usage: pattern_check.py BIN_DIR WORK_DIR
Targets (docs/pattern.md, "Accuracy"):
  1. asymmetric pattern, 4 revolutions of 75 samples, the default spin channel (345 degrees per
     revolution, alternating, 2 dB shadowing, loss, duplicates, yaw noise) without multipath
     (with it: printed, not asserted): over seeds, the learnt pattern's RMS error over the
     main lobe (+-60 deg) is <= 1 dB (mean over seeds), and the angle error on an independent
     20-revolution spin with the learnt pattern is within 1 deg (mean) of the error with the
     true pattern (both measured by the reference's own correlation, not the tool's);
  2. leave-one-revolution-out angle error (mean) not above the reference's by more than 1 deg
     (printed either way), over pattern
     shapes and seeds, on realistic spins (6 revolutions; sparse and partial-coverage variants);
  3. --bearing unknown: the revolutions' learnt bearings equal the true ones up to one rotation,
     within the angle error of one revolution with the true pattern (RMS against mean).
"""
import json
import os
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pattern_ref as ref  # noqa: E402

BIN, WORK = sys.argv[1], sys.argv[2]
FAIL = []


def run(*args):
    return subprocess.run(list(args), capture_output=True, text=True, check=True)


def shape(name):
    """Pattern shapes beyond arrest-synth's built-in ones, as pattern files."""
    if name in ("asym", "model"):
        return name
    x = np.arange(-180, 181)
    spec = {"narrow": (16, 20, [(-13, 60, 10), (-16, -75, 10)], -20),
            "wide": (45, 55, [(-10, 150, 20)], -12),
            "asym2": (40, 26, [(-8, -95, 15)], -16)}[name]
    sd = np.where(x < 0, spec[0], spec[1])
    p = np.exp(-0.5 * (x / sd) ** 2) + 10 ** (spec[3] / 10)
    for a, c, w in spec[2]:
        p += 10 ** (a / 10) * np.exp(-0.5 * ((x - c) / w) ** 2)
    g = 10 * np.log10(p)
    g -= g.max()
    path = os.path.join(WORK, name + ".csv")
    with open(path, "w") as f:
        f.write("angle_deg,gain_db\n")
        f.writelines("%d,%.3f\n" % (a, v) for a, v in zip(x, g))
    return path


def read_pattern(text):
    rows = [ln.split(",") for ln in text.splitlines() if ln and ln[0] not in "#a"]
    a = np.array([float(r[0]) for r in rows])
    g = np.array([float(r[1]) for r in rows])
    return np.interp(np.arange(-180, 180), a, g, period=360)


def spin(pat, seed, path, *extra):
    run(BIN + "/arrest-synth", "--spin", "--pattern", pat, "--seed", str(seed), "-o", path, *extra)


def learn(calib, *extra):
    out = os.path.join(WORK, "learnt.csv")
    rep = os.path.join(WORK, "report.json")
    run(BIN + "/arrest-pattern", "--calib", calib, "--out", out, "--report", rep, *extra)
    with open(out) as f, open(rep) as r:
        return read_pattern(f.read()), json.load(r)


def rms_main_lobe(g, gt):
    m = np.abs(np.arange(-180, 180)) <= 60
    return float(np.sqrt(np.mean((g[m] - gt[m]) ** 2)))


def target_synthetic(seeds, channel, asserted):
    gt = read_pattern(run(BIN + "/arrest-synth", "--spin", "--dump-pattern").stdout)
    rms, el, et = [], [], []
    for s in seeds:
        calib = os.path.join(WORK, "calib-%d.csv" % s)
        test = os.path.join(WORK, "test-%d.csv" % s)
        spin("asym", s, calib, "--revs", "4", "--samples", "75", *channel)
        spin("asym", s + 1000, test, "--revs", "20", "--samples", "75", *channel)
        g, _ = learn(calib)
        revs = ref.load([test])
        rms.append(rms_main_lobe(g, gt))
        el.append(np.mean(np.abs(ref.angle_errors(revs, g))))
        et.append(np.mean(np.abs(ref.angle_errors(revs, gt))))
    rms, el, et = np.array(rms), np.array(el), np.array(et)
    print("target 1: asym, 4 x 75 samples, %s, seeds %d..%d: main-lobe RMS error mean %.2f dB "
          "(min %.2f, max %.2f); angle error on 20 independent revolutions: learnt %.2f deg, "
          "true %.2f deg (difference of means %+.2f; per seed %+.2f .. %+.2f)%s"
          % (" ".join(channel) or "default channel", seeds[0], seeds[-1], rms.mean(), rms.min(),
             rms.max(), el.mean(), et.mean(), el.mean() - et.mean(), (el - et).min(),
             (el - et).max(), "" if asserted else " [reported, not asserted]"))
    if not asserted:
        return
    if rms.mean() > 1.0:
        FAIL.append("target 1: main-lobe RMS error %.2f dB > 1 dB" % rms.mean())
    if abs(el.mean() - et.mean()) > 1.0:
        FAIL.append("target 1: angle error with the learnt pattern %.2f vs true %.2f deg"
                    % (el.mean(), et.mean()))


def target_reference(cases, asserted):
    diffs = []
    for name, seed, extra in cases:
        calib = os.path.join(WORK, "ref-%s-%d.csv" % (name, seed))
        spin(shape(name), seed, calib, "--revs", "6", *extra)
        _, rep = learn(calib)
        out = json.loads(run(sys.executable, os.path.join(os.path.dirname(ref.__file__),
                                                          "pattern_ref.py"), calib).stdout)
        tool, mine = rep["loo"]["mean_abs_deg"], out["loo"]["mean_abs_deg"]
        diffs.append(tool - mine)
        print("target 2: %-6s seed %d %-28s LOO mean |error| tool %.2f deg, reference %.2f deg "
              "(lambda %g): %+.2f" % (name, seed, " ".join(extra) or "(default spin)", tool, mine,
                                      out["lambda"], tool - mine))
        if asserted and tool - mine > 1.0:  # better than the reference by any amount is fine
            FAIL.append("target 2: %s seed %d: tool %.2f vs reference %.2f deg"
                        % (name, seed, tool, mine))
    d = np.array(diffs)
    print("target 2: tool - reference over %d cases: mean %+.2f, min %+.2f, max %+.2f deg%s"
          % (len(d), d.mean(), d.min(), d.max(), "" if asserted else " [reported, not asserted]"))


def target_unknown(seeds, channel, asserted):
    """Unknown bearing: the revolutions' learnt bearings must agree with the true ones up to one
    common rotation, at least as well as the correlation with the true pattern finds a single
    revolution's bearing (aligning a revolution is that estimation with every sweep's help)."""
    gt = read_pattern(run(BIN + "/arrest-synth", "--spin", "--dump-pattern").stdout)
    rms, spread, single = [], [], []
    for s in seeds:
        calib = os.path.join(WORK, "unk-%d.csv" % s)
        spin("asym", s, calib, "--revs", "4", "--drift-deg", "20", *channel)
        g, rep = learn(calib, "--bearing", "unknown")
        revs = ref.load([calib])
        d = ref.wrap(np.array([r["bearing_deg"] for r in rep["revolutions"]]) -
                     np.array([r["bearing"] for r in revs]))
        d = ref.wrap(d - d[0])
        d = ref.wrap(d - d.mean())
        spread.append(float(np.sqrt(np.mean(d ** 2))))
        single.append(float(np.mean(np.abs(ref.angle_errors(revs, gt)))))
        rms.append(rms_main_lobe(g, gt))
    print("target 3: --bearing unknown, asym, 4 revolutions, bearing drifting 20 deg (std) "
          "between them, %s, seeds %d..%d: alignment error %.2f deg RMS (max %.2f) against a "
          "single revolution's error with the true pattern %.2f deg; main-lobe RMS error mean "
          "%.2f dB (max %.2f)%s" % (" ".join(channel) or "default channel", seeds[0], seeds[-1],
                                    np.mean(spread), np.max(spread), np.mean(single), np.mean(rms),
                                    np.max(rms), "" if asserted else " [reported, not asserted]"))
    if asserted and np.mean(spread) > np.mean(single):
        FAIL.append("target 3: alignment %.2f deg worse than one revolution's %.2f deg"
                    % (np.mean(spread), np.mean(single)))


def main():
    os.makedirs(WORK, exist_ok=True)
    # the targets hold for the spin without multipath; with the default multipath (random phase
    # per revolution, 4 revolutions do not average it out) the figures are printed
    target_synthetic(list(range(31, 39)), ("--rays", "none"), True)
    target_synthetic(list(range(31, 39)), (), False)
    cases = [(n, s, ()) for n in ("asym", "model", "narrow", "asym2") for s in (41, 42)]
    cases += [("asym", 43, ("--samples", "50", "--coverage-deg", "300")),
              ("model", 45, ("--first-rev", "cw", "--drift-deg", "30"))]
    target_reference(cases, True)
    # a harsher channel than the measured data described: a -6 dB ray inside the main lobe
    target_reference([("asym", 44, ("--rays", "-6:60,-9:-120", "--sigma-db", "3"))], False)
    target_unknown(list(range(51, 55)), ("--rays", "none"), True)
    target_unknown(list(range(51, 55)), (), False)
    for f in FAIL:
        print("FAIL: " + f)
    return 1 if FAIL else 0


if __name__ == "__main__":
    sys.exit(main())
