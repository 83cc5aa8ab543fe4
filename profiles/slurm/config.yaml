# Cluster execution with the SLURM executor plugin:
#   pip install snakemake-executor-plugin-slurm
#   snakemake --profile profiles/slurm all
# Simulations go to SLURM (one core each); metrics, claims and figures are localrules
# (cheap) and run on the submitting node. Set your account/partition below or with
# --default-resources slurm_account=... slurm_partition=...
executor: slurm
jobs: 50
latency-wait: 60
retries: 1
rerun-incomplete: true
printshellcmds: true
default-resources:
  runtime: 20          # minutes; a production run takes seconds to a minute
  mem_mb: 1000
  cpus_per_task: 1
  # slurm_account: "my_account"
  # slurm_partition: "my_partition"
set-resources:
  simulate_field:
    runtime: 30
    mem_mb: 2000
