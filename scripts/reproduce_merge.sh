#!/bin/sh
# reproduce_merge.sh OUT RUNS PERIODS DIR...: the --merge step of scripts/reproduce.sh. Checks that
# the shard directories are the N shards 1..N of one study list (OUT/jobs.all) run with the same
# RUNS and PERIODS, each once, then copies their results into OUT and checks that every study's
# result is there. Exit 2 (with the reason on stderr) when they do not fit.
set -eu
out=$1
runs=$2
periods=$3
shift 3
sum=$(cksum < "$out/jobs.all" | cut -d' ' -f1)
n=""
seen=" "
for d in "$@"; do
    if [ ! -f "$d/shard" ]; then
        echo "reproduce: $d/shard:1: not a finished shard (no shard file)" >&2
        exit 2
    fi
    read -r i sn r p s < "$d/shard"
    if [ "$r" != "$runs" ] || [ "$p" != "$periods" ]; then
        echo "reproduce: $d/shard:1: $r runs x $p periods, this merge $runs x $periods" >&2
        exit 2
    fi
    if [ "$s" != "$sum" ]; then
        echo "reproduce: $d/shard:1: another study list (checksum $s, here $sum)" >&2
        exit 2
    fi
    if [ -n "$n" ] && [ "$sn" != "$n" ]; then
        echo "reproduce: $d/shard:1: shard of $sn, the others of $n" >&2
        exit 2
    fi
    n=$sn
    case "$seen" in
        *" $i "*)
            echo "reproduce: $d/shard:1: shard $i given twice" >&2
            exit 2
            ;;
    esac
    seen="$seen$i "
    for f in "$d"/*.csv; do
        if [ -e "$f" ]; then
            cp "$f" "$out/"
        fi
    done
done
if [ "$#" != "$n" ]; then
    echo "reproduce: $# shard directories for $n shards" >&2
    exit 2
fi
while read -r name args; do
    if [ ! -f "$out/$name.csv" ]; then
        echo "reproduce: $out/jobs.all: study $name missing from the shards" >&2
        exit 2
    fi
done < "$out/jobs.all"
echo "reproduce: merged $n shards into $out" >&2
