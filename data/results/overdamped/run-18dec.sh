#!/bin/bash
# Issue 14, 18 Dec 2026: the runs of docs/accuracy.md, "Massless particles", made after the
# Newton matrix gained the geometric stiffness (and the fast preset became scaled at 20 t_M).
# Same packings as run.sh (paths of the machine it ran on); one thread each; binary built from
# main at that date. Light results collected into NAME/ (run.json, analysis.json,
# cpu-wall-seconds.txt).
cd /tmp/odt
export RAYON_NUM_THREADS=1
B=./softdyn-fast20
T() { /usr/bin/time -f "%U %e" -o $1.time "${@:2}" > $1.log 2>&1; }
N=/work/main/results/paper-normal/packings
for h in 0.05 2e-3; do
  # The overdamped preset (100 t_M) and 300, 500 t_M; 30 t_M at 2e-3.
  T od100-new-$h $B shear --packing /work/od1000/od-h0-$h.json --tau 0.5 --beta 1 --t-max 400 --preset overdamped --out od100-new-$h
  for dt in 300 500; do
    T od$dt-new-$h $B shear --packing /work/od1000/od-h0-$h.json --tau 0.5 --beta 1 --t-max 400 --preset custom --dt-over-tm $dt --out od$dt-new-$h
  done
  # t_i = 0.01 (the packing's scene with material.ti = 0.01), plain Verlet at 2 t_M.
  T ti01-2tm-$h $B shear --packing /work/od1000/ti01-h0-$h.json --tau 0.5 --beta 1 --t-max 400 --preset custom --dt-over-tm 2 --out ti01-2tm-$h
  # The fast preset of 18 Dec (scaled, implicit, 20 t_M), t_i = 0.1.
  T fast20-$h $B shear --packing $N/h0-${h}_seed-1.json --tau 0.5 --beta 1 --t-max 400 --preset fast --out fast20-$h
done
T od10-new-2e-3 $B shear --packing /work/od1000/od-h0-2e-3.json --tau 0.5 --beta 1 --t-max 400 --preset custom --dt-over-tm 10 --out od10-new-2e-3
T od30-new-2e-3 $B shear --packing /work/od1000/od-h0-2e-3.json --tau 0.5 --beta 1 --t-max 400 --preset custom --dt-over-tm 30 --out od30-new-2e-3
