#!/bin/sh
# test_synth.sh: end-to-end tests of arrest-synth and of the shipped traces.
#
# Usage: test/cli/test_synth.sh [SYNTH]     run from the repository root
#   SYNTH (argument or environment variable) is the tool, default build/bin/arrest-synth;
#   `make test-synth` passes $(O)/bin/arrest-synth.
#
# Checks: reproducibility (bytes), the shipped traces against scripts/make-traces.sh and against
# their own first line, the format contract (traces/FORMAT.md), usage and runtime errors, and the
# channel model's statistics (docs/channel-model.md): the path-loss + pattern formula with an
# asymmetric pattern, coherent multipath power, NLOS attenuation, Gilbert-Elliott loss fraction and
# burst lengths, eta by least squares, sensitivity and saturation, and the open-space yardsticks
# with a simple estimator. Statistical tolerances are stated where they are used.
set -u

SYNTH=${1:-${SYNTH:-build/bin/arrest-synth}}
case $SYNTH in
/*) ;;
*) SYNTH=$(pwd)/$SYNTH ;;
esac
TRACES=traces
MAKE_TRACES=scripts/make-traces.sh

if [ ! -x "$SYNTH" ]; then
    echo "test_synth: $SYNTH not built (make tools)" >&2
    exit 1
fi

TMP=$(mktemp -d "${TMPDIR:-/tmp}/test_synth.XXXXXX") || exit 1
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

# A fixed mixed configuration exercising every process (multipath, NLOS, loss, motion).
MIXED="--env office --sweeps 30"

# ---- help, version ---------------------------------------------------------------------------
"$SYNTH" --help > "$TMP/help" 2>&1
rc=$?
check "--help exits 0" test $rc -eq 0
missing=""
for o in seed sweeps dt-s scan-s beacon-hz first-rev drive pattern p-ref-dbm eta sigma-db \
    sweep-sigma-db sweep-corr rays nlos-db nlos-enter nlos-exit sensitivity-dbm saturation-dbm \
    soft-db ge-p-gb ge-p-bg ge-loss-good ge-loss-bad area-x-m area-y-m leader-mode \
    leader-speed-mps trackbot-mode trackbot-speed-mps obstacle-prob calib calib-sweeps env output \
    version; do
    grep -q -- "--$o" "$TMP/help" || missing="$missing $o"
done
check "--help documents every option (missing:$missing)" test -z "$missing"
"$SYNTH" --version > "$TMP/ver" 2>&1
rc=$?
check "--version exits 0 and names the format" sh -c "test $rc -eq 0 && grep -q 'arrest-trace 1' '$TMP/ver'"

# ---- reproducibility -------------------------------------------------------------------------
"$SYNTH" $MIXED --seed 42 > "$TMP/a.csv"
"$SYNTH" $MIXED --seed 42 > "$TMP/b.csv"
"$SYNTH" $MIXED --seed 43 > "$TMP/c.csv"
"$SYNTH" $MIXED --seed 42 -o "$TMP/d.csv"
check "same seed, same bytes" cmp -s "$TMP/a.csv" "$TMP/b.csv"
check "-o FILE writes the same bytes as stdout" cmp -s "$TMP/a.csv" "$TMP/d.csv"
if cmp -s "$TMP/a.csv" "$TMP/c.csv"; then bad "different seed, different trace"; else ok "different seed, different trace"; fi
check "explicit options override the preset wherever they stand" sh -c \
    "'$SYNTH' --seed 42 --sweeps 30 --env office | cmp -s - '$TMP/a.csv'"

# ---- first line, header, the echoed command --------------------------------------------------
HEADER="t_s,sweep,angle_deg,rssi_dbm,v_f_mps,turn_deg,obstacle,true_d_m,true_aoa_deg,true_v_l_mps"
"$SYNTH" --seed 9 --sweeps 3 --sigma-db 1.25 --rays=-7:33:sample --leader-mode straight > "$TMP/e.csv"
first=$(head -n 1 "$TMP/e.csv")
case $first in
'# arrest-trace 1 synthetic generator="arrest-synth '*'"') ok "first line is the arrest-trace 1 comment" ;;
*) bad "first line is the arrest-trace 1 comment: $first" ;;
esac
noecho=""
for kv in "--seed 9" "--sweeps 3" "--sigma-db 1.25" "--rays -7:33:sample" "--leader-mode straight" \
    "--eta 2" "--sensitivity-dbm -97" "--ge-p-gb 0" "--pattern model"; do
    case $first in
    *" $kv "*) ;;
    *) noecho="$noecho '$kv'" ;;
    esac
done
check "first line echoes given and default values (missing:$noecho)" test -z "$noecho"
nopt=$(echo "$first" | tr ' ' '\n' | grep -c '^--')
check "first line echoes all 47 model options (got $nopt)" test "$nopt" -eq 47
check "header row follows the comments" sh -c "grep -v '^#' '$TMP/e.csv' | head -n 1 | grep -qx '$HEADER'"

# Re-run a trace's own first line; compare all but the informational preset comment.
rerun() {
    gen=$(head -n 1 "$1" | sed -n 's/^# arrest-trace 1 synthetic generator="arrest-synth \(.*\)"$/\1/p')
    [ -n "$gen" ] || return 1
    # shellcheck disable=SC2086
    "$SYNTH" $gen | grep -v '^# environment preset' > "$TMP/rerun.csv"
    grep -v '^# environment preset' "$1" | cmp -s - "$TMP/rerun.csv"
}
check "the first line's command remakes the trace (plain options)" rerun "$TMP/e.csv"
check "the first line's command remakes the trace (preset expanded)" rerun "$TMP/a.csv"

# ---- usage errors: exit 2 and the hint --------------------------------------------------------
usage_case() {
    "$SYNTH" "$@" > "$TMP/u.out" 2> "$TMP/u.err"
    urc=$?
    if [ $urc -eq 2 ] && grep -q "Try 'arrest-synth --help'" "$TMP/u.err" && [ ! -s "$TMP/u.out" ]; then
        ok "usage error exits 2: $*"
    else
        bad "usage error exits 2: $* (exit $urc: $(head -n 1 "$TMP/u.err"))"
    fi
}
usage_case --sigma-db -1
usage_case --sweep-sigma-db -0.5
usage_case --dt-s 0
usage_case --dt-s -1
usage_case --scan-s 2
usage_case --ge-p-gb 1.5
usage_case --ge-p-bg -0.1
usage_case --ge-loss-good 2
usage_case --ge-loss-bad -1
usage_case --nlos-exit 1.01
usage_case --eta 0
usage_case --eta abc
usage_case --sweeps 0
usage_case --sweeps 1.5
usage_case --seed -3
usage_case --beacon-hz 0
usage_case --sensitivity-dbm -200
usage_case --saturation-dbm -100
usage_case --leader-mode fly
usage_case --leader-mode follow
usage_case --trackbot-mode jump
usage_case --rays -3
usage_case --rays -3:abc
usage_case --rays -3:10:often
usage_case --calib 0,1
usage_case --calib 1,,2
usage_case --init-dist-m 100
usage_case --leader-speed-mps 50
usage_case --leader-speed-min-mps 1
usage_case --leader-turn-prob 0.9 --leader-reverse-prob 0.2
usage_case --drive after-scan
usage_case --env mars
usage_case --bogus
usage_case --pattern 'a b'
usage_case extra-argument

# ---- runtime errors: exit 1 and FILE:LINE ----------------------------------------------------
"$SYNTH" --pattern "$TMP/nonexistent.csv" > /dev/null 2> "$TMP/r.err"
rc=$?
check "unreadable pattern file: exit 1 with the file name" sh -c \
    "test $rc -eq 1 && grep -q '^$TMP/nonexistent.csv: cannot open' '$TMP/r.err'"
printf 'angle_deg,gain_db\n# a comment\n-90,-10\n0,zero\n90,-10\n' > "$TMP/badpat.csv"
"$SYNTH" --pattern "$TMP/badpat.csv" > /dev/null 2> "$TMP/r.err"
rc=$?
check "bad pattern value: exit 1, FILE:4: message" sh -c \
    "test $rc -eq 1 && grep -q '^$TMP/badpat.csv:4: gain_db' '$TMP/r.err'"
printf '# no header\n-90,-10\n90,-10\n' > "$TMP/nohdr.csv"
"$SYNTH" --pattern "$TMP/nohdr.csv" > /dev/null 2> "$TMP/r.err"
rc=$?
check "pattern without header: exit 1, FILE:2: message" sh -c \
    "test $rc -eq 1 && grep -q '^$TMP/nohdr.csv:2: expected the header' '$TMP/r.err'"
printf 'angle_deg,gain_db\n0,0\n-10,-3\n' > "$TMP/order.csv"
"$SYNTH" --pattern "$TMP/order.csv" > /dev/null 2> "$TMP/r.err"
rc=$?
check "pattern angles not increasing: exit 1, FILE:3: message" sh -c \
    "test $rc -eq 1 && grep -q '^$TMP/order.csv:3: angle_deg not strictly increasing' '$TMP/r.err'"
if [ -w /dev/full ]; then
    "$SYNTH" --sweeps 50 > /dev/full 2> "$TMP/r.err"
    rc=$?
    check "write error: exit 1" test $rc -eq 1
fi

# ---- the format contract ---------------------------------------------------------------------
# Every data row: 10 fields; t_s and sweep non-decreasing; angle on the bins in [-180, 180);
# integer RSSI within [sensitivity, saturation]; per-sweep columns constant within a sweep;
# obstacle 0/1; true_aoa in [-180, 180); true_d > 0.
format_ok() {
    grep -v '^#' "$1" | awk -F, -v hdr="$HEADER" -v sens="${2:--97}" -v sat="${3:--10}" '
        NR == 1 { if ($0 != hdr) { print "bad header: " $0; bad = 1; exit 1 } next }
        {
            if (NF != 10) { print "line " NR ": " NF " fields"; bad = 1; exit 1 }
            if ($1 + 0 < lt) { print "t_s decreases at " NR; bad = 1; exit 1 }
            if ($2 !~ /^[0-9]+$/ || $2 + 0 < ls) { print "sweep bad at " NR; bad = 1; exit 1 }
            a = $3 + 0; k = (a + 180) / 1.8; kr = int(k + 0.5)
            if (a < -180 || a >= 180 || (k - kr) > 1e-6 || (kr - k) > 1e-6) { print "angle " $3; bad = 1; exit 1 }
            if ($4 !~ /^-?[0-9]+$/ || $4 + 0 < sens || $4 + 0 > sat) { print "rssi " $4; bad = 1; exit 1 }
            if ($7 != "0" && $7 != "1") { print "obstacle " $7; bad = 1; exit 1 }
            if ($9 + 0 < -180 || $9 + 0 >= 180) { print "true_aoa " $9; bad = 1; exit 1 }
            if ($8 + 0 <= 0) { print "true_d " $8; bad = 1; exit 1 }
            ps = $5 "," $6 "," $7
            if ($2 == ls && NR > 2 && ps != lps) { print "per-sweep columns change in sweep " $2; bad = 1; exit 1 }
            lt = $1 + 0; ls = $2 + 0; lps = ps; n++
        }
        END { if (!bad && n == 0) { print "no rows"; exit 1 } if (bad) exit 1 }'
}
check "format contract (mixed configuration)" format_ok "$TMP/a.csv"

# Revolutions alternate: sweep 0 counter-clockwise (angles rise with time), sweep 1 clockwise.
"$SYNTH" --sweeps 4 --sigma-db 0 > "$TMP/rev.csv"
check "revolutions alternate ccw / cw, 200 steps each" sh -c "grep -v '^#' '$TMP/rev.csv' | awk -F, '
    NR > 1 { n[\$2]++; if (NR > 2 && \$2 == p) { d = \$3 - a; if (d < -300) d += 360; if (d > 300) d -= 360;
             if (\$2 % 2 == 0 && d < 0) bad = 1; if (\$2 % 2 == 1 && d > 0) bad = 1 } p = \$2; a = \$3 }
    END { for (s = 0; s < 4; s++) if (n[s] != 200) bad = 1; exit bad }'"
# and --first-rev cw starts clockwise at -180 then 178.2
check "--first-rev cw" sh -c "'$SYNTH' --sweeps 1 --first-rev cw | grep -v '^#' | sed -n '2p;3p' | \
    cut -d, -f3 | tr '\n' ' ' | grep -qx -- '-180.0 178.2 '"

# Timing: 100 beacons/s over a 1 s scan hit every other bin; a 2 s scan at 200/s hits each bin twice.
check "--beacon-hz 100: 100 rows per sweep" sh -c "'$SYNTH' --sweeps 3 --beacon-hz 100 | grep -v '^#' | \
    awk -F, 'NR > 1 { n[\$2]++ } END { exit !(n[0] == 100 && n[1] == 100 && n[2] == 100) }'"
check "--scan-s 2 --dt-s 3: 400 rows per sweep, sweeps 3 s apart" sh -c "'$SYNTH' --sweeps 3 --scan-s 2 --dt-s 3 | \
    grep -v '^#' | awk -F, 'NR > 1 { n[\$2]++; if (!(\$2 in t0)) t0[\$2] = \$1 }
    END { exit !(n[0] == 400 && n[2] == 400 && t0[1] - t0[0] > 2.99 && t0[1] - t0[0] < 3.01) }'"

# Sign conventions of the motion columns (FORMAT.md):
# true_v_l_mps > 0 when the Leader moves away (straight away at 0.3 m/s)
check "true_v_l_mps: +0.3 for a Leader moving straight away" sh -c "'$SYNTH' --sweeps 3 --leader-mode straight \
    --leader-heading-deg 0 --init-dir-deg 0 | grep -v '^#' | awk -F, 'NR > 1 && \$10 != \"0.300\" { bad = 1 }
    END { exit bad }'"
# v_f_mps is the previous period's speed: driving straight at a static Leader closes 0.5 m per sweep
check "v_f_mps: the distance closes by v_f x dt per sweep" sh -c "'$SYNTH' --sweeps 6 --leader-mode static \
    --trackbot-mode straight --trackbot-speed-mps 0.5 --init-bearing-deg 0 --init-dist-m 8 --area-x-m 30 | \
    grep -v '^#' | awk -F, 'NR > 1 && !(\$2 in s) { s[\$2] = 1; e = 8 - 0.5 * \$2
    if (\$8 - e > 0.002 || e - \$8 > 0.002 || \$5 != (\$2 == 0 ? \"0.000\" : \"0.500\")) bad = 1 }
    END { exit bad }'"
# ... also when obstacles stop the TrackBot early: v_f_mps is the speed achieved, obstacle = 1
# (a straight-mode TrackBot reverses after an obstacle: the Leader is then behind it)
check "v_f_mps and obstacle: an obstacle shortens the drive, v_f_mps says by how much" sh -c "'$SYNTH' --sweeps 12 \
    --leader-mode static --trackbot-mode straight --trackbot-speed-mps 0.5 --init-bearing-deg 0 --init-dist-m 9 \
    --area-x-m 30 --obstacle-prob 0.5 | grep -v '^#' | awk -F, 'NR > 1 && !(\$2 in s) { s[\$2] = 1
    if (\$2 > 0) { c = pd - \$8 - \$5 * cos(pa * 3.14159265 / 180); if (c > 0.002 || c < -0.002) bad = 1
        if (\$7 == 1) { if (\$5 >= 0.5) bad = 1; no++ } else if (\$5 != 0.5) bad = 1 }
    pd = \$8; pa = \$9 } END { exit bad || no < 2 || no > 10 }'"
# turn_deg > 0 (CCW) moves the Leader's bearing by -turn_deg between two sweeps
check "turn_deg: a CCW turn shifts the true bearing by -turn_deg" sh -c "'$SYNTH' --sweeps 30 --leader-mode static \
    --trackbot-mode random --trackbot-turn-prob 1 --trackbot-reverse-prob 0 --trackbot-speed-mps 0 | \
    grep -v '^#' | awk -F, 'NR > 1 { if (NR > 2 && \$2 != p) { d = a - \$6 - \$9; d = (d + 540) % 360 - 180
        if (d > 0.02 || d < -0.02) bad = 1; if (\$6 != 0) n++ } p = \$2; a = \$9 } END { exit bad || n < 20 }'"

# ---- shipped traces --------------------------------------------------------------------------
mkdir -p "$TMP/traces"
if SYNTH=$SYNTH sh "$MAKE_TRACES" "$TMP/traces" > "$TMP/mk.log" 2>&1; then
    ok "scripts/make-traces.sh runs"
else
    bad "scripts/make-traces.sh runs: $(cat "$TMP/mk.log")"
fi
nshipped=0
for f in "$TMP"/traces/*.csv; do
    b=$(basename "$f")
    nshipped=$((nshipped + 1))
    check "shipped $b is regenerated bit-exactly" cmp -s "$f" "$TRACES/$b"
done
for f in "$TRACES"/*.csv; do
    [ -f "$TMP/traces/$(basename "$f")" ] || bad "shipped $(basename "$f") is made by make-traces.sh"
done
check "14 shipped files (4 environments x 3, the pattern, the calibration spin)" test "$nshipped" -eq 14
for env in open hallway office home; do
    for kind in track sparse calib; do
        f=$TRACES/$env-$kind.csv
        check "$env-$kind.csv follows the format" format_ok "$f"
        check "$env-$kind.csv's first line remakes it" rerun "$f"
    done
    check "$env-calib.csv is a calibration trace (6 known distances x 3 sweeps)" sh -c \
        "head -n 1 '$TRACES/$env-calib.csv' | grep -q -- '--calib 1,2,3,4,6,8 --calib-sweeps 3' && \
         grep -v '^#' '$TRACES/$env-calib.csv' | awk -F, 'NR > 1 { s[\$2] = 1; d[\$8] = 1 }
         END { n = 0; for (k in s) n++; m = 0; for (k in d) m++; exit !(n == 18 && m == 6) }'"
done
size=$(cat "$TRACES"/*.csv | wc -c)
check "shipped traces total under 5 MB ($size bytes)" test "$size" -lt 5000000
"$SYNTH" --dump-pattern > "$TMP/pat.csv"
check "--dump-pattern is traces/pattern-model.csv" cmp -s "$TMP/pat.csv" "$TRACES/pattern-model.csv"
check "pattern-model.csv: 361 points at 1 degree, 0 dB at boresight, -3 dB at +-35 degrees" sh -c \
    "grep -v '^#' '$TRACES/pattern-model.csv' | awk -F, 'NR == 1 { ok = (\$0 == \"angle_deg,gain_db\"); next }
     { n++; g[\$1] = \$2 } END { exit !(ok && n == 361 && g[0] == 0 && g[35] + 3 < 0.001 && g[35] + 3 > -0.001 &&
     g[-35] == g[35] && g[180] == -15) }'"
# the built-in model and the same pattern read from the file give the same rows
"$SYNTH" --sweeps 20 --seed 3 > "$TMP/m1.csv"
"$SYNTH" --sweeps 20 --seed 3 --pattern "$TRACES/pattern-model.csv" > "$TMP/m2.csv"
tail -n +2 "$TMP/m1.csv" > "$TMP/m1.rows"
tail -n +2 "$TMP/m2.csv" > "$TMP/m2.rows"
check "--pattern traces/pattern-model.csv gives the built-in model's rows" cmp -s "$TMP/m1.rows" "$TMP/m2.rows"

# Sparse variants: clusters smaller than gaps; the tracking runs lose what FORMAT.md says.
cluster_stats() {
    grep -v '^#' "$1" | awk -F, 'NR > 1 { b = int(($3 + 180) / 1.8 + 0.5) % 200; v[$2 "," b] = 1; if ($2 + 0 > ms) ms = $2 + 0 }
    END { ns = ms + 1
        for (s = 0; s < ns; s++) {
            n = 0; for (b = 0; b < 200; b++) if (v[s "," b]) n++
            tot += n; if (n == 200 || n == 0) continue
            st = 0; while (!v[s "," st]) st++; while (v[s "," st]) st = (st + 1) % 200
            for (i = 0; i < 200; i++) { b = (st + i) % 200; x = v[s "," b] ? 1 : 0
                if (i == 0) { cur = x; run = 1; continue }
                if (x == cur) run++; else { if (cur) { nc++; sc += run } else { ng++; sg += run }; cur = x; run = 1 } }
            if (cur) { nc++; sc += run } else { ng++; sg += run } }
        printf "%.2f %.2f %.2f\n", 200 - tot / ns, nc ? sc / nc : 0, ng ? sg / ng : 0 }'
}
for env in open hallway office home; do
    set -- $(cluster_stats "$TRACES/$env-sparse.csv")
    check "$env-sparse.csv: heavy loss ($1 lost/rev > 100), clusters ($2) smaller than gaps ($3)" \
        awk -v l="$1" -v c="$2" -v g="$3" 'BEGIN { exit !(l > 100 && c < g) }'
done
set -- $(cluster_stats "$TRACES/office-track.csv")
check "office-track.csv: severe loss, 50-100 lost samples per revolution ($1)" \
    awk -v l="$1" 'BEGIN { exit !(l >= 50 && l <= 100) }'
set -- $(cluster_stats "$TRACES/open-track.csv")
check "open-track.csv: light loss, < 20 lost per revolution ($1)" awk -v l="$1" 'BEGIN { exit !(l < 20) }'

# ---- model statistics ------------------------------------------------------------------------
# awk helpers: the pattern (file with linear interpolation on the circle, or the built-in model
# formula), and its mean over the 200 bin offsets.
AWK_PATTERN='
function wrap(x) { x = (x + 180) % 360; if (x < 0) x += 360; return x - 180 }
function model(x) { x = wrap(x) / 70; x = 12 * x * x; return -(x > 15 ? 15 : x) }
function loadpat(file,   line, f, n, mx, i) {
    n = 0; hdr = 0
    while ((getline line < file) > 0) {
        if (line ~ /^#/) continue
        if (!hdr) { hdr = 1; continue }
        split(line, f, ","); n++; PA[n] = f[1] + 0; PG[n] = f[2] + 0
    }
    close(file); mx = PG[1]; for (i = 2; i <= n; i++) if (PG[i] > mx) mx = PG[i]
    for (i = 1; i <= n; i++) PG[i] -= mx
    PN = n
}
function gain(x,   i, x0, x1, y0, y1) {
    if (PN == 0) return model(x)
    x = wrap(x)
    if (x < PA[1] || x >= PA[PN]) { x0 = PA[PN]; y0 = PG[PN]; x1 = PA[1] + 360; y1 = PG[1]; if (x < PA[1]) x += 360 }
    else { for (i = 1; i < PN && PA[i + 1] <= x; i++); x0 = PA[i]; y0 = PG[i]; x1 = PA[i + 1]; y1 = PG[i + 1] }
    if (x1 <= x0) return y0
    return y0 + (y1 - y0) * (x - x0) / (x1 - x0)
}
function meangain(   i, s) { s = 0; for (i = 0; i < 200; i++) s += gain(-180 + 1.8 * i); return s / 200 }
'

# 1. No noise, no loss: every sample is P_ref - 10 eta log10(d) + g(beta - phi) - mean(g), rounded
#    to an integer dBm (|error| <= 0.5 dB, plus 0.01 dB for the printed truth's rounding), with an
#    asymmetric pattern so that a sign error in beta - phi cannot pass; Leader and TrackBot moving.
cat > "$TMP/asym.csv" << 'EOF'
# an asymmetric test pattern: a shoulder on the counter-clockwise side only
angle_deg,gain_db
-180,-20
-90,-18
-40,-6
-20,-1
0,0
10,-2
30,-9
60,-16
120,-25
180,-20
EOF
formula_ok() {
    pat=$1
    shift
    "$SYNTH" --seed 5 --sweeps 40 --p-ref-dbm -42 --eta 2.7 --sigma-db 0 --sweep-sigma-db 0 \
        --area-x-m 8 --area-y-m 8 --leader-mode random --trackbot-mode random --pattern "$pat" "$@" \
        > "$TMP/f.csv" || return 1
    # the built-in table is the model at whole degrees: linear interpolation misses the model's
    # front-to-back kink at +-78.3 degrees by up to 0.08 dB
    tol=0.51
    [ "$pat" = model ] && tol=0.59
    grep -v '^#' "$TMP/f.csv" | awk -F, -v pat="$pat" -v pref=-42 -v eta=2.7 -v tol=$tol "$AWK_PATTERN"'
        BEGIN { if (pat != "model") loadpat(pat); mg = meangain() }
        NR > 1 { n++; d = $8 + 0; if (d < 0.5) next
            e = pref - 10 * eta * log(d) / log(10) + gain($9 - $3) - mg
            err = $4 - e; if (err < 0) err = -err; if (err > worst) worst = err; m++ }
        END { printf "%d rows, %d checked (d >= 0.5 m), worst %.3f dB\n", n, m, worst
              exit !(n == 8000 && m > 7000 && worst <= tol) }'
}
check "formula, asymmetric pattern file: $(formula_ok "$TMP/asym.csv" 2>&1 | tail -n 1)" formula_ok "$TMP/asym.csv"
check "formula, built-in model: $(formula_ok model 2>&1 | tail -n 1)" formula_ok model

# 2. NLOS: with the chain forced into NLOS after sweep 0, a static pair's sweeps lose nlos-db.
"$SYNTH" --sweeps 5 --sigma-db 0 --leader-mode static --nlos-db 10 --nlos-enter 1 --nlos-exit 0 \
    --calib none > "$TMP/n.csv"
check "NLOS attenuates the direct ray by --nlos-db" sh -c "grep -v '^#' '$TMP/n.csv' | awk -F, '
    NR > 1 { s[\$2] += \$4; n[\$2]++ } END { d = s[0] / n[0] - s[3] / n[3]; exit !(d > 9.9 && d < 10.1) }'"

# 3. Coherent multipath: with a random phase per sample, the mean linear power of a bin is the sum
#    of the direct and the ray powers, each with the antenna gain at its own arrival angle.
#    1000 sweeps per bin: standard error ~0.1 dB; tolerance 0.4 dB.
"$SYNTH" --seed 8 --sweeps 1000 --sigma-db 0 --leader-mode static --init-bearing-deg 30 \
    --p-ref-dbm -40 --eta 2 --init-dist-m 3 --rays -3:90:sample > "$TMP/mp.csv"
check "multipath: mean power = direct + ray power, per bin" sh -c "grep -v '^#' '$TMP/mp.csv' | awk -F, '$AWK_PATTERN
    BEGIN { mg = meangain() }
    NR > 1 { p[\$3] += exp(\$4 / 10 * log(10)); n[\$3]++; b = \$9; d = \$8 }
    END { pl = -40 - 20 * log(d) / log(10) - mg
        for (a in p) { e = 10 * log(exp((pl + gain(b - a)) / 10 * log(10)) + exp((pl - 3 + gain(b + 90 - a)) / 10 * log(10))) / log(10)
            m = 10 * log(p[a] / n[a]) / log(10); err = m - e; if (err < 0) err = -err; if (err > w) w = err; k++ }
        exit !(k == 200 && w < 0.4) }'"

# 4. Gilbert-Elliott: the lost fraction matches the stationary value
#    pi_B = p_gb / (p_gb + p_bg), loss = (1 - pi_B) l_G + pi_B l_B  (here 0.35; 400000 steps,
#    standard error ~0.004; tolerance 0.015), and with l_G = 0, l_B = 1 the mean gap and cluster
#    lengths (in steps, in time order across sweeps) are 1/p_bg and 1/p_gb (tolerance 8%).
ge_fraction() {
    "$SYNTH" --seed 21 --sweeps 2000 --sigma-db 0 --leader-mode static --ge-p-gb 0.03 --ge-p-bg 0.06 \
        --ge-loss-good 0.05 --ge-loss-bad 0.95 | grep -v '^#' | awk 'NR > 1 { n++ }
        END { f = 1 - n / 400000; printf "lost %.4f\n", f; exit !(f > 0.335 && f < 0.365) }'
}
check "Gilbert-Elliott loss fraction 0.35 ($(ge_fraction))" ge_fraction
ge_runs() {
    "$SYNTH" --seed 22 --sweeps 2000 --sigma-db 0 --leader-mode static --ge-p-gb 0.04 --ge-p-bg 0.06 \
        --ge-loss-good 0 --ge-loss-bad 1 | grep -v '^#' | awk -F, '
        NR > 1 { b = int(($3 + 180) / 1.8 + 0.5) % 200; j = ($2 % 2 == 0) ? b : (200 - b) % 200
            s = $2 * 200 + j
            if (NR > 2) { if (s == last + 1) run++; else { nc++; sc += run; ng++; sg += s - last - 1; run = 1 } } else run = 1
            last = s }
        END { mc = sc / nc; mg = sg / ng; printf "gap %.2f (1/p_bg 16.67), cluster %.2f (1/p_gb 25)\n", mg, mc
            exit !(mg > 16.67 * 0.92 && mg < 16.67 * 1.08 && mc > 25 * 0.92 && mc < 25 * 1.08) }'
}
check "Gilbert-Elliott burst lengths: $(ge_runs)" ge_runs
check "the trace comments state the stationary loss" sh -c \
    "'$SYNTH' --sweeps 1 --ge-p-gb 0.03 --ge-p-bg 0.06 --ge-loss-good 0.05 --ge-loss-bad 0.95 | \
     grep -q 'bad-state share 0.3333, loss 0.3500'"

# 5. Sensitivity and saturation: far away samples are lost, never reported below the sensitivity;
#    close ones clip at the saturation.
"$SYNTH" --calib 40,80 --calib-sweeps 5 --eta 3.5 --sigma-db 2 > "$TMP/far.csv"
check "sensitivity: samples below -97 dBm are lost, none reported" sh -c "grep -v '^#' '$TMP/far.csv' | awk -F, '
    NR > 1 { n++; if (\$4 < -97) bad = 1; if (\$4 == -97) edge = 1 } END { exit !(!bad && edge && n < 2000 && n > 0) }'"
"$SYNTH" --calib 0.2,0.5 --calib-sweeps 5 --p-ref-dbm -5 > "$TMP/near.csv"
check "saturation: RSSI clips at -10 dBm" sh -c "grep -v '^#' '$TMP/near.csv' | awk -F, '
    NR > 1 { n++; if (\$4 > -10) bad = 1; if (\$4 == -10) sat++ } END { exit !(!bad && sat > 100 && n == 2000) }'"
check "soft sensitivity edge loses more samples than the hard edge" sh -c \
    "h=\$('$SYNTH' --calib 40 --calib-sweeps 5 --eta 3.2 | grep -vc '^#'); \
     s=\$('$SYNTH' --calib 40 --calib-sweeps 5 --eta 3.2 --soft-db 6 | grep -vc '^#'); test \$s -lt \$h"

# 6. eta by least squares from calibration sweeps: mean sweep RSSI against 10 log10(d) has slope
#    -eta and intercept P_ref (20 sweeps at each of 5 distances, sigma 2 dB per sample and 0.5 dB
#    per sweep, independent sweeps; standard errors ~0.012 and ~0.1 dB; tolerances 0.05 and 0.4 dB).
eta_fit() {
    "$SYNTH" --seed 31 --calib 1,2,4,8,16 --calib-sweeps 20 --p-ref-dbm -42 --eta 2.7 --sigma-db 2 \
        --sweep-sigma-db 0.5 --sweep-corr 0 | grep -v '^#' | awk -F, '
        NR > 1 { s[$2] += $4; n[$2]++; d[$2] = $8 }
        END { for (k in s) { x = 10 * log(d[k]) / log(10); y = s[k] / n[k]; m++; sx += x; sy += y; sxx += x * x; sxy += x * y }
            b = (m * sxy - sx * sy) / (m * sxx - sx * sx); a = (sy - b * sx) / m
            printf "eta %.3f, P_ref %.2f dBm\n", -b, a
            exit !(-b > 2.65 && -b < 2.75 && a > -42.4 && a < -41.6) }'
}
check "eta by least squares (2.7, -42 dBm): $(eta_fit)" eta_fit

# 7. Loss only removes rows: the same seed with and without the Gilbert-Elliott loss.
"$SYNTH" $MIXED --seed 42 --ge-p-gb 0 --ge-loss-good 0 > "$TMP/noloss.csv"
check "packet loss only removes rows (office preset)" sh -c \
    "grep -v '^#' '$TMP/a.csv' | sort > '$TMP/s1'; grep -v '^#' '$TMP/noloss.csv' | sort > '$TMP/s2'; \
     test -z \"\$(comm -23 '$TMP/s1' '$TMP/s2')\" && test \$(wc -l < '$TMP/s1') -lt \$(wc -l < '$TMP/s2')"

# 8. The open-space trace meets the paper's yardsticks with a simple estimator: basic correlation
#    (eq. (9), sum of squares, model pattern) for the angle, and the sweep-mean RSSI with eta and
#    P_ref from the pairwise calibration of Section VII-A (open-calib.csv) for the distance:
#    >= 90% of angle errors within 40 degrees and >= 90% of distance errors within 1 m.
calib_fit() {
    grep -v '^#' "$1" | awk -F, 'NR > 1 { s[$2] += $4; n[$2]++; d[$2] = $8 }
        END { m = 0; for (k in s) { m++; D[m] = d[k]; P[m] = s[k] / n[k] }
            for (i = 1; i <= m; i++) for (j = i + 1; j <= m; j++) if (D[i] != D[j]) {
                e += (P[i] - P[j]) / (10 * log(D[j] / D[i]) / log(10)); np++ }
            eta = e / np; for (i = 1; i <= m; i++) pr += P[i] + 10 * eta * log(D[i]) / log(10)
            printf "%.6f %.6f\n", eta, pr / m }'
}
raw_errors() {
    set -- "$1" $(calib_fit "$2")
    grep -v '^#' "$1" | awk -F, -v eta="$2" -v pref="$3" "$AWK_PATTERN"'
        function flush(   k, c, best, bc, cost, mx, e, dm, dh, ea, sum) {
            if (nr < 10) return
            mx = -1e9; for (k in R) if (R[k] > mx) mx = R[k]
            best = 1e30
            for (c = 0; c < 200; c++) { cost = 0
                for (k in R) cost += (R[k] - mx - G[(c - k + 400) % 200]) ^ 2
                if (cost < best) { best = cost; bc = c } }
            ea = wrap(-180 + 1.8 * bc - atan2(sy, sx) * 180 / 3.14159265358979); if (ea < 0) ea = -ea
            sum = 0; for (k in R) sum += R[k]
            dh = exp((pref - sum / nr) / (10 * eta) * log(10)); dm = dsum / nr
            e = dh - dm; if (e < 0) e = -e
            ns++; if (ea <= 40) na++; if (e <= 1) nd++
        }
        BEGIN { for (m = 0; m < 200; m++) G[m] = model(1.8 * m) }
        NR == 1 { next }
        $2 != cur { flush(); delete R; nr = 0; dsum = 0; sx = 0; sy = 0; cur = $2 }
        { k = int(($3 + 180) / 1.8 + 0.5) % 200; R[k] = $4 + 0; nr++; dsum += $8
          sx += cos($9 * 3.14159265358979 / 180); sy += sin($9 * 3.14159265358979 / 180) }
        END { flush(); printf "%d sweeps: angle within 40 deg %.1f%%, distance within 1 m %.1f%%\n", ns, 100 * na / ns, 100 * nd / ns
              exit !(na >= 0.9 * ns && nd >= 0.9 * ns) }'
}
check "open-track.csv meets the yardsticks: $(raw_errors "$TRACES/open-track.csv" "$TRACES/open-calib.csv")" \
    raw_errors "$TRACES/open-track.csv" "$TRACES/open-calib.csv"
# for information: the cluttered office is harder
echo "info office-track.csv: $(raw_errors "$TRACES/office-track.csv" "$TRACES/office-calib.csv")"

# ---- speed: a million samples ------------------------------------------------------------------
t0=$(date +%s)
n=$("$SYNTH" --sweeps 5000 --seed 77 --rays -6:60:sample | grep -vc '^#')
t1=$(date +%s)
# (a handful of samples fall below the sensitivity in deep multipath fades)
check "1e6 samples, $n rows, in $((t1 - t0)) s (limit 30 s)" sh -c "test $n -gt 999000 && test $((t1 - t0)) -le 30"

echo "test_synth: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
