# The low-J end of the flow curve, J = 1e-5 .. 1e-3 (two points a decade), sheared with
# massless particles and the adaptive step (adaptive_below_J: softdyn shear --massless
# --preset adaptive), N = 1000, the normal mode alone (paper-normal-scene.toml), the three
# steric lengths of flow-curve.yaml, seed 1: 15 runs from 3 packings (prepared with `fast`),
# each sheared to a strain of 2 (the means over strain 1 .. 2).
#
#   snakemake -s tools/workflow/Snakefile --configfile tools/workflow/sweeps/flow-curve-low-J.yaml \
#       --config threads=1 --cores 2
#
# Cost: the strain of 2 takes 2 / (3 pi J) = 2.1e4 t_St at J = 1e-5; with `fast` (0.2-0.3 s of
# CPU per t_St) that run alone is 1.2-1.8 h of CPU; with the adaptive step (steps of about
# 1 t_St at J = 1e-5, ~25 ms each) about 6 min. The J = 1e-5 point against `fast` on the same
# packing: docs/accuracy.md, "The adaptive step".
name: flow-curve-low-J
protocol: rate
softdyn: target/release/softdyn
scene: tools/workflow/sweeps/paper-normal-scene.toml
n: 1000
kappa: 1.0e-3
preset: fast
seeds: [1]
h0: [1.0e-1, 1.0e-2, 2.0e-3]
J: [1.0e-5, 3.0e-5, 1.0e-4, 3.0e-4, 1.0e-3]
adaptive_below_J: 3.0e-3
stop_strain: 2
transient_strain: 1
# A checkpoint every 50 t_St (the J = 1e-5 runs last 2.3e4 t_St).
checkpoint_every: 50
threads: 2
resources:
  prepare: {runtime: 30, mem_mb: 1000}
  shear: {runtime: 10, mem_mb: 1000, runtime_per_t_st: 0.002}
  analyze: {runtime: 10, mem_mb: 1000}
  summary: {runtime: 10, mem_mb: 1000}
  figure: {runtime: 10, mem_mb: 1000}
