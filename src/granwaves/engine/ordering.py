"""Spatial ordering of the grains in memory, for cache locality at large N.

The packing puts grains on random lattice sites and the shear mixes them along x, so the
grain index soon says nothing of position and, beyond ~4000 grains, the force loop waits on
memory (33 ns per particle-step at N = 8000 against 22 at N = 2000, unsorted). Sorting by
(z band, x cell) every strain keeps neighbours close in memory: grains hardly change band,
and the shear moves them along x by about one cell per band and strain.

Sorting renumbers the free grains: every per-grain array is permuted, the neighbour ids are
mapped to the new numbers, and each free pair is moved to the row of its smaller index (the
row neighbours.py searches for the history at the next rebuild), so no contact history is
lost. It happens at step counts fixed by the schedule, so runs stay reproducible.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from granwaves.engine.contacts import OK, OVERFLOW
from granwaves.engine.state import State, grow_slots

#: Arrays whose first axis is the free grain (pos and rad: their first N rows).
PER_GRAIN = ("vel", "spin", "diameter", "mass", "inv_mass", "inertia", "inv_inertia", "nbr",
             "nn", "hist", "gam", "pos_build", "force", "torque", "vel_pred", "sin_kz",
             "cos_kz")


def sort_grains(state: State, cell: float) -> np.ndarray:
    """Renumber the free grains in (z band, x cell) order, bands and cells `cell` wide [d].

    Returns new_id [N]: grain i before the sort is grain new_id[i] after it."""
    a = state.arrays
    n = state.n_free
    pos = a["pos"]
    n_x = max(1, int(state.length / cell))
    key = (np.floor(pos[:n, 1] / cell).astype(np.int64) * (n_x + 1)
           + np.minimum((pos[:n, 0] / cell).astype(np.int64), n_x))
    perm = np.argsort(key, kind="stable")
    new_id = np.empty(n, np.int64)
    new_id[perm] = np.arange(n)
    pos[:n] = pos[perm]
    a["rad"][:n] = a["rad"][perm]
    for name in PER_GRAIN:
        a[name] = a[name][perm].copy()
    _map_ids(a["nbr"], a["nn"], new_id, n)
    while _move_pairs(a["nbr"], a["nn"], a["hist"], a["gam"], n) != OK:
        grow_slots(state)  # a row was full: more slots, then finish moving the pairs
    return new_id


@njit(cache=True)
def _map_ids(nbr, nn, new_id, n_free):
    """Neighbour ids of free grains through new_id (wall ids are unchanged)."""
    for i in range(n_free):
        for s in range(nn[i]):
            j = nbr[i, s]
            if j < n_free:
                nbr[i, s] = new_id[j]


@njit(cache=True)
def _move_pairs(nbr, nn, hist, gam, n_free):
    """Move each free pair (i, j) with j < i to row j (xi and gamma_n are symmetric in the
    pair: the tangent and the relative velocity both change sign). Returns OK, or OVERFLOW
    when a row is full (call again after growing the slots: it resumes)."""
    n_slots = nbr.shape[1]
    for i in range(n_free):
        s = 0
        while s < nn[i]:
            j = nbr[i, s]
            if j < i:
                if nn[j] == n_slots:
                    return OVERFLOW
                t = nn[j]
                nbr[j, t] = i
                hist[j, t] = hist[i, s]
                gam[j, t] = gam[i, s]
                nn[j] = t + 1
                last = nn[i] - 1  # fill the hole with the row's last entry
                nbr[i, s] = nbr[i, last]
                hist[i, s] = hist[i, last]
                gam[i, s] = gam[i, last]
                nn[i] = last
            else:
                s += 1
    return OK
