# The N = 1000 baseline of paper-normal-n4000.yaml, with the same code, numerics and seeds (the
# stored N = 1000 normal-mode sweep, data/results/paper-normal/, is older and keeps no series):
# given after that file, it changes the size and the sweep's name, and adds one group.
#
#   snakemake -s tools/workflow/Snakefile --configfile tools/workflow/sweeps/paper-normal-n4000.yaml \
#       tools/workflow/sweeps/paper-normal-n4000-at-n1000.yaml --config threads=1 --cores 2
#
name: paper-normal-n4000-at-n1000
n: 1000
groups:
  # Strain or time at the Hertz end? At h0 = 1e-3 the rate's rise comes at gamma ~ 0.06 and its
  # 90 % at ~22 t_St, about as at 8e-4 (30) and 2e-3 (30) although t_sep goes 41, 27, 8.3. If the
  # transition waits for a strain, the step stress moves it like the creep rate; if for a time,
  # it does not. The packings at 1e-3 are the hertz group's (one per h0 and seed).
  tau_hertz:
    h0: [8.0e-4, 1.0e-3]
    tau: [0.3, 0.5, 0.7, 1.0]
    figures: [gamma_overlay]
    figure_seeds: [1]
  # Where the transition changes character, from time-controlled (1e-3: tau-independent) to
  # strain-controlled (2e-3: halving from tau = 0.5 to 1): tau = 0.5 and 1 between them.
  tau_crossover:
    h0: [1.5e-3, 2.0e-3]
    tau: [0.5, 1.0]
    figures: []
