#!/usr/bin/env bash
# Long creep runs at h0 = 2e-3 below and above the quasi-static friction mu_c of the flow curve
# (docs/results.md, "The arrest threshold against mu_c"): N = 1000, normal modes, the packing of
# the flow-curve sweep (seed 1), tau = 0.08 .. 0.2 P for 3000 t_St (or a strain of 3), sheared
# massless with the adaptive step. Writes runs/ (light: run.json, analysis.json), sweep.csv,
# gamma_overlay.png and rates.csv (the strain at 400, 1000, 3000 t_St and the mean strain rate
# over 400-1000, 1000-2000 and 2000-3000 t_St, or up to the end). Full series in $WORK.
# Cost: 47, 74, 124, 156 s of CPU (tau = 0.08, 0.12, 0.15, 0.2) on the 2-core development box.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../../.." && pwd)
softdyn=${SOFTDYN:-$root/target/release/softdyn}
work=${WORK:-$root/target/creep-long}
mkdir -p "$work" "$here/runs"
[ -f "$work/packing.json" ] || RAYON_NUM_THREADS=1 "$softdyn" prepare --scene "$here/scene.toml" \
    --n 1000 --h0 2e-3 --kappa 1e-3 --preset fast --seed 1 --out "$work/packing.json"
for tau in 0.08 0.12 0.15 0.2; do
  d="$work/h0-2e-3_tau-${tau}_seed-1"
  [ -f "$d/final.json" ] || RAYON_NUM_THREADS=1 "$softdyn" shear --packing "$work/packing.json" \
      --tau "$tau" --beta 1 --t-max 3000 --stop-strain 3 --sample-every 1 --checkpoint-every 100 \
      --massless --preset adaptive --out "$d" --force
  "$softdyn" analyze "$d" > /dev/null
  mkdir -p "$here/runs/$(basename "$d")"
  cp "$d/run.json" "$d/analysis.json" "$here/runs/$(basename "$d")/"
done
(cd "$work" && "$softdyn" analyze --sweep h0-2e-3_tau-*/ --out "$here" --plot)
python3 - "$work" "$here/rates.csv" << 'PY'
import csv, glob, json, math, sys
work, out = sys.argv[1], sys.argv[2]
rows = []
for d in sorted(glob.glob(f"{work}/h0-2e-3_tau-*_seed-1")):
    s = list(csv.DictReader(open(f"{d}/series.csv")))
    t = [float(r["t"]) for r in s]
    g = [float(r["gamma"]) for r in s]
    end = t[-1]
    def at(x):
        x = min(x, end)
        return g[min(range(len(t)), key=lambda i: abs(t[i] - x))]
    def rate(a, b):
        b = min(b, end)
        return (at(b) - at(a)) / (b - a) if b > a else float("nan")
    rec = json.load(open(f"{d}/run.json"))
    rows.append({"tau": rec["protocol"]["tau"], "t_end": end, "strain_end": g[-1],
                 "gamma_400": at(400), "gamma_1000": at(1000), "gamma_3000": at(3000),
                 "rate_400_1000": rate(400, 1000), "rate_1000_2000": rate(1000, 2000),
                 "rate_2000_3000": rate(2000, 3000),
                 "J_last": (rate(400, 1000) if end < 2000 else rate(2000, 3000)) / (3 * math.pi),
                 "steps": rec["steps"], "rejected": rec["step_control"]["rejected"]})
with open(out, "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0]), lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
print(open(out).read())
PY
