"""The step loop's working copy of the grains: one row of eight numbers per grain.

The force loop reads, for each listed pair, the position, radius, velocities and spin of
both grains; the second grain is anywhere in memory. In the records (records.py) those are
five arrays, so a pair touches five cache lines of grain j; here they share one 64-byte row,
`kin` [N + N_wall, 8] (columns KX ... KVPZ), and the forces one 32-byte row, `acc`
[N + N_wall, 4] (AFX, AFZ, ATQ; the wall rows unused). Wall rows carry their wall's velocity
(-V/2 bottom, +V/2 top, no spin), so a contact reads both grains the same way whatever j is
(BENCHMARKS.md, "Engine at twice the speed").

run_chunk packs the records into this copy when it starts and unpacks it when it returns,
and unpacks what the measurements and the neighbour build read on the steps that need them:
the records stay the run's state (checkpoints, sorting, restarts never see this copy).
"""

from __future__ import annotations

import numpy as np
from numba import njit

# columns of kin: position x, z; radius; half-step velocity x, z; spin; predicted v(t) x, z
KX, KZ, KR, KVX, KVZ, KW, KVPX, KVPZ = range(8)
N_KIN = 8
# columns of acc: force x, z; torque
AFX, AFZ, ATQ = range(3)
N_ACC = 4


@njit(cache=True)
def pack(pos, vel, spin, rad, force, torque, n_free, n_wall_bottom, half_v, kin, acc):
    """Fill kin and acc from the records' arrays (wall rows: the walls' velocities)."""
    n_total = pos.shape[0]
    for k in range(n_total):
        kin[k, KX] = pos[k, 0]
        kin[k, KZ] = pos[k, 1]
        kin[k, KR] = rad[k]
        if k < n_free:
            kin[k, KVX] = vel[k, 0]
            kin[k, KVZ] = vel[k, 1]
            kin[k, KW] = spin[k]
            acc[k, AFX] = force[k, 0]
            acc[k, AFZ] = force[k, 1]
            acc[k, ATQ] = torque[k]
        else:
            v = -half_v if k < n_free + n_wall_bottom else half_v
            kin[k, KVX] = v
            kin[k, KVZ] = 0.0
            kin[k, KW] = 0.0
            kin[k, KVPX] = v
            kin[k, KVPZ] = 0.0
            acc[k, AFX] = 0.0
            acc[k, AFZ] = 0.0
            acc[k, ATQ] = 0.0


@njit(cache=True)
def unpack_positions(kin, pos):
    """pos [N + N_wall, 2] <- kin (every row: the neighbour build and the samples read the
    walls too)."""
    for k in range(pos.shape[0]):
        pos[k, 0] = kin[k, KX]
        pos[k, 1] = kin[k, KZ]


@njit(cache=True)
def unpack_motion(kin, vel, spin, vel_pred, n_free):
    """vel, spin, vel_pred [N] <- kin."""
    for i in range(n_free):
        vel[i, 0] = kin[i, KVX]
        vel[i, 1] = kin[i, KVZ]
        spin[i] = kin[i, KW]
        vel_pred[i, 0] = kin[i, KVPX]
        vel_pred[i, 1] = kin[i, KVPZ]


@njit(cache=True)
def unpack_forces(acc, force, torque, n_free):
    """force [N, 2], torque [N] <- acc."""
    for i in range(n_free):
        force[i, 0] = acc[i, AFX]
        force[i, 1] = acc[i, AFZ]
        torque[i] = acc[i, ATQ]


def packed_copy(grains, params) -> tuple[np.ndarray, np.ndarray]:
    """(kin, acc) of a state's Grains and Params, as run_chunk makes them at its start, with
    the predicted velocities of grains.vel_pred (tests and benchmarks call the kernels on
    them)."""
    n_total = grains.pos.shape[0]
    kin = np.empty((n_total, N_KIN))
    acc = np.empty((n_total, N_ACC))
    pack(pos=grains.pos, vel=grains.vel, spin=grains.spin, rad=grains.rad, force=grains.force,
         torque=grains.torque, n_free=params.n_free, n_wall_bottom=params.n_wall_bottom,
         half_v=params.half_wall_speed, kin=kin, acc=acc)
    kin[:params.n_free, KVPX] = grains.vel_pred[:, 0]
    kin[:params.n_free, KVPZ] = grains.vel_pred[:, 1]
    return kin, acc
