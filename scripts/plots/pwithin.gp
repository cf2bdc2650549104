# P(d <= 5 m) vs v_L^max at v_F^max = 1.8 v_L^max (Section VII-C, summary table rows 2-3).
load "scripts/plots/common.gp"
W = 800; H = 480
load "scripts/plots/term.gp"
set title "P(d <= 5 m) vs v_L^{max} (v_F^{max} = 1.8 v_L^{max}; solid: snapshot, dashed: concurrent)"
set xlabel "v_L^{max} (m/s)"
set ylabel "P(d <= 5 m)"
set key bottom left
set yrange [*:1.01]
set arrow from 3.0, graph 0 to 3.0, graph 1 nohead lc rgb "#777777" dt 3
set arrow from graph 0, first 0.99 to graph 1, first 0.99 nohead lc rgb "#777777" dt 3
s = dir."/fig6a-snap.csv"
c = dir."/fig6a-conc.csv"
plot rows(s, "pragmatic") using 5:17 with linespoints ls 1 title "Pragmatic", \
     rows(s, "optimistic") using 5:17 with linespoints ls 2 title "Optimistic", \
     rows(s, "baseline") using 5:17 with linespoints ls 3 title "Baseline", \
     rows(c, "pragmatic") using 5:17 with linespoints ls 11 title "Pragmatic, concurrent", \
     rows(c, "optimistic") using 5:17 with linespoints ls 12 title "Optimistic, concurrent", \
     rows(c, "baseline") using 5:17 with linespoints ls 13 title "Baseline, concurrent"
