#!/bin/sh
# The command-line conventions every tool keeps (docs/install.md, "Conventions"), as coreutils do:
# --help and --version answer on stdout with status 0, an unknown option is refused with status 2
# and a message prefixed with the program's name; a closed stdout pipe ends a tool quietly with
# SIGPIPE's status; SIGINT and SIGTERM stop it cleanly with 130 and 143; "-" reads standard input.
# Usage: test/cli/test_conventions.sh BINDIR GAINS_TOOL
#
# NETWORK SAFETY: arrest-listen subscribes over LCM below: the script re-executes itself inside a
# private network namespace (netns.sh).
set -u
BIN=${1:?usage: test_conventions.sh BINDIR GAINS_TOOL}
GAINS=${2:?}
HERE=$(cd "$(dirname "$0")" && pwd)
NETNS_DIR=$HERE
. "$NETNS_DIR/netns_lib.sh"
netns_enter test_conventions "$0" "$@"

T=$(mktemp -d /tmp/arrest-conventions-test.XXXXXX)
trap 'rm -rf "$T"' EXIT
pass=0
fails=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }

# 1. --help, --version, an unknown option: every tool
for tool in "$BIN"/arrest-* "$GAINS"; do
    name=$(basename "$tool")
    "$tool" --help >"$T/out" 2>"$T/err"
    st=$?
    [ $st = 0 ] && grep -q "^Usage: $name" "$T/out" && ok ||
        bad "$name --help: status $st, $(head -c 100 "$T/out")"
    "$tool" --version >"$T/out" 2>"$T/err"
    st=$?
    [ $st = 0 ] && head -1 "$T/out" | grep -q "^$name .*[0-9]\.[0-9]" && ok ||
        bad "$name --version: status $st, $(head -c 100 "$T/out")"
    "$tool" --no-such-option >"$T/out" 2>"$T/err"
    st=$?
    [ $st = 2 ] && head -1 "$T/err" | grep -q "^$name: " && ok ||
        bad "$name --no-such-option: status $st, stderr '$(head -1 "$T/err")'"
done

# 2. a closed pipe: quiet, SIGPIPE's status (141 = 128 + 13); the tool's output is far larger
#    than a pipe buffer
CAL="--d0 3 --pref -40"
"$BIN/arrest-synth" --seed 5 --sweeps 300 >"$T/big.csv" 2>/dev/null
closed_pipe() {
    what=$1
    shift
    ( "$@" 2>"$T/pipe.err"; echo $? >"$T/pipe.st" ) | head -c 1000 >/dev/null
    st=$(cat "$T/pipe.st")
    if [ "$st" = 141 ] && ! grep -qi "pipe\|write error" "$T/pipe.err"; then
        ok
    else
        bad "$what | head: status $st, stderr '$(head -c 200 "$T/pipe.err")'"
    fi
}
closed_pipe arrest-synth "$BIN/arrest-synth" --seed 5 --sweeps 300
closed_pipe arrest-replay "$BIN/arrest-replay" $CAL --loop "$T/big.csv"
closed_pipe "arrest-replay, stdin" sh -c "\"$BIN/arrest-replay\" $CAL - <\"$T/big.csv\""
closed_pipe "arrest-replay --mcap" "$BIN/arrest-replay" $CAL --loop --mcap "$T/p.mcap" "$T/big.csv"
[ -f "$T/p.mcap" ] && ! ls "$T" | grep -q 'tmp-' && ok ||
    bad "arrest-replay --mcap | head: the recording was not finished and renamed"
if "$BIN/arrest-listen" --version | grep -q lcm; then
    "$BIN/arrest-replay" $CAL --loop --duration 2000 --lcm-log "$T/big.log" "$T/big.csv" \
        >/dev/null 2>&1
    closed_pipe arrest-listen "$BIN/arrest-listen" --lcm-log-read "$T/big.log"
fi

# 3. SIGTERM and SIGINT: a clean stop at a row boundary, 143 and 130
signalled() {
    what=$1
    sig=$2
    want=$3
    shift 3
    "$@" >"$T/sig.out" 2>"$T/sig.err" &
    p=$!
    sleep 1
    kill "-$sig" $p
    wait $p
    st=$?
    [ $st = "$want" ] && ok || bad "$what: SIG$sig gave $st, expected $want: $(head -c 200 "$T/sig.err")"
}
for s in TERM:143 INT:130; do
    signalled "arrest-replay --rate 1" "${s%:*}" "${s#*:}" "$BIN/arrest-replay" $CAL --rate 1 \
        --mcap "$T/s.mcap" "$T/big.csv"
    [ -f "$T/s.mcap" ] && ok || bad "arrest-replay: no MCAP file after SIG${s%:*}"
    rm -f "$T/s.mcap"
    signalled arrest-synth "${s%:*}" "${s#*:}" "$BIN/arrest-synth" --seed 1 --sweeps 10000000 -o "$T/s.csv"
    signalled arrest-emulate "${s%:*}" "${s#*:}" "$BIN/arrest-emulate" --runs 100000
    if "$BIN/arrest-listen" --version | grep -q lcm; then
        signalled "arrest-listen --lcm" "${s%:*}" "${s#*:}" "$BIN/arrest-listen" --lcm
    fi
done

# 4. "-" reads standard input: the trace of arrest-replay, the log of arrest-listen
"$BIN/arrest-replay" $CAL "$T/big.csv" >"$T/file.out" 2>/dev/null
"$BIN/arrest-replay" $CAL - <"$T/big.csv" >"$T/stdin.out" 2>/dev/null
cmp -s "$T/file.out" "$T/stdin.out" && ok || bad "arrest-replay -: output differs"
if "$BIN/arrest-listen" --version | grep -q lcm; then
    "$BIN/arrest-listen" --lcm-log-read "$T/big.log" >"$T/file.out" 2>/dev/null
    cat "$T/big.log" | "$BIN/arrest-listen" --lcm-log-read - >"$T/stdin.out" 2>/dev/null
    st=$?
    [ $st = 0 ] && [ -s "$T/file.out" ] && cmp -s "$T/file.out" "$T/stdin.out" && ok ||
        bad "arrest-listen --lcm-log-read - (status $st): output differs from the file's"
fi

echo "test_conventions: $pass passed, $fails failed"
[ "$fails" = 0 ]
