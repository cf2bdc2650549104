#!/bin/sh
# test_reproduce_shard.sh EMU SCRATCH: scripts/reproduce.sh split into 4 shards and merged writes
# the same report and figures, byte for byte, as one unsharded run (a small run: 2 runs x 12
# periods);
# shards that do not fit and bad usage exit 2.
set -eu
EMU=$1
S=$2
rm -rf "$S"
mkdir -p "$S"
export EMU RUNS=2 PERIODS=12 JOBS=2
fails=0
check() { # check WHAT CONDITION...
    what=$1
    shift
    if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fails=$((fails + 1)); fi
}
OUT=$S/whole DOC=$S/whole.md FIG=$S/fig-whole sh scripts/reproduce.sh 2> "$S/whole.log"
for i in 1 2 3 4; do
    OUT=$S/shard-$i DOC=$S/never.md FIG=$S/never sh scripts/reproduce.sh --shard $i/4 \
        2> "$S/shard-$i.log"
done
check "the unsharded run wrote its report and figures" \
    test -s "$S/whole.md" -a -s "$S/fig-whole/error-cdfs.svg"
check "a shard writes no report" test ! -e "$S/never.md"
OUT=$S/merged DOC=$S/merged.md FIG=$S/fig-merged sh scripts/reproduce.sh --merge \
    "$S/shard-1" "$S/shard-2" "$S/shard-3" "$S/shard-4" 2> "$S/merge.log"
check "4 shards merged: the same docs/reproduction.md" cmp "$S/whole.md" "$S/merged.md"
check "4 shards merged: the same figures" diff -r "$S/fig-whole" "$S/fig-merged"
code() { # code EXPECTED CMD...: the exit status is EXPECTED
    want=$1
    shift
    set +e
    OUT=$S/bad DOC=$S/bad.md FIG=$S/fig-bad "$@" > /dev/null 2> "$S/bad.log"
    got=$?
    set -e
    [ "$got" = "$want" ] && [ -s "$S/bad.log" ] && [ ! -e "$S/bad.md" ]
}
check "a missing shard: exit 2" code 2 sh scripts/reproduce.sh --merge "$S/shard-1" "$S/shard-2" \
    "$S/shard-3"
check "a shard given twice: exit 2" code 2 sh scripts/reproduce.sh --merge "$S/shard-1" \
    "$S/shard-1" "$S/shard-3" "$S/shard-4"
check "another run size: exit 2" code 2 env RUNS=3 sh scripts/reproduce.sh --merge "$S/shard-1" \
    "$S/shard-2" "$S/shard-3" "$S/shard-4"
check "--shard 5/4: exit 2" code 2 sh scripts/reproduce.sh --shard 5/4
check "--shard x: exit 2" code 2 sh scripts/reproduce.sh --shard x
check "--merge of a directory without results: exit 2" code 2 sh scripts/reproduce.sh --merge "$S"
if [ "$fails" -ne 0 ]; then
    echo "test_reproduce_shard: $fails FAILED"
    exit 1
fi
echo "test_reproduce_shard: all passed"
