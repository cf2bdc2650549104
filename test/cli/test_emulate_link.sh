#!/bin/sh
# test_emulate_link.sh: arrest-emulate's serial-link model (--link-loss, --bin-by, --clock-err-ms;
# docs/emulation.md, "The serial link").
#
# Usage: test/cli/test_emulate_link.sh [EMU]     run from the repository root
#
# Setting: Pragmatic, default tracker, --scan concurrent, v_L^max = 1 m/s, v_F^max = 1.8 m/s,
# seeds 1-10 x 300 periods. With a lossy link (5 % of the tries lost: the queue overflows, delays
# reach hundreds of ms) and reception-time binning the results must match the run without the
# link within the tolerances below (the link loses records, so they cannot be equal); with
# arrival-time binning (the paper's prototype) the angle estimate must degrade. The tolerances
# leave room for the records the link loses (about 13 %); the measured figures are printed
# (docs/emulation.md has them for 20 runs, two seed sets).
# Also: the same bytes for the same seed, the link's figures (delays, drops, shifted records)
# and usage errors. About 10 s.
set -u

EMU=${1:-${EMU:-build/bin/arrest-emulate}}
PYTHON=${PYTHON:-/usr/bin/python3}
if [ ! -x "$EMU" ]; then
    echo "test_emulate_link: $EMU not built (make tools)" >&2
    exit 1
fi
TMP=$(mktemp -d "${TMPDIR:-/tmp}/test_emulate_link.XXXXXX") || exit 1
trap 'rm -rf "$TMP"' EXIT INT TERM

pass=0
fail=0
check() { # check NAME COMMAND...
    name=$1
    shift
    if "$@" > "$TMP/out" 2>&1; then
        pass=$((pass + 1))
        echo "ok   $name"
    else
        fail=$((fail + 1))
        echo "FAIL $name"
        sed 's/^/     /' "$TMP/out"
    fi
}

A="-s pragmatic --scan concurrent --vl-max 1 --vf-ratio 1.8 --runs 10 --periods 300 --seed 1"
"$EMU" $A > "$TMP/none.json"
"$EMU" $A --link-loss 0.05 > "$TMP/rec.json"
"$EMU" $A --link-loss 0.05 > "$TMP/rec2.json"
"$EMU" $A --link-loss 0.05 --bin-by arrival > "$TMP/arr.json"
"$EMU" $A --link-loss 0 > "$TMP/clean.json"

# compare NONE OTHER MODE: the figures, printed; MODE match | degrade | clean decides
compare() {
    "$PYTHON" - "$@" <<'EOF'
import json, sys
a = json.load(open(sys.argv[1]))
b = json.load(open(sys.argv[2]))
mode = sys.argv[3]
def figs(r):
    return {"p_within_5m": r["p_within_dth"], "dist_mean_m": r["distance_m"]["mean"],
            "derr_1m": r["dist_err_m"]["within_1m"],
            "aerr_40deg": r["angle_err_deg"]["within_40deg"],
            "verr_1mps": r["speed_err_mps"]["within_1mps"]}
fa, fb = figs(a), figs(b)
for k in fa:
    print(f"{k}: without the link {fa[k]:.4f}, with {fb[k]:.4f}")
l = b["link"]
print("link:", ", ".join(f"{k} {v}" for k, v in l.items()))
ok = True
if mode == "match":
    # tolerances: probabilities within 2-3 points, the mean distance within 10 %
    ok = (abs(fa["p_within_5m"] - fb["p_within_5m"]) <= 0.01 and
          abs(fa["derr_1m"] - fb["derr_1m"]) <= 0.02 and
          abs(fa["aerr_40deg"] - fb["aerr_40deg"]) <= 0.03 and
          abs(fa["verr_1mps"] - fb["verr_1mps"]) <= 0.03 and
          abs(fb["dist_mean_m"] / fa["dist_mean_m"] - 1) <= 0.10)
    # the link was stressed: the queue overflowed, records waited hundreds of ms
    ok = (ok and l["queue_drop_frac"] > 0.01 and l["delay_max_ms"] >= 200 and
          l["delay_mean_ms"] >= 20)
    # the clock error (+-2 ms) moves records by one bin at most: a fraction of the 5 ms steps
    ok = ok and l["shifted_frac"] <= 0.3
elif mode == "degrade":
    ok = (fb["aerr_40deg"] <= fa["aerr_40deg"] - 0.10 and fb["dist_mean_m"] > fa["dist_mean_m"] and
          l["shifted_frac"] >= 0.5)
elif mode == "clean":
    ok = (2.4 <= l["delay_mean_ms"] <= 2.6 and l["delay_max_ms"] <= 5 and
          l["queue_drop_frac"] == 0 and l["retry_drop_frac"] == 0 and
          abs(fa["p_within_5m"] - fb["p_within_5m"]) <= 0.01)
sys.exit(0 if ok else 1)
EOF
}

check "a lossy link, reception-time binning: results as without the link" \
    compare "$TMP/none.json" "$TMP/rec.json" match
check "a lossy link, arrival-time binning (the paper's): the angle estimate degrades" \
    compare "$TMP/none.json" "$TMP/arr.json" degrade
check "a clean link: 2.4 ms a record, no drops" compare "$TMP/none.json" "$TMP/clean.json" clean
check "the same seed gives the same bytes" cmp "$TMP/rec.json" "$TMP/rec2.json"
check "without --link-loss no link figures" sh -c "! grep -q '\"link\"' '$TMP/none.json'"

usage() { # usage ARGS...: exit 2 and one line on stderr
    "$EMU" "$@" > /dev/null 2> "$TMP/err"
    [ $? -eq 2 ] && grep -q "arrest-emulate" "$TMP/err"
}
check "--bin-by without --link-loss: usage error" usage --bin-by arrival
check "--link-loss 1: usage error" usage --link-loss 1
check "--bin-by other: usage error" usage --link-loss 0.1 --bin-by never
check "--clock-err-ms with arrival binning: usage error" \
    usage --link-loss 0.1 --bin-by arrival --clock-err-ms 1
check "--link-loss with controlled errors: usage error" usage --link-loss 0.1 --ctrl-dist-err 1

echo "test_emulate_link: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
