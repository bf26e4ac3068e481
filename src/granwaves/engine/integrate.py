"""The step loop (numba): velocity Verlet for free disks between two rigid moving walls, or
in a Lees-Edwards cell (periodic in x and z, the images along z sliding; docs/engine.md,
"The Lees-Edwards cell").

One step at time t = step * dt, from positions x(t) and velocities v(t - dt/2) (the state
between steps):
  1. wall grains moved to their positions at t; neighbour list rebuilt if flagged;
  2. forces F(t) from x(t). The velocity-dependent parts are explicit: the tangential slip
     increment over the step uses the half-step velocities v(t - dt/2) (exact for the
     translation part of the displacement); the normal damping uses v(t) predicted as
     v(t - dt/2) + (dt/2) F(t - dt)/m (second order; the half-step velocity alone, as in
     LAMMPS, is first order: docs/engine.md, "Model");
  3. v(t) = v(t - dt/2) + (dt/2) F/m; on a sampling step the measurements see x(t), v(t);
  4. v(t + dt/2) = v(t) + (dt/2) F/m, x(t + dt) = x(t) + dt v(t + dt/2), periodic wrap in x,
     and the rebuild test on the displacements since the last build, less the shear flow the
     walls drive (walls included: they follow that flow exactly).
Rotation the same way with the torque and m d^2 / 8.
Wall forces are summed over every step of a sampling interval and averaged at the sample.

The Lees-Edwards cell has no wall grains; its image above (z + L_z) is shifted along x by
the offset gamma_dot L_z t (modulo L) and moves at +gamma_dot L_z. The grains near the
bottom (z < 2 r_max + skin) have ghost rows in the packed copy, their images above, refreshed
from them at step 1 as the walls are: the pair list lists a ghost as it lists a wall grain,
and the ghosts' forces are added back to their grains after the force pass. A grain that
has left [0, L_z) re-enters through the opposite face (z -+ L_z, x -+ offset, v_x -+
gamma_dot L_z) at the next rebuild, where the ghosts are chosen again; between rebuilds the
positions are consistent as they are, so a crossing does not force a rebuild. The flow the
rebuild test subtracts is the same u(z) = gamma_dot (z - L_z / 2), which the images follow.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from granwaves.engine.contacts import (
    KE_JUMP,
    N_STATS,
    NOT_FINITE,
    OK,
    ST_MAX_OVERLAP,
    ST_N_CONTACTS,
    ST_SUM_OVERLAP,
    ST_VIR_XX,
    ST_VIR_XZ,
    ST_VIR_ZZ,
    WF_BOTTOM_X,
    WF_BOTTOM_Z,
    WF_TOP_X,
    WF_TOP_Z,
    contact_forces,
    contact_stats,
    minimum_image,
)
from granwaves.engine.neighbours import build_neighbours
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
    N_ACC,
    N_KIN,
    image_offset,
    pack,
    refresh_ghosts,
    unpack_forces,
    unpack_motion,
    unpack_positions,
)
from granwaves.engine.records import Counters, Fault
from granwaves.engine.ticks import (
    PT_CONTACT_STATS,
    PT_FORCES,
    PT_FORCING,
    PT_KICK_DRIFT,
    PT_MEASUREMENTS,
    PT_REBUILD,
    PT_WALLS,
    read_ticks,
)
from granwaves.measure.sample import (
    GS_KE,
    GS_KIN_XX,
    GS_KIN_XZ,
    GS_KIN_ZZ,
    GS_N_BULK,
    GS_PHI_BULK,
    mode_projections,
    periodic_mode_projections,
    sample_grains,
)

# rows of the recorded time series `series` [N_SERIES, n_samples]
(SR_P_BOTTOM, SR_P_TOP, SR_TAU_BOTTOM, SR_TAU_TOP, SR_SXX, SR_SZZ, SR_SXZ, SR_KE, SR_MAX_OV,
 SR_MEAN_OV, SR_N_CONTACTS, SR_PHI_BULK, SR_N_BULK) = range(13)
N_SERIES = 13
# A sample whose kinetic energy exceeds KE_JUMP_FACTOR * max(previous sample, KE scale)
# is a blow-up (KE scale: all free mass moving at the wall speed V/2).
KE_JUMP_FACTOR = 10.0


@njit(cache=True, error_model="numpy")
def run_chunk(n_steps, grains, pairs, tones, record, params, counters):
    """Advance n_steps steps in place (the records: records.py).

    Returns (status, counters, fault): OK or a blow-up/overflow code (contacts.py), the
    advanced Counters, and where a chunk that stopped early stopped (Fault). On OVERFLOW the
    step has not started and can be re-run after growing the pair list's capacity.
    The record's series are filled while params.recording.

    The loop works on a packed copy of the grains (packed.py), made here and unpacked into
    the records on the steps whose kernels read them (rebuilds, samples) and at the end.
    """
    pos = grains.pos
    vel = grains.vel
    spin = grains.spin
    rad = grains.rad
    inv_mass = grains.inv_mass
    inv_inertia = grains.inv_inertia
    wall_base = grains.wall_base
    pos_build = grains.pos_build
    sin_kz = grains.sin_kz
    cos_kz = grains.cos_kz
    pair_i = pairs.pair_i
    nbr = pairs.nbr
    nbr_start = pairs.nbr_start
    hist = pairs.hist
    gam = pairs.gam
    ghost_of = pairs.ghost_of
    tone_dir = tones.direction
    tone_amp = tones.amplitude
    tone_omega = tones.angular_frequency
    wall_force = record.wall_force
    stats = record.stats
    gs = record.gs
    dt = params.dt
    length = params.length
    gap = params.gap
    half_v = params.half_wall_speed
    skin = params.skin
    n_free = params.n_free
    n_wall_bottom = params.n_wall_bottom
    n_wall_bottom_end = n_free + n_wall_bottom
    n_sample = params.n_sample
    recording = params.recording
    rec_start = params.record_start
    step = counters.step
    sample = counters.sample
    rebuild = counters.rebuild
    n_rebuilds = counters.n_rebuilds
    shift_bottom = counters.shift_bottom
    shift_top = counters.shift_top
    t_build = counters.t_build
    ke_prev = counters.ke_prev
    phi_sum = counters.phi_sum
    phi_samples = counters.phi_samples
    n_ghost = counters.n_ghost
    periodic = params.lees_edwards

    n_total = pos.shape[0]
    h = 0.5 * dt
    if periodic:  # the whole cell is bulk; its modes are sin and cos(2 pi n z / L_z)
        slab_lo = -gap
        slab_hi = 2.0 * gap
        slab_height = gap
        k_force = 2.0 * math.pi / gap
    else:
        slab_lo = 0.25 * gap
        slab_hi = 0.75 * gap
        slab_height = slab_hi - slab_lo
        k_force = math.pi / gap
    image_jump = 2.0 * half_v  # gamma_dot L_z: the velocity of the image above
    # rows of the packed copy: free grains, wall grains, and room for the ghosts
    n_rows = n_total + (n_free if periodic else 0)
    n_tones = tone_amp.shape[0]
    status = OK
    bad_grain = -1
    bad_other = -1
    bad_value = 0.0
    fault_grains = np.full(2, -1, np.int64)
    fault_value = np.zeros(1)
    kin = np.empty((n_rows, N_KIN))
    acc = np.zeros((n_rows, N_ACC))
    # the Lees-Edwards build's positions and radii, ghosts included (none in the wall cell)
    n_scratch = n_rows if periodic else 0
    pos_rows = np.empty((n_scratch, 2))
    rad_rows = np.empty(n_scratch)
    old_ghost_of = np.empty(n_free if periodic else 0, np.int64)
    pack(pos=pos, vel=vel, spin=spin, rad=rad, force=grains.force, torque=grains.torque,
         n_free=n_free, n_wall_bottom=n_wall_bottom, half_v=half_v, kin=kin, acc=acc)
    for i in range(n_free):  # v(t) predicted for the first step; the drift predicts the next
        kin[i, KVPX] = kin[i, KVX] + h * (acc[i, AFX] * inv_mass[i])
        kin[i, KVPZ] = kin[i, KVZ] + h * (acc[i, AFZ] * inv_mass[i])
    # the wall-driven flow at each grain's height at the last build (rebuild test below)
    u_build = np.empty(n_free)
    _flow_at_build(pos_build, gap, half_v, n_free, u_build)
    # rebuild test: the largest relative displacement of two grains that can meet is
    # 2 max_i |a_i| + (V / H) (2 r_max + skin) t, a_i a grain's displacement since the build
    # less u(z) t, u(z) = (V/2)(2 z / H - 1) the flow the walls drive (which the wall grains
    # follow exactly: a = 0); (2 r_max + skin) bounds the z distance of such two grains
    r_max = 0.0
    for k in range(n_total):
        r_max = max(r_max, rad[k])
    shear_reach = (2.0 * half_v / gap) * (2.0 * r_max + skin)
    offset = 0.0
    ticks = record.ticks
    for _ in range(n_steps):
        t = step * dt
        # 1. walls at t, then the neighbour list
        t0 = read_ticks()
        for k in range(n_total - n_free):
            # base and shift in [0, L): one subtraction wraps (exact, as x % L is)
            x = wall_base[k] + (shift_bottom if k < n_wall_bottom else shift_top)
            if x >= length:
                x -= length
            kin[n_free + k, KX] = x
        if periodic:
            offset = image_offset(shift_bottom, shift_top, length)
            refresh_ghosts(kin, ghost_of, n_ghost, n_free, length, gap, offset, image_jump)
        t1 = read_ticks()
        ticks[PT_WALLS] += t1 - t0
        if rebuild:
            n_old_ghost = n_ghost
            if periodic:
                old_ghost_of[:n_ghost] = ghost_of[:n_ghost]
                _wrap_periodic(kin, n_free, length, gap, offset, image_jump)
                n_ghost = _select_ghosts(kin, n_free, 2.0 * r_max + skin, ghost_of)
                refresh_ghosts(kin, ghost_of, n_ghost, n_free, length, gap, offset,
                                image_jump)
                for k in range(n_free + n_ghost):
                    pos_rows[k, 0] = kin[k, KX]
                    pos_rows[k, 1] = kin[k, KZ]
                    rad_rows[k] = kin[k, KR]
                build_pos = pos_rows[:n_free + n_ghost]
                build_rad = rad_rows[:n_free + n_ghost]
            else:
                build_pos = pos
                build_rad = rad
            unpack_positions(kin, pos)
            status, bad_grain = build_neighbours(
                pos=build_pos, rad=build_rad, mass=grains.mass, n_free=n_free,
                length=length, gap=gap, skin=skin, damping_scale=params.damping_scale,
                pair_i=pair_i, nbr=nbr, nbr_start=nbr_start, hist=hist, gam=gam,
                pos_build=pos_build, ghost_of=ghost_of, n_ghost=n_ghost,
                old_ghost_of=old_ghost_of, n_old_ghost=n_old_ghost)
            if status != OK:
                if periodic:  # the old list stands: so do its ghosts
                    ghost_of[:n_old_ghost] = old_ghost_of[:n_old_ghost]
                    n_ghost = n_old_ghost
                break
            rebuild = False
            n_rebuilds += 1
            t_build = t
            _flow_at_build(pos_build, gap, half_v, n_free, u_build)
            if n_tones > 0:  # exact sin/cos(k z) at each rebuild, rotated in between
                for i in range(n_free):
                    sin_kz[i] = math.sin(k_force * pos[i, 1])
                    cos_kz[i] = math.cos(k_force * pos[i, 1])
            t0 = t1
            t1 = read_ticks()
            ticks[PT_REBUILD] += t1 - t0
        # 2. forces at t
        if recording:
            # sample k at rec_start + (k + 1) n_sample - 1: the last falls on the record's
            # last step, and each averages the wall forces of n_sample whole steps
            sampling = (step - rec_start + 1) % n_sample == 0
        else:
            sampling = step % n_sample == 0
        # rows that take forces: the free grains and the ghosts (added back below)
        n_forced_rows = n_free + n_ghost
        acc[:n_forced_rows] = 0.0
        n_pairs = nbr_start[n_free]
        status = contact_forces(
            kin=kin, acc=acc, pair_i=pair_i, nbr=nbr, n_pairs=n_pairs, hist=hist, gam=gam,
            n_free=n_forced_rows, n_wall_bottom_end=n_wall_bottom_end, length=length, dt=dt,
            kn=params.kn, kt=params.kt, mu=params.friction, max_overlap=params.max_overlap,
            wall_force=wall_force, fault_grains=fault_grains, fault_value=fault_value)
        for g in range(n_ghost):
            o = ghost_of[g]
            acc[o, AFX] += acc[n_free + g, AFX]
            acc[o, AFZ] += acc[n_free + g, AFZ]
            acc[o, ATQ] += acc[n_free + g, ATQ]
        t0 = t1
        t1 = read_ticks()
        ticks[PT_FORCES] += t1 - t0
        if sampling:
            unpack_positions(kin, pos)
            unpack_motion(kin, vel, spin, grains.vel_pred, n_free)
            for q in range(N_STATS):
                stats[q] = 0.0
            contact_stats(kin=kin, pair_i=pair_i, nbr=nbr, n_pairs=n_pairs, hist=hist,
                          gam=gam, length=length, kn=params.kn, kt=params.kt,
                          mu=params.friction, slab_lo=slab_lo, slab_hi=slab_hi, stats=stats)
            t0 = t1
            t1 = read_ticks()
            ticks[PT_CONTACT_STATS] += t1 - t0
        if status != OK:
            bad_grain = fault_grains[0]
            bad_other = fault_grains[1]
            bad_value = fault_value[0]
            break
        if n_tones > 0:
            fx_t = 0.0
            fz_t = 0.0
            for q in range(n_tones):
                a = tone_amp[q] * math.sin(tone_omega[q] * t)
                if tone_dir[q] == 0:
                    fx_t += a
                else:
                    fz_t += a
            for i in range(n_free):
                s = sin_kz[i]
                acc[i, AFX] += fx_t * s
                acc[i, AFZ] += fz_t * s
            t0 = t1
            t1 = read_ticks()
            ticks[PT_FORCING] += t1 - t0
        # 3. v(t) and the measurements
        if sampling:
            for i in range(n_free):
                kin[i, KVX] += h * (acc[i, AFX] * inv_mass[i])
                kin[i, KVZ] += h * (acc[i, AFZ] * inv_mass[i])
                kin[i, KW] += h * (acc[i, ATQ] * inv_inertia[i])
            unpack_motion(kin, vel, spin, grains.vel_pred, n_free)
            sample_grains(pos=pos, vel=vel, spin=spin, rad=rad, mass=grains.mass,
                          inertia=grains.inertia, n_free=n_free, length=length, gap=gap,
                          slab_lo=slab_lo, slab_hi=slab_hi, slab_height=slab_height,
                          prof=record.prof, gs=gs, accumulate=recording)
            ke = gs[GS_KE]
            # (no jump test on the first sample: there is nothing to jump from)
            jump = ke_prev > 0.0 and ke > KE_JUMP_FACTOR * max(ke_prev, params.ke_scale)
            if not math.isfinite(ke) or jump:
                status = NOT_FINITE if not math.isfinite(ke) else KE_JUMP
                bad_grain = _fastest_grain(vel, n_free)
                bad_other = -1
                bad_value = ke
                break
            ke_prev = ke
            if recording:
                _record_sample(k=sample, n_sample=n_sample, length=length, gap=gap, pos=pos,
                               vel=vel, mass=grains.mass, n_free=n_free, stats=stats,
                               wall_force=wall_force, gs=gs, series=record.series,
                               u_hat=record.u_hat, periodic=periodic,
                               u_hat_cos=record.u_hat_cos, density_hat=record.density_hat)
                sample += 1
            else:
                phi_sum += gs[GS_PHI_BULK]
                phi_samples += 1
            for q in range(4):
                wall_force[q] = 0.0
            t0 = t1
            t1 = read_ticks()
            ticks[PT_MEASUREMENTS] += t1 - t0
        # 4. v(t + dt/2), x(t + dt), the rebuild test, and v(t + dt) predicted for the next
        # step's damping from F(t) (off sampling steps both half kicks here, in the same
        # order of operations, so sampling does not change the trajectory)
        since_build = (step + 1) * dt - t_build
        max_d2 = _kick_drift(kin, acc, inv_mass, inv_inertia, pos_build, u_build, sin_kz,
                             cos_kz, n_free, dt, length, k_force, since_build, sampling,
                             n_tones > 0)
        ticks[PT_KICK_DRIFT] += read_ticks() - t1
        shift_bottom = (shift_bottom - half_v * dt) % length
        shift_top = (shift_top + half_v * dt) % length
        step += 1
        if 2.0 * math.sqrt(max_d2) + shear_reach * since_build > skin:
            rebuild = True
    unpack_positions(kin, pos)
    unpack_motion(kin, vel, spin, grains.vel_pred, n_free)
    unpack_forces(acc, grains.force, grains.torque, n_free)
    advanced = Counters(step, sample, rebuild, n_rebuilds, shift_bottom, shift_top, t_build,
                        ke_prev, phi_sum, phi_samples, n_ghost)
    return status, advanced, Fault(bad_grain, bad_other, step, bad_value)


@njit(cache=True, error_model="numpy")
def _wrap_periodic(kin, n_free, length, gap, offset, image_jump):
    """Free grains outside [0, L_z) re-enter through the opposite face: one above the top
    is the image below of a grain at z - L_z, x - offset, v_x - gamma_dot L_z (and the
    reverse below the bottom); x back into [0, L)."""
    for i in range(n_free):
        z = kin[i, KZ]
        if z >= gap:
            side = -1.0
        elif z < 0.0:
            side = 1.0
        else:
            continue
        kin[i, KZ] = z + side * gap
        x = kin[i, KX] + side * offset
        if x >= length:
            x -= length
        elif x < 0.0:
            x += length
        kin[i, KX] = x
        kin[i, KVX] += side * image_jump
        kin[i, KVPX] += side * image_jump


@njit(cache=True, error_model="numpy")
def _select_ghosts(kin, n_free, reach, ghost_of):
    """ghost_of[:n] <- the free grains with z < reach (2 r_max + skin: those whose image
    above a grain of the cell can meet before the next rebuild); returns n."""
    n = 0
    for i in range(n_free):
        if kin[i, KZ] < reach:
            ghost_of[n] = i
            n += 1
    return n


@njit(cache=True, error_model="numpy")
def _flow_at_build(pos_build, gap, half_v, n_free, u_build):
    """u_build [N] <- u(z) = (V/2)(2 z / H - 1) at each grain's height at the last build."""
    for i in range(n_free):
        u_build[i] = half_v * (2.0 * pos_build[i, 1] / gap - 1.0)


@njit(cache=True, error_model="numpy")
def _kick_drift(kin, acc, inv_mass, inv_inertia, pos_build, u_build, sin_kz, cos_kz, n_free,
                dt, length, k_force, since_build, sampling, forced):
    """Step 4 of the loop on kin (the second half kick, or both off sampling steps; the
    drift with the periodic wrap in x; sin/cos(k z) rotated if forced; v(t + dt) predicted
    from F(t) in acc). Returns the largest squared displacement since the build less the
    wall-driven flow's."""
    h = 0.5 * dt
    max_d2 = 0.0
    for i in range(n_free):
        ax = acc[i, AFX] * inv_mass[i]
        az = acc[i, AFZ] * inv_mass[i]
        al = acc[i, ATQ] * inv_inertia[i]
        vx = kin[i, KVX] + h * ax
        vz = kin[i, KVZ] + h * az
        w = kin[i, KW] + h * al
        if not sampling:
            vx += h * ax
            vz += h * az
            w += h * al
        kin[i, KVX] = vx
        kin[i, KVZ] = vz
        kin[i, KW] = w
        kin[i, KVPX] = vx + h * ax
        kin[i, KVPZ] = vz + h * az
        x = kin[i, KX] + dt * vx
        if x >= length:
            x -= length
        elif x < 0.0:
            x += length
        kin[i, KX] = x
        dz_step = dt * vz
        z = kin[i, KZ] + dz_step
        kin[i, KZ] = z
        if forced:
            # sin/cos(k z) advanced by the angle k dz (|k dz| ~ 1e-5: Taylor to third
            # order is exact to round-off) instead of a sin per grain and step
            th = k_force * dz_step
            sn = th - th * th * th / 6.0
            cs = 1.0 - 0.5 * th * th
            s_old = sin_kz[i]
            sin_kz[i] = s_old * cs + cos_kz[i] * sn
            cos_kz[i] = cos_kz[i] * cs - s_old * sn
        # displacement since the build less the wall-driven shear flow's
        dx = minimum_image(x - pos_build[i, 0] - u_build[i] * since_build, length)
        dz = z - pos_build[i, 1]
        d2 = dx * dx + dz * dz
        if d2 > max_d2:
            max_d2 = d2
    return max_d2


@njit(cache=True, error_model="numpy")
def _fastest_grain(vel, n_free):
    best = 0
    vmax = -1.0
    for i in range(n_free):
        v2 = vel[i, 0] ** 2 + vel[i, 1] ** 2
        if not math.isfinite(v2):
            return i
        if v2 > vmax:
            vmax = v2
            best = i
    return best


@njit(cache=True, error_model="numpy")
def _record_sample(k, n_sample, length, gap, pos, vel, mass, n_free, stats, wall_force, gs,
                   series, u_hat, periodic, u_hat_cos, density_hat):
    """Write sample k: wall stresses averaged over the interval's n_sample steps, bulk
    stress (contact virial + kinetic) over the central half (the whole Lees-Edwards cell),
    health, projections."""
    norm = 1.0 / (n_sample * length)
    series[SR_P_BOTTOM, k] = -wall_force[WF_BOTTOM_Z] * norm
    series[SR_P_TOP, k] = wall_force[WF_TOP_Z] * norm
    series[SR_TAU_BOTTOM, k] = wall_force[WF_BOTTOM_X] * norm
    series[SR_TAU_TOP, k] = -wall_force[WF_TOP_X] * norm
    slab_area = length * gap if periodic else length * 0.5 * gap
    series[SR_SXX, k] = stats[ST_VIR_XX] / slab_area + gs[GS_KIN_XX]
    series[SR_SZZ, k] = stats[ST_VIR_ZZ] / slab_area + gs[GS_KIN_ZZ]
    series[SR_SXZ, k] = stats[ST_VIR_XZ] / slab_area + gs[GS_KIN_XZ]
    series[SR_KE, k] = gs[GS_KE]
    n_c = stats[ST_N_CONTACTS]
    series[SR_MAX_OV, k] = stats[ST_MAX_OVERLAP]
    series[SR_MEAN_OV, k] = stats[ST_SUM_OVERLAP] / n_c if n_c > 0 else 0.0
    series[SR_N_CONTACTS, k] = n_c
    series[SR_PHI_BULK, k] = gs[GS_PHI_BULK]
    series[SR_N_BULK, k] = gs[GS_N_BULK]
    if periodic:
        periodic_mode_projections(pos=pos, vel=vel, mass=mass, n_free=n_free, period=gap,
                                  sin_v=u_hat[:, :, k], cos_v=u_hat_cos[:, :, k],
                                  density=density_hat[:, :, k])
    else:
        mode_projections(pos=pos, vel=vel, mass=mass, n_free=n_free, gap=gap,
                         out_x=u_hat[0, :, k], out_z=u_hat[1, :, k])

