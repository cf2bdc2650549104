# Fig. 7: CDFs of the absolute distance, angle and speed estimation errors (Pragmatic, pooled over
# v_L^max = 0.5 ... 3 m/s at v_F^max = 1.8 v_L^max). --cdf columns: 1 strategy, 6 percent,
# 8 abs_err_d_m, 9 abs_err_aoa_deg, 10 abs_err_v_l_mps. Crosses: the paper's statements.
load "scripts/plots/common.gp"
W = 1200; H = 420
load "scripts/plots/term.gp"
set multiplot layout 1,3 title "Estimation errors, Pragmatic, v_L^{max} <= 3 m/s, v_F^{max} = 1.8 v_L^{max} (x: the paper's figures)"
set ylabel "CDF"
set yrange [0:1.02]
set key bottom right
s = dir."/err-snap-cdf.csv"
c = dir."/err-conc-cdf.csv"
m = dir."/err-model-cdf.csv"
set title "|distance error|"
set xlabel "m"
set xrange [0:2.5]
plot rows(s, "pragmatic") using 8:($6/100) with lines ls 1 title "snapshot", \
     rows(c, "pragmatic") using 8:($6/100) with lines ls 2 title "concurrent", \
     rows(m, "pragmatic") using 8:($6/100) with lines ls 3 title "channel model", \
     "-" using 1:2 with points pt 2 ps 2 lc rgb "black" title "paper"
1,0.9
1.5,1.0
e
set title "|angle error|"
set xlabel "degrees"
set xrange [0:180]
plot rows(s, "pragmatic") using 9:($6/100) with lines ls 1 title "snapshot", \
     rows(c, "pragmatic") using 9:($6/100) with lines ls 2 title "concurrent", \
     rows(m, "pragmatic") using 9:($6/100) with lines ls 3 title "channel model", \
     "-" using 1:2 with points pt 2 ps 2 lc rgb "black" title "paper"
40,0.8
e
set title "|speed error| (v_L^e)"
set xlabel "m/s"
set xrange [0:4]
plot rows(s, "pragmatic") using 10:($6/100) with lines ls 1 title "snapshot", \
     rows(c, "pragmatic") using 10:($6/100) with lines ls 2 title "concurrent", \
     rows(m, "pragmatic") using 10:($6/100) with lines ls 3 title "channel model", \
     "-" using 1:2 with points pt 2 ps 2 lc rgb "black" title "paper"
1,0.9
e
unset multiplot
