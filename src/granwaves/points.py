"""Sweep points and their canonical paths (Paramspace-like, SPEC §1).

A study's runs are the union of its sweep groups; a group is the Cartesian product of its
axes (`{axis: [values...]}`); an axis is any RunConfig field or a forcing axis of
`resolve.FORCING_AXES`. A run is identified by its *point*: the axis values that differ from
the study's base. Its path names exactly those, sorted by key, one `key~value` folder each:

    results/runs/spontaneous/kn~100000/phi~0.78/run.nc

Values are formatted canonically (`canonical`), so 0.78, 0.780 and "7.8e-1" are one run, and
a point equal to the base collapses onto the base run (`base/`). Two sweep groups that name
the same physical run therefore share one job and one file.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from typing import Any

PAIR_SEP = "~"
TONE_SEP = "+"
BASE_DIR = "base"
_FORBIDDEN = set("/~+ \t\n")


class SweepError(ValueError):
    """A sweep that cannot be expanded; the message names the key and the value."""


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


def parse_path(path: str) -> dict[str, Any]:
    """Inverse of `point_path`."""
    if path == BASE_DIR:
        return {}
    point = {}
    for part in path.split("/"):
        key, sep, text = part.partition(PAIR_SEP)
        if not sep or not key:
            raise SweepError(f"path segment {part!r}: allowed form is key{PAIR_SEP}value")
        point[key] = parse_value(text)
    return point


def path_without(path: str, key: str) -> str:
    """`path` with its `key~value` segment dropped: the series a swept key runs along."""
    return "/".join(p for p in path.split("/") if p.partition(PAIR_SEP)[0] != key)


def reduce_point(values: Mapping[str, Any], base: Mapping[str, Any]) -> dict[str, Any]:
    """The normalised values that differ from the (normalised) base."""
    out = {}
    for key, value in values.items():
        v = normalise(value, key)
        if key in base and normalise(base[key], key) == v:
            continue
        out[key] = v
    return out


def expand_group(axes: Mapping[str, Sequence[Any]], group: str = "sweep"
                 ) -> list[dict[str, Any]]:
    """All combinations of one sweep group's axes (product), in config order."""
    if not isinstance(axes, Mapping) or not axes:
        raise SweepError(f"{group}.axes: {axes!r}; allowed: a mapping axis -> list of values")
    names = list(axes)
    lists = []
    for name in names:
        values = axes[name]
        if not isinstance(values, list) or not values:
            raise SweepError(f"{group}.axes.{name}: {values!r}; allowed: a non-empty list")
        lists.append(values)
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*lists)]
