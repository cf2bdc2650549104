#!/bin/sh
# bench_replay.sh: arrest-replay end to end (target 4): a synthetic trace of SWEEPS sweeps
# read from a file, CSV written to /dev/null, RUNS timed runs, each also with --threads 0 (the
# trace read by one thread); the previous version (the tools of
# git revision BASE_REV, built once from `git archive` into OUT/base-REV) is timed alternately in
# the same run, so that the ratio means something on a shared machine. Prints medians, sweeps/s,
# rows/s, the ratio and the verdict against 60,000 sweeps/s (the second round's target; the first
# round's was 20,000), and the peak RSS of one run. Then the same sweeps in the columns
# arrest-record writes (t_s to the millisecond, sweep, angle_deg, rssi_dbm: what a recorded trace
# holds), timed the same way against the previous version, and its output with one reader thread
# and with two compared byte for byte.
#
# Usage: bench/bench_replay.sh BINDIR OUTDIR SWEEPS RUNS [BASE_REV]   (BASE_REV "" = no baseline)
set -eu
BIN=$1
OUT=$2
N=$3
RUNS=$4
REV=${5:-}
TRACE=$OUT/replay-$N.csv
mkdir -p "$OUT"
if [ ! -s "$TRACE" ]; then
    echo "bench-replay: generating $N sweeps (arrest-synth, open environment, synthetic)"
    "$BIN/arrest-synth" --env open --sweeps "$N" --seed 7 > "$TRACE.tmp"
    mv "$TRACE.tmp" "$TRACE"
fi
rows=$(wc -l < "$TRACE")
REC=$OUT/replay-$N-recorder.csv
if [ ! -s "$REC" ]; then
    echo "bench-replay: the same sweeps in the recorder's columns (t_s to the ms; $REC)"
    awk -F, '/^#/ { print; next }
        !h { print "t_s,sweep,angle_deg,rssi_dbm"; h = 1; next }
        { printf "%.3f,%s,%s,%s\n", $1, $2, $3, $4 }' "$TRACE" > "$REC.tmp"
    mv "$REC.tmp" "$REC"
fi
BASE=""
if [ -n "$REV" ]; then
    BASE=$(BENCH_PREFIX=bench-replay sh "$(dirname "$0")/base_tool.sh" "$OUT" "$REV" arrest-replay)
fi
ms() { s=$(date +%s%N); "$@" > /dev/null; e=$(date +%s%N); echo $(( (e - s) / 1000000 )); }
: > "$OUT/replay-times.txt"
i=0
while [ $i -lt "$RUNS" ]; do
    t_new=$(ms "$BIN/arrest-replay" --eta 2 --pref -40 "$TRACE")
    t_one=$(ms "$BIN/arrest-replay" --threads 0 --eta 2 --pref -40 "$TRACE")
    t_base=-
    if [ -n "$BASE" ]; then
        t_base=$(ms "$BASE" --eta 2 --pref -40 "$TRACE")
    fi
    echo "$t_new $t_base $t_one" >> "$OUT/replay-times.txt"
    i=$((i + 1))
done
# the threads change nothing: the whole output of both, byte for byte
"$BIN/arrest-replay" --eta 2 --pref -40 --truth "$TRACE" > "$OUT/replay-out-2.csv" 2>&1
"$BIN/arrest-replay" --threads 0 --eta 2 --pref -40 --truth "$TRACE" > "$OUT/replay-out-1.csv" 2>&1
if cmp -s "$OUT/replay-out-2.csv" "$OUT/replay-out-1.csv"; then
    echo "bench-replay: output and --truth summary with 2 reader threads and with one: the same bytes"
    rm -f "$OUT/replay-out-2.csv" "$OUT/replay-out-1.csv"
else
    echo "bench-replay: FAILED: the output with 2 reader threads differs from one thread's ($OUT/replay-out-*.csv)"
    exit 1
fi
# the recorder's columns, alternating with the previous version (no turn_deg column: --no-turns)
: > "$OUT/replay-rec-times.txt"
i=0
while [ $i -lt "$RUNS" ]; do
    t_new=$(ms "$BIN/arrest-replay" --no-turns --eta 2 --pref -40 "$REC")
    t_base=-
    if [ -n "$BASE" ]; then
        t_base=$(ms "$BASE" --no-turns --eta 2 --pref -40 "$REC")
    fi
    echo "$t_new $t_base" >> "$OUT/replay-rec-times.txt"
    i=$((i + 1))
done
"$BIN/arrest-replay" --no-turns --eta 2 --pref -40 "$REC" > "$OUT/replay-rec-2.csv" 2>&1
"$BIN/arrest-replay" --threads 0 --no-turns --eta 2 --pref -40 "$REC" > "$OUT/replay-rec-1.csv" 2>&1
if ! cmp -s "$OUT/replay-rec-2.csv" "$OUT/replay-rec-1.csv"; then
    echo "bench-replay: FAILED: the recorder's columns: the output with 2 reader threads differs from one thread's ($OUT/replay-rec-*.csv)"
    exit 1
fi
rm -f "$OUT/replay-rec-2.csv" "$OUT/replay-rec-1.csv"
# the median of a[1..k], for both reports
MEDIAN='function median(a, k,   i, j, t) {
    for (i = 1; i <= k; i++) for (j = i + 1; j <= k; j++) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
    return (k % 2) ? a[(k + 1) / 2] : (a[k / 2] + a[k / 2 + 1]) / 2 }
'
rss=-
if [ -x /usr/bin/time ]; then
    rss=$( { /usr/bin/time -f '%M' "$BIN/arrest-replay" --eta 2 --pref -40 "$TRACE" > /dev/null; } 2>&1 | tail -1)
fi
awk -v n="$N" -v rows="$rows" -v rev="$REV" -v rss="$rss" "$MEDIAN"'
    { nw[NR] = $1; one[NR] = $3; ro[NR] = $3 / $1; if ($2 != "-") { bs[++nb] = $2; rt[nb] = $2 / $1 } }
    END {
        m = median(nw, NR)
        printf "bench-replay: %d sweeps, %d rows (synthetic), CSV to /dev/null: median %d ms over %d runs = %.0f sweeps/s, %.2f M rows/s; peak RSS %s kB; target >= 60000 sweeps/s: %s\n", \
            n, rows, m, NR, n / (m / 1000.0), rows / (m / 1000.0) / 1e6, rss, (n / (m / 1000.0) >= 60000) ? "met" : "NOT met"
        mo = median(one, NR)
        printf "bench-replay: the same with --threads 0 (one thread), alternating: median %d ms = %.0f sweeps/s; the default (2 reader threads) is %.2fx (median of per-run ratios %.2fx)\n", \
            mo, n / (mo / 1000.0), mo / m, median(ro, NR)
        if (nb > 0) {
            mb = median(bs, nb)
            printf "bench-replay: previous version (%s), alternating: median %d ms = %.0f sweeps/s; ratio %.2fx (median of per-run ratios %.2fx)\n", \
                rev, mb, n / (mb / 1000.0), mb / m, median(rt, nb)
        }
    }' "$OUT/replay-times.txt"
awk -v n="$N" -v rev="$REV" "$MEDIAN"'
    { nw[NR] = $1; if ($2 != "-") { bs[++nb] = $2; rt[nb] = $2 / $1 } }
    END {
        m = median(nw, NR)
        printf "bench-replay: the recorder'"'"'s columns (t_s,sweep,angle_deg,rssi_dbm), --no-turns: median %d ms = %.0f sweeps/s; the same bytes with one reader thread\n", \
            m, n / (m / 1000.0)
        if (nb > 0) {
            mb = median(bs, nb)
            printf "bench-replay: previous version (%s) on them, alternating: median %d ms = %.0f sweeps/s; ratio %.2fx (median of per-run ratios %.2fx)\n", \
                rev, mb, n / (mb / 1000.0), mb / m, median(rt, nb)
        }
    }' "$OUT/replay-rec-times.txt"
