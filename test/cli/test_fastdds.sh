#!/bin/sh
# Interoperability with Fast DDS: a subscriber built on Fast DDS from the C++ types fastddsgen
# generates from msg/arrest.idl and msg/arrest_msgs.idl (test/cli/fastdds_listen.cpp) receives
# every estimate of arrest-replay --publish dds and of arrest-replay --ros2, and prints them as
# the same CSV rows, byte for byte.
# Usage: test/cli/test_fastdds.sh BINDIR FASTDDS_LISTEN
#
# NETWORK SAFETY: every DDS process below runs inside one private network namespace that has
# only loopback (test/cli/netns.sh); started outside one, the script re-executes itself there.
set -u
BIN=${1:?usage: test_fastdds.sh BINDIR FASTDDS_LISTEN}
FL=${2:?usage: test_fastdds.sh BINDIR FASTDDS_LISTEN}
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
NETNS_DIR=$HERE
. "$NETNS_DIR/netns_lib.sh"
netns_enter test_fastdds "$0" "$@"

R="$BIN/arrest-replay"
need_tools test_fastdds "make tools and the Fast DDS listener" "$R" "$FL"
T=$(mktemp -d /tmp/arrest-fastdds-test.XXXXXX)
trap 'rm -rf "$T"' EXIT
fails=0
pass=0
TRACE="$ROOT/traces/office-track.csv"
PREC=$("$R" --version | grep -q "double arrest_real_t" && echo 17 || echo 9)

for mode in dds ros2; do
    flag="--publish dds"
    [ "$mode" = ros2 ] && flag="--ros2"
    "$FL" "$mode" 80 60 "$PREC" > "$T/f.csv" 2> "$T/f.err" &
    fpid=$!
    # shellcheck disable=SC2086
    "$R" --eta 2 --pref -40 $flag --wait-readers 1 --wait-timeout 30 "$TRACE" \
        > "$T/r.csv" 2> "$T/r.err"
    rrc=$?
    wait "$fpid"
    frc=$?
    tail -n +2 "$T/r.csv" > "$T/rows.csv"
    if [ "$rrc" = 0 ] && [ "$frc" = 0 ] && cmp -s "$T/rows.csv" "$T/f.csv"; then
        pass=$((pass + 1))
    else
        fails=$((fails + 1))
        echo "FAIL: test_fastdds: $mode: replay exit $rrc, Fast DDS listener exit $frc," \
             "$(wc -l < "$T/f.csv") of 80 rows; $(head -c 300 "$T/f.err") $(head -c 200 "$T/r.err")"
        diff "$T/rows.csv" "$T/f.csv" | head -4
    fi
done
echo "test_fastdds: $pass passed, $fails failed"
[ "$fails" = 0 ]
