# Slurm profile: the same workflow, each job submitted with sbatch by the executor plugin
# snakemake-executor-plugin-slurm (install it beside Snakemake, in the venv on the login node:
#   pip install -r tools/workflow/requirements-slurm.txt
# ). Run snakemake on the login node (inside tmux/screen: it stays up while jobs run):
#
#   snakemake -s tools/workflow/Snakefile --configfile tools/workflow/sweeps/paper.yaml \
#       --workflow-profile tools/workflow/profiles/slurm
#
# The results folder, the softdyn binary and the venv must be on a file system that the
# compute nodes share with the login node (build softdyn there, or on a node of the same
# architecture). Flags on the command line win over these; but --default-resources on the
# command line replaces the whole default-resources block below (give every key again there),
# so set the account here, or per rule with --set-resources RULE:slurm_account=myproject.
# Checked on a one-node Slurm 22.05 by tools/workflow/slurm-check.sh (docs/workflow.md).
executor: slurm
jobs: 100                 # at most this many jobs queued or running at once
latency-wait: 60          # seconds to wait for outputs to show up on the shared file system
keep-going: true          # one failed run does not stop the independent others
rerun-incomplete: true    # redo jobs whose node died (shear resumes from its checkpoint)
retries: 2                # resubmit a failed job twice; a shear job that hit its time limit
                          # resumes from its last checkpoint and asks for attempt x runtime
printshellcmds: true
# Job states come from sacct, which needs Slurm accounting (slurmdbd); without it:
# slurm-status-command: squeue
# The first status poll comes 40 s after a submission, then every 40 s (+10 s per poll that
# finds nothing finished, at most 180 s): each stage of the workflow waits ~40 s or more.
# slurm-init-seconds-before-status-checks: 40
# Every job's resources. The Snakefile sets runtime (minutes), mem_mb and threads (sbatch
# --cpus-per-task) of each rule from the sweep file's `resources:` and `threads:`; these fill in
# whatever a rule does not set. Account: set it (uncomment and edit): the pinned plugin 2.8.0
# cannot guess it (its `sacct ... | tail -1` runs without a shell: "sacct: invalid option --
# '1'") and submits without -A, which only works where Slurm picks a default account itself.
# Partition: left out, the cluster's default partition.
default-resources:
  runtime: 60
  mem_mb: 1000
  # slurm_account: "myproject"
  # slurm_partition: "compute"
# Per-rule overrides, without touching the Snakefile or the sweep file, for example:
# set-resources:
#   shear:
#     slurm_partition: "long"
#     runtime: 2880
