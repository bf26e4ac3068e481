# The study's progress by cost, each run's resume and warning lines, and a summary of them
# at the end, in Snakemake's own output (granwaves.progress; docs/workflow.md, "Progress and
# interruptions"). The watcher is a thread of this process: it ends with Snakemake.
from granwaves.progress import Watcher

PROGRESS = Watcher(config, run_file=rules.simulate.output.run,
                   log_files=(rules.simulate.params.attempts, rules.simulate.log[0]))


onstart:
    # runs at a time: one per core here (each run is serial), one per job on a cluster
    PROGRESS.start(jobs=workflow.cores if workflow.local_exec else workflow.nodes,
                   scheduled={f"{job.wildcards.study}/{job.wildcards.path}"
                              for job in workflow.dag.needrun_jobs()
                              if job.rule.name == "simulate"})


onsuccess:
    PROGRESS.stop()


onerror:
    PROGRESS.stop()
