"""The replica policy (docs/analysis.md, "Replicas and conditions"): whether a run's record
is stationary, and which of a condition's replicas its pooled values pool. Every writer of
a run's verdict (the engine's `stationary`, the analysis' check) and every reader that pools
or tables replicas (the datasets, the comparison, the figures) goes through these.

- **Stationarity of a series**: the record is cut into halves, each half into
  STATIONARITY_BLOCKS blocks; the series passes if the halves' means differ by at most
  STATIONARITY_SIGMAS combined block standard errors (`halves_drift`, `passes`).
- **A run is stationary** if every series tested passes: the engine's P and tau
  (`stationary` in the run file) and the analysis' P and phi_bulk
  (`stationarity_passed` in the analysis file): `run_verdict`.
- **A condition pools its stationary replicas**; one with none pools all of them and is
  flagged not stationary, which the fits leave out (`select_replicas`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from granwaves.errors import AnalysisError

STATIONARITY_BLOCKS = 5      # per half of the record
STATIONARITY_SIGMAS = 3.0
#: What a run's verdict names when the engine's test of P and tau failed.
ENGINE_FAILURE = "engine (P, tau)"
NO_FAILURE = "none"


def halves_drift(series, n_blocks: int = STATIONARITY_BLOCKS) -> tuple[float, float]:
    """(mean of the second half - mean of the first, combined block standard error) of a
    series [n_time], in its units (each half cut into n_blocks blocks of >= 2 samples)."""
    x = np.asarray(series, dtype=float).ravel()
    half = x.size // 2
    if half < 2 * n_blocks:
        raise AnalysisError(f"series: {x.size} samples; allowed: >= {4 * n_blocks} (two "
                            f"halves of {n_blocks} blocks of >= 2 samples)")
    means, errors = [], []
    for part in (x[:half], x[half:2 * half]):
        blocks = np.array([b.mean() for b in np.array_split(part, n_blocks)])
        means.append(part.mean())
        errors.append(blocks.std(ddof=1) / math.sqrt(n_blocks))
    return float(means[1] - means[0]), float(math.hypot(*errors))


def passes(drift: float, error: float) -> bool:
    """A series is stationary: its halves differ by at most STATIONARITY_SIGMAS errors (a
    constant, drift and error both 0, passes)."""
    return bool(abs(drift) <= STATIONARITY_SIGMAS * error)


def run_verdict(analysis_attrs: Mapping) -> tuple[bool, str]:
    """(stationary, what failed: comma-separated, or "none") of one run, from its analysis
    file's attributes: the analysis' check (stationarity_passed, stationarity_failures) and
    the engine's (`stationary`, copied from the run file)."""
    failed = [] if str(analysis_attrs["stationarity_failures"]) == NO_FAILURE else \
        [str(analysis_attrs["stationarity_failures"])]
    if not int(analysis_attrs["stationary"]):
        failed.append(ENGINE_FAILURE)
    return not failed, ", ".join(failed) or NO_FAILURE


@dataclass(frozen=True)
class Replicas:
    """A condition's runs (indices into the runs): all of them, and those its pooled values
    pool; stationary: at least one replica is (else every replica is pooled)."""

    members: tuple[int, ...]
    pooled: tuple[int, ...]
    stationary: bool


def select_replicas(members: Sequence[int], stationary: Sequence[bool]) -> Replicas:
    """The rule for one condition: its runs `members` (indices into `stationary`, each
    run's verdict) pool the stationary ones, or all of them if none is."""
    members = tuple(int(i) for i in members)
    kept = tuple(i for i in members if stationary[i])
    return Replicas(members, kept or members, bool(kept))


def select_conditions(conditions: Mapping[str, Sequence[int]], stationary: Sequence[bool]
                      ) -> dict[str, Replicas]:
    """select_replicas for every condition {name: member indices}, in the same order."""
    return {name: select_replicas(m, stationary) for name, m in conditions.items()}
