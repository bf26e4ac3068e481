"""Verlet neighbour list with a skin, built through a cell list (numba).

The cell list is counting-sorted: the grains of each cell lie together, in descending id,
with copies of their positions and radii, so that the scan of a neighbouring cell reads
contiguous memory and stops at the first id <= i (each free pair is listed once, j > i).

The list is flat, one entry per pair, grouped by rows: the pairs of free grain i are the
entries nbr_start[i] <= p < nbr_start[i + 1] of pair_i (= i), nbr (the neighbour id j: free
grains j > i, and every wall grain within reach), hist (the tangential displacement xi of
the pair) and gam (its normal damping gamma_n). The force loop runs over the pairs in one
loop (contacts.py); the row offsets serve the rebuild and the sort. A rebuild keeps the
history (and the damping, which depends on the two masses only) of every pair that
survives by looking the neighbour id up in the old row, so contacts do not notice a rebuild
(test_engine_neighbours.py). The list stays valid while no two grains that can meet have
moved by more than the skin relative to each other: integrate.py rebuilds when
2 * (largest displacement less the walls' shear flow u(z) t) + (V / H) (2 r_max + skin) t
exceeds it, the second term bounding how far u(z) moves two grains apart whose heights
differ by what a contact allows.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from granwaves.engine.contacts import ESCAPED, OK, OVERFLOW, minimum_image


@njit(inline="always", cache=True, error_model="numpy")
def _origin(k, n_free, ghost_of, n_ghost):
    """The grain row k stands for: a ghost row's free grain, else k itself."""
    if k < n_free or k >= n_free + n_ghost:
        return k
    return ghost_of[k - n_free]


@njit(cache=True, error_model="numpy")
def _old_entry(old_start, old_ids, row, partner, n_free, old_ghost_of, n_old_ghost):
    """Index in the old list of row `row`'s pair with the grain `partner` stands for (ghost
    rows compared by the grain they copy), or -1."""
    for s in range(old_start[row], old_start[row + 1]):
        if _origin(old_ids[s], n_free, old_ghost_of, n_old_ghost) == partner:
            return s
    return -1


@njit(cache=True, error_model="numpy")
def build_neighbours(pos, rad, mass, n_free, length, gap, skin, damping_scale, pair_i, nbr,
                     nbr_start, hist, gam, pos_build, ghost_of, n_ghost, old_ghost_of,
                     n_old_ghost):
    """Rebuild the pair list from positions pos [N + N_wall, 2] and radii rad; store the
    positions of the build in pos_build [N, 2]. Callers pass every argument by keyword
    (the names of the records' fields, records.py).

    Lees-Edwards cell: rows N .. N + n_ghost - 1 of pos and rad are ghosts, the image above
    of free grain ghost_of[g] (integrate.py), listed like wall grains; a pair keeps its
    history when it crosses the sliding boundary: pairs are matched by the grains they
    stand for (old_ghost_of [n_old_ghost]: the ghosts of the old list), in the row of
    either grain (a wrap can turn the ghost pair (i, ghost of j) into the free pair (j, i)).
    The wall cell passes n_ghost = n_old_ghost = 0.

    pair_i, nbr, hist, gam [capacity]; nbr_start [N + 1]. damping_scale: 2 zeta sqrt(kn), so
    that gamma_n = damping_scale * sqrt(m*) with m* = m_i m_j / (m_i + m_j), or m_i against a
    wall grain (infinite mass).
    Returns (status, grain): OK (grain -1), OVERFLOW (more pairs than the capacity: the old
    list is restored, the caller grows the capacity and calls again; grain: the row
    reached) or ESCAPED (that grain left the gap, or its position is not finite).
    """
    n_total = pos.shape[0]
    capacity = nbr.shape[0]
    rmax = 0.0
    for k in range(n_total):
        if rad[k] > rmax:
            rmax = rad[k]
    cell = 2.0 * rmax + skin
    ncx = int(length / cell)
    if ncx < 3:
        ncx = 1  # one column: every grain meets every other through the minimum image
    cwx = length / ncx
    z_lo = -cell
    ncz = int((gap + 2.0 * cell) / cell) + 1
    n_cells = ncx * ncz
    cell_of = np.empty(n_total, np.int64)
    cx_of = np.empty(n_total, np.int64)
    cz_of = np.empty(n_total, np.int64)
    cell_start = np.zeros(n_cells + 1, np.int64)
    for k in range(n_total):
        x = pos[k, 0]
        z = pos[k, 1]
        if not (math.isfinite(x) and math.isfinite(z)) or z < z_lo or z >= gap + cell:
            return ESCAPED, k
        cx = int(x / cwx)
        if cx >= ncx:
            cx = ncx - 1
        elif cx < 0:
            cx = 0
        cz = int((z - z_lo) / cell)
        cx_of[k] = cx
        cz_of[k] = cz
        c = cz * ncx + cx
        cell_of[k] = c
        cell_start[c + 1] += 1
    for c in range(n_cells):
        cell_start[c + 1] += cell_start[c]
    # the grains of each cell in descending id, with their x, z, r beside them
    fill = cell_start[:n_cells].copy()
    member = np.empty(n_total, np.int64)
    member_x = np.empty(n_total)
    member_z = np.empty(n_total)
    member_r = np.empty(n_total)
    for k in range(n_total - 1, -1, -1):
        c = cell_of[k]
        m = fill[c]
        member[m] = k
        member_x[m] = pos[k, 0]
        member_z[m] = pos[k, 1]
        member_r[m] = rad[k]
        fill[c] = m + 1
    dcx_lo, dcx_hi = (-1, 2) if ncx > 1 else (0, 1)
    periodic = n_ghost > 0 or n_old_ghost > 0
    old_start = nbr_start.copy()
    n_old = old_start[n_free]
    old_rows = pair_i[:n_old].copy()
    old_ids = nbr[:n_old].copy()
    old_hist = hist[:n_old].copy()
    old_gam = gam[:n_old].copy()
    count = 0
    for i in range(n_free):
        nbr_start[i] = count
        xi = pos[i, 0]
        zi = pos[i, 1]
        ri = rad[i]
        for dcz in range(-1, 2):
            cz = cz_of[i] + dcz
            if cz < 0 or cz >= ncz:
                continue
            for dcx in range(dcx_lo, dcx_hi):
                # periodic column by one comparison: an integer modulo is a division,
                # ~40 cycles, nine times per grain
                cx = cx_of[i] + dcx
                if cx < 0:
                    cx += ncx
                elif cx >= ncx:
                    cx -= ncx
                c = cz * ncx + cx
                for m in range(cell_start[c], cell_start[c + 1]):
                    j = member[m]
                    if j <= i:  # descending ids: the rest of the cell is <= i too
                        break
                    dx = minimum_image(member_x[m] - xi, length)
                    dz = member_z[m] - zi
                    reach = ri + member_r[m] + skin
                    if dx * dx + dz * dz < reach * reach:
                        if count == capacity:  # restore the old list for a retry
                            nbr_start[:] = old_start
                            pair_i[:n_old] = old_rows
                            nbr[:n_old] = old_ids
                            hist[:n_old] = old_hist
                            gam[:n_old] = old_gam
                            return OVERFLOW, i
                        jo = _origin(j, n_free, ghost_of, n_ghost)
                        old = _old_entry(old_start, old_ids, i, jo, n_free, old_ghost_of,
                                         n_old_ghost)
                        if old < 0 and periodic and jo < n_free:
                            old = _old_entry(old_start, old_ids, jo, i, n_free,
                                             old_ghost_of, n_old_ghost)
                        pair_i[count] = i
                        nbr[count] = j
                        if old >= 0:  # a listed pair keeps its history and damping
                            hist[count] = old_hist[old]
                            gam[count] = old_gam[old]
                        else:
                            if jo < n_free:
                                m_red = mass[i] * mass[jo] / (mass[i] + mass[jo])
                            else:
                                m_red = mass[i]
                            hist[count] = 0.0
                            gam[count] = damping_scale * math.sqrt(m_red)
                        count += 1
        pos_build[i, 0] = xi
        pos_build[i, 1] = zi
    nbr_start[n_free] = count
    return OK, -1


def listed_pairs(pairs, n_free: int) -> tuple[np.ndarray, np.ndarray]:
    """(i [P], j [P]) of the P listed pairs of `pairs`, in list order (i: the row, a free
    grain)."""
    n_pairs = int(pairs.nbr_start[n_free])
    return pairs.pair_i[:n_pairs].astype(np.int64), pairs.nbr[:n_pairs].astype(np.int64)
