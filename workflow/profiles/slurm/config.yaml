# SLURM execution (snakemake-executor-plugin-slurm, pinned in envs/requirements.txt): every job is its own
# cluster job with the mem_mb and runtime (minutes) its rule declares under `resources:`; the design points are
# batched by ocp.points_per_job (config), measured against job groups by benchmarks/slurm_batching.py (README,
# "Cluster"). On your cluster change slurm_partition below and either set slurm_account or keep slurm-no-account.
# The light rules (designs, gathers, fits, tables: `localrule: True` in workflow/rules) run on the submitting
# machine instead: each would cost a SLURM round trip on the calibration's critical path for a second of work.
executor: slurm
jobs: 50
keep-going: true
rerun-incomplete: true
latency-wait: 30
# A job killed or lost with its node is submitted again (a solve is deterministic, so a retry gives the same
# numbers); SLURM itself requeues the jobs of a node that stopped answering.
retries: 2
# Without slurmdbd, sacct cannot answer: poll with squeue (otherwise the run waits forever). squeue forgets a
# finished job after the cluster's MinJobAge (300 s by default).
slurm-status-command: squeue
slurm-no-account: true
# The first status check this many seconds after a submission; the executor then waits 10 s longer after every
# check that finds nothing finished (up to 180 s), and comes back to this after one that does.
slurm-init-seconds-before-status-checks: 2
default-resources:
  - slurm_partition=debug
  - mem_mb=1000
  - runtime=10
