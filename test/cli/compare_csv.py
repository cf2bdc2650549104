#!/usr/bin/env python3
"""Compare two arrest-replay CSV outputs field by field with a tolerance.

Usage: compare_csv.py EXPECTED ACTUAL [ABS_TOL] [REL_TOL]
Integer columns and the header must match exactly; real columns within ABS_TOL + REL_TOL*|expected|
(angles compared on the circle). Exit 0 when equal within tolerance, 1 otherwise (first
differences printed).
"""
import csv
import sys


def main():
    exp_path, act_path = sys.argv[1], sys.argv[2]
    abs_tol = float(sys.argv[3]) if len(sys.argv) > 3 else 1e-3
    rel_tol = float(sys.argv[4]) if len(sys.argv) > 4 else 1e-5
    with open(exp_path) as f:
        exp = list(csv.reader(f))
    with open(act_path) as f:
        act = list(csv.reader(f))
    if not exp or not act or exp[0] != act[0]:
        print("%s: header differs from %s" % (act_path, exp_path))
        return 1
    if len(exp) != len(act):
        print("%s: %d rows, expected %d" % (act_path, len(act) - 1, len(exp) - 1))
        return 1
    header = exp[0]
    bad = 0
    for i, (re_, ra) in enumerate(zip(exp[1:], act[1:]), start=2):
        for name, x, y in zip(header, re_, ra):
            if x == y:
                continue
            try:
                fx, fy = float(x), float(y)
            except ValueError:
                fx = fy = None
            if fx is None:
                ok = False
            else:
                d = abs(fx - fy)
                if name.endswith("_deg"):
                    d = abs((fx - fy + 180.0) % 360.0 - 180.0)
                ok = d <= abs_tol + rel_tol * abs(fx) and name not in ("sweep", "n_valid", "n_clusters", "flags", "obs_err")
            if not ok:
                if bad < 10:
                    print("%s:%d: %s = %s, expected %s" % (act_path, i, name, y, x))
                bad += 1
    if bad:
        print("%s: %d field(s) differ from %s beyond %g + %g*|x|" % (act_path, bad, exp_path, abs_tol, rel_tol))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
