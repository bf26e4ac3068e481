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
