"""Spatial ordering of the grains in memory, for cache locality at large N.

The packing puts grains on random lattice sites and the shear mixes them along x, so the
grain index soon says nothing of position and, at large N, the passes over the grains wait
on memory (BENCHMARKS.md). Sorting by (z band, x cell) every strain keeps neighbours close
in memory: grains hardly change band, and the shear moves them along x by about one cell
per band and strain.

Sorting renumbers the free grains: every per-grain array is permuted, the neighbour ids are
mapped to the new numbers (and the grains the Lees-Edwards ghost rows copy), and each
free pair is moved to the row of its smaller index (the row neighbours.py searches for the
history at the next rebuild), so no contact history is lost. It happens at step counts
fixed by the schedule, so runs stay reproducible.
"""

from __future__ import annotations

import numpy as np

from granwaves.engine.neighbours import listed_pairs
from granwaves.engine.records import Pairs
from granwaves.engine.state import State

#: Fields of Grains whose first axis is the free grain (pos and rad: their first N rows).
PER_GRAIN = ("vel", "spin", "diameter", "mass", "inv_mass", "inertia", "inv_inertia",
             "pos_build", "force", "torque", "vel_pred", "sin_kz", "cos_kz")


def sort_grains(state: State, cell: float) -> np.ndarray:
    """Renumber the free grains in (z band, x cell) order, bands and cells `cell` wide [d].

    Returns new_id [N]: grain i before the sort is grain new_id[i] after it."""
    g = state.grains
    n = state.n_free
    pos = g.pos
    n_x = max(1, int(state.length / cell))
    key = (np.floor(pos[:n, 1] / cell).astype(np.int64) * (n_x + 1)
           + np.minimum((pos[:n, 0] / cell).astype(np.int64), n_x))
    perm = np.argsort(key, kind="stable")
    new_id = np.empty(n, np.int64)
    new_id[perm] = np.arange(n)
    pos[:n] = pos[perm]
    g.rad[:n] = g.rad[perm]
    state.grains = g._replace(**{name: getattr(g, name)[perm].copy() for name in PER_GRAIN})
    _renumber_pairs(state.pairs, new_id, n)
    ghosts = state.pairs.ghost_of[:state.counters.n_ghost]  # Lees-Edwards ghost rows
    ghosts[:] = new_id[ghosts]
    return new_id


def _renumber_pairs(pairs: Pairs, new_id: np.ndarray, n_free: int) -> None:
    """The pair list in the new numbering, each free pair in the row of its smaller index
    (xi and gamma_n are symmetric in the pair: the tangent and the relative velocity both
    change sign); the pairs of a row keep their relative order."""
    rows, js = listed_pairs(pairs, n_free)
    i_new = new_id[rows]
    free = js < n_free
    j_new = np.where(free, new_id[np.where(free, js, 0)], js)
    row = np.where(free, np.minimum(i_new, j_new), i_new)
    other = np.where(free, np.maximum(i_new, j_new), j_new)
    order = np.argsort(row, kind="stable")
    n_pairs = rows.size
    pairs.pair_i[:n_pairs] = row[order]
    pairs.nbr[:n_pairs] = other[order]
    pairs.hist[:n_pairs] = pairs.hist[:n_pairs][order]
    pairs.gam[:n_pairs] = pairs.gam[:n_pairs][order]
    pairs.nbr_start[0] = 0
    np.cumsum(np.bincount(row, minlength=n_free), out=pairs.nbr_start[1:])
