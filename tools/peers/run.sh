#!/usr/bin/env bash
# softdyn, Yade and LAMMPS side by side on the paper's creep test.
#
# The same creep test in the three codes: N = 1000 spheres, diameters uniform in [0.8, 1.2] d,
# a dense packing under the normal stress P, then a step of shear stress tau = 0.5 P at
# constant P, with the paper's kappa = P/E = 1e-3, t_i = 0.1 t_St and the steric length h0
# (H0, default 2e-3: Yade's roughness, LAMMPS' lubrication inner cut-off), converted to SI
# units by params.py. Each code prepares its own packing (untimed), then the creep stage is
# timed on one thread: particle-steps per second and simulated t_St per wall second, and
# their ratios to softdyn's (summarize.py prints the table).
#
# Usage: tools/peers/run.sh [OUT]   (default target/peers; a second run reuses the packings)
# Environment: PEERS (the peers to run, "yade lammps"), LMP (the LAMMPS binary, lmp; e.g. that of
# the pip wheel `lammps` with its MPI from the wheel `mpich` on LD_LIBRARY_PATH),
# LAMMPS_LUBRICATE (1; 0: pair granular alone, for a LAMMPS without the FLD package),
# SOFTDYN_MODES (all; normal: softdyn's normal-mode kernel, sliding and rotation off),
# H0 (2e-3), SOFTDYN (target/release/softdyn; `cargo build --release` first),
# SOFTDYN_TST (3, simulated t_St of the softdyn run), YADE_STEPS (3000), LAMMPS_STEPS (20000),
# LAMMPS_DT (4e-8 s: at 4e-7 s LAMMPS' explicit lubrication, whose squeeze resistance at the
# inner cut-off h0 d gives m / (6 pi eta a^2 / (h0 d)) ~ 6e-8 s, blows up in the compression:
# "Lost atoms"), PEERS_PAUSE (a command run before the timed stages, e.g. to quieten the
# machine), PEERS_RESUME (after them).
#
# Installs the Debian packages yade and lammps with apt-get when they are missing (root), but
# never in CI (CI set): this script is not part of the test suite.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${1:-$root/target/peers}
mkdir -p "$out"
# Absolute: LAMMPS runs inside it and writes its log there.
out=$(cd "$out" && pwd)
H0=${H0:-2e-3}
SOFTDYN=${SOFTDYN:-$root/target/release/softdyn}
SOFTDYN_TST=${SOFTDYN_TST:-3}
YADE_STEPS=${YADE_STEPS:-3000}
LAMMPS_STEPS=${LAMMPS_STEPS:-20000}
LAMMPS_DT=${LAMMPS_DT:-4e-8}

PEERS=${PEERS:-yade lammps}
LMP=${LMP:-lmp}
LAMMPS_LUBRICATE=${LAMMPS_LUBRICATE:-1}
SOFTDYN_MODES=${SOFTDYN_MODES:-all}
want() { case " $PEERS " in *" $1 "*) return 0 ;; *) return 1 ;; esac; }
missing=()
want yade && ! command -v yade >/dev/null && missing+=(yade)
want lammps && ! command -v "$LMP" >/dev/null && missing+=(lammps)
if [ ${#missing[@]} -gt 0 ]; then
  if [ -n "${CI:-}" ]; then
    echo "tools/peers/run.sh: ${missing[*]} missing, and CI is set: not installing" >&2
    exit 1
  fi
  apt-get update -q
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}"
fi
[ -x "$SOFTDYN" ] || { echo "no softdyn binary at $SOFTDYN (cargo build --release)" >&2; exit 1; }

P=$(python3 "$here/params.py" "$H0")
get() { python3 -c 'import json, sys; print(json.loads(sys.argv[1])[sys.argv[2]])' "$P" "$1"; }
A=$(get a); E=$(get E); RHO=$(get rho); ETA=$(get eta); EPS=$(get eps); PN=$(get P); TAU=$(get tau)
echo "$P" > "$out/params.json"
echo "parameters (SI): a = $A m, E = $E Pa, rho = $RHO, eta = $ETA Pa s, eps = h0 = $EPS, P = $PN Pa, tau = $TAU Pa"

# Untimed preparations.
case "$SOFTDYN_MODES" in
  all) MODE_ARGS=(); PACKING="$out/softdyn-packing.json" ;;
  normal) MODE_ARGS=(--sliding false --rotation false); PACKING="$out/softdyn-packing-normal.json" ;;
  *) echo "tools/peers/run.sh: SOFTDYN_MODES must be all or normal, got $SOFTDYN_MODES" >&2; exit 1 ;;
esac
if [ ! -f "$PACKING" ]; then
  RAYON_NUM_THREADS=1 "$SOFTDYN" prepare --n 1000 --h0 "$H0" --seed 1 --preset fast "${MODE_ARGS[@]}" \
    --out "$PACKING" > "$out/softdyn-prepare.log"
fi
YARGS=(--N 1000 --poly 0.2 --radius "$A" --young "$E" --density "$RHO" --eta "$ETA" --eps "$EPS"
       --p "$PN" --tau "$TAU" --res 2 --mu 0)
if want yade && [ ! -f "$out/yade-state.yade.gz" ]; then
  timeout 1800 yade -n -f2 -j1 -x "$here/yade_creep.py" "${YARGS[@]}" --compress-steps 40000 \
    --shear-steps 0 --save "$out/yade-state.yade.gz" --out "$out/yade-compress.json" \
    > "$out/yade-compress.log" 2>&1
  grep -E "COMPRESS|rror" "$out/yade-compress.log" || true
fi

# Timed creep stages, one thread each, one after the other.
${PEERS_PAUSE:-true}
trap '${PEERS_RESUME:-true}' EXIT
uptime > "$out/load.txt"
rm -rf "$out/softdyn-run"
# --preset fast: the preset's numerics now, whatever those of the (reused) packing's scene.
RAYON_NUM_THREADS=1 "$SOFTDYN" shear --packing "$PACKING" --tau 0.5 --beta 1 \
  --preset fast --t-max "$SOFTDYN_TST" --out "$out/softdyn-run" > "$out/softdyn-shear.log" 2>&1
# A peer that fails (e.g. LAMMPS' explicit lubrication blowing up, "Lost atoms") is said and
# left out of the table; the others are still timed and compared.
want yade && rm -f "$out/yade-creep.json"
want lammps && rm -f "$out/lammps.log"
if want yade; then
  timeout 1800 yade -n -f2 -j1 -x "$here/yade_creep.py" "${YARGS[@]}" --load "$out/yade-state.yade.gz" \
    --shear-steps 0 --creep-steps "$YADE_STEPS" --out "$out/yade-creep.json" > "$out/yade-creep.log" 2>&1 \
    || echo "tools/peers/run.sh: Yade's creep stage failed (rc $?), see $out/yade-creep.log" >&2
fi
if want lammps; then
  (cd "$out" && timeout 1800 "$LMP" -in "$here/in.creep_lammps" -var a "$A" -var E "$E" -var rho "$RHO" \
    -var eta "$ETA" -var h0 "$H0" -var P "$PN" -var tau "$TAU" -var dt "$LAMMPS_DT" \
    -var nsteps "$LAMMPS_STEPS" -var lub "$LAMMPS_LUBRICATE" -log "$out/lammps.log" > /dev/null 2>&1) \
    || echo "tools/peers/run.sh: LAMMPS failed (rc $?): $(grep -m1 ERROR "$out/lammps.log" || true)" >&2
fi
uptime >> "$out/load.txt"
${PEERS_RESUME:-true}
trap - EXIT
python3 "$here/summarize.py" "$out"
