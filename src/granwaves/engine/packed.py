"""The step loop's working copy of the grains: one row of eight numbers per grain.

The force loop reads, for each listed pair, the position, radius, velocities and spin of
both grains; the second grain is anywhere in memory. In the records (records.py) those are
five arrays, so a pair touches five cache lines of grain j; here they share one 64-byte row,
`kin` [N + N_wall, 8] (columns KX ... KVPZ; the Lees-Edwards cell's ghost rows after
the free grains: integrate.py), and the forces one 32-byte row, `acc`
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


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, error_model="numpy")
def unpack_positions(kin, pos):
    """pos [N + N_wall, 2] <- kin (every row: the neighbour build and the samples read the
    walls too)."""
    for k in range(pos.shape[0]):
        pos[k, 0] = kin[k, KX]
        pos[k, 1] = kin[k, KZ]


@njit(cache=True, error_model="numpy")
def unpack_motion(kin, vel, spin, vel_pred, n_free):
    """vel, spin, vel_pred [N] <- kin."""
    for i in range(n_free):
        vel[i, 0] = kin[i, KVX]
        vel[i, 1] = kin[i, KVZ]
        spin[i] = kin[i, KW]
        vel_pred[i, 0] = kin[i, KVPX]
        vel_pred[i, 1] = kin[i, KVPZ]


@njit(cache=True, error_model="numpy")
def unpack_forces(acc, force, torque, n_free):
    """force [N, 2], torque [N] <- acc."""
    for i in range(n_free):
        force[i, 0] = acc[i, AFX]
        force[i, 1] = acc[i, AFZ]
        torque[i] = acc[i, ATQ]


@njit(cache=True, error_model="numpy")
def image_offset(shift_bottom, shift_top, length):
    """The Lees-Edwards image's x offset in [0, L): the two walls' relative shift, which
    grows at gamma_dot L_z."""
    offset = shift_top - shift_bottom
    return offset + length if offset < 0.0 else offset


@njit(cache=True, error_model="numpy")
def refresh_ghosts(kin, ghost_of, n_ghost, n_free, length, gap, offset, image_jump):
    """Ghost rows n_free + g of kin <- the image above of grain ghost_of[g]: x + offset
    (modulo L), z + L_z, v_x + gamma_dot L_z (image_jump), the same radius, v_z and spin."""
    for g in range(n_ghost):
        o = ghost_of[g]
        row = n_free + g
        x = kin[o, KX] + offset
        if x >= length:
            x -= length
        kin[row, KX] = x
        kin[row, KZ] = kin[o, KZ] + gap
        kin[row, KR] = kin[o, KR]
        kin[row, KVX] = kin[o, KVX] + image_jump
        kin[row, KVZ] = kin[o, KVZ]
        kin[row, KW] = kin[o, KW]
        kin[row, KVPX] = kin[o, KVPX] + image_jump
        kin[row, KVPZ] = kin[o, KVPZ]


def packed_copy(grains, params, pairs=None, counters=None) -> tuple[np.ndarray, np.ndarray]:
    """(kin, acc) of a state's Grains and Params, as run_chunk makes them at its start, with
    the predicted velocities of grains.vel_pred (tests and benchmarks call the kernels on
    them). The Lees-Edwards cell's copy also holds its ghost rows (the pair list lists
    them), made from the state's Pairs and Counters as the step loop makes them."""
    n_free = params.n_free
    n_total = grains.pos.shape[0]
    n_ghost = 0
    if params.lees_edwards:
        if pairs is None or counters is None:
            raise ValueError("packed_copy: a Lees-Edwards state's copy needs its pairs and "
                             "counters (its ghost rows); allowed: pass both")
        n_ghost = int(counters.n_ghost)
    kin = np.empty((n_total + n_ghost, N_KIN))
    acc = np.zeros((n_total + n_ghost, N_ACC))
    pack(pos=grains.pos, vel=grains.vel, spin=grains.spin, rad=grains.rad, force=grains.force,
         torque=grains.torque, n_free=n_free, n_wall_bottom=params.n_wall_bottom,
         half_v=params.half_wall_speed, kin=kin, acc=acc)
    kin[:n_free, KVPX] = grains.vel_pred[:, 0]
    kin[:n_free, KVPZ] = grains.vel_pred[:, 1]
    if n_ghost:
        offset = image_offset(counters.shift_bottom, counters.shift_top, params.length)
        refresh_ghosts(kin, pairs.ghost_of, n_ghost, n_free, params.length, params.gap,
                       offset, 2.0 * params.half_wall_speed)
    return kin, acc
