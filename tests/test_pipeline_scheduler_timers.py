"""The workflow's one-timer scheduler re-evaluation (granwaves.pipeline.scheduler_timers)."""

import threading
import time

from granwaves.pipeline import scheduler_timers


class _Scheduler:
    def __init__(self):
        self._open_jobs = threading.Semaphore(0)


def test_one_pending_daemon_timer_releases_the_scheduler_once():
    s = _Scheduler()
    for _ in range(50):  # fifty scheduling passes before the timer fires
        scheduler_timers.schedule_reevaluation(s, 0.2)
    assert s._granwaves_timer.daemon  # never holds up the process's exit
    assert s._open_jobs.acquire(timeout=2)  # released once...
    time.sleep(0.3)
    assert not s._open_jobs.acquire(blocking=False)  # ...and only once: no chains pile up
    scheduler_timers.schedule_reevaluation(s, 0.05)  # a new pass after it fired: a new timer
    assert s._open_jobs.acquire(timeout=2)


def test_it_replaces_snakemakes_reevaluation():
    from snakemake.scheduling import job_scheduler

    assert scheduler_timers.apply()
    assert job_scheduler.JobScheduler._schedule_reevalutation is \
        scheduler_timers.schedule_reevaluation
