#!/bin/sh
# End-to-end tests of publishing: arrest-replay --publish dds|lcm and arrest-listen.
# Usage: test/cli/test_publish.sh BINDIR
#
# NETWORK SAFETY: every DDS or LCM process below runs inside one private network namespace that
# has only loopback (test/cli/netns.sh). Started outside one, this script re-executes itself
# through netns.sh; inside, it refuses to run if any interface but lo is visible.
#
# With a build that has no middleware (make MIDDLEWARE=0), it checks the "install ..." errors.
set -u
BIN=${1:?usage: test_publish.sh BINDIR}
HERE=$(cd "$(dirname "$0")" && pwd)
NETNS_DIR=$HERE
. "$NETNS_DIR/netns_lib.sh"
netns_enter test_publish "$0" "$@"

R="$BIN/arrest-replay"
L="$BIN/arrest-listen"
need_tools test_publish "make tools" "$R" "$L"
T=$(mktemp -d /tmp/arrest-publish-test.XXXXXX)
fails=0
pass=0
PIDS=""
cleanup() {
    for p in $PIDS; do kill "$p" 2>/dev/null; done
    rm -rf "$T"
}
trap cleanup EXIT

ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }

# expect STATUS PATTERN -- command...: run, compare exit status, grep stderr for PATTERN
expect() {
    want=$1; pat=$2; shift 3
    "$@" >"$T/out" 2>"$T/err"
    got=$?
    if [ "$got" != "$want" ]; then
        bad "$* exited $got, expected $want; stderr: $(head -c 300 "$T/err")"
    elif [ -n "$pat" ] && ! grep -q -- "$pat" "$T/err"; then
        bad "$*: stderr lacks '$pat'; got: $(head -c 300 "$T/err")"
    else
        ok
    fi
}

# same NAME A B: files identical (a diff excerpt otherwise)
same() {
    if cmp -s "$2" "$3"; then
        ok
    else
        bad "$1: $2 and $3 differ: $(diff "$2" "$3" | head -5 | tr '\n' ' ' | cut -c1-300)"
    fi
}

# logger_log_rows OUT ERR REF N: the rows arrest-listen decoded from lcm-logger's log (OUT, its
# stderr ERR) against the N-row reference REF: same header, every row REF's row of its sweep in
# REF's order, the loss report's received + lost = the rows missing between the first and last
# sweep seen, and at least 90 % of N there.
logger_log_rows() {
    if [ "$(head -1 "$1")" != "$(head -1 "$3")" ]; then
        bad "LCM: lcm-logger's log decoded: header differs from the reference"; return
    fi
    extra=$(tail -n +2 "$1" | grep -F -x -v -f "$3" | head -3)
    if [ -n "$extra" ]; then
        bad "LCM: lcm-logger's log decoded: rows not in the reference: $(echo "$extra" | cut -c1-200)"
        return
    fi
    got=$(($(wc -l < "$1") - 1))
    # the decoded rows are a subsequence of the reference, in order
    if ! tail -n +2 "$1" | awk 'NR == FNR { ref[++n] = $0; next }
            { while (k < n && ref[++k] != $0) {} if (ref[k] != $0) bad = 1 }
            END { exit bad }' "$3" - ; then
        bad "LCM: lcm-logger's log decoded: rows out of the reference's order"; return
    fi
    first=$(sed -n 2p "$1" | cut -d, -f1); last=$(tail -1 "$1" | cut -d, -f1)
    lost=$(sed -n 's/.* received (sweeps [0-9]*\.\.[0-9]*), \([0-9]*\) lost.*/\1/p' "$2" | head -1)
    if [ -z "$lost" ] || [ $((got + lost)) -ne $((last - first + 1)) ]; then
        bad "LCM: lcm-logger's log: $got rows, loss report '$(head -c 200 "$2")'"; return
    fi
    if [ "$got" -lt $(($4 * 9 / 10)) ]; then
        bad "LCM: lcm-logger recorded only $got of $4 estimates"; return
    fi
    [ "$got" -lt "$4" ] && echo "test_publish: note: lcm-logger recorded $got of $4 estimates"
    ok
}

# bg NAME command...: start in the background (its stdout/stderr in $T/NAME.out/.err)
bg() {
    name=$1; shift
    "$@" >"$T/$name.out" 2>"$T/$name.err" &
    eval "PID_$name=$!"
    PIDS="$PIDS $!"
}
# join NAME WANT: wait for a background command, check its exit status
join() {
    eval "p=\$PID_$1"
    wait "$p"
    got=$?
    if [ "$got" = "$2" ]; then
        ok
    else
        bad "$1 exited $got, expected $2; stderr: $(head -c 400 "$T/$1.err")"
    fi
}
# ready NAME: wait (at most 10 s) until a background arrest-listen has subscribed
ready() {
    i=0
    while [ $i -lt 200 ]; do
        grep -q listening "$T/$1.err" 2>/dev/null && return 0
        sleep 0.05
        i=$((i + 1))
    done
    bad "$1 never started listening: $(head -c 300 "$T/$1.err")"
    return 1
}

CAL="--eta 2 --pref -40"
TO="timeout 120"
mw=$("$L" --version | sed -n 's/.*middleware: //p')
case " $mw " in *" dds "*) has_dds=1 ;; *) has_dds=0 ;; esac
case " $mw " in *" lcm "*) has_lcm=1 ;; *) has_lcm=0 ;; esac
echo "test_publish: $BIN: middleware: $mw (network namespace: lo only)"

# ---- traces: 10000 sweeps of ~20 samples (arrest-synth when built, else awk), and a short one
if [ -x "$BIN/arrest-synth" ] &&
   "$BIN/arrest-synth" --sweeps 10000 --beacon-hz 20 --seed 7 >"$T/big.csv" 2>/dev/null; then
    gen="arrest-synth"
else
    gen="awk"
    awk -v N=10000 'BEGIN {
        print "# arrest-trace 1 synthetic generator=\"test_publish.sh\"";
        print "t_s,sweep,angle_deg,rssi_dbm,v_f_mps,turn_deg,true_d_m,true_aoa_deg,true_v_l_mps";
        mg = 0;
        for (i = 0; i < 200; i++) { x = -180 + i * 1.8; a = 12 * (x / 70) ^ 2; if (a > 15) a = 15; mg -= a; }
        mg /= 200;
        seed = 12345;
        for (s = 0; s < N; s++) {
            d = 3 + 2 * sin(s / 50.0); b = int(60 * sin(s / 37.0));
            for (j = 0; j < 20; j++) {
                i = (s * 7 + j * 10) % 200;
                phi = -180 + i * 1.8; x = b - phi;
                while (x >= 180) x -= 360; while (x < -180) x += 360;
                a = 12 * (x / 70) ^ 2; if (a > 15) a = 15;
                seed = (seed * 1103515245 + 12345) % 2147483648;
                r = -40 - 20 * log(d) / log(10) - mg - a + (seed / 2147483648.0 - 0.5) * 4;
                printf "%.3f,%d,%.1f,%d,0.5,0,%.2f,%d,0.25\n", s + j / 20.0, s, phi,
                       (r < 0 ? int(r - 0.5) : int(r + 0.5)), d, b;
            }
        }
    }' >"$T/big.csv"
fi
# the first 3000 and 100 sweeps of it
awk -F, '/^#/ || $2 == "sweep" || $2 < 3000' "$T/big.csv" >"$T/mid.csv"
awk -F, '/^#/ || $2 == "sweep" || $2 < 100' "$T/big.csv" >"$T/small.csv"
for t in big mid small; do
    "$R" $CAL "$T/$t.csv" >"$T/$t.ref" 2>"$T/$t.referr" || bad "replay of $t.csv failed: $(head -c 300 "$T/$t.referr")"
done
"$R" $CAL --format jsonl "$T/small.csv" >"$T/small.jref" 2>/dev/null
"$R" $CAL --strategy optimistic "$T/small.csv" >"$T/small-opt.ref" 2>/dev/null
n=$(grep -vc '^sweep' "$T/big.ref")
[ "$n" = 10000 ] && ok || bad "the $gen trace gives $n sweeps, expected 10000"
echo "test_publish: traces from $gen"

# ---- usage errors (any build) ----
expect 2 "no source" -- "$L"
expect 2 "only one of" -- "$L" --dds --lcm
expect 2 "--publish: 'mqtt' is not dds or lcm" -- "$R" $CAL --publish mqtt "$T/small.csv"
expect 2 "Try 'arrest-replay --help'" -- "$R" $CAL --dds-domain 999 "$T/small.csv"
expect 2 "--count" -- "$L" --dds --count 0
expect 2 "--publish-sweeps needs" -- "$R" $CAL --publish-sweeps "$T/small.csv"
expect 0 "" -- sh -c "\"$L\" --help | grep -q 'Usage: arrest-listen'"
expect 0 "" -- sh -c "\"$R\" --help | grep -q -- '--publish M'"

# ---- a build without a middleware: the named error, exit 2, stdout untouched ----
if [ $has_dds = 0 ]; then
    expect 2 "install cyclonedds-dev" -- "$R" $CAL --publish dds "$T/small.csv"
    [ -s "$T/out" ] && bad "--publish dds without DDS wrote to stdout" || ok
    expect 2 "install cyclonedds-dev" -- "$L" --dds --timeout 1
fi
if [ $has_lcm = 0 ]; then
    expect 2 "install liblcm-dev" -- "$R" $CAL --publish lcm "$T/small.csv"
    expect 2 "install liblcm-dev" -- "$R" $CAL --lcm-log "$T/x.log" "$T/small.csv"
    expect 2 "install liblcm-dev" -- "$L" --lcm-log-read "$T/x.log"
fi
if [ $has_dds = 0 ] && [ $has_lcm = 0 ]; then
    expect 0 "" -- "$R" $CAL "$T/small.csv"
    same "replay without middleware" "$T/out" "$T/small.ref"
fi

if [ $has_dds = 1 ]; then
    expect 2 "letters, digits" -- "$R" $CAL --publish dds --dds-topic arrest/Estimate "$T/small.csv"

    # 1. the 10000-sweep replay as fast as possible, reliable keep-last 10 (the default) after
    #    waiting for the reader: keep-last may drop samples a lagging reader has not acknowledged
    #    (make bench-publish saw it at full rate), so what is asserted is what keep-last promises:
    #    every row received is bit-exact and in order, and the loss report counts the gaps
    bg dl $TO "$L" --dds --count 10000 --timeout 15
    bg dp $TO "$R" $CAL --publish dds --wait-readers 1 --wait-timeout 20 "$T/big.csv"
    join dp 0
    eval "wait \$PID_dl"
    same "DDS: replay stdout while publishing" "$T/dp.out" "$T/big.ref"
    awk -F, 'NR == FNR { ref[$0] = 1; next }
             FNR == 1 { if (!($0 in ref)) { print "header differs"; exit 1 } next }
             !($0 in ref) { print "row not in the replay output: " $0; exit 1 }
             $1 + 0 <= last && FNR > 2 { print "out of order: " $1; exit 1 }
             { last = $1 + 0 }' "$T/big.ref" "$T/dl.out" > "$T/dl.chk" && ok \
        || bad "DDS keep-last rows: $(cat "$T/dl.chk")"
    got=$(($(wc -l < "$T/dl.out") - 1))
    if [ "$got" = 10000 ]; then
        grep -q "10000 estimates received (sweeps 0..9999), 0 lost" "$T/dl.err" && ok \
            || bad "DDS loss report: $(cat "$T/dl.err")"
    else
        echo "test_publish: keep-last 10 at full rate: $got of 10000 received ($(grep -o '[0-9]* lost' "$T/dl.err" | head -1) in gaps)"
        grep -q "$got estimates received" "$T/dl.err" && ok || bad "DDS loss report: $(cat "$T/dl.err")"
    fi
    # ... and with a keep-all writer (--dds-depth 0: strict delivery, writes block instead)
    bg dl $TO "$L" --dds --count 10000 --timeout 60
    bg dp $TO "$R" $CAL --publish dds --dds-depth 0 --wait-readers 1 --wait-timeout 20 "$T/big.csv"
    join dp 0
    join dl 0
    same "DDS keep-all: arrest-listen CSV against arrest-replay CSV" "$T/dl.out" "$T/big.ref"

    # 2. JSON Lines
    bg dj $TO "$L" --dds --format jsonl --count 100 --timeout 30
    expect 0 "" -- $TO "$R" $CAL --publish dds --dds-depth 0 --wait-readers 1 "$T/small.csv"
    join dj 0
    same "DDS: --format jsonl" "$T/dj.out" "$T/small.jref"

    # 3. late joiner: transient-local writer with depth 5 keeps the last 5 per robot
    bg dt $TO "$R" $CAL --publish dds --dds-transient-local --dds-depth 5 --linger 5 "$T/small.csv"
    i=0   # until all 100 rows are out (then every sample is written)
    while [ $i -lt 200 ] && [ "$(cat "$T/dt.out" 2>/dev/null | wc -l)" -lt 101 ]; do
        sleep 0.05; i=$((i + 1))
    done
    sleep 0.3
    expect 1 "5 messages (fewer than --count)" -- $TO "$L" --dds --dds-transient-local --count 6 --timeout 2
    { head -1 "$T/small.ref"; tail -5 "$T/small.ref"; } >"$T/last5"
    same "DDS: late joiner gets the history depth" "$T/out" "$T/last5"
    expect 0 "" -- $TO "$L" --dds --dds-transient-local --count 5 --timeout 5
    same "DDS: late joiner --count 5" "$T/out" "$T/last5"
    join dt 0

    # 4. two robots on one topic are kept apart
    bg d1 $TO "$L" --dds --robot-id 2 --count 100 --timeout 30
    bg dall $TO "$L" --dds --count 200 --timeout 30
    bg r1 $TO "$R" $CAL --strategy optimistic --publish dds --robot-id 1 --wait-readers 2 "$T/small.csv"
    bg r2 $TO "$R" $CAL --publish dds --robot-id 2 --wait-readers 2 "$T/small.csv"
    join r1 0
    join r2 0
    join d1 0
    join dall 0
    same "DDS: --robot-id 2 gets robot 2 only" "$T/d1.out" "$T/small.ref"
    grep -q "robot 1: 100 estimates" "$T/dall.err" && grep -q "robot 2: 100 estimates" "$T/dall.err" \
        && ok || bad "DDS: unfiltered listener: $(cat "$T/dall.err")"
    cmp -s "$T/small.ref" "$T/small-opt.ref" && bad "the two robots' estimates do not differ" || ok

    # 5. domain isolation: a listener on domain 7 gets nothing while domain 0 flows
    bg d0 $TO "$L" --dds --count 100 --timeout 30
    bg d7 $TO "$L" --dds --dds-domain 7 --timeout 3
    ready d7
    expect 0 "" -- $TO "$R" $CAL --publish dds --dds-depth 0 --wait-readers 1 --linger 1 "$T/small.csv"
    join d0 0
    join d7 1
    same "DDS: domain 0 listener" "$T/d0.out" "$T/small.ref"
    [ "$(wc -l < "$T/d7.out")" = 1 ] && ok || bad "DDS: domain 7 received rows: $(head -3 "$T/d7.out")"
    grep -q "timeout after 3 s: 0 messages" "$T/d7.err" && ok || bad "DDS: domain 7: $(cat "$T/d7.err")"

    # 6. a transient-local reader does not match a volatile writer, and says why
    bg dq $TO "$L" --dds --dds-transient-local --timeout 3
    ready dq
    expect 0 "" -- $TO "$R" $CAL --publish dds --linger 1 "$T/small.csv"
    join dq 1
    grep -q "incompatible QoS (policy id 2: durability" "$T/dq.err" && ok \
        || bad "DDS: no incompatible-QoS warning: $(cat "$T/dq.err")"

    # 7. the Sweep topic: recorded sweeps replay to the same estimates
    bg ds $TO "$L" --dds --sweeps --count 3000 --timeout 30
    expect 0 "" -- $TO "$R" $CAL --publish dds --publish-sweeps --dds-depth 0 --wait-readers 1 "$T/mid.csv"
    join ds 0
    "$R" $CAL "$T/ds.out" 2>"$T/ds.replayerr" | cut -d, -f1-18 >"$T/ds.re"
    cut -d, -f1-18 "$T/mid.ref" >"$T/mid.cut"
    same "DDS: Sweep messages replayed" "$T/ds.re" "$T/mid.cut"
fi

if [ $has_lcm = 1 ]; then
    # LCM's udpm, inside the namespace; ttl=0 for good measure. The receivers ask the kernel for a
    # 4 MB socket buffer (recv_buf_size): UDP drops what overflows it. The kernel caps it at
    # net.core.rmem_max; below 4 MB the full-speed test is paced instead.
    U='udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304'
    rmax=$(cat /proc/sys/net/core/rmem_max 2>/dev/null || echo 0)
    if [ "$rmax" -ge 4194304 ]; then PACE="--rate 0"; else PACE="--rate 5000"; fi

    # 1. every estimate of the 10000-sweep replay over udpm: bit-exact, no loss
    bg ll $TO "$L" --lcm --lcm-url "$U" --count 10000 --timeout 60
    ready ll
    bg lp $TO "$R" $CAL $PACE --publish lcm --lcm-url "$U" "$T/big.csv"
    join lp 0
    join ll 0
    same "LCM: replay stdout while publishing" "$T/lp.out" "$T/big.ref"
    same "LCM: arrest-listen CSV against arrest-replay CSV" "$T/ll.out" "$T/big.ref"
    grep -q "10000 estimates received (sweeps 0..9999), 0 lost" "$T/ll.err" && ok \
        || bad "LCM loss report: $(cat "$T/ll.err")"

    # 2. lcm-logger records the channel; --lcm-log writes a log directly; both decode to the
    #    same values. Paced (250/s): lcm-logger itself drops messages beyond a few thousand per
    #    second, and some already at 2,000/s on a loaded 2-core machine (3 of 5 runs lost 3 to
    #    43), 1 of 4 at 500/s, and 96 of 3000 at 250/s once at load 18. What lcm-logger did not
    #    record is not ours to decode: every row decoded from its log must be the reference's
    #    row of that sweep, in order, the loss report must count exactly the missing sweeps, and
    #    at least 90 % must be there; a loss is reported on stdout.
    if command -v lcm-logger >/dev/null 2>&1; then
        bg lg lcm-logger --lcm-url="$U" -c ARREST_ESTIMATE -f -q "$T/rec.log"
        bg lm $TO "$L" --lcm --lcm-url "$U" --count 3000 --timeout 60
        ready lm
        sleep 1
        expect 0 "" -- $TO "$R" $CAL --rate 250 --publish lcm --lcm-url "$U" --lcm-log "$T/direct.log" "$T/mid.csv"
        same "LCM: paced replay stdout" "$T/out" "$T/mid.ref"
        join lm 0
        same "LCM: paced listener" "$T/lm.out" "$T/mid.ref"
        sleep 0.5
        kill -INT "$PID_lg"
        join lg 0
        expect 0 "" -- "$L" --lcm-log-read "$T/rec.log"
        logger_log_rows "$T/out" "$T/err" "$T/mid.ref" 3000
    else
        bad "lcm-logger not installed (liblcm-bin)"
    fi

    # 3. a log written by --lcm-log alone (no network), decoded, and played by lcm-logplayer
    expect 0 "" -- "$R" $CAL --rate 2000 --lcm-log "$T/direct.log" "$T/mid.csv"
    expect 0 "" -- "$L" --lcm-log-read "$T/direct.log"
    same "LCM: --lcm-log decoded" "$T/out" "$T/mid.ref"
    expect 0 "" -- "$L" --lcm-log-read "$T/direct.log" --format jsonl --count 100
    same "LCM: --lcm-log decoded as jsonl" "$T/out" "$T/small.jref"
    if command -v lcm-logplayer >/dev/null 2>&1; then
        bg lq $TO "$L" --lcm --lcm-url "$U" --count 3000 --timeout 60
        ready lq
        expect 0 "" -- $TO lcm-logplayer --lcm-url="$U" "$T/direct.log"
        join lq 0
        same "LCM: lcm-logplayer of --lcm-log to arrest-listen" "$T/lq.out" "$T/mid.ref"
    else
        bad "lcm-logplayer not installed (liblcm-bin)"
    fi
    expect 1 "cannot read" -- "$L" --lcm-log-read "$T/does-not-exist.log"
    expect 1 "no LCM events" -- "$L" --lcm-log-read "$T/small.csv"

    # 4. sweeps through a log, replayed to the same estimates
    expect 0 "" -- "$R" $CAL --publish-sweeps --lcm-log "$T/sweeps.log" "$T/mid.csv"
    expect 0 "" -- "$L" --lcm-log-read "$T/sweeps.log" --sweeps
    "$R" $CAL "$T/out" 2>/dev/null | cut -d, -f1-18 >"$T/ls.re"
    cut -d, -f1-18 "$T/mid.ref" >"$T/mid.cut"
    same "LCM: Sweep messages replayed" "$T/ls.re" "$T/mid.cut"

    # 5. robot filter, and the loss count on a log whose sweep ids have gaps
    "$R" $CAL --robot-id 3 --lcm-log "$T/r3.log" "$T/small.csv" >/dev/null 2>&1
    expect 0 "robot 3: 100 estimates" -- "$L" --lcm-log-read "$T/r3.log" --robot-id 3
    expect 0 "" -- "$L" --lcm-log-read "$T/r3.log" --robot-id 4
    [ "$(wc -l < "$T/out")" = 1 ] && ok || bad "LCM: --robot-id 4 printed rows"
    awk -F, '$2 != 50 && $2 != 60 && $2 != 61' "$T/small.csv" >"$T/gaps.csv"
    "$R" $CAL --lcm-log "$T/gaps.log" "$T/gaps.csv" >/dev/null 2>&1
    expect 0 "robot 0: 97 estimates received (sweeps 0..99), 3 lost" -- "$L" --lcm-log-read "$T/gaps.log"
fi

if [ $has_dds = 1 ] && [ $has_lcm = 1 ]; then
    # --publish dds,lcm (and the repeated form) in one run: both receivers get everything
    bg cd $TO "$L" --dds --count 3000 --timeout 60
    bg cl $TO "$L" --lcm --lcm-url "$U" --count 3000 --timeout 60
    ready cl
    expect 0 "" -- $TO "$R" $CAL --rate 5000 --publish dds,lcm --lcm-url "$U" --wait-readers 1 "$T/mid.csv"
    same "dds,lcm: replay stdout" "$T/out" "$T/mid.ref"
    join cd 0
    join cl 0
    same "dds,lcm: DDS listener" "$T/cd.out" "$T/mid.ref"
    same "dds,lcm: LCM listener" "$T/cl.out" "$T/mid.ref"
    bg cd2 $TO "$L" --dds --count 100 --timeout 30
    bg cl2 $TO "$L" --lcm --lcm-url "$U" --count 100 --timeout 30
    ready cl2
    expect 0 "" -- $TO "$R" $CAL --publish dds --publish lcm --lcm-url "$U" --dds-depth 0 --wait-readers 1 "$T/small.csv"
    join cd2 0
    join cl2 0
    same "--publish dds --publish lcm: DDS" "$T/cd2.out" "$T/small.ref"
    same "--publish dds --publish lcm: LCM" "$T/cl2.out" "$T/small.ref"
fi

echo "test_publish: $pass passed, $fails failed"
[ "$fails" = 0 ]
