#!/bin/sh
# test_tools_badinput.sh: every host tool on bad input and bad output (
# docs/reliability.md): a file that does not exist, a directory given as a file, a file that
# cannot be read (permission denied, an I/O error), stdout and output files on a full device
# (/dev/full) and on a full file system, a reader that closes the pipe early (SIGPIPE), SIGINT
# during a long run. Each must end with a clear message naming the file, its documented exit
# code, no partial row, no core dump.
#
# Usage: test/cli/test_tools_badinput.sh BINDIR GAINS_TOOL
#   BINDIR holds arrest-replay, arrest-synth, arrest-listen (and arrest-emulate, arrest-record
#   when built); GAINS_TOOL is build/host/arrest-gains. Run from the repository root.
#
# Cases that a reported, unfixed bug breaks are listed in KNOWN below: they print "KNOWN" and do
# not fail the script; once fixed they pass and should leave the list.
# NETWORK SAFETY: the one case that needs a middleware (arrest-listen --lcm waiting, SIGINT) runs
# inside test/cli/netns.sh; every other case is file-only.
set -u
BIN=${1:?usage: test_tools_badinput.sh BINDIR GAINS_TOOL}
GAINS=${2:?usage: test_tools_badinput.sh BINDIR GAINS_TOOL}
HERE=$(cd "$(dirname "$0")" && pwd)
abspath() { case "$1" in /*) echo "$1" ;; *) echo "$(pwd)/$1" ;; esac; }
BIN=$(abspath "$BIN")
GAINS=$(abspath "$GAINS")
R="$BIN/arrest-replay"
S="$BIN/arrest-synth"
L="$BIN/arrest-listen"
E="$BIN/arrest-emulate"
REC="$BIN/arrest-record"
FEED="$BIN/../rec/record_feed"
for b in "$R" "$S" "$L" "$GAINS"; do
    if [ ! -x "$b" ]; then
        echo "test_tools_badinput: $b not built (make tools)" >&2
        exit 1
    fi
done
ROOT=$(pwd)
T=$(mktemp -d /tmp/arrest-badinput.XXXXXX)
chmod 755 "$T" # the permission cases run as nobody
cd "$T" || exit 1
cleanup() {
    cd /
    rm -rf "$T"
}
trap cleanup EXIT

# Reported bugs (docs/reliability.md) whose cases are expected to fail until fixed: none now.
# (B4, B6, B7, B8 and B9 were found here and are fixed: their cases pass.)
KNOWN=""

pass=0
fails=0
known=0
ok() { pass=$((pass + 1)); }
bad() { # bad ID message
    case " $(echo $KNOWN) " in
    *" $1 "*) known=$((known + 1)); echo "KNOWN ($1): $2" ;;
    *) fails=$((fails + 1)); echo "FAIL ($1): $2" ;;
    esac
}

# expect ID STATUS PATTERN -- command...: run with stdin from /dev/null; check the exit status, a
# core file, and that stderr matches the extended regex PATTERN (case-insensitive)
expect() {
    id=$1; want=$2; pat=$3; shift 4
    rm -f core core.*
    "$@" < /dev/null > out 2> err
    got=$?
    if [ "$got" != "$want" ]; then
        bad "$id" "$* exited $got, expected $want; stderr: $(head -c 300 err)"
    elif ls core core.* >/dev/null 2>&1; then
        bad "$id" "$*: dumped core"
    elif [ -n "$pat" ] && ! grep -Eqi -- "$pat" err; then
        bad "$id" "$*: stderr lacks /$pat/; got: $(head -c 300 err)"
    else
        ok
    fi
}

# no_rows ID: stdout holds no data row (nothing, or comment and header lines only)
no_rows() {
    n=$(grep -cv '^#' out)
    if [ "$n" -le 1 ]; then ok; else bad "$1" "wrote $n lines to stdout"; fi
}

# whole_rows ID FILE: every line of FILE ends with a newline and data rows have the header's
# number of fields (CSV; comment lines skipped)
whole_rows() {
    if [ -s "$2" ] && [ "$(tail -c 1 "$2" | od -An -c | tr -d ' ')" != '\n' ]; then
        bad "$1" "$2 ends in a partial row: $(tail -c 60 "$2" | tr '\n' '|')"
        return
    fi
    if awk -F, '/^#/ { next } nf == 0 { nf = NF; next } NF != nf { exit 1 }' "$2"; then
        ok
    else
        bad "$1" "$2 has a row with a different number of fields"
    fi
}

# --- inputs --------------------------------------------------------------------------------------
CAL="--eta 2 --pref -40"
TRACE="$ROOT/traces/open-sparse.csv"
mkdir adir
echo "t_s,sweep,angle_deg,rssi_dbm" > locked.csv
chmod 000 locked.csv
EIO=/proc/self/mem # opens, then every read fails with EIO
AS_NOBODY=
if [ "$(id -u)" = 0 ] && command -v setpriv >/dev/null 2>&1 &&
    setpriv --reuid=65534 --regid=65534 --clear-groups "$R" --version >/dev/null 2>&1; then
    AS_NOBODY="setpriv --reuid=65534 --regid=65534 --clear-groups"
elif [ "$(id -u)" != 0 ]; then
    AS_NOBODY=" " # not root: chmod 000 already denies
fi
"$R" $CAL --lcm-log est.lcm "$TRACE" > /dev/null 2>&1 || echo "setup: --lcm-log failed" >&2
# a log whose listing (about 3 MB) is far larger than a pipe's buffer, so that the SIGPIPE case
# below cannot finish writing before the reader has gone (80 sweeps made it a race)
"$S" --sweeps 20000 --beacon-hz 4 --seed 9 2>/dev/null |
    "$R" --eta 2 --pref -40 --lcm-log long.lcm - > /dev/null 2>&1

# bad_file_inputs ID PATTERN-EIO -- command...: the file is appended as the last argument
bad_file_inputs() {
    bfi=$1; bfi_eio=$2; shift 3
    expect "$bfi-missing" 1 "nonexist.csv.*(no such file)|no such file.*nonexist" -- \
        "$@" nonexist.csv
    no_rows "$bfi-missing"
    expect "$bfi-dir" 1 "adir.*(is a directory|not a regular file)|is a directory.*adir" -- \
        "$@" adir
    no_rows "$bfi-dir"
    expect "$bfi-eio" 1 "$bfi_eio" -- "$@" "$EIO"
    no_rows "$bfi-eio"
    if [ -n "$AS_NOBODY" ]; then
        expect "$bfi-perm" 1 "locked.csv.*permission denied|permission denied.*locked" -- \
            $AS_NOBODY "$@" locked.csv
        no_rows "$bfi-perm"
    fi
}
EIO_PAT="mem.*input/output error|input/output error.*mem"
# the option and the file are separate arguments, and the permission case runs under setpriv:
# each tool's file option gets a small wrapper script that takes the file as its argument
wrap() { # wrap NAME 'command "$1"': a script in $T that runs the command on its argument
    printf '#!/bin/sh\nR="%s"; S="%s"; L="%s"; E="%s"; GAINS="%s"; TRACE="%s"; ROOT="%s"\n%s\n' \
        "$R" "$S" "$L" "$E" "$GAINS" "$TRACE" "$ROOT" "$2" > "$1"
    chmod 755 "$1"
}
wrap replay_calib.sh '"$R" --calib "$1" "$TRACE"'
wrap replay_pattern.sh '"$R" --eta 2 --pref -40 --pattern "$1" "$TRACE"'
wrap synth_pattern.sh '"$S" --sweeps 2 --pattern "$1"'
wrap gains_problem.sh '"$GAINS" --problem "$1"'
wrap listen_log.sh '"$L" --lcm-log-read "$1"'
wrap emulate_calib.sh '"$E" --periods 5 --calib "$1"'
wrap emulate_pattern.sh '"$E" --periods 5 --calib "$ROOT/traces/open-calib.csv" --pattern "$1"'
bad_file_inputs replay-trace "$EIO_PAT" -- "$R" $CAL
bad_file_inputs replay-calib "$EIO_PAT" -- "$T/replay_calib.sh"
bad_file_inputs replay-pattern "$EIO_PAT" -- "$T/replay_pattern.sh"
bad_file_inputs synth-pattern "$EIO_PAT" -- "$T/synth_pattern.sh"
bad_file_inputs gains "$EIO_PAT" -- "$T/gains_problem.sh"
bad_file_inputs listen "$EIO_PAT" -- "$T/listen_log.sh"
if [ -x "$E" ]; then
    bad_file_inputs emulate-calib "$EIO_PAT" -- "$T/emulate_calib.sh"
    bad_file_inputs emulate-pattern "$EIO_PAT" -- "$T/emulate_pattern.sh"
fi
if [ -x "$REC" ]; then
    bad_file_inputs record "$EIO_PAT" -- "$REC" --quiet
fi
# a trace that is not one (a binary file), an LCM log that is a trace
expect replay-binary 1 "est.lcm:[0-9]+:" -- "$R" $CAL est.lcm
expect listen-not-a-log 1 "open-sparse.csv" -- "$L" --lcm-log-read "$TRACE"

# --- outputs: a full device, a directory, a full file system ----------------------------------
full() { # full ID PATTERN -- command: stdout on /dev/full
    id=$1; pat=$2; shift 3
    rm -f core core.*
    "$@" < /dev/null > /dev/full 2> err
    got=$?
    if [ "$got" != 1 ]; then
        bad "$id" "$* > /dev/full exited $got, expected 1; stderr: $(head -c 300 err)"
    elif ! grep -Eqi -- "$pat" err; then
        bad "$id" "$* > /dev/full: stderr lacks /$pat/; got: $(head -c 300 err)"
    else
        ok
    fi
}
WERR="write error|no space left"
full replay-full "$WERR" -- "$R" $CAL "$TRACE"
full synth-full "$WERR" -- "$S" --sweeps 20
full gains-report-full "$WERR" -- "$GAINS" --preset emulation
full gains-json-full "$WERR" -- "$GAINS" --preset emulation --json
full gains-header-full "$WERR" -- "$GAINS" --preset emulation --emit-header -
full gains-print-problem-full "$WERR" -- "$GAINS" --preset emulation --strategy optimistic \
    --print-problem
full listen-full "$WERR" -- "$L" --lcm-log-read est.lcm
expect replay-lcm-log-full 1 "$WERR" -- "$R" $CAL --lcm-log /dev/full "$TRACE"
expect synth-output-full 1 "$WERR" -- "$S" --sweeps 20 --output /dev/full
expect synth-output-dir 1 "adir.*is a directory" -- "$S" --sweeps 2 --output adir
expect gains-header-dir 1 "adir.*is a directory" -- "$GAINS" --preset emulation --emit-header adir
expect replay-lcm-log-dir 1 "adir" -- "$R" $CAL --lcm-log adir "$TRACE"
if [ -x "$E" ]; then
    full emulate-full "$WERR" -- "$E" --periods 50 --calib "$ROOT/traces/open-calib.csv"
    expect emulate-steps-full 1 "$WERR" -- "$E" --periods 50 --calib "$ROOT/traces/open-calib.csv" \
        --steps /dev/full
    expect emulate-cdf-full 1 "$WERR" -- "$E" --periods 50 --calib "$ROOT/traces/open-calib.csv" \
        --cdf /dev/full
    expect emulate-steps-dir 1 "adir" -- "$E" --periods 5 --calib "$ROOT/traces/open-calib.csv" \
        --steps adir
fi
if [ -x "$REC" ] && [ -x "$FEED" ]; then
    "$FEED" --sweeps 60 > feed.bin
    full record-full "$WERR" -- "$REC" --quiet feed.bin
    expect record-output-full 1 "$WERR" -- "$REC" --quiet -o /dev/full feed.bin
    expect record-output-dir 1 "adir" -- "$REC" --quiet -o adir feed.bin
fi
# --emit-header onto a character device (a private copy of /dev/full, never the real one: the
# tool renames its temporary file over the target, B4)
if [ "$(id -u)" = 0 ] && mknod fulldev c 1 7 2>/dev/null; then
    "$GAINS" --preset emulation --emit-header fulldev < /dev/null > out 2> err
    got=$?
    if [ -c fulldev ] && [ "$got" = 1 ] && grep -Eqi "$WERR" err; then
        ok
    else
        bad gains-header-device "--emit-header onto a character device: exit $got, device $(
            [ -c fulldev ] && echo kept || echo REPLACED by a regular file)"
    fi
    rm -f fulldev fulldev.tmp*
fi
# a file system that fills up in the middle of the output (private mount namespace, 64 KiB)
if [ "$(id -u)" = 0 ] && unshare -m true 2>/dev/null; then
    mkdir small
    unshare -m sh -c '
        mount -t tmpfs -o size=64k tmpfs small || exit 3
        "$1" --sweeps 200 --output small/s.csv 2> small.err; echo $? > synth.rc
        "$2" --eta 2 --pref -40 "$3" > small/r.csv 2> replay.err; echo $? > replay.rc
    ' sh "$S" "$R" "$ROOT/traces/open-track.csv"
    for t in synth replay; do
        if [ -f $t.rc ]; then
            errf=replay.err
            [ $t = synth ] && errf=small.err
            if [ "$(cat $t.rc)" = 1 ] && grep -Eqi "$WERR" "$errf"; then
                ok
            else
                bad "$t-fs-full" "full file system: exit $(cat $t.rc)"
            fi
        fi
    done
fi

# --- SIGPIPE: the reader closes early --------------------------------------------------------
# (both signal sections need env --default-signal, coreutils 8.31 or later)
if ! env --default-signal=PIPE true 2>/dev/null; then
    echo "test_tools_badinput: env has no --default-signal: SIGPIPE and SIGINT cases skipped"
    echo "test_tools_badinput: $pass passed, $fails failed, $known known (reported bugs)"
    [ "$fails" = 0 ]
    exit
fi
# SIGPIPE is restored to its default (a caller may ignore it): as coreutils do, a tool ends
# quietly with SIGPIPE's status (141) once it finished its files: no "Broken pipe", no write error.
sigpipe() { # sigpipe ID -- command
    id=$1; shift 2
    env --default-signal=PIPE sh -c '"$@" < /dev/null 2> pipe.err; echo $? > pipe.rc' sh "$@" |
        head -c 100 > /dev/null
    got=$(cat pipe.rc)
    if [ "$got" = 141 ] && ! grep -Eqi "broken pipe|write error" pipe.err; then
        ok
    else
        how=status
        [ "$got" -gt 128 ] 2>/dev/null && how="killed by signal $((got - 128))"
        bad "$id" "$* | head: exit $got ($how), stderr: $(head -c 200 pipe.err)"
    fi
}
sigpipe replay-sigpipe -- "$R" $CAL --loop "$TRACE"
sigpipe synth-sigpipe -- "$S" --sweeps 100000
sigpipe listen-sigpipe -- "$L" --lcm-log-read long.lcm
if [ -x "$E" ]; then
    sigpipe emulate-sigpipe -- "$E" --periods 200000 --calib "$ROOT/traces/open-calib.csv" \
        --steps /dev/stdout
fi
if [ -x "$REC" ] && [ -x "$FEED" ]; then
    "$FEED" --sweeps 400 > feedbig.bin
    sigpipe record-sigpipe -- "$REC" --quiet feedbig.bin
    sigpipe record-track-sigpipe -- "$REC" --quiet --track --eta 2 --pref -40 feedbig.bin
fi
# (arrest-gains writes a few kB at most: a pipe buffer takes it all, SIGPIPE cannot happen)

# --- SIGINT during a long run --------------------------------------------------------------
# The signal is restored to its default for the child (a background job of a non-interactive
# shell starts with SIGINT ignored). Expected: the documented status (130 where documented;
# otherwise a tool without a handler is killed, 128 + 2, also 130), whole rows only, no core.
sigint() { # sigint ID OUTFILE DELAY -- command (stdout to OUTFILE)
    id=$1; outf=$2; delay=$3; shift 4
    rm -f core core.*
    env --default-signal=INT "$@" < /dev/null > "$outf" 2> int.err &
    pid=$!
    sleep "$delay"
    kill -INT "$pid" 2>/dev/null
    wait "$pid"
    got=$?
    if [ "$got" != 130 ]; then
        bad "$id" "SIGINT: exit $got, expected 130; stderr: $(head -c 200 int.err)"
    elif ls core core.* >/dev/null 2>&1; then
        bad "$id" "SIGINT: dumped core"
    else
        ok
    fi
    whole_rows "$id" "$outf"
}
sigint replay-sigint int-replay.csv 0.5 -- "$R" $CAL --loop "$TRACE"
sigint synth-sigint int-synth.csv 0.5 -- "$S" --sweeps 10000000 --beacon-hz 50
if [ -x "$E" ]; then
    sigint emulate-sigint int-emulate.csv 1 -- "$E" --periods 10000000 \
        --calib "$ROOT/traces/open-calib.csv" --format csv --steps int-emulate-steps.csv
    whole_rows emulate-sigint-steps int-emulate-steps.csv
fi
if [ -x "$REC" ] && [ -x "$FEED" ]; then
    mkfifo rec.fifo
    "$FEED" --sweeps 40 --sleep-ms 200 > rec.fifo 2>/dev/null &
    feedpid=$!
    sigint record-sigint int-record.csv 1 -- "$REC" --quiet rec.fifo
    kill "$feedpid" 2>/dev/null
    wait "$feedpid" 2>/dev/null
fi
# arrest-listen waiting for LCM messages: inside the private network namespace
if sh "$HERE/netns.sh" true 2>/dev/null; then
    sh "$HERE/netns.sh" sh -c '
        "$1" --lcm --lcm-url "udpm://239.255.76.67:7667?ttl=0" < /dev/null > int-listen.csv \
            2> int.err &
        pid=$!
        sleep 1
        kill -INT $pid
        wait $pid
        echo $? > listen.rc
    ' sh "$L"
    if [ "$(cat listen.rc 2>/dev/null)" = 130 ]; then ok; else
        bad listen-sigint "SIGINT while waiting: exit $(cat listen.rc 2>/dev/null)"; fi
else
    echo "test_tools_badinput: no private network namespace: arrest-listen SIGINT case skipped"
fi

echo "test_tools_badinput: $pass passed, $fails failed, $known known (reported bugs)"
[ "$fails" = 0 ]
