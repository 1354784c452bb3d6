#!/usr/bin/env bash
# Plots bench_online_knocks' CSV rows (one file or several shards) with gnuplot:
# the servo's final eMc error against the current mount, and the detection latency, against the
# knock time, for the two knock sizes.
#   bench/plot_online_knocks.sh OUT.png SHARD.csv [SHARD.csv ...]
set -euo pipefail
if (($# < 2)); then
  echo "usage: $0 OUT.png SHARD.csv [SHARD.csv ...]" >&2
  exit 2
fi
out=$1
shift
data=$(mktemp)
trap 'rm -f "$data"' EXIT
# The knock rows only, without the headers: kind,seed,deg,mm,time,knocked,detected,latency,...
awk -F, 'FNR > 1 && $1 == "knock" && $6 == 1' "$@" > "$data"
gnuplot <<EOF
set terminal pngcairo size 1100,900 noenhanced
set output '$out'
set datafile separator ','
set multiplot layout 3,1 title 'eyeloop online recalibration: a knock at time T (start 10 deg / 50 mm off)'
set grid
set key outside right
set xlabel 'knock time T (s)'
set ylabel 'final eMc error (deg)'
set logscale y
plot '$data' using (\$3 == 1 ? \$5 : 1/0):10 with points pt 7 title '1 deg / 3 mm knock', \
     '$data' using (\$3 == 5 ? \$5 : 1/0):10 with points pt 5 title '5 deg / 20 mm knock', \
     0.1 with lines dt 2 lc rgb 'red' title 'target 0.1 deg'
set ylabel 'final eMc error (mm)'
plot '$data' using (\$3 == 1 ? \$5 : 1/0):11 with points pt 7 title '1 deg / 3 mm knock', \
     '$data' using (\$3 == 5 ? \$5 : 1/0):11 with points pt 5 title '5 deg / 20 mm knock', \
     1.0 with lines dt 2 lc rgb 'red' title 'target 1 mm'
unset logscale y
set ylabel 'detection latency (s)'
set yrange [0:*]
plot '$data' using (\$3 == 1 && \$7 == 1 ? \$5 : 1/0):8 with points pt 7 title '1 deg / 3 mm knock', \
     '$data' using (\$3 == 5 && \$7 == 1 ? \$5 : 1/0):8 with points pt 5 title '5 deg / 20 mm knock', \
     1.0 with lines dt 2 lc rgb 'red' title 'target median 1 s'
unset multiplot
EOF
echo "wrote $out"
