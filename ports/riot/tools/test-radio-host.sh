#!/bin/sh
# test-radio-host.sh BIN: arrest-radio-host decodes the byte-level example of docs/firmware.md
# ("An RSSI record (sweep 7, step 126 = 0x7E, flags 1, -62 dBm, LQI 108, t = 1000 ms) as the
# link sends it", a SYN frame with counter 5 of session 0x2A, with the escaped 7D 5E) written into
# its pseudo-terminal, preceded by line noise, and ACKs it. No SDK needed.
set -eu
BIN=${1:?usage: test-radio-host.sh BIN}
dir=$(mktemp -d /tmp/arrest-radio-host-test.XXXXXX)
trap 'rm -rf "$dir"' EXIT

"$BIN" --pty "$dir/uart" --count 1 --time 5 >"$dir/out.csv" 2>"$dir/err" &
pid=$!
i=0
while [ ! -e "$dir/uart" ] && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
# noise, then 7E FF 1A 01 05 00 2A 00 00 00 01 03 07 00 7D 5E 00 01 C2 FF 6C E8 03 00 00 D0 27 7E
printf 'xx\176\377\032\001\005\000\052\000\000\000\001\003\007\000\175\136\000\001\302\377\154\350\003\000\000\320\047\176' \
    >"$dir/uart"
rc=0
wait $pid || rc=$?
if [ $rc -ne 0 ] || ! grep -q '^[0-9]*,7,126,1,-62,108,1000$' "$dir/out.csv" ||
    ! grep -q 'delivered 1 .*acks sent 1 ' "$dir/err"; then
    echo "test-radio-host: FAIL (exit $rc)" >&2
    cat "$dir/out.csv" "$dir/err" >&2
    exit 1
fi
echo "test-radio-host: ok"
