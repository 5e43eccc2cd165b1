# Snakemake profile for a SLURM cluster: the same workflow, the same rules.
#
#   pip install -e ".[slurm]"
#   export HANDRIM_SLURM_ACCOUNT=my_account HANDRIM_SLURM_PARTITION=compute
#   snakemake --workflow-profile workflow/profiles/slurm
#
# Each rule declares `threads`, `mem_mb` and `runtime` (minutes); cheap plotting/gathering rules
# are `localrules` and run on the submit host. Environment variables in this file are expanded
# by Snakemake when the profile is read.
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
