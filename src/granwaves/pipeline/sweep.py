"""Sweep groups expanded into points (docs/workflow.md).

A study's runs are the union of its sweep groups; a group is the Cartesian product of its
axes (`{axis: [values...]}`); an axis is any RunConfig field or a forcing axis of
`resolve.FORCING_AXES`. A run's point holds the axis values that differ from the study's base
(`reduce_point`), named canonically (granwaves.points): a point equal to the base collapses
onto the base run, so two sweep groups that name the same physical run share one job and one
file.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from typing import Any

from granwaves.errors import SweepError
from granwaves.points import normalise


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
