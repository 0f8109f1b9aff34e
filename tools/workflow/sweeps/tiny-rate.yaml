# The tiny rate sweep: the rheometer half of the workflow end to end in well under a minute on
# 2 cores (CI runs it, tools/workflow/ci.sh). An imposed shear rate at constant P, two viscous
# numbers J, one steric length, one seed, 64 particles, to a strain of 1.5; a second group
# shears a normal-mode packing (its own scene, so its packing and run go to tiny-normal/).
# Physics at this size is noisy: this checks the workflow, not the flow curve.
#
#   snakemake -s tools/workflow/Snakefile --configfile tools/workflow/sweeps/tiny-rate.yaml --cores 2
name: tiny-rate
protocol: rate
softdyn: target/release/softdyn     # relative to the repository root, or absolute
scene: tools/workflow/sweeps/tiny-scene.toml
n: 64
kappa: 1.0e-3
preset: fast
seeds: [1]
h0: [0.05]
# Each run: --shear-rate 3 pi J, stopped at stop_strain (t = stop_strain / gamma_dot: 53 t_St
# at J = 3e-3, 5.3 t_St at 3e-2), t_max 10 % past it; a row every sample_strain = 0.005 of
# strain; analysis.json's means over the strain after transient_strain (200 rows).
stop_strain: 1.5
transient_strain: 0.5
# The runs below J = 1e-2 (here J = 3e-3) with massless particles and the adaptive step
# (softdyn shear --massless --preset adaptive), as flow-curve-low-J.yaml shears its low J.
adaptive_below_J: 1.0e-2
threads: 1
groups:
  flow:
    J: [3.0e-3, 3.0e-2]
  normal:
    J: [3.0e-2]
    scene: tools/workflow/sweeps/tiny-normal-scene.toml
resources:
  prepare: {runtime: 5, mem_mb: 500}
  shear: {runtime: 5, mem_mb: 500, runtime_per_t_st: 0.01}
  analyze: {runtime: 5, mem_mb: 500}
  summary: {runtime: 5, mem_mb: 500}
  figure: {runtime: 5, mem_mb: 500}
