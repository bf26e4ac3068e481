"""The floor the engine is measured against: the same step's work in the simplest loop.

One step of `floor_steps` is the engine's two hot passes written as plainly as they can be
(no claim that they are right beyond that): over the same listed pairs, the same contact
law (spring-dashpot, tangential spring, Coulomb cap) with one branch, the contact test, the
history loaded and stored with no reset and no blow-up test, both grains' forces scattered
with no wall branch (wall rows of acc take theirs); then over the grains a kick and a
drift with no periodic wrap, no rebuild test and no prediction. No neighbour rebuild, no
measurement: the floor of the engine's "forces" and "kick-drift" parts (its profile,
engine/ticks.py). It runs on a packed copy of a real state (engine/packed.py), so it reads
the memory the engine reads, in bursts shorter than the engine's steps between rebuilds,
each from that state: run longer on one list, the grains would leave it, and a loop that
misses contacts is cheap for the wrong reason. The minimum image is the engine's two
comparisons (well predicted): the branch-free rounding costs more (BENCHMARKS.md). Compiled
as the engine's kernels are, with numba's numpy error model (no division-by-zero branches).
Imported by benchmarks/engine.py, which prints it beside the engine's profile.
"""

from __future__ import annotations

import math
import time

import numpy as np
from numba import njit

from granwaves.engine.contacts import minimum_image
from granwaves.engine.packed import (
    AFX,
    AFZ,
    ATQ,
    KR,
    KVPX,
    KVPZ,
    KVX,
    KVZ,
    KW,
    KX,
    KZ,
    packed_copy,
)


@njit(cache=True, error_model="numpy")
def floor_steps(n_steps, kin, acc, pair_i, nbr, n_pairs, hist, gam, inv_mass, inv_inertia,
                n_free, length, dt, kn, kt, mu):
    for _ in range(n_steps):
        acc[:] = 0.0
        for p in range(n_pairs):
            i = np.uint32(pair_i[p])
            j = np.uint32(nbr[p])
            dx = minimum_image(kin[j, KX] - kin[i, KX], length)
            dz = kin[j, KZ] - kin[i, KZ]
            ri = kin[i, KR]
            rj = kin[j, KR]
            rs = ri + rj
            d2 = dx * dx + dz * dz
            if d2 < rs * rs:
                r = math.sqrt(d2)
                nx = dx / r
                nz = dz / r
                rot = ri * kin[i, KW] + rj * kin[j, KW]
                vn = (kin[i, KVPX] - kin[j, KVPX]) * nx + (kin[i, KVPZ] - kin[j, KVPZ]) * nz
                vt = ((kin[i, KVZ] - kin[j, KVZ] + rot * nx) * nx
                      - (kin[i, KVX] - kin[j, KVX] - rot * nz) * nz)
                fn = max(kn * (rs - r) + gam[p] * vn, 0.0)
                fmax = mu * fn
                ft = min(max(-kt * (hist[p] + vt * dt), -fmax), fmax)
                hist[p] = -ft / kt
                fx = -fn * nx - ft * nz
                fz = -fn * nz + ft * nx
                acc[i, AFX] += fx
                acc[i, AFZ] += fz
                acc[i, ATQ] += ri * ft
                acc[j, AFX] -= fx
                acc[j, AFZ] -= fz
                acc[j, ATQ] += rj * ft
        for i in range(n_free):
            kin[i, KVX] += dt * acc[i, AFX] * inv_mass[i]
            kin[i, KVZ] += dt * acc[i, AFZ] * inv_mass[i]
            kin[i, KW] += dt * acc[i, ATQ] * inv_inertia[i]
            kin[i, KX] += dt * kin[i, KVX]
            kin[i, KZ] += dt * kin[i, KVZ]


def floor_ns(state, n_steps: int, burst: int = 40) -> float:
    """CPU ns per particle-step of about n_steps floor steps on packed copies of `state`,
    in bursts of `burst` steps each from the state itself (after one step that compiles or
    loads the kernel)."""
    g, p, pr = state.grains, state.params, state.pairs
    n = p.n_free
    kin, acc = packed_copy(g, p, pr, state.counters)
    hist = pr.hist.copy()
    args = (kin, acc, pr.pair_i, pr.nbr, int(pr.nbr_start[n]), hist, pr.gam, g.inv_mass,
            g.inv_inertia, n, p.length, p.dt, p.kn, p.kt, p.friction)
    floor_steps(1, *args)
    cpu = 0.0
    bursts = max(1, n_steps // burst)
    for _ in range(bursts):
        kin[:], acc[:] = packed_copy(g, p, pr, state.counters)
        hist[:] = pr.hist
        c0 = time.process_time()
        floor_steps(burst, *args)
        cpu += time.process_time() - c0
    return 1e9 * cpu / (bursts * burst * n)
