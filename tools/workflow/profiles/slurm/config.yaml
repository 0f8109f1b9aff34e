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
# architecture). Flags on the command line win over these, for instance
#   --default-resources slurm_account=myproj slurm_partition=compute
executor: slurm
jobs: 100                 # at most this many jobs queued or running at once
latency-wait: 60          # seconds to wait for outputs to show up on the shared file system
keep-going: true          # one failed run does not stop the independent others
rerun-incomplete: true    # redo jobs whose node died (shear resumes from its checkpoint)
retries: 2                # resubmit a failed job twice; a shear job that hit its time limit
                          # resumes from its last checkpoint and asks for attempt x runtime
printshellcmds: true
# Every job's resources. The Snakefile sets runtime (minutes), mem_mb and threads (sbatch
# --cpus-per-task) of each rule from the sweep file's `resources:` and `threads:`; these fill in
# whatever a rule does not set. Account and partition: leave them out to use Slurm's default
# partition and the account the plugin finds for you (sacctmgr), or set them here.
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
