# Snakemake profile for a SLURM cluster: the same workflow, the same rules.
#
#   pip install -e ".[slurm]"            # snakemake-executor-plugin-slurm, an optional extra
#   export HANDRIM_SLURM_ACCOUNT=my_account HANDRIM_SLURM_PARTITION=compute
#   snakemake --workflow-profile workflow/profiles/slurm
#
# Each rule declares `threads`, `mem_mb` and `runtime` (minutes) in its rule file (the sweep's
# solve rules take theirs from the config's sweep.resources); cheap gathering/plotting rules are
# `localrules` and run on the submit host. `set-resources` below overrides a rule's values for
# this cluster without touching the rules. Environment variables in this file are expanded by
# Snakemake when the profile is read. A dry run (`-n`) builds the job graph without a cluster.
executor: slurm
jobs: 64
cores: 2                      # cores used by local rules on the submit host
latency-wait: 60              # shared filesystems can be slow to show outputs
retries: 1
rerun-incomplete: true
printshellcmds: true
default-resources:
  slurm_account: "'$HANDRIM_SLURM_ACCOUNT'"
  slurm_partition: "'$HANDRIM_SLURM_PARTITION'"
  runtime: 30
  mem_mb: 2000
# The seat sweep's row jobs are short (seconds to a minute each on one core): submit them four to
# a SLURM job so that scheduling latency does not dominate (Snakemake sizes the group job's cores,
# memory and runtime from its members). Remove these two entries for one SLURM job per row.
groups:
  - sweep_row=sweep_rows
group-components:
  - sweep_rows=4
# set-resources:              # e.g. a longer limit for the predictive solves on a slow partition
#   predictive_solve:
#     runtime: 60
