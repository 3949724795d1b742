# The scaling plot of docs/performance.md from ./scripts/bench's series files (report.py).
set fit quiet
g(x) = la + k*x
la = 1.0
k = 2.0
fit g(x) 'bench/results/scaling-default.dat' using (log($1)):(log($2)) via la, k
set terminal pngcairo size 900,560 font 'sans,10'
set output 'docs/scaling.png'
set termoption noenhanced
set logscale xy
set grid
set xlabel 'N = n (1 + m) coordinates'
set ylabel 'forward dynamics [ns/call]'
set title 'Forward dynamics of Arm<n, m>, n = 1..6, m = 1..5 (medians over the launches of one run)'
set key top left
plot 'bench/results/scaling-table.dat' using 1:2 with points pt 6 ps 1.1 title 'coefficient table only', \
     'bench/results/scaling-structured.dat' using 1:2 with points pt 4 ps 1.1 title 'composite bodies only', \
     'bench/results/scaling-default.dat' using 1:2 with points pt 7 ps 1.2 title 'default plan (kernel / table / composite)', \
     exp(la)*x**k with lines lw 2 title sprintf('default plan, log-log fit: %.3g N^%.2f ns', exp(la), k), \
     'bench/results/scaling-pinocchio-aba-rigid.dat' using 1:2 with points pt 9 ps 1.6 title 'Pinocchio ABA, rigid planar chain'
