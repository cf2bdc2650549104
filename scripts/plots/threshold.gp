# The failure threshold (Section VII-B): mean distance vs v_F^max / v_L^max for v_L^max = 1, 2, 3.
load "scripts/plots/common.gp"
W = 1200; H = 480
load "scripts/plots/term.gp"
set multiplot layout 1,2 title "Mean distance vs v_F^{max}/v_L^{max} (solid: Pragmatic, dashed: Optimistic, dotted: Baseline)"
set xlabel "v_F^{max} / v_L^{max}"
set ylabel "mean distance (m)"
set yrange [0:*]
set arrow 1 from 1.6, graph 0 to 1.6, graph 1 nohead lc rgb "#777777" dt 3
set style line 21 lc rgb "#1f77b4" lw 2 pt 7 ps 0.5
set style line 22 lc rgb "#ff7f0e" lw 2 pt 7 ps 0.5
set style line 23 lc rgb "#9467bd" lw 2 pt 7 ps 0.5
do for [m in "snap conc"] {
    set title (m eq "snap" ? "snapshot scan" : "concurrent scan")
    a = dir."/fig6b-".m.".csv"
    b = dir."/thr2-".m.".csv"
    c = dir."/thr3-".m.".csv"
    plot rows(a, "pragmatic") using 7:18 with linespoints ls 21 title "v_L^{max} 1", \
         rows(b, "pragmatic") using 7:18 with linespoints ls 22 title "v_L^{max} 2", \
         rows(c, "pragmatic") using 7:18 with linespoints ls 23 title "v_L^{max} 3", \
         rows(a, "optimistic") using 7:18 with lines ls 21 dt 2 notitle, \
         rows(b, "optimistic") using 7:18 with lines ls 22 dt 2 notitle, \
         rows(c, "optimistic") using 7:18 with lines ls 23 dt 2 notitle, \
         rows(a, "baseline") using 7:18 with lines ls 21 dt 3 notitle, \
         rows(b, "baseline") using 7:18 with lines ls 22 dt 3 notitle, \
         rows(c, "baseline") using 7:18 with lines ls 23 dt 3 notitle
}
unset multiplot
