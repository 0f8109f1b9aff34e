#!/usr/bin/env bash
# An amplitude sweep at h0 = 2e-3, omega = 0.12 / t_St (omega t_sep = 1.0): gamma0 = 0.001,
# 0.03, 0.1, 0.3 on the oscillation sweep's packing (results/oscillation/packings/
# h0-2e-3_seed-1.json: N = 1000, normal modes, seed 1; tools/workflow/sweeps/oscillation.yaml
# prepares it), with the flags of that sweep (5 cycles, 100 rows a cycle, fast); the
# gamma0 = 0.01 point is the sweep's own (data/results/oscillation-partial/). Then the table and
# the figure: moduli.csv, moduli_vs_amplitude.png (softdyn analyze --sweep). Light results in
# runs/. Cost: 50-71 s of CPU a run on the 2-core development box.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../../.." && pwd)
softdyn=${SOFTDYN:-$root/target/release/softdyn}
work=${WORK:-$root/target/amp}
cd "$root"
packing=results/oscillation/packings/h0-2e-3_seed-1.json
[ -f "$packing" ] || { echo "no $packing: run the oscillation sweep's prepare first" >&2; exit 1; }
for a in 0.001 0.03 0.1 0.3; do
  d="$work/h0-2e-3_omega-0.12_amp-${a}_seed-1"
  [ -f "$d/final.json" ] || RAYON_NUM_THREADS=1 "$softdyn" shear --packing "$packing" \
      --amplitude "$a" --omega 0.12 --t-max 264.41738167714095 \
      --sample-every 0.5235987755982989 --checkpoint-every 50 --preset fast --out "$d"
  "$softdyn" analyze "$d" > /dev/null
  mkdir -p "$here/runs/$(basename "$d")"
  cp "$d/run.json" "$d/analysis.json" "$here/runs/$(basename "$d")/"
done
cp -r data/results/oscillation-partial/runs/h0-2e-3_omega-0.12_amp-0.01_seed-1 "$here/runs/"
(cd "$here" && "$softdyn" analyze --sweep runs/*/ --out . --plot)
