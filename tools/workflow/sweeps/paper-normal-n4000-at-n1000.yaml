# The N = 1000 baseline of paper-normal-n4000.yaml, with the same code, numerics and seeds (the
# stored N = 1000 normal-mode sweep, data/results/paper-normal/, is older and keeps no series):
# given after that file, it changes only the size and the sweep's name.
#
#   snakemake -s tools/workflow/Snakefile --configfile tools/workflow/sweeps/paper-normal-n4000.yaml \
#       tools/workflow/sweeps/paper-normal-n4000-at-n1000.yaml --config threads=1 --cores 2
#
name: paper-normal-n4000-at-n1000
n: 1000
