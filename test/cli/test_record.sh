#!/bin/sh
# End-to-end tests of arrest-record (docs/record.md): decoding the radio MCU's framed serial
# stream into a trace, with faults on the line; live tracking; a pseudo-terminal; the command line.
# Usage: test/cli/test_record.sh BINDIR FEED   (FEED: the stream generator, test/cli/record_feed.c)
# KEEP=1 keeps the scratch directory (/tmp/arrest-record-test.*) for inspection.
# The streams come from FEED, which encodes records with the library's encoders through a sender
# link (as the radio MCU sends them) and writes the rows and counters a correct receiver must
# produce.
set -u
BIN=${1:?usage: test_record.sh BINDIR FEED}
FEED=${2:?usage: test_record.sh BINDIR FEED}
PY=${PYTHON:-/usr/bin/python3}
R="$BIN/arrest-record"
REPLAY="$BIN/arrest-replay"
T=$(mktemp -d /tmp/arrest-record-test.XXXXXX)
[ -n "${KEEP:-}" ] || trap 'rm -rf "$T"' EXIT
fails=0
pass=0
skips=""

ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }

# expect STATUS PATTERN -- command...: run, compare exit status, grep stderr for PATTERN
expect() {
    want=$1; pat=$2; shift 3
    "$@" >"$T/out" 2>"$T/err"
    got=$?
    if [ "$got" != "$want" ]; then
        bad "$* exited $got, expected $want; stderr: $(head -c 400 "$T/err")"
    elif [ -n "$pat" ] && ! grep -q -- "$pat" "$T/err"; then
        bad "$*: stderr lacks '$pat'; got: $(head -c 400 "$T/err")"
    else
        ok
    fi
}

# rows FILE: the data rows of a trace (no comments, no header)
rows() { grep -v '^#' "$1" | tail -n +2; }

# counters_match ERRFILE COUNTSFILE WHAT: every key=value of COUNTSFILE (the generator's) appears
# in the "total" line of ERRFILE
counters_match() {
    tot=$(grep "^arrest-record: total " "$1")
    [ -n "$tot" ] || { bad "$3: no total line in stderr: $(head -c 300 "$1")"; return; }
    m=""
    for kv in $(cat "$2"); do
        k=${kv%%=*}
        [ "$k" = data_frames ] && continue
        echo "$tot" | grep -q " $kv\( \|\$\)" || m="$m $kv (got$(echo "$tot" | grep -o " $k=[0-9]*"))"
    done
    [ -z "$m" ] && ok || bad "$3: counters differ from the injected faults:$m"
}

# --- faults with exactly known effects: rows and counters must match the generator's ---
for mode in "" "--untagged" "--no-sweep-msgs" "--first-id 65534 --t0 4294960000"; do
    for seed in 1 2 3; do
        what="record_feed --faults --seed $seed $mode"
        # shellcheck disable=SC2086
        "$FEED" --faults --seed $seed $mode --expect "$T/exp.csv" --counts "$T/cnt.txt" > "$T/s.bin" \
            || { bad "$what failed"; continue; }
        expect 0 "end of input" -- "$R" "$T/s.bin"
        cp "$T/out" "$T/trace.csv"
        rows "$T/trace.csv" > "$T/rows.csv"
        if cmp -s "$T/rows.csv" "$T/exp.csv"; then ok; else
            bad "$what: trace rows differ from the records that survived ($(wc -l < "$T/rows.csv") vs $(wc -l < "$T/exp.csv")): $(diff "$T/rows.csv" "$T/exp.csv" | head -5)"
        fi
        counters_match "$T/err" "$T/cnt.txt" "$what"
    done
done
# the counters are not trivially zero
grep -q ' crc=[1-9]' "$T/err" && grep -q ' duplicates=[1-9]' "$T/err" && grep -q ' lost=[1-9]' "$T/err" \
    && grep -q ' framing=[1-9]' "$T/err" && ok || bad "fault counters unexpectedly zero: $(cat "$T/err")"
# sweep ids across the 16-bit wrap (65534, 65535, then 1: trace ids 65534, 65535, 65537) and times
# across the 32-bit millisecond wrap stay non-decreasing
cut -d, -f2 "$T/rows.csv" | uniq | tr '\n' ' ' | grep -q '^65534 65535 65537 65538 ' && ok \
    || bad "sweep ids across the wrap: $(cut -d, -f2 "$T/rows.csv" | uniq | tr '\n' ' ')"
awk -F, 'NR > 1 && $1 + 0 < p { e = 1 } { p = $1 + 0 } END { exit e }' "$T/rows.csv" && \
    awk -F, 'END { exit !($1 + 0 > 4294967.296) }' "$T/rows.csv" && ok || bad "t_s across the 32-bit wrap"

# the first lines of a trace
"$FEED" --faults --seed 2 --expect "$T/exp.csv" --counts "$T/cnt.txt" > "$T/s.bin"
expect 0 "" -- "$R" "$T/s.bin"
cp "$T/out" "$T/trace.csv"
head -1 "$T/trace.csv" | grep -q "^# arrest-trace 1 recorded generator=\"arrest-record $T/s.bin\"\$" && ok \
    || bad "first line: $(head -1 "$T/trace.csv")"
grep -v '^#' "$T/trace.csv" | head -1 | grep -qx 't_s,sweep,angle_deg,rssi_dbm' && ok \
    || bad "header row: $(grep -v '^#' "$T/trace.csv" | head -1)"

# stdin and --output give the same trace; --lqi adds a column
expect 0 "" -- sh -c "\"$R\" - < \"$T/s.bin\""
rows "$T/out" | cmp -s - "$T/exp.csv" && ok || bad "stdin: rows differ"
expect 0 "" -- "$R" --output "$T/o.csv" "$T/s.bin"
[ ! -s "$T/out" ] && rows "$T/o.csv" | cmp -s - "$T/exp.csv" && ok || bad "--output: rows differ or stdout not empty"
expect 0 "" -- "$R" --lqi "$T/s.bin"
grep -v '^#' "$T/out" | head -1 | grep -qx 't_s,sweep,angle_deg,rssi_dbm,lqi' && \
    rows "$T/out" | cut -d, -f1-4 | cmp -s - "$T/exp.csv" && \
    rows "$T/out" | awk -F, '$5 < 60 || $5 > 109 { e = 1 } END { exit e }' && ok || bad "--lqi column"

# --max-frames stops after N good frames
expect 0 "max-frames reached" -- "$R" --max-frames 100 "$T/s.bin"
grep -q ' frames=100 ' "$T/err" && ok || bad "--max-frames 100: $(grep total "$T/err")"

# --- random damage: no corrupted or doubled record is ever accepted ---
for seed in 1 2 3; do
    "$FEED" --noise 0.003 --seed $seed --sweeps 10 --no-sweep-msgs --expect "$T/exp.csv" > "$T/n.bin"
    expect 0 "" -- "$R" "$T/n.bin"
    rows "$T/out" > "$T/rows.csv"
    if "$PY" - "$T/rows.csv" "$T/exp.csv" <<'EOF'
import sys
got = open(sys.argv[1]).read().splitlines()
sent = open(sys.argv[2]).read().splitlines()
i = 0
for g in got:
    while i < len(sent) and sent[i] != g:
        i += 1
    if i == len(sent):
        sys.exit("row not sent (or out of order): " + g)
    i += 1
if len(got) < 0.5 * len(sent) or len(got) == len(sent):
    sys.exit("implausible: %d of %d rows" % (len(got), len(sent)))
EOF
    then ok; else bad "--noise seed $seed: the trace is not a subsequence of the records sent"; fi
    grep -q ' crc=[1-9]' "$T/err" && ok || bad "--noise: no CRC errors counted"
done

# --- the trace is accepted by arrest-replay, and --track prints what arrest-replay prints ---
"$FEED" --faults --seed 3 > "$T/s.bin"
expect 0 "" -- "$R" --output "$T/trace.csv" "$T/s.bin"
expect 0 "sweeps=6" -- "$R" --track --eta 2 --pref -40 --save "$T/saved.csv" "$T/s.bin"
cp "$T/out" "$T/track.csv"
head -1 "$T/track.csv" | grep -q '^sweep,t_s,n_valid,d_obs_m,aoa_obs_deg,d_est_m,aoa_est_deg,' && \
    [ "$(grep -vc '^sweep' "$T/track.csv")" = 6 ] && ok || bad "--track output: $(head -2 "$T/track.csv")"
rows "$T/trace.csv" > "$T/r1"
rows "$T/saved.csv" | cmp -s - "$T/r1" && ok || bad "--save trace differs from the plain trace"
# bearing of the generator: 40 + 3 s degrees; the observed angle within 5 degrees
awk -F, 'NR > 1 { b = 40 + 3 * ($1 - 1); if ($5 < b - 5 || $5 > b + 5) e = 1 } END { exit e }' "$T/track.csv" \
    && ok || bad "--track angles off the generator's bearings: $(cut -d, -f1,5 "$T/track.csv" | tr '\n' ' ')"
expect 0 "" -- "$R" --track --eta 2 --pref -40 --format jsonl "$T/s.bin"
"$PY" -c 'import json,sys; r=[json.loads(l) for l in open(sys.argv[1])]; assert len(r)==6 and "aoa_est_deg" in r[0]' \
    "$T/out" && ok || bad "--track --format jsonl"
expect 0 "eta" -- "$R" --track --d0 5 --pref -40 "$T/s.bin"
cp "$T/out" "$T/track_d0.csv"
if [ -x "$REPLAY" ] && "$REPLAY" --version >/dev/null 2>&1; then
    expect 0 "" -- "$REPLAY" --eta 2 --pref -40 "$T/trace.csv"
    cmp -s "$T/out" "$T/track.csv" && ok || bad "--track differs from arrest-replay of the recorded trace"
    expect 0 "" -- "$REPLAY" --d0 5 --pref -40 "$T/trace.csv"
    cmp -s "$T/out" "$T/track_d0.csv" && ok || bad "--track --d0 differs from arrest-replay --d0"
    "$FEED" --faults --seed 1 --untagged --first-id 65534 --t0 4294960000 > "$T/w.bin"
    "$R" -q "$T/w.bin" > "$T/w.csv" 2>/dev/null
    expect 0 "" -- "$REPLAY" --eta 2 --pref -40 "$T/w.csv"
else
    skips="$skips arrest-replay (not built or does not run: replay checks skipped)"
fi

# --- counters per interval, SIGINT, a closed reader ---
mkfifo "$T/fifo"
"$FEED" --sweeps 6 --sleep-ms 250 > "$T/fifo" &
"$R" --stats-interval 0.3 "$T/fifo" > "$T/slow.csv" 2> "$T/slow.err"
rc=$?
wait
[ "$rc" = 0 ] && [ "$(grep -c '^arrest-record: stats ' "$T/slow.err")" -ge 2 ] && \
    grep -q '^arrest-record: total ' "$T/slow.err" && ok || bad "--stats-interval: rc $rc; $(cat "$T/slow.err")"
# periodic counters add up to the total
"$PY" - "$T/slow.err" <<'EOF' && ok || bad "--stats-interval: interval counters do not add up to the total"
import re, sys
sums, total = {}, None
for line in open(sys.argv[1]):
    kv = dict((k, int(v)) for k, v in re.findall(r" (\w+)=(\d+)", line))
    if line.startswith("arrest-record: stats "):
        for k, v in kv.items():
            sums[k] = sums.get(k, 0) + v
    elif line.startswith("arrest-record: total "):
        total = kv
assert total is not None and sums["records"] <= total["records"] and sums["bytes"] <= total["bytes"]
assert sums["records"] > 0
EOF

"$FEED" --sweeps 30 --sleep-ms 200 > "$T/fifo" &
fpid=$!
"$R" "$T/fifo" > "$T/int.csv" 2> "$T/int.err" &
rpid=$!
sleep 1
kill -INT $rpid
wait $rpid
rc=$?
kill $fpid 2>/dev/null
wait $fpid 2>/dev/null
n=$(rows "$T/int.csv" | wc -l)
[ "$rc" = 130 ] && [ "$n" -gt 100 ] && grep -q 'interrupted' "$T/int.err" && grep -q '^arrest-record: total ' "$T/int.err" \
    && tail -1 "$T/int.csv" | grep -q '^# arrest-record: interrupted' && ok \
    || bad "SIGINT: rc $rc (expected 130), $n rows; $(cat "$T/int.err")"

# a signal while no byte arrives (blocked in poll, 60 s to the next report) ends it at once
for sig in INT TERM; do
    sleep 10 > "$T/fifo" &
    spid=$!
    "$R" "$T/fifo" > "$T/idle.csv" 2> "$T/idle.err" &
    rpid=$!
    sleep 0.5
    t0=$(date +%s)
    kill -$sig $rpid
    wait $rpid
    rc=$?
    t1=$(date +%s)
    kill $spid 2>/dev/null
    wait $spid 2>/dev/null
    want=130; [ $sig = TERM ] && want=143
    [ "$rc" = $want ] && [ $((t1 - t0)) -le 2 ] && grep -q '^arrest-record: total ' "$T/idle.err" && ok \
        || bad "SIG$sig while idle: rc $rc (expected $want) after $((t1 - t0)) s; $(cat "$T/idle.err")"
done

"$FEED" --sweeps 40 > "$T/big.bin"
sh -c "\"$R\" \"$T/big.bin\" 2> \"$T/pipe.err\"; echo \$? > \"$T/pipe.rc\"" | head -3 > /dev/null
[ "$(cat "$T/pipe.rc")" = 141 ] && ! grep -q 'write error\|Broken pipe' "$T/pipe.err" && ok \
    || bad "closed stdout: rc $(cat "$T/pipe.rc"); $(cat "$T/pipe.err")"

# --duration: a pipe that stays open without data
expect 0 "duration reached" -- sh -c "sleep 3 | \"$R\" --duration 0.4 -"

# --- a pseudo-terminal: arrest-record configures it and acknowledges every good data frame ---
# Python's pty module makes the pair (socat is not installed); the stream goes into the master,
# arrest-record reads the slave with --baud and writes its ACKs and NACKs back, which the script
# counts. Run 1 ends by --max-frames; run 2 never reaches it: the line settings are read while
# recording, then SIGINT ends it (exit 130) and the settings must be restored.
"$FEED" --faults --seed 4 --sweeps 2 --expect "$T/exp.csv" --counts "$T/cnt.txt" > "$T/p.bin"
cat > "$T/ptyfeed.py" <<'PYEOF'
import os, pty, select, signal, subprocess, sys, termios, time, tty
rec, stream, maxf, want_acks, out, err = sys.argv[1:7]
want_acks = int(want_acks)
data = open(stream, "rb").read()
master, slave = pty.openpty()
tty.setraw(slave)  # raw before the recorder configures it: nothing is echoed or mapped
before = termios.tcgetattr(slave)
p = subprocess.Popen([rec, "--baud", "115200", "--max-frames", maxf, "--duration", "30",
                      "--output", out, os.ttyname(slave)], stderr=open(err, "w"))
os.set_blocking(master, False)
back, pos, deadline = b"", 0, time.time() + 30


def count(kind):
    fr = [f for f in back.split(b"\x7e") if f]
    return sum(1 for f in fr if len(f) >= 2 and f[0] == 0xFF and f[1] & 0x0F == kind)


def line(a):
    return "speed=%s cs8=%d parenb=%d cstopb=%d icanon=%d echo=%d ixon=%d" % (
        "115200" if a[4] == termios.B115200 else "other", a[2] & termios.CSIZE == termios.CS8,
        bool(a[2] & termios.PARENB), bool(a[2] & termios.CSTOPB), bool(a[3] & termios.ICANON),
        bool(a[3] & termios.ECHO), bool(a[0] & termios.IXON))


while time.time() < deadline and p.poll() is None:
    if pos >= len(data) and count(0x01) >= want_acks:
        break
    r, w, _ = select.select([master], [master] if pos < len(data) else [], [], 0.05)
    if r:
        try:
            back += os.read(master, 65536)
        except OSError:
            pass
    if w:
        try:
            pos += os.write(master, data[pos:pos + 512])
        except BlockingIOError:
            pass
running = p.poll() is None
during = termios.tcgetattr(slave)
if running:
    time.sleep(0.2)
    p.send_signal(signal.SIGINT)
try:
    rc = p.wait(timeout=10)
except subprocess.TimeoutExpired:
    p.kill()
    rc = p.wait()
time.sleep(0.1)
try:
    back += os.read(master, 65536)
except OSError:
    pass
after = termios.tcgetattr(slave)
print("rc=%d written=%d acks=%d nacks=%d" % (rc, pos, count(0x01), count(0x09)))
if running:
    print("during %s" % line(during))
    print("restored %d" % (after == before))
PYEOF
if "$PY" -c 'import pty, tty, termios' 2>/dev/null; then
    read_kv() { sed -n "s/^$1=//p" "$T/cnt.txt"; }
    nframes=$(read_kv frames)
    want_acks=$(( $(read_kv data_frames) + $(read_kv duplicates) ))
    want_nacks=$(read_kv crc)
    size=$(wc -c < "$T/p.bin")
    # run 1: ends after the last frame (--max-frames)
    "$PY" "$T/ptyfeed.py" "$R" "$T/p.bin" "$nframes" "$want_acks" "$T/pty.csv" "$T/pty.err" > "$T/pty.out"
    if grep -qx "rc=0 written=$size acks=$want_acks nacks=$want_nacks" "$T/pty.out"; then ok; else
        bad "pty: $(cat "$T/pty.out"), expected rc=0 written=$size acks=$want_acks nacks=$want_nacks; $(cat "$T/pty.err")"
    fi
    grep -q 'max-frames reached' "$T/pty.err" && ok || bad "pty: did not end by --max-frames: $(cat "$T/pty.err")"
    rows "$T/pty.csv" | cmp -s - "$T/exp.csv" && ok || bad "pty: rows differ from the records sent"
    counters_match "$T/pty.err" "$T/cnt.txt" "pty"
    grep -q "acks_sent=$want_acks nacks_sent=$want_nacks ack_write_errors=0" "$T/pty.err" && \
        grep -q 'terminal, acknowledging frames' "$T/pty.err" && ok || bad "pty: ack counters: $(cat "$T/pty.err")"
    # run 2: held open; line settings while recording; SIGINT; settings restored
    "$PY" "$T/ptyfeed.py" "$R" "$T/p.bin" 1000000 "$want_acks" "$T/pty2.csv" "$T/pty2.err" > "$T/pty2.out"
    if grep -qx "rc=130 written=$size acks=$want_acks nacks=$want_nacks" "$T/pty2.out" && \
        grep -qx 'during speed=115200 cs8=1 parenb=0 cstopb=0 icanon=0 echo=0 ixon=0' "$T/pty2.out" && \
        grep -qx 'restored 1' "$T/pty2.out"; then ok; else
        bad "pty run 2: $(cat "$T/pty2.out"); $(cat "$T/pty2.err")"
    fi
    rows "$T/pty2.csv" | cmp -s - "$T/exp.csv" && grep -q interrupted "$T/pty2.err" && ok \
        || bad "pty run 2: rows differ, or not interrupted"
else
    skips="$skips pty (python3 has no pty/termios module)"
fi

# --- the command line ---
expect 0 "" -- sh -c "\"$R\" --help | grep -q 'Usage: arrest-record'"
expect 0 "" -- sh -c "\"$R\" --version | grep -q 'arrest-record (libarrest)'"
for args in "" "--bogus x" "-x x" "--baud 12345 x" "--baud fast x" "--baud" "a b" "--eta 2 --pref -40 x" \
    "--track x" "--track --eta 2 x" "--track --eta 2 --d0 3 --pref -40 x" "--max-frames 0 x" \
    "--duration 0 x" "--stats-interval -1 x" "--save f x" "--track --eta 2 --pref -40 --format xml x" \
    "--track --eta 2 --pref -40 --method nope x"; do
    # shellcheck disable=SC2086
    expect 2 "Try 'arrest-record --help'" -- "$R" $args
    [ "$(wc -l < "$T/err")" = 2 ] && ok || bad "usage error '$args' is not one line + Try: $(cat "$T/err")"
done
expect 1 "cannot open /nonexistent/ttyUSB9: No such file or directory" -- "$R" /nonexistent/ttyUSB9
expect 1 "read error on $T: Is a directory" -- "$R" "$T"
expect 1 "cannot write /nonexistent/dir/x.csv" -- "$R" --output /nonexistent/dir/x.csv "$T/s.bin"
expect 0 "--baud ignored: $T/s.bin is not a terminal" -- "$R" --baud 9600 "$T/s.bin"
expect 0 "" -- "$R" -q "$T/s.bin"
grep -q '^arrest-record: \(reading\|stats\|total\|end of input\)' "$T/err" && bad "--quiet still prints: $(cat "$T/err")" || ok
expect 0 "" -- sh -c "\"$R\" - < /dev/null"
[ "$(rows "$T/out" | wc -l)" = 0 ] && ok || bad "empty input: rows"

if [ -n "$skips" ]; then
    echo "test_record: skipped:$skips"
fi
echo "test_record: $pass passed, $fails failed"
[ "$fails" = 0 ]
