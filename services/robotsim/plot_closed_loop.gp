# Closed-loop figure (docs/services-control.md): gnuplot -e "dir='<csv dir>'; out='<png>'" plot_closed_loop.gp
# CSV columns (robotsim::WriteScenarioCsv): 1 t, 2-4 x y z, 5-7 vx vy vz, 8-10 fx fy fz,
# 11-13 x_ref.., 14 k_h_max, 15 d_d_max, 16 d_d_min, 17 m_d_max, 18 mode, 19 delay_margin_s.
if (!exists("dir")) dir = "build/closed_loop"
if (!exists("out")) out = "docs/figures/closed_loop.png"
set terminal pngcairo size 1100,1000 font ",10"
set output out
set datafile separator ","
set key top left
set multiplot layout 4,1 title "Closed loop: simulated arm + robot (T = 30 ms), arm stiffens at 3.0 s"
set xrange [0:7]
set ylabel "handle speed [m/s]"
set logscale y
set format y "%g"
set yrange [1e-5:10]
speed(a,b,c) = sqrt(a*a + b*b + c*c)
plot dir."/fixed_low.csv" u 1:(speed($5,$6,$7)) w l lw 1 lc rgb "#d62728" t "fixed low D (law set for the relaxed arm)", \
     dir."/fixed_high.csv" u 1:(speed($5,$6,$7)) w l lw 1 lc rgb "#7f7f7f" t "fixed high D (conservative set)", \
     dir."/retuned.csv" u 1:(speed($5,$6,$7)) w l lw 1.5 lc rgb "#1f77b4" t "retuned (tonus-retuner process over DDS)"
unset logscale y
set format y "%g"
set yrange [*:*]
set ylabel "operator force |F_h| [N]"
plot dir."/fixed_high.csv" u 1:(speed($8,$9,$10)) w l lc rgb "#7f7f7f" t "fixed high", \
     dir."/fixed_low.csv" u 1:(speed($8,$9,$10)) w l lc rgb "#d62728" t "fixed low", \
     dir."/retuned.csv" u 1:(speed($8,$9,$10)) w l lw 1.5 lc rgb "#1f77b4" t "retuned"
set ylabel "robot D_d eigenvalues [N s/m]"
plot dir."/retuned.csv" u 1:15 w l lw 1.5 lc rgb "#1f77b4" t "retuned: max", \
     dir."/retuned.csv" u 1:16 w l lc rgb "#17becf" t "retuned: min", \
     dir."/fixed_low.csv" u 1:15 w l lc rgb "#d62728" t "fixed low", \
     dir."/fixed_high.csv" u 1:15 w l lc rgb "#7f7f7f" t "fixed high"
set ylabel "delay margin T* [ms]"
set xlabel "t [s]"
set yrange [0:150]
plot dir."/retuned.csv" u 1:($19*1000) w l lw 1.5 lc rgb "#1f77b4" t "retuned", \
     dir."/fixed_low.csv" u 1:($19*1000) w l lc rgb "#d62728" t "fixed low", \
     30 w l dt 2 lc rgb "black" t "loop delay T", 45 w l dt 3 lc rgb "black" t "1.5 T (required)"
unset multiplot
