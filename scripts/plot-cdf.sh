#!/bin/sh
# plot-cdf.sh: empirical CDFs of the absolute distance, angle and speed errors of one or more
# arrest-replay outputs (CSV with err_d_m, err_aoa_deg, err_v_l_mps), drawn with gnuplot, with the
# paper's yardsticks (1 m, 40 deg, 1 m/s) marked.
# Usage: scripts/plot-cdf.sh OUT.svg|OUT.png RUN.csv [RUN2.csv ...]
# Exit status: 0 plotted, 1 a file is unreadable or lacks the error columns, 2 usage error.
set -eu
if [ $# -lt 2 ] || [ "$1" = "-h" ] || [ "$1" = "--help" ]; then
    echo "Usage: $0 OUT.svg|OUT.png RUN.csv [RUN2.csv ...]"
    echo "Error CDFs of arrest-replay outputs (columns err_d_m, err_aoa_deg, err_v_l_mps)."
    [ $# -ge 1 ] && [ "$1" = "--help" -o "$1" = "-h" ] && exit 0
    exit 2
fi
out=$1; shift
tmp=$(mktemp -d /tmp/plot-cdf.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
case "$out" in
    *.png) term="pngcairo size 1200,400" ;;
    *) term="svg size 1200,400" ;;
esac
plots_d=""; plots_a=""; plots_v=""
i=0
for f in "$@"; do
    if [ ! -r "$f" ]; then echo "$0: $f: cannot read" >&2; exit 1; fi
    for col in err_d_m err_aoa_deg err_v_l_mps; do
        if ! head -1 "$f" | tr -d '\r' | tr ',' '\n' | grep -qx "$col"; then
            echo "$0: $f: no column $col (replay a trace with ground truth)" >&2
            exit 1
        fi
        awk -F, -v col="$col" 'NR == 1 { for (k = 1; k <= NF; k++) if ($k == col) c = k; next }
            $c != "" { v = $c < 0 ? -$c : $c; print v }' "$f" | sort -g > "$tmp/$i.$col"
        n=$(wc -l < "$tmp/$i.$col")
        awk -v n="$n" '{ print $1, NR / n }' "$tmp/$i.$col" > "$tmp/$i.$col.cdf"
    done
    name=$(basename "$f" .csv)
    plots_d="$plots_d${plots_d:+, }'$tmp/$i.err_d_m.cdf' using 1:2 with steps title '$name'"
    plots_a="$plots_a${plots_a:+, }'$tmp/$i.err_aoa_deg.cdf' using 1:2 with steps title '$name'"
    plots_v="$plots_v${plots_v:+, }'$tmp/$i.err_v_l_mps.cdf' using 1:2 with steps title '$name'"
    i=$((i + 1))
done
cat > "$tmp/cdf.gp" <<GP
set terminal $term
set output '$out'
set multiplot layout 1,3
set grid
set yrange [0:1]
set key bottom right
set ylabel 'CDF'
set title 'distance error'
set xlabel '|d^e - d| (m)'
set xrange [0:*]
plot $plots_d, '+' using (1):(\$0/99.0) every ::0::99 with lines dt 2 lc 'gray' title '1 m'
set title 'angle error'
set xlabel '|theta^e - theta| (deg)'
plot $plots_a, '+' using (40):(\$0/99.0) every ::0::99 with lines dt 2 lc 'gray' title '40 deg'
set title 'Leader speed error'
set xlabel '|v_L^e - v_L| (m/s)'
plot $plots_v, '+' using (1):(\$0/99.0) every ::0::99 with lines dt 2 lc 'gray' title '1 m/s'
unset multiplot
GP
gnuplot "$tmp/cdf.gp"
echo "plot-cdf: wrote $out" >&2
