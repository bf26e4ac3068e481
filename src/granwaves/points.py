"""A run's point and its one canonical text (docs/workflow.md).

A run of the workflow is named by its *point*: the swept values that differ from its study's
base (plus the config's path_keys), a mapping {key: value}. Its path names exactly those,
sorted by key, one `key~value` folder each:

    results/runs/spontaneous/kn~100000/phi~0.78/run.nc

Values are formatted canonically (`canonical`), so 0.78, 0.780 and "7.8e-1" are one run, and
an empty point is the base run (`base/`). The same text labels a run or a series of runs in
the datasets and figures, always built from the point (data), never parsed back from a path.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from granwaves.config import RECORD_KEYS
from granwaves.errors import SweepError

PAIR_SEP = "~"
TONE_SEP = "+"
BASE_DIR = "base"
_FORBIDDEN = set("/~+ \t\n")


def canonical(value: Any, key: str = "value") -> str:
    """The one string of a value in a path.

    Numbers: 10 significant digits in `%g` style (0.780 -> '0.78', 1e4 and 10000 ->
    '10000', 1e-5 -> '1e-05'); numeric strings (PyYAML reads `1e4` as a string) are numbers.
    Lists of numbers (several tones in one run) join their elements with '+'.
    Other strings stand as they are but may not hold '/', '~', '+' or white space.
    """
    if isinstance(value, bool):
        raise SweepError(f"{key}: {value!r}; allowed: a number or a word, not a boolean")
    if isinstance(value, list | tuple):
        if not value:
            raise SweepError(f"{key}: empty list; allowed: one or more numbers")
        return TONE_SEP.join(canonical(v, key) for v in value)
    if isinstance(value, int | float):
        if not math.isfinite(value):
            raise SweepError(f"{key}: {value!r}; allowed: a finite number")
        return format(float(value), ".10g")
    if isinstance(value, str):
        try:
            return canonical(float(value), key)
        except ValueError:
            pass
        if not value or set(value) & _FORBIDDEN:
            raise SweepError(f"{key}: {value!r}; allowed: a number or a word without "
                             "'/', '~', '+' or spaces")
        return value
    raise SweepError(f"{key}: {value!r} has type {type(value).__name__}; allowed: a number, "
                     "a word or a list of numbers")


def parse_value(text: str) -> Any:
    """Inverse of `canonical`: int, float, list of numbers or word."""
    if TONE_SEP in text:
        return [parse_value(t) for t in text.split(TONE_SEP)]
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def normalise(value: Any, key: str = "value") -> Any:
    """The value a run actually gets: the parse of its canonical string, so that every
    spelling of one path gives bit-identical parameters. None (an unset optional field)
    stays None."""
    if value is None:
        return None
    return parse_value(canonical(value, key))


def point_path(point: Mapping[str, Any]) -> str:
    """'k1~v1/k2~v2' with keys sorted; 'base' for the empty point."""
    if not point:
        return BASE_DIR
    return "/".join(f"{k}{PAIR_SEP}{canonical(point[k], k)}" for k in sorted(point))


# ------------------------------------------------------------------ replicas and conditions
#: The key of the replica axis: runs that differ only by their seed are independent
#: replicas (different packings) of one physical condition.
REPLICA_KEY = "seed"


def condition_point(point: Mapping[str, Any]) -> dict[str, Any]:
    """The point of a run's condition: its point without the replica key and the record
    keys (granwaves.config.RECORD_KEYS: how long and how a run is recorded is not physics,
    so runs of one condition may be sized differently)."""
    return {k: v for k, v in point.items() if k != REPLICA_KEY and k not in RECORD_KEYS}


def condition_path(point: Mapping[str, Any]) -> str:
    """The condition's canonical text (point_path of condition_point): the label of the
    replicas' pooled values in the datasets."""
    return point_path(condition_point(point))


def group_replicas(points: Sequence[Mapping[str, Any]]) -> dict[str, list[int]]:
    """{condition path: indices into `points` of its replicas}, conditions in order of first
    appearance, indices in order."""
    groups: dict[str, list[int]] = {}
    for i, point in enumerate(points):
        groups.setdefault(condition_path(point), []).append(i)
    return groups
