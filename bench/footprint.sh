#!/bin/sh
# footprint.sh: flash, RAM, stack and heap footprint of libarrest on the Cortex-M3 (
# `make bench-footprint`). Measures, does not assert: prints each figure against its target and
# exits 0 unless something could not be measured (FP_STRICT=1: also exit 1 when a target is missed).
#
# Usage: bench/footprint.sh OUTDIR        (normally called by mk/bench.mk, which sets the variables)
#
#   CROSS_CC      cross compiler (arm-none-eabi-gcc); size, nm, objdump from the same prefix
#   FP_CFLAGS     the flags of `make cross` (mk/firmware.mk CROSS_CFLAGS: -Os, strict warnings)
#   FP_LDARCH     architecture flags for the link of the minimal application (CROSS_ARCH)
#   FP_SRCDIR     library sources (src)
#   FP_MODULES    every library module (ARREST_SRC_NAMES of arrest.mk)
#   FP_SEED       the estimator (CANE+CAST) modules; what they need is added by symbol closure
#   FP_FIRMWARE   the firmware modules, never part of the estimator figure
#   FP_HOST_LIB   host libarrest.a, also checked for heap symbols (optional)
#   FP_CROSS_OBJDIR  the objects of `make cross`: their disassembly must equal this script's
#                 (the added -fstack-usage -fcallgraph-info=su must not change the code; optional)
#   FP_TEXT_TARGET, FP_RAM_TARGET, FP_STACK_TARGET   bytes (16384, 2048, 1024)
#   FP_STACK_TARGET2  the second round's stack target, bytes (900): printed beside the first
#
# What is measured:
#   (a) text (+ data) of the estimator's objects at -Os, summed over the objects (the Berkeley
#       `size` text column, which includes .rodata); libm, libgcc (soft-float) and libc are not
#       counted. Also the whole library, and a minimal tracker application linked with
#       --gc-sections (only what it reaches), split into library / libm / libgcc / libc.
#   (b) sizeof(arrest_tracker_t) as the target compiler lays it out (symbol size of an object
#       of that type in a cross-compiled translation unit; nothing is run).
#   (c) worst-case stack of arrest_tracker_step(): every module is compiled with -fstack-usage
#       -fcallgraph-info=su (same code as `make cross`: these flags do not change code
#       generation); the .ci files give each function's frame (the .su figure: saved registers
#       + locals + outgoing arguments) and its call edges after inlining; the figure is the
#       maximum over call chains from arrest_tracker_step of the sum of the frames, printed with
#       that chain (any configuration: the fast AoA path handles both metrics itself, the
#       reference is not on the tracker's path). Once with libm/libgcc/libc calls as 0-byte
#       leaves, once with their frames and calls taken from the disassembly of the minimal
#       application (see below). Checked on the library's functions
#       in that image: disassembly frame = .su frame, and every call in the linked code is an
#       edge of the .ci graph. Recursion, dynamic frames or indirect calls: reported as no bound.
#   (d) no heap: no malloc/free/calloc/realloc (nor newlib's _malloc_r ... _sbrk) symbol,
#       defined or referenced, in the library objects.
set -eu
O=${1:?usage: footprint.sh OUTDIR}
CROSS_CC=${CROSS_CC:-arm-none-eabi-gcc}
case "$CROSS_CC" in
*gcc) CROSS_PREFIX=${CROSS_CC%gcc} ;;
*) CROSS_PREFIX=arm-none-eabi- ;;
esac
SIZE=${CROSS_PREFIX}size
NM=${CROSS_PREFIX}nm
OBJDUMP=${CROSS_PREFIX}objdump
FP_LDARCH=${FP_LDARCH:--mcpu=cortex-m3 -mthumb -mfloat-abi=soft}
FP_CFLAGS=${FP_CFLAGS:--std=c99 -pedantic -Wall -Wextra -Werror -Wconversion -Wshadow \
-Wdouble-promotion $FP_LDARCH -Os -g -ffunction-sections -fdata-sections -Iinclude -Ibuild/gen}
FP_SRCDIR=${FP_SRCDIR:-src}
FP_MODULES=${FP_MODULES:-types sweep pattern distance aoa speed lqg gains tracker frames rng hdlc \
link proto scan ranging move}
FP_SEED=${FP_SEED:-sweep pattern distance aoa speed lqg gains tracker}
FP_FIRMWARE=${FP_FIRMWARE:-hdlc link proto scan ranging move platform}
FP_HOST_LIB=${FP_HOST_LIB:-}
FP_TEXT_TARGET=${FP_TEXT_TARGET:-16384}
FP_RAM_TARGET=${FP_RAM_TARGET:-2048}
FP_STACK_TARGET=${FP_STACK_TARGET:-1024}
FP_STACK_TARGET2=${FP_STACK_TARGET2:-900}
FP_STRICT=${FP_STRICT:-0}
ROOT=arrest_tracker_step
HEAP_SYMS="malloc free calloc realloc _malloc_r _free_r _calloc_r _realloc_r _sbrk _sbrk_r \
memalign posix_memalign aligned_alloc"

for t in "$CROSS_CC" "$SIZE" "$NM" "$OBJDUMP"; do
    if ! command -v "$t" >/dev/null 2>&1; then
        echo "bench-footprint: $t not found (gcc-arm-none-eabi, binutils-arm-none-eabi;" \
             "scripts/install-deps.sh)" >&2
        exit 1
    fi
done
# verdict VALUE TARGET -> "met" / "NOT met" (called in $(...): misses are counted in a file)
verdict() {
    if [ "$1" -le "$2" ]; then echo "met"; else echo x >> "$O/missed"; echo "NOT met"; fi
}
kb() { awk -v b="$1" 'BEGIN { printf "%.1f KB", b / 1024 }'; }
wrap() { fold -s -w 96 | sed "2,\$s/^/${1:-            }/"; }

rm -rf "$O"
mkdir -p "$O/obj"
: > "$O/missed"
# a module's source and cross object: src/<layer>/<module>.c, <objdir>/<layer>/<module>.o
src_of() { for f in "$FP_SRCDIR"/*/"$1".c; do echo "$f"; return; done; }
cross_obj_of() { for f in "$FP_CROSS_OBJDIR"/*/"$1".o; do echo "$f"; return; done; }
# ---- compile every module as `make cross` does, plus stack usage and call graph
for m in $FP_MODULES; do
    # shellcheck disable=SC2086
    src=$(src_of "$m")
    $CROSS_CC $FP_CFLAGS -fstack-usage -fcallgraph-info=su -c "$src" \
        -o "$O/obj/$m.o" 2> "$O/obj/$m.err" || {
        echo "bench-footprint: compiling $src failed:" >&2
        cat "$O/obj/$m.err" >&2
        exit 1
    }
    # (a module without a function on this target, such as the x86 SIMD kernels, has an empty .su)
    if [ ! -s "$O/obj/$m.ci" ] || { [ ! -s "$O/obj/$m.su" ] &&
        nm --defined-only "$O/obj/$m.o" | grep -q ' [Tt] '; }; then
        echo "bench-footprint: $CROSS_CC made no $O/obj/$m.su or .ci (needs -fstack-usage and" \
             "-fcallgraph-info=su: gcc >= 10)" >&2
        exit 1
    fi
done

# the same code as `make cross`: compare the disassembly with its objects when given
same_code=""
if [ -n "${FP_CROSS_OBJDIR:-}" ]; then
    n_same=0 n_cmp=0 differ=""
    for m in $FP_MODULES; do
        co=$(cross_obj_of "$m")
        [ -f "$co" ] || continue
        n_cmp=$((n_cmp + 1))
        "$OBJDUMP" -d "$co" | tail -n +3 > "$O/cmp-a.txt"
        "$OBJDUMP" -d "$O/obj/$m.o" | tail -n +3 > "$O/cmp-b.txt"
        if cmp -s "$O/cmp-a.txt" "$O/cmp-b.txt"; then n_same=$((n_same + 1)); else differ="$differ $m"; fi
    done
    rm -f "$O/cmp-a.txt" "$O/cmp-b.txt"
    same_code="; code identical to \`make cross\` ($FP_CROSS_OBJDIR) for $n_same of $n_cmp objects${differ:+ (differ:$differ)}"
fi

# ---- (a) the estimator's modules: the seed plus, by symbol closure, what they reference
"$NM" --defined-only "$O"/obj/*.o | awk '
    /^$/ { next } /:$/ { f = $0; sub(/:$/, "", f); n = split(f, p, "/"); f = p[n]; sub(/\.o$/, "", f); next }
    NF == 3 && $2 ~ /[TDRBC]/ { print $3, f }' | sort -u > "$O/defs.txt"
set_has() { case " $1 " in *" $2 "*) return 0 ;; *) return 1 ;; esac; }
set=""
for m in $FP_SEED; do set="$set $m"; done
while :; do
    added=""
    for m in $set; do
        for s in $("$NM" -u "$O/obj/$m.o" | awk '$1 == "U" { print $2 }'); do
            d=$(awk -v s="$s" '$1 == s { print $2; exit }' "$O/defs.txt")
            if [ -n "$d" ] && ! set_has "$set $added" "$d"; then added="$added $d"; fi
        done
    done
    [ -z "$added" ] && break
    set="$set$added"
done
set=$(for m in $FP_MODULES; do set_has "$set" "$m" && printf '%s ' "$m"; done; echo)
pulled=""
for m in $set; do set_has "$FP_SEED" "$m" || pulled="$pulled $m"; done
fw_in=""
for m in $set; do set_has "$FP_FIRMWARE" "$m" && fw_in="$fw_in $m"; done
est_objs=$(for m in $set; do printf '%s ' "$O/obj/$m.o"; done)
all_objs=$(for m in $FP_MODULES; do printf '%s ' "$O/obj/$m.o"; done)
# shellcheck disable=SC2086
"$SIZE" -t $est_objs > "$O/size-estimator.txt"
# shellcheck disable=SC2086
"$SIZE" -t $all_objs > "$O/size-all.txt"
tot() { awk '/TOTALS/ { print $1, $2, $3 }' "$1"; }
set -- $(tot "$O/size-estimator.txt")
est_text=$1 est_data=$2 est_bss=$3
set -- $(tot "$O/size-all.txt")
all_text=$1 all_data=$2 all_bss=$3
echo "bench-footprint: $CROSS_CC $(${CROSS_CC} -dumpversion), $(echo "$FP_CFLAGS" | \
    grep -o -- '-O[0-9sz]' | head -1), $(echo "$FP_LDARCH" | tr -s ' '), arrest_real_t $(
    case " $FP_CFLAGS " in *" -DARREST_USE_DOUBLE "*) echo double ;; *) echo float ;; esac)$same_code" |
    wrap "    "
echo "(a) flash, library objects only (size text incl. .rodata; libm, libgcc soft-float and libc"
echo "    not counted):"
echo "    CANE+CAST estimator: $est_text bytes text ($(kb "$est_text")), data $est_data, bss" \
     "$est_bss -- target <= $FP_TEXT_TARGET: $(verdict $((est_text + est_data)) "$FP_TEXT_TARGET")"
echo "        modules: $set(seed: $FP_SEED; pulled in by symbols:${pulled:- none})" |
    fold -s -w 96 | sed '2,$s/^/            /'
if [ -n "$fw_in" ]; then
    echo "        WARNING: firmware modules reached from the estimator:$fw_in"
fi
awk '$NF ~ /\.o$/ && $1 ~ /^[0-9]+$/ { n = split($NF, p, "/"); f = p[n]; sub(/\.o$/, "", f);
         printf "%s %s, ", f, $1 } END { print "" }' "$O/size-estimator.txt" |
    sed 's/, $//' | fold -s -w 88 | sed 's/^/        /'
echo "    whole library ($(echo $FP_MODULES | wc -w) modules, with the firmware ones): $all_text" \
     "bytes text ($(kb "$all_text")), data $all_data, bss $all_bss"

# minimal tracker application (the README's loop), linked with --gc-sections: what it reaches
cat > "$O/app.c" <<'EOF'
/* footprint.sh: the smallest useful tracker application (README "Using the library"). */
#include "arrest/arrest.h"

arrest_pattern_t fp_pattern;
arrest_tracker_config_t fp_cfg;
arrest_tracker_t fp_trk;
arrest_sweep_t fp_sweep;
arrest_tracker_result_t fp_res;
volatile int16_t fp_rssi = -60;
volatile arrest_real_t fp_angle = 0;
volatile arrest_real_t fp_out;

void fp_entry(void);
void fp_entry(void)
{
    int k;
    (void)arrest_pattern_model(&fp_pattern);
    (void)arrest_tracker_config_default(&fp_cfg, ARREST_STRATEGY_PRAGMATIC);
    (void)arrest_tracker_init(&fp_trk, &fp_cfg, &fp_pattern);
    for (;;) {
        (void)arrest_sweep_init(&fp_sweep);
        for (k = 0; k < 200; k++) {
            (void)arrest_sweep_add(&fp_sweep, fp_angle, fp_rssi);
        }
        (void)arrest_tracker_step(&fp_trk, &fp_sweep, 0, 0, &fp_res);
        fp_out = fp_res.turn_deg;
    }
}
EOF
app_ok=1
# shellcheck disable=SC2086
if ! $CROSS_CC $FP_CFLAGS -c "$O/app.c" -o "$O/app.o" 2> "$O/app.err" ||
   ! $CROSS_CC $FP_LDARCH -nostartfiles --specs=nano.specs -Wl,--gc-sections -Wl,-e,fp_entry \
       -Wl,-Map="$O/app.map" "$O/app.o" $est_objs -lm -o "$O/app.elf" 2>> "$O/app.err"; then
    app_ok=0
    echo "    minimal tracker application: link failed ($O/app.err):"
    sed 's/^/        /' "$O/app.err" | head -10
fi
if [ $app_ok = 1 ]; then
    # input sections of the memory map (after the discarded list), by origin
    awk -v est="$set" '
        /^Linker script and memory map/ { on = 1; next }
        !on { next }
        /^ \.(text|rodata|data)/ || /^ \.(ARM\.exidx|ARM\.extab)/ {
            if (NF >= 4) { sz = $3; f = $4 } else { pend = 1; next }
            add(sz, f); next }
        pend && NF >= 3 && $1 ~ /^0x/ { add($2, $3); pend = 0; next }
        { pend = 0 }
        function add(sz, f,   k) {
            if (f ~ /libm\.a/) k = "libm"
            else if (f ~ /libgcc\.a/) k = "libgcc"
            else if (f ~ /lib(c|c_nano|g|g_nano)\.a/) k = "libc"
            else if (f ~ /app\.o$/) k = "app"
            else k = "lib"
            s[k] += strtonum_(sz)
        }
        function strtonum_(h,   i, c, v) {
            v = 0; h = tolower(h); sub(/^0x/, "", h)
            for (i = 1; i <= length(h); i++) { c = index("0123456789abcdef", substr(h, i, 1)) - 1
                v = v * 16 + c }
            return v
        }
        END { printf "%d %d %d %d %d\n", s["lib"], s["libm"], s["libgcc"], s["libc"], s["app"] }
    ' "$O/app.map" > "$O/app-split.txt"
    set -- $(cat "$O/app-split.txt")
    echo "    minimal tracker application (pattern_model, config_default, init, sweep_init/add," \
         "step;"
    echo "    --gc-sections, -lm): library $1 bytes ($(kb "$1")) of text+rodata+data;" \
         "not counted above:"
    echo "        libm $2, libgcc $3, libc $4 bytes (image text: $("$SIZE" "$O/app.elf" |
         awk 'NR == 2 { print $1 }'))"
fi

# ---- (b) RAM per tracker, as the target compiler lays the structs out
cat > "$O/sizes.c" <<'EOF'
/* footprint.sh: objects whose symbol sizes are the target's sizeof of each state struct. */
#include "arrest/arrest.h"
arrest_tracker_t fp_sizeof_arrest_tracker_t;
arrest_sweep_t fp_sizeof_arrest_sweep_t;
arrest_pattern_t fp_sizeof_arrest_pattern_t;
arrest_tracker_result_t fp_sizeof_arrest_tracker_result_t;
arrest_aoa_work_t fp_sizeof_arrest_aoa_work_t;
EOF
# shellcheck disable=SC2086
$CROSS_CC $FP_CFLAGS -fno-common -c "$O/sizes.c" -o "$O/sizes.o"
"$NM" -S "$O/sizes.o" | awk '
    function hex(h,   i, v) { v = 0; h = tolower(h)
        for (i = 1; i <= length(h); i++) v = v * 16 + index("0123456789abcdef", substr(h, i, 1)) - 1
        return v }
    $4 ~ /^fp_sizeof_/ { n = $4; sub(/^fp_sizeof_/, "", n); print n, hex($2) }' > "$O/sizes.txt"
trk=$(awk '$1 == "arrest_tracker_t" { print $2 }' "$O/sizes.txt")
if [ -z "$trk" ]; then
    echo "bench-footprint: could not read sizeof(arrest_tracker_t) from $O/sizes.o" >&2
    exit 1
fi
aw=$(awk '$1 == "arrest_aoa_work_t" { print $2 }' "$O/sizes.txt")
echo "(b) RAM per tracker: sizeof(arrest_tracker_t) = $trk bytes on the target" \
     "(of it arrest_aoa_work_t $aw) -- target <= $FP_RAM_TARGET: $(verdict "$trk" "$FP_RAM_TARGET")" | wrap "    "
echo "    caller-owned alongside: $(awk '$1 != "arrest_tracker_t" && $1 != "arrest_aoa_work_t" {
    printf "%s%s %d", (n++ ? ", " : ""), $1, $2 } END { print "" }' "$O/sizes.txt") bytes;" \
     "library data+bss: $all_data+$all_bss"

# ---- (c) worst-case stack of the step path
# One call graph, in lines "N id bytes qualifier label" (a function and its frame), "X id" (a
# function the library calls but does not define), "E from to" (a call):
#   - the library's functions and calls from the .ci files (-fcallgraph-info=su: the frame of
#     each function is its -fstack-usage figure; static functions are titled "file:name");
#   - libm/libgcc/libc functions ("@name") and their calls from the disassembly of the linked
#     minimal application: frame = every push/stmdb sp!/vpush (4 or 8 bytes per register), str/strd
#     [sp, #-N]! and sub sp, #N in the function summed (conservative: all paths' adjustments added), calls =
#     bl/blx/b/bCC to another function's start (tail branches counted as calls: conservative),
#     plus aliases and fall-through into the next function.
ci_files=$(for m in $set; do printf '%s ' "$O/obj/$m.ci"; done)
# shellcheck disable=SC2086
awk '
    function q(s, key,   i, r) { i = index(s, key "\""); if (!i) return ""
        r = substr(s, i + length(key) + 1); return substr(r, 1, index(r, "\"") - 1) }
    /^node:/ { t = q($0, "title: "); l = q($0, "label: ")
        if (match(l, /\\n[0-9]+ bytes \(/)) {
            b = substr(l, RSTART + 2); sub(/ bytes.*/, "", b)
            k = l; sub(/.*bytes \(/, "", k); sub(/\).*/, "", k); gsub(/ /, "_", k)
            nm = t; sub(/.*:/, "", nm)
            print "N", t, b + 0, k, nm
        } else print "X", t
        next }
    /^edge:/ { print "E", q($0, "sourcename: "), q($0, "targetname: ") }' $ci_files \
    > "$O/graph-lib.txt"
: > "$O/graph-ext.txt"
if [ $app_ok = 1 ]; then
    "$OBJDUMP" -d --no-show-raw-insn "$O/app.elf" > "$O/app.dis"
    "$NM" "$O/app.elf" | awk '$2 ~ /^[TtWw]$/ { print $1, $3 }' > "$O/app.syms"
    # objdump names each address once: other symbols at a function's address (libgcc's
    # __aeabi_fadd = __addsf3 ...) become 0-byte nodes calling it; a function whose last
    # instruction does not leave it (return, unconditional branch) falls through into the next.
    awk '
        function flush() { if (f != "") { print "N", "@" f, fr, (dyn ? "dynamic" : "static"), f
            if (ind) print "E", "@" f, "__indirect_call" } }
        FILENAME ~ /app\.syms$/ { sym[$1] = sym[$1] " " $2; next }
        /^[0-9a-f]+ <[^>]+>:$/ {
            g = $2; gsub(/[<>:]/, "", g)
            if (f != "" && !term) print "E", "@" f, "@" g
            flush(); f = g; fr = 0; dyn = 0; ind = 0; term = 0
            k = split(sym[$1], al, " ")
            for (i = 1; i <= k; i++) if (al[i] != f) { print "N", "@" al[i], 0, "static", al[i]
                print "E", "@" al[i], "@" f; print "A", al[i], f }
            next }
        f == "" { next }
        /^ *[0-9a-f]+:\t/ {
            n = split($0, a, "\t"); op = a[2]; args = (n >= 3) ? a[3] : ""
            if (op ~ /^(\.word|\.short|\.byte|nop)/) next
            term = (op ~ /^(b|b\.n|b\.w|bx)$/ || (op ~ /^(pop|ldmia|ldm)/ && args ~ /pc/) ||
                    (op ~ /^ldr/ && args ~ /^pc,/))
            if (op ~ /^push/ || (op ~ /^stmdb/ && args ~ /^sp!/) || op ~ /^vpush/) {
                r = args; sub(/^sp!, */, "", r); sub(/[ \t]*@.*/, "", r); gsub(/[{} ]/, "", r)
                k = split(r, rr, ","); w = (op ~ /^vpush/) ? 8 : 4
                for (i = 1; i <= k; i++) {
                    if (rr[i] ~ /-/) { split(rr[i], lh, "-"); gsub(/[^0-9]/, "", lh[1])
                        gsub(/[^0-9]/, "", lh[2]); fr += w * (lh[2] - lh[1] + 1) }
                    else fr += w } }
            if (args ~ /\[sp, #-[0-9]+\]!/) { # str/strd with pre-decrement of sp
                v = args; sub(/.*\[sp, #-/, "", v); sub(/\].*/, "", v); fr += v + 0 }
            if (op ~ /^sub/ && args ~ /^sp, /) {
                if (args ~ /#/) { v = args; sub(/.*#/, "", v); sub(/[ \t].*/, "", v); fr += v + 0 }
                else dyn = 1 }
            if (op ~ /^(bl|blx|b|b\.n|b\.w|b(eq|ne|cs|cc|hs|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le)(\.n|\.w)?)$/ &&
                match(args, /<[^>+]+>/)) {
                c = substr(args, RSTART + 1, RLENGTH - 2)
                if (c != f) print "E", "@" f, "@" c }
            if (op ~ /^blx?$/ && args ~ /^r[0-9]/) ind = 1 }
        END { flush() }' "$O/app.syms" "$O/app.dis" > "$O/graph-ext.txt"
fi
# stack_walk EXT CUT: deepest chain from ROOT; EXT=1 weights the external functions by the
# disassembly, EXT=0 counts them 0; CUT: "from>to ..." call edges left out.
# Prints "total|recursion|dynamic|indirect|missing|absent" (absent: external functions the .ci
# graph names but the linked code does not call, e.g. a libcall changed after expansion) and writes the chain to $O/chain-EXT.txt.
stack_walk() {
    awk -v root="$ROOT" -v ext="$1" -v cut="$2" -v chainf="$O/chain-$1.txt" \
        -v extf="$O/stack-ext.txt" '
        BEGIN { n = split(cut, cc, " "); for (i = 1; i <= n; i++) { split(cc[i], p, ">"); cutp[p[1], p[2]] = 1 } }
        FILENAME ~ /graph-lib/ && $1 == "N" { own[$2] = $3; qual[$2] = $4; name[$2] = $5; lib[$2] = 1; next }
        FILENAME ~ /graph-lib/ && $1 == "X" { xref[$2] = 1; next }
        FILENAME ~ /graph-ext/ && $1 == "N" { if (!($2 in own) || $3 > own[$2]) { own[$2] = $3
                qual[$2] = $4; name[$2] = $5 }; next }
        $1 == "E" { if (!(($2 SUBSEP $3) in seen) && !(($2 SUBSEP $3) in cutp)) { seen[$2, $3] = 1
                nout[$2]++; out[$2, nout[$2]] = $3 }; next }
        function node(c) { # a library call target: a library function, or an external one
            if (c in lib) return c
            if (c == "__indirect_call") return c
            if (ext) return "@" c
            return "" }
        function depth(x,   i, c, v, best, bc) {
            if (x in memo) return memo[x]
            if (x == "__indirect_call") { indirect = 1; memo[x] = 0; return 0 }
            if (onst[x]) { recursion = recursion " " x; return 0 }
            if (!(x in own)) { if (substr(x, 1, 1) == "@") absent = absent " " substr(x, 2)
                else missing = missing " " x
                memo[x] = 0; return 0 }
            if (qual[x] != "static") dynamic = dynamic " " x "(" qual[x] ")"
            onst[x] = 1; best = 0; bc = ""
            for (i = 1; i <= nout[x]; i++) {
                c = out[x, i]
                if (substr(x, 1, 1) != "@") {
                    if (!(c in lib) && c != "__indirect_call") reached[c] = 1
                    c = node(c)
                    if (c == "") continue }
                v = depth(c)
                if (v > best || bc == "") { best = v; bc = c } }
            onst[x] = 0; memo[x] = own[x] + best; nxt[x] = (best > 0 || bc != "") ? bc : ""
            return memo[x] }
        END {
            if (!(root in lib)) { print "0|no " root " in the call graph||0|"; exit }
            t = depth(root)
            for (x = root; x != ""; x = nxt[x]) printf "%s %d\n", name[x] != "" ? name[x] : x, own[x] > chainf
            for (e in reached) print e >> extf
            printf "%d|%s|%s|%d|%s|%s\n", t, recursion, dynamic, indirect, missing, absent }
    ' "$O/graph-lib.txt" "$O/graph-ext.txt"
}
chain_of() { awk '{ printf "%s%s %d", (NR > 1 ? " -> " : ""), $1, $2 } END { print "" }' "$1"; }
: > "$O/stack-ext.txt"
stack_line() { # stack_line TITLE CUT
    IFS='|' read -r t0 rec0 dyn0 ind0 mis0 abs0 <<EOT
$(stack_walk 0 "$2")
EOT
    c0=$(chain_of "$O/chain-0.txt")
    echo "    $1:"
    echo "        library frames only (calls into libm/libgcc/libc = 0): $t0 bytes --" \
         "target <= $FP_STACK_TARGET: $(verdict "$t0" "$FP_STACK_TARGET")"
    echo "            second-round target <= $FP_STACK_TARGET2: $(verdict "$t0" "$FP_STACK_TARGET2")"
    echo "            chain: $c0" | wrap
    if [ $app_ok = 1 ]; then
        IFS='|' read -r t1 rec1 dyn1 ind1 mis1 abs1 <<EOT
$(stack_walk 1 "$2")
EOT
        c1=$(chain_of "$O/chain-1.txt")
        echo "        with libm/libgcc/libc frames (objdump): $t1 bytes -- target <=" \
             "$FP_STACK_TARGET: $(verdict "$t1" "$FP_STACK_TARGET")"
        echo "            second-round target <= $FP_STACK_TARGET2: $(verdict "$t1" "$FP_STACK_TARGET2")"
        echo "            chain: $c1" | wrap
        if [ -n "$abs1" ]; then
            echo "            (named by the .ci graph, not called by the linked code, counted 0:$abs1)" |
                wrap
        fi
    else
        rec1="" dyn1="" ind1=0 mis1=""
    fi
    if [ -n "$rec0$rec1" ] || [ -n "$dyn0$dyn1" ] || [ "$ind0$ind1" != 00 ] || [ -n "$mis0$mis1" ]; then
        echo "        WARNING: not a bound:${rec0:+ recursion at$rec0}${rec1:+ recursion at$rec1}" \
             "${dyn0:+ dynamic frames$dyn0}${dyn1:+ dynamic frames$dyn1}$( [ "$ind0$ind1" != 00 ] &&
             echo ' indirect calls')${mis0:+ no frame for$mis0}${mis1:+ no frame for$mis1}" | wrap
        echo x >> "$O/missed"
    fi
}
echo "(c) worst-case stack of $ROOT: -fstack-usage frames summed along the deepest chain"
echo "    of the -fcallgraph-info=su call graph (the .ci files: calls after inlining)"
stack_line "any configuration" ""
echo "    libm/libgcc/libc functions reached (frames from the disassembly): $(sort -u \
    "$O/stack-ext.txt" | tr '\n' ' ')" | wrap
if [ $app_ok = 1 ]; then
    # cross-checks on the library's own functions in the image: the disassembly's frame against
    # the .su frame, and every call of the linked code against the .ci edges
    awk 'FILENAME ~ /graph-ext/ && FNR == NR { if ($1 == "A") canon[$2] = $3; next }
         FILENAME ~ /graph-lib/ && $1 == "N" { if ($5 in su) dup[$5] = 1; su[$5] = $3; nm[$2] = $5; next }
         FILENAME ~ /graph-lib/ && $1 == "E" { d = ($3 in nm) ? nm[$3] : $3
             if (d in canon) d = canon[d]
             if ($2 in nm) ci[nm[$2], d] = 1; next }
         FILENAME ~ /graph-ext/ && $1 == "N" { f = $5; if ((f in su) && !(f in dup)) {
             n++; if ($3 == su[f]) ok++; else bad = bad " " f "(" $3 "/" su[f] ")" }; next }
         FILENAME ~ /graph-ext/ && $1 == "E" { f = substr($2, 2); c = substr($3, 2)
             if ((f in su) && !(f in dup) && !((f SUBSEP c) in seen)) { seen[f, c] = 1; ne++
                 if ((f SUBSEP c) in ci) eok++; else ebad = ebad " " f "->" c } }
         END { printf "    checks: the disassembly frame equals the .su frame for %d of %d library" \
                   " functions in the image%s; %d of %d calls of the linked library code are edges" \
                   " of the .ci graph%s\n", ok, n, bad ? " (differ:" bad ")" : "", eok, ne,
                   ebad ? " (not:" ebad ")" : "" }' \
        "$O/graph-ext.txt" "$O/graph-lib.txt" "$O/graph-ext.txt" | wrap
fi

# ---- (d) no heap
heap=""
for o in $all_objs ${FP_HOST_LIB:+$FP_HOST_LIB}; do
    case "$o" in
    *.a) syms=$(nm "$o" 2>/dev/null | awk 'NF >= 2 { print $NF }') ;;
    *) syms=$("$NM" "$o" | awk 'NF >= 2 { print $NF }') ;;
    esac
    for s in $HEAP_SYMS; do
        if printf '%s\n' "$syms" | grep -qxF "$s"; then heap="$heap $(basename "$o"):$s"; fi
    done
done
if [ -z "$heap" ]; then
    echo "(d) heap: none -- no malloc/free/calloc/realloc (nor _malloc_r, _sbrk, ...) symbol in" \
         "the $(echo $FP_MODULES | wc -w) cross objects${FP_HOST_LIB:+ nor in $FP_HOST_LIB}: met" | wrap "    "
else
    echo x >> "$O/missed"
    echo "(d) heap: NOT met, referenced:$heap"
fi
echo "bench-footprint: details in $O (size-*.txt, obj/*.su, obj/*.ci, app.map, app.dis," \
     "graph-*.txt, chain-*.txt)"
missed=$(wc -l < "$O/missed")
if [ "$FP_STRICT" = 1 ] && [ "$missed" -gt 0 ]; then
    echo "bench-footprint: $missed target(s) not met" >&2
    exit 1
fi
exit 0
