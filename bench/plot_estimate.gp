# plot_estimate.gp — the error estimate against the true relMSE (bench_estimate).
# gnuplot -e "dir='bench/results'; name='cornell'" bench/plot_estimate.gp
# reads dir/estimate_name.csv, writes dir/estimate_name.png: relMSE against
# spp, true (against the reference, less its own noise) and estimated from
# the image's halves, the core's stand-in solid, the others dashed; the
# ±30 % band around the truth in grey.
set terminal pngcairo size 900,600 font "DejaVu Sans,11"
set output sprintf("%s/estimate_%s.png", dir, name)
set datafile separator ","
set logscale xy
set format y "10^{%L}"
set xtics (4, 8, 16, 32, 64, 128, 256, 512, 1024)
set grid xtics ytics mytics lc rgb "#dddddd"
set xlabel "samples per pixel"
set ylabel "relMSE"
set key top right
set title sprintf("%s: estimated relMSE (from the even/odd halves) against the truth", name) noenhanced
f = sprintf("%s/estimate_%s.csv", dir, name)
# columns: 1 spp, 2 true, 3 value, 4 product, 5 box, 6 ring8, 7 minhalf, 8 core,
# 9 core/true, 10 oracle (reference²), 11 ring24, 12 ring48, 13 maxmin
plot f using 1:($2*0.7):($2*1.3) with filledcurves lc rgb "#e8e8e8" title "true ±30 %", \
     f using 1:2 with linespoints lw 2 pt 7 lc rgb "black" title "true", \
     f using 1:8 with linespoints lw 2 pt 5 lc rgb "#1f77b4" title "estimate (the core's: the render denoised)", \
     f using 1:6 with lines dt 2 lc rgb "#9467bd" title "8 neighbours' mean", \
     f using 1:3 with lines dt 2 lc rgb "#d62728" title "pixel's own value²", \
     f using 1:4 with lines dt 2 lc rgb "#ff7f0e" title "halves' product a·b", \
     f using 1:5 with lines dt 2 lc rgb "#2ca02c" title "3×3 mean", \
     f using 1:10 with lines dt 3 lw 2 lc rgb "#555555" title "reference's value² (the numerator alone)"
