#!/bin/sh
# sil-riot.sh SIL_RIOT_BIN OUT_DIR: the controller's logic (arrest-sil-riot, real time) against
# the RIOT native radio and beacon applications over socket_zep, all inside a private network
# namespace with loopback only (unshare -rn). Needs RIOTBASE (a RIOT checkout with its
# dist/tools/zep_dispatch built); builds the two applications for native into OUT_DIR/build.
# Exit status: arrest-sil-riot's (0 passed, 1 failed), 2 set-up.
set -eu
BIN=${1:?usage: sil-riot.sh SIL_RIOT_BIN OUT_DIR}
OUT=${2:?usage: sil-riot.sh SIL_RIOT_BIN OUT_DIR}
: "${RIOTBASE:?set RIOTBASE to a RIOT checkout}"
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SECONDS_RUN=${SIL_RIOT_SECONDS:-26}
mkdir -p "$OUT/build"
OUT=$(cd "$OUT" && pwd)
ZEP=$RIOTBASE/dist/tools/zep_dispatch/bin/zep_dispatch
if [ ! -x "$ZEP" ]; then
    echo "sil-riot: $ZEP not found; build RIOT's dispatcher in the checkout first:" \
         "make -C \$RIOTBASE/dist/tools/zep_dispatch" >&2
    exit 2
fi
for app in beacon radio; do
    make -s -C "$ROOT/ports/riot/$app" RIOTBASE="$RIOTBASE" BOARD=native \
        BINDIRBASE="$OUT/build/$app" >"$OUT/make-$app.log" 2>&1 ||
        { cat "$OUT/make-$app.log" >&2; exit 2; }
done
BOARD_DIR=$(basename "$(ls -d "$OUT/build/radio"/native*/ | head -n 1)")
cat >"$OUT/run.sh" <<EOS
set -u
ip link set lo up
cd "$OUT"
"$ZEP" ::1 17754 >zep.log 2>&1 &
Z=\$!
sleep 0.3
"$BIN" --pty "$OUT/uart" --seconds $SECONDS_RUN >result.json 2>controller.log &
C=\$!
sleep 0.3
"$OUT/build/radio/$BOARD_DIR/arrest_radio.elf" -z [::1]:17754 -c "$OUT/uart" >radio.log 2>&1 &
R=\$!
"$OUT/build/beacon/$BOARD_DIR/arrest_beacon.elf" -z [::1]:17754 >beacon.log 2>&1 &
B=\$!
wait \$C
rc=\$?
kill \$B \$R \$Z 2>/dev/null
wait
exit \$rc
EOS
rc=0
timeout $((SECONDS_RUN + 30)) unshare -rn sh "$OUT/run.sh" || rc=$?
cat "$OUT/result.json"
# The beacon reports once a second until it is stopped: fewer reports than the run's seconds
# (less 3 for its start 0.6 s after the controller's and the first second) mean it stopped
# sending on its way, also after the controller's last decision.
reports=$(grep -c '^arrest_beacon: sent' "$OUT/beacon.log" || true)
if [ "$reports" -lt $((SECONDS_RUN - 3)) ]; then
    echo "sil-riot: $OUT/beacon.log: $reports reports in $SECONDS_RUN s: the beacon stopped" >&2
    [ $rc -ne 0 ] || rc=1
fi
[ $rc -eq 0 ] && echo "sil-riot: passed (output in $OUT)" >&2 ||
    echo "sil-riot: FAILED (exit $rc; output in $OUT)" >&2
exit $rc
