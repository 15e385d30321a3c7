#!/usr/bin/env bash
# Plots what tonus-monitor recorded: plot-session.sh MONITOR_DIR [FIGURE_DIR]
#   stiffness.png   endpoint stiffness components over time, co-activation index p beneath
#   admittance.png  robot damping D_d chosen by the retuner, fallback periods shaded
set -euo pipefail
dir="${1:?usage: plot-session.sh MONITOR_DIR [FIGURE_DIR]}"
out="${2:-$dir/figures}"
mkdir -p "$out"
command -v gnuplot >/dev/null || { echo "plot-session: gnuplot not found (apt install gnuplot-nox)" >&2; exit 1; }
for f in stiffness coactivation admittance; do
  [[ -s "$dir/$f.csv" && $(wc -l <"$dir/$f.csv") -gt 1 ]] || { echo "plot-session: $dir/$f.csv is empty" >&2; exit 1; }
done
gnuplot <<GP
set datafile separator ','
set terminal pngcairo size 1100,750 font ',11'
# Time axis: arrival at the subscriber (system clock), common to every topic (the retuner
# stamps its commands on its own clock).
stats '$dir/stiffness.csv' using 3 name 'T' nooutput
t0 = T_min
set output '$out/stiffness.png'
set multiplot layout 2,1 title 'Tonus live pipeline on the bundled recording: proposed model (eq. 3.12)'
set ylabel 'endpoint stiffness [N/m]'
set grid
# Near the singular q_init (calibration hold, MVC) the estimate runs to 1e5 N/m: clip the view.
set yrange [-3000:8000]
set label 1 'clipped at 8000 N/m' at graph 0.02, graph 0.95
set key outside right
plot '$dir/stiffness.csv' using ((\$3-t0)/1e9):(\$17 > 0.5 ? \$4 : NaN) every ::1 with lines lw 2 title 'K_{xx}', \
     '' using ((\$3-t0)/1e9):(\$17 > 0.5 ? \$8 : NaN) every ::1 with lines lw 2 title 'K_{yy}', \
     '' using ((\$3-t0)/1e9):(\$17 > 0.5 ? \$12 : NaN) every ::1 with lines lw 2 title 'K_{zz}', \
     '' using ((\$3-t0)/1e9):(\$17 > 0.5 ? \$5 : NaN) every ::1 with lines lw 1 title 'K_{xy}'
set ylabel 'co-activation p [-]'
set yrange [*:*]
unset label 1
set xlabel 'time since the first estimate arrived [s]'
plot '$dir/coactivation.csv' using ((\$3-t0)/1e9):(\$9 > 0.5 ? \$4 : NaN) every ::1 with lines lw 1 title 'p (eq. 3.20)'
unset multiplot
set output '$out/admittance.png'
set multiplot layout 2,1 title 'Admittance retuning: robot damping D_d (principal axes of K_H)'
set ylabel 'robot damping [N s/m]'
set xlabel ''
plot '$dir/admittance.csv' using ((\$3-t0)/1e9):13 every ::1 with lines lw 2 title 'D_{d,xx}', \
     '' using ((\$3-t0)/1e9):17 every ::1 with lines lw 2 title 'D_{d,yy}', \
     '' using ((\$3-t0)/1e9):21 every ::1 with lines lw 2 title 'D_{d,zz}'
set ylabel 'mode'
set yrange [-0.2:1.2]
set ytics ('adaptive' 0, 'fallback' 1)
set xlabel 'time since the first estimate arrived [s]'
plot '$dir/admittance.csv' using ((\$3-t0)/1e9):22 every ::1 with steps lw 2 title 'retuner mode'
unset multiplot
GP
echo "plot-session: wrote $out/stiffness.png $out/admittance.png"
