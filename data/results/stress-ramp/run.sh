#!/usr/bin/env bash
# Stress ramps (docs/results.md, "Stress ramps"): N = 1000, normal modes, packings of the scene
# of data/results/creep-long/ (seed 1), at h0 = 2e-3 tau from 0.05 to 1 P and back over 2000
# and 200 t_St each way, at h0 = 1e-2 from 0.02 to 0.5 P and at 0.1 from 0.02 to 0.3 P over
# 2000 t_St, logarithmic, massless
# with the adaptive step; then softdyn analyze (the flow curve up and down, Herschel-Bulkley
# fits). Light results in runs/. Cost: 1011 s and 104 s of CPU (h0 = 2e-3, ramps of 2000 and
# 200 t_St), 419 s (h0 = 1e-2) and 996 s (h0 = 0.1) on the 2-core development box.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../../.." && pwd)
softdyn=${SOFTDYN:-$root/target/release/softdyn}
work=${WORK:-$root/target/stress-ramp}
packing=$root/target/creep-long/packing.json
[ -f "$packing" ] || RAYON_NUM_THREADS=1 "$softdyn" prepare --scene "$root/data/results/creep-long/scene.toml" \
    --n 1000 --h0 2e-3 --kappa 1e-3 --preset fast --seed 1 --out "$packing"
mkdir -p "$work"
for T in 2000 200; do
  d="$work/h0-2e-3_ramp-$T"
  [ -f "$d/final.json" ] || RAYON_NUM_THREADS=1 "$softdyn" shear --packing "$packing" \
      --tau-min 0.05 --tau-max 1 --ramp-time "$T" --t-max $((2 * T)) --stop-strain 100 \
      --sample-every "$(python3 -c "print($T / 1000)")" --checkpoint-every 100 \
      --massless --preset adaptive --out "$d"
  "$softdyn" analyze "$d"
  mkdir -p "$here/runs/$(basename "$d")"
  cp "$d/run.json" "$d/analysis.json" "$here/runs/$(basename "$d")/"
done
for spec in "0.01 0.5" "0.1 0.3"; do
  set -- $spec
  packing="$work/p-$1.json"
  [ -f "$packing" ] || RAYON_NUM_THREADS=1 "$softdyn" prepare --scene "$root/data/results/creep-long/scene.toml" \
      --n 1000 --h0 "$1" --kappa 1e-3 --preset fast --seed 1 --out "$packing"
  d="$work/h0-$1_ramp-2000"
  [ -f "$d/final.json" ] || RAYON_NUM_THREADS=1 "$softdyn" shear --packing "$packing" \
      --tau-min 0.02 --tau-max "$2" --ramp-time 2000 --t-max 4000 --stop-strain 1000 \
      --sample-every 2 --checkpoint-every 100 --massless --preset adaptive --out "$d"
  "$softdyn" analyze "$d"
  mkdir -p "$here/runs/$(basename "$d")"
  cp "$d/run.json" "$d/analysis.json" "$here/runs/$(basename "$d")/"
done
