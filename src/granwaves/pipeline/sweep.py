"""Sweep groups expanded into points (docs/workflow.md).

A study's runs are the union of its sweep groups; a group is the Cartesian product of its
axes (`{axis: [values...]}`) with the rows of its `zip` (`{axis: [values...]}`, every list of
one length; row i holds the i-th value of each, as Python's zip); an axis is any RunConfig
field or a forcing axis of `resolve.FORCING_AXES`. A run's point holds the axis values that
differ from the study's base (`reduce_point`), named canonically (granwaves.points): a point
equal to the base collapses onto the base run, so two sweep groups that name the same
physical run share one job and one file.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from typing import Any

from granwaves.errors import SweepError, did_you_mean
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


#: The keys of a sweep group (config `studies.<study>.sweeps[i]`).
GROUP_KEYS = ("axes", "name", "zip")


def check_group_keys(group: Mapping[str, Any], where: str = "sweep") -> None:
    """SweepError naming each key of `group` not in GROUP_KEYS (the planner reads dicts that
    never met the workflow's schema, so a misspelt 'axis' must not pass as no axes)."""
    problems = []
    for key in [k for k in group if k not in GROUP_KEYS]:
        problems.append(f"{where}.{key}: unknown key (given {group[key]!r})"
                        f"{did_you_mean(key, GROUP_KEYS)}; allowed: "
                        f"{', '.join(GROUP_KEYS)}")
    if problems:
        raise SweepError(problems)


def expand_group(axes: Mapping[str, Sequence[Any]] | None, group: str = "sweep",
                 zipped: Mapping[str, Sequence[Any]] | None = None) -> list[dict[str, Any]]:
    """One sweep group's points: the product of `axes` with the rows of `zipped`.

    axes: {axis: [values]} (lists of any lengths n_a); zipped: {axis: [values]}, every list of
    one length m, row i = {axis: list[i]}. Either may be None or empty, not both. Returns
    prod(n_a) * m points (m = 1 without zip), in config order: the axes product outer (last
    axis fastest), the zipped rows inner; each point a dict axis -> value.
    """
    problems: list[str] = []
    lists = _lists({} if axes is None else axes, f"{group}.axes", problems)
    rows = _lists({} if zipped is None else zipped, f"{group}.zip", problems)
    if not axes and not zipped and not problems:
        problems.append(f"{group}.axes: {axes!r}; allowed: a mapping axis -> list of values "
                        "(or a non-empty zip)")
    for name in [n for n in rows if n in lists]:
        problems.append(f"{group}.zip.{name}: {rows[name]!r}, also in {group}.axes; allowed: "
                        "each axis in axes or in zip, not both")
    lengths = {name: len(values) for name, values in rows.items()}
    if len(set(lengths.values())) > 1:
        given = ", ".join(f"{name} {n}" for name, n in lengths.items())
        problems.append(f"{group}.zip: lists of lengths {given}; allowed: lists of one length "
                        "(row i takes the i-th value of each)")
    if problems:
        raise SweepError(problems)
    zip_rows = [dict(zip(rows, row, strict=True)) for row in zip(*rows.values(), strict=True)]
    # no zip is one empty row, so that the product alone is the group as before
    return [{**dict(zip(lists, combo, strict=True)), **row}
            for combo in itertools.product(*lists.values()) for row in zip_rows or [{}]]


def _lists(mapping: Any, where: str, problems: list[str]) -> dict[str, list]:
    """The axis -> non-empty list entries of `mapping` (`where`: its key path); a problem
    appended for each that is not one."""
    if not isinstance(mapping, Mapping):
        problems.append(f"{where}: {mapping!r}; allowed: a mapping axis -> list of values")
        return {}
    out = {}
    for name, values in mapping.items():
        if not isinstance(values, list) or not values:
            problems.append(f"{where}.{name}: {values!r}; allowed: a non-empty list")
        else:
            out[name] = values
    return out
