set terminal pngcairo size 1000,650
set output 'bench/atmosphere/results/sky_view_multiple.png'
set logscale y
set grid
set key off
set xlabel 'CPU sky view with multiple scattering, ms (one core)'
set ylabel 'multiple part, p99 relative error (%)'
set title 'The sky view multiple table: azimuths against the converged method'
plot 'bench/atmosphere/results/sky_view_multiple.dat' using 1:3 with points pt 7, '' using 1:3:4 with labels offset 0,0.7 font ',7'
