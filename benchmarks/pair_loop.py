"""Why the force loop is one loop over pairs: the branch predictor, not the cache.

    .venv/bin/python benchmarks/pair_loop.py         # ~2 min on an idle core

Times the contact-force loop alone (the engine's `contact_forces` on its packed rows, and
beside it the same physics as a loop over grains with an inner loop over each grain's pairs
on the records' arrays, the engine's earlier layout) on four states of the paper cell that
differ in one thing each:

- "2000": a sheared paper cell (2000 grains);
- "2000 x 4": that state copied four times along x (8000 grains, the memory footprint of an
  8000-grain cell, but the same sequence of branch outcomes repeated four times);
- "2000 x 4, shuffled": the same, with the order of the pairs inside each row shuffled in
  the last three copies (same memory, same physics, a new branch sequence in each copy);
- "8000": a sheared 8000-grain cell.

Both loops cost what the length of the branch sequence allows (how much of one sweep the
predictor learns), not what N or the memory footprint say: the copies cost what the
original costs until their pair order is shuffled. The row loop pays for two branches, its
inner loop's exit (trip counts 0-8, a new one per grain) and the contact test; the flat
loop has only the contact test. Figures: BENCHMARKS.md.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
from numba import njit

from granwaves.config import RunConfig
from granwaves.engine.contacts import (
    WF_BOTTOM_X,
    WF_BOTTOM_Z,
    WF_TOP_X,
    WF_TOP_Z,
    contact_forces,
    minimum_image,
    spring_dashpot,
)
from granwaves.engine.ordering import PER_GRAIN
from granwaves.engine.packed import packed_copy
from granwaves.engine.records import Pairs
from granwaves.engine.run import prepared_state
from granwaves.engine.state import State

# The numerics of BENCHMARKS.md's engine figures (dt = t_c/50, skin 0.1 d), not the schema
# defaults (the study's 0.08 and 0.3 d), so that the figures stay comparable.
PAPER = dict(gap_height=40.0, phi=0.78, restitution=0.5, kn=1.0e6, record_strain=1000.0,
             checkpoint_every_strain=0.0, dt_fraction=0.02, neighbour_skin=0.1)


@njit(cache=True)
def row_loop_forces(pos, vel, spin, vel_pred, rad, nbr, nbr_start, hist, gam, force, torque,
                    n_free, n_wall_bottom_end, length, dt, kn, kt, mu, wall_speed,
                    wall_force):
    """The same forces as contact_forces, as a loop over grains i with an inner loop over
    i's pairs (i's data and force kept in registers). Reference for this benchmark only."""
    for i in range(n_free):
        xi_ = pos[i, 0]
        zi = pos[i, 1]
        ri = rad[i]
        wi = spin[i]
        fxi = 0.0
        fzi = 0.0
        ti = 0.0
        for p in range(nbr_start[i], nbr_start[i + 1]):
            j = nbr[p]
            dx = minimum_image(pos[j, 0] - xi_, length)
            dz = pos[j, 1] - zi
            rj = rad[j]
            rs = ri + rj
            d2 = dx * dx + dz * dz
            if d2 >= rs * rs:
                hist[p] = 0.0
                continue
            r = math.sqrt(d2)
            nx = dx / r
            nz = dz / r
            if j < n_free:
                vxj = vel[j, 0]
                vzj = vel[j, 1]
                rot = ri * wi + rj * spin[j]
                vn = ((vel_pred[i, 0] - vel_pred[j, 0]) * nx
                      + (vel_pred[i, 1] - vel_pred[j, 1]) * nz)
            else:
                vxj = -wall_speed if j < n_wall_bottom_end else wall_speed
                vzj = 0.0
                rot = ri * wi
                vn = (vel_pred[i, 0] - vxj) * nx + vel_pred[i, 1] * nz
            vt = (vel[i, 1] - vzj + rot * nx) * nx - (vel[i, 0] - vxj - rot * nz) * nz
            fn, ft, hist[p] = spring_dashpot(rs - r, vn, vt, hist[p], gam[p], kn, kt, mu, dt)
            fx = -fn * nx - ft * nz
            fz = -fn * nz + ft * nx
            fxi += fx
            fzi += fz
            ti += ri * ft
            if j < n_free:
                force[j, 0] -= fx
                force[j, 1] -= fz
                torque[j] += rj * ft
            elif j < n_wall_bottom_end:
                wall_force[WF_BOTTOM_X] -= fx
                wall_force[WF_BOTTOM_Z] -= fz
            else:
                wall_force[WF_TOP_X] -= fx
                wall_force[WF_TOP_Z] -= fz
        force[i, 0] += fxi
        force[i, 1] += fzi
        torque[i] += ti


def sheared(n_grains: int, prep_strain: float) -> State:
    cfg = RunConfig.from_dict({**PAPER, "n_grains": n_grains, "growth_strain": prep_strain,
                               "transient_strain": prep_strain})
    return prepared_state(cfg, "record")[0]


def tiled(state: State, copies: int, shuffle_rows: bool) -> State:
    """The free grains and walls of `state` repeated `copies` times along x (pairs across
    the periodic seam keep their old partner ids: a handful, irrelevant for timing)."""
    g, pairs = state.grains, state.pairs
    n = state.n_free
    n_bottom = state.params.n_wall_bottom
    n_wall = g.pos.shape[0] - n
    length = state.length
    n_pairs = int(pairs.nbr_start[n])
    grains = g._replace(**{name: np.concatenate([getattr(g, name)] * copies)
                           for name in PER_GRAIN})
    shift = [np.array([c * length, 0.0]) for c in range(copies)]
    pos = np.concatenate([g.pos[:n] + s for s in shift]
                         + [g.pos[n:n + n_bottom] + s for s in shift]
                         + [g.pos[n + n_bottom:] + s for s in shift])
    rad = np.concatenate([g.rad[:n]] * copies + [g.rad[n:n + n_bottom]] * copies
                         + [g.rad[n + n_bottom:]] * copies)
    grains = grains._replace(pos=pos, rad=rad)
    rng = np.random.default_rng(0)
    js, rows, hists, gams = [], [], [], []
    for c in range(copies):
        j = pairs.nbr[:n_pairs].astype(np.int64)
        bottom = (j >= n) & (j < n + n_bottom)
        top = j >= n + n_bottom
        jc = j + c * n
        jc[bottom] = copies * n + c * n_bottom + (j[bottom] - n)
        jc[top] = copies * (n + n_bottom) + c * (n_wall - n_bottom) + (j[top] - n - n_bottom)
        order = np.arange(n_pairs)
        if shuffle_rows and c > 0:
            starts = pairs.nbr_start
            for i in range(n):
                lo, hi = starts[i], starts[i + 1]
                order[lo:hi] = lo + rng.permutation(hi - lo)
        js.append(jc[order])
        rows.append(pairs.pair_i[:n_pairs][order] + c * n)
        hists.append(pairs.hist[:n_pairs][order])
        gams.append(pairs.gam[:n_pairs][order])
    big_pairs = Pairs(
        pair_i=np.concatenate(rows).astype(np.int32), nbr=np.concatenate(js).astype(np.int32),
        nbr_start=np.concatenate([[0]] + [c * n_pairs + pairs.nbr_start[1:n + 1]
                                          for c in range(copies)]),
        hist=np.concatenate(hists), gam=np.concatenate(gams))
    params = state.params._replace(n_free=copies * n, n_wall_bottom=copies * n_bottom,
                                   length=copies * length)
    return dataclasses.replace(state, grains=grains, pairs=big_pairs, params=params)


def ns_per_grain(state: State, flat: bool) -> float:
    """Best of three: CPU ns per grain and call of one force loop on `state` (a copy)."""
    n = state.n_free
    grains = state.grains._replace(**{k: v.copy() for k, v in state.grains._asdict().items()})
    pairs = Pairs(*(v.copy() for v in state.pairs))
    wall_force = np.zeros(4)
    fault_grains, fault_value = np.zeros(2, np.int64), np.zeros(1)
    n_pairs = int(pairs.nbr_start[n])

    p = state.params
    common = dict(pos=grains.pos, vel=grains.vel, spin=grains.spin, vel_pred=grains.vel_pred,
                  rad=grains.rad, nbr=pairs.nbr, hist=pairs.hist, gam=pairs.gam,
                  force=grains.force, torque=grains.torque, n_free=n,
                  n_wall_bottom_end=n + p.n_wall_bottom, length=p.length, dt=p.dt, kn=p.kn,
                  kt=p.kt, mu=p.friction, wall_speed=p.half_wall_speed, wall_force=wall_force)

    kin, acc = packed_copy(grains, p)  # the engine's force loop reads the packed rows

    def call():
        if flat:
            contact_forces(kin=kin, acc=acc, pair_i=pairs.pair_i, nbr=pairs.nbr,
                           n_pairs=n_pairs, hist=pairs.hist, gam=pairs.gam, n_free=n,
                           n_wall_bottom_end=n + p.n_wall_bottom, length=p.length, dt=p.dt,
                           kn=p.kn, kt=p.kt, mu=p.friction, max_overlap=p.max_overlap,
                           wall_force=wall_force, fault_grains=fault_grains,
                           fault_value=fault_value)
        else:
            row_loop_forces(nbr_start=pairs.nbr_start, **common)

    call()
    reps = max(20, int(4e7 / n))
    best = math.inf
    for _ in range(3):
        t0 = time.process_time()
        for _ in range(reps):
            call()
        best = min(best, (time.process_time() - t0) / (reps * n) * 1e9)
    return best


def main() -> None:
    small = sheared(2000, 2.0)
    big = sheared(8000, 1.0)
    states = [("2000", small), ("2000 x 4", tiled(small, 4, False)),
              ("2000 x 4, shuffled", tiled(small, 4, True)), ("8000", big)]
    print(f"{'state':>20} {'grains':>7} {'pairs/grain':>12} {'row loop ns':>12} "
          f"{'flat loop ns':>13}   (CPU ns per grain and call of the contact loop)")
    for name, state in states:
        n = state.n_free
        print(f"{name:>20} {n:>7} {state.pairs.nbr_start[n] / n:>12.2f} "
              f"{ns_per_grain(state, False):>12.2f} {ns_per_grain(state, True):>13.2f}",
              flush=True)


if __name__ == "__main__":
    main()
