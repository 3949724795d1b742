set fit quiet
g(x) = la + k*x
la = 1.0
k = 2.0
fit g(x) 'bench/results/scaling.dat' using (log($1)):(log($2)) via la, k
set terminal pngcairo size 800,500 font 'sans,10'
set output 'docs/scaling.png'
set termoption noenhanced
set logscale xy
set grid
set xlabel 'N = n (1 + m) coordinates'
set ylabel 'forward dynamics [ns/call]'
set title 'Closed-form forward dynamics, fixed-size Arm<n, m>, n = 1..6, m = 1..5 (medians)'
set key top left
plot 'bench/results/scaling.dat' using 1:2 with points pt 7 ps 1.2 title 'measured', exp(la)*x**k with lines lw 2 title sprintf('log-log fit: %.3g N^%.2f ns', exp(la), k)
