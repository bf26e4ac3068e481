"""Files on disk made by other code than the current one (docs/workflow.md, "Results know
their code").

Each result records the version of the code that made it (granwaves.versions): run files
their engine's physics version, analysis files the hash of the analysis code, datasets the
hash of the analysis and reduction code. When the DAG is built the workflow compares them
with the current code:

- `stale_runs`: run files of another physics version. The workflow refuses to go on (a
  rerun would delete hours of DEM without a word; a reuse would mix two physics), naming
  each file; run files written before the version was recorded count as version 1, the
  physics they were made with.
- `stale_files`: analysis files and datasets of other code. They are cheap to remake from
  the runs, so the workflow recomputes them, listing them: the rules that make them take a
  stamp named by the current code's hash as an input (`code_stamp`), which a rule writes
  once per hash, so that a code change schedules the stamp and everything made from it;
  `remake` covers the files the stamp's time alone would not (copied in, or made with a
  stamp of the same name by other code).
- `mixed_datasets`: datasets that record different reduction code: what figures drawn from
  datasets alone refuse to mix.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from granwaves.errors import StalePhysicsError
from granwaves.versions import (
    ANALYSIS_ATTR,
    PHYSICS_ATTR,
    PHYSICS_VERSION,
    REDUCTION_ATTR,
    analysis_code,
    reduction_code,
)

#: The physics version of run files that do not record one (made before it was recorded).
UNRECORDED_PHYSICS_VERSION = 1
UNREADABLE = "unreadable"


def recorded_attr(file: str | Path, name: str):
    """The global attribute `name` of a netCDF file (None if it has none; UNREADABLE if the
    file is not netCDF). Reads the header only."""
    import netCDF4

    try:
        with netCDF4.Dataset(file, "r") as nc:
            return nc.getncattr(name) if name in nc.ncattrs() else None
    except OSError:
        return UNREADABLE


def stale_runs(run_files: Iterable[str | Path]) -> list[str]:
    """One message per existing run file whose physics version is not the current one."""
    problems = []
    for file in run_files:
        if not Path(file).exists():
            continue
        version = recorded_attr(file, PHYSICS_ATTR)
        if version == UNREADABLE:
            problems.append(f"{file}: not a readable run file")
            continue
        version = UNRECORDED_PHYSICS_VERSION if version is None else int(version)
        if version != PHYSICS_VERSION:
            problems.append(f"{file}: physics version {version} on disk, {PHYSICS_VERSION} now")
    return problems


def check_runs(run_files: Iterable[str | Path]) -> None:
    """StalePhysicsError listing every run file of another physics version."""
    problems = stale_runs(run_files)
    if problems:
        raise StalePhysicsError(problems)


#: What records each kind of derived file's code: {kind: (attribute, current hash)}.
CODE_KINDS = {"analysis": (ANALYSIS_ATTR, analysis_code),
              "reduction": (REDUCTION_ATTR, reduction_code)}


#: Older code hashes whose files the current code makes identically: {kind: {current hash:
#: older hashes}}. An entry holds for its current hash only (any later change to the stage's
#: code leaves it behind), and is added only once the older and the current code have made
#: the same files from the same inputs.
EQUIVALENT_CODES = {"analysis": {
    # The analysis files' stamp stopped counting the datasets' specs (build_dataset moved to
    # contract.catalogue): on four of the study's runs, simulated again, the analysis code
    # before (16f6...) and after (c79f...) wrote the same files, variable by variable and
    # attribute by attribute but the provenance (docs/workflow.md, "Results know their
    # code").
    "c79f30b365e9ece3": frozenset({"16f6bcee2d83296f"})}}


def accepted_codes(kind: str) -> set[str]:
    """The current `kind` code's hash and those of the older codes it is equivalent to."""
    code = CODE_KINDS[kind][1]()
    return {code, *EQUIVALENT_CODES.get(kind, {}).get(code, ())}


def code_stamp(root: str, kind: str) -> str:
    """The stamp of the current `kind` code under a results root: <root>/code/<kind>-<hash>.
    The rules that make `kind` files take it as an input and a rule writes it, so a new
    hash (a code change) schedules it, and after it every file made from it."""
    return f"{root}/code/{kind}-{CODE_KINDS[kind][1]()}"


def stale_files(files: Iterable[str | Path], kind: str) -> list[str]:
    """The existing files among `files` whose recorded `kind` code hash (none, or an
    unreadable file, included) is not the current one nor one it is equivalent to
    (EQUIVALENT_CODES)."""
    attr = CODE_KINDS[kind][0]
    accepted = accepted_codes(kind)
    return [str(f) for f in files if Path(f).exists() and recorded_attr(f, attr) not in accepted]


def remake(stamp: str | Path, stale: Iterable[str | Path]) -> None:
    """Make sure the workflow remakes the `stale` files, whose rules take `stamp` as an
    input: a stamp no newer than each of them does it by itself (or its absence: its rule
    then runs first); else it is removed, so that its rule writes it again, now."""
    stamp = Path(stamp)
    if stamp.exists() and any(Path(f).stat().st_mtime >= stamp.stat().st_mtime for f in stale):
        stamp.unlink()


def mixed_datasets(dataset_files: Iterable[str | Path]) -> dict[str, list[str]]:
    """{recorded reduction code: datasets} of the existing datasets, when they record more
    than one (empty when they agree)."""
    by_code: dict[str, list[str]] = {}
    for f in dataset_files:
        if Path(f).exists():
            by_code.setdefault(str(recorded_attr(f, REDUCTION_ATTR)), []).append(str(f))
    return by_code if len(by_code) > 1 else {}
