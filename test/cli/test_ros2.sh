#!/bin/sh
# ROS 2 mode of arrest-replay and arrest-listen (--ros2, docs/publishing.md): the option errors,
# arrest-listen --ros2 against arrest-replay --ros2 byte for byte, then test_ros2.py (the PyPI
# cyclonedds binding with types derived from ros2/arrest_msgs/msg/*.msg).
# Usage: test/cli/test_ros2.sh BINDIR PYTHON
#   PYTHON: the project venv's python with the cyclonedds binding (scripts/install-deps.sh)
#
# NETWORK SAFETY: every DDS process below runs inside one private network namespace that has
# only loopback (test/cli/netns.sh); started outside one, the script re-executes itself there.
set -u
BIN=${1:?usage: test_ros2.sh BINDIR PYTHON}
PY=${2:?usage: test_ros2.sh BINDIR PYTHON}
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
NETNS_DIR=$HERE
. "$NETNS_DIR/netns_lib.sh"
netns_enter test_ros2 "$0" "$@"

R="$BIN/arrest-replay"
L="$BIN/arrest-listen"
need_tools test_ros2 "make tools" "$R" "$L"
need_tools test_ros2 "scripts/install-deps.sh makes the venv" "$PY"
T=$(mktemp -d /tmp/arrest-ros2-test.XXXXXX)
trap 'rm -rf "$T"' EXIT
fails=0
pass=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: test_ros2: $*"; fails=$((fails + 1)); }
TRACE="$ROOT/traces/office-track.csv"
CAL="--eta 2 --pref -40"

# usage errors: exit 2 and a message naming the problem
usage() { # usage PATTERN -- command...
    pat=$1; shift 2
    "$@" > "$T/u.out" 2> "$T/u.err"
    rc=$?
    if [ "$rc" = 2 ] && grep -q -- "$pat" "$T/u.err"; then ok; else
        bad "$*: exit $rc, stderr: $(head -c 200 "$T/u.err")"; fi
}
usage "names its topics itself" -- "$R" $CAL --ros2 --dds-topic X "$TRACE"
usage "names its topics itself" -- "$L" --ros2 --dds-sweep-topic X
usage "ros2-namespace" -- "$R" $CAL --ros2-namespace a//b "$TRACE"
usage "ros2-namespace" -- "$R" $CAL --ros2-namespace 7up "$TRACE"
usage "ros2-namespace" -- "$L" --ros2-namespace a/ --count 1
usage "not default or sensor" -- "$R" $CAL --ros2 --qos fast "$TRACE"
usage "is a DDS option" -- "$R" $CAL --publish lcm --qos sensor "$TRACE"
usage "is a DDS option" -- "$L" --lcm --dds-security /nonexistent

# arrest-listen --ros2 prints what arrest-replay --ros2 printed, byte for byte
"$R" $CAL "$TRACE" > "$T/ref.csv"
"$L" --ros2 --count 80 --timeout 60 > "$T/l.csv" 2> "$T/l.err" &
lpid=$!
"$R" $CAL --ros2 --wait-readers 1 --wait-timeout 30 "$TRACE" > "$T/r.csv" 2> "$T/r.err"
rrc=$?
wait "$lpid"
lrc=$?
if [ "$rrc" = 0 ] && [ "$lrc" = 0 ] && cmp -s "$T/ref.csv" "$T/r.csv" &&
    cmp -s "$T/ref.csv" "$T/l.csv"; then ok; else
    bad "arrest-listen --ros2: replay $rrc, listen $lrc, $(wc -l < "$T/l.csv") lines;" \
        "$(head -c 200 "$T/l.err") $(head -c 200 "$T/r.err")"
fi
grep -q "topic rt/arrest/estimate (reliable" "$T/l.err" && ok ||
    bad "arrest-listen --ros2: no 'topic rt/arrest/estimate' line: $(head -c 200 "$T/l.err")"

echo "test_ros2: $pass shell checks passed, $fails failed"
"$PY" "$HERE/test_ros2.py" "$BIN" "$ROOT" || fails=$((fails + 1))
[ "$fails" = 0 ]
