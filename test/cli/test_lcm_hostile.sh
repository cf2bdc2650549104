#!/bin/sh
# test_lcm_hostile.sh: arrest-listen --lcm (and --lcm --sweeps) survives hostile LCM datagrams
# and still receives the real traffic that follows, and what it writes is what arrest-replay
# reads, and its loss report says what it cannot know (docs/reliability.md, R1, R2, R3, R4, R9).
# Usage: test/cli/test_lcm_hostile.sh BINDIR
#
# NETWORK SAFETY: every LCM process below (listeners, arrest-replay --publish, the Python
# injector) runs inside one private network namespace that has only loopback (netns.sh); the
# injector itself refuses to send outside one.
#
# The hostile datagrams (test/cli/lcm_inject.py, an encoder of its own) come first, then a real
# publisher. Would fail on the code before the fix: the first datagram (an LC03 fragment with
# offset 0xFFFFFFF0 and size 100000) made liblcm 1.3.1's receive thread write out of bounds and
# arrest-listen --lcm exit 139 (checked by running this script against that build); the hostile
# Sweeps made it write 13.1 M rows, non-finite times, ids outside the trace's range and angles
# of 197 degrees, which arrest-replay refuses; non-finite Estimates were printed as received.
set -u
BIN=${1:?usage: test_lcm_hostile.sh BINDIR}
HERE=$(cd "$(dirname "$0")" && pwd)
NETNS_DIR=$HERE
. "$NETNS_DIR/netns_lib.sh"
netns_enter test_lcm_hostile "$0" "$@"

R="$BIN/arrest-replay"
L="$BIN/arrest-listen"
S="$BIN/arrest-synth"
PY=${PYTHON:-/usr/bin/python3}
need_tools test_lcm_hostile "make tools" "$R" "$L" "$S"
case " $("$L" --version | sed -n 's/.*middleware: //p') " in
*" lcm "*) ;;
*) echo "test_lcm_hostile: this build has no LCM: nothing to test"; exit 0 ;;
esac
T=$(mktemp -d /tmp/arrest-lcm-hostile.XXXXXX)
PIDS=""
cleanup() {
    for p in $PIDS; do kill "$p" 2>/dev/null; done
    rm -rf "$T"
}
trap cleanup EXIT
fails=0
pass=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }
U='udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304'
CAL="--eta 2 --pref -40"
TO="timeout 120"

# listening NAME: wait (at most 10 s) until a background listener has its socket
listening() {
    i=0
    while [ $i -lt 200 ]; do
        grep -q listening "$T/$1.err" 2>/dev/null && return 0
        sleep 0.05
        i=$((i + 1))
    done
    bad "$1 never started listening: $(head -c 300 "$T/$1.err")"
    return 1
}
# counted NAME FIELD WANT PATTERN: the listener's stderr line PATTERN carries WANT (0: no line)
counted() {
    got=$(sed -n "s/.*[: ]\([0-9][0-9]*\) $4.*/\1/p" "$T/$1.err" | head -1)
    [ "${got:-0}" = "$3" ] && ok || bad "$1: $2 counted ${got:-0}, expected $3: $(cat "$T/$1.err")"
}

# A short trace, its estimates, and event logs of both channels (fingerprints for the injector)
"$S" --sweeps 300 --beacon-hz 20 --seed 11 > "$T/t.csv" 2>/dev/null || bad "arrest-synth failed"
"$R" $CAL "$T/t.csv" > "$T/t.ref" 2>/dev/null || bad "replay of the trace failed"
"$R" $CAL --lcm-log "$T/est.log" "$T/t.csv" > /dev/null 2>&1 || bad "--lcm-log failed"
"$R" $CAL --publish-sweeps --lcm-log "$T/sw.log" "$T/t.csv" > /dev/null 2>&1 ||
    bad "--publish-sweeps --lcm-log failed"

# run KIND NAME LISTEN-OPTS: a listener, the hostile datagrams of KIND, then the real publisher
run() {
    want_refused=unknown want_undecodable=unknown want_malformed=unknown
    $TO "$L" --lcm --lcm-url "$U" --count 300 --timeout 60 $3 > "$T/$2.out" 2> "$T/$2.err" &
    lp=$!
    PIDS="$PIDS $lp"
    listening "$2" || return
    "$PY" "$HERE/lcm_inject.py" send "$1" "$T/est.log" "$T/sw.log" > "$T/$2.exp" 2> "$T/$2.pyerr" ||
        bad "$2: injector failed: $(cat "$T/$2.pyerr")"
    sleep 0.3
    $TO "$R" $CAL --rate 2000 --publish lcm --lcm-url "$U" $4 "$T/t.csv" > /dev/null \
        2> "$T/$2.perr" || bad "$2: publisher failed: $(cat "$T/$2.perr")"
    wait "$lp"
    rc=$?
    [ "$rc" = 0 ] && ok || bad "$2: arrest-listen exited $rc, expected 0: $(tail -c 400 "$T/$2.err")"
    for f in refused undecodable malformed; do
        eval "$(sed -n "s/.*$f=\([0-9]*\).*/want_$f=\1/p" "$T/$2.exp")"
    done
}

# 1. the Estimate channel: every real estimate arrives, byte for byte; the hostile ones counted
run estimate est "" ""
cmp -s "$T/est.out" "$T/t.ref" && ok ||
    bad "estimates after hostile datagrams differ from arrest-replay's: $(diff "$T/est.out" "$T/t.ref" | head -3)"
counted est "refused datagrams" "$want_refused" "refused (malformed LC02"
counted est "incomplete reassemblies" 1 "fragmented"
counted est "undecodable messages" "$want_undecodable" "not an arrest message"
counted est "malformed Estimates" "$want_malformed" "malformed Estimate"
grep -q "robot 0: 300 estimates received (sweeps 0..299), 0 lost" "$T/est.err" && ok ||
    bad "estimate loss report: $(cat "$T/est.err")"

# 2. the Sweep channel: the trace written is what arrest-replay reads, and replays to the same
#    estimates; no hostile Sweep reached it (its size stays that of 300 real sweeps)
run sweep sw "--sweeps" "--publish-sweeps"
counted sw "refused datagrams" "$want_refused" "refused (malformed LC02"
counted sw "malformed Sweeps" "$want_malformed" "malformed Sweep"
rows=$(grep -vc '^[#t]' "$T/sw.out")
samples=$(grep -vc '^[#t]' "$T/t.csv")
[ "$rows" = "$samples" ] && ok || bad "sweeps: $rows rows written, the trace has $samples samples"
if "$R" $CAL "$T/sw.out" > "$T/sw.re" 2> "$T/sw.reerr"; then
    ok
    cut -d, -f1-18 "$T/sw.re" > "$T/sw.cut"
    cut -d, -f1-18 "$T/t.ref" > "$T/t.cut"
    cmp -s "$T/sw.cut" "$T/t.cut" && ok || bad "the received trace replays to other estimates"
else
    bad "arrest-replay refuses arrest-listen --sweeps' output: $(head -c 300 "$T/sw.reerr")"
fi

# 3. a listener on a URL it cannot receive: a usage-free runtime error, exit 1
"$L" --lcm --lcm-url "file:///tmp/x.log" --timeout 1 > /dev/null 2> "$T/url.err"
[ $? = 1 ] && grep -q "udpm:// only" "$T/url.err" && ok || bad "file:// URL: $(cat "$T/url.err")"
"$L" --lcm --lcm-url "udpm://10.0.0.1:7667" --timeout 1 > /dev/null 2> "$T/url.err"
[ $? = 1 ] && grep -q "multicast group" "$T/url.err" && ok || bad "unicast URL: $(cat "$T/url.err")"

# 4. the loss report says what it cannot know (R3; before: 50 publishers, 3,278 of 7,500
#    estimates arrived, every robot's line said "0 lost" and two robots had no line at all), and
#    counts the losses at the end of a stream against --end-sweep and --count
"$L" --lcm-log-read "$T/est.log" --robots 0,5 > /dev/null 2> "$T/rob.err"
grep -q "robot 5: no estimates received (expected: --robots)" "$T/rob.err" && ok ||
    bad "--robots: the silent robot is not named: $(cat "$T/rob.err")"
grep -q "not counted: estimates lost before a robot's first or after its last" "$T/rob.err" && ok ||
    bad "the report does not say what it cannot count: $(cat "$T/rob.err")"
# losses at the end of a stream, against --end-sweep and --count: the trace's sweeps 0..249
# without 100..109 published (240 of 300), the stream announced to end at sweep 299
awk -F, '/^#/ || $2 == "sweep" || ($2 < 250 && ($2 < 100 || $2 > 109))' "$T/t.csv" > "$T/cut.csv"
"$R" $CAL --lcm-log "$T/cut.log" "$T/cut.csv" > /dev/null 2>&1 || bad "--lcm-log (cut) failed"
"$L" --lcm-log-read "$T/cut.log" --end-sweep 299 --count 300 > /dev/null 2> "$T/end.err"
rc=$?
[ "$rc" = 1 ] && ok || bad "--count not reached: exit $rc, expected 1"
grep -q "robot 0: 240 estimates received (sweeps 0..249), 10 lost (gaps in sweep ids), 50 lost at the end (the stream ends at sweep 299)" "$T/end.err" &&
    ok || bad "--end-sweep: the tail is not counted: $(cat "$T/end.err")"
grep -q "60 of the --count 300 estimates did not arrive" "$T/end.err" && ok ||
    bad "--count: the shortfall is not reported: $(cat "$T/end.err")"
grep -q "not counted: estimates lost before a robot's first received sweep" "$T/end.err" && ok ||
    bad "--end-sweep: the report still says the end is not counted: $(cat "$T/end.err")"

echo "test_lcm_hostile: $pass passed, $fails failed"
[ "$fails" = 0 ]
