#!/bin/sh
# make-traces.sh: regenerate every shipped trace (traces/*.csv) exactly, with the built arrest-synth.
#
# Usage: scripts/make-traces.sh [OUTDIR]      (default OUTDIR: traces)
#   SYNTH=path/to/arrest-synth overrides the tool (default build/bin/arrest-synth; `make traces`
#   passes $(O)/bin/arrest-synth).
#
# The traces are synthetic (docs/channel-model.md), never measured. For each environment preset
# (open, hallway, office, home) this writes
#   <env>-track.csv   a tracking run with ground truth
#   <env>-sparse.csv  the same run (same seed, same geometry and RSSI draws) with heavy bursty loss
#   <env>-calib.csv   calibration sweeps at known distances, LOS (no NLOS stretches)
# and pattern-model.csv, the built-in antenna model at 1 degree. The commands are also listed in
# traces/README.md; each trace's first line repeats its full command.
set -eu

SYNTH=${SYNTH:-build/bin/arrest-synth}
OUT=${1:-traces}

if [ ! -x "$SYNTH" ]; then
    echo "make-traces: $SYNTH not found or not executable (run 'make tools')" >&2
    exit 1
fi
mkdir -p "$OUT"

# Tracking runs: 80 sweeps (80 s) each, to keep all traces together under ~5 MB.
SWEEPS=80
# Sparse sampling: about two thirds of the beacons lost, in bursts of ~30 degrees (1/0.06 steps);
# the clusters between them (~15 degrees, 1/0.12 steps) are smaller than the gaps.
SPARSE="--ge-p-gb 0.12 --ge-p-bg 0.06 --ge-loss-good 0.02 --ge-loss-bad 1"
# Calibration: 3 sweeps at each of six known distances, line of sight.
CALIB="--calib 1,2,3,4,6,8 --calib-sweeps 3 --nlos-enter 0"

"$SYNTH" --dump-pattern --pattern model -o "$OUT/pattern-model.csv"

seed=11
for env in open hallway office home; do
    # shellcheck disable=SC2086
    "$SYNTH" --env "$env" --seed "$seed" --sweeps "$SWEEPS" -o "$OUT/$env-track.csv"
    # shellcheck disable=SC2086
    "$SYNTH" --env "$env" --seed "$seed" --sweeps "$SWEEPS" $SPARSE -o "$OUT/$env-sparse.csv"
    # shellcheck disable=SC2086
    "$SYNTH" --env "$env" --seed "$((seed + 100))" $CALIB -o "$OUT/$env-calib.csv"
    seed=$((seed + 1))
done

# A calibration spin for arrest-pattern (docs/pattern.md): 8 revolutions of 75 beacons over 345
# degrees, alternating CCW/CW, the default asymmetric panel, multipath; the true pattern is
# `arrest-synth --spin --dump-pattern`.
"$SYNTH" --spin --seed 7 --revs 8 --samples 75 -o "$OUT/spin-calib.csv"
