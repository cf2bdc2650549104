#!/bin/sh
# arrest-record --config get|set against a simulated MCU on a pty (build/rec/record_mcu,
# test/cli/record_mcu.c: the library's link and arrest_store_serve, its flash in a file).
# Usage: REC=arrest-record MCU=record_mcu sh test/cli/test_record_config.sh
set -u
REC=${REC:-build/bin/arrest-record}
MCU=${MCU:-build/rec/record_mcu}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0
check() { # check NAME EXPECTED_RC EXPECTED_STDOUT_OR_- CMD...
    name=$1; want=$2; out=$3; shift 3
    "$@" > "$T/out" 2> "$T/err"; rc=$?
    if [ "$rc" -eq "$want" ] && { [ "$out" = - ] || grep -qxF "$out" "$T/out"; }; then
        echo "ok   $name"; pass=$((pass + 1))
    else
        echo "FAIL $name (exit $rc, want $want)"; cat "$T/out" "$T/err"; fail=$((fail + 1))
    fi
}
F=$T/flash.bin
check "get from erased flash: the default" 0 "standoff_m=1 (generation 0)" \
    "$MCU" "$F" -- "$REC" --config get standoff_m
check "set standoff_m=2.5: saved as generation 1" 0 "standoff_m=2.5 (generation 1)" \
    "$MCU" "$F" -- "$REC" --config set standoff_m=2.5
check "get after a new start: 2.5 from flash" 0 "standoff_m=2.5 (generation 1)" \
    "$MCU" "$F" -- "$REC" --config get standoff_m
check "set strategy by name" 0 "strategy=2 (generation 2)" \
    "$MCU" "$F" -- "$REC" --config set strategy=baseline
check "out of range refused before sending (usage)" 2 - \
    "$MCU" "$F" -- "$REC" --config set pathloss.eta=9
grep -q "outside \[1, 8\]" "$T/err" && echo "ok   the range is named" && pass=$((pass + 1)) \
    || { echo "FAIL range message"; fail=$((fail + 1)); }
check "not an integer refused" 2 - "$MCU" "$F" -- "$REC" --config set radio.channel=20.5
check "unknown key refused" 2 - "$MCU" "$F" -- "$REC" --config get no.such
check "set without =VALUE refused" 2 - "$MCU" "$F" -- "$REC" --config set standoff_m
check "a flash write failing: refused by the MCU" 1 - \
    "$MCU" "$F" --broken-flash -- "$REC" --config set standoff_m=3
grep -q "refused by the MCU" "$T/err" && echo "ok   the refusal is reported" \
    && pass=$((pass + 1)) || { echo "FAIL refusal message"; fail=$((fail + 1)); }
check "and nothing changed" 0 "standoff_m=2.5 (generation 2)" \
    "$MCU" "$F" -- "$REC" --config get standoff_m
# two runs against one MCU that keeps running: each run is a new link session (its own nonce);
# with the same nonce the MCU took the second run's request for a stale frame and dropped it
check "a second run against the same running MCU is answered" 0 "standoff_m=2.5 (generation 2)" \
    "$MCU" "$F" -- /bin/sh -c '"$0" --config get standoff_m "$1" > /dev/null &&
        "$0" --config get standoff_m "$1"' "$REC"
check "not a terminal" 1 - "$REC" --config get standoff_m /dev/null
echo "test_record_config: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
