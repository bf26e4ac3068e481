"""Contact forces of one time step (numba): spring-dashpot normal force, clamped repulsive,
and a scalar tangential spring with Coulomb cap (SPEC §2 "Contacts").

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

from numba import njit

# Indices into the `stats` array filled on measuring steps.
ST_N_CONTACTS, ST_SUM_OVERLAP, ST_MAX_OVERLAP, ST_VIR_XX, ST_VIR_ZZ, ST_VIR_XZ = range(6)
N_STATS = 6
# Indices into `wall_force`: total force the grains exert on each wall, summed over steps.
WF_BOTTOM_X, WF_BOTTOM_Z, WF_TOP_X, WF_TOP_Z = range(4)
# Blow-up codes written into `info[0]` (shared with integrate.py and run.py).
OK, OVERFLOW, OVERLAP_BLOWUP, NOT_FINITE, KE_JUMP, ESCAPED = range(6)


@njit(inline="always", cache=True)
def minimum_image(dx, length):
    """x separation [d] wrapped into [-L/2, L/2] (periodic x, L = length); inlined in the
    hot loops so it costs what the open-coded comparisons did."""
    half = 0.5 * length
    if dx > half:
        return dx - length
    if dx < -half:
        return dx + length
    return dx


@njit(cache=True)
def contact_forces(pos, vel, spin, vel_pred, rad, nbr, nn, hist, gam, force,
                   torque, n_free,
                   n_wall_bottom_end, length, dt, kn, kt, mu, wall_speed, max_overlap,
                   measure, slab_lo, slab_hi, stats, wall_force, info, finfo):
    """Accumulate contact forces [N, 2] and torques [N] of all listed pairs.

    pos [N + N_wall, 2], rad [N + N_wall] (radii); vel [N, 2], spin [N]: half-step
    velocities v(t - dt/2), which give the slip increment over the step (v_ij . t) dt;
    vel_pred [N, 2]: v(t) predicted as v(t - dt/2) + (dt/2) F(t - dt)/m, which gives
    the damping rate d(delta)/dt at t (second order in dt, so that a clamped collision
    returns e to well under 1 % at dt = t_c / 50; with the half-step velocity it is off by
    5 % at e = 0.1);
    nbr/hist/gam [N, S]: neighbour ids, tangential displacement xi, gamma_n per slot;
    nn [N]: used slots. Wall grains have ids >= n_free; ids < n_wall_bottom_end are the
    bottom wall (velocity -wall_speed), the others the top wall (+wall_speed).
    measure: also fill `stats` (contacts, overlaps, contact virial of the pairs whose contact
    point lies in slab_lo <= z < slab_hi). Returns OK, or OVERLAP_BLOWUP with the pair and
    overlap in info/finfo when an overlap exceeds max_overlap * the smaller diameter.
    """
    status = OK
    for i in range(n_free):
        xi_ = pos[i, 0]
        zi = pos[i, 1]
        ri = rad[i]
        vxi = vel[i, 0]
        vzi = vel[i, 1]
        wi = spin[i]
        pxi = vel_pred[i, 0]
        pzi = vel_pred[i, 1]
        fxi = 0.0
        fzi = 0.0
        ti = 0.0
        for s in range(nn[i]):
            j = nbr[i, s]
            dx = minimum_image(pos[j, 0] - xi_, length)
            dz = pos[j, 1] - zi
            rj = rad[j]
            rs = ri + rj
            d2 = dx * dx + dz * dz
            if d2 >= rs * rs:
                hist[i, s] = 0.0
                continue
            r = math.sqrt(d2)
            nx = dx / r
            nz = dz / r
            delta = rs - r
            if j < n_free:
                vxj = vel[j, 0]
                vzj = vel[j, 1]
                rot = ri * wi + rj * spin[j]
                # normal rate from the predicted velocities (rotation does not enter it)
                vn = (pxi - vel_pred[j, 0]) * nx + (pzi - vel_pred[j, 1]) * nz
            else:
                vxj = -wall_speed if j < n_wall_bottom_end else wall_speed
                vzj = 0.0
                rot = ri * wi
                vn = (pxi - vxj) * nx + pzi * nz
            vrx = vxi - vxj - rot * nz
            vrz = vzi - vzj + rot * nx
            vt = vrz * nx - vrx * nz
            fn = kn * delta + gam[i, s] * vn
            if fn < 0.0:
                fn = 0.0
            xi = hist[i, s] + vt * dt
            ft = -kt * xi
            fmax = mu * fn
            if ft > fmax:
                ft = fmax
                xi = -fmax / kt
            elif ft < -fmax:
                ft = -fmax
                xi = fmax / kt
            hist[i, s] = xi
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
            if delta > 2.0 * max_overlap * min(ri, rj) and status == OK:
                status = OVERLAP_BLOWUP
                info[1] = i
                info[2] = j
                finfo[0] = delta / (2.0 * min(ri, rj))
            if measure:
                stats[ST_N_CONTACTS] += 1.0
                stats[ST_SUM_OVERLAP] += delta
                if delta > stats[ST_MAX_OVERLAP]:
                    stats[ST_MAX_OVERLAP] = delta
                zc = zi + (ri - 0.5 * delta) * nz
                if slab_lo <= zc < slab_hi:
                    # sigma = (1/A) sum_c F_on_i (x) (x_j - x_i): compression < 0
                    stats[ST_VIR_XX] += fx * dx
                    stats[ST_VIR_ZZ] += fz * dz
                    stats[ST_VIR_XZ] += 0.5 * (fx * dz + fz * dx)
        force[i, 0] += fxi
        force[i, 1] += fzi
        torque[i] += ti
    return status
