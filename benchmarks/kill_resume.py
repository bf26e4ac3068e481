"""A study survives being killed: the tiny study (config/test.yaml) run once uninterrupted and
once killed with SIGKILL at random moments and resumed, then the six datasets compared.

    .venv/bin/python benchmarks/kill_resume.py [--kills 3] [--seed 1] [--jobs 2] [-o FILE]
    .venv/bin/python benchmarks/kill_resume.py --compare-only --workdir DIR -o FILE

About 40 min on 2 cores (two tiny studies and the work the kills throw away). Each study runs
in its own scratch copy of this checkout's workflow (Snakefile, workflow/, config/,
profiles/, src/), with the `granwaves` of the running interpreter's environment on PATH, so
the checkout's own results are never touched. The kill moments are drawn uniformly over 5 to
95 % of the uninterrupted study's wall time (seeded), on the interrupted study's own clock of
time spent running; each kill sends SIGKILL to Snakemake's whole process group and to every
descendant outside it (a job in a session of its own would outlive its group), then the
workflow is unlocked and started again, as a user would (`make study`). The datasets are
equal when every variable holds the same values (NaN equal to NaN) and every attribute the
same text, but those that record when and by which process a file was made (created,
history). Prints a Markdown summary for BENCHMARKS.md and writes the numbers as JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import psutil
import xarray as xr
import yaml

REPO = Path(__file__).resolve().parents[1]
CONFIG = "config/test.yaml"
COPIED = ("Snakefile", "workflow", "config", "profiles", "src")
DATASETS = ("spontaneous", "forced", "rheology", "continuum", "signals", "dispersion")
#: Attributes that say when and by which command line a file was made, not what it holds
#: (date_created: the ACDD copy of created).
PROVENANCE_ONLY = ("created", "date_created", "history")
POLL_S = 0.5


def scratch_copy(root: Path) -> Path:
    """A copy of the workflow of this checkout under `root`."""
    root.mkdir(parents=True)
    for name in COPIED:
        source = REPO / name
        if source.is_dir():
            shutil.copytree(source, root / name,
                            ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
        else:
            shutil.copy2(source, root / name)
    return root


def _env() -> dict:
    bindir = str(Path(sys.executable).parent)
    return {**os.environ, "PATH": f"{bindir}:{os.environ['PATH']}"}


def _snakemake(workdir: Path, jobs: int, *extra: str) -> list[str]:
    return [str(Path(sys.executable).with_name("snakemake")), f"-j{jobs}", "--profile",
            "profiles/local", *extra, "--configfile", CONFIG]


def run_to_end(workdir: Path, jobs: int, log) -> float:
    """Run the study to its end; its wall time [s]. Raises if Snakemake fails."""
    start = time.monotonic()
    subprocess.run(_snakemake(workdir, jobs), cwd=workdir, env=_env(), check=True,
                   stdout=log, stderr=subprocess.STDOUT)
    return time.monotonic() - start


def kill_tree(proc: subprocess.Popen) -> int:
    """SIGKILL Snakemake's process group and every descendant of it; how many processes."""
    try:
        family = psutil.Process(proc.pid).children(recursive=True)
    except psutil.NoSuchProcess:
        family = []
    try:
        os.killpg(proc.pid, signal.SIGKILL)  # the group Snakemake leads (its own session)
    except ProcessLookupError:
        pass
    killed = 1
    for child in family:
        try:
            child.kill()
            killed += 1
        except psutil.NoSuchProcess:
            pass
    proc.wait()
    return killed


def run_with_kills(workdir: Path, jobs: int, moments: list[float], log) -> dict:
    """Run the study, killing it when its running time reaches each of `moments` [s], and
    resuming it after each kill until it ends. What happened, for the record."""
    events, running, starts = [], 0.0, 0
    pending = sorted(moments)
    while True:
        if starts:
            subprocess.run(_snakemake(workdir, jobs, "--unlock"), cwd=workdir, env=_env(),
                           check=True, stdout=log, stderr=subprocess.STDOUT)
        starts += 1
        proc = subprocess.Popen(_snakemake(workdir, jobs), cwd=workdir, env=_env(),
                                stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        begun = time.monotonic()
        while proc.poll() is None:
            if pending and running + time.monotonic() - begun >= pending[0]:
                moment = pending.pop(0)
                events.append({"kill_at_running_s": round(moment, 1),
                               "processes_killed": kill_tree(proc),
                               "runs_done": _runs_done(workdir)})
                break
            time.sleep(POLL_S)
        running += time.monotonic() - begun
        if proc.returncode is not None and proc.returncode >= 0:
            if proc.returncode != 0:
                raise RuntimeError(f"snakemake exited {proc.returncode} (see its log)")
            return {"starts": starts, "kills": events, "running_s": round(running, 1),
                    "kills_missed": len(pending)}


def _runs_done(workdir: Path) -> int:
    root = yaml.safe_load((workdir / CONFIG).read_text())["results_root"]
    return sum(1 for _ in (workdir / root / "runs").rglob("run.nc"))


def differences(a: Path, b: Path) -> list[str]:
    """What differs between two datasets (variables, values, attributes); empty if equal."""
    with xr.open_dataset(a) as x, xr.open_dataset(b) as y:
        found = []
        for name in sorted(set(x.variables) | set(y.variables)):
            if name not in x.variables or name not in y.variables:
                found.append(f"{name}: in one dataset only")
                continue
            u, v = x[name].values, y[name].values
            same = (u.shape == v.shape and (np.array_equal(u, v, equal_nan=True)
                                            if u.dtype.kind in "fc" else np.array_equal(u, v)))
            if not same:
                found.append(f"{name}: values differ")
        for key in sorted((set(x.attrs) | set(y.attrs)) - set(PROVENANCE_ONLY)):
            if str(x.attrs.get(key)) != str(y.attrs.get(key)):
                found.append(f"attribute {key} differs")
        return found


def compare(reference: Path, killed: Path, root: str) -> dict[str, list[str]]:
    """{dataset: its differences} between the two studies' datasets."""
    return {name: differences(reference / root / "datasets" / f"{name}.nc",
                              killed / root / "datasets" / f"{name}.nc") for name in DATASETS}


def report(result: dict) -> bool:
    """Print the Markdown row of `result` and its differences; whether all datasets agree."""
    equal = sum(result["datasets_equal"].values())
    print(f"| {result['config']}, -j{result['jobs']}, seed {result['seed']} | uninterrupted "
          f"{result['uninterrupted_wall_s'] / 60:.1f} min | {len(result['kills'])} kills (at "
          + ", ".join(f"{k['kill_at_running_s'] / 60:.1f}" for k in result["kills"])
          + f" min of running; {result['kills_missed']} after the end), "
          f"{result['starts'] - 1} resumes, {result['running_s'] / 60:.1f} min running "
          f"| datasets equal: {equal} of {len(DATASETS)} |")
    for name, found in result["differences"].items():
        print(f"  {name}: " + "; ".join(found))
    return equal == len(DATASETS)


def with_comparison(result: dict, diff: dict[str, list[str]]) -> dict:
    return {**result, "datasets_equal": {k: not v for k, v in diff.items()},
            "differences": {k: v for k, v in diff.items() if v}}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kills", type=int, default=3)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--workdir", type=Path, default=None,
                        help="scratch folder (default: a new temporary one, removed after a "
                             "success; kept, with the two Snakemake logs, after a failure)")
    parser.add_argument("-o", "--output", type=Path, default=Path("kill_resume.json"))
    parser.add_argument("--compare-only", action="store_true",
                        help="compare again the two studies a run kept in --workdir, with "
                        "the record of their runs from --output (after a change to what is "
                        "compared), and rewrite --output")
    args = parser.parse_args()
    root = yaml.safe_load((REPO / CONFIG).read_text())["results_root"]
    if args.compare_only:
        if args.workdir is None or not args.output.exists():
            parser.error("--compare-only: allowed: with the --workdir and --output of a run")
        result = with_comparison(json.loads(args.output.read_text()),
                                 compare(args.workdir / "uninterrupted",
                                         args.workdir / "interrupted", root))
        args.output.write_text(json.dumps(result, indent=1) + "\n")
        sys.exit(0 if report(result) else 1)
    scratch = args.workdir or Path(tempfile.mkdtemp(prefix="granwaves-kill-resume-"))
    scratch.mkdir(parents=True, exist_ok=True)
    succeeded = False
    try:
        with open(scratch / "uninterrupted.log", "w") as log:
            reference = scratch_copy(scratch / "uninterrupted")
            wall = run_to_end(reference, args.jobs, log)
        rng = random.Random(args.seed)
        moments = sorted(rng.uniform(0.05, 0.95) * wall for _ in range(args.kills))
        with open(scratch / "interrupted.log", "w") as log:
            killed = scratch_copy(scratch / "interrupted")
            record = run_with_kills(killed, args.jobs, moments, log)
        result = with_comparison({"config": CONFIG, "jobs": args.jobs, "seed": args.seed,
                                  "uninterrupted_wall_s": round(wall, 1), **record},
                                 compare(reference, killed, root))
        args.output.write_text(json.dumps(result, indent=1) + "\n")
        succeeded = report(result)
    finally:
        if args.workdir is None and succeeded:
            shutil.rmtree(scratch, ignore_errors=True)
        elif not succeeded:
            print(f"kept {scratch} (the studies and their logs)", file=sys.stderr)
    sys.exit(0 if succeeded else 1)


if __name__ == "__main__":
    main()
