#!/bin/sh
# target_profile.sh CASE OUTDIR: instructions by function of one default Blended period of
# bench-target's case CASE (0-based), from QEMU's instruction trace (-singlestep: one line per
# executed instruction; deterministic). Environment: CROSS_CC, CROSS_FLAGS (the image's compile
# and link flags), QEMU, QEMU_FLAGS, NM, PYTHON.
set -eu
case_no=$1
out=$2
mkdir -p "$out"
elf=$out/profile-$case_no.elf
log=$out/profile-$case_no.log
# shellcheck disable=SC2086 # the flags are a list
$CROSS_CC -DBENCH_PROFILE="$case_no" $CROSS_FLAGS -o "$elf"
$NM -n --defined-only "$elf" > "$out/profile-$case_no.syms"
# shellcheck disable=SC2086
timeout 300 $QEMU $QEMU_FLAGS -singlestep -d exec,nochain -D "$log" -kernel "$elf"
$PYTHON "$(dirname "$0")/target_profile.py" "$out/profile-$case_no.syms" "$log"
rm -f "$log"
