"""The workflow's plan and glue (docs/workflow.md): what the Snakemake rules import and call.

    sweep.py     sweep groups expanded into points
    resolve.py   the plan: one validated Run per job (forced runs' tones from their
                 reference, job resources)
    recorded.py  a run on disk is reused only if its recorded config is the planned one
    dry_run.py   the runs a Snakemake dry run schedules, read from its output (make plan)
    commands.py  the `granwaves workflow-*` subcommands the rules call, each wiring files to a
                 function of granwaves.datasets (or of this package)

The science of the datasets lives in granwaves.datasets, the analysis of one run in
granwaves.analysis.per_run. Snakemake itself is never imported here, so all of it is
testable alone.
"""
