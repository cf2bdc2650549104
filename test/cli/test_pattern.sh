#!/bin/sh
# test_pattern.sh: end-to-end tests of arrest-pattern (docs/pattern.md) and of arrest-replay's
# turn handling.
#
# Usage: test/cli/test_pattern.sh BIN_DIR      run from the repository root (make test-pattern)
#
# Checks: the numerical targets against the true pattern and against the independent numpy
# reference (pattern_check.py, figures printed), the outputs (pattern file format, report JSON,
# plot), --check on mirrored/rotated/correct patterns, the shipped spin, sparse and partial spins
# accepted, bad input refused with FILE:LINE and exit 1 without touching the output, usage errors
# (exit 2), arrest-replay --pattern with a learnt pattern, the missing turn_deg warning and
# --no-turns.
set -u

BIN=${1:-build/bin}
PAT=$BIN/arrest-pattern
SYN=$BIN/arrest-synth
REP=$BIN/arrest-replay
PY=${PYTHON:-/usr/bin/python3}
for t in "$PAT" "$SYN" "$REP"; do
    if [ ! -x "$t" ]; then
        echo "test_pattern: $t not built (make tools)" >&2
        exit 1
    fi
done

TMP=$(mktemp -d "${TMPDIR:-/tmp}/test_pattern.XXXXXX") || exit 1
trap 'rm -rf "$TMP"' EXIT INT TERM

pass=0
fail=0
ok() {
    pass=$((pass + 1))
    echo "ok   $1"
}
bad() {
    fail=$((fail + 1))
    echo "FAIL $1"
}
check() {
    what=$1
    shift
    if "$@"; then ok "$what"; else bad "$what"; fi
}
# expect_fail WHAT CODE REGEX CMD...: exit status CODE and a stderr line matching REGEX (if any)
expect_fail() {
    what=$1
    code=$2
    re=$3
    shift 3
    "$@" > "$TMP/out.txt" 2> "$TMP/err.txt"
    rc=$?
    if [ "$rc" -eq "$code" ] && { [ -z "$re" ] || grep -Eq -- "$re" "$TMP/err.txt"; }; then
        ok "$what"
    else
        bad "$what (exit $rc, stderr: $(head -c 300 "$TMP/err.txt"))"
    fi
}

# ---- numerical targets -------------------------------------------------------------------------
# (SKIP_NUMERIC=1 skips them while iterating on the rest)
if [ -n "${SKIP_NUMERIC:-}" ]; then
    echo "skip numerical targets"
elif "$PY" test/cli/pattern_check.py "$BIN" "$TMP/check" > "$TMP/check.txt" 2>&1; then
    ok "numerical targets (pattern_check.py)"
    sed 's/^/     /' "$TMP/check.txt"
else
    bad "numerical targets (pattern_check.py)"
    sed 's/^/     /' "$TMP/check.txt"
fi

# ---- outputs -----------------------------------------------------------------------------------
S=traces/spin-calib.csv
check "the shipped spin is labelled synthetic" sh -c "head -n 1 '$S' | grep -q '^# arrest-trace 1 synthetic'"
"$SYN" --spin --seed 7 --revs 8 --samples 75 > "$TMP/spin7.csv"
check "the shipped spin is remade by its command" cmp -s "$TMP/spin7.csv" "$S"
if "$PAT" --calib "$S" --out "$TMP/p.csv" --report "$TMP/r.json" 2> "$TMP/err.txt"; then
    ok "learns the shipped spin"
else
    bad "learns the shipped spin: $(cat "$TMP/err.txt")"
fi
check "pattern file: header, 360 points at 1 degree from -180, maximum exactly 0" sh -c \
    "grep -v '^#' '$TMP/p.csv' | awk -F, 'NR == 1 { ok = (\$0 == \"angle_deg,gain_db\"); next }
     { if (\$1 != n - 180) ok = 0; n++; if (\$2 > 0) ok = 0; if (\$2 == 0) z = 1 }
     END { exit !(ok && z && n == 360) }'"
check "pattern file header states sweeps, samples, coverage, smoothing" sh -c \
    "grep -q '^# sweeps 8, samples [0-9]*, coverage [0-9.]*%' '$TMP/p.csv' && grep -q '^# smoothing:' '$TMP/p.csv'"
check "stderr: per-sweep residuals and the leave-one-out summary" sh -c \
    "grep -c 'sweep [0-9]*: [0-9]* samples, span' '$TMP/err.txt' | grep -qx 8 &&
     grep -q 'leave-one-revolution-out angle error: mean [0-9.]*, P90' '$TMP/err.txt'"
check "report is JSON with 8 revolutions and the LOO figures" "$PY" -c "
import json, sys
d = json.load(open('$TMP/r.json'))
sys.exit(not (len(d['revolutions']) == 8 and d['loo']['n'] == 8 and d['sweeps'] == 8 and
              0 < d['coverage_pct'] <= 100 and d['loo']['max_abs_deg'] >= d['loo']['p90_abs_deg']))"
check "the learnt pattern loads in arrest-replay (--pattern)" sh -c \
    "'$REP' --calib traces/open-calib.csv --pattern '$TMP/p.csv' traces/open-track.csv > '$TMP/rp.csv' 2>/dev/null &&
     test \$(wc -l < '$TMP/rp.csv') -gt 50"
if command -v gnuplot > /dev/null 2>&1; then
    "$PAT" --calib "$S" --out "$TMP/p2.csv" --plot "$TMP/plot.svg" 2> "$TMP/err.txt"
    check "--plot draws an SVG and keeps its script" sh -c "grep -q '<svg' '$TMP/plot.svg' && grep -q \"set output '$TMP/plot.svg'\" '$TMP/plot.svg.gp'"
else
    echo "skip --plot (no gnuplot)"
fi
"$PAT" --calib "$S" --out - > "$TMP/p3.csv" 2>/dev/null
check "--out - writes the same pattern to stdout" cmp -s "$TMP/p.csv" "$TMP/p3.csv"
"$SYN" --spin --seed 8 --revs 3 --samples 50 --coverage-deg 270 --loss 0.2 --dup 0.1 \
    --first-rev cw > "$TMP/sparse.csv"
check "a sparse spin (50 samples, 270 degrees, 20% loss, 10% duplicates) is accepted" \
    "$PAT" --calib "$TMP/sparse.csv" --out "$TMP/ps.csv" 2>/dev/null
"$SYN" --spin --seed 9 --revs 2 --bearing-deg 30 > "$TMP/a.csv"
"$SYN" --spin --seed 10 --revs 2 --bearing-deg -120 > "$TMP/b.csv"
check "two --calib files at different bearings: 4 sweeps" sh -c \
    "'$PAT' --calib '$TMP/a.csv' --calib '$TMP/b.csv' --out '$TMP/pab.csv' 2>&1 | grep -q '^arrest-pattern: 4 sweeps'"
cut -d, -f1-8,10 "$S" > "$TMP/nobearing.csv"
check "--bearing unknown learns without true_aoa_deg" sh -c \
    "'$PAT' --bearing unknown --calib '$TMP/nobearing.csv' --out '$TMP/pu.csv' 2>&1 | grep -q 'bearing unknown'"
"$SYN" --spin --seed 14 --revs 4 --bearing-deg 40 | cut -d, -f1-4 > "$TMP/rec.csv"
"$SYN" --spin --seed 14 --revs 4 --bearing-deg 40 > "$TMP/rec-truth.csv"
"$PAT" --calib "$TMP/rec.csv" --bearing 40 --out "$TMP/pr1.csv" 2>/dev/null
"$PAT" --calib "$TMP/rec-truth.csv" --out "$TMP/pr2.csv" 2>/dev/null
check "--bearing 40 on a trace without true_aoa_deg = true_aoa_deg 40 in every row" sh -c \
    "grep -v '^#' '$TMP/pr1.csv' > '$TMP/pr1.rows' && grep -v '^#' '$TMP/pr2.csv' | cmp -s - '$TMP/pr1.rows'"
"$SYN" --spin --seed 11 --revs 100 > "$TMP/spin100.csv"
check "100 revolutions" "$PAT" --calib "$TMP/spin100.csv" --out "$TMP/p100.csv" 2>/dev/null

# ---- --check -----------------------------------------------------------------------------------
"$SYN" --spin --dump-pattern > "$TMP/true.csv"
awk -F, 'NR == 1 { print; next } { a[NR] = $1; g[NR] = $2; n = NR }
         END { for (i = n; i >= 2; i--) print -a[i] "," g[i] }' "$TMP/true.csv" > "$TMP/mirror.csv"
awk -F, 'NR == 1 || $1 == 180 { next } { x = $1 + 25; if (x >= 180) x -= 360; print x "," $2 }' \
    "$TMP/true.csv" | sort -t, -k1,1g > "$TMP/rot.tmp"
(echo "angle_deg,gain_db"; grep -v angle "$TMP/rot.tmp") > "$TMP/rot.csv"
"$SYN" --spin --seed 12 --revs 8 > "$TMP/spin12.csv"
expect_fail "--check: the true pattern fits (exit 0)" 0 "" "$PAT" --check "$TMP/true.csv" "$TMP/spin12.csv"
check "--check: the true pattern: no warning" sh -c "! grep -q warning '$TMP/err.txt' && grep -q 'convention fits' '$TMP/out.txt'"
expect_fail "--check: a mirrored pattern is reported (exit 3)" 3 'warning: .*better mirrored' \
    "$PAT" --check "$TMP/mirror.csv" "$TMP/spin12.csv"
# the rotation found is the fit's, within 3 degrees of the 25 applied (the spin's noise)
expect_fail "--check: a pattern rotated by 25 degrees is reported (exit 3)" 3 'warning: .*rotated: .* at \+2[2-8]\.[0-9] deg' \
    "$PAT" --check "$TMP/rot.csv" "$TMP/spin12.csv"
"$SYN" --spin --seed 13 --revs 8 --pattern model > "$TMP/spinm.csv"
"$SYN" --spin --pattern model --dump-pattern > "$TMP/model.csv"
awk -F, 'NR == 1 { print; next } { a[NR] = $1; g[NR] = $2; n = NR }
         END { for (i = n; i >= 2; i--) print -a[i] "," g[i] }' "$TMP/model.csv" > "$TMP/modelm.csv"
expect_fail "--check: a symmetric pattern mirrored is no mistake (exit 0)" 0 "" \
    "$PAT" --check "$TMP/modelm.csv" "$TMP/spinm.csv"

# ---- bad input ---------------------------------------------------------------------------------
echo "keep" > "$TMP/keep.csv"
cut -d, -f1-8,10 "$S" > "$TMP/nob.csv"
expect_fail "no true_aoa_deg column: FILE:LINE, exit 1" 1 "nob.csv:3: no true_aoa_deg column" \
    "$PAT" --calib "$TMP/nob.csv" --out "$TMP/keep.csv"
awk -F, 'BEGIN { OFS = "," } /^[0-9]/ { n++; if (n == 40) $9 = "" } { print }' "$S" > "$TMP/empty.csv"
expect_fail "a row without its bearing: FILE:LINE, exit 1" 1 "empty.csv:43: no bearing" \
    "$PAT" --calib "$TMP/empty.csv" --out "$TMP/keep.csv"
awk -F, '/^#|^t_s/ || $2 != 3 || n++ < 5' "$S" > "$TMP/short.csv"
expect_fail "a revolution with 5 samples: warned with FILE:LINE, left out" 0 \
    "short.csv:[0-9]+: warning: sweep 3: too few samples, left out" \
    "$PAT" --calib "$TMP/short.csv" --out "$TMP/pshort.csv"
awk -F, '/^#|^t_s/ || n++ < 10' "$S" > "$TMP/tiny.csv"
expect_fail "only short revolutions: exit 1" 1 "no usable revolution" \
    "$PAT" --calib "$TMP/tiny.csv" --out "$TMP/keep.csv"
awk -F, 'BEGIN { OFS = "," } /^[0-9]/ { if ($2 == 2) { n++; if (n == 7) $4 = -5; if (n == 8) $4 = -120 } } { print }' \
    "$S" > "$TMP/absurd.csv"
expect_fail "RSSI spanning 115 dB within one revolution: FILE:LINE, exit 1" 1 \
    "absurd.csv:[0-9]+: sweep 2: RSSI spans 115 dB" "$PAT" --calib "$TMP/absurd.csv" --out "$TMP/keep.csv"
awk -F, 'BEGIN { OFS = "," } /^[0-9]/ { $4 = -60 + (NR % 2) } { print }' "$S" > "$TMP/flat.csv"
expect_fail "a flat pattern (omnidirectional RSSI): exit 1" 1 "learnt pattern is flat" \
    "$PAT" --calib "$TMP/flat.csv" --out "$TMP/keep.csv"
awk -F, 'BEGIN { OFS = "," } /^[0-9]/ { $4 = -60 } { print }' "$S" > "$TMP/const.csv"
expect_fail "single-valued RSSI: every sweep left out, exit 1" 1 "every sample has the same RSSI" \
    "$PAT" --calib "$TMP/const.csv" --out "$TMP/keep.csv"
awk -F, 'BEGIN { OFS = "," } /^[0-9]/ { n++; if (n == 20) $4 = 35 } { print }' "$S" > "$TMP/range.csv"
expect_fail "RSSI outside the radio range: FILE:LINE, exit 1" 1 "range.csv:23: rssi_dbm" \
    "$PAT" --calib "$TMP/range.csv" --out "$TMP/keep.csv"
expect_fail "a missing file: exit 1" 1 "nosuch.csv" "$PAT" --calib "$TMP/nosuch.csv" --out "$TMP/keep.csv"
check "nothing written over --out on any error" sh -c "test \"\$(cat '$TMP/keep.csv')\" = keep && ! ls '$TMP'/keep.csv.tmp* 2>/dev/null"
expect_fail "--check with a trace without bearings: exit 1" 1 "no true_aoa_deg column" \
    "$PAT" --check "$TMP/true.csv" "$TMP/nob.csv"
expect_fail "usage: no --out (exit 2)" 2 "need --calib FILE and --out FILE" "$PAT" --calib "$S"
expect_fail "usage: --smooth 0 (exit 2)" 2 "smooth" "$PAT" --calib "$S" --out "$TMP/x.csv" --smooth 0
expect_fail "usage: --bearing sideways (exit 2)" 2 "bearing" "$PAT" --calib "$S" --out "$TMP/x.csv" --bearing sideways
expect_fail "usage: --check without its trace (exit 2)" 2 "check" "$PAT" --check "$TMP/true.csv"
expect_fail "usage: arrest-synth --spin --coverage-deg 400 (exit 2)" 2 "coverage" "$SYN" --spin --coverage-deg 400

# ---- arrest-replay: traces without turn_deg ------------------------------------------------------
cut -d, -f1-5,7- traces/open-track.csv > "$TMP/noturn.csv"
"$REP" --calib traces/open-calib.csv "$TMP/noturn.csv" > "$TMP/nt1.csv" 2> "$TMP/nt1.err"
check "arrest-replay warns when the trace has no turn_deg column" \
    grep -q "noturn.csv: warning: no turn_deg column" "$TMP/nt1.err"
"$REP" --calib traces/open-calib.csv --no-turns "$TMP/noturn.csv" > "$TMP/nt2.csv" 2> "$TMP/nt2.err"
check "--no-turns: no warning" sh -c "! grep -q turn_deg '$TMP/nt2.err'"
check "--no-turns changes the replay (turns taken as 0)" sh -c "! cmp -s '$TMP/nt1.csv' '$TMP/nt2.csv'"
"$REP" --calib traces/open-calib.csv traces/open-track.csv > /dev/null 2> "$TMP/nt3.err"
check "a trace with turn_deg: no warning" sh -c "! grep -q 'no turn_deg' '$TMP/nt3.err'"

echo "test_pattern: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
