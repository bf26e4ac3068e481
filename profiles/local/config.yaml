# `snakemake --profile profiles/local` (what `make reproduce` runs): one workstation.
# Each DEM run is one serial job (RunConfig.threads = 1), so `cores` is the number of runs
# at a time; a killed run resumes from its checkpoint when the workflow is started again.
# No show-failed-logs: a simulate log holds every attempt's progress lines; the workflow's
# progress watcher prints each run's resume, interruption, failure and warning lines instead
# (docs/workflow.md, "Progress and interruptions"), and Snakemake names each failed log.
cores: 2
rerun-incomplete: true
keep-going: true
printshellcmds: false
latency-wait: 5
# Snakemake's default rate limit (100 jobs/1 s) reschedules itself on a 1-s timer after
# every scheduling pass, and every job that ends starts one more such chain: after ~100 jobs
# the scheduler re-plans ~100 times a second and takes a quarter of a core from the runs
# (measured: 4900 timer threads in the first 3.5 min of the study). An hour between
# re-evaluations keeps the chains idle; jobs still start as soon as a core frees.
max-jobs-per-timespan: "1000/1h"
