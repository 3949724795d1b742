# gnuplot script of docs/plots/models_fig9.sh (variables dir: the CSVs, out: the PNG)
set terminal pngcairo size 1100,800 font ",11"
set output out
set datafile separator ','
set key autotitle columnhead
set multiplot layout 2,2 title "Fig. 9 manoeuvre, paper arm with 4 modes per link (CVODE BDF, rtol 1e-8)"
set xlabel 't [s]'
set ylabel 'theta1 [rad]'
set title '0.2 N m bang-bang: joint 1'
plot dir.'/nl.csv' using 1:2 with lines lw 2 title 'nonlinear', dir.'/fo.csv' using 1:2 with lines lw 2 dt 2 title 'first order (stops: B not positive definite)'
set ylabel 'y [m]'
set title '0.2 N m: tip y'
plot dir.'/nl.csv' using 1:23 with lines lw 2 title 'nonlinear', dir.'/fo.csv' using 1:23 with lines lw 2 dt 2 title 'first order'
set title '1.0 N m bang-bang (nonlinear): joints'
set ylabel 'theta [rad]'
plot dir.'/nl_1Nm.csv' using 1:2 with lines lw 2 title 'theta1', '' using 1:3 with lines lw 2 title 'theta2'
set title '1.0 N m (nonlinear): tip path'
set xlabel 'x [m]'
set ylabel 'y [m]'
set size ratio -1
plot dir.'/nl_1Nm.csv' using 22:23 with lines lw 2 title 'tip', dir.'/nl.csv' using 22:23 with lines lw 2 title 'tip at 0.2 N m'
unset multiplot
