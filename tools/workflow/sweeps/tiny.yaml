# The tiny sweep: the whole pipeline end to end in about a minute on 2 cores (CI runs it).
# Two steric lengths, one seed, one stress, 64 particles, 20 t_St. Physics at this size is
# noisy (Delta is "poor" quality): this checks the workflow, not the paper.
#
#   snakemake -s tools/workflow/Snakefile --configfile tools/workflow/sweeps/tiny.yaml --cores 2
name: tiny
softdyn: target/release/softdyn     # relative to the repository root, or absolute
# results: results/tiny             # the default: results/NAME under snakemake's working directory
# The default loose box [1, 2, 1] ends near-cubic at N = 64 (a loose cube would be compressed,
# only H moves, below twice the interaction range, and prepare would refuse it).
scene: tools/workflow/sweeps/tiny-scene.toml
n: 64
kappa: 1.0e-3
preset: fast
seeds: [1]
h0: [0.1, 0.05]
tau: [0.5]
beta: [1]
t_max: 20             # t_St; the h0 = 0.1 run stops earlier, at stop_strain = 3
# At N = 64 a second thread gains nothing (measured: 5.3 s vs 5.1 s for 3 t_St), so two jobs
# run side by side on --cores 2 instead.
threads: 1
# Delta against h0 is in summary/all/ when a run flows; gamma(t) of both runs as a figure:
figures: [gamma_overlay]
resources:
  prepare: {runtime: 5, mem_mb: 500}
  shear: {runtime: 10, mem_mb: 500}
  analyze: {runtime: 5, mem_mb: 500}
  summary: {runtime: 5, mem_mb: 500}
  figure: {runtime: 5, mem_mb: 500}
