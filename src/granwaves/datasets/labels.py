"""Conditions and numbers as a reader names them, for every table, legend and caption.

A condition is named by its physics, from its swept values ("H = 80 d, phi = 0.74,
k_n = 3 x 10^4"), never by its path tokens (`gap_height~80/kn~30000/...`): the keys that set
only the numerics of a run (how long it is recorded, its grain count at a given H, the
overlap guard) are left out, unless two conditions would then read the same. Numbers
outside 10^-4..10^3 read "1.7 x 10^3", not "1.67e+03".
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

from granwaves.config import RECORD_KEYS
from granwaves.points import REPLICA_KEY

#: Each swept key as a reader names it: (plain symbol, TeX symbol, unit).
PHYSICS_NAMES = {
    "gap_height": ("H", "H", " d"),
    "cell": ("cell", "cell", ""),
    "phi": ("phi", r"\phi", ""),
    "kn": ("k_n", "k_n", ""),
    "kt_ratio": ("k_t/k_n", "k_t/k_n", ""),
    "restitution": ("e", "e", ""),
    "friction": ("mu_p", r"\mu_p", ""),
    "forcing_amplitude": ("F", "F", " P/d"),
    "forcing_direction": ("force along", "force along", ""),
    "omega_ratio": ("omega/omega*", r"\omega/\omega^*", ""),
    "n_grains": ("N", "N", ""),
    REPLICA_KEY: ("replica", "replica", ""),
}
#: The Lees-Edwards cell's gap_height is its period along z, L_z; the cell itself is named
#: first ("Lees-Edwards, L_z = 80 d, phi = 0.78"), the wall cell (the default) not at all.
LEES_EDWARDS = "lees_edwards"
LEES_EDWARDS_NAMES = {**PHYSICS_NAMES, "gap_height": ("L_z", "L_z", " d")}
#: Keys that set a run's numerics, not its physics (with H given, n_grains sets the cell
#: length at the study's aspect ratio): left out of a label while it stays unique.
NUMERICS_KEYS = (*RECORD_KEYS, "n_grains", "max_overlap", "dt_fraction")
#: The keys named first, in this order; the others follow sorted.
FIRST_KEYS = ("gap_height", "phi")


def number(value: float, digits: int = 2, tex: bool = False) -> str:
    """`value` with `digits` significant digits, as "1.7 x 10^3" (TeX: 1.7 \\times 10^{3})
    outside 10^-4..10^3; inside it, plainly, with at least its integer digits (836, 0.78)."""
    if not math.isfinite(value) or value == 0:
        return f"{value:g}"
    exponent = math.floor(math.log10(abs(value)))
    if -4 <= exponent < 3:
        return f"{value:.{max(digits, exponent + 1)}g}"
    mantissa = f"{value / 10**exponent:.{digits}g}"
    if mantissa == "10":  # rounded up into the next decade
        mantissa, exponent = "1", exponent + 1
    return (rf"{mantissa}\times10^{{{exponent}}}" if tex else f"{mantissa} x 10^{exponent}")


def _value_text(value: Any, tex: bool) -> str:
    if isinstance(value, list | tuple):
        return ", ".join(_value_text(v, tex) for v in value)
    if isinstance(value, bool) or not isinstance(value, int | float):
        return str(value)
    # a swept value as the config gives it (0.775 stays 0.775), large ones as 3 x 10^4
    return number(value, digits=6, tex=tex) if abs(value) >= 1e3 else f"{value:g}"


def key_label(key: str, value: Any, tex: bool = False, lees_edwards: bool = False) -> str:
    """'H = 80 d', 'phi = 0.74' (TeX: '$\\phi$ = 0.74') for one swept value ('L_z = 80 d' in
    a Lees-Edwards condition)."""
    names = LEES_EDWARDS_NAMES if lees_edwards else PHYSICS_NAMES
    plain, symbol, unit = names.get(key, (key.replace("_", " "),) * 2 + ("",))
    text = _value_text(value, tex)
    if key == REPLICA_KEY:
        return f"replica {text}"
    if tex:
        value_tex = f"${text}$" if "times" in text else text
        return f"${symbol}$ = {value_tex}{unit}" if symbol != plain or "_" in symbol \
            else f"{symbol} = {value_tex}{unit}"
    return f"{plain} = {text}{unit}"


def _ordered(point: Mapping[str, Any]) -> list[str]:
    return [k for k in FIRST_KEYS if k in point] + sorted(k for k in point
                                                           if k not in FIRST_KEYS)


def condition_label(point: Mapping[str, Any], tex: bool = False,
                    numerics: bool = False) -> str:
    """The physics of a point: its swept values, named, comma-separated, without the
    numerics keys (unless `numerics`); 'the base condition' for none."""
    bulk = point.get("cell") == LEES_EDWARDS
    keys = [k for k in _ordered(point) if (numerics or k not in NUMERICS_KEYS)
            and not (bulk and k == "cell")]
    label = ", ".join(key_label(k, point[k], tex, bulk) for k in keys)
    if bulk:
        return f"Lees-Edwards, {label}" if label else "Lees-Edwards"
    return label or "the base condition"


def condition_labels(points: Sequence[Mapping[str, Any]], tex: bool = False) -> list[str]:
    """condition_label of each point; the points whose labels would coincide with another
    point's get their numerics keys too."""
    labels = [condition_label(p, tex) for p in points]
    return [condition_label(p, tex, numerics=True) if labels.count(label) > 1 else label
            for p, label in zip(points, labels, strict=True)]


def dataset_condition_labels(ds, tex: bool = False) -> dict[str, str]:
    """{condition: label} of a dataset with `condition` and `condition_swept_values` (JSON
    per condition), e.g. spontaneous.nc, dispersion.nc."""
    points = [json.loads(str(v)) for v in ds["condition_swept_values"].values]
    return dict(zip((str(c) for c in ds["condition"].values), condition_labels(points, tex),
                    strict=True))
