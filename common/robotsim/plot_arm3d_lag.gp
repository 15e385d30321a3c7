# Closed loop in 3-D with the estimate's lag (issue 12; docs/admittance.md §5):
#   gnuplot -e "dir='<csv dir>'; out='<png>'" common/robotsim/plot_arm3d_lag.gp
# with the CSVs written by robotsim_test's Arm3dLag* test under TONUS_FIGURE_DIR=<csv dir>.
# CSV columns (robotsim::WriteScenarioCsv): 1 t, 2-4 x y z, 5-7 vx vy vz, 8-10 fx fy fz,
# 11-13 x_ref.., 14 k_h_max, 15 d_d_max, 16 d_d_min, 17 m_d_max, 18 mode, 19 delay_margin_s.
if (!exists("dir")) dir = "build/arm3d_lag"
if (!exists("out")) out = "docs/figures/closed_loop_3d_lag.png"
today = dir."/arm3d_lag_today.csv"
pre = dir."/arm3d_lag_pre_issue.csv"
set terminal pngcairo size 1100,1000 font ",10"
set output out
set datafile separator ","
set key top left
set multiplot layout 4,1 title "Closed loop, 3-D arm (K_{zz} 1000 -> 3000 N/m at 3.0 s), estimate 0.19 s late with K_{zz} = 0 (planar), T = 30 ms"
set xrange [0:7]
set ylabel "|v_i| today [m/s]"
set logscale y
set format y "%g"
set yrange [1e-7:10]
plot today u 1:(abs($5)) w l lc rgb "#1f77b4" t "today: x", \
     today u 1:(abs($6)) w l lc rgb "#2ca02c" t "today: y", \
     today u 1:(abs($7)) w l lw 1.5 lc rgb "#9467bd" t "today: z"
set ylabel "|v_i| pre-issue [m/s]"
plot pre u 1:(abs($5)) w l lc rgb "#1f77b4" t "pre-issue options: x", \
     pre u 1:(abs($6)) w l lc rgb "#2ca02c" t "pre-issue: y", \
     pre u 1:(abs($7)) w l lw 1.5 lc rgb "#d62728" t "pre-issue: z (D_{min}, safety stop at 5 m/s)"
unset logscale y
set yrange [0:*]
set ylabel "D_d eigenvalues [N s/m]"
plot today u 1:15 w l lw 1.5 lc rgb "#1f77b4" t "today: max", \
     today u 1:16 w l lc rgb "#17becf" t "today: min", \
     pre u 1:15 w l lc rgb "#d62728" t "pre-issue: max", \
     pre u 1:16 w l dt 2 lc rgb "#d62728" t "pre-issue: min"
set ylabel "T* vs true arm [ms]"
set xlabel "t [s]"
set yrange [0:150]
plot today u 1:($19*1000) w l lw 1.5 lc rgb "#1f77b4" t "today", \
     pre u 1:($19*1000) w l lc rgb "#d62728" t "pre-issue", \
     30 w l dt 2 lc rgb "black" t "loop delay T", 45 w l dt 3 lc rgb "black" t "1.5 T"
unset multiplot
