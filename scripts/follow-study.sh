#!/bin/sh
# follow-study.sh: the studies behind docs/reproduction.md, "Following behaviour" (the tracker's
# defaults: stand-off 1 m, hold, turn discipline, lost-Leader mode, filtered v_L^e; compared with
# the paper's tracker, --paper). Synthetic data: arrest-emulate on the shipped calibration traces.
# Writes the Markdown section on stdout; the JSON rows go to OUTDIR.
# Usage: scripts/follow-study.sh [EMU] [OUTDIR]   (defaults build/bin/arrest-emulate,
#        build/follow-study); RUNS and PERIODS (default 20 and 500) and JOBS (studies run at
#        once, default 2) in the environment.
set -eu
E=${1:-build/bin/arrest-emulate}
O=${2:-build/follow-study}
R="--runs ${RUNS:-20} --periods ${PERIODS:-500}"
S=optimistic,pragmatic,blended
mkdir -p "$O"
# one study per line, NAME ARGS... -> $O/NAME.json, JOBS at a time (default 2): each study's
# bytes do not depend on how many run beside it
for sc in snapshot concurrent; do
    for seed in 1 101; do
        for L in random stopgo straight blackout; do
            echo "$L-$sc-$seed -s $S $R --leader $L --scan $sc --seed $seed"
        done
        for L in random stopgo; do
            echo "paper-$L-$sc-$seed -s optimistic,pragmatic --paper $R --leader $L" \
                "--scan $sc --seed $seed"
        done
    done
    echo "stopgo-calm-$sc -s $S $R --leader stopgo --scan $sc --leader-turn-prob 0.1" \
        "--leader-reverse-prob 0 --leader-speed-min-frac 0.8"
    echo "stopgo-agile-$sc -s $S $R --leader stopgo --scan $sc --leader-turn-prob 0.6" \
        "--leader-max-turn-deg 180 --leader-reverse-prob 0.1"
    echo "stopgo-model-$sc -s $S $R --leader stopgo --scan $sc --channel model"
    echo "stopgo-office-$sc -s $S $R --leader stopgo --scan $sc --env office"
    echo "blackout-office-$sc -s $S $R --leader blackout --scan $sc --env office"
    for vl in 0.5 1 2 3 5; do
        echo "grid-$sc-$vl -s $S $R --scan $sc --vl-max $vl --vf-ratio 1.2:4:0.7"
    done
done > "$O/jobs.all"
# the longest (five settings each) first, for the cores
{ grep '^grid-' "$O/jobs.all"; grep -v '^grid-' "$O/jobs.all"; } > "$O/jobs"
export E O
xargs -P "${JOBS:-2}" -L 1 sh -c 'name=$1; shift
    "$E" "$@" > "$O/$name.json.tmp" && mv "$O/$name.json.tmp" "$O/$name.json"' sh < "$O/jobs"
python3 scripts/follow_report.py "$O"
