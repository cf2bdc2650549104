#!/bin/sh
# bench_publish.sh: sustained publishing rate of arrest-replay over Cyclone DDS (reliable) and
# LCM to one arrest-listen, against the same replay without publishing (
# `make bench-publish`). Numbers only; no timing assertion. Loss is checked, not assumed: every
# reliable keep-all DDS run must deliver every estimate (the listener's count = the replay's rows,
# no gap, the same bytes), else the benchmark fails. Keep-last N (the tool's default is 10) may
# drop samples for a reader that lags: those losses are counted and printed, as LCM's are.
#
# Usage: bench/bench_publish.sh BINDIR WORKDIR LINESTAMP
#   BINDIR     arrest-replay, arrest-listen, arrest-synth of one build
#   WORKDIR    the trace (kept between runs, publish-N-HZ.csv) and scratch files (publish-run/)
#   LINESTAMP  bench/linestamp.c built: counts, hashes and time-stamps a stream's lines
# Variables:
#   BENCH_RUNS (5)            runs of every mode, interleaved; medians are reported
#   BENCH_PUB_SWEEPS (100000) sweeps of the generated trace
#   BENCH_PUB_BEACON_HZ (4)   beacons per 1 s sweep: few samples make the estimator cheap, so that
#                             publishing dominates; 200 gives full sweeps
#   BENCH_PUB_DEPTHS ("0 10") DDS writer histories: 0 = keep-all, N = keep-last N (default 10)
#   BENCH_PUB_LCM (1)         also LCM (udpm, 4 MiB receive buffer); LCM may drop datagrams:
#                             its losses are reported, not failed
#   BENCH_PUB_DOMAIN (0), BENCH_PUB_ROBOT (3)   DDS domain, robot id (the listener filters on it)
#
# Rate of a run = estimates / (time the last estimate was printed by the listener - time the
# replay printed its first row): discovery, --wait-readers (match + 0.25 s) and start-up are
# outside it, the final acknowledgement wait is inside for DDS. The baseline is the same replay,
# CSV on stdout only, timed the same way (its own last row). All outputs go through the same
# line counter (a pipe). "wall" is the replay process from start to exit. Ratios: of the medians,
# and "paired", the median of the per-run ratios (the modes of one run ran back to back).
#
# NETWORK SAFETY: runs only inside a private network namespace with only loopback
# (test/cli/netns.sh); started outside one, it re-executes itself through netns.sh.
set -u
BIN=${1:?usage: bench_publish.sh BINDIR WORKDIR LINESTAMP}
W=${2:?usage: bench_publish.sh BINDIR WORKDIR LINESTAMP}
LS=${3:?usage: bench_publish.sh BINDIR WORKDIR LINESTAMP}
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/.." && pwd)
NETNS_DIR=$ROOT/test/cli
. "$NETNS_DIR/netns_lib.sh"
netns_enter bench-publish "$0" "$@"
R="$BIN/arrest-replay"
L="$BIN/arrest-listen"
S="$BIN/arrest-synth"
need_tools bench-publish "" "$R" "$L" "$S" "$LS"
mw=$("$L" --version | sed -n 's/.*middleware: //p')
case " $mw " in *" dds "*) ;; *)
    echo "bench-publish: skipped: this build has no DDS (middleware: ${mw:-none}; install" \
         "cyclonedds-dev cyclonedds-tools)"
    exit 0 ;;
esac
case " $mw " in *" lcm "*) has_lcm=1 ;; *) has_lcm=0 ;; esac
RUNS=${BENCH_RUNS:-5}
N=${BENCH_PUB_SWEEPS:-100000}
HZ=${BENCH_PUB_BEACON_HZ:-4}
DEPTHS=${BENCH_PUB_DEPTHS:-0 10}
[ "${BENCH_PUB_LCM:-1}" = 1 ] || has_lcm=0
DOM=${BENCH_PUB_DOMAIN:-0}
ROB=${BENCH_PUB_ROBOT:-3}
U='udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304'
TMO=$((N / 500 + 60))

mkdir -p "$W"
TRACE="$W/publish-$N-$HZ.csv"
if [ ! -s "$TRACE" ]; then
    echo "bench-publish: generating $N sweeps of $HZ beacons (arrest-synth --beacon-hz $HZ --seed 9)"
    "$S" --sweeps "$N" --beacon-hz "$HZ" --seed 9 > "$TRACE.tmp" && mv "$TRACE.tmp" "$TRACE" || {
        echo "bench-publish: arrest-synth failed" >&2
        exit 1
    }
fi
T="$W/publish-run"
rm -rf "$T"
mkdir -p "$T"
PIDS=""
cleanup() { for p in $PIDS; do kill "$p" 2>/dev/null; done; }
trap cleanup EXIT
fails=0
bad() { echo "bench-publish: FAIL: $*"; fails=$((fails + 1)); }
now() { date +%s%N; }
REPLAY="$R --eta 2 --pref -40"

# stamp NAME: start a line counter on the FIFO $T/NAME.fifo, result in $T/NAME.stamp
stamp() {
    rm -f "$T/$1.fifo" "$T/$1.stamp"
    mkfifo "$T/$1.fifo"
    "$LS" "$T/$1.stamp" < "$T/$1.fifo" &
    eval "LSP_$1=$!"
}
field() { cut -d' ' -f"$2" "$T/$1.stamp"; }   # field NAME K: 1 lines 2 hash 3 row1 4 last 5 eof
rate() { awk -v n="$1" -v a="$2" -v b="$3" 'BEGIN { printf "%.0f", (b > a) ? n / ((b - a) / 1e9) : 0 }'; }
# until_listening FILE: the listener subscribed (bounded: 10 s)
until_listening() {
    i=0
    while [ $i -lt 200 ] && ! grep -q listening "$1" 2>/dev/null; do sleep 0.05; i=$((i + 1)); done
}

# one run of each mode; results appended to $T/MODE.res as "rate wall_ms"
run_base() {
    stamp tx
    s=$(now)
    $REPLAY "$TRACE" > "$T/tx.fifo" 2> "$T/base.err"
    rc=$?
    e=$(now)
    eval "wait \$LSP_tx"
    [ "$rc" = 0 ] || bad "baseline replay exited $rc: $(tail -2 "$T/base.err")"
    rows=$(($(field tx 1) - 1))
    [ "$rows" = "$N" ] || bad "baseline replay wrote $rows rows for $N sweeps"
    field tx 2 > "$T/base.hash"
    echo "$(rate "$rows" "$(field tx 3)" "$(field tx 4)") $(((e - s) / 1000000))" >> "$T/base.res"
}
run_dds() { # run_dds DEPTH
    stamp rx
    "$L" --dds --dds-domain "$DOM" --robot-id "$ROB" --count "$N" --timeout "$TMO" \
        > "$T/rx.fifo" 2> "$T/rx.err" &
    lp=$!
    PIDS="$lp"
    until_listening "$T/rx.err"
    stamp tx
    s=$(now)
    $REPLAY --publish dds --dds-depth "$1" --dds-domain "$DOM" --robot-id "$ROB" \
        --wait-readers 1 --wait-timeout 30 "$TRACE" > "$T/tx.fifo" 2> "$T/tx.err"
    rc=$?
    e=$(now)
    # the replay waited for the acknowledgements: the listener has its count now, unless
    # samples were lost (keep-last); then SIGINT after 3 s (it reports what it got and lost)
    stop_listener "$lp"
    lrc=$?
    PIDS=""
    eval "wait \$LSP_tx \$LSP_rx"
    rows=$(($(field tx 1) - 1))
    got=$(($(field rx 1) - 1))
    [ "$got" -ge 0 ] || got=0
    what="DDS depth $1 run $run"
    [ "$rc" = 0 ] || bad "$what: replay exited $rc: $(tail -2 "$T/tx.err")"
    [ "$rows" = "$N" ] || bad "$what: replay wrote $rows rows for $N sweeps"
    [ "$(field tx 2)" = "$(cat "$T/base.hash")" ] || bad "$what: replay's stdout differs from the baseline's"
    if [ "$1" = 0 ] || [ "$got" = "$N" ]; then
        # keep-all must deliver everything; keep-last, when complete, must be exact too
        [ "$lrc" = 0 ] || bad "$what: listener exited $lrc: $(tail -2 "$T/rx.err")"
        [ "$got" = "$N" ] || bad "$what: listener printed $got estimates of $N"
        grep -q "robot $ROB: $N estimates received (sweeps 0..$((N - 1))), 0 lost" "$T/rx.err" ||
            bad "$what: listener's loss report: $(grep robot "$T/rx.err" | tail -1)"
        [ "$(field rx 2)" = "$(field tx 2)" ] || bad "$what: received bytes differ from the replay's stdout"
    else
        # keep-last N may replace samples a lagging reader has not acknowledged: counted, and the
        # listener's own gap count must agree
        line=$(grep "robot $ROB:" "$T/rx.err")
        first=$(echo "$line" | sed -n 's/.*(sweeps \([0-9]*\)\.\.\([0-9]*\)).*/\1/p')
        last=$(echo "$line" | sed -n 's/.*(sweeps \([0-9]*\)\.\.\([0-9]*\)).*/\2/p')
        lost=$(echo "$line" | sed -n 's/.*), \([0-9]*\) lost.*/\1/p')
        [ -n "$lost" ] && [ $((lost + first + N - 1 - last)) = $((N - got)) ] ||
            bad "$what: listener printed $got of $N but reports: $(grep robot "$T/rx.err" | tail -1)"
    fi
    echo "$(rate "$got" "$(field tx 3)" "$(field rx 4)") $(((e - s) / 1000000)) $((N - got))" \
        >> "$T/dds$1.res"
}
run_lcm() {
    stamp rx
    "$L" --lcm --lcm-url "$U" --count "$N" > "$T/rx.fifo" 2> "$T/rx.err" &
    lp=$!
    PIDS="$lp"
    until_listening "$T/rx.err"
    stamp tx
    s=$(now)
    $REPLAY --publish lcm --lcm-url "$U" "$TRACE" > "$T/tx.fifo" 2> "$T/tx.err"
    rc=$?
    e=$(now)
    # the count is reached unless datagrams were lost: then SIGINT after 3 s
    stop_listener "$lp"
    PIDS=""
    eval "wait \$LSP_tx \$LSP_rx"
    [ "$rc" = 0 ] || bad "LCM run $run: replay exited $rc: $(tail -2 "$T/tx.err")"
    got=$(($(field rx 1) - 1))
    [ "$got" -ge 0 ] || got=0
    line=$(grep 'robot 0' "$T/rx.err")
    first=$(echo "$line" | sed -n 's/.*(sweeps \([0-9]*\)\.\.\([0-9]*\)).*/\1/p')
    last=$(echo "$line" | sed -n 's/.*(sweeps \([0-9]*\)\.\.\([0-9]*\)).*/\2/p')
    lost=$(echo "$line" | sed -n 's/.*), \([0-9]*\) lost.*/\1/p')
    if [ -z "$lost" ]; then
        lost=$N
    else
        lost=$((lost + first + N - 1 - last))
    fi
    [ $((got + lost)) = "$N" ] || bad "LCM run $run: received $got + lost $lost != $N"
    echo "$(rate "$got" "$(field tx 3)" "$(field rx 4)") $(((e - s) / 1000000)) $lost" >> "$T/lcm.res"
}

load0=$(cut -d' ' -f1-3 /proc/loadavg)
echo "bench-publish: $N sweeps at $HZ beacons/sweep, arrest-replay -> one arrest-listen on loopback" \
     "in a private network namespace (lo only), $RUNS runs per mode interleaved;" \
     "DDS domain $DOM, robot id $ROB; load $load0 at start"
run=1
while [ $run -le "$RUNS" ]; do
    run_base
    for d in $DEPTHS; do run_dds "$d"; done
    [ $has_lcm = 1 ] && run_lcm
    run=$((run + 1))
done
load1=$(cut -d' ' -f1-3 /proc/loadavg)

med() { sort -n | awk '{ v[NR] = $1 } END { if (NR) print v[int((NR + 1) / 2)]; else print 0 }'; }
col() { cut -d' ' -f"$2" "$T/$1.res"; }
list() { col "$1" 1 | tr '\n' ' ' | sed 's/ $//'; }
# paired MODE: median over runs of (MODE's rate / the baseline's rate of the same run)
paired() { col "$1" 1 > "$T/p1"; col base 1 > "$T/p2"
    paste -d' ' "$T/p1" "$T/p2" | awk '{ print ($2 > 0) ? $1 / $2 : 0 }' | med; }
base=$(col base 1 | med)
basew=$(col base 2 | med)
printf "  %-44s %8s estimates/s   (wall %d ms; runs: %s)\n" "CSV on stdout only, no publishing (baseline)" \
    "$base" "$basew" "$(list base)"
for d in $DEPTHS; do
    m=$(col "dds$d" 1 | med)
    w=$(col "dds$d" 2 | med)
    if [ "$d" = 0 ]; then q="keep-all (--dds-depth 0)"; else q="keep-last $d"; fi
    [ "$d" = 10 ] && q="$q (default)"
    printf "  %-44s %8s estimates/s = %.2fx baseline (paired %.2fx; wall %d ms; runs: %s)\n" \
        "DDS reliable, $q" "$m" "$(awk -v a="$m" -v b="$base" 'BEGIN { print (b > 0) ? a / b : 0 }')" \
        "$(paired "dds$d")" "$w" "$(list "dds$d")"
    if [ "$d" != 0 ]; then
        echo "      lost per run (of $N): $(col "dds$d" 3 | tr '\n' ' ')(keep-last: a lagging reader" \
             "can miss samples; counted, not failed)"
    fi
done
if [ $has_lcm = 1 ]; then
    m=$(col lcm 1 | med)
    w=$(col lcm 2 | med)
    printf "  %-44s %8s estimates/s = %.2fx baseline (paired %.2fx; wall %d ms; runs: %s)\n" \
        "LCM udpm, 4 MiB receive buffer (received)" "$m" \
        "$(awk -v a="$m" -v b="$base" 'BEGIN { print (b > 0) ? a / b : 0 }')" "$(paired lcm)" "$w" \
        "$(list lcm)"
    echo "      LCM lost per run (of $N): $(col lcm 3 | tr '\n' ' ')(UDP, no acknowledgement: counted, not failed)"
fi
if [ $fails = 0 ]; then
    echo "  checked in every run: replay rows = $N, its stdout = the baseline's; DDS keep-all (and" \
         "keep-last when complete): listener count = $N, 0 lost, received bytes = replay stdout (FNV-1a)"
fi
echo "bench-publish: load $load1 at end. Medians of $RUNS runs; rate = estimates / (last row printed" \
     "by the listener - first row printed by the replay); ratio = median / baseline median, paired =" \
     "median of the per-run ratios; wall = replay start to exit (start-up, discovery, --wait-readers)"
[ $fails = 0 ] || exit 1
exit 0
