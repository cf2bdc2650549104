# Section X-B: mean distance vs controlled distance error (angle error 0) and vs controlled
# mean absolute angle error (distance error 0), v_L^max = 1 m/s, v_F^max = 1.8 m/s.
load "scripts/plots/common.gp"
W = 1200; H = 460
load "scripts/plots/term.gp"
set multiplot layout 1,2 title "Controlled estimation errors (Section X-B), v_L^{max} = 1 m/s, v_F^{max} = 1.8 m/s"
set ylabel "mean distance (m)"
set yrange [0:*]
d = dir."/ctrl-dist.csv"
a = dir."/ctrl-angle.csv"
set title "mean distance error d - d^m (angle error 0)"
set xlabel "m (> 0: distance under-estimated)"
plot rows(d, "pragmatic") using 10:18 with linespoints ls 1 title "Pragmatic", \
     rows(d, "optimistic") using 10:18 with linespoints ls 2 title "Optimistic", \
     rows(d, "baseline") using 10:18 with linespoints ls 3 title "Baseline"
set title "mean absolute angle error (distance error 0)"
set xlabel "degrees"
plot rows(a, "pragmatic") using 11:18 with linespoints ls 1 title "Pragmatic", \
     rows(a, "optimistic") using 11:18 with linespoints ls 2 title "Optimistic", \
     rows(a, "baseline") using 11:18 with linespoints ls 3 title "Baseline"
unset multiplot
