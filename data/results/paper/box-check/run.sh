#!/bin/bash
# Box-shape check: the N = 1000 packing prepared from a box twice as tall (aspect 1:2:1), so the
# compressed cell is about a cube, instead of the sweep's 12.2 x 5.7 x 12.2 d.
set -e
S=/work/runs/bin/softdyn
export RAYON_NUM_THREADS=1
for h0 in 0.05 2e-3; do
  $S prepare --scene scene.toml --n 1000 --h0 $h0 --kappa 1e-3 --seed 1 --preset fast --out p-$h0.json > prep-$h0.log 2>&1
  $S shear --packing p-$h0.json --tau 0.5 --beta 1 --t-max 400 --preset fast --out run-$h0 > shear-$h0.log 2>&1
  /work/main/target/release/softdyn analyze run-$h0 > analyze-$h0.txt 2>&1
done
