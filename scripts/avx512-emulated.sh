#!/bin/sh
# avx512-emulated.sh: libarrest's AVX-512 paths run on an emulated AVX-512 processor, for the
# machines without one (this project's CI class: AMD EPYC, AVX2). Bochs (Debian's bochs) emulates
# its corei7_skylake_x model (AVX-512F, BW, DQ, CD, VL); a Debian kernel boots into a small
# initramfs (test/avx512/init.c and busybox) that runs the commands below and reports on the
# emulated serial port. Nothing here is part of the library or the tools.
#
# Usage: scripts/avx512-emulated.sh check|count BUILD_DIR OUT_DIR
#   BUILD_DIR  a host build: for check bin/arrest-replay, bin/arrest-synth and
#              test/test_aoa512; for count bench/bench_host
#   OUT_DIR    scratch: the image, the serial log (serial.out), the kernel (cached)
# check  test_aoa512 with the library's native AVX-512 kernels against their contracts, and
#        arrest-replay on shipped traces and a synthetic heavy-loss trace (the sample path), each
#        output compared byte for byte with this machine's own run of the same command (on a
#        machine without AVX-512 its AVX2 or SSE2 path; with AVX-512, its own AVX-512 path)
# count  bench_host in the emulated machine. The guest kernel's clock is the time stamp counter,
#        which Bochs advances one tick per emulated instruction (clock: sync=none), read at the
#        frequency the kernel reports; so a rate in sweeps per emulated second gives the
#        instructions per estimate: that frequency / rate, on every path the emulated processor
#        has, with the ratio to the AVX2 path of the same run
# Environment: AVX512_VMLINUZ  a kernel to boot (default: Debian's cloud kernel, downloaded by
#              apt-get into OUT_DIR/kernel once); AVX512_TIMEOUT  seconds of wall time
#              [check 600, count 2400; a check takes about 95 s, a count about 5 min].
# Exit: 0 every check passed (count: the benchmark ran), 1 a check failed, 2 usage, a tool
# missing, or the emulated machine did not finish.
set -eu

MODE=${1:-}
B=${2:-}
OUT=${3:-}
if [ "$MODE" != check ] && [ "$MODE" != count ] || [ -z "$B" ] || [ -z "$OUT" ]; then
    echo "usage: scripts/avx512-emulated.sh check|count BUILD_DIR OUT_DIR" >&2
    exit 2
fi
HERE=$(cd "$(dirname "$0")/.." && pwd)
B=$(cd "$B" && pwd)
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
TIMEOUT=${AVX512_TIMEOUT:-$([ "$MODE" = check ] && echo 600 || echo 2400)}
BX_IPS=400000000 # Bochs's timers' rate; the kernel's clock is the TSC (below)
ISOLINUX=/usr/lib/ISOLINUX/isolinux.bin
LDLINUX=/usr/lib/syslinux/modules/bios/ldlinux.c32
say() { echo "avx512-emulated: $*" >&2; }

for t in bochs genisoimage cpio gzip busybox ldd dpkg-deb; do
    command -v "$t" > /dev/null 2>&1 || {
        say "'$t' not found: scripts/install-deps.sh installs what this needs"
        exit 2
    }
done
if [ "$MODE" = check ]; then
    NEED="$B/bin/arrest-replay $B/bin/arrest-synth $B/test/test_aoa512"
else
    NEED="$B/bench/bench_host"
fi
for f in "$ISOLINUX" "$LDLINUX" /usr/share/bochs/BIOS-bochs-latest /usr/share/vgabios/vgabios.bin \
    $NEED; do
    [ -e "$f" ] || { say "$f: not found (make O=$B $f)"; exit 2; }
done

# The kernel: Debian's cloud kernel (small: no drivers that a machine with a CD and a serial port
# does not use), the version linux-image-cloud-amd64 names today.
kernel() {
    if [ -n "${AVX512_VMLINUZ:-}" ]; then
        echo "$AVX512_VMLINUZ"
        return
    fi
    k="$OUT/kernel/vmlinuz"
    if [ ! -s "$k" ]; then
        pkg=$(apt-cache depends linux-image-cloud-amd64 2> /dev/null |
            awk '/Depends: linux-image-/ { print $2; exit }')
        [ -n "$pkg" ] || { say "no Debian cloud kernel package found (apt-cache)"; exit 2; }
        rm -rf "$OUT/kernel" && mkdir -p "$OUT/kernel/x"
        say "downloading $pkg (apt-get download, once)"
        (cd "$OUT/kernel" && apt-get download -q "$pkg" > /dev/null 2>&1) ||
            { say "apt-get download $pkg failed"; exit 2; }
        dpkg-deb -x "$OUT/kernel/$pkg"_*.deb "$OUT/kernel/x"
        cp "$OUT/kernel/x/boot/vmlinuz-"* "$k"
        rm -rf "$OUT/kernel/x" "$OUT/kernel/"*.deb
    fi
    echo "$k"
}
VMLINUZ=$(kernel)
[ -s "$VMLINUZ" ] || exit 2 # (kernel() said why)

R="$OUT/root"
rm -rf "$R" "$OUT/iso" "$OUT/serial.out"
mkdir -p "$R/bin" "$R/dev" "$R/proc" "$R/tmp" "$R/t" "$R/exp" "$OUT/iso/isolinux"
cc -O2 -static -o "$R/init" "$HERE/test/avx512/init.c"
cp "$(command -v busybox)" "$R/bin/busybox"
for a in sh cmp grep sort tr cat; do
    ln -s busybox "$R/bin/$a"
done
BINS="$B/bin/arrest-replay $B/test/test_aoa512"
[ "$MODE" = count ] && BINS="$B/bench/bench_host"
for b in $BINS; do
    cp "$b" "$R/bin/"
    ldd "$b" | grep -o '/[^ ]*' | while read -r l; do
        [ -e "$R$l" ] || { mkdir -p "$R$(dirname "$l")"; cp -L "$l" "$R$l"; }
    done
done
L="LD_LIBRARY_PATH=/lib/x86_64-linux-gnu:/usr/lib/x86_64-linux-gnu"
: > "$R/cmds"
if [ "$MODE" = check ]; then
    cp "$HERE"/traces/open-sparse.csv "$HERE"/traces/office-sparse.csv \
        "$HERE"/traces/open-track.csv "$HERE"/traces/open-calib.csv \
        "$HERE"/traces/office-calib.csv "$R/t/"
    # synthetic: 37 to 59 clusters a sweep, 95 of 200 bins heard (the sample path)
    "$B/bin/arrest-synth" --seed 29 --sweeps 120 --ge-p-gb 0.05 --ge-p-bg 1 --ge-loss-good 0.5 \
        --ge-loss-bad 0.9 -o "$R/t/heavy.csv" 2> /dev/null
    echo "$L /bin/test_aoa512" >> "$R/cmds"
    n=0
    while read -r args; do
        n=$((n + 1))
        # the expected output: this machine's, from the same directory and arguments
        # shellcheck disable=SC2086
        (cd "$R" && "$B/bin/arrest-replay" $args > "exp/$n.out" 2>&1; echo "rc=$?" >> "exp/$n.out")
        echo "cd / && $L /bin/arrest-replay $args > /tmp/$n.out 2>&1;" \
            "echo rc=\$? >> /tmp/$n.out; cmp /tmp/$n.out /exp/$n.out && echo SAME-$n" >> "$R/cmds"
    done << 'EOF'
--calib t/open-calib.csv --truth t/open-sparse.csv
--calib t/office-calib.csv t/office-sparse.csv
--calib t/office-calib.csv --paper t/office-sparse.csv
--calib t/open-calib.csv --method cluster t/open-sparse.csv
--calib t/open-calib.csv --truth t/open-track.csv
--calib t/open-calib.csv --paper --method basic t/open-track.csv
--eta 2 --pref -40 --truth t/heavy.csv
--eta 2 --pref -40 --method cluster t/heavy.csv
--eta 2 --pref -40 --paper t/heavy.csv
--eta 2 --pref -40 --method basic --refine t/heavy.csv
EOF
    NCASES=$n
else
    # the guest's clock: the TSC (one tick per instruction in Bochs) at the frequency the kernel
    # took
    echo "dmesg | grep -i -E 'tsc: (detected|refined)'" >> "$R/cmds"
    echo "$L /bin/bench_host 3" >> "$R/cmds"
fi

(cd "$R" && mknod -m 600 dev/console c 5 1 2> /dev/null || true)
(cd "$R" && find . | cpio -o -H newc 2> /dev/null | gzip -1 > "$OUT/iso/initrd.gz")
cp "$VMLINUZ" "$OUT/iso/vmlinuz"
cp "$ISOLINUX" "$LDLINUX" "$OUT/iso/isolinux/"
# clearcpuid=xsaves,xsavec: for the compacted XSAVE format Bochs 2.7 reports the standard one's
# size, and Linux then turns XSAVE (and with it AVX) off; the standard format is consistent.
cat > "$OUT/iso/isolinux/isolinux.cfg" << 'EOF'
DEFAULT l
PROMPT 0
TIMEOUT 1
LABEL l
  KERNEL /vmlinuz
  APPEND initrd=/initrd.gz console=ttyS0,115200 quiet loglevel=3 rdinit=/init tsc=reliable clearcpuid=xsaves,xsavec
EOF
genisoimage -quiet -o "$OUT/boot.iso" -b isolinux/isolinux.bin -c isolinux/boot.cat \
    -no-emul-boot -boot-load-size 4 -boot-info-table -J -R "$OUT/iso"
cat > "$OUT/bochsrc" << EOF
memory: guest=1024, host=1024
cpu: model=corei7_skylake_x, count=1, ips=$BX_IPS
romimage: file=/usr/share/bochs/BIOS-bochs-latest
vgaromimage: file=/usr/share/vgabios/vgabios.bin
ata0-master: type=cdrom, path=$OUT/boot.iso, status=inserted
boot: cdrom
com1: enabled=1, mode=file, dev=$OUT/serial.out
display_library: term
log: $OUT/bochs.log
panic: action=fatal
error: action=report
info: action=report
debug: action=ignore
clock: sync=none, time0=local
EOF
printf 'c\n' > "$OUT/debugger.rc"

say "booting the emulated machine ($MODE; serial log $OUT/serial.out)"
# Debian's Bochs has its debugger built in: "c" continues. Its text display wants a terminal
# (script gives it one); no network device is configured, and it runs in a private network
# namespace all the same.
t0=$(date +%s)
(cd "$OUT" && TERM=vt100 timeout -s KILL "$TIMEOUT" unshare -rn \
    script -qfc "bochs -q -f $OUT/bochsrc -rc $OUT/debugger.rc" /dev/null \
    > "$OUT/bochs.stdout" 2>&1 < /dev/null) || true
t1=$(date +%s)
say "the emulated machine ran $((t1 - t0)) s"
S="$OUT/serial.out"
grep -q '^== init: done' "$S" 2> /dev/null || {
    say "the emulated machine did not finish (see $S, $OUT/bochs.log)"
    exit 2
}
grep -q '^== init: cpu flags:.*avx512bw' "$S" || {
    say "the emulated processor shows no AVX-512BW to its kernel ($S)"
    exit 2
}
grep -v -E '^\[ *[0-9]+\.[0-9]+\]' "$S" | sed 's/^/  /' >&2 # (not the kernel's log)
fail=0
if [ "$(grep -c '^== exit: 0' "$S")" != "$(grep -c '^== exit:' "$S")" ]; then
    fail=1
fi
if [ "$MODE" = check ]; then
    grep -q "its AVX-512 kernel too" "$S" || {
        say "test_aoa512 did not run the library's native AVX-512 kernels"
        fail=1
    }
    same=$(grep -c '^SAME-' "$S" || true)
    say "arrest-replay: $same of $NCASES outputs the same bytes as this machine's"
    [ "$same" = "$NCASES" ] || fail=1
else
    # instructions per estimate from the rates in sweeps per emulated second
    mhz=$(sed -n 's/.*tsc: Refined TSC clocksource calibration: \([0-9.]*\) MHz.*/\1/p' "$S" |
        head -n 1)
    [ -n "$mhz" ] || mhz=$(sed -n 's/.*tsc: Detected \([0-9.]*\) MHz TSC.*/\1/p' "$S" | head -n 1)
    [ -n "$mhz" ] || mhz=$(sed -n 's/.*tsc: Detected \([0-9.]*\) MHz.*/\1/p' "$S" | head -n 1)
    [ -n "$mhz" ] || { say "no TSC frequency in the kernel's log ($S)"; exit 2; }
    say "the emulated kernel's clock: $mhz MHz (instructions per emulated second)"
    tr -d '\r' < "$S" | grep -E 'sweeps/s' | awk -v hz="$mhz" '
        /full 200-bin/ { w = "full" } /sparse/ { w = "sparse" }
        { for (i = 1; i < NF; i++) if ($(i + 1) == "sweeps/s" && $i + 0 > 0) {
              name = $0; sub(/^ +/, "", name); sub(/ +[0-9]+ sweeps\/s.*/, "", name)
              sub(/^(full 200-bin|sparse \(clusters < gaps\)): /, "", name)
              n = hz * 1e6 / $i
              if (name ~ /AVX2/) avx2[w] = n
              line[++k] = sprintf("%-7s %-16s %9.0f instructions an estimate", w, name, n)
              wk[k] = w; nk[k] = n
              break } }
        END { for (j = 1; j <= k; j++) {
                  r = avx2[wk[j]] > 0 ? sprintf("  (%.3f x the AVX2 path)", nk[j] / avx2[wk[j]]) : ""
                  printf "avx512-emulated: %s%s\n", line[j], r } }' >&2
fi
[ "$fail" = 0 ] && say "passed" || say "FAILED"
exit "$fail"
