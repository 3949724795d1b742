# gnuplot script of docs/plots/elastic_joints_fig9.sh (variables dir: the CSVs, out: the PNG)
set terminal pngcairo size 1200,860 font ",11"
set output out
set datafile separator ','
set multiplot layout 2,2 title "Fig. 9 (0.2 N m bang-bang at the joints), the paper's arm with rigid and with elastic joints (k = 50 N m/rad, r = 50, r^2 J_m = 0.05 kg m^2)"
set xlabel 't [s]'
set key bottom right
set title 'joint 1'
set ylabel 'theta1 [rad]'
plot dir.'/rigid.csv' using "t":"theta1" with lines lw 2 title 'rigid joints', \
     dir.'/elastic.csv' using "t":"theta1" with lines lw 2 dt 2 title 'elastic joints: link side', \
     dir.'/elastic.csv' using "t":(column("theta_m1")/50) with lines lw 1 title 'elastic joints: motor / r'
set title 'joint 2'
set ylabel 'theta2 [rad]'
plot dir.'/rigid.csv' using "t":"theta2" with lines lw 2 title 'rigid joints', \
     dir.'/elastic.csv' using "t":"theta2" with lines lw 2 dt 2 title 'elastic joints: link side', \
     dir.'/elastic.csv' using "t":(column("theta_m2")/50) with lines lw 1 title 'elastic joints: motor / r'
set key top right
set title 'tip deflection of link 1'
set ylabel 'y_1(l_1) [m]'
plot dir.'/rigid.csv' using "t":"tip_deflection1" with lines lw 2 title 'rigid joints', \
     dir.'/elastic.csv' using "t":"tip_deflection1" with lines lw 2 dt 2 title 'elastic joints'
set title 'joint twist theta_m / r - theta (elastic joints)'
set ylabel 'twist [rad]'
plot dir.'/elastic.csv' using "t":(column("theta_m1")/50 - column("theta1")) with lines lw 2 title 'joint 1', \
     dir.'/elastic.csv' using "t":(column("theta_m2")/50 - column("theta2")) with lines lw 2 dt 2 title 'joint 2'
unset multiplot
