# Snakemake profile for a SLURM cluster (snakemake-executor-plugin-slurm).
#   snakemake --profile profiles/slurm                       # full campaign
#   snakemake --profile profiles/slurm --configfile config/ci.yaml
# Set your account/partition below or with --default-resources slurm_account=... slurm_partition=...
executor: slurm
jobs: 32                      # SLURM jobs in flight at once
latency-wait: 60              # [s] shared-filesystem latency before an output counts as missing
rerun-incomplete: true        # a killed shear job restarts (and resumes from its checkpoint)
retries: 1
printshellcmds: true
default-resources:
  runtime: 15                 # [min] wall time per job
  mem_mb: 2000                # [MB]
  cpus_per_task: 1
  # slurm_account: myaccount
  # slurm_partition: compute
set-threads:
  engine: 4
set-resources:
  engine:
    runtime: 60               # cold build ~16 min on 2 cores
    mem_mb: 4000
    cpus_per_task: 4
  templates:
    runtime: 5
    mem_mb: 1000
  pack:
    runtime: 60               # settling + consolidation of one specimen
    mem_mb: 2000
  shear:
    runtime: 120              # one 3 s shear run: ~1 min (large) to ~11 min (small) on this kind of core
    mem_mb: 2000
  run_tables:
    runtime: 10
    mem_mb: 2000
  aggregate:
    runtime: 10
    mem_mb: 4000
  figures:
    runtime: 15
    mem_mb: 4000
  metrics:
    runtime: 5
    mem_mb: 2000
  report:
    runtime: 5
    mem_mb: 2000
