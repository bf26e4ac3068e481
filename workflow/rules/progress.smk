# The study's progress by cost, each run's resume and warning lines, and a summary of them
# at the end, in Snakemake's own output (granwaves.progress; docs/workflow.md, "Progress and
# interruptions"). The watcher is a thread of this process: it ends with Snakemake. Before
# it starts, the engine is compiled once for the runs to come.
import subprocess

from granwaves.progress import Watcher

PROGRESS = Watcher(config, run_file=rules.simulate.output.run,
                   log_files=(rules.simulate.params.attempts, rules.simulate.log[0]))


def runs_at_a_time():
    """One per core here (each run is serial), capped by -j N where a profile gives the cores
    (make's JOBS=N: `-j1` with profiles/local's `cores: 2` runs one job at a time); one per
    job on a cluster."""
    if not workflow.local_exec:
        return workflow.nodes
    jobs = workflow.nodes
    return min(workflow.cores, jobs) if isinstance(jobs, int) and jobs > 0 else workflow.cores


def compile_engine(scheduled):
    """Here, compile the engine once before the first runs start: else each of the first -j
    runs compiles the same kernels beside the others (seconds of CPU and ~100 MB more peak
    memory per run; BENCHMARKS.md). A failure is only reported: each run then compiles."""
    if not scheduled or not workflow.local_exec:
        return
    try:
        failed = subprocess.run(["granwaves", "workflow-compile"], check=False).returncode
    except OSError as err:  # no granwaves on PATH: the runs will say so themselves
        failed = err
    if failed:
        print(f"granwaves workflow-compile failed ({failed}); each run compiles the engine "
              "itself", file=sys.stderr)


onstart:
    scheduled = {f"{job.wildcards.study}/{job.wildcards.path}"
                 for job in workflow.dag.needrun_jobs() if job.rule.name == "simulate"}
    compile_engine(scheduled)
    PROGRESS.start(jobs=runs_at_a_time(), scheduled=scheduled)


onsuccess:
    PROGRESS.stop()


onerror:
    PROGRESS.stop()
