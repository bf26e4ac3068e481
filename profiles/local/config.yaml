# `snakemake --profile profiles/local` (what `make reproduce` runs): one workstation.
# Each DEM run is one serial job (RunConfig.threads = 1), so `cores` is the number of runs
# at a time; a killed run resumes from its checkpoint when the workflow is started again.
cores: 2
rerun-incomplete: true
keep-going: true
show-failed-logs: true
printshellcmds: false
latency-wait: 5
