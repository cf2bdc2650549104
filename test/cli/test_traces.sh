#!/bin/sh
# End-to-end tests of arrest-replay on the shipped synthetic traces and on larger traces made by
# arrest-synth with the same environment presets.
# Usage: test/cli/test_traces.sh BINDIR
#  1. replay of every shipped tracking and sparse trace with the paper's tracker (--paper)
#     matches the committed expected output (test/expected/, made by `make expected` from the
#     float build) within 1e-3 + 1e-5*|x|; the default tracker (innovation gate) is no less
#     accurate than the paper's on the sparse traces (distance within 1 m, pooled);
#  2. accuracy on the LOS environment (open space): >= 90% of angle errors within 40 degrees and
#     >= 90% of distance errors within 1 m, the paper's yardsticks;
#  3. the three AoA methods on sparse sampling: pooled over the four environments' sparse presets
#     (600 sweeps each), the clustering and weighted-average methods have a lower mean raw angle
#     error and a larger fraction within 40 degrees than the basic method.
set -u
BIN=${1:?usage: test_traces.sh BINDIR}
HERE=$(dirname "$0")
T=$(mktemp -d /tmp/arrest-traces-test.XXXXXX)
trap 'rm -rf "$T"' EXIT
fails=0
pass=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }
ENVS="open hallway office home"

# 1. expected outputs
for env in $ENVS; do
    for kind in track sparse; do
        if ! "$BIN/arrest-replay" --paper --calib "traces/$env-calib.csv" "traces/$env-$kind.csv" > "$T/$env-$kind.csv" 2>"$T/err"; then
            bad "replay $env-$kind failed: $(cat "$T/err")"
            continue
        fi
        if python3 "$HERE/compare_csv.py" "test/expected/$env-$kind.csv" "$T/$env-$kind.csv"; then ok; else bad "$env-$kind differs from test/expected"; fi
    done
done

# 1b. the default tracker against the paper's on the sparse traces: distance errors within 1 m
within1() { awk '/distance/ { for (i = 1; i <= NF; i++) if ($i == "within") { v = $(i + 3); sub("%", "", v); print v } }' "$1"; }
sd=0; sp=0
for env in $ENVS; do
    "$BIN/arrest-replay" --truth --calib "traces/$env-calib.csv" "traces/$env-sparse.csv" 2>"$T/sd" >/dev/null
    "$BIN/arrest-replay" --paper --truth --calib "traces/$env-calib.csv" "traces/$env-sparse.csv" 2>"$T/sp" >/dev/null
    sd=$(awk -v a="$sd" -v b="$(within1 "$T/sd")" 'BEGIN { print a + b }')
    sp=$(awk -v a="$sp" -v b="$(within1 "$T/sp")" 'BEGIN { print a + b }')
done
awk -v d="$sd" -v p="$sp" 'BEGIN { exit !(d >= p) }' && ok || bad "sparse traces: default within 1 m (sum of 4) $sd% < paper $sp%"
echo "test_traces: sparse traces, distance within 1 m summed over 4 environments: default $sd%, paper $sp%"

# 2. LOS accuracy (the --truth summary: "within 1 m: X%", "within 40 deg: X%")
"$BIN/arrest-replay" --calib traces/open-calib.csv --truth traces/open-track.csv 2>"$T/sum" >/dev/null
d=$(awk '/distance/ { for (i = 1; i <= NF; i++) if ($i == "within") { v = $(i + 3); sub("%", "", v); print v } }' "$T/sum")
a=$(awk '/angle/ { for (i = 1; i <= NF; i++) if ($i == "within") { v = $(i + 3); sub("%", "", v); print v } }' "$T/sum")
awk -v d="$d" -v a="$a" 'BEGIN { exit !(d >= 90 && a >= 90) }' && ok || bad "LOS accuracy: distance within 1 m $d%, angle within 40 deg $a% (need >= 90 each)"
echo "test_traces: open-track: distance within 1 m $d%, angle within 40 deg $a%"

# 3. AoA methods on sparse sampling, raw observations (aoa_obs_deg against the truth)
for env in $ENVS; do
    cmd=$(head -1 "traces/$env-sparse.csv" | sed 's/^# arrest-trace 1 synthetic generator="arrest-synth //; s/"$//; s/--sweeps [0-9]*/--sweeps 600/; s/--seed [0-9]*/--seed 901/')
    eval "\"$BIN/arrest-synth\" $cmd" > "$T/big-$env.csv" || bad "arrest-synth $env failed"
    for m in basic cluster weighted; do
        "$BIN/arrest-replay" --calib "traces/$env-calib.csv" --method $m "$T/big-$env.csv" 2>/dev/null |
        awk -F, -v env=$env -v m=$m 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
            $c["err_aoa_deg"] != "" { t = $c["aoa_est_deg"] - $c["err_aoa_deg"]; e = $c["aoa_obs_deg"] - t;
              while (e >= 180) e -= 360; while (e < -180) e += 360; if (e < 0) e = -e;
              s += e; n++; if (e <= 40) w++ }
            END { printf "%s %s %.4f %.4f\n", env, m, s / n, 100 * w / n }'
    done
done > "$T/methods"
awk '{ printf "test_traces: sparse %-8s %-9s mean raw angle error %6.2f deg, within 40 deg %5.1f%%\n", $1, $2, $3, $4 }' "$T/methods"
awk '{ s[$2] += $3; w[$2] += $4; n[$2]++ }
     END { for (m in s) printf "test_traces: pooled %-9s %6.2f deg, %5.1f%%\n", m, s[m] / n[m], w[m] / n[m];
           exit !(s["cluster"] < s["basic"] && s["weighted"] < s["basic"] && w["cluster"] > w["basic"] && w["weighted"] > w["basic"]) }' "$T/methods" \
    && ok || bad "clustering/weighted do not beat basic on the pooled sparse environments"

echo "test_traces: $pass passed, $fails failed"
[ "$fails" = 0 ]
