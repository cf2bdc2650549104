# Shared settings of the reproduction figures (scripts/reproduce.sh). Summary CSV columns of
# arrest-emulate --format csv: 1 strategy, 5 vl_max_mps, 6 vf_max_mps, 7 vf_ratio,
# 10 ctrl_dist_err_m, 11 ctrl_angle_err_deg, 17 p_within_dth, 18 d_mean_m.
set datafile separator ","
set key top left box opaque
set grid
set style line 1 lc rgb "#1f77b4" lw 2 pt 7 ps 0.6
set style line 2 lc rgb "#d62728" lw 2 pt 5 ps 0.6
set style line 3 lc rgb "#2ca02c" lw 2 pt 9 ps 0.6
set style line 11 lc rgb "#1f77b4" lw 1.5 dt 2 pt 6 ps 0.6
set style line 12 lc rgb "#d62728" lw 1.5 dt 2 pt 4 ps 0.6
set style line 13 lc rgb "#2ca02c" lw 1.5 dt 2 pt 8 ps 0.6
# only the rows of one strategy (a filter, so that lines join its points)
rows(file, s) = sprintf("< grep '^%s,' '%s'", s, file)
