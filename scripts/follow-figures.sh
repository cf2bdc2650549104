#!/bin/sh
# follow-figures.sh: the figures of docs/reproduction.md, "Following behaviour" (synthetic data:
# arrest-emulate's Section VII-A interpolation of the shipped open-space calibration trace).
#   1. distance and turn around the Leader's stops, Pragmatic, paper's tracker vs the default one
#      (--leader stopgo, seed 1, the first 150 periods of run 0);
#   2. empirical CDFs over 20 runs x 500 periods (--leader stopgo): |d - d*| while the Leader moves,
#      |turn| while it stands still, for both trackers.
# Usage: scripts/follow-figures.sh [EMU] [OUTDIR]   (defaults build/bin/arrest-emulate, docs/figures)
set -eu
EMU=${1:-build/bin/arrest-emulate}
FIG=${2:-docs/figures}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/follow-fig.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
for m in paper follow; do
    flag=; [ "$m" = paper ] && flag=--paper
    "$EMU" -s pragmatic $flag --leader stopgo --runs 20 --periods 500 --seed 1 \
        --steps "$tmp/$m.csv" > /dev/null
    # period, true distance, |turn|, Leader speed, stand-off (columns by header name)
    awk -F, -v m="$m" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
        { d = $c["true_d_m"]; t = $c["turn_deg"]; t = t < 0 ? -t : t; s = $c["leader_speed_mps"]
          if ($c["run"] == 0 && $c["period"] < 150) print $c["period"], d, t, (s == 0) > "'"$tmp"'/" m ".trace"
          ds = (m == "paper") ? d : d - 1; ds = ds < 0 ? -ds : ds
          if (s > 0) print ds > "'"$tmp"'/" m ".moving"; else print t > "'"$tmp"'/" m ".stopped" }' \
        "$tmp/$m.csv"
    for k in moving stopped; do
        # nearest-rank quantiles 0, 0.5, ..., 100 %
        sort -g "$tmp/$m.$k" | awk '{ v[NR] = $1 } END { for (q = 0; q <= 200; q++) {
            k = int(q / 200 * NR + 0.999999); k = k < 1 ? 1 : k; print v[k], q / 200 } }' \
            > "$tmp/$m.$k.cdf"
    done
done
mkdir -p "$FIG"
gnuplot <<GP
set terminal svg size 900,560 font "sans,12"
set output "$FIG/follow-stop-trace.svg"
set multiplot layout 2,1 title "Pragmatic, Leader stop-and-go (seed 1, run 0; synthetic)"
set ylabel "true distance (m)"
set key top right
set style fill transparent solid 0.15 noborder
plot "$tmp/paper.trace" using 1:(\$4 * 4) with boxes lc rgb "grey" title "Leader stopped", \
     "$tmp/paper.trace" using 1:2 with lines lw 1.5 title "paper's tracker", \
     "$tmp/follow.trace" using 1:2 with lines lw 1.5 title "following behaviour (d* = 1 m)"
set ylabel "|turn| (deg)"
set xlabel "period"
plot "$tmp/paper.trace" using 1:(\$4 * 180) with boxes lc rgb "grey" title "Leader stopped", \
     "$tmp/paper.trace" using 1:3 with impulses lw 1.5 title "paper's tracker", \
     "$tmp/follow.trace" using 1:3 with impulses lw 1.5 title "following behaviour"
unset multiplot
set output "$FIG/follow-cdfs.svg"
set multiplot layout 1,2 title "Pragmatic, Leader stop-and-go, 20 runs x 500 periods (synthetic)"
set xlabel "|d - d*| while the Leader moves (m)"
set ylabel "fraction of periods"
set key bottom right
set yrange [0:1]
plot "$tmp/paper.moving.cdf" with lines lw 1.5 title "paper's tracker (d* = 0)", \
     "$tmp/follow.moving.cdf" with lines lw 1.5 title "following (d* = 1 m)"
set xlabel "|turn| while the Leader stands still (deg)"
set xrange [0:180]
plot "$tmp/paper.stopped.cdf" with lines lw 1.5 title "paper's tracker", \
     "$tmp/follow.stopped.cdf" with lines lw 1.5 title "following"
unset multiplot
GP
echo "follow-figures: wrote $FIG/follow-stop-trace.svg $FIG/follow-cdfs.svg"
