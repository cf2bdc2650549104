#!/bin/sh
# base_tool.sh: the previous version of a tool, for the benchmarks that time it alternately with
# this tree's (bench_replay.sh, bench_emulate.py): the tool of git revision REV, built once from
# `git archive` into OUTDIR/base-REV (without middleware: the benchmarks do not publish).
# Prints the built tool's path on stdout, or nothing when there is no such revision here (not a
# git checkout, an unknown revision) or it does not build (its log: OUTDIR/base-REV.log); the
# reason goes to stderr. Exit status 0 either way: the benchmark runs without a baseline.
#
# Usage: bench/base_tool.sh OUTDIR REV TOOL   (TOOL: arrest-replay, arrest-emulate, ...)
set -eu
OUT=$1
REV=$2
TOOL=$3
PREFIX=${BENCH_PREFIX:-bench}
top=$(git rev-parse --show-toplevel 2>/dev/null || true)
if [ -z "$top" ] || ! git -C "$top" rev-parse --verify -q "$REV^{commit}" > /dev/null; then
    echo "$PREFIX: no git revision $REV here; no baseline" >&2
    exit 0
fi
dir=$OUT/base-$REV
if [ ! -x "$dir/build/bin/$TOOL" ]; then
    echo "$PREFIX: building the baseline $TOOL of $REV (log: $dir.log)" >&2
    if [ ! -d "$dir/src" ]; then
        rm -rf "$dir"
        mkdir -p "$dir"
        git -C "$top" archive "$REV" | tar -x -C "$dir"
    fi
    if ! make -C "$dir" O=build MIDDLEWARE=0 "build/bin/$TOOL" >> "$dir.log" 2>&1; then
        echo "$PREFIX: the baseline did not build (see $dir.log); no ratio" >&2
        exit 0
    fi
fi
echo "$dir/build/bin/$TOOL"
