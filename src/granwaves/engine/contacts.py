"""Contact forces of one time step (numba): spring-dashpot normal force, clamped repulsive,
and a scalar tangential spring with Coulomb cap (docs/model.md, "Contact law").

Geometry of a contact between free grain i and j (free or wall grain), 2D plane (x, z):
n = (x_j - x_i) / r points from i to j, t = (-n_z, n_x), overlap delta = r_i + r_j - r.
Relative velocity of i with respect to j at the contact point, rotation included:
    v_ij = v_i - v_j + (r_i w_i + r_j w_j) t,
so d(delta)/dt = v_ij . n and the tangential slip rate is v_ij . t.
Force on i (the opposite on j):
    F_n = max(0, kn delta + gamma_n d(delta)/dt),   F = -F_n n + F_t t,
    xi <- xi + (v_ij . t) dt,  F_t = -kt xi,  |F_t| <= mu_p F_n (xi truncated when sliding);
torque r_i F_t on i and r_j F_t on j. In 2D the tangent is one direction, so the accumulated
tangential displacement xi is a scalar that follows the contact's current tangent.
gamma_n is pre-computed per pair at each neighbour rebuild (neighbours.py); wall grains have
infinite mass, zero spin and the wall velocity.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from granwaves.engine.packed import AFX, AFZ, ATQ, KR, KVPX, KVPZ, KVX, KVZ, KW, KX, KZ

# Indices into the `stats` array filled on measuring steps.
ST_N_CONTACTS, ST_SUM_OVERLAP, ST_MAX_OVERLAP, ST_VIR_XX, ST_VIR_ZZ, ST_VIR_XZ = range(6)
N_STATS = 6
# Indices into `wall_force`: total force the grains exert on each wall, summed over steps.
WF_BOTTOM_X, WF_BOTTOM_Z, WF_TOP_X, WF_TOP_Z = range(4)
# Status codes of the kernels: OK, or why a chunk stopped (advance.py words them).
OK, OVERFLOW, OVERLAP_BLOWUP, NOT_FINITE, KE_JUMP, ESCAPED = range(6)


@njit(inline="always", cache=True, error_model="numpy")
def minimum_image(dx, length):
    """x separation [d] wrapped into [-L/2, L/2] (periodic x, L = length); inlined in the
    hot loops so it costs what the open-coded comparisons did."""
    half = 0.5 * length
    if dx > half:
        return dx - length
    if dx < -half:
        return dx + length
    return dx


@njit(inline="always", cache=True, error_model="numpy")
def spring_dashpot(delta, vn, vt, xi, gamma_n, kn, kt, mu, dt):
    """The contact law of one touching pair: (F_n, F_t, xi after the step).

    delta: overlap [d]; vn = d(delta)/dt and vt: normal and tangential relative velocity
    [d gamma_dot]; xi: tangential displacement before the step [d]; gamma_n: normal damping.
    F_n = max(0, kn delta + gamma_n vn); xi += vt dt, F_t = -kt xi, capped at |F_t| = mu F_n
    with xi set back to the cap (sliding). Scalars only, inlined: no call cost in the loop.
    """
    # min/max and selects, not branches: whether a contact slides or separates changes
    # from step to step in no order the CPU can predict (the same numbers as the branches)
    fn = max(kn * delta + gamma_n * vn, 0.0)
    xi = xi + vt * dt
    ft = -kt * xi
    fmax = mu * fn
    capped = min(max(ft, -fmax), fmax)
    xi = -capped / kt if capped != ft else xi
    return fn, capped, xi


# numpy's error model, as every kernel of the engine: a division by zero gives inf or nan
# (a touching pair has r > 0; the blow-up tests catch the rest) instead of a test and a
# branch per division, which cost the step loop ~15 % (BENCHMARKS.md)
@njit(cache=True, error_model="numpy")
def contact_forces(kin, acc, pair_i, nbr, n_pairs, hist, gam, n_free, n_wall_bottom_end,
                   length, dt, kn, kt, mu, max_overlap, wall_force, fault_grains,
                   fault_value):
    """Accumulate the contact forces and torques of the first n_pairs listed pairs into acc
    [N + N_wall, 4] (free rows), and the grains' force on each wall into wall_force [4].

    kin [N + N_wall, 8]: the step loop's rows of x, z, r, the half-step velocities
    v(t - dt/2) and spin, which give the slip increment over the step (v_ij . t) dt, and
    v(t) predicted as v(t - dt/2) + (dt/2) F(t - dt)/m, which gives the damping rate
    d(delta)/dt at t (second order in dt: a clamped collision returns e within 1 % at the
    default dt, test_engine_contacts.py); wall rows hold their wall's velocity and no spin
    (packed.py). pair_i/nbr/hist/gam [capacity]: free grain i, neighbour id j, tangential
    displacement xi and gamma_n of each pair (neighbours.py). Wall grains have ids >=
    n_free; ids < n_wall_bottom_end are the bottom wall, the others the top wall.
    Returns OK, or OVERLAP_BLOWUP with the first pair whose overlap exceeds max_overlap *
    the smaller diameter in fault_grains [2] (i, j) and that overlap / smaller diameter in
    fault_value [1] (scratch arrays: the same carried through the loop as local values
    slowed it, BENCHMARKS.md). The measurements of the contacts are contact_stats' (a
    separate pass on sampling steps: a measuring branch in this loop costs time at every
    step, taken or not).

    One loop over the pairs, not a loop over grains with a loop over each grain's pairs:
    the inner loop's exit, at a trip count that varies from grain to grain (0 to ~8), is a
    branch the CPU mispredicts about once per grain unless it has learnt the whole sweep,
    which it can for ~2000 grains and not for 8000 (BENCHMARKS.md).
    """
    status = OK
    for p in range(n_pairs):
        # unsigned: no negative-index wraparound in the indexing below
        i = np.uint32(pair_i[p])
        j = np.uint32(nbr[p])
        dx = minimum_image(kin[j, KX] - kin[i, KX], length)
        dz = kin[j, KZ] - kin[i, KZ]
        ri = kin[i, KR]
        rj = kin[j, KR]
        rs = ri + rj
        d2 = dx * dx + dz * dz
        if d2 >= rs * rs:
            hist[p] = 0.0
            continue
        r = math.sqrt(d2)
        nx = dx / r
        nz = dz / r
        delta = rs - r
        # wall rows: their wall's velocity and no spin (the same numbers as the wall's
        # own formulas: x - 0.0 is x, and a + 0.0 is a)
        rot = ri * kin[i, KW] + rj * kin[j, KW]
        # normal rate from the predicted velocities (rotation does not enter it)
        vn = (kin[i, KVPX] - kin[j, KVPX]) * nx + (kin[i, KVPZ] - kin[j, KVPZ]) * nz
        vrx = kin[i, KVX] - kin[j, KVX] - rot * nz
        vrz = kin[i, KVZ] - kin[j, KVZ] + rot * nx
        vt = vrz * nx - vrx * nz
        fn, ft, hist[p] = spring_dashpot(delta, vn, vt, hist[p], gam[p], kn, kt, mu, dt)
        fx = -fn * nx - ft * nz
        fz = -fn * nz + ft * nx
        acc[i, AFX] += fx
        acc[i, AFZ] += fz
        acc[i, ATQ] += ri * ft
        if j < n_free:
            acc[j, AFX] -= fx
            acc[j, AFZ] -= fz
            acc[j, ATQ] += rj * ft
        elif j < n_wall_bottom_end:
            wall_force[WF_BOTTOM_X] -= fx
            wall_force[WF_BOTTOM_Z] -= fz
        else:
            wall_force[WF_TOP_X] -= fx
            wall_force[WF_TOP_Z] -= fz
        if delta > 2.0 * max_overlap * min(ri, rj) and status == OK:
            status = OVERLAP_BLOWUP
            fault_grains[0] = i
            fault_grains[1] = j
            fault_value[0] = delta / (2.0 * min(ri, rj))
    return status


@njit(cache=True, error_model="numpy")
def contact_stats(kin, pair_i, nbr, n_pairs, hist, gam, length, kn, kt, mu, slab_lo, slab_hi,
                  stats):
    """Add to `stats` [N_STATS] the contacts of the first n_pairs listed pairs at the
    positions of kin: their number, summed and largest overlap [d], and the contact virial
    of those whose contact point lies in slab_lo <= z < slab_hi [force x d]. Arguments as
    contact_forces', by keyword (kin's wall and ghost rows carry their velocities, so every
    pair reads the same way).

    Called right after contact_forces on a sampling step: the forces come from the same
    contact law (spring_dashpot) at the same positions and predicted velocities, with no
    slip increment on the history the force pass left, so they are the forces that pass
    applied, Coulomb cap included.
    """
    for p in range(n_pairs):
        i = pair_i[p]
        j = nbr[p]
        dx = minimum_image(kin[j, KX] - kin[i, KX], length)
        dz = kin[j, KZ] - kin[i, KZ]
        ri = kin[i, KR]
        rs = ri + kin[j, KR]
        d2 = dx * dx + dz * dz
        if d2 >= rs * rs:
            continue
        r = math.sqrt(d2)
        nx = dx / r
        nz = dz / r
        delta = rs - r
        vn = (kin[i, KVPX] - kin[j, KVPX]) * nx + (kin[i, KVPZ] - kin[j, KVPZ]) * nz
        fn, ft, _ = spring_dashpot(delta, vn, 0.0, hist[p], gam[p], kn, kt, mu, 0.0)
        fx = -fn * nx - ft * nz
        fz = -fn * nz + ft * nx
        stats[ST_N_CONTACTS] += 1.0
        stats[ST_SUM_OVERLAP] += delta
        if delta > stats[ST_MAX_OVERLAP]:
            stats[ST_MAX_OVERLAP] = delta
        zc = kin[i, KZ] + (ri - 0.5 * delta) * nz
        if slab_lo <= zc < slab_hi:
            # sigma = (1/A) sum_c F_on_i (x) (x_j - x_i): compression < 0
            stats[ST_VIR_XX] += fx * dx
            stats[ST_VIR_ZZ] += fz * dz
            stats[ST_VIR_XZ] += 0.5 * (fx * dz + fz * dx)
