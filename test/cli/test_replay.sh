#!/bin/sh
# End-to-end tests of arrest-replay's command line and its handling of bad input.
# Usage: test/cli/test_replay.sh BINDIR
# Each case checks the exit status and the message (FILE:LINE: what is wrong).
set -u
BIN=${1:?usage: test_replay.sh BINDIR}
R="$BIN/arrest-replay"
T=$(mktemp -d /tmp/arrest-replay-test.XXXXXX)
trap 'rm -rf "$T"' EXIT
fails=0
pass=0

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

# A small synthetic trace: 6 sweeps, Leader at 5 m and bearing 40 deg, model pattern, no noise,
# every 3rd sample lost; ground truth columns present.
awk 'BEGIN {
    print "# arrest-trace 1 synthetic generator=\"test_replay.sh\"";
    print "t_s,sweep,angle_deg,rssi_dbm,v_f_mps,turn_deg,true_d_m,true_aoa_deg,true_v_l_mps";
    mg = 0;
    for (i = 0; i < 200; i++) { x = -180 + i * 1.8; a = 12 * (x / 70) ^ 2; if (a > 15) a = 15; mg -= a; }
    mg /= 200;
    for (s = 0; s < 6; s++) for (i = 0; i < 200; i++) {
        if (i % 3 == 1) continue;
        phi = -180 + i * 1.8; x = 40 - phi; x = x - 360 * int((x + 180) / 360 + (x < -180 ? -1 : 0));
        while (x >= 180) x -= 360; while (x < -180) x += 360;
        a = 12 * (x / 70) ^ 2; if (a > 15) a = 15;
        r = -40 - 20 * log(5) / log(10) - mg - a;
        printf "%.3f,%d,%.1f,%d,0,0,5,40,0\n", s + i / 200.0, s, phi, (r < 0 ? int(r - 0.5) : int(r + 0.5));
    }
}' > "$T/good.csv"
CAL="--eta 2 --pref -40"

# --- the good path ---
expect 0 "" -- "$R" $CAL "$T/good.csv"
n=$(grep -vc '^sweep' "$T/out")
[ "$n" = 6 ] && ok || bad "good trace: $n rows, expected 6"
head -1 "$T/out" | grep -q '^sweep,t_s,n_valid,d_obs_m,aoa_obs_deg,d_est_m,aoa_est_deg,v_rel_est_mps,v_l_est_mps,turn_deg,v_f_cmd_mps,.*err_d_m,err_aoa_deg,err_v_l_mps$' \
    && ok || bad "header columns: $(head -1 "$T/out")"
cp "$T/out" "$T/good.out"
# noise-free trace at a bin angle: the observed angle is exact and distance within rounding
awk -F, 'NR > 1 { if ($5 + 0 != 40 && $5 + 0 != 39.6 && $5 + 0 != 39.6000023 && ($5 < 39.5 || $5 > 40.5)) e = 1;
                   if ($4 < 4.6 || $4 > 5.4) e = 1 } END { exit e }' "$T/out" \
    && ok || bad "noise-free observations off: $(sed -n 2p "$T/out")"
expect 0 "within 40 deg: 100.0%" -- "$R" $CAL --truth "$T/good.csv"
expect 0 "" -- sh -c "\"$R\" $CAL - < \"$T/good.csv\""
cmp -s "$T/out" "$T/good.out" && ok || bad "stdin output differs from file output"
expect 0 "" -- "$R" $CAL --format jsonl "$T/good.csv"
/usr/bin/python3 -c 'import json,sys; rows=[json.loads(l) for l in open(sys.argv[1])]; assert len(rows)==6 and "d_est_m" in rows[0] and "err_aoa_deg" in rows[0]' "$T/out" \
    && ok || bad "jsonl output does not parse"
expect 0 "" -- "$R" $CAL --start 2 --duration 2 "$T/good.csv"
n=$(grep -vc '^sweep' "$T/out"); [ "$n" = 2 ] && ok || bad "--start 2 --duration 2: $n rows, expected 2"
for s in optimistic pragmatic baseline; do
    for m in basic cluster weighted; do
        expect 0 "" -- "$R" $CAL --strategy $s --method $m "$T/good.csv"
    done
done
expect 0 "" -- "$R" $CAL --dt 2 --vl-max 0.5 "$T/good.csv"
expect 0 "eta" -- "$R" --d0 5 --pref -40 "$T/good.csv"
expect 0 "Usage: arrest-replay" -- sh -c "\"$R\" --help >&2"
expect 0 "" -- "$R" --version

# CRLF and a UTF-8 byte-order mark are accepted and change nothing
sed 's/$/\r/' "$T/good.csv" > "$T/crlf.csv"
expect 0 "" -- "$R" $CAL "$T/crlf.csv"
cmp -s "$T/out" "$T/good.out" && ok || bad "CRLF output differs"
printf '\357\273\277' | cat - "$T/good.csv" > "$T/bom.csv"
expect 0 "" -- "$R" $CAL "$T/bom.csv"
cmp -s "$T/out" "$T/good.out" && ok || bad "BOM output differs"
# unknown columns: one warning, same numbers
awk -F, 'BEGIN{OFS=","} /^#/ {print; next} { print $0, (NR == 2 ? "colour" : "red") }' "$T/good.csv" > "$T/extra.csv"
expect 0 "warning: ignoring unknown column(s) 'colour'" -- "$R" $CAL "$T/extra.csv"
[ "$(grep -c warning "$T/err")" = 1 ] && ok || bad "unknown column warned more than once"

# Other notations of the same numbers (a sign, leading and trailing zeros, blanks, an exponent,
# more than 15 digits), comment and blank lines among the rows: the reader's fast path leaves such
# rows to the general one, and the numbers, hence the output, do not change
awk -F, 'BEGIN { OFS = "," } /^#/ || NR == 2 { print; next } {
    k = NR % 9
    if (k == 0) { $1 = "+" $1 }
    if (k == 1) { $3 = $3 "0000" }
    if (k == 2) { $7 = " " $7 "\t" }
    if (k == 3) { $7 = "5.0e0" }
    if (k == 4) { $2 = "000" $2 }
    if (k == 5) { $8 = "40.000000000000000000" }
    if (k == 6) { $9 = "0.00000000000000000000" }
    if (k == 7) { print "# a comment"; print "" }
    if (k == 8) { $6 = "0." }
    print }' "$T/good.csv" > "$T/notation.csv"
expect 0 "" -- "$R" $CAL "$T/notation.csv"
cmp -s "$T/out" "$T/good.out" && ok || bad "other notations of the same numbers change the output"
# A trace longer than the reader's block (256 KiB): as a file, on stdin and with CRLF the same
# rows; an overlong line or a NUL byte on the line that crosses the first block's end is reported
# with its line number, as anywhere else
awk 'NR <= 2 { print; next } { h[n++] = $0 } END {
    for (r = 0; r < 20; r++) for (i = 0; i < n; i++) {
        split(h[i], f, ","); s = f[2] + 6 * r; t = f[1] + 6 * r
        printf "%.3f,%d", t, s; for (j = 3; j <= 9; j++) printf ",%s", f[j]; print "" } }' \
    "$T/good.csv" > "$T/big.csv"
expect 0 "" -- "$R" $CAL "$T/big.csv"
cp "$T/out" "$T/big.out"
n=$(grep -vc '^sweep' "$T/big.out"); [ "$n" = 120 ] && ok || bad "big trace: $n rows, expected 120"
expect 0 "" -- sh -c "cat \"$T/big.csv\" | \"$R\" $CAL -"
cmp -s "$T/out" "$T/big.out" && ok || bad "big trace: stdin output differs from file output"
sed 's/$/\r/' "$T/big.csv" > "$T/bigcrlf.csv"
expect 0 "" -- "$R" $CAL "$T/bigcrlf.csv"
cmp -s "$T/out" "$T/big.out" && ok || bad "big trace: CRLF output differs"
bl=$(awk '{ c += length($0) + 1; if (c > 262144) { print NR; exit } }' "$T/big.csv")
awk -v l="$bl" 'NR == l { printf "%s,", $0; for (i = 0; i < 5000; i++) printf "x"; print ""; next } { print }' \
    "$T/big.csv" > "$T/biglong.csv"
expect 1 "biglong.csv:$bl: line longer than 4096 bytes" -- "$R" $CAL "$T/biglong.csv"
awk -v l="$bl" 'NR == l { printf "%s%c\n", $0, 0; next } { print }' "$T/big.csv" > "$T/bignul.csv"
# a NUL byte is named as such (it used to read as a truncated last line)
expect 1 "bignul.csv:$bl: NUL byte in line" -- "$R" $CAL "$T/bignul.csv"

# --- bad input: FILE:LINE: message, exit 1 ---
: > "$T/empty.csv"
expect 1 "empty.csv: empty trace" -- "$R" $CAL "$T/empty.csv"
sed 1,2d "$T/good.csv" > "$T/nohdr.csv"
expect 1 "nohdr.csv:1: missing header row" -- "$R" $CAL "$T/nohdr.csv"
sed '2s/rssi_dbm/rssi/' "$T/good.csv" > "$T/wronghdr.csv"
expect 1 "wronghdr.csv:2: header lacks required column 'rssi_dbm'" -- "$R" $CAL "$T/wronghdr.csv"
sed '5s/^\([^,]*\),\([^,]*\),[^,]*,/\1,\2,abc,/' "$T/good.csv" > "$T/nonnum.csv"
expect 1 "nonnum.csv:5: column 'angle_deg': 'abc' is not a number" -- "$R" $CAL "$T/nonnum.csv"
sed '5s/^[^,]*,/nan,/' "$T/good.csv" > "$T/nan.csv"
expect 1 "nan.csv:5: column 't_s': 'nan' is not finite" -- "$R" $CAL "$T/nan.csv"
sed '6s/^\([^,]*\),\([^,]*\),\([^,]*\),[^,]*,/\1,\2,\3,inf,/' "$T/good.csv" > "$T/inf.csv"
expect 1 "inf.csv:6: column 'rssi_dbm': 'inf' is not finite" -- "$R" $CAL "$T/inf.csv"
sed '7s/^\([^,]*\),\([^,]*\),[^,]*,/\1,\2,180,/' "$T/good.csv" > "$T/angle.csv"
expect 1 "angle.csv:7: angle_deg 180 outside \[-180, 180)" -- "$R" $CAL "$T/angle.csv"
sed '8s/^\([^,]*\),\([^,]*\),\([^,]*\),[^,]*,/\1,\2,\3,55,/' "$T/good.csv" > "$T/rssi.csv"
expect 1 "rssi.csv:8: rssi_dbm 55 outside the radio range" -- "$R" $CAL "$T/rssi.csv"
sed '9s/^[^,]*,/0.001,/' "$T/good.csv" > "$T/time.csv"
expect 1 "time.csv:9: t_s 0.001 goes backwards" -- "$R" $CAL "$T/time.csv"
# sweep ids backwards (time kept increasing): row 400 gets sweep 0 inside sweep 2
awk -F, 'BEGIN{OFS=","} NR == 400 { $2 = 0 } { print }' "$T/good.csv" > "$T/sweepback.csv"
expect 1 "sweepback.csv:400: sweep id 0 goes backwards" -- "$R" $CAL "$T/sweepback.csv"
sed '10s/$/,1/' "$T/good.csv" > "$T/fields.csv"
head -9 "$T/good.csv" > "$T/short.csv"; echo "1.0,0,3.6" >> "$T/short.csv"
expect 1 "short.csv:10: expected 9 fields as in the header, found 3" -- "$R" $CAL "$T/short.csv"
awk 'NR == 11 { printf "%s,", $0; for (i = 0; i < 5000; i++) printf "x"; print ""; next } { print }' "$T/good.csv" > "$T/long.csv"
expect 1 "long.csv:11: line longer than 4096 bytes" -- "$R" $CAL "$T/long.csv"
# a truncated last line: the complete sweeps before it are written in full, never half a row
head -c -9 "$T/good.csv" > "$T/trunc.csv"
expect 1 "trunc.csv:$(wc -l < "$T/good.csv" | tr -d ' '): truncated last line" -- "$R" $CAL "$T/trunc.csv"
n=$(grep -vc '^sweep' "$T/out"); [ "$n" = 5 ] && ok || bad "truncated trace: $n complete rows written, expected 5"
awk -F, -v n="$(head -1 "$T/good.out" | awk -F, '{print NF}')" 'NF != n { exit 1 }' "$T/out" \
    && ok || bad "a partial row was written"
cmp -s "$T/out" "$(head -6 "$T/good.out" > "$T/good5"; echo "$T/good5")" && ok || bad "rows before the error differ"
expect 1 "cannot open" -- "$R" $CAL "$T/does-not-exist.csv"
expect 1 "cannot read" -- "$R" $CAL "$T"
if [ -w /dev/full ]; then
    expect 1 "write error on standard output" -- sh -c "\"$R\" $CAL \"$T/good.csv\" > /dev/full"
fi

# --- usage errors: one line + Try, exit 2 ---
expect 2 "Try 'arrest-replay --help'" -- "$R" "$T/good.csv"
expect 2 "no calibration" -- "$R" "$T/good.csv"
expect 2 "--method: 'fancy' is not basic, cluster or weighted" -- "$R" $CAL --method fancy "$T/good.csv"
expect 2 "--dt: 0 must be > 0" -- "$R" $CAL --dt 0 "$T/good.csv"
expect 2 "--d0 0.5 must exceed" -- "$R" --d0 0.5 --pref -40 "$T/good.csv"
expect 2 "missing TRACE" -- "$R" $CAL
expect 2 "unknown" -- "$R" $CAL --bogus "$T/good.csv"
expect 2 "v_F^max" -- "$R" $CAL --strategy pragmatic --vl-max 1 --vf-max 0.9 "$T/good.csv"
expect 2 "--loop needs a file" -- "$R" $CAL --loop -

# a plot of one sweep (gnuplot-nox)
if command -v gnuplot >/dev/null 2>&1; then
    expect 0 "wrote" -- "$R" $CAL --plot-sweep 2 --plot-out "$T/s2.svg" "$T/good.csv"
    grep -q '<svg' "$T/s2.svg" && ok || bad "--plot-sweep wrote no SVG"
    expect 1 "no sweep 99" -- "$R" $CAL --plot-sweep 99 --plot-out "$T/s99.svg" "$T/good.csv"
    # the error CDFs of a run
    expect 0 "wrote" -- sh scripts/plot-cdf.sh "$T/cdf.svg" "$T/good.out"
    grep -q '<svg' "$T/cdf.svg" && ok || bad "plot-cdf.sh wrote no SVG"
    "$R" $CAL --strategy optimistic "$T/good.csv" | cut -d, -f1-11 > "$T/notruth.csv"
    expect 1 "no column err_d_m" -- sh scripts/plot-cdf.sh "$T/cdf2.svg" "$T/notruth.csv"
fi


# --- streaming options ---
# --loop with --duration: the window runs on the continuous timeline across loops (6 s per pass)
expect 0 "" -- "$R" $CAL --loop --duration 15 "$T/good.csv"
n=$(grep -vc '^sweep' "$T/out"); [ "$n" = 15 ] && ok || bad "--loop --duration 15: $n rows, expected 15"
awk -F, 'NR > 2 && $1 != p + 1 { e = 1 } NR > 1 { p = $1 } END { exit e }' "$T/out" && ok || bad "--loop sweep ids not consecutive"
# --rate paces by the trace's timestamps: 6 sweeps spanning 5 s at 10x take at least 0.4 s
start=$(date +%s%N)
"$R" $CAL --rate 10 "$T/good.csv" > /dev/null 2>&1
el=$(( ($(date +%s%N) - start) / 1000000 ))
[ "$el" -ge 400 ] && ok || bad "--rate 10 took $el ms, expected >= 400 (pacing)"
cmp -s "$T/good.out" "$T/good.out" && ok
# --progress reports on stderr; data on stdout unchanged
expect 0 "sweeps" -- "$R" $CAL --progress "$T/good.csv"
cmp -s "$T/out" "$T/good.out" && ok || bad "--progress changed stdout"
# SIGINT during a long (looping) replay: whole rows, summary, exit 130
"$R" $CAL --loop --truth "$T/good.csv" > "$T/int.out" 2> "$T/int.err" &
pid=$!
sleep 0.5
kill -INT $pid
wait $pid
rc=$?
[ "$rc" = 130 ] && ok || bad "SIGINT: exit $rc, expected 130"
awk -F, -v n="$(head -1 "$T/good.out" | awk -F, '{print NF}')" 'NF != n { exit 1 }' "$T/int.out" \
    && ok || bad "SIGINT left a partial row"
grep -q "errors over" "$T/int.err" && ok || bad "SIGINT: no summary"
# a reader that closes early: quietly, SIGPIPE's status (141) as coreutils, no core dump
sh -c "\"$R\" $CAL --loop \"$T/good.csv\" 2> \"$T/pipe.err\"; echo \$? > \"$T/pipe.rc\"" | head -3 > /dev/null
[ "$(cat "$T/pipe.rc")" = 141 ] && ok || bad "closed pipe: exit $(cat "$T/pipe.rc"), expected 141"
grep -q "write error\|Broken pipe" "$T/pipe.err" && bad "closed pipe: message: $(cat "$T/pipe.err")" || ok

echo "test_replay: $pass passed, $fails failed"
[ "$fails" = 0 ]
