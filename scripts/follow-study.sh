#!/bin/sh
# follow-study.sh: the studies behind docs/reproduction.md, "Following behaviour" (the tracker's
# defaults: stand-off 1 m, hold, turn discipline, lost-Leader mode, filtered v_L^e; compared with
# the paper's tracker, --paper). Synthetic data: arrest-emulate on the shipped calibration traces.
# Writes the Markdown section on stdout; the JSON rows go to OUTDIR.
# Usage: scripts/follow-study.sh [EMU] [OUTDIR]   (defaults build/bin/arrest-emulate,
#        build/follow-study); RUNS and PERIODS (default 20 and 500) in the environment.
set -eu
E=${1:-build/bin/arrest-emulate}
O=${2:-build/follow-study}
R="--runs ${RUNS:-20} --periods ${PERIODS:-500}"
S=optimistic,pragmatic,blended
mkdir -p "$O"
for sc in snapshot concurrent; do
    for seed in 1 101; do
        for L in random stopgo straight blackout; do
            "$E" -s $S $R --leader $L --scan $sc --seed $seed > "$O/$L-$sc-$seed.json"
        done
        for L in random stopgo; do
            "$E" -s optimistic,pragmatic --paper $R --leader $L --scan $sc --seed $seed \
                > "$O/paper-$L-$sc-$seed.json"
        done
    done
    "$E" -s $S $R --leader stopgo --scan $sc --leader-turn-prob 0.1 --leader-reverse-prob 0 \
        --leader-speed-min-frac 0.8 > "$O/stopgo-calm-$sc.json"
    "$E" -s $S $R --leader stopgo --scan $sc --leader-turn-prob 0.6 --leader-max-turn-deg 180 \
        --leader-reverse-prob 0.1 > "$O/stopgo-agile-$sc.json"
    "$E" -s $S $R --leader stopgo --scan $sc --channel model > "$O/stopgo-model-$sc.json"
    "$E" -s $S $R --leader stopgo --scan $sc --env office > "$O/stopgo-office-$sc.json"
    "$E" -s $S $R --leader blackout --scan $sc --env office > "$O/blackout-office-$sc.json"
    for vl in 0.5 1 2 3 5; do
        "$E" -s $S $R --scan $sc --vl-max $vl --vf-ratio 1.2:4:0.7 > "$O/grid-$sc-$vl.json"
    done
done
python3 scripts/follow_report.py "$O"
