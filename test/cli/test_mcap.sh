#!/bin/sh
# End-to-end tests of the MCAP recordings: arrest-replay --mcap and arrest-listen --mcap, read back
# with the official `mcap` reader (PyPI, in the project venv) by test/cli/mcap_check.py.
# Usage: test/cli/test_mcap.sh BINDIR      (PY: the venv's python, default build/venv/bin/python)
#
# NETWORK SAFETY: the live DDS case runs inside a private network namespace (netns.sh), like the
# LCM log cases (no traffic, but they load the middleware): the script re-executes itself there.
set -u
BIN=${1:?usage: test_mcap.sh BINDIR}
HERE=$(cd "$(dirname "$0")" && pwd)
NETNS_DIR=$HERE
. "$NETNS_DIR/netns_lib.sh"
netns_enter test_mcap "$0" "$@"

R="$BIN/arrest-replay"
L="$BIN/arrest-listen"
PY=${PY:-build/venv/bin/python}
CHECK="$HERE/mcap_check.py"
need_tools test_mcap "make tools" "$R" "$L"
if ! "$PY" -c "import mcap" 2>/dev/null; then
    echo "test_mcap: $PY cannot import mcap (make deps installs it into build/venv)" >&2
    exit 1
fi
T=$(mktemp -d /tmp/arrest-mcap-test.XXXXXX)
trap 'rm -rf "$T"' EXIT
fails=0
pass=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }
# check WHAT ARGS...: mcap_check.py must accept the file
check() {
    what=$1
    shift
    if "$PY" "$CHECK" "$@" >"$T/check.out" 2>"$T/check.err"; then
        ok
        echo "  $what: $(cat "$T/check.out")"
    else
        bad "$what: $(cat "$T/check.err" "$T/check.out" | head -c 600)"
    fi
}
# refuse WHAT PATTERN ARGS...: mcap_check.py must reject the file with PATTERN on stderr
refuse() {
    what=$1
    pat=$2
    shift 2
    if "$PY" "$CHECK" "$@" >"$T/check.out" 2>"$T/check.err"; then
        bad "$what: a corrupt file was accepted"
    elif grep -qi -- "$pat" "$T/check.err"; then
        ok
    else
        bad "$what: rejected, but not for '$pat': $(head -c 400 "$T/check.err")"
    fi
}
# flip FILE OFFSET OUT: a copy of FILE with one byte inverted
flip() {
    "$PY" -c "import sys; b = bytearray(open(sys.argv[1], 'rb').read()); o = int(sys.argv[2]); \
b[o] ^= 0xFF; open(sys.argv[3], 'wb').write(b)" "$1" "$2" "$3"
}

CAL="--calib traces/open-calib.csv"
TRACE=traces/open-track.csv
N=$(awk -F, '!/^#/ && NR > 1 && $2 ~ /^[0-9]+$/ { s[$2] = 1 } END { print length(s) }' "$TRACE")

# 1. arrest-replay --mcap: every estimate equals stdout, every sweep the trace's bins
if "$R" $CAL --format jsonl --mcap "$T/replay.mcap" "$TRACE" >"$T/replay.jsonl" 2>"$T/err"; then
    ok
else
    bad "arrest-replay --mcap failed: $(head -c 300 "$T/err")"
fi
check "replay" "$T/replay.mcap" --jsonl "$T/replay.jsonl" --trace "$TRACE" --estimates "$N" \
    --sweeps "$N" --min-chunks 2
# stdout is unchanged by --mcap
"$R" $CAL --format jsonl "$TRACE" >"$T/plain.jsonl" 2>/dev/null
cmp -s "$T/plain.jsonl" "$T/replay.jsonl" && ok || bad "--mcap changed stdout"
ls "$T" | grep -q 'tmp-' && bad "a temporary file was left: $(ls "$T")" || ok

# 2. the checks can fail: one byte flipped in a chunk, in the summary, in the footer's CRC
size=$(wc -c <"$T/replay.mcap")
chunk=$("$PY" -c "import sys; from mcap.reader import make_reader; \
print(make_reader(open(sys.argv[1], 'rb')).get_summary().chunk_indexes[0].chunk_start_offset)" \
    "$T/replay.mcap")
flip "$T/replay.mcap" $((chunk + 2000)) "$T/bad-chunk.mcap" # inside the first chunk's records
refuse "chunk byte flipped" "crc" "$T/bad-chunk.mcap"
flip "$T/replay.mcap" 100 "$T/bad-schema.mcap" # a schema: only the data section CRC covers it
refuse "schema byte flipped" "data section CRC" "$T/bad-schema.mcap"
flip "$T/replay.mcap" $((size - 8 - 29 - 40)) "$T/bad-summary.mcap" # a Summary Offset record
refuse "summary byte flipped" "summary" "$T/bad-summary.mcap"
flip "$T/replay.mcap" $((size - 8 - 2)) "$T/bad-footer.mcap" # the summary CRC itself
refuse "summary CRC flipped" "summary CRC" "$T/bad-footer.mcap"
check "replay, other run" "$T/replay.mcap" --estimates "$N"
refuse "wrong count" "estimates" "$T/replay.mcap" --estimates $((N + 1))

# 3. arrest-listen --mcap from an LCM event log: byte-identical messages
if "$R" $CAL --lcm-log "$T/run.log" --publish-sweeps "$TRACE" >/dev/null 2>"$T/err"; then
    "$L" --lcm-log-read "$T/run.log" --mcap "$T/listen-est.mcap" >/dev/null 2>"$T/err1"
    s1=$?
    "$L" --lcm-log-read "$T/run.log" --sweeps --mcap "$T/listen-sweep.mcap" >/dev/null 2>"$T/err2"
    s2=$?
    if [ $s1 = 0 ] && [ $s2 = 0 ]; then
        ok
        check "listen, LCM log, estimates" "$T/listen-est.mcap" --estimates "$N" --sweeps 0 \
            --same-as "$T/replay.mcap" /arrest/estimate
        check "listen, LCM log, sweeps" "$T/listen-sweep.mcap" --estimates 0 --sweeps "$N" \
            --trace "$TRACE" --same-as "$T/replay.mcap" /arrest/sweep
    else
        bad "arrest-listen --mcap exited $s1/$s2: $(cat "$T/err1" "$T/err2" | head -c 300)"
    fi
else
    echo "  (no LCM in this build: the LCM log cases are skipped)"
fi

# 4. live over DDS (reliable, keep-all): the listener's recording equals the replay's
if "$L" --version | grep -q dds; then
    "$L" --dds --count "$N" --timeout 60 --mcap "$T/live.mcap" >/dev/null 2>"$T/live.err" &
    lp=$!
    i=0
    while ! grep -q listening "$T/live.err" 2>/dev/null && [ $i -lt 200 ]; do
        sleep 0.05
        i=$((i + 1))
    done
    "$R" $CAL --publish dds --dds-depth 0 --wait-readers 1 "$TRACE" >/dev/null 2>"$T/pub.err" ||
        bad "publisher: $(head -c 300 "$T/pub.err")"
    if wait $lp; then
        ok
        check "listen, live DDS" "$T/live.mcap" --estimates "$N" --same-as "$T/replay.mcap" \
            /arrest/estimate
    else
        bad "live listener: $(head -c 300 "$T/live.err")"
    fi
fi

# 5. errors: an unwritable path is an I/O error (exit 1) and leaves nothing behind
"$R" $CAL --mcap "$T/no/such/dir/x.mcap" "$TRACE" >/dev/null 2>"$T/err"
st=$?
if [ $st = 1 ] && grep -q "arrest-replay: MCAP: .*No such file" "$T/err"; then ok; else
    bad "unwritable --mcap: exit $st, $(head -c 200 "$T/err")"; fi
"$R" $CAL --mcap "" "$TRACE" >/dev/null 2>"$T/err"
[ $? = 2 ] && ok || bad "--mcap '' is not a usage error"

echo "test_mcap: $pass passed, $fails failed"
[ "$fails" = 0 ]
