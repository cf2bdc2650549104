#!/bin/sh
# test_emulate.sh: end-to-end tests of arrest-emulate (docs/emulation.md).
#
# Usage: test/cli/test_emulate.sh [EMU]     run from the repository root
#   EMU (argument or environment variable) is the tool, default build/bin/arrest-emulate;
#   `make test-emulate` passes $(O)/bin/arrest-emulate.
#
# Checks: help and version; bit-for-bit reproducibility by seed; the same Leader path for every
# strategy; a static Leader reached and held; P(d <= 5 m) >= 99 % at v_L^max = 1 m/s,
# v_F^max = 1.8 v_L^max in the open environment; Pragmatic closer than Baseline there; controlled
# errors: zero error tracks best; the infeasible Pragmatic design (v_F^max <= v_L^max) reported,
# not fatal; sweep rows and CSV shape; the channel model's presets equal arrest-synth's; calibration
# traces without true_aoa_deg; usage errors (exit 2) and unreadable or bad calibration files (exit 1,
# FILE:LINE); -j N gives the bytes of one process. Thresholds are the issue's; every statistic is
# printed. About 5 s.
set -u

EMU=${1:-${EMU:-build/bin/arrest-emulate}}
if [ ! -x "$EMU" ]; then
    echo "test_emulate: $EMU not built (make tools)" >&2
    exit 1
fi

TMP=$(mktemp -d "${TMPDIR:-/tmp}/test_emulate.XXXXXX") || exit 1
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
info() {
    echo "info $1"
}
# check NAME COMMAND...: the command's exit status decides; its output is shown on failure only
check() {
    name=$1
    shift
    if "$@" > "$TMP/check.out" 2>&1; then
        ok "$name"
    else
        bad "$name"
        sed 's/^/     | /' "$TMP/check.out" | head -n 20
    fi
}
# col FILE STRATEGY COLUMN: the value of COLUMN in the CSV summary row of STRATEGY
col() {
    awk -F, -v s="$2" -v c="$3" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == c) k = i; next }
        $1 == s { print $k; exit }' "$1"
}
# lt A B: A < B numerically
lt() {
    awk -v a="$1" -v b="$2" 'BEGIN { exit !(a != "" && b != "" && a + 0 < b + 0) }'
}
ge() {
    awk -v a="$1" -v b="$2" 'BEGIN { exit !(a != "" && a + 0 >= b + 0) }'
}

# ---- help, version --------------------------------------------------------------------------
"$EMU" --help > "$TMP/help" 2>&1
check "--help exits 0" test $? -eq 0
missing=""
for o in strategy vl-max vf-ratio vf-max dt channel env calib extra-noise-var sensitivity-dbm \
    saturation-dbm pattern scan ctrl-dist-err ctrl-dist-sd ctrl-angle-err periods runs seed \
    init-dist-m leader-static leader-turn-prob leader-max-turn-deg leader-reverse-prob \
    leader-speed-min-frac d-th format steps cdf time print-channel help version; do
    grep -q -- "--$o" "$TMP/help" || missing="$missing $o"
done
check "--help lists every option${missing:+ (missing:$missing)}" test -z "$missing"
"$EMU" --version > "$TMP/ver" 2>&1
check "--version exits 0" sh -c "test $? -eq 0 && grep -q 'arrest-emulate (libarrest)' '$TMP/ver'"

# ---- reproducibility --------------------------------------------------------------------------
"$EMU" --seed 7 --periods 300 --steps "$TMP/s1.csv" --cdf "$TMP/c1.csv" > "$TMP/r1.json"
"$EMU" --seed 7 --periods 300 --steps "$TMP/s2.csv" --cdf "$TMP/c2.csv" > "$TMP/r2.json"
"$EMU" --seed 8 --periods 300 > "$TMP/r3.json"
check "same seed: identical summary bytes" cmp "$TMP/r1.json" "$TMP/r2.json"
check "same seed: identical --steps and --cdf bytes" sh -c \
    "cmp '$TMP/s1.csv' '$TMP/s2.csv' && cmp '$TMP/c1.csv' '$TMP/c2.csv'"
check "another seed: another result" sh -c "! cmp -s '$TMP/r1.json' '$TMP/r3.json'"
"$EMU" --channel model --seed 7 --periods 200 > "$TMP/m1.json"
"$EMU" --channel model --seed 7 --periods 200 > "$TMP/m2.json"
check "same seed, channel model: identical bytes" cmp "$TMP/m1.json" "$TMP/m2.json"
# -j N: the settings on N processes, the bytes of one process (rows, --steps, --cdf, --pool)
G="--seed 3 --runs 2 --periods 150 --vl-max 0.5:1.5:0.5 --scan concurrent"
"$EMU" $G --steps "$TMP/j1.steps" --cdf "$TMP/j1.cdf" > "$TMP/j1.json"
"$EMU" $G -j 3 --steps "$TMP/j3.steps" --cdf "$TMP/j3.cdf" > "$TMP/j3.json"
check "-j 3: the rows, --steps and --cdf bytes of -j 1 ($(wc -l < "$TMP/j1.json") rows)" sh -c \
    "cmp '$TMP/j1.json' '$TMP/j3.json' && cmp '$TMP/j1.steps' '$TMP/j3.steps' &&
     cmp '$TMP/j1.cdf' '$TMP/j3.cdf' && test -s '$TMP/j1.json'"
# the concurrent scan's bins four at a time (AVX2, where the CPU has it) and one at a time: the
# same bytes (sim/emu_scan.h), for a concurrent and a snapshot scan, the paper's tracker and ours
ARREST_EMU_PORTABLE=1 "$EMU" $G --steps "$TMP/jp.steps" --cdf "$TMP/jp.cdf" > "$TMP/jp.json"
"$EMU" --paper -s optimistic,pragmatic --seed 5 --runs 2 --periods 150 --scan concurrent \
    --vl-max 2 --vf-ratio 1.2:2.4:0.6 --pool --env office --format csv > "$TMP/pc1.csv"
ARREST_EMU_PORTABLE=1 "$EMU" --paper -s optimistic,pragmatic --seed 5 --runs 2 --periods 150 \
    --scan concurrent --vl-max 2 --vf-ratio 1.2:2.4:0.6 --pool --env office --format csv \
    > "$TMP/pc2.csv"
"$EMU" -s blended --seed 6 --runs 2 --periods 150 --leader stopgo --env home \
    --steps "$TMP/ps1.steps" > "$TMP/ps1.json"
ARREST_EMU_PORTABLE=1 "$EMU" -s blended --seed 6 --runs 2 --periods 150 --leader stopgo \
    --env home --steps "$TMP/ps2.steps" > "$TMP/ps2.json"
check "the bins four at a time and one at a time: the same bytes (rows, --steps, --cdf)" sh -c \
    "cmp '$TMP/j1.json' '$TMP/jp.json' && cmp '$TMP/j1.steps' '$TMP/jp.steps' &&
     cmp '$TMP/j1.cdf' '$TMP/jp.cdf' && cmp '$TMP/pc1.csv' '$TMP/pc2.csv' &&
     cmp '$TMP/ps1.json' '$TMP/ps2.json' && cmp '$TMP/ps1.steps' '$TMP/ps2.steps'"
"$EMU" $G --channel model --pool --format csv > "$TMP/p1.csv"
"$EMU" $G --channel model --pool --format csv --jobs 2 > "$TMP/p2.csv"
check "--pool -j 2, channel model: the bytes of one process" cmp "$TMP/p1.csv" "$TMP/p2.csv"
# the Leader's path (columns run..leader_speed_mps) is the same for every strategy
for s in optimistic pragmatic baseline; do
    awk -F, -v s="$s" 'NR > 1 && $1 == s { print $6, $7, $8, $10, $11, $12, $13 }' "$TMP/s1.csv" \
        > "$TMP/path-$s"
done
check "same seed: the same Leader path for every strategy" sh -c \
    "test -s '$TMP/path-optimistic' && cmp '$TMP/path-optimistic' '$TMP/path-pragmatic' && \
     cmp '$TMP/path-optimistic' '$TMP/path-baseline'"
check "--steps: one row per period and strategy, every row as wide as the header" awk -F, '
    NR == 1 { n = NF; next } NF != n { exit 1 } { rows++ } END { exit !(rows == 1200) }' "$TMP/s1.csv"
check "--cdf: 201 quantiles per strategy, non-decreasing" awk -F, '
    NR == 1 { next } { k = $1; if (k == p && ($7 < d || $8 < e)) exit 1; p = k; d = $7; e = $8; n[k]++ }
    END { exit !(n["optimistic"] == 201 && n["pragmatic"] == 201 && n["baseline"] == 201) }' "$TMP/c1.csv"

# ---- a static Leader is reached and held -------------------------------------------------------
# the paper's tracker drives the distance towards 0: within 1 m; the default one stops at the
# stand-off d* = 1 m: within d* + 0.3 m (the hold tolerance), never closer than 0.3 m
for s in optimistic pragmatic baseline paper-optimistic paper-pragmatic paper-baseline; do
    case $s in
    paper-*) st=${s#paper-}; flag=--paper; lim=1; near=0 ;;
    *) st=$s; flag=; lim=1.3; near=0.3 ;;
    esac
    "$EMU" -s "$st" $flag --leader-static --init-dist-m 6 --periods 100 \
        --steps "$TMP/static-$s.csv" > /dev/null
    res=$(awk -F, -v lim="$lim" 'NR == 1 { next } { d = $17; p = $8 }
        p <= 10 && d < lim + 0 && reach == "" { reach = p }
        p > 10 && d > mx { mx = d }
        p > 10 && (mn == "" || d < mn) { mn = d }
        END { printf "%s %.3f %.3f", reach == "" ? "never" : reach, mx, mn }' "$TMP/static-$s.csv")
    reach=${res%% *}
    rest=${res#* }
    held=${rest% *}
    closest=${rest#* }
    if [ "$reach" != never ] && lt "$held" "$lim" && ge "$closest" "$near"; then
        ok "static Leader 6 m away, $s: within $lim m at period $reach, $closest..$held m after period 10"
    else
        bad "static Leader 6 m away, $s: reached at period $reach, $closest..$held m after period 10"
    fi
done

# ---- tracking at v_L^max = 1 m/s, v_F^max = 1.8 v_L^max, open (LOS) -----------------------------
"$EMU" --env open --vl-max 1 --vf-ratio 1.8 --runs 10 --periods 500 --format csv > "$TMP/los.csv"
for s in optimistic pragmatic baseline; do
    p=$(col "$TMP/los.csv" "$s" p_within_dth)
    m=$(col "$TMP/los.csv" "$s" d_mean_m)
    if ge "$p" 0.99; then
        ok "open, v_L^max 1, v_F^max 1.8, $s: P(d <= 5 m) = $p >= 0.99 (mean distance $m m)"
    else
        bad "open, v_L^max 1, v_F^max 1.8, $s: P(d <= 5 m) = $p < 0.99 (mean distance $m m)"
    fi
done
mp=$(col "$TMP/los.csv" pragmatic d_mean_m)
mb=$(col "$TMP/los.csv" baseline d_mean_m)
if lt "$mp" "$mb"; then
    ok "open, v_L^max 1, v_F^max 1.8: Pragmatic closer than Baseline (mean $mp m < $mb m)"
else
    bad "open, v_L^max 1, v_F^max 1.8: Pragmatic not closer than Baseline (mean $mp m vs $mb m)"
fi
# With the scan taken while both robots move (--scan concurrent) the Pragmatic strategy
# overshoots and this ordering reverses (docs/reproduction.md); shown, not asserted.
"$EMU" --scan concurrent --vl-max 1 --runs 10 --periods 500 --format csv > "$TMP/conc.csv"
info "--scan concurrent, same setting: mean distance Optimistic $(col "$TMP/conc.csv" optimistic d_mean_m), Pragmatic $(col "$TMP/conc.csv" pragmatic d_mean_m), Baseline $(col "$TMP/conc.csv" baseline d_mean_m) m"

# ---- controlled errors: zero error tracks best (the paper's tracker, which minimises d) ---------
"$EMU" -s pragmatic,baseline --paper --ctrl-dist-err -1:1:1 --ctrl-angle-err 0 --runs 5 \
    --periods 500 --format csv > "$TMP/cd.csv"
"$EMU" -s pragmatic,baseline --paper --ctrl-dist-err 0 --ctrl-angle-err 0:40:20 --runs 5 \
    --periods 500 --format csv > "$TMP/ca.csv"
for s in pragmatic baseline; do
    z=$(awk -F, -v s="$s" '$1 == s && $10 == 0 && $11 == 0 { print $18; exit }' "$TMP/cd.csv")
    worse=$(awk -F, -v s="$s" -v z="$z" '$1 == s && !($10 == 0 && $11 == 0) && $18 + 0 <= z + 0 {
        printf " dist %s angle %s: %s", $10, $11, $18 }' "$TMP/cd.csv" "$TMP/ca.csv")
    all=$(awk -F, -v s="$s" '$1 == s { printf " (%s m, %s deg): %s;", $10, $11, $18 }' \
        "$TMP/cd.csv" "$TMP/ca.csv")
    if [ -n "$z" ] && [ -z "$worse" ]; then
        ok "controlled errors, $s: zero error has the lowest mean distance, $z m (mean distance at$all)"
    else
        bad "controlled errors, $s: zero error ($z m) not the best:$worse"
    fi
done
check "controlled errors: source ctrl, no environment" awk -F, 'NR > 1 && ($2 != "ctrl" || $3 != "") { exit 1 }' "$TMP/cd.csv"

# ---- sweeps ------------------------------------------------------------------------------------
"$EMU" --vl-max 0.5:1:0.5 --vf-ratio 0.8:1.2:0.2 --periods 50 --format csv > "$TMP/sw.csv" 2> "$TMP/sw.err"
check "sweep exits 0 with an infeasible Pragmatic row" test $? -eq 0
check "sweep: 2 x 3 settings x 4 strategies rows, all as wide as the header" awk -F, '
    NR == 1 { n = NF; next } NF != n { exit 1 } { rows++ } END { exit !(rows == 24) }' "$TMP/sw.csv"
check "sweep: Pragmatic and Blended infeasible exactly where v_F^max <= v_L^max" awk -F, '
    NR == 1 { next } $1 == "pragmatic" || $1 == "blended" {
        inf = ($15 == 0); if (inf != ($7 <= 1.0000001)) exit 1; next }
    $15 != 1 { exit 1 }' "$TMP/sw.csv"
check "sweep: the infeasible row says why" grep -q 'pragmatic.*no gains.*v_F^max' "$TMP/sw.csv"
"$EMU" -s pragmatic --vl-max 1 --vf-ratio 1 --periods 10 > "$TMP/inf.json"
check "JSON: infeasible Pragmatic row with feasible false and a reason" \
    grep -q '"feasible":false,"reason":"no gains' "$TMP/inf.json"
check "JSON Lines: one object per strategy" sh -c \
    "test \$('$EMU' --periods 20 | grep -c '^{\"strategy\":.*}\$') -eq 4"

# ---- the channel model's presets are arrest-synth's ---------------------------------------------
for env in open hallway office home; do
    "$EMU" --env "$env" --print-channel > "$TMP/ch-$env" 2>&1
    head -n 1 "traces/$env-track.csv" > "$TMP/gen-$env"
    check "channel preset $env equals the generator line of traces/$env-track.csv" awk '
        FNR == 1 && NR == 1 { for (i = 1; i < NF; i += 2) want[$i] = $(i + 1); next }
        { for (i = 1; i < NF; i++) if ($i in want) { g = $(i + 1); gsub(/"/, "", g);
              if ($i == "--rays") { if (g != want[$i]) { print $i, g, want[$i]; bad = 1 } }
              else if (g + 0 != want[$i] + 0) { print $i, g, want[$i]; bad = 1 }
              seen[$i] = 1 } }
        END { for (k in want) if (!(k in seen)) { print "missing", k; bad = 1 }; exit bad }' \
        "$TMP/ch-$env" "$TMP/gen-$env"
done

# ---- calibration traces without ground-truth bearings -----------------------------------------
awk -F, 'BEGIN { OFS = "," } /^#/ { print; next } { NF = 8; print }' traces/open-calib.csv > "$TMP/noaoa.csv"
"$EMU" -s baseline --calib "$TMP/noaoa.csv" --periods 200 --format csv > "$TMP/noaoa.out" 2> "$TMP/noaoa.err"
rc=$?
p=$(col "$TMP/noaoa.out" baseline p_within_dth)
check "calibration without true_aoa_deg: bearings estimated, a warning, still tracks (P = $p)" sh -c \
    "test $rc -eq 0 && grep -q 'no true_aoa_deg' '$TMP/noaoa.err' && awk -v p='$p' 'BEGIN { exit !(p >= 0.99) }'"

# ---- usage errors: exit 2, one line naming the problem, the hint -----------------------------
usage() {
    want=$1
    shift
    "$EMU" "$@" > "$TMP/u.out" 2> "$TMP/u.err"
    rc=$?
    if [ $rc -eq 2 ] && grep -q -- "$want" "$TMP/u.err" &&
        grep -q "Try 'arrest-emulate --help'" "$TMP/u.err" && [ ! -s "$TMP/u.out" ]; then
        ok "usage error exits 2: $* ($(head -n 1 "$TMP/u.err"))"
    else
        bad "usage error: $* (exit $rc, want 2 and '$want')"
        sed 's/^/     | /' "$TMP/u.err" | head -n 5
    fi
}
usage "vf-max" --vf-max 0
usage "jobs" -j 0
usage "vf-max" --vf-max -1
usage "vf-max" --vl-max 1 --vf-max 0:1:0.5
usage "vl-max" --vl-max 0
usage "d-th" --d-th 0
usage "d-th" --d-th -5
usage "empty" --vf-ratio 3:1:0.2
usage "STEP must be > 0" --vf-ratio 1:3:0
usage "not a value or a range" --vf-ratio 1:3
usage "not a range" --vf-ratio 1::0.2
usage "finite numbers" --vf-ratio 1:x:0.2
usage "vf-ratio" --vf-ratio 0
usage "unknown environment 'mars'" --env mars
usage "unknown environment" --env mars --print-channel
usage "not calib or model" --channel foo
usage "not optimistic, pragmatic, baseline, blended or all" --strategy fast
usage "exclude each other" --vf-max 2 --vf-ratio 2
usage "periods" --periods 0
usage "runs" --runs 0
usage "unknown" --no-such-option
usage "unexpected argument" extra
usage "not json or csv" --format xml
usage "not concurrent or snapshot" --scan later
usage "ctrl-angle-err" --ctrl-angle-err -5
usage "exceeds 1" --leader-turn-prob 0.7 --leader-reverse-prob 0.5

# ---- runtime errors: exit 1, FILE[:LINE]: message --------------------------------------------
"$EMU" --calib "$TMP/nonexistent.csv" > /dev/null 2> "$TMP/e1"
rc=$?
check "unreadable calibration file exits 1 with FILE: message" sh -c \
    "test $rc -eq 1 && grep -q '$TMP/nonexistent.csv: cannot open' '$TMP/e1'"
{ sed -n '1,7p' traces/open-calib.csv; echo "0.0145,0,-176.4,loud,0.000,0.00,0,1.000,-128.21,0.000"; } > "$TMP/badnum.csv"
"$EMU" --calib "$TMP/badnum.csv" > /dev/null 2> "$TMP/e2"
rc=$?
check "bad RSSI in the calibration file exits 1 with FILE:LINE (line 8)" sh -c \
    "test $rc -eq 1 && grep -q '$TMP/badnum.csv:8: column .rssi_dbm.' '$TMP/e2'"
{ echo "t_s,sweep,angle_deg,rssi_dbm"; echo "0.0,0,0.0,-40"; } > "$TMP/nodist.csv"
"$EMU" --calib "$TMP/nodist.csv" > /dev/null 2> "$TMP/e3"
rc=$?
check "calibration file without true_d_m exits 1 with FILE:LINE" sh -c \
    "test $rc -eq 1 && grep -q '$TMP/nodist.csv:1: calibration header needs' '$TMP/e3'"
awk -F, 'BEGIN { OFS = "," } /^#/ || $1 == "t_s" { print; next } $8 == "1.000" { print }' \
    traces/open-calib.csv > "$TMP/onedist.csv"
"$EMU" --calib "$TMP/onedist.csv" > /dev/null 2> "$TMP/e4"
rc=$?
check "calibration at a single distance exits 1 (no pairwise eta)" sh -c \
    "test $rc -eq 1 && grep -q 'cannot calibrate' '$TMP/e4'"

"$EMU" --pattern "$TMP/nonexistent-pattern.csv" > /dev/null 2> "$TMP/e5"
rc=$?
check "unreadable pattern file exits 1 with FILE: message" sh -c \
    "test $rc -eq 1 && grep -q 'nonexistent-pattern.csv: cannot open' '$TMP/e5'"
"$EMU" -s pragmatic --periods 300 --format csv > "$TMP/pat0.csv"
"$EMU" -s pragmatic --periods 300 --format csv --pattern traces/pattern-model.csv > "$TMP/pat1.csv"
m0=$(col "$TMP/pat0.csv" pragmatic d_mean_m)
m1=$(col "$TMP/pat1.csv" pragmatic d_mean_m)
# the file is the built-in model at 1 deg (within 0.001 dB): the same tracking within 2 %
check "--pattern traces/pattern-model.csv tracks as the built-in model (mean $m1 m vs $m0 m)" \
    awk -v a="$m0" -v b="$m1" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(a > 0 && d <= 0.02 * a) }'

# ---- speed (a statement in docs/emulation.md, not asserted) -------------------------------------
"$EMU" -s pragmatic --periods 1000 --time > /dev/null 2> "$TMP/time"
info "$(cat "$TMP/time")"

echo "test_emulate: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
