# Local profile: the workflow on this machine, one process per core.
#
#   snakemake -s tools/workflow/Snakefile --configfile tools/workflow/sweeps/paper.yaml \
#       --workflow-profile tools/workflow/profiles/local
#
# Any flag on the command line wins over these (for instance --cores 16).
cores: 2                  # all cores of the machine; each softdyn job asks for `threads` of them
printshellcmds: true      # show each softdyn command line
keep-going: true          # one failed run does not stop the independent others
rerun-incomplete: true    # a run killed with the machine is redone (shear resumes its checkpoint)
show-failed-logs: true    # print the softdyn log of a failed job
