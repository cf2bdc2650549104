#!/bin/sh
# machine.sh: the machine line of every benchmark, and the CPU time the hypervisor took.
#   bench/machine.sh            the line: kernel, processor, cores, load, and "steal" over one
#                               second: the share of the machine's CPU time that /proc/stat counts
#                               as stolen (a virtual machine waiting for its host), 0 on bare metal
#   bench/machine.sh run CMD... runs CMD and then prints the steal over CMD's run; CMD's exit status
# A shared or oversubscribed host slows every figure by about its steal share and more (the
# caches are shared too); ratios measured in the same run are what stays comparable.
set -u
cpu() { awk '/^cpu / { t = 0; for (i = 2; i <= NF; i++) t += $i; print t, $9 }' /proc/stat 2>/dev/null; }
share() {
    # $1 $2: total and steal before, $3 $4: after
    awk -v t0="$1" -v s0="$2" -v t1="$3" -v s1="$4" \
        'BEGIN { d = t1 - t0; if (d > 0) printf "%.1f %%", 100 * (s1 - s0) / d; else printf "-" }'
}
if [ "${1:-}" = run ]; then
    shift
    b=$(cpu)
    "$@"
    rc=$?
    a=$(cpu)
    if [ -n "$b" ] && [ -n "$a" ]; then
        # shellcheck disable=SC2086
        echo "== steal during the run: $(share $b $a) of the machine's CPU time (/proc/stat)"
    fi
    exit $rc
fi
b=$(cpu)
sleep 1
a=$(cpu)
steal="-"
if [ -n "$b" ] && [ -n "$a" ]; then
    # shellcheck disable=SC2086
    steal=$(share $b $a)
fi
echo "== machine: $(uname -srm); $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg); steal $steal (1 s)"
