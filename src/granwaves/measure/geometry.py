"""Exact areas of disks cut by horizontal lines (for phi in slabs and profile bins)."""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, error_model="numpy")
def disk_area_below(h, r):
    """Area of a disk of radius r below the line at height h above its centre [d^2].

    A(h) = r^2 (pi - acos(h/r)) + h sqrt(r^2 - h^2) for |h| < r, 0 below, pi r^2 above.
    """
    if h <= -r:
        return 0.0
    if h >= r:
        return math.pi * r * r
    return r * r * (math.pi - math.acos(h / r)) + h * math.sqrt(r * r - h * h)


@njit(cache=True, error_model="numpy")
def disk_slab_area(zc, r, lo, hi):
    """Area of the disk (centre height zc, radius r) inside the slab lo <= z <= hi [d^2]."""
    if zc + r <= lo or zc - r >= hi:
        return 0.0
    return disk_area_below(hi - zc, r) - disk_area_below(lo - zc, r)
