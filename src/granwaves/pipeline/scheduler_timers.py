"""One pending re-evaluation timer in Snakemake's job scheduler (applied by the workflow).

Snakemake 9's job scheduler, under its default rate limit (`--max-jobs-per-timespan
100/1s`), starts a `threading.Timer` of the limit's timespan after every scheduling pass,
and the timer's release starts the next pass: every job that ends (each ending releases the
scheduler once more) starts one more such chain that never stops. In the study that grew to
~20 passes a second within minutes (4900 timer threads in 3.5 min), each pass re-evaluating
every waiting job's params and resources: a quarter of a core taken from the DEM runs. A
longer timespan quiets the chains but its timers, not daemons, hold Snakemake's exit for up
to that long. Kept here: at most one pending timer, a daemon, so that a re-evaluation still
comes at the limit's pace and the process ends when the workflow does.
"""

from __future__ import annotations

import threading


def schedule_reevaluation(scheduler, delay: float) -> None:
    """Release `scheduler`'s open-jobs semaphore after `delay` seconds unless a release is
    already pending (Snakemake's JobScheduler._schedule_reevalutation, replaced)."""
    pending = getattr(scheduler, "_granwaves_timer", None)
    if pending is not None and pending.is_alive():
        return
    timer = threading.Timer(delay, scheduler._open_jobs.release)
    timer.daemon = True
    scheduler._granwaves_timer = timer
    timer.start()


def apply() -> bool:
    """Replace the scheduler's re-evaluation with schedule_reevaluation; False (nothing
    changed) where this Snakemake has no such method."""
    try:
        from snakemake.scheduling import job_scheduler
    except ImportError:
        return False
    cls = getattr(job_scheduler, "JobScheduler", None)
    if cls is None or not hasattr(cls, "_schedule_reevalutation"):
        return False
    cls._schedule_reevalutation = schedule_reevaluation
    return True
