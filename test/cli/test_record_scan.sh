#!/bin/sh
# test_record_scan.sh BIN RADIO: arrest-record --scan end to end (docs/record.md, "Reception-time
# binning"): build/rec/record_radio plays the radio MCU on a pseudo-terminal in real time (its own
# clock, offset and 150 ppm drift, Poisson beacons at 150/s, the 32-record queue, the library's
# link) and checks every trace row against the antenna's step log at the moment the beacon was
# heard: within 1 bin (1.8 deg), on a clean line, with frames lost and damaged (retransmissions),
# with frames doubled (duplicates) and with the radio stalled 400 ms (a full queue). The faulty
# scenarios must delay records enough that arrival-time binning would be off by >= 4 (lossy)
# and >= 20 (full queue) bins somewhere, and at least 150 rows (a loaded machine slows the link).
# Then usage errors. About 30 s (real time).
set -u
BIN=$1
RADIO=$2
REC=$BIN/arrest-record
TMP=$(mktemp -d "${TMPDIR:-/tmp}/test_record_scan.XXXXXX") || exit 1
trap 'rm -rf "$TMP"' EXIT INT TERM
pass=0
fail=0
# check NAME COMMAND...: ok when COMMAND passes, else FAIL; then COMMAND's output
check() {
    name=$1
    shift
    if "$@" > "$TMP/out" 2>&1; then
        pass=$((pass + 1))
        echo "ok   $name"
    else
        fail=$((fail + 1))
        echo "FAIL $name"
    fi
    sed 's/^/     /' "$TMP/out" | grep -v 'arrest-record: reading\|arrest-record: interrupted$'
}
scenario_once() { # scenario_once SEED MIN_ARRIVAL_BINS RADIO_OPTIONS...
    seed=$1
    amin=$2
    shift 2
    "$RADIO" --seconds 6 --seed "$seed" --min-rows 150 --arrival-min "$amin" "$@" \
        --trace "$TMP/t.csv" --steplog "$TMP/steps" -- \
        "$REC" --scan 2000 --step-log "$TMP/steps" --lqi -o "$TMP/t.csv"
}
scenario() { scenario_once "$@"; }
check "clean line: every row within 1 bin" scenario 1 0
# With frames lost and damaged, a TIME_REQ or its answer is sometimes retransmitted at the start:
# the first clock estimate is then +-25 ms wide until a clean round trip; records whose time is
# less certain than one bin get no row (imprecise) instead of a row up to 3 bins off.
check "5 % of frames lost, 3 % damaged: within 1 bin" scenario 2 4 --loss 0.05 --damage 0.03
check "10 % of frames doubled: within 1 bin" scenario 3 0 --dup 0.1
check "radio stalled 400 ms (queue full), 2 % lost, 1 % damaged, 2 % doubled: within 1 bin" \
    scenario 4 20 --pause 400 --loss 0.02 --damage 0.01 --dup 0.02

usage() { # usage ARGS...: exit 2, one line and the hint
    "$REC" "$@" > /dev/null 2> "$TMP/err"
    rc=$?
    [ "$rc" -eq 2 ] && grep -q "Try 'arrest-record --help'" "$TMP/err"
}
printf '' > "$TMP/empty"
check "--scan on a file: exit 2" usage --scan 2000 "$TMP/empty"
check "--step-log without --scan: exit 2" usage --step-log "$TMP/s" "$TMP/empty"
check "--scan with --no-ack: exit 2" usage --scan 2000 --no-ack "$TMP/empty"
check "--scan 100 (below 200 ms): exit 2" usage --scan 100 "$TMP/empty"
echo "test_record_scan: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
