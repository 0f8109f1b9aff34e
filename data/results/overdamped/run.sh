#!/bin/bash
# Issue 14 measurements: Delta with t_i = 0 (overdamped) beside t_i = 0.1 (fast, the sweep's run) and 0.01, N = 1000, normal mode, seed 1, tau 0.5, beta 1.
cd /work/od1000
B=/work/od1000/softdyn-od
T() { /usr/bin/time -f "%U %e" -o $1.time "${@:2}" > $1.log 2>&1; }
for h in 0.05 2e-3; do
  T fast-$h $B shear --packing /work/main/results/paper-normal/packings/h0-${h}_seed-1.json --tau 0.5 --beta 1 --t-max 400 --preset fast --out fast-$h
  T od100-$h $B shear --packing od-h0-$h.json --tau 0.5 --beta 1 --t-max 400 --preset overdamped --out od100-$h
done
T od300-0.05 $B shear --packing od-h0-0.05.json --tau 0.5 --beta 1 --t-max 400 --preset custom --dt-over-tm 300 --out od300-0.05
T od30-0.05 $B shear --packing od-h0-0.05.json --tau 0.5 --beta 1 --t-max 400 --preset custom --dt-over-tm 30 --out od30-0.05
T ti01-0.05 $B shear --packing ti01-h0-0.05.json --tau 0.5 --beta 1 --t-max 400 --preset custom --dt-over-tm 9 --out ti01-0.05
T od300-2e-3 $B shear --packing od-h0-2e-3.json --tau 0.5 --beta 1 --t-max 400 --preset custom --dt-over-tm 300 --out od300-2e-3
T ti01-2e-3 $B shear --packing ti01-h0-2e-3.json --tau 0.5 --beta 1 --t-max 400 --preset custom --dt-over-tm 9 --out ti01-2e-3
echo done > ALLDONE
