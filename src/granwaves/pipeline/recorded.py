"""A run on disk is reused only if it is the run the plan wants at its path.

A run's path names its values relative to its study's base (docs/workflow.md), so after a
change of run_defaults or of a study base the same path names another run. Rerunning it
silently would overwrite hours of DEM; reusing it would give the old run the new name. The
workflow does neither: `check_recorded(runs, root)` compares every planned run with the config
recorded beside its run file (config.yaml, written by `granwaves workflow-config` before the
run starts; run.nc holds the same as config_json) and refuses, before any job, naming each
path and the keys that differ.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import yaml

from granwaves.config import RunConfig
from granwaves.errors import ConfigError, StaleRunError
from granwaves.pipeline.resolve import Run

RECORDED_CONFIG = "config.yaml"
# A forced run's tones and cell length come from its reference at job time (its reference
# is checked in its own right); every other field must agree.
RESOLVED_AT_JOB_TIME = ("forcing", "cell_length")


def recorded_differences(run: Run, root: str | Path) -> str | None:
    """What differs between `run` and the config recorded at its path under `root`
    (results/runs): None if nothing is recorded there or it agrees, else one message naming
    the folder and each differing key with its recorded and planned values."""
    file = Path(root) / run.study / run.path / RECORDED_CONFIG
    if not file.exists():
        return None
    try:
        recorded = RunConfig.from_dict(yaml.safe_load(file.read_text())).to_dict()
    except (yaml.YAMLError, ConfigError) as err:
        text = err.one_line() if isinstance(err, ConfigError) else str(err).replace("\n", " ")
        return f"{file}: not a readable run config ({text})"
    wanted = run.config.to_dict()
    skip = RESOLVED_AT_JOB_TIME if run.study == "forced" else ()
    keys = [k for k in sorted(wanted) if k not in skip and recorded[k] != wanted[k]]
    if not keys:
        return None
    changes = ", ".join(f"{k} {recorded[k]!r} on disk, {wanted[k]!r} planned" for k in keys)
    return f"{file.parent}: {changes}"


def check_recorded(runs: Iterable[Run], root: str | Path) -> None:
    """StaleRunError listing every planned run whose recorded config differs (see above)."""
    problems = [p for p in (recorded_differences(r, root) for r in runs) if p]
    if problems:
        raise StaleRunError(problems)
