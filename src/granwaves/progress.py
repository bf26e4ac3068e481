"""A study's progress by cost, its resumes and its warnings, in the terminal.

Snakemake's own progress line counts jobs; a DEM study's jobs differ in cost by orders of
magnitude. This module reads what the study already writes (the plan of the workflow
config, each run's simulate log and whether its run file exists) and says:

- the runs done out of the total, the CPU hours done and left and the expected end time
  with N runs at a time (`study_progress`, `progress_line`);
- each run's resume, interruption and warning lines as they are logged (`notable_lines`);
- a summary of them at the end (`summary_lines`): which runs resumed, which missed their phi
  target, which were interrupted, any other warning.

Cost: each run's planned particle-steps (the workflow planner's `cpu_seconds` at its default
rate), at the rate the run itself measured (the steps/s of its latest progress line), else
at the pooled rate of the runs measured so far, else at the planner's default rate.

`Watcher` runs this in a thread of the Snakemake process (started by the workflow's onstart
hook, stopped with the summary by onsuccess/onerror), so it prints to Snakemake's own output
and ends with it, whether the workflow runs from `make reproduce` or `snakemake -j2`.
`granwaves workflow-progress CONFIG` prints the same from another terminal.
"""

from __future__ import annotations

import math
import re
import sys
import threading
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

#: Where the workflow writes each run's file and simulate log ({root}: the config's
#: results_root; {study}, {path} of the plan): every attempt appends to the first log; the
#: second is Snakemake's, a link to the first (a regular file, one attempt, in workflows
#: older than the first).
RUN_FILE = "{root}/runs/{study}/{path}/run.nc"
LOG_FILES = ("{root}/logs/simulate/{study}/{path}.log.attempts",
             "{root}/logs/simulate/{study}/{path}.log")
#: Seconds between two progress lines of the watcher while runs run (also printed on each
#: run's start and end).
PRINT_EVERY_S = 60.0
#: Seconds between two looks at the logs and run files.
POLL_EVERY_S = 2.0
#: A run whose log has not changed for this long is not counted as running (killed jobs
#: leave no last line; a live run logs a progress line every 10 s and a checkpoint faster).
STALE_AFTER_S = 300.0
PREFIX = "granwaves progress:"

# Lines of `granwaves simulate` (engine/commands.py, engine/run.py) this module reads.
_ATTEMPT_START = re.compile(r"^granwaves simulate: start ")
_STRAIN = re.compile(r"strain ([0-9.]+) of ([0-9.]+)")
_STEPS_PER_S = re.compile(r"([0-9.]+) steps/s")
_RESUMED = re.compile(r"resuming from ")
_INTERRUPTED = re.compile(r"^granwaves simulate: interrupted")
_FAILED = re.compile(r"^granwaves simulate: simulation blew up|^Traceback |^[A-Za-z.]*Error: ")
_WROTE = re.compile(r"^granwaves simulate: wrote ")
_WARNING = re.compile(r"^(WARNING|ERROR|CRITICAL) |\w+Warning: ")
_PHI_MISSED = "PHI TARGET MISSED"


def planner():
    """The workflow planner (plan, particle_steps, ns_per_particle_step, wall_seconds): its
    one import here."""
    from granwaves.pipeline import resolve

    return resolve


@dataclass(frozen=True)
class PlannedRun:
    """One run of the plan and its planned cost."""

    study: str
    path: str
    particle_steps: float     # planned steps x free grains, preparation included
    steps_per_strain: float   # 1 / (shear_rate dt)
    planned_ns: float = 0.0   # the planner's cost per particle-step of this run [ns]

    @property
    def key(self) -> str:
        return f"{self.study}/{self.path}"


def planned_runs(config: Mapping[str, Any]) -> list[PlannedRun]:
    """The runs of a workflow config, in plan order, with their planned particle-steps."""
    resolve = planner()
    runs = []
    for run in resolve.plan(config):
        cfg = run.config  # a forced run's values without tones: the same time step and cost
        runs.append(PlannedRun(run.study, run.path, resolve.particle_steps(cfg),
                               1.0 / (cfg.shear_rate * cfg.time_step),
                               resolve.ns_per_particle_step(cfg)))
    return runs


def rooted(pattern: str, config: Mapping[str, Any]) -> str:
    """A RUN_FILE or LOG_FILES pattern with {root} the config's results root."""
    return pattern.replace("{root}", planner().results_root(config))


def default_ns_per_particle_step(runs: Sequence[PlannedRun]) -> float:
    """The planner's cost per particle-step [ns] of `runs` (weighted by their particle-steps),
    for runs before any is measured."""
    steps = sum(r.particle_steps for r in runs)
    return sum(r.particle_steps * r.planned_ns for r in runs) / steps if steps > 0 else 0.0


@dataclass(frozen=True)
class Attempt:
    """What the last attempt of `granwaves simulate` in a run's log says."""

    strain_done: float | None = None       # latest logged strain (progress or interruption)
    strain_total: float | None = None      # the run's total strain (preparation included)
    steps_per_second: float | None = None  # the run's measured rate, this attempt
    resumed: str | None = None             # the resume line
    warnings: tuple[str, ...] = ()
    end: str | None = None                 # the line that ended it: wrote, interrupted, failed

    @property
    def interrupted(self) -> bool:
        return self.end is not None and bool(_INTERRUPTED.search(self.end))

    @property
    def ended(self) -> bool:
        return self.end is not None


def last_attempt(log_text: str) -> Attempt:
    """The last attempt in a simulate log (attempts start with simulate's start line; a
    restart appends to the log)."""
    lines = log_text.splitlines()
    starts = [i for i, line in enumerate(lines) if _ATTEMPT_START.search(line)]
    lines = lines[starts[-1]:] if starts else lines
    done = total = rate = resumed = end = None
    warnings = []
    for line in lines:
        if m := _STRAIN.search(line):
            done, total = float(m.group(1)), float(m.group(2))
        if m := _STEPS_PER_S.search(line):
            rate = float(m.group(1))
        if _RESUMED.search(line):
            resumed = line
        if _WARNING.search(line):
            warnings.append(line)
        if _WROTE.search(line) or _INTERRUPTED.search(line) or _FAILED.search(line):
            end = line
    if end is not None and _INTERRUPTED.search(end) and not _STRAIN.search(end):
        done = 0.0  # interrupted before its first checkpoint: a rerun starts over
    return Attempt(done, total, rate, resumed, tuple(warnings), end)


def notable_lines(lines: Sequence[str]) -> list[str]:
    """The lines of a simulate log that a user must see: resumes, interruptions, failures
    and warnings."""
    return [line for line in lines
            if _RESUMED.search(line) or _INTERRUPTED.search(line) or _FAILED.search(line)
            or _WARNING.search(line)]


@dataclass(frozen=True)
class RunStatus:
    run: PlannedRun
    done: bool                 # its run file exists
    running: bool
    attempt: Attempt | None    # None: no log yet
    scheduled: bool = True     # this invocation runs it if not done (targets may leave it)


def log_path(run: PlannedRun, log_files: Sequence[str]) -> Path:
    """The first of the log patterns that exists for this run (else the first)."""
    paths = [Path(f.format(study=run.study, path=run.path)) for f in log_files]
    return next((p for p in paths if p.exists()), paths[0])


class LogReader:
    """Each run's log: its complete lines, last attempt and mtime, re-read only when the file
    changed (a study's logs grow by a line per running run every 10 s)."""

    def __init__(self, log_files: Sequence[str]):
        self.log_files = tuple(log_files)
        self._cache: dict[str, tuple[tuple, float, list[str], Attempt]] = {}

    def read(self, run: PlannedRun) -> tuple[float, list[str], Attempt] | None:
        """(mtime [epoch s], complete lines, last attempt), or None without a log."""
        path = log_path(run, self.log_files)
        try:
            st = path.stat()
            key = (str(path), st.st_mtime_ns, st.st_size)
            cached = self._cache.get(run.key)
            if cached is None or cached[0] != key:
                text = path.read_text(errors="replace")
                text = text[:text.rfind("\n") + 1]  # a line being written is read next time
                cached = (key, st.st_mtime, text.splitlines(), last_attempt(text))
                self._cache[run.key] = cached
        except FileNotFoundError:
            return None
        return cached[1:]


def read_status(run: PlannedRun, logs: LogReader, run_file: str, *,
                now: float | None = None, since: float = -math.inf,
                scheduled: bool = True) -> RunStatus:
    """A run's status from its files. Running: not done, its last attempt has not ended and
    its log changed within STALE_AFTER_S and after `since` [epoch s]."""
    now = time.time() if now is None else now
    done = Path(run_file.format(study=run.study, path=run.path)).exists()
    log = logs.read(run)
    if log is None:
        return RunStatus(run, done, False, None, scheduled)
    mtime, _, attempt = log
    running = (not done and not attempt.ended and mtime >= since
               and now - mtime < STALE_AFTER_S)
    return RunStatus(run, done, running, attempt, scheduled)


@dataclass(frozen=True)
class StudyProgress:
    runs_total: int
    runs_done: int
    runs_running: int
    runs_unscheduled: int         # not done and left out of this invocation: not counted below
    cpu_hours_done: float
    cpu_hours_left: float
    ns_per_particle_step: float   # rate of the runs not measured yet [ns]
    runs_measured: int            # runs whose logs gave that rate (0: the default rate)
    jobs: int                     # runs at a time
    end_time: float               # expected end [epoch s]


def _measured_seconds(status: RunStatus) -> tuple[float, float] | None:
    """(CPU seconds done, CPU seconds of the whole run) at the run's own measured rate."""
    a = status.attempt
    if a is None or not a.steps_per_second or a.strain_total is None:
        return None
    per_strain = status.run.steps_per_strain / a.steps_per_second
    total = a.strain_total * per_strain
    done = total if status.done else min(a.strain_done or 0.0, a.strain_total) * per_strain
    return done, total


def study_progress(statuses: Sequence[RunStatus], jobs: int, now: float,
                   default_ns: float) -> StudyProgress:
    """Runs done, CPU hours done and left, and the expected end with `jobs` runs at a time.

    A run measured (its log has a progress line) costs its strains at its own rate; the
    others cost their planned particle-steps at the pooled rate of the measured ones (total
    seconds over total planned particle-steps), else at default_ns [ns per particle-step].
    End: the running runs go on, each in its own slot; the runs left start in plan order,
    each in the first slot free (at least `jobs` slots); interruptions are not foreseen.
    """
    if jobs < 1:
        raise ValueError(f"jobs: {jobs!r}; allowed: an integer >= 1 (runs at a time)")
    measured = [_measured_seconds(s) for s in statuses]
    pooled_steps = sum(s.run.particle_steps for s, m in zip(statuses, measured, strict=True)
                       if m)
    rate = (sum(m[1] for m in measured if m) / pooled_steps if pooled_steps > 0
            else default_ns * 1e-9)
    done_s = left_s = 0.0
    running_left, pending = [], []
    for s, m in zip(statuses, measured, strict=True):
        if not (s.done or s.running or s.scheduled):
            continue
        planned = s.run.particle_steps * rate
        done, total = m or (planned if s.done else 0.0, planned)
        done_s += done
        left_s += total - done
        if s.running:
            running_left.append(total - done)
        elif not s.done:
            pending.append(total - done)
    return StudyProgress(
        runs_total=len(statuses), runs_done=sum(s.done for s in statuses),
        runs_running=len(running_left),
        runs_unscheduled=sum(not (s.done or s.running or s.scheduled) for s in statuses),
        cpu_hours_done=done_s / 3600.0,
        cpu_hours_left=left_s / 3600.0, ns_per_particle_step=rate * 1e9,
        runs_measured=sum(m is not None for m in measured), jobs=jobs,
        end_time=now + planner().wall_seconds(pending, jobs, running_left))


def progress_line(p: StudyProgress, now: float) -> str:
    """One line: runs, CPU hours done and left, the rate used, the expected end."""
    source = (f"measured on {p.runs_measured} run{'s' * (p.runs_measured != 1)}"
              if p.runs_measured else "planner default, no run measured yet")
    end = time.strftime("%Y-%m-%d %H:%M", time.localtime(p.end_time))
    unscheduled = (f", {p.runs_unscheduled} not in this invocation's targets"
                   if p.runs_unscheduled else "")
    return (f"{PREFIX} {p.runs_done} of {p.runs_total} runs done, {p.runs_running} running"
            f"{unscheduled}; "
            f"{p.cpu_hours_done:.3g} of {p.cpu_hours_done + p.cpu_hours_left:.3g} CPU-hours "
            f"done, {p.cpu_hours_left:.3g} left ({p.ns_per_particle_step:.1f} ns per "
            f"particle-step, {source}); expected end {end} (in "
            f"{_duration(p.end_time - now)}) with {p.jobs} run{'s' * (p.jobs != 1)} at a time")


def summary_lines(statuses: Sequence[RunStatus]) -> list[str]:
    """The study's resumes, missed phi targets, interruptions, failures and other warnings,
    from each run's last attempt."""
    lines, done = [], sum(s.done for s in statuses)
    lines.append(f"{PREFIX} summary: {done} of {len(statuses)} runs done")
    for label, pick in (
        ("resumed from a checkpoint", lambda a: [a.resumed] if a.resumed else []),
        ("missed its phi target", lambda a: [w.partition(f"{_PHI_MISSED}: ")[2].split(";")[0]
                                             or w for w in a.warnings if _PHI_MISSED in w]),
        ("warning", lambda a: [w for w in a.warnings if _PHI_MISSED not in w]),
    ):
        for s in statuses:
            for line in pick(s.attempt) if s.attempt else []:
                lines.append(f"{PREFIX}   {label}: {s.run.key}: {line}")
    stopped = [s for s in statuses if not s.done and s.attempt and s.attempt.ended
               and not _WROTE.search(s.attempt.end)]
    for s in stopped:
        label = "interrupted" if s.attempt.interrupted else "failed"
        lines.append(f"{PREFIX}   {label}: {s.run.key}: {s.attempt.end}")
    if any(s.attempt.interrupted for s in stopped):
        lines.append(f"{PREFIX}   to resume: run the same command again (make reproduce, or "
                     "snakemake with the same options); runs with a checkpoint go first")
    return lines


# Slack on `since` for a log written just after the start (a kernel tick is <= 10 ms).
MTIME_SLACK_S = 0.05


class Watcher:
    """Progress, notable log lines and the end summary of a workflow, from a thread.

    config: the workflow config; run_file, log_files: patterns with {study} and {path} (the
    simulate rule's output and logs; default RUN_FILE and LOG_FILES under the config's
    results root); stream: where to print (None: sys.stderr).
    """

    def __init__(self, config: Mapping[str, Any], *, run_file: str | None = None,
                 log_files: Sequence[str] | None = None, stream: TextIO | None = None,
                 every: float = PRINT_EVERY_S, poll: float = POLL_EVERY_S):
        self.config = config
        self.run_file = run_file or rooted(RUN_FILE, config)
        self.logs = LogReader(log_files or [rooted(f, config) for f in LOG_FILES])
        self.stream, self.every, self.poll = stream, every, poll
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None

    def start(self, jobs: int, scheduled: set[str] | None = None) -> None:
        """Print the progress now and start the thread; jobs: runs at a time; scheduled:
        keys (study/path) of the runs this invocation simulates (None: every run not done)."""
        self.jobs, self.scheduled = jobs, scheduled
        self.runs = planned_runs(self.config)
        self.default_ns = default_ns_per_particle_step(self.runs)
        # file mtimes come from the kernel's coarse clock, up to a tick behind time.time()
        self.since = time.time() - MTIME_SLACK_S
        # lines already in the logs were shown by an earlier invocation: only new ones
        self.seen = {r.key: len(self._log_lines(r)) for r in self.runs}
        self.statuses = self._statuses()
        self._print_progress()
        self._thread = threading.Thread(target=self._loop, name="granwaves-progress",
                                        daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """Stop the thread, then print the last lines, the progress and the summary."""
        if self._thread is None:
            return
        self._stop.set()
        self._thread.join()
        self._thread = None
        self._look()
        line = self._progress()
        if line != self._last_progress:
            self._print(line)
        for line in summary_lines(self.statuses):
            self._print(line)

    def _loop(self) -> None:
        last = time.monotonic()
        while not self._stop.wait(self.poll):
            changed = self._look()
            running = any(s.running for s in self.statuses)  # else nothing moves: quiet
            if changed or (running and time.monotonic() - last >= self.every):
                self._print_progress()
                last = time.monotonic()

    def _look(self) -> bool:
        """Print new notable log lines and runs started or ended; True if any run did."""
        new = self._statuses()
        changed = False
        for old, now in zip(self.statuses, new, strict=True):
            key = now.run.key
            event = ("started" if now.running and not old.running else
                     "finished" if now.done and not old.done else
                     "stopped" if old.running and not now.running else None)
            if event == "started":
                self._print(f"{PREFIX} {event} {key}")
            lines = self._log_lines(now.run)
            if len(lines) < self.seen[key]:  # rewritten, not appended to
                self.seen[key] = 0
            for line in notable_lines(lines[self.seen[key]:]):
                self._print(f"{PREFIX} {key}: {line}")
            self.seen[key] = len(lines)
            if event and event != "started":
                self._print(f"{PREFIX} {event} {key}")
            changed = changed or event is not None
        self.statuses = new
        return changed

    def _statuses(self) -> list[RunStatus]:
        now = time.time()
        return [read_status(r, self.logs, self.run_file, now=now, since=self.since,
                            scheduled=self.scheduled is None or r.key in self.scheduled)
                for r in self.runs]

    def _log_lines(self, run: PlannedRun) -> list[str]:
        log = self.logs.read(run)
        return [] if log is None else log[1]

    def _progress(self) -> str:
        now = time.time()
        return progress_line(study_progress(self.statuses, self.jobs, now, self.default_ns),
                             now)

    def _print_progress(self) -> None:
        self._last_progress = self._progress()
        self._print(self._last_progress)

    def _print(self, line: str) -> None:
        print(line, file=self.stream or sys.stderr, flush=True)


def _duration(seconds: float) -> str:
    s = max(0, int(round(seconds)))
    return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else f"{s // 60}m{s % 60:02d}s"


def register(sub) -> None:
    p = sub.add_parser("workflow-progress", help="a workflow's progress by cost, its "
                       "resumes and warnings (from the plan, the logs and the run files)")
    p.add_argument("config", help="workflow YAML (config/config.yaml)")
    p.add_argument("-j", "--jobs", type=int, default=2, help="runs at a time (default 2)")
    p.add_argument("--run-file", help="run file pattern with {study} and {path} (default "
                   f"{RUN_FILE}, {{root}} the config's results_root)")
    p.add_argument("--log-file", action="append", dest="log_files", metavar="PATTERN",
                   help="simulate log pattern, the first that exists is read; repeatable "
                        f"(default {' then '.join(LOG_FILES)})")
    p.set_defaults(func=_progress_command)


def _progress_command(args) -> int:
    from granwaves.pipeline.workflow_config import naming_file, read_workflow_config

    with naming_file(args.config):
        config = read_workflow_config(args.config)
        runs = planned_runs(config)
    now = time.time()
    logs = LogReader(args.log_files or [rooted(f, config) for f in LOG_FILES])
    run_file = args.run_file or rooted(RUN_FILE, config)
    statuses = [read_status(r, logs, run_file, now=now) for r in runs]
    print(progress_line(study_progress(statuses, args.jobs, now,
                                       default_ns_per_particle_step(runs)), now))
    print("\n".join(summary_lines(statuses)))
    return 0
