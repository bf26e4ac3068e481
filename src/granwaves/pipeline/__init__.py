"""Helpers behind the Snakemake workflow: sweep expansion and canonical run paths
(`sweep`), run-config resolution incl. forced runs and job resources (`resolve`),
dataset assembly from run files (`reduce`) and the `granwaves` subcommands the rules call
(`commands`). Snakemake itself is never imported here, so all of it is testable alone."""
