"""Exact disk-slab areas against quadrature, limits and additivity."""

import math

import numpy as np
import pytest

from granwaves.measure.geometry import disk_area_below, disk_slab_area

AREA_ABS_TOL = 1e-9  # [d^2], exact identities
QUAD_ABS_TOL = 1e-6  # [d^2], against a trapezoid quadrature of the chord length


def _quadrature(zc, r, lo, hi, n=200001):
    z = np.linspace(max(lo, zc - r), min(hi, zc + r), n)
    if z[-1] <= z[0]:
        return 0.0
    chord = 2.0 * np.sqrt(np.maximum(r * r - (z - zc) ** 2, 0.0))
    return float(np.trapezoid(chord, z))


@pytest.mark.parametrize("zc, r, lo, hi", [
    (0.0, 0.5, -1.0, 1.0),  # whole disk
    (0.3, 0.5, 0.0, 1.0),  # cut below
    (0.9, 0.75, 0.0, 1.0),  # cut above and below
    (0.5, 0.25, 0.4, 0.6),  # thin slab through the centre
    (5.0, 0.5, 0.0, 1.0),  # far away
])
def test_slab_area_matches_quadrature(zc, r, lo, hi):
    assert disk_slab_area(zc, r, lo, hi) == pytest.approx(_quadrature(zc, r, lo, hi),
                                                          abs=QUAD_ABS_TOL)


def test_limits_and_additivity():
    r = 0.7
    assert disk_area_below(-r, r) == 0.0
    assert disk_area_below(r, r) == pytest.approx(math.pi * r * r, abs=AREA_ABS_TOL)
    assert disk_area_below(0.0, r) == pytest.approx(0.5 * math.pi * r * r, abs=AREA_ABS_TOL)
    edges = np.linspace(-1.0, 1.0, 9)
    parts = sum(disk_slab_area(0.13, r, a, b) for a, b in zip(edges[:-1], edges[1:],
                                                              strict=True))
    assert parts == pytest.approx(math.pi * r * r, abs=AREA_ABS_TOL)
