# `snakemake --profile profiles/slurm` on a Slurm cluster (snakemake-executor-plugin-slurm,
# Snakemake 9). Per-job resources come from the rules themselves: each simulate job asks for
# `runtime` [min] estimated from its steps x grains (granwaves.pipeline.resolve.runtime_minutes)
# and `mem_mb` from its record size; add `slurm_account` / `slurm_partition` below (or with
# --default-resources) as your site requires. The run_config rules stay on the submit host.
executor: slurm
jobs: 100
rerun-incomplete: true
keep-going: true
show-failed-logs: true
latency-wait: 60
max-status-checks-per-second: 1
default-resources:
  mem_mb: 1000
  runtime: 30
