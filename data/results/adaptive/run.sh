#!/bin/bash
# The runs of docs/accuracy.md and docs/performance.md, "The adaptive step" (21 Dec 2026):
# the seed-1 N = 1000 normal-mode packing at h0 = 2e-3 of the oscillation sweep
# (tools/workflow/sweeps/oscillation.yaml: results/oscillation/packings/h0-2e-3_seed-1.json),
# sheared with the normal mode, one thread each, two or three at a time on the 2-core box.
# B: softdyn built from main (release). The fixed-step inertial runs (fast, gear) give the
# same bits with any build of 21 Dec; od30 and the first adaptive runs were made with the
# balance tolerance of 1e-8 (OVERDAMPED_TOLERANCE before this change), v2-* with 1e-6.
set -e
B=${B:-target/release/softdyn}
P=${P:-results/oscillation/packings/h0-2e-3_seed-1.json}
export RAYON_NUM_THREADS=1
T() { [ -f $1/final.json ] && return; rm -rf $1; /usr/bin/time -f "%U %e %M" -o $1.time "${@:2}" --out $1 > $1.log 2>&1; }
C="--tau 0.5 --beta 1 --t-max 100"
A="--preset custom --particle-scheme overdamped --contact-scheme implicit --dt-over-tm 100"
# The creep to 100 t_St: the references and fast.
T c-fast $B shear --packing $P $C --preset fast
T c-gear5 $B shear --packing $P $C --preset custom --particle-scheme gear --contact-scheme implicit --dt-over-tm 5
T c-od30 $B shear --packing $P --massless $C --preset custom --particle-scheme overdamped --contact-scheme implicit --dt-over-tm 30
# The adaptive step at three tolerances, and the overdamped preset (100 t_M).
for tol in 1e-3 1e-4 1e-5; do T v2-ad$tol $B shear --packing $P --massless $C $A --tolerance $tol; done
T v2-od100 $B shear --packing $P --massless $C --preset overdamped
# v1-od100: the same with a build from before the balance tolerance of 1e-6 (B=OLD_BINARY).
# Steady shear at J = 1e-4 (gamma_dot = 3 pi J) to strain 0.2, and at J = 1e-5 to strain 1.
R="--shear-rate 9.42e-4 --t-max 212"
T r-fast $B shear --packing $P $R --preset fast
for tol in 1e-3 1e-4; do T v2-r-ad$tol $B shear --packing $P --massless $R $A --tolerance $tol; done
R5="--shear-rate 9.42e-5 --t-max 10616 --sample-every 1 --checkpoint-every 200"
T r5-fast $B shear --packing $P $R5 --preset fast
for tol in 1e-3 1e-4; do T v2-r5-ad$tol $B shear --packing $P --massless $R5 $A --tolerance $tol --dt-max-over-tm 1e5; done
# Readings: softdyn analyze RUN (creep); softdyn analyze RUN --transient-strain 0.05 (J = 1e-4)
# and --transient-strain 0.2 (J = 1e-5); the strain curves compared by compare.py.
# 22 Dec 2026, the second-order step (BDF2, --order 2; docs/accuracy.md, "The second-order
# massless step"), with the reference at a fixed 30 t_M in BDF2; v3-c-fast, v3-be-* are fast
# and the first order rerun beside them (the same bits as c-fast, v2-ad1e-4, v2-r5-ad1e-3).
# The adaptive v3 runs meet the balance to max(1e-6, 0.1 tol) (BALANCE_PER_TOLERANCE).
T v3-od30 $B shear --packing $P --massless $C --preset custom --particle-scheme overdamped --contact-scheme implicit --dt-over-tm 30 --order 2
for tol in 1e-3 3e-4 1e-4 3e-5 1e-5; do T v3-ad$tol $B shear --packing $P --massless $C $A --tolerance $tol --order 2; done
for tol in 1e-3 1e-4; do T v3-r5-ad$tol $B shear --packing $P --massless $R5 $A --tolerance $tol --dt-max-over-tm 1e5 --order 2; done
T v3-c-fast $B shear --packing $P $C --preset fast
T v3-be-ad1e-4 $B shear --packing $P --massless $C $A --tolerance 1e-4
T v3-be-r5-ad1e-3 $B shear --packing $P --massless $R5 $A --tolerance 1e-3 --dt-max-over-tm 1e5
# Readings against the BDF2 reference: python3 compare.py v3-od30 RUN...
