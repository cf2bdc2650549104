#!/bin/sh
# run.sh: run the libFuzzer targets of test/fuzz (docs/reliability.md). mk/fuzz.mk calls it.
#
# Usage: test/fuzz/run.sh --bin DIR --work DIR [--seconds S] [--smoke] [--known] TARGET...
#
#   For each TARGET (trace, pattern, calib, gains, link, tracker, lcmlog):
#   1. replay every input under test/fuzz/regressions/TARGET/ (crashes found and fixed before):
#      any failure fails the run;
#   2. fuzz for S seconds (default 60) from the seed corpus test/fuzz/corpus/TARGET/ plus the
#      inputs earlier runs kept in WORK/corpus/TARGET/ (new ones are added there, never to the
#      committed corpus), with TARGET.dict when there is one; a crash or a broken invariant is
#      saved under WORK/artifacts/TARGET/ and fails the run;
#   3. print one line per target: seconds, executions, exec/s, coverage (libFuzzer's cov: edges
#      and ft: features), corpus size; appended to WORK/summary.txt.
#   --smoke: a fixed seed (-seed=1) and the short length, for make test.
#   --known: only replay test/fuzz/known-bugs/TARGET/ (reported, unfixed bugs) with
#      ARREST_FUZZ_STRICT=1 (the harnesses then also check what those bugs break) and say which
#      still fail; exits 0 (it is a report), listing the failing inputs.
#
# Environment: FUZZ_FLAGS adds libFuzzer flags (e.g. FUZZ_FLAGS=-jobs=2).
set -u
HERE=$(cd "$(dirname "$0")" && pwd)
BIN=
WORK=
SECONDS_EACH=60
SMOKE=0
KNOWN=0
while [ $# -gt 0 ]; do
    case "$1" in
    --bin) BIN=$2; shift 2 ;;
    --work) WORK=$2; shift 2 ;;
    --seconds) SECONDS_EACH=$2; shift 2 ;;
    --smoke) SMOKE=1; shift ;;
    --known) KNOWN=1; shift ;;
    --) shift; break ;;
    -*) echo "run.sh: unknown option $1" >&2; exit 2 ;;
    *) break ;;
    esac
done
if [ -z "$BIN" ] || [ -z "$WORK" ] || [ $# -eq 0 ]; then
    echo "usage: run.sh --bin DIR --work DIR [--seconds S] [--smoke] [--known] TARGET..." >&2
    exit 2
fi
mkdir -p "$WORK"
fails=0
if [ "$KNOWN" = 1 ] && ! ls "$HERE"/known-bugs/*/* >/dev/null 2>&1; then
    echo "fuzz: no known-bug inputs under test/fuzz/known-bugs/ (no reported bug is open)"
fi
# -close_fd_mask=3: the readers' own error messages go nowhere (libFuzzer keeps its reports);
# -rss_limit_mb: the LCM log reader allocates what an event header declares (docs/reliability.md)
COMMON="-close_fd_mask=3 -timeout=20 -rss_limit_mb=4096 -malloc_limit_mb=4096 -print_final_stats=1"

replay() { # replay TARGET DIR: run every file of DIR once; prints and counts failures
    t=$1
    dir=$2
    n=0
    bad=0
    for f in "$dir"/*; do
        [ -f "$f" ] || continue
        n=$((n + 1))
        if ! "$BIN/fuzz_$t" $COMMON -runs=1 "$f" >"$WORK/replay-$t.log" 2>&1; then
            bad=$((bad + 1))
            echo "fuzz $t: $f FAILS:" >&2
            grep -E "ERROR|runtime error|invariant failed|SUMMARY" "$WORK/replay-$t.log" |
                head -4 >&2
        fi
    done
    echo "$n $bad"
}

for t in "$@"; do
    exe="$BIN/fuzz_$t"
    if [ ! -x "$exe" ]; then
        echo "fuzz $t: $exe not built (make fuzz-build)" >&2
        fails=$((fails + 1))
        continue
    fi
    if [ "$KNOWN" = 1 ]; then
        if [ -d "$HERE/known-bugs/$t" ]; then
            r=$(export ARREST_FUZZ_STRICT=1; replay "$t" "$HERE/known-bugs/$t")
            echo "fuzz $t: known bugs: ${r% *} inputs, ${r#* } still fail"
        fi
        continue
    fi
    if [ -d "$HERE/regressions/$t" ]; then
        r=$(replay "$t" "$HERE/regressions/$t")
        nreg=${r% *}
        nbad=${r#* }
        if [ "$nbad" != 0 ]; then
            echo "fuzz $t: FAIL: $nbad of $nreg regression inputs fail" >&2
            fails=$((fails + 1))
            continue
        fi
    else
        nreg=0
    fi
    corpus="$WORK/corpus/$t"
    art="$WORK/artifacts/$t"
    mkdir -p "$corpus" "$art"
    dict=
    [ -f "$HERE/$t.dict" ] && dict="-dict=$HERE/$t.dict"
    seed=
    [ "$SMOKE" = 1 ] && seed="-seed=1"
    log="$WORK/fuzz-$t.log"
    start=$(date +%s)
    # shellcheck disable=SC2086
    "$exe" $COMMON $seed $dict -max_total_time="$SECONDS_EACH" -artifact_prefix="$art/" \
        ${FUZZ_FLAGS:-} "$corpus" "$HERE/corpus/$t" >"$log" 2>&1
    rc=$?
    wall=$(($(date +%s) - start))
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
    last=$(grep -E '^#[0-9]+' "$log" | tail -1)
    cov=$(printf '%s\n' "$last" | sed -n 's/.* cov: \([0-9]*\).*/\1/p')
    ft=$(printf '%s\n' "$last" | sed -n 's/.* ft: \([0-9]*\).*/\1/p')
    corp=$(printf '%s\n' "$last" | sed -n 's/.* corp: \([0-9]*\/[0-9a-zA-Z]*\).*/\1/p')
    line="fuzz $t: ${wall}s, ${runs:-?} runs (${speed:-?}/s), cov ${cov:-?} ft ${ft:-?},"
    line="$line corpus ${corp:-?}, $nreg regression inputs replayed"
    if [ $rc -ne 0 ]; then
        line="$line: FAIL (exit $rc)"
        fails=$((fails + 1))
        echo "$line"
        grep -E "ERROR: |runtime error|invariant failed|SUMMARY|Test unit written" "$log" | head -6
        echo "fuzz $t: full log $log; minimise with: $exe -minimize_crash=1 -runs=10000 FILE;" \
             "commit it under test/fuzz/regressions/$t/ once fixed" \
             "(test/fuzz/known-bugs/$t/ until then)"
    else
        echo "$line"
    fi
    echo "$(date -u +%Y-%m-%dT%H:%M:%SZ) $line" >> "$WORK/summary.txt"
done
[ "$fails" = 0 ]
