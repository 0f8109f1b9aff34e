# The flow curve of the dense suspension: steady shear at an imposed rate under constant normal
# stress P (softdyn shear --shear-rate), the friction mu = sigma_xy / p_yy and the packing
# fraction phi against the viscous number J = eta gamma_dot / P, and their fits
# mu = mu_c + a J^n, phi = phi_c - b J^m per h0 (summary/*/fits.json). N = 1000, three steric
# lengths, J over four decades at two points a decade, all modes and the normal mode alone,
# 3 seeds.
#
#   snakemake -s tools/workflow/Snakefile --configfile tools/workflow/sweeps/flow-curve.yaml \
#       --workflow-profile tools/workflow/profiles/slurm
#   snakemake ... --configfile tools/workflow/sweeps/flow-curve.yaml -n       # plan only
#
# 162 runs (9 J x 3 h0 x 2 mode sets x 3 seeds) from 18 packings (3 h0 x 3 seeds x 2 scenes:
# the packings are prepared with the modes they are sheared with). The affordable subset is
# flow-curve-quick.yaml.
#
# Cost. Each run is sheared to stop_strain = 2 (the means over strain 1 .. 2, after a
# transient of 1), which takes t = 2 / gamma_dot = 2 / (3 pi J): 2.1e4 t_St at J = 1e-5, 2.1
# t_St at 1e-1. Measured at N = 1000 (preset fast, one thread, the 2-core box under load):
# ~0.3 s of CPU per t_St with the normal mode alone (0.2-0.27 at J <= 1e-3, 0.49 at 1e-2; the
# quick sweep's runs and 10 t_St runs), ~0.5 with all modes (0.48 .. 0.57). So the J = 1e-5
# run alone is ~1.8 h of CPU (normal modes) and ~2.9 h (all modes); each (h0, seed) shears
# 3.1e4 t_St over its 9 J (two thirds of it at J = 1e-5): ~2.6 h (normal) and ~4.4 h (all
# modes). The whole sweep: ~63 h of CPU (9 h0-seed pairs x 7 h) plus 18 packings of ~30 s; on
# a cluster the longest job (J = 1e-5, all modes, 2 threads) takes ~2 h of wall time. Not run
# here.
name: flow-curve
protocol: rate
softdyn: target/release/softdyn     # relative to the repository root, or absolute
# results: results/flow-curve       # the default: results/NAME under snakemake's working directory
n: 1000
kappa: 1.0e-3
preset: fast
seeds: [1, 2, 3]
h0: [1.0e-1, 1.0e-2, 2.0e-3]
# The runs: --shear-rate = 3 pi J, t_max = (1 + t_max_margin) stop_strain / gamma_dot, a row
# every sample_strain (400 rows to strain 2; 200 in the steady window).
J: [1.0e-5, 3.0e-5, 1.0e-4, 3.0e-4, 1.0e-3, 3.0e-3, 1.0e-2, 3.0e-2, 1.0e-1]
# Below J = 3e-3 the runs are sheared massless with the adaptive step (softdyn shear --massless
# --preset adaptive): minutes instead of hours a point (flow-curve-low-J.yaml).
adaptive_below_J: 3.0e-3
# The fits of mu(J) and phi(J) over J <= 1e-3: above it mu jumps to a jammed branch at
# h0 <= 1e-2 (docs/results.md, "The jump"), which the power laws do not describe.
fit_j_max: 1.0e-3
stop_strain: 2
transient_strain: 1
sample_strain: 0.005
t_max_margin: 0.1
# A checkpoint every 50 t_St (the J = 1e-5 runs last 2.1e4 t_St; a killed job loses < 50 t_St).
checkpoint_every: 50
threads: 2
groups:
  # Every mode (sliding and rolling/twist too), near-cubic cell: packings/paper-cubic/,
  # runs/paper-cubic/.
  all_modes:
    scene: tools/workflow/sweeps/paper-cubic-scene.toml
  # The normal mode alone, the paper's own reading (its Sec. V: sliding effectively
  # frictionless): packings/paper-normal/, runs/paper-normal/.
  normal:
    scene: tools/workflow/sweeps/paper-normal-scene.toml
# Per-job resources for a cluster (minutes, MB). A shear job asks for runtime +
# runtime_per_t_st x t_max minutes: 0.015 min per t_St is ~3x the measured all-modes rate at 2
# threads, so the J = 1e-5 runs (t_max 2.3e4 t_St) ask for ~6 h, the J = 1e-1 runs for 11 min.
# A job that runs out of time is resubmitted (profiles/slurm: retries) with twice the runtime
# and resumes from its last checkpoint.
resources:
  prepare: {runtime: 30, mem_mb: 1000}
  shear: {runtime: 10, mem_mb: 1000, runtime_per_t_st: 0.015}
  analyze: {runtime: 10, mem_mb: 1000}
  summary: {runtime: 10, mem_mb: 1000}
  figure: {runtime: 10, mem_mb: 1000}
