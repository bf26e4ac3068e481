"""Contact law in the step loop: binary collisions (e, t_c), Coulomb sliding and elastic
sticking against a moving wall, moment of inertia (docs/engine.md, "Model")."""

import math

import numpy as np
import pytest
from engine_states import hand_made, sheared_state

from granwaves.binary_collision import contact_duration
from granwaves.config import RunConfig
from granwaves.engine.advance import advance
from granwaves.engine.contacts import (
    N_STATS,
    OVERLAP_BLOWUP,
    ST_MAX_OVERLAP,
    ST_N_CONTACTS,
    ST_SUM_OVERLAP,
    ST_VIR_ZZ,
    WF_BOTTOM_X,
    WF_TOP_Z,
    contact_forces,
    contact_stats,
)
from granwaves.engine.neighbours import build_neighbours, listed_pairs
from granwaves.engine.packed import packed_copy, unpack_forces

E_REL_TOL = 0.01  # required: restitution within 1 %, mean over contact-start phases
TC_REL_TOL = 0.02  # required: contact duration within 2 %, mean over start phases
# One collision's e depends on where inside a step the contact starts (the damping force
# jumps to gamma_n v at first touch): at dt = t_c / 50 the spread is about +-4 % at e = 0.1
# and +-1.2 % at e = 0.5 about an unbiased mean (docs/engine.md).
E_SINGLE_REL_TOL = 0.05
E_FINE_DT_REL_TOL = 0.01  # a single collision at dt = t_c / 400 (first order in dt)
N_PHASES = 8
FORCE_REL_TOL = 1e-9  # kinematic force checks: exact up to round-off


def _collide(e: float, d1: float, d2: float, wall: bool = False, phase: float = 0.0,
             steps_per_contact: int = 50):
    """Head-on collision of two free grains (or grain 1 onto a bottom wall grain) at
    dt = t_c / steps_per_contact of *this* pair, touching `phase` of a step after the start.
    Returns (measured e, measured t_c, predicted t_c)."""
    kn = 1e5
    m1, m2 = math.pi * d1**2 / 4, math.pi * d2**2 / 4
    m_red = m1 if wall else m1 * m2 / (m1 + m2)
    t_c = contact_duration(kn, e, m_red)
    dt = t_c / steps_per_contact
    cfg = RunConfig.from_dict({"kn": kn, "restitution": e, "dt": dt,
                               "diameter_min": min(d1, d2), "shear_rate": 1e-6,
                               "gap_height": 40.0})
    gap = (3.0 + phase) * dt  # approach speed 1
    if wall:  # straight down onto the wall grain at x = 0
        st = hand_made(cfg, [0.0], [0.5 * (d1 + 1.0) + gap], [d1], vz=[-1.0])
        v_rel = lambda: -st.grains.vel[0, 1]  # noqa: E731
    else:
        st = hand_made(cfg, [8.0, 8.0 + 0.5 * (d1 + d2) + gap], [20.0, 20.0], [d1, d2],
                       vx=[0.5, -0.5])
        v_rel = lambda: st.grains.vel[0, 0] - st.grains.vel[1, 0]  # noqa: E731
    v_before = v_rel()
    touching, t_on, t_off = False, None, None
    for step in range(100 * steps_per_contact):
        advance(st, 1, cfg.shear_rate, t_c)
        f = abs(st.grains.force[0, 1] if wall else st.grains.force[0, 0])
        if f > 0 and not touching:
            touching, t_on = True, step
        elif f == 0 and touching:
            t_off = step
            break
    assert t_off is not None, "contact never ended"
    for _ in range(5):  # free flight: velocities are final
        advance(st, 1, cfg.shear_rate, t_c)
    return -v_rel() / v_before, (t_off - t_on) * cfg.time_step, t_c


@pytest.mark.parametrize("e", [0.1, 0.5, 0.9])
@pytest.mark.parametrize("d1, d2, wall", [(1.0, 1.0, False), (1.4, 0.6, False),
                                          (1.0, 1.0, True)])
def test_binary_collision_returns_e_and_lasts_t_c(e, d1, d2, wall):
    runs = np.array([_collide(e, d1, d2, wall, phase=p)
                     for p in np.arange(N_PHASES) / N_PHASES])
    e_meas, tc_meas, tc = runs.T
    assert e_meas.mean() == pytest.approx(e, rel=E_REL_TOL)
    assert tc_meas.mean() == pytest.approx(tc[0], rel=TC_REL_TOL)
    assert np.all(np.abs(e_meas / e - 1) < E_SINGLE_REL_TOL)


@pytest.mark.parametrize("phase", [0.0, 0.4, 0.8])
def test_single_collision_converges_with_dt(phase):
    e_meas, _, _ = _collide(0.1, 1.0, 1.0, phase=phase, steps_per_contact=400)
    assert e_meas == pytest.approx(0.1, rel=E_FINE_DT_REL_TOL)


def _pressed_on_wall(mu: float, kt_ratio: float = 0.5, delta: float = 0.01):
    """One grain at rest, pressed (overlap delta) on bottom wall grain 0, walls moving."""
    cfg = RunConfig.from_dict({"kn": 1e5, "friction": mu, "kt_ratio": kt_ratio,
                               "shear_rate": 0.01, "gap_height": 40.0})
    st = hand_made(cfg, [0.0], [1.0 - delta], [1.0])
    _list_pairs(st)
    return cfg, st


def _list_pairs(st):
    """Build the state's pair list (skin 0.4 d) in place."""
    g, p, pr = st.grains, st.params, st.pairs
    status, _ = build_neighbours(
        pos=g.pos, rad=g.rad, mass=g.mass, n_free=p.n_free, length=p.length, gap=p.gap,
        skin=0.4, damping_scale=p.damping_scale, pair_i=pr.pair_i, nbr=pr.nbr,
        nbr_start=pr.nbr_start, hist=pr.hist, gam=pr.gam, pos_build=g.pos_build,
        ghost_of=pr.ghost_of, n_ghost=0, old_ghost_of=pr.ghost_of, n_old_ghost=0)
    assert status == 0


def _forces(st, n_pairs, wall_force, wall_speed, vel_pred, max_overlap=0.5):
    """One call of the force loop on the state's records, the walls moving at
    +-wall_speed, the damping from the velocities vel_pred [N, 2]."""
    g, p, pr = st.grains, st.params, st.pairs
    g.force[:] = 0.0
    g.torque[:] = 0.0
    kin, acc = packed_copy(g._replace(vel_pred=vel_pred), p._replace(half_wall_speed=wall_speed))
    status = contact_forces(
        kin=kin, acc=acc, pair_i=pr.pair_i, nbr=pr.nbr, n_pairs=n_pairs, hist=pr.hist,
        gam=pr.gam, n_free=p.n_free, n_wall_bottom_end=p.n_free + p.n_wall_bottom,
        length=p.length, dt=p.dt, kn=p.kn, kt=p.kt, mu=p.friction, max_overlap=max_overlap,
        wall_force=wall_force, fault_grains=np.zeros(2, np.int64), fault_value=np.zeros(1))
    unpack_forces(acc, g.force, g.torque, p.n_free)
    return status


def _force_step(cfg, st, wall_speed):
    """The grain's force and torque and the wall forces of one force-loop call, the damping
    from the half-step velocity (no predictor: the grain is at rest)."""
    wall_force = np.zeros(4)
    _forces(st, st.pairs.nbr_start[1], wall_force, wall_speed, st.grains.vel)
    return st.grains.force[0].copy(), st.grains.torque[0], wall_force


def test_coincident_grains_stop_as_an_overlap_blow_up_not_a_division_error():
    """Two grains at one point (r = 0): the kernels' numpy error model makes the normal
    0/0 = nan instead of raising, and the overlap test stops the step with its diagnostic."""
    cfg = RunConfig.from_dict({"kn": 1e5, "gap_height": 40.0})
    st = hand_made(cfg, [5.0, 5.0], [20.0, 20.0], [1.0, 1.0])
    _list_pairs(st)
    n_pairs = st.pairs.nbr_start[st.params.n_free]
    assert n_pairs >= 1
    status = _forces(st, n_pairs, np.zeros(4), 0.0, st.grains.vel)
    assert status == OVERLAP_BLOWUP


def test_sliding_on_moving_wall_feels_coulomb_force():
    """The bottom wall moves at -V/2 under a grain at rest: the spring loads elastically
    (F_t = kt * slip) until |F_t| = mu_p F_n, then the grain slides at exactly mu_p F_n."""
    cfg, st = _pressed_on_wall(mu=0.4)
    fn = cfg.kn * 0.01
    speed = 0.5
    slip_to_slide = cfg.friction * fn / cfg.kt
    n_steps = int(3 * slip_to_slide / (speed * cfg.time_step))
    ft = []
    for _ in range(n_steps):
        f, torque, wf = _force_step(cfg, st, speed)
        ft.append(f[0])
        assert f[1] == pytest.approx(fn, rel=FORCE_REL_TOL)  # grain pushed up
    ft = np.array(ft)
    slip = speed * cfg.time_step * np.arange(1, n_steps + 1)
    sticking = slip < 0.9 * slip_to_slide
    # the wall drags the grain along -x; elastic spring while sticking
    assert ft[sticking] == pytest.approx(-cfg.kt * slip[sticking], rel=FORCE_REL_TOL)
    assert ft[slip > 1.1 * slip_to_slide] == pytest.approx(-cfg.friction * fn,
                                                           rel=FORCE_REL_TOL)
    assert wf[WF_BOTTOM_X] == pytest.approx(cfg.friction * fn, rel=FORCE_REL_TOL)
    assert torque == pytest.approx(0.5 * ft[-1], rel=FORCE_REL_TOL)  # r_i F_t


def test_sticking_spring_is_elastic_and_reversible():
    """Below the threshold the tangential force depends on the slip only: slip forth and
    back by the same amount brings it back to zero (a spring, not a dashpot)."""
    cfg, st = _pressed_on_wall(mu=10.0)
    forth = [_force_step(cfg, st, 0.3)[0][0] for _ in range(200)]
    back = [_force_step(cfg, st, -0.3)[0][0] for _ in range(200)]
    assert forth[-1] == pytest.approx(-cfg.kt * 0.3 * 200 * cfg.time_step, rel=FORCE_REL_TOL)
    assert abs(back[-1]) < 1e-9 * abs(forth[-1])


def test_moment_of_inertia_is_m_d2_over_8():
    cfg = RunConfig.from_dict({"kn": 1e5})
    d = np.array([0.5, 1.0, 1.5])
    st = hand_made(cfg, [2.0, 6.0, 10.0], [20.0] * 3, d)
    mass = np.pi * d**2 / 4
    assert st.grains.mass == pytest.approx(mass, rel=1e-15)
    assert st.grains.inertia == pytest.approx(mass * d**2 / 8, rel=1e-15)


def test_contact_stats_agree_with_the_forces_of_the_step():
    """On a sheared state, the measuring pass (contact_stats) counts the overlapping pairs,
    their overlaps, and gives the zz contact virial that the step's forces imply:
    sum_c F_z,on i (z_j - z_i) = -sum_i F_z,i z_i - H F_z,top wall (bottom wall at z = 0),
    a sum over grains that uses the force loop's output only."""
    cfg, st = sheared_state()
    g, p, pr = st.grains, st.params, st.pairs
    n = st.n_free
    n_pairs = int(pr.nbr_start[n])
    wall_force = np.zeros(4)
    _forces(st, n_pairs, wall_force, p.half_wall_speed, g.vel_pred)
    stats = np.zeros(N_STATS)
    kin, _ = packed_copy(g, p)
    contact_stats(kin=kin, pair_i=pr.pair_i, nbr=pr.nbr, n_pairs=n_pairs, hist=pr.hist,
                  gam=pr.gam, length=p.length, kn=p.kn, kt=p.kt, mu=p.friction,
                  slab_lo=-np.inf, slab_hi=np.inf, stats=stats)
    rows, js = listed_pairs(st.pairs, n)
    dx = g.pos[js, 0] - g.pos[rows, 0]
    dx -= st.length * np.round(dx / st.length)
    dz = g.pos[js, 1] - g.pos[rows, 1]
    overlap = g.rad[rows] + g.rad[js] - np.hypot(dx, dz)
    touching = overlap > 0
    assert touching.sum() > 30
    assert stats[ST_N_CONTACTS] == touching.sum()
    assert stats[ST_SUM_OVERLAP] == pytest.approx(overlap[touching].sum(), rel=1e-12)
    assert stats[ST_MAX_OVERLAP] == pytest.approx(overlap.max(), rel=1e-12)
    virial_zz = -np.sum(g.force[:n, 1] * g.pos[:n, 1]) - cfg.gap_height * wall_force[WF_TOP_Z]
    assert stats[ST_VIR_ZZ] == pytest.approx(virial_zz, rel=1e-9)
