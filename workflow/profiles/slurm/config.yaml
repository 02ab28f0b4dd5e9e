# SLURM execution: each job (one design point, one trial) is its own cluster job.
# Needs snakemake-executor-plugin-slurm (pip install snakemake-executor-plugin-slurm==2.8.0).
# Without slurmdbd, sacct cannot answer: poll with squeue instead (otherwise the run waits forever).
executor: slurm
jobs: 50
keep-going: true
rerun-incomplete: true
latency-wait: 30
slurm-status-command: squeue
slurm-no-account: true
slurm-init-seconds-before-status-checks: 5
default-resources:
  - slurm_partition=debug
  - mem_mb=1000
  - runtime=10
