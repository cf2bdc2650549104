#!/bin/sh
# bench_pattern.sh: arrest-pattern on a synthetic spin of REVS revolutions (75 samples each, the
# default spin channel): learning, the leave-one-revolution-out validation and the output, RUNS
# times; median wall-clock and CPU (user + sys) seconds. Usage: bench_pattern.sh BIN REVS RUNS TMPDIR
set -eu
BIN=$1
REVS=$2
RUNS=$3
T=$4
mkdir -p "$T"
"$BIN/arrest-synth" --spin --seed 5 --revs "$REVS" -o "$T/spin.csv"
for mode in known unknown; do
    : > "$T/times"
    i=0
    while [ "$i" -lt "$RUNS" ]; do
        /usr/bin/time -f "%e %U %S" -o "$T/t1" "$BIN/arrest-pattern" --bearing "$mode" \
            --calib "$T/spin.csv" --out "$T/p.csv" 2> /dev/null
        cat "$T/t1" >> "$T/times"
        i=$((i + 1))
    done
    wall=$(cut -d' ' -f1 "$T/times" | sort -n | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }')
    cpu=$(awk '{ print $2 + $3 }' "$T/times" | sort -n | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }')
    echo "arrest-pattern --bearing $mode, $REVS revolutions: median wall $wall s, median CPU $cpu s ($RUNS runs)"
done
