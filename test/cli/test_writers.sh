#!/bin/sh
# test_writers.sh: what the tools write, arrest-replay reads; what a trace may not hold, the
# trace reader refuses with FILE:LINE and exit 1 (docs/reliability.md, R4, R5, R7, R8, R11).
# Usage: test/cli/test_writers.sh BINDIR RECORD_HOSTILE ARREST_GAINS
# (arrest-listen --sweeps under hostile input: test_lcm_hostile.sh, in the private namespace.)
#
# Would fail on the code before the fixes (checked by running it against that build):
# arrest-record wrote sweep id 2,000,027,648 at line 122,075 from record_hostile's stream and
# arrest-replay refused the trace; turn_deg 1e300 and -1e30 were accepted (exit 0; the first
# ignored, the second wrapped to an arbitrary turn); two rows of true_d_m 1e308 gave err_d_m -inf.
set -u
BIN=${1:?usage: test_writers.sh BINDIR RECORD_HOSTILE}
HOSTILE=${2:?usage: test_writers.sh BINDIR RECORD_HOSTILE ARREST_GAINS}
GAINS=${3:?usage: test_writers.sh BINDIR RECORD_HOSTILE ARREST_GAINS}
R="$BIN/arrest-replay"
T=$(mktemp -d /tmp/arrest-writers.XXXXXX)
trap 'rm -rf "$T"' EXIT
fails=0
pass=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }
CAL="--eta 2 --pref -40"

# reads NAME FILE: arrest-replay accepts FILE (exit 0, no error)
reads() {
    if "$R" $CAL "$2" > "$T/re.out" 2> "$T/re.err"; then ok; else
        bad "$1: arrest-replay refuses it: $(head -c 300 "$T/re.err")"
    fi
}
# refuses NAME FILE PATTERN: arrest-replay exits 1 naming FILE:LINE and PATTERN
refuses() {
    "$R" $CAL "$2" > "$T/re.out" 2> "$T/re.err"
    rc=$?
    if [ "$rc" = 1 ] && grep -q "$2:[0-9][0-9]*: .*$3" "$T/re.err"; then ok; else
        bad "$1: exit $rc, stderr: $(head -c 300 "$T/re.err")"
    fi
}

# 1. arrest-record under CRC-valid frames whose sweep ids alternate 1 / 32768 (R4)
"$HOSTILE" 200000 > "$T/hostile.bin" || bad "record_hostile failed"
"$BIN/arrest-record" -o "$T/rec.csv" "$T/hostile.bin" 2> "$T/rec.err" || bad "arrest-record failed"
reads "arrest-record, alternating sweep ids" "$T/rec.csv"
max=$(awk -F, '!/^#/ && $2 != "sweep" && $2 > m { m = $2 } END { print m + 0 }' "$T/rec.csv")
[ "$max" -le 200000 ] && ok || bad "arrest-record: sweep ids reach $max from 200000 records"
grep -q "id_jumps=100000" "$T/rec.err" && ok || bad "id_jumps not counted: $(tail -2 "$T/rec.err")"

# 1b. a byte-exact replay of an old link frame (R11; before: a duplicate row, lost=7)
"$HOSTILE" --replay > "$T/replay.bin" || bad "record_hostile --replay failed"
"$BIN/arrest-record" -o "$T/replay.csv" "$T/replay.bin" 2> "$T/replay.err" ||
    bad "arrest-record failed on the replay"
reads "arrest-record, a replayed frame" "$T/replay.csv"
rows=$(grep -c '^[0-9]' "$T/replay.csv")
[ "$rows" = 12 ] && ok || bad "arrest-record: $rows rows from 12 records and a replayed frame"
grep -q " replays=1 lost=0 gaps=0 " "$T/replay.err" && ok ||
    bad "replay counted wrong: $(tail -1 "$T/replay.err")"

# 2. arrest-synth, several seeds and settings: read back
for args in "--seed 1" "--seed 7 --env office" "--seed 13 --env home --beacon-hz 50" \
            "--seed 21 --env hallway --sweeps 40"; do
    # shellcheck disable=SC2086
    "$BIN/arrest-synth" $args > "$T/syn.csv" 2> "$T/syn.err" || bad "arrest-synth $args failed"
    reads "arrest-synth $args" "$T/syn.csv"
done

# 3. a trace's per-sweep columns out of range (R5, R7): FILE:LINE, exit 1
hdr="t_s,sweep,angle_deg,rssi_dbm,turn_deg,true_d_m"
sweep_rows() { # sweep_rows ID TURN TRUE_D: one sweep of 200 rows
    awk -v s="$1" -v tu="$2" -v d="$3" 'BEGIN { for (k = 0; k < 200; k++)
        printf "%.3f,%d,%.1f,%d,%s,%s\n", s + k / 200, s, -180 + k * 1.8, -50 - k % 7, tu, d }'
}
for turn in 1e300 -1e30 180 nan; do
    { echo "$hdr"; sweep_rows 0 0 2; sweep_rows 1 "$turn" 2; } > "$T/turn.csv"
    refuses "turn_deg $turn" "$T/turn.csv" "turn_deg"
done
{ echo "$hdr"; sweep_rows 0 0 2; sweep_rows 1 -180 2; sweep_rows 2 179.9 2; } > "$T/turn-ok.csv"
reads "turn_deg -180 and 179.9" "$T/turn-ok.csv"
printf '%s\n0,0,0,-50,0,1e308\n0.5,0,1.8,-50,0,1e308\n' "$hdr" > "$T/truth.csv"
refuses "true_d_m 1e308" "$T/truth.csv" "true_d_m"
{ echo "$hdr"; sweep_rows 0 0 -1; } > "$T/truth-neg.csv"
refuses "true_d_m -1" "$T/truth-neg.csv" "true_d_m"

# 4. a NUL byte in a trace or a pattern file is named as such (R8; before: "truncated last line",
#    and the rest of a pattern line after the NUL silently dropped)
printf 't_s,sweep,angle_deg,rssi_dbm\n0,0,0,-50\n0.1,0,1.8,-5\0000\n' > "$T/nul.csv"
refuses "NUL in a trace" "$T/nul.csv" "NUL byte"
printf 'angle_deg,gain_db\n-180,-20\n0,0\0001\n90,-5\n' > "$T/nulpat.csv"
"$R" $CAL --pattern "$T/nulpat.csv" "$T/turn-ok.csv" > /dev/null 2> "$T/re.err"
rc=$?
[ "$rc" = 1 ] && grep -q "nulpat.csv:3: NUL byte" "$T/re.err" && ok ||
    bad "NUL in a pattern file: exit $rc, $(head -c 200 "$T/re.err")"

# 5. numeric options are converted only when exact and in range (R10; before: --plot-sweep 1e20
#    ignored, --plot-sweep 1.7 plotted sweep 1, --seed 1e30 accepted, --rate 1e-300 no pacing)
for a in "--plot-sweep 1e20" "--plot-sweep 1.7" "--seed 1e30" "--seed -1" "--rate 1e-300" \
         "--rate inf"; do
    # shellcheck disable=SC2086
    "$R" $CAL $a "$T/turn-ok.csv" > /dev/null 2> "$T/re.err"
    rc=$?
    opt=${a%% *}
    [ "$rc" = 2 ] && grep -q "${opt#--}" "$T/re.err" && ok ||
        bad "arrest-replay $a: exit $rc (expected 2): $(head -c 200 "$T/re.err")"
done

# ... and by every tool through the one checked parser (cli/common/cliutil.h): an integer
# option refuses a fraction and an exponent, a real option refuses inf, nan and values past its
# range (exit 2, the option named). The other tools refused these before with parsers of their
# own; this keeps them refused now that they share one.
for c in "arrest-emulate --runs 1.7" "arrest-emulate --seed 1e30" "arrest-emulate --dt nan" \
         "arrest-synth --seed 1e30" "arrest-synth --sweeps 1.7" "arrest-synth --dt inf" \
         "arrest-gains --max-iter 1e3" "arrest-gains --dt nan" "arrest-gains --max-residual 0" \
         "arrest-record --baud 1.7" "arrest-record --max-frames 1e20" \
         "arrest-listen --count 1.7" "arrest-listen --timeout 1e400" \
         "arrest-pattern --smooth nan" "arrest-replay --dds-domain 1.7"; do
    tool=${c%% *}
    args=${c#* }
    exe="$BIN/$tool"
    [ "$tool" = arrest-gains ] && exe=$GAINS
    # shellcheck disable=SC2086
    "$exe" $args < /dev/null > /dev/null 2> "$T/num.err"
    rc=$?
    opt=${args%% *}
    [ "$rc" = 2 ] && grep -q -- "$opt" "$T/num.err" && ok ||
        bad "$c: exit $rc (expected 2 naming $opt): $(head -c 200 "$T/num.err")"
done

# 6. calibration (R6; before: two sweeps 10 um apart gave eta 2,460,436, one sweep at 1e38 m
#    moved P_ref from -49.4 to -8.4 dBm)
cal_rows() { # cal_rows ID TRUE_D RSSI
    awk -v s="$1" -v d="$2" -v p="$3" 'BEGIN { for (k = 0; k < 200; k++)
        printf "%.3f,%d,%.1f,%d,%s\n", s + k / 200, s, -180 + k * 1.8, p - k % 3, d }'
}
{ echo "t_s,sweep,angle_deg,rssi_dbm,true_d_m"; cal_rows 0 2 -50; cal_rows 1 2.00001 -51; } \
    > "$T/cal-near.csv"
"$R" --calib "$T/cal-near.csv" "$T/turn-ok.csv" > /dev/null 2> "$T/re.err"
rc=$?
[ "$rc" = 1 ] && grep -q "cannot calibrate" "$T/re.err" && ok ||
    bad "calibration from sweeps 10 um apart: exit $rc, $(head -c 200 "$T/re.err")"
{ echo "t_s,sweep,angle_deg,rssi_dbm,true_d_m"; cal_rows 0 1 -40; cal_rows 1 2 -46;
  cal_rows 2 1e38 -90; } > "$T/cal-far.csv"
refuses "calibration sweep at 1e38 m" "$T/cal-far.csv" "true_d_m"
{ echo "t_s,sweep,angle_deg,rssi_dbm,true_d_m"; cal_rows 0 1 -40; cal_rows 1 2 -46;
  cal_rows 2 2.05 -47; } > "$T/cal-skip.csv"
"$R" --calib "$T/cal-skip.csv" "$T/turn-ok.csv" > /dev/null 2> "$T/re.err" &&
    grep -q "1 of 3 pairs skipped" "$T/re.err" && ok ||
    bad "calibration: skipped pair not reported: $(head -c 300 "$T/re.err")"

echo "test_writers: $pass passed, $fails failed"
[ "$fails" = 0 ]
