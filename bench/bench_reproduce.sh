#!/bin/sh
# bench_reproduce.sh: the wall time of `make reproduce`'s whole study (scripts/reproduce.sh with
# the following behaviour's studies, JOBS jobs) against its target, 60 s on a 2-core machine; the
# report and the figures go to OUTDIR, not docs/, and are compared byte for byte with the
# committed docs/reproduction.md and docs/figures/ (they differ only when the tree changed a
# result and `make reproduce` was not run since). Prints wall and CPU time and the verdict.
#
# Usage: bench/bench_reproduce.sh EMU OUTDIR JOBS PYTHON     (from the repository's top)
# Exit status: 0 done (whatever the verdict); 1 the study failed.
set -eu
EMU=$1
OUT=$2
JOBS=$3
PY=$4
rm -rf "$OUT"
mkdir -p "$OUT"
t0=$(date +%s%N)
D=$OUT
if ! OUT=$D/results DOC=$D/reproduction.md FIG=$D/figures EMU=$EMU JOBS=$JOBS \
    PYTHON=$PY FOLLOW_STUDY=1 "$PY" -c '
import resource, subprocess, sys
rc = subprocess.call(["sh", "scripts/reproduce.sh"], stderr=open(sys.argv[1], "w"))
r = resource.getrusage(resource.RUSAGE_CHILDREN)
open(sys.argv[2], "w").write("%.1f\n" % (r.ru_utime + r.ru_stime))
sys.exit(rc)' "$D/reproduce.log" "$D/cpu.txt"; then
    echo "bench-reproduce: FAILED: scripts/reproduce.sh (log: $D/reproduce.log)"
    exit 1
fi
t1=$(date +%s%N)
ms=$(( (t1 - t0) / 1000000 ))
same=yes
cmp -s "$OUT/reproduction.md" docs/reproduction.md || same=no
nfig=0
for f in "$OUT"/figures/*; do
    nfig=$((nfig + 1))
    cmp -s "$f" "docs/figures/$(basename "$f")" || same=no
done
periods=$(grep -o '([0-9,]* emulated periods in all)' "$OUT/reproduction.md" | tr -dc 0-9)
verdict=met
[ "$ms" -le 60000 ] || verdict="NOT met"
if [ "$same" = yes ]; then
    same="the committed bytes"
else
    same="DIFFERENT from the committed ones (make reproduce rewrites them)"
fi
printf "bench-reproduce: the paper's studies (%s periods), then the following behaviour's\n" \
    "$periods"
printf 'bench-reproduce: %s jobs: %d.%d s wall, %s s of CPU\n' "$JOBS" $((ms / 1000)) \
    $((ms % 1000 / 100)) "$(cat "$OUT/cpu.txt")"
printf 'bench-reproduce: the report and %d figures %s; target <= 60 s wall: %s\n' "$nfig" "$same" \
    "$verdict"
