"""Runs published without their run files, and what extending such a study may do
(docs/results.md, "Extend the published study").

A published study keeps, per run, its recorded config and its analysis file, not its run
file. Such a run is complete when its analysis file was made by the current analysis code
(and its recorded config agrees with the plan: granwaves.pipeline.recorded): its analysis
stands in for the run, so the workflow neither simulates nor analyses it again, and the
reductions, which read analyses, extend the published datasets with the new runs. What
only a run file holds is carried over from the published datasets (carried_datasets):
Fig. 1's reference snapshot and trace (signals.nc), each run's base-state model
(dispersion.nc, while the rheology fit it was solved with is unchanged).

A forced run starts from its reference's final state, which only the reference's run file
holds: a new forced run whose reference is published without one cannot start, and is
refused before any job (forced_on_published).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from collections.abc import Iterable
from pathlib import Path

from granwaves.errors import PlanError
from granwaves.pipeline.code_versions import stale_files
from granwaves.pipeline.recorded import RECORDED_CONFIG
from granwaves.pipeline.resolve import Run

RUN_FILE, ANALYSIS_FILE = "run.nc", "analysis.nc"
#: Datasets that hold what a run file alone gives, carried over for published runs.
CARRIED = ("signals", "dispersion")
CARRIED_FOLDER = "carried"


def _folder(run: Run, run_root: str | Path) -> Path:
    return Path(run_root) / run.study / run.path


def without_run_file(runs: Iterable[Run], run_root: str | Path) -> list[Run]:
    """The runs whose analysis file and recorded config are under `run_root`, and not
    their run file."""
    return [r for r in runs if not (_folder(r, run_root) / RUN_FILE).exists()
            and (_folder(r, run_root) / ANALYSIS_FILE).exists()
            and (_folder(r, run_root) / RECORDED_CONFIG).exists()]


def published_runs(runs: Iterable[Run], run_root: str | Path) -> set[tuple[str, str]]:
    """{(study, path)} of the complete published runs: no run file here, an analysis file
    made by the current analysis code (module docstring)."""
    candidates = without_run_file(runs, run_root)
    stale = set(stale_files([_folder(r, run_root) / ANALYSIS_FILE for r in candidates],
                            "analysis"))
    return {(r.study, r.path) for r in candidates
            if str(_folder(r, run_root) / ANALYSIS_FILE) not in stale}


def forced_on_published(runs: Iterable[Run], published: set[tuple[str, str]],
                        run_root: str | Path) -> None:
    """PlanError naming each new forced run (not itself published) whose reference is
    published without its run file, where it would start (module docstring)."""
    problems = [f"{run_root}/forced/{r.path}: reference spontaneous/{r.reference}"
                for r in runs if r.study == "forced" and ("forced", r.path) not in published
                and ("spontaneous", r.reference) in published]
    if problems:
        raise PlanError(problems, heading=(
            "new forced runs whose spontaneous reference is published without its run file "
            "(a forced run starts from its reference's final state); allowed: forced runs "
            "of new spontaneous conditions, or delete the reference's analysis.nc to "
            "simulate it again"))


def carried_datasets(dataset_root: str | Path, carried_root: str | Path) -> dict[str, str]:
    """{name: file} of the datasets of CARRIED under `dataset_root`, copied under
    `carried_root` (the reductions read the copies: a job's outputs are removed before it
    runs, and a dataset is its own reduction's output). A copy is refreshed when its dataset
    changed."""
    carried = {}
    for name in CARRIED:
        source = Path(dataset_root) / f"{name}.nc"
        if not source.exists():
            continue
        copy = Path(carried_root) / f"{name}.nc"
        if not copy.exists() or copy.read_bytes() != source.read_bytes():
            copy.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(source, copy)
        carried[name] = str(copy)
    return carried


def changed_tracked_files(root: str | Path) -> list[str]:
    """The files git tracks under `root` that differ from the last commit (an extension in
    progress, or one that stopped midway); empty outside a git checkout."""
    try:
        out = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--",
                              str(root)], capture_output=True, text=True, check=True,
                             timeout=30).stdout
    except (OSError, subprocess.SubprocessError):
        return []
    return [line[3:] for line in out.splitlines() if line.strip()]


def stamp_fresh_clone(stamp: str | Path, files: Iterable[str | Path], kind: str) -> None:
    """A fresh clone holds no code stamps (granwaves.pipeline.code_versions.code_stamp), and
    Snakemake does not rerun a job whose outputs exist because an input is missing: write a
    missing `stamp` here, dated 1970 (older than them) if every existing file of `files`
    records the current `kind` code, else now (newer: they are remade from it)."""
    stamp = Path(stamp)
    existing = [f for f in files if Path(f).exists()]
    if stamp.exists() or not existing:
        return
    stamp.parent.mkdir(parents=True, exist_ok=True)
    stamp.touch()
    if not stale_files(existing, kind):
        os.utime(stamp, (0, 0))


def align_mtimes(files: Iterable[str | Path]) -> None:
    """Date every existing file of `files` alike (the newest of their times): a fresh clone
    dates each by its checkout, in the order of their names, so that a dataset checked out
    after another it was made from would seem updated and remake its reductions."""
    existing = [Path(f) for f in files if Path(f).exists()]
    if existing:
        newest = max(f.stat().st_mtime for f in existing)
        for f in existing:
            os.utime(f, (newest, newest))


def run_set_file(file: str | Path, run_paths: list[str], dataset: str | Path) -> str:
    """`file` holding the run paths a dataset is reduced from, as an input of its rule.

    Snakemake does not rerun a job whose outputs exist because some of its inputs are
    missing (a new run's analysis file), nor does it know on a fresh clone (no metadata)
    that its inputs changed: this file is rewritten when the set changes, so that it is
    newer than the dataset. Written 1970 when `dataset` already holds exactly these runs
    (its `run` coordinate), so that a fresh clone of a finished study has nothing to do."""
    file = Path(file)
    text = json.dumps(run_paths, indent=0) + "\n"
    if file.exists() and file.read_text() == text:
        return str(file)
    file.parent.mkdir(parents=True, exist_ok=True)
    file.write_text(text)
    if _dataset_runs(dataset) == run_paths:
        os.utime(file, (0, 0))
    return str(file)


def _dataset_runs(dataset: str | Path) -> list[str] | None:
    """The runs of a dataset's `run` variable, each once, in order (forced.nc has one entry
    per tone); None if it has none or cannot be read."""
    import netCDF4

    try:
        with netCDF4.Dataset(dataset, "r") as nc:
            return list(dict.fromkeys(str(v) for v in nc.variables["run"][:])) \
                if "run" in nc.variables else None
    except (OSError, KeyError):
        return None
