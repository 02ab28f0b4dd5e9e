# Local execution (make reproduce): all cores, keep going past a failed job so independent solves finish,
# and show why each job runs.
cores: all
keep-going: true
rerun-incomplete: true
show-failed-logs: true
printshellcmds: true
default-resources:
  - mem_mb=1000
  - runtime=10
