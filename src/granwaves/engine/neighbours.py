"""Verlet neighbour list with a skin, built through a cell list (numba).

Each free grain i owns S fixed slots: the ids of its neighbours j (free grains j > i, and
every wall grain within reach), the tangential displacement xi of that pair and its normal
damping gamma_n. A rebuild keeps the history of every pair that survives by looking the
neighbour id up in the old slots, so contacts do not notice a rebuild (issue 2 test). The
list stays valid while no relative displacement exceeds the skin: integrate.py rebuilds
when 2 * (largest free-grain displacement) or (largest free-grain displacement + wall
displacement) exceeds it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from granwaves.engine.contacts import ESCAPED, OK, OVERFLOW, minimum_image


@njit(cache=True)
def build_neighbours(pos, rad, mass, n_free, length, gap, skin, damping_scale, nbr, nn, hist,
                     gam, pos_build, info):
    """Rebuild the neighbour slots from positions pos [N + N_wall, 2] and radii rad.

    damping_scale: 2 zeta sqrt(kn), so that gamma_n = damping_scale * sqrt(m*) with
    m* = m_i m_j / (m_i + m_j), or m_i against a wall grain (infinite mass).
    Returns OK, OVERFLOW (a grain has more than S neighbours: the caller grows S and calls
    again) or ESCAPED (a grain left the gap, or a position is not finite); info[1] = grain.
    """
    n_total = pos.shape[0]
    n_slots = nbr.shape[1]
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
    head = np.full(ncx * ncz, -1, np.int64)
    nxt = np.empty(n_total, np.int64)
    cx_of = np.empty(n_total, np.int64)
    cz_of = np.empty(n_total, np.int64)
    for k in range(n_total):
        x = pos[k, 0]
        z = pos[k, 1]
        if not (math.isfinite(x) and math.isfinite(z)) or z < z_lo or z >= gap + cell:
            info[1] = k
            return ESCAPED
        cx = int(x / cwx)
        if cx >= ncx:
            cx = ncx - 1
        elif cx < 0:
            cx = 0
        cz = int((z - z_lo) / cell)
        cx_of[k] = cx
        cz_of[k] = cz
        c = cz * ncx + cx
        nxt[k] = head[c]
        head[c] = k
    dcx_lo, dcx_hi = (-1, 2) if ncx > 1 else (0, 1)
    old_ids = np.empty(n_slots, np.int64)
    old_hist = np.empty(n_slots)
    for i in range(n_free):
        n_old = nn[i]
        for s in range(n_old):
            old_ids[s] = nbr[i, s]
            old_hist[s] = hist[i, s]
        count = 0
        xi = pos[i, 0]
        zi = pos[i, 1]
        ri = rad[i]
        for dcz in range(-1, 2):
            cz = cz_of[i] + dcz
            if cz < 0 or cz >= ncz:
                continue
            for dcx in range(dcx_lo, dcx_hi):
                cx = (cx_of[i] + dcx) % ncx
                j = head[cz * ncx + cx]
                while j >= 0:
                    if j > i:  # free pairs once (j > i); wall grains have ids >= n_free
                        dx = minimum_image(pos[j, 0] - xi, length)
                        dz = pos[j, 1] - zi
                        reach = ri + rad[j] + skin
                        if dx * dx + dz * dz < reach * reach:
                            if count == n_slots:
                                info[1] = i
                                nn[i] = n_old  # keep the old row consistent for a retry
                                for s in range(n_old):
                                    nbr[i, s] = old_ids[s]
                                    hist[i, s] = old_hist[s]
                                return OVERFLOW
                            h = 0.0
                            for s in range(n_old):
                                if old_ids[s] == j:
                                    h = old_hist[s]
                                    break
                            if j < n_free:
                                m_red = mass[i] * mass[j] / (mass[i] + mass[j])
                            else:
                                m_red = mass[i]
                            nbr[i, count] = j
                            hist[i, count] = h
                            gam[i, count] = damping_scale * math.sqrt(m_red)
                            count += 1
                    j = nxt[j]
        nn[i] = count
        pos_build[i, 0] = xi
        pos_build[i, 1] = zi
    return OK
