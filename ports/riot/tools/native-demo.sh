#!/bin/sh
# native-demo.sh: the beacon, radio and RangeMote applications as RIOT native processes, linked by
# RIOT's ZEP dispatcher on loopback, with arrest-radio-host as the controller MCU's end of the
# radio application's serial line (a pseudo-terminal). Everything runs inside a private network
# namespace (unshare -rn): nothing can leave the machine.
#
#   RIOTBASE=/path/to/RIOT ports/riot/tools/native-demo.sh [OUT_DIR]
#
# OUT_DIR (default: a new directory under /tmp) receives records.csv (the decoded RSSI records
# and the other messages as '#' lines), uart-rx.bin (the raw bytes the radio application wrote
# on its serial line), host.log, radio.log, beacon.log, rangemote.log, zep.log.
# Builds go to $BUILD (default OUT_DIR/build); RIOT's zep_dispatch is built in its own tree.
#
# Scenario (times from the host tool's start): beacons at 200/s on channel 26; records untagged
# until 2 s; SWEEP_START id 1 at 2 s, SWEEP_STOP at 4.1 s; RADIO_CFG channel 25 at 5 s (the
# beacons stop arriving), RANGE_REQ at 5.2 s (REQ, RDY, GO, RF packet, no ultrasound on native:
# NO_PING), RADIO_CFG channel 26 at 5.6 s (records resume); end at 8 s.
#
# Exit status: 0 when the run produced records, a sweep, a RANGE_RESULT and the exchange captured
# the RangeMote's RF packet; 1 otherwise.

set -eu

: "${RIOTBASE:?set RIOTBASE to a RIOT checkout}"
ROOT=$(cd "$(dirname "$0")/../../.." && pwd)
OUT=${1:-$(mktemp -d /tmp/arrest-native-demo.XXXXXX)}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
BUILD=${BUILD:-$OUT/build}
CC=${CC:-cc}

echo "native-demo: output in $OUT" >&2

# 1. host tool and the three applications (against the SDK checkout in RIOTBASE)
mkdir -p "$BUILD"
$CC -std=c99 -O2 -g -Wall -Wextra -Werror -I"$ROOT/include" \
    "$ROOT/ports/riot/tools/arrest-radio-host.c" "$ROOT/src/firmware/hdlc.c" "$ROOT/src/firmware/link.c" \
    "$ROOT/src/firmware/proto.c" "$ROOT/src/firmware/clock.c" "$ROOT/src/core/types.c" \
    "$ROOT/src/core/strerror.c" -lm -o "$BUILD/arrest-radio-host"
# RIOT's own ZEP dispatcher is part of the SDK checkout: build it there yourself first
# (`make -C $RIOTBASE/dist/tools/zep_dispatch`); this script never builds SDK code.
if [ ! -x "$RIOTBASE/dist/tools/zep_dispatch/bin/zep_dispatch" ]; then
    echo "native-demo: $RIOTBASE/dist/tools/zep_dispatch/bin/zep_dispatch not found;" \
         "build RIOT's dispatcher in your checkout first: make -C \$RIOTBASE/dist/tools/zep_dispatch" >&2
    exit 1
fi
for app in beacon radio rangemote; do
    make -s -C "$ROOT/ports/riot/$app" RIOTBASE="$RIOTBASE" BOARD=native \
        BINDIRBASE="$BUILD/$app" >"$BUILD/make-$app.log" 2>&1 ||
        { cat "$BUILD/make-$app.log" >&2; exit 1; }
done
BIN=$(ls -d "$BUILD/radio"/native*/ | head -n 1)
BOARD_DIR=$(basename "$BIN")

# 2. the run, in a private network namespace with only loopback
cat >"$OUT/run.sh" <<EOF
set -u
ip link set lo up
cd "$OUT"
"$RIOTBASE/dist/tools/zep_dispatch/bin/zep_dispatch" ::1 17754 >zep.log 2>&1 &
ZEP=\$!
sleep 0.3
"$BUILD/arrest-radio-host" --pty "$OUT/uart" --raw "$OUT/uart-rx.bin" --time 8 --probe 100 \\
    --at 2000:sweep:1:2000 --at 4100:stop:1 \\
    --at 5000:cfg:25:7 --at 5200:range:1:0:100 --at 5600:cfg:26:7 \\
    >records.csv 2>host.log &
HOST=\$!
sleep 0.3
"$BUILD/radio/$BOARD_DIR/arrest_radio.elf" -z [::1]:17754 -c "$OUT/uart" >radio.log 2>&1 &
RADIO=\$!
"$BUILD/rangemote/$BOARD_DIR/arrest_rangemote.elf" -z [::1]:17754 >rangemote.log 2>&1 &
RM=\$!
"$BUILD/beacon/$BOARD_DIR/arrest_beacon.elf" -z [::1]:17754 >beacon.log 2>&1 &
BEACON=\$!
wait \$HOST
kill \$BEACON \$RM \$RADIO \$ZEP 2>/dev/null
wait
EOF
timeout 60 unshare -rn sh "$OUT/run.sh"

# 3. summary
records=$(grep -c '^[0-9]' "$OUT/records.csv" || true)
swept=$(grep -c '^[0-9]*,1,' "$OUT/records.csv" || true)
result=$(grep 'RANGE_RESULT' "$OUT/records.csv" || true)
rf=$(grep -c 'ranging 1 (rf 1 ' "$OUT/radio.log" || true)
echo "native-demo: $records RSSI records ($swept in sweep 1); ${result:-no RANGE_RESULT}" >&2
[ "$rf" -gt 0 ] && captured=yes || captured=no
echo "native-demo: the exchange captured the RangeMote's RF packet: $captured" >&2
cat "$OUT/host.log" >&2
[ "$records" -gt 0 ] && [ "$swept" -gt 0 ] && [ -n "$result" ] && [ "$rf" -gt 0 ]
