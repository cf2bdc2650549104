#!/bin/sh
# arrest-replay --threads: a trace read in parts by several threads gives the output, the messages
# and the exit status of one thread, on good traces and on bad ones (errors in every part, rows
# going backwards across parts, comments, CRLF, a missing last end of line, a cut file).
# ARREST_TRACE_PART makes the parts small (a few sweeps, or less than one) so that a small trace
# has hundreds of them. Usage: test/cli/test_replay_threads.sh BINDIR
set -u
BIN=${1:?usage: test_replay_threads.sh BINDIR}
R="$BIN/arrest-replay"
T=$(mktemp -d /tmp/arrest-replay-threads.XXXXXX)
trap 'rm -rf "$T"' EXIT
fails=0
pass=0

# same FILE NAME ARGS...: --threads 0 against --threads 3 with parts of $PART bytes
same() {
    f=$1
    name=$2
    shift 2
    "$R" --threads 0 "$@" "$f" > "$T/a.out" 2> "$T/a.err"
    ra=$?
    ARREST_TRACE_PART=$PART "$R" --threads 3 "$@" "$f" > "$T/b.out" 2> "$T/b.err"
    rb=$?
    if [ "$ra" != "$rb" ] || ! cmp -s "$T/a.out" "$T/b.out" || ! cmp -s "$T/a.err" "$T/b.err"; then
        echo "FAIL: $name (parts of $PART bytes): exit $ra / $rb; stderr: $(head -c 200 "$T/a.err") / $(head -c 200 "$T/b.err")"
        fails=$((fails + 1))
    else
        pass=$((pass + 1))
    fi
}

# field K (1-based) of data line L replaced by V
edit() {
    awk -F, -v L="$1" -v K="$2" -v V="$3" 'BEGIN { OFS = "," } NR == L && !/^#/ { $K = V } { print }' \
        "$T/t.csv" > "$T/e.csv"
}

"$BIN/arrest-synth" --env office --sweeps 120 --seed 5 > "$T/t.csv" || { echo "FAIL: arrest-synth"; exit 1; }
n=$(wc -l < "$T/t.csv")
for PART in 1024 9000 70000; do
    same "$T/t.csv" "good trace" --eta 2 --pref -40
    same "$T/t.csv" "good trace, truth, JSON Lines" --eta 2 --pref -40 --truth --format jsonl
    same "$T/t.csv" "good trace, paper" --paper --eta 2 --pref -40 --truth
done
# the first rows of a few sweeps: with parts of 1024 bytes (less than a sweep) each sweep is a
# part of its own, and a row there that goes backwards is the first of its part
starts=$(awk -F, '!/^#/ && NR > 1 && $2 != p { if (++k % 37 == 2) printf "%d ", NR } { p = $2 }' \
    "$T/t.csv")
PART=1024
for L in $starts; do
    edit "$L" 1 0.0000
    same "$T/e.csv" "t_s backwards at line $L, a sweep's first row" --eta 2 --pref -40
    edit "$L" 2 0
    same "$T/e.csv" "sweep id backwards at line $L, a sweep's first row" --eta 2 --pref -40
done
PART=9000
for L in 9 $((n / 7)) $((n / 3)) $((n / 2)) $((n - 40)) "$n"; do
    edit "$L" 4 x
    same "$T/e.csv" "bad rssi_dbm at line $L" --eta 2 --pref -40
    edit "$L" 1 0.0000
    same "$T/e.csv" "t_s backwards at line $L" --eta 2 --pref -40
    edit "$L" 2 0
    same "$T/e.csv" "sweep id backwards at line $L" --eta 2 --pref -40
    awk -v L="$L" 'NR == L { print "# a comment"; print "" } { print }' "$T/t.csv" > "$T/e.csv"
    same "$T/e.csv" "comment and blank line at $L" --eta 2 --pref -40 --truth
done
sed 's/$/\r/' "$T/t.csv" > "$T/e.csv"
same "$T/e.csv" "CRLF" --eta 2 --pref -40 --truth
head -c -1 "$T/t.csv" > "$T/e.csv"
same "$T/e.csv" "no end of line after the last row" --eta 2 --pref -40
head -c $(($(wc -c < "$T/t.csv") * 2 / 3)) "$T/t.csv" > "$T/e.csv"
same "$T/e.csv" "cut in a row" --eta 2 --pref -40
awk -F, 'BEGIN { OFS = "," } /^#/ { print; next } { print $3, $1, $10, $2, $4, $5, $6, $7, $8, $9 }' \
    "$T/t.csv" > "$T/e.csv"
same "$T/e.csv" "another column order" --eta 2 --pref -40 --truth
# the same output as the trace's own one-thread replay, also without the test's part size
"$R" --threads 2 --eta 2 --pref -40 "$T/t.csv" > "$T/c.out" 2>&1
"$R" --threads 0 --eta 2 --pref -40 "$T/t.csv" > "$T/d.out" 2>&1
if cmp -s "$T/c.out" "$T/d.out"; then pass=$((pass + 1)); else echo "FAIL: small file"; fails=$((fails + 1)); fi

echo "test_replay_threads: $pass passed, $fails failed"
[ "$fails" -eq 0 ]
