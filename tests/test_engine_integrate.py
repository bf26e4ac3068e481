"""Step loop: momentum conservation, velocity Verlet accuracy."""

import numpy as np
import pytest
from engine_states import hand_made

from granwaves.config import RunConfig
from granwaves.engine.advance import advance

MOMENTUM_REL_TOL = 1e-12  # round-off, relative to sum m |v|


def test_total_momentum_conserved_in_periodic_box():
    """Overlapping disks, random velocities, x-periodic and far from both walls (no wall
    contact happens): pairwise forces conserve total momentum to round-off, also across
    the periodic boundary."""
    rng = np.random.default_rng(1)
    cfg = RunConfig.from_dict({"kn": 1e5, "gap_height": 60.0, "shear_rate": 0.05})
    length = 12.0
    ix, iz = np.meshgrid(np.arange(12), np.arange(14))
    x = (ix + 0.5 * (iz % 2)).ravel() * 0.99
    z = 23.0 + iz.ravel() * 0.99 * np.sqrt(3) / 2
    d = rng.uniform(0.95, 1.05, x.size)
    st = hand_made(cfg, x, z, d, vx=rng.normal(0, 1, x.size), vz=rng.normal(0, 1, x.size),
                   length=length * 0.99)
    g = st.grains
    p0 = (g.mass[:, None] * g.vel).sum(axis=0)
    scale = (g.mass[:, None] * np.abs(g.vel)).sum()
    advance(st, 2000, cfg.shear_rate, cfg.contact_duration)
    p1 = (g.mass[:, None] * g.vel).sum(axis=0)
    assert np.all(st.record.wall_force == 0.0)
    assert np.abs(p1 - p0).max() < MOMENTUM_REL_TOL * scale
    assert np.abs(g.vel).max() > 0.1 and st.pairs.nbr_start[st.n_free] > 0


def test_free_flight_is_exact_and_periodic():
    cfg = RunConfig.from_dict({"kn": 1e5, "shear_rate": 0.05})
    st = hand_made(cfg, [19.9], [20.0], [1.0], vx=[3.0], vz=[0.5])
    n = 1000
    advance(st, n, cfg.shear_rate, cfg.contact_duration)
    t = n * cfg.time_step
    assert st.grains.pos[0, 0] == pytest.approx((19.9 + 3.0 * t) % 20.0, abs=1e-10)
    assert st.grains.pos[0, 1] == pytest.approx(20.0 + 0.5 * t, abs=1e-10)


def test_forcing_tone_drives_a_free_grain_exactly():
    """f sin(omega t) sin(k z) along x on a grain moving slowly in z, no contacts:
    v_x(t) = (A / (m omega)) (1 - cos omega t) sin(k z) to O(dt^2), and the rotated
    sin(k z) of the loop stays equal to sin(k z) to round-off."""
    amp, omega = 2.0, 30.0
    cfg = RunConfig.from_dict({"kn": 1e5, "shear_rate": 0.05, "forcing": [
        {"direction": "x", "amplitude": amp, "angular_frequency": omega}]})
    st = hand_made(cfg, [5.0], [13.0], [1.0], vz=[1e-3])
    n = 4000
    advance(st, n, cfg.shear_rate, cfg.contact_duration)
    t = n * cfg.time_step
    k = np.pi / cfg.gap_height
    g = st.grains
    z = g.pos[0, 1]
    assert g.sin_kz[0] == pytest.approx(np.sin(k * z), abs=1e-13)
    # v_x is at the half step t - dt/2; z has barely moved (sin(kz) changes by 1e-4)
    expected = amp / (g.mass[0] * omega) * (1 - np.cos(omega * (t - 0.5 * cfg.time_step)))
    assert g.vel[0, 0] == pytest.approx(expected * np.sin(k * z), rel=1e-3)
