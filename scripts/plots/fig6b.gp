# Fig. 6(b): average distance vs v_F^max at v_L^max = 1 m/s.
load "scripts/plots/common.gp"
W = 800; H = 480
load "scripts/plots/term.gp"
set title "Mean distance vs v_F^{max} (v_L^{max} = 1 m/s; solid: snapshot scan, dashed: concurrent)"
set xlabel "v_F^{max} (m/s)"
set ylabel "mean distance (m)"
set yrange [0:*]
set arrow from 1.6, graph 0 to 1.6, graph 1 nohead lc rgb "#777777" dt 3
set arrow from 3.0, graph 0 to 3.0, graph 1 nohead lc rgb "#777777" dt 3
s = dir."/fig6b-snap.csv"
c = dir."/fig6b-conc.csv"
plot rows(s, "pragmatic") using 6:18 with linespoints ls 1 title "Pragmatic", \
     rows(s, "optimistic") using 6:18 with linespoints ls 2 title "Optimistic", \
     rows(s, "baseline") using 6:18 with linespoints ls 3 title "Baseline", \
     rows(c, "pragmatic") using 6:18 with linespoints ls 11 title "Pragmatic, concurrent", \
     rows(c, "optimistic") using 6:18 with linespoints ls 12 title "Optimistic, concurrent", \
     rows(c, "baseline") using 6:18 with linespoints ls 13 title "Baseline, concurrent"
