"""What the step loop records of the grains on a sampling step (docs/model.md,
"Measurements"): projections, grain-based bulk figures and the profile accumulators. All
inputs are the engine's arrays:
pos [N + N_wall, 2] (x, z), vel [N, 2], spin [N], rad [N + N_wall], mass [N], inertia [N].
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from granwaves.measure.geometry import disk_slab_area

# Rows of the profile accumulator `prof` [N_PROF, n_bins], summed over samples.
PR_AREA, PR_MASS, PR_MUX, PR_MUX2, PR_MUZ, PR_MUZ2 = range(6)
N_PROF = 6
# Entries of the per-sample grain figures `gs`.
GS_PHI_BULK, GS_N_BULK, GS_KE, GS_KIN_XX, GS_KIN_ZZ, GS_KIN_XZ = range(6)
N_GS = 6


@njit(cache=True, error_model="numpy")
def mode_projections(pos, vel, mass, n_free, gap, out_x, out_z):
    """u_hat_n = 2 sum_j m_j v_j sin(n pi z_j / H) / sum_j m_j for n = 1..len(out_x)
    (a field A sin(n pi z / H) over a uniform density gives A). No profile is
    subtracted. sin(n theta) by the Chebyshev recurrence (one sin and one cos per grain)."""
    n_modes = out_x.shape[0]
    for n in range(n_modes):
        out_x[n] = 0.0
        out_z[n] = 0.0
    m_tot = 0.0
    k = math.pi / gap
    for j in range(n_free):
        th = k * pos[j, 1]
        s1 = math.sin(th)
        c2 = 2.0 * math.cos(th)
        mvx = mass[j] * vel[j, 0]
        mvz = mass[j] * vel[j, 1]
        m_tot += mass[j]
        s_prev = 0.0
        s = s1
        for n in range(n_modes):
            out_x[n] += mvx * s
            out_z[n] += mvz * s
            s_next = c2 * s - s_prev
            s_prev = s
            s = s_next
    for n in range(n_modes):
        out_x[n] *= 2.0 / m_tot
        out_z[n] *= 2.0 / m_tot


@njit(cache=True, error_model="numpy")
def periodic_mode_projections(pos, vel, mass, n_free, period, sin_v, cos_v, density):
    """The Lees-Edwards cell's projections on its own modes k_n = 2 pi n / L_z (L_z =
    period), n = 1..n_modes, sin and cos together:
    sin_v [2, n_modes] (x, z): 2 sum_j m_j v_j sin(k_n z_j) / sum_j m_j, cos_v the same with
    cos, density [2, n_modes] (sin, cos): 2 sum_j m_j sin|cos(k_n z_j) / sum_j m_j, the
    amplitude of the mass-density contrast (a density rho0 (1 + A cos(k z)) gives A).
    sin and cos(n theta) by the Chebyshev recurrence (one sin and one cos per grain)."""
    n_modes = sin_v.shape[1]
    for n in range(n_modes):
        for c in range(2):
            sin_v[c, n] = 0.0
            cos_v[c, n] = 0.0
            density[c, n] = 0.0
    m_tot = 0.0
    k = 2.0 * math.pi / period
    for j in range(n_free):
        th = k * pos[j, 1]
        s1 = math.sin(th)
        c1 = math.cos(th)
        m = mass[j]
        mvx = m * vel[j, 0]
        mvz = m * vel[j, 1]
        m_tot += m
        s_prev, s = 0.0, s1
        c_prev, c = 1.0, c1
        for n in range(n_modes):
            sin_v[0, n] += mvx * s
            sin_v[1, n] += mvz * s
            cos_v[0, n] += mvx * c
            cos_v[1, n] += mvz * c
            density[0, n] += m * s
            density[1, n] += m * c
            s_prev, s = s, 2.0 * c1 * s - s_prev
            c_prev, c = c, 2.0 * c1 * c - c_prev
    for n in range(n_modes):
        for c in range(2):
            sin_v[c, n] *= 2.0 / m_tot
            cos_v[c, n] *= 2.0 / m_tot
            density[c, n] *= 2.0 / m_tot


@njit(cache=True, error_model="numpy")
def sample_grains(pos, vel, spin, rad, mass, inertia, n_free, length, gap, slab_lo,
                  slab_hi, slab_height, prof, gs, accumulate):
    """Fill gs [N_GS] with this sample's bulk area fraction (exact disk-slab areas in
    slab_lo <= z <= slab_hi), number of free-grain centres in the slab, kinetic energy
    (translation + rotation) and kinetic stress -(1/A) sum m v' v' over the slab's grains
    (A = L slab_height: slab_hi - slab_lo in the wall cell, L_z in the Lees-Edwards cell,
    whose slab holds every grain),
    v' being the velocity about the instantaneous mean of the grain's profile bin; add
    this sample to the profile accumulators prof [N_PROF, n_bins] if `accumulate` (bins
    of H / n_bins from z = 0; phi by exact disk-bin areas, velocities mass-weighted by
    centre)."""
    n_bins = prof.shape[1]
    bw = gap / n_bins
    bin_m = np.zeros(n_bins)
    bin_px = np.zeros(n_bins)
    bin_pz = np.zeros(n_bins)
    area_slab = 0.0
    n_slab = 0.0
    ke = 0.0
    for j in range(n_free):
        z = pos[j, 1]
        r = rad[j]
        m = mass[j]
        vx = vel[j, 0]
        vz = vel[j, 1]
        ke += 0.5 * (m * (vx * vx + vz * vz) + inertia[j] * spin[j] * spin[j])
        area_slab += disk_slab_area(z, r, slab_lo, slab_hi)
        if slab_lo <= z < slab_hi:
            n_slab += 1.0
        b = min(n_bins - 1, max(0, int(z / bw)))
        bin_m[b] += m
        bin_px[b] += m * vx
        bin_pz[b] += m * vz
        if not accumulate:
            continue
        b_lo = max(0, int(math.floor((z - r) / bw)))
        b_hi = min(n_bins - 1, int(math.floor((z + r) / bw)))
        for bb in range(b_lo, b_hi + 1):
            prof[PR_AREA, bb] += disk_slab_area(z, r, bb * bw, (bb + 1) * bw)
        prof[PR_MASS, b] += m
        prof[PR_MUX, b] += m * vx
        prof[PR_MUX2, b] += m * vx * vx
        prof[PR_MUZ, b] += m * vz
        prof[PR_MUZ2, b] += m * vz * vz
    kxx = 0.0
    kzz = 0.0
    kxz = 0.0
    for j in range(n_free):
        z = pos[j, 1]
        if slab_lo <= z < slab_hi:
            b = min(n_bins - 1, max(0, int(z / bw)))
            ux = vel[j, 0] - bin_px[b] / bin_m[b]
            uz = vel[j, 1] - bin_pz[b] / bin_m[b]
            kxx += mass[j] * ux * ux
            kzz += mass[j] * uz * uz
            kxz += mass[j] * ux * uz
    slab_area = length * slab_height
    gs[GS_PHI_BULK] = area_slab / slab_area
    gs[GS_N_BULK] = n_slab
    gs[GS_KE] = ke
    gs[GS_KIN_XX] = -kxx / slab_area
    gs[GS_KIN_ZZ] = -kzz / slab_area
    gs[GS_KIN_XZ] = -kxz / slab_area
