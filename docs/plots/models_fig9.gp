# gnuplot script of docs/plots/models_fig9.sh (variables dir: the CSVs, out: the PNG)
set terminal pngcairo size 1200,860 font ",11"
set output out
set datafile separator ','
set key autotitle columnhead
set multiplot layout 2,2 title "Fig. 9 manoeuvre, the paper's arm with 6 modes per link (first order: 2), three models (CVODE BDF, rtol 1e-8)"
set xlabel 't [s]'
set ylabel 'theta1 [rad]'
set title '0.2 N m bang-bang: joint 1'
set key bottom left
plot dir.'/ge_fig9.csv' using "t":"theta1" with lines lw 2 title 'geometrically exact', \
     dir.'/nl_fig9.csv' using "t":"theta1" with lines lw 2 dt 2 title 'nonlinear', \
     dir.'/fo_fig9.csv' using "t":"theta1" with lines lw 2 dt 3 title 'first order (2 modes)'
set title '0.2 N m: tip y'
set ylabel 'y [m]'
plot dir.'/ge_fig9.csv' using "t":"tip_y" with lines lw 2 title 'geometrically exact', \
     dir.'/nl_fig9.csv' using "t":"tip_y" with lines lw 2 dt 2 title 'nonlinear', \
     dir.'/fo_fig9.csv' using "t":"tip_y" with lines lw 2 dt 3 title 'first order'
set title '1.0 N m bang-bang: joint 1'
set ylabel 'theta1 [rad]'
set key top left
plot dir.'/ge_fig9_1Nm.csv' using "t":"theta1" with lines lw 2 title 'geometrically exact', \
     dir.'/nl_fig9_1Nm.csv' using "t":"theta1" with lines lw 2 dt 2 title 'nonlinear', \
     dir.'/fo_fig9_1Nm.csv' using "t":"theta1" with lines lw 2 dt 3 title 'first order (stops at 0.1 s)'
set title '1.0 N m: tip path'
set xlabel 'x [m]'
set ylabel 'y [m]'
set size ratio -1
set key bottom left
plot dir.'/ge_fig9_1Nm.csv' using "tip_x":"tip_y" with lines lw 2 title 'geometrically exact', \
     dir.'/nl_fig9_1Nm.csv' using "tip_x":"tip_y" with lines lw 2 dt 2 title 'nonlinear'
unset multiplot
