"""A study's progress, resumes and warnings in the terminal (granwaves.progress), and a run
that stops cleanly on SIGINT/SIGTERM and resumes (granwaves simulate), down to Snakemake's
own output on a tiny real study (docs/workflow.md, "Progress and interruptions")."""

from __future__ import annotations

import io
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from engine_states import EARLIER_NUMERICS

from granwaves.config import RunConfig
from granwaves.engine.checkpoint import load_checkpoint
from granwaves.engine.schedule import make_schedule
from granwaves.io import checkpoint_path
from granwaves.progress import (
    Attempt,
    PlannedRun,
    RunStatus,
    Watcher,
    last_attempt,
    notable_lines,
    planned_runs,
    planner,
    progress_line,
    study_progress,
    summary_lines,
)

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
WAIT_S = 120.0  # longest wait for a checkpoint (a cold numba compile included)

# --- the progress computation on synthetic plans and logs --------------------------------

SPS = 1000.0  # steps per strain of every synthetic run


def _run(name: str, particle_steps: float) -> PlannedRun:
    return PlannedRun("spontaneous", f"phi~{name}", particle_steps, SPS)


def _measured(done: float, total: float, steps_per_s: float) -> Attempt:
    return Attempt(strain_done=done, strain_total=total, steps_per_second=steps_per_s)


def _study() -> list[RunStatus]:
    """A done (200 s at its rate), B running a quarter through (400 s in all), C and D not
    started (2e10 and 1e10 planned particle-steps), E outside the targets."""
    return [RunStatus(_run("a", 1e10), True, False, _measured(100, 100, 500)),
            RunStatus(_run("b", 1e10), False, True, _measured(25, 100, 250)),
            RunStatus(_run("c", 2e10), False, False, None),
            RunStatus(_run("d", 1e10), False, False, None),
            RunStatus(_run("e", 5e10), False, False, None, scheduled=False)]


@pytest.mark.parametrize("jobs, end_s", [(1, 1200.0), (2, 600.0), (3, 600.0)])
def test_progress_counts_cost_at_measured_rates(jobs, end_s):
    p = study_progress(_study(), jobs, now=1000.0, default_ns=5.0)
    assert (p.runs_total, p.runs_done, p.runs_running, p.runs_unscheduled) == (5, 1, 1, 1)
    # pooled rate: (200 s + 400 s) / (1e10 + 1e10) particle-steps = 30 ns
    assert p.ns_per_particle_step == pytest.approx(30.0) and p.runs_measured == 2
    # done: A 200 s + B 100 s; left: B 300 s + C 600 s + D 300 s (E is not counted)
    assert p.cpu_hours_done == pytest.approx(300.0 / 3600)
    assert p.cpu_hours_left == pytest.approx(1200.0 / 3600)
    # -j1: 300 + 600 + 300; -j2: B's slot then D (600), C in the free slot (600);
    # -j3: C and D each in a free slot, C the longest (600)
    assert p.end_time == pytest.approx(1000.0 + end_s)


def test_progress_uses_the_default_rate_before_any_measurement():
    statuses = [RunStatus(_run("c", 2e10), False, False, None),
                RunStatus(_run("d", 1e10), False, False, Attempt(resumed="x"))]
    p = study_progress(statuses, 2, now=0.0, default_ns=20.0)
    assert p.runs_measured == 0 and p.ns_per_particle_step == pytest.approx(20.0)
    assert p.cpu_hours_done == 0.0
    assert p.cpu_hours_left == pytest.approx(600.0 / 3600)  # 400 s + 200 s
    assert p.end_time == pytest.approx(400.0)
    with pytest.raises(ValueError, match="jobs"):
        study_progress(statuses, 0, now=0.0, default_ns=20.0)


def test_progress_line_states_runs_hours_rate_and_end():
    now = 1_700_000_000.0
    line = progress_line(study_progress(_study(), 2, now, 5.0), now)
    assert "1 of 5 runs done, 1 running, 1 not in this invocation's targets" in line
    assert "0.0833 of 0.417 CPU-hours done, 0.333 left" in line
    assert "30.0 ns per particle-step, measured on 2 runs" in line
    end = time.strftime("%Y-%m-%d %H:%M", time.localtime(now + 600))
    assert f"expected end {end} (in 10m00s) with 2 runs at a time" in line


def test_planned_particle_steps_are_the_planners_cost():
    config = yaml.safe_load((REPO / "config" / "test.yaml").read_text())
    resolve = planner()
    runs = planned_runs(config)
    planned = resolve.plan(config)
    assert [r.key for r in runs] == [f"{r.study}/{r.path}" for r in planned]
    for run, p in zip(runs, planned, strict=True):
        assert run.particle_steps * run.planned_ns * 1e-9 == pytest.approx(
            resolve.cpu_seconds(p.config))
        assert run.steps_per_strain == pytest.approx(
            make_schedule(p.config).steps_per_strain)


FIRST = """\
granwaves simulate: start c.yaml -> run.nc at 2026-01-01 10:00:00
granwaves simulate: transient, strain 12.00 of 100.00 (12.0 %), 900 steps/s (20.0 ns/particle-step), time left 1m37s
WARNING granwaves.engine: checkpoint run.nc.checkpoint.npz has state layout 1, this engine 2
granwaves simulate: interrupted by SIGTERM; kept run.nc.checkpoint.npz at strain 10.00 of 100.00 (transient); resume with: granwaves simulate c.yaml -o run.nc
"""  # noqa: E501
SECOND = """\
granwaves simulate: start c.yaml -> run.nc at 2026-01-01 11:00:00
INFO granwaves.engine: resuming from run.nc.checkpoint.npz at step 10000
granwaves simulate: record, strain 60.00 of 100.00 (60.0 %), 1000 steps/s (18.0 ns/particle-step), time left 0m40s
granwaves simulate: done, 100000 steps in 1m30s
WARNING granwaves.engine: PHI TARGET MISSED: measured bulk phi 0.75057, target 0.74000, tolerance 0.002 (run seed 1); the run is kept and marked phi_target_missed = 1
granwaves simulate: wrote run.nc
"""  # noqa: E501


def test_last_attempt_of_an_appended_log():
    first = last_attempt(FIRST)
    assert first.interrupted and first.strain_done == 10.0 and first.strain_total == 100.0
    assert first.steps_per_second == 900.0 and first.resumed is None
    assert len(first.warnings) == 1
    second = last_attempt(FIRST + SECOND)
    assert second.ended and not second.interrupted and second.end.endswith("wrote run.nc")
    assert second.resumed.endswith("at step 10000")
    assert (second.strain_done, second.steps_per_second) == (60.0, 1000.0)
    assert len(second.warnings) == 1 and "PHI TARGET MISSED" in second.warnings[0]
    no_checkpoint = last_attempt("granwaves simulate: start c.yaml -> run.nc at 1\n"
                                 "granwaves simulate: interrupted by SIGINT; no checkpoint "
                                 "kept, the run starts over with: granwaves simulate c.yaml")
    assert no_checkpoint.interrupted and no_checkpoint.strain_done == 0.0


def test_notable_lines_are_resumes_interruptions_and_warnings():
    lines = (FIRST + SECOND).splitlines()
    assert [lines.index(x) for x in notable_lines(lines)] == [2, 3, 5, 8]


def test_summary_names_resumed_missed_interrupted_and_warned_runs():
    statuses = [RunStatus(_run("a", 1.0), True, False, last_attempt(FIRST + SECOND)),
                RunStatus(_run("b", 1.0), False, False, last_attempt(FIRST)),
                RunStatus(_run("c", 1.0), False, False, None)]
    text = "\n".join(summary_lines(statuses))
    assert "summary: 1 of 3 runs done" in text
    assert "resumed from a checkpoint: spontaneous/phi~a: INFO granwaves.engine: resuming" in text
    assert ("missed its phi target: spontaneous/phi~a: measured bulk phi 0.75057, target "
            "0.74000, tolerance 0.002 (run seed 1)\n") in text
    assert "warning: spontaneous/phi~b: WARNING granwaves.engine: checkpoint" in text
    assert "interrupted: spontaneous/phi~b: granwaves simulate: interrupted by SIGTERM" in text
    assert "to resume: run the same command again" in text
    assert "phi~c" not in text


TINY = {
    # the earlier numerics: at the study's 4x longer step the resumed run ends before the
    # watcher's first look sees it running
    "run_defaults": {**EARLIER_NUMERICS, "seed": 1, "n_grains": 150, "gap_height": 12.0,
                     "kn": 1.0e5,
                     "growth_strain": 0.5, "transient_strain": 4.0, "samples_per_strain": 20.0,
                     "checkpoint_every_strain": 1.5,
                     "phi_tolerance": 1.0e-6},  # every run misses its phi: a warning
    "studies": {
        # records long enough (~5 s of stepping) that a signal sent once the first
        # checkpoint exists reaches a run still stepping, on a loaded machine too
        "spontaneous": {"base": {"record_strain": 100.0},
                        "sweeps": [{"name": "phi_scan", "axes": {"phi": [0.78, 0.8]}}]},
        "forced": {"base": {"record_strain": 4.0, "forcing_amplitude": 0.025,
                            "forcing_direction": "z"},
                   "sweeps": [{"name": "g_fit", "axes": {"phi": [0.78], "omega_ratio": [1.0]}}]},
    },
    "rheology": {"group": "phi_scan"},
    "continuum": {"g_values": [2.0]},
    "figures": {"reference": {"phi": 0.78}, "fig1_group": "phi_scan", "fig3_phi": 0.78},
}


def test_watcher_prints_new_lines_events_and_summary(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    log = tmp_path / "results/logs/simulate/spontaneous/phi~0.8.log.attempts"
    log.parent.mkdir(parents=True)
    log.write_text(FIRST)  # an earlier invocation's lines: in the summary, not re-printed
    out = io.StringIO()
    watcher = Watcher(TINY, stream=out, every=1000.0, poll=0.05)
    watcher.start(jobs=2, scheduled={"spontaneous/phi~0.8"})
    with log.open("a") as fh:
        fh.write(SECOND.split("granwaves simulate: done")[0])
    time.sleep(0.5)
    run = tmp_path / "results/runs/spontaneous/phi~0.8/run.nc"
    run.parent.mkdir(parents=True)
    run.write_text("x")
    with log.open("a") as fh:
        fh.write("granwaves simulate: done" + SECOND.split("granwaves simulate: done")[1])
    time.sleep(0.5)
    watcher.stop()
    lines = out.getvalue().splitlines()
    text = "\n".join(lines)
    assert lines[0].startswith("granwaves progress: 0 of 3 runs done, 0 running, 2 not in")
    assert "interrupted by SIGTERM" not in text and "layout" not in text  # shown before
    started = lines.index("granwaves progress: started spontaneous/phi~0.8")
    resumed = lines.index("granwaves progress: spontaneous/phi~0.8: INFO granwaves.engine: "
                          "resuming from run.nc.checkpoint.npz at step 10000")
    finished = lines.index("granwaves progress: finished spontaneous/phi~0.8")
    missed = [i for i, x in enumerate(lines) if "phi~0.8: WARNING" in x and "PHI" in x]
    assert missed and resumed < missed[0] and started < finished
    assert "granwaves progress: 1 of 3 runs done, 0 running, 2 not in" in text
    assert "1000 steps/s" not in text  # progress lines stay in the log
    assert lines[-3:] == [
        "granwaves progress: summary: 1 of 3 runs done",
        "granwaves progress:   resumed from a checkpoint: spontaneous/phi~0.8: INFO "
        "granwaves.engine: resuming from run.nc.checkpoint.npz at step 10000",
        "granwaves progress:   missed its phi target: spontaneous/phi~0.8: measured bulk phi "
        "0.75057, target 0.74000, tolerance 0.002 (run seed 1)"]


def test_progress_command_prints_line_and_summary(tmp_path, monkeypatch, capsys):
    from granwaves.cli import main

    monkeypatch.chdir(tmp_path)
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(TINY))
    old_log = tmp_path / "results/logs/simulate/spontaneous/phi~0.78.log"  # one attempt, no link
    old_log.parent.mkdir(parents=True)
    old_log.write_text(SECOND)
    assert main(["workflow-progress", "c.yaml", "-j", "1"]) == 0
    out = capsys.readouterr().out.splitlines()
    sps = planned_runs(TINY)[0].steps_per_strain
    # its log: strain 60 of 100 at 1000 steps/s, its run file missing: not done
    assert out[0].startswith(f"granwaves progress: 0 of 3 runs done, 0 running; "
                             f"{60 * sps / 1000 / 3600:.3g} of ")
    assert "measured on 1 run)" in out[0]
    assert out[1] == "granwaves progress: summary: 0 of 3 runs done"
    assert out[3].startswith("granwaves progress:   missed its phi target: "
                             "spontaneous/phi~0.78: measured bulk phi 0.75057")
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump({**TINY, "studies": {"x": {}}}))
    assert main(["workflow-progress", "bad.yaml"]) == 2
    assert "bad.yaml" in capsys.readouterr().err


# --- granwaves simulate stopped by a signal, then resumed ---------------------------------

RUN = {**TINY["run_defaults"], "phi": 0.78, "record_strain": 100.0}


def _start(config: Path, out: Path, log: Path, **popen) -> subprocess.Popen:
    with log.open("a") as fh:  # the simulate rule appends (>>), as here
        return subprocess.Popen([sys.executable, "-m", "granwaves.cli", "simulate",
                                 str(config), "-o", str(out)], stdout=fh,
                                stderr=subprocess.STDOUT, **popen)


def _wait_for(path: Path, proc: subprocess.Popen) -> None:
    t0 = time.monotonic()
    while not path.exists() and proc.poll() is None and time.monotonic() - t0 < WAIT_S:
        time.sleep(0.02)
    assert proc.poll() is None, "the run ended before it could be stopped"
    assert path.exists(), "no checkpoint within WAIT_S"


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_signal_stops_simulate_with_one_line_and_rerun_resumes(tmp_path, sig):
    config, out, log = tmp_path / "run.yaml", tmp_path / "run.nc", tmp_path / "run.log"
    config.write_text(yaml.safe_dump(RUN))
    ckpt = checkpoint_path(out)
    proc = _start(config, out, log)
    _wait_for(ckpt, proc)
    proc.send_signal(sig)
    assert proc.wait(timeout=60) == 128 + sig
    first = log.read_text()
    assert "Traceback" not in first and "KeyboardInterrupt" not in first
    cfg = RunConfig.from_dict(RUN)
    state = load_checkpoint(ckpt, cfg.to_json())
    sched = make_schedule(cfg)
    strain = state.counters.step / sched.steps_per_strain
    assert first.splitlines()[-1] == (
        f"granwaves simulate: interrupted by {sig.name}; kept {ckpt} at strain {strain:.2f} "
        f"of {sched.total_steps / sched.steps_per_strain:.2f} ({state.meta['phase']}); "
        f"resume with: {shlex.join(['granwaves', 'simulate', str(config), '-o', str(out)])}")
    assert not out.exists()
    if sig == signal.SIGTERM:
        return  # the rerun is the same for both signals: once is enough
    rerun = _start(config, out, log)
    assert rerun.wait(timeout=WAIT_S) == 0
    text = log.read_text()
    assert text.startswith(first)  # the first attempt's lines are kept
    assert f"resuming from {ckpt} at step {state.counters.step}" in text[len(first):]
    assert out.exists() and not ckpt.exists()


# --- a tiny study through the real Snakemake ------------------------------------------------

def _workflow_copy(tmp_path: Path) -> Path:
    wd = tmp_path / "wf"
    wd.mkdir()
    shutil.copy(REPO / "Snakefile", wd)
    shutil.copytree(REPO / "workflow", wd / "workflow")
    shutil.copytree(REPO / "src" / "granwaves", wd / "src" / "granwaves",
                    ignore=shutil.ignore_patterns("__pycache__"))
    (wd / "config").mkdir()
    (wd / "config" / "tiny.yaml").write_text(yaml.safe_dump(TINY))
    return wd


def _snakemake(wd: Path, jobs: int, *targets: str) -> subprocess.Popen:
    """Snakemake in its own process group, as a terminal runs it (Ctrl-C reaches all)."""
    env = {**os.environ, "PATH": f"{BIN}:{os.environ['PATH']}"}
    return subprocess.Popen([str(BIN / "snakemake"), f"-j{jobs}", *targets, "--configfile",
                             "config/tiny.yaml"], cwd=wd, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)


def test_tiny_study_prints_progress_resume_and_warnings_in_snakemakes_output(tmp_path):
    wd = _workflow_copy(tmp_path)
    first, second = "spontaneous/phi~0.8", "spontaneous/phi~0.78"
    targets = [f"results/runs/{key}/run.nc" for key in (first, second)]
    # 1. Ctrl-C while the first run is past its first checkpoint
    proc = _snakemake(wd, 1, targets[0])
    _wait_for(wd / checkpoint_path(targets[0]), proc)
    os.killpg(proc.pid, signal.SIGINT)
    out, _ = proc.communicate(timeout=WAIT_S)
    assert proc.returncode != 0
    assert "Traceback" not in out and "KeyboardInterrupt" not in out
    assert re.search(rf"granwaves progress: {first}: granwaves simulate: interrupted by "
                     r"SIGINT; kept .* at strain [0-9.]+ of [0-9.]+", out), out[-3000:]
    assert f"granwaves progress:   interrupted: {first}: granwaves simulate:" in out
    # 2. the rerun, one run at a time: the checkpointed run first, then the new one
    proc = _snakemake(wd, 1, *targets)
    out, _ = proc.communicate(timeout=WAIT_S)
    assert proc.returncode == 0, out[-3000:]
    assert re.search(r"granwaves progress: 0 of 3 runs done, 0 running, 1 not in this "
                     r"invocation's targets; 0 of [0-9.e-]+ CPU-hours", out), out[-3000:]
    blocks = re.findall(r"rule simulate:\n(?:    .*\n)+", out)
    assert len(blocks) == 2 and "wildcards: study=spontaneous, path=phi~0.8\n" in blocks[0]
    # the checkpointed run carries the resume bonus (resolve.simulate_priority), the other not
    priorities = [int(m.group(1)) if (m := re.search(r"priority: (\d+)", b)) else 0
                  for b in blocks]
    assert priorities[0] >= 10**6 > priorities[1], priorities
    assert out.index(f"started {first}") < out.index(f"started {second}")
    assert re.search(rf"granwaves progress: {first}: INFO granwaves.engine: resuming from "
                     r".*checkpoint.npz at step \d+", out)
    for key in (first, second):
        assert f"granwaves progress: {key}: WARNING granwaves.engine: PHI TARGET MISSED" in out
        assert f"granwaves progress: finished {key}" in out
        assert f"granwaves progress:   missed its phi target: {key}: measured bulk phi" in out
    assert "granwaves progress: 2 of 3 runs done, 0 running, 1 not in" in out
    assert f"granwaves progress:   resumed from a checkpoint: {first}:" in out
    assert (wd / f"results/logs/simulate/{first}.log").is_symlink()  # to the attempts file
    log = (wd / f"results/logs/simulate/{first}.log").read_text()
    assert log.count("granwaves simulate: start ") == 2  # appended to, not rewritten
    assert log.index("interrupted by SIGINT") < log.index("resuming from")
