#!/bin/sh
# DDS Security of arrest-replay and arrest-listen (--dds-security DIR, docs/security.md), with
# the demo PKI of scripts/dds-pki.sh made afresh in a temporary directory:
#   - the ground station's listener receives every estimate of an authenticated robot, byte for
#     byte, and nothing else;
#   - a participant without a certificate, one with a certificate of another CA and one whose
#     permissions cover another topic receive none of it, and none of what they (or a robot
#     speaking for another robot, or writing outside its own partition) send reaches it;
#   - a capture of every frame on lo shows none of the published values in plaintext, while the
#     same capture without security shows all of them (the search works).
# Usage: test/cli/test_security.sh BINDIR INJECT
#   INJECT: the test participant test/cli/dds_inject.c (make builds it as $(O)/test/dds_inject)
#
# NETWORK SAFETY: every DDS process below runs inside one private network namespace that has
# only loopback (test/cli/netns.sh); started outside one, the script re-executes itself there.
set -u
BIN=${1:?usage: test_security.sh BINDIR INJECT}
INJ=${2:?usage: test_security.sh BINDIR INJECT}
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
NETNS_DIR=$HERE
. "$NETNS_DIR/netns_lib.sh"
netns_enter test_security "$0" "$@"

R="$BIN/arrest-replay"
L="$BIN/arrest-listen"
need_tools test_security "make tools" "$R" "$L" "$INJ"
T=$(mktemp -d /tmp/arrest-security-test.XXXXXX)
trap 'rm -rf "$T"' EXIT
fails=0
pass=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: test_security: $*"; fails=$((fails + 1)); }
check() { # check DESCRIPTION... -- command...: the command succeeds
    what=""
    while [ "$1" != "--" ]; do what="$what $1"; shift; done
    shift
    if "$@"; then ok; else bad "$what"; fi
}
TRACE="$ROOT/traces/office-track.csv"
CAL="--eta 2 --pref -40"
REAL=$("$R" --version | grep -q "double arrest_real_t" && echo double || echo float)

sh "$ROOT/scripts/dds-pki.sh" --decoy "$T/pki" 1 > /dev/null &&
    sh "$ROOT/scripts/dds-pki.sh" --ca-name "another CA" "$T/other" 7 > /dev/null ||
    { echo "FAIL: test_security: scripts/dds-pki.sh failed"; exit 1; }
A=$T/pki
B=$T/other

# capture NAME: start capturing lo into $T/NAME.pcap (bounded: 40 s); sets CAP
capture() {
    python3 "$HERE/lo_capture.py" "$T/$1.pcap" 40 2> "$T/$1.cap.err" &
    CAP=$!
    i=0
    while ! grep -q capturing "$T/$1.cap.err" 2> /dev/null && [ $i -lt 50 ]; do
        sleep 0.1; i=$((i + 1))
    done
}

# ---- secured: the ground station, three outsiders, and the attempts to inject ----
capture secure
"$L" --dds --dds-security "$A/ground" --timeout 14 > "$T/g.csv" 2> "$T/g.err" & G=$!
"$L" --dds --timeout 14 > "$T/p.csv" 2> "$T/p.err" & P=$!
"$L" --dds --dds-security "$B/ground" --timeout 14 > "$T/o.csv" 2> "$T/o.err" & O=$!
"$L" --dds --dds-security "$A/decoy" --timeout 14 > "$T/d.csv" 2> "$T/d.err" & D=$!
sleep 1
"$R" $CAL --publish dds --dds-security "$A/robot_1" --robot-id 1 --rate 20 --wait-readers 1 \
    --wait-timeout 10 "$TRACE" > "$T/r.csv" 2> "$T/r.err" & RP=$!
"$INJ" - 3 3 20 2> "$T/i_plain.err" & I1=$!
"$INJ" "$B/robot_7" 7 7 20 2> "$T/i_other.err" & I2=$!
"$INJ" "$A/decoy" 8 8 20 2> "$T/i_decoy.err" & I3=$!
"$INJ" "$A/robot_1" 1 2 20 2> "$T/i_spoof.err" & I4=$!
"$INJ" "$A/robot_1" 2 2 20 2> "$T/i_part.err" & I5=$!
wait $RP; rrc=$?
wait $I1; i1=$?
wait $I2; i2=$?
wait $I3; i3=$?
wait $I4; i4=$?
wait $I5; i5=$?
wait $G; grc=$?
wait $P
wait $O
wait $D; drc=$?
kill -TERM $CAP 2> /dev/null; wait $CAP

check "authenticated robot: replay exit $rrc: $(head -c 300 "$T/r.err")" -- [ "$rrc" = 0 ]
check "ground station: exit $grc, not every estimate of robot 1 byte for byte:" \
    "$(wc -l < "$T/g.csv") lines; $(head -c 300 "$T/g.err")" -- cmp -s "$T/g.csv" "$T/r.csv"
check "ground station: robot 1's count line: $(cat "$T/g.err")" -- \
    grep -q "robot 1: 80 estimates received (sweeps 0..79), 0 lost" "$T/g.err"
check "ground station heard another robot (an injection got through): $(cat "$T/g.err")" -- \
    sh -c "! grep -Eq 'robot (2|3|7|8):' '$T/g.err'"
check "a robot speaking for robot 2 in its own partition: not dropped and counted:" \
    "$(cat "$T/g.err")" -- grep -q "20 sample(s) dropped: robot_id not the robot" "$T/g.err"
check "spoofing robot: its writer should exist (exit $i4): $(cat "$T/i_spoof.err")" -- [ "$i4" = 0 ]
check "robot 1 writing in robot 2's partition: permitted (exit $i5): $(cat "$T/i_part.err")" -- \
    [ "$i5" = 1 ]
check "decoy (permissions for another topic) could write Estimates (exit $i3):" \
    "$(cat "$T/i_decoy.err")" -- [ "$i3" = 1 ]
check "decoy (permissions for another topic) could read Estimates (exit $drc):" \
    "$(head -c 300 "$T/d.err")" -- sh -c "[ $drc = 1 ] && [ ! -s '$T/d.csv' ]"
check "unauthenticated injector did not run (exit $i1): $(cat "$T/i_plain.err")" -- [ "$i1" = 0 ]
check "other-CA injector did not run (exit $i2): $(cat "$T/i_other.err")" -- [ "$i2" = 0 ]
for who in p o; do
    check "$who listener (no certificate / another CA) received robot 1: $(cat "$T/$who.err")" \
        -- sh -c "! grep -q 'robot 1:' '$T/$who.err' && ! grep -q '^0,0.9991,' '$T/$who.csv'"
done
# the outsiders do talk among their own kind: their silence above is not a broken listener
check "no-certificate listener did not hear the no-certificate injector: $(cat "$T/p.err")" -- \
    grep -q "robot 3: 20 estimates received" "$T/p.err"
check "other-CA listener did not hear the other-CA robot: $(cat "$T/o.err")" -- \
    grep -q "robot 7: 20 estimates received" "$T/o.err"
check "secured capture incomplete: $(tail -1 "$T/secure.cap.err")" -- \
    grep -q " 0 dropped" "$T/secure.cap.err"
secure=$(python3 "$HERE/pcap_values.py" "$T/secure.pcap" "$T/r.csv" "$REAL")
check "capture under DDS Security: $secure published d_est_m values in plaintext" -- \
    [ "${secure%% *}" = 0 ]

# ---- control: the same publication without security, same capture and search ----
capture plain
"$L" --dds --count 80 --timeout 20 > "$T/c.csv" 2> "$T/c.err" & C=$!
"$R" $CAL --publish dds --robot-id 1 --rate 20 --wait-readers 1 "$TRACE" > "$T/rc.csv" \
    2> "$T/rc.err"
wait $C
kill -TERM $CAP 2> /dev/null; wait $CAP
check "unsecured capture incomplete: $(tail -1 "$T/plain.cap.err")" -- \
    grep -q " 0 dropped" "$T/plain.cap.err"
plain=$(python3 "$HERE/pcap_values.py" "$T/plain.pcap" "$T/rc.csv" "$REAL")
check "control capture without security: only $plain values found (the search is broken)" -- \
    [ "$plain" = "80 of 80" ]

# ---- the ROS 2 mode under DDS Security (the permissions name its rt/ topics too) ----
"$L" --ros2 --dds-security "$A/ground" --count 80 --timeout 30 > "$T/s2.csv" 2> "$T/s2.err" &
S2=$!
"$R" $CAL --ros2 --dds-security "$A/robot_1" --robot-id 1 --wait-readers 1 --wait-timeout 20 \
    "$TRACE" > "$T/r2.csv" 2> "$T/r2.err"
wait $S2
check "--ros2 with DDS Security: the ground station did not get every estimate:" \
    "$(head -c 300 "$T/s2.err") $(head -c 200 "$T/r2.err")" -- cmp -s "$T/s2.csv" "$T/r2.csv"

caps=$(tail -1 "$T/secure.cap.err" | sed 's/^lo_capture: //')
capp=$(tail -1 "$T/plain.cap.err" | sed 's/^lo_capture: //')
echo "test_security: secured capture $secure values in plaintext ($caps), unsecured $plain ($capp)"
echo "test_security: $pass passed, $fails failed"
[ "$fails" = 0 ]
