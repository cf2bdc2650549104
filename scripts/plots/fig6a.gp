# Fig. 6(a): average Leader-TrackBot distance vs v_L^max at v_F^max = 1.8 v_L^max.
# gnuplot -e "dir='build/reproduce'; out='docs/figures/fig6a-distance-vs-vl.svg'" fig6a.gp
load "scripts/plots/common.gp"
W = 800; H = 480
load "scripts/plots/term.gp"
set title "Mean distance vs v_L^{max} (v_F^{max} = 1.8 v_L^{max}; solid: snapshot scan, dashed: concurrent)"
set xlabel "v_L^{max} (m/s)"
set ylabel "mean distance (m)"
set yrange [0:*]
s = dir."/fig6a-snap.csv"
c = dir."/fig6a-conc.csv"
plot rows(s, "pragmatic") using 5:18 with linespoints ls 1 title "Pragmatic", \
     rows(s, "optimistic") using 5:18 with linespoints ls 2 title "Optimistic", \
     rows(s, "baseline") using 5:18 with linespoints ls 3 title "Baseline", \
     rows(c, "pragmatic") using 5:18 with linespoints ls 11 title "Pragmatic, concurrent", \
     rows(c, "optimistic") using 5:18 with linespoints ls 12 title "Optimistic, concurrent", \
     rows(c, "baseline") using 5:18 with linespoints ls 13 title "Baseline, concurrent"
