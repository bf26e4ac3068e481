"""Mode projections and grain samples on synthetic fields with known answers (docs/model.md,
"Mode projections")."""

import math

import numpy as np
import pytest

from granwaves.measure.sample import (
    GS_KE,
    GS_N_BULK,
    GS_PHI_BULK,
    N_GS,
    N_PROF,
    PR_AREA,
    mode_projections,
    sample_grains,
)

PROJ_ABS_TOL = 0.02  # sampling noise of 20000 random grains over a uniform density
EXACT = 1e-12


def _grains(n=20000, gap=40.0, seed=0):
    rng = np.random.default_rng(seed)
    pos = np.column_stack([rng.uniform(0, 50, n), rng.uniform(0, gap, n)])
    mass = rng.uniform(0.2, 1.8, n)
    return pos, mass


@pytest.mark.parametrize("mode, amp", [(1, 0.7), (2, -0.3), (3, 1.1)])
def test_projection_of_a_sine_field_gives_its_amplitude(mode, amp):
    gap = 40.0
    pos, mass = _grains(gap=gap)
    vel = np.zeros_like(pos)
    vel[:, 1] = amp * np.sin(mode * math.pi * pos[:, 1] / gap)
    vel[:, 0] = 0.5 * amp * np.sin(mode * math.pi * pos[:, 1] / gap)
    ux, uz = np.zeros(4), np.zeros(4)
    mode_projections(pos, vel, mass, pos.shape[0], gap, ux, uz)
    expected = np.zeros(4)
    expected[mode - 1] = amp
    assert uz == pytest.approx(expected, abs=PROJ_ABS_TOL)
    assert ux == pytest.approx(0.5 * expected, abs=PROJ_ABS_TOL)


def test_linear_shear_profile_does_not_project_on_odd_modes():
    """u_x = gdot (z - H/2) is odd about the centre: its projections on sin(n pi z/H) vanish
    for n odd (docs/model.md, "Mode projections": no profile subtracted); checked on a
    mirror-symmetric grain set."""
    gap = 40.0
    pos, mass = _grains(gap=gap)
    pos = np.vstack([pos, np.column_stack([pos[:, 0], gap - pos[:, 1]])])
    mass = np.concatenate([mass, mass])
    vel = np.column_stack([1.0 * (pos[:, 1] - 0.5 * gap), np.zeros(pos.shape[0])])
    ux, uz = np.zeros(3), np.zeros(3)
    mode_projections(pos, vel, mass, pos.shape[0], gap, ux, uz)
    assert abs(ux[0]) < EXACT * gap and abs(ux[2]) < EXACT * gap
    assert abs(ux[1]) > 1.0  # the even mode n = 2 does see it


def test_grain_sample_phi_counts_and_energy():
    """Two disks in the slab, one cut by its edge, one outside: exact areas and counts."""
    gap, length = 8.0, 10.0
    pos = np.array([[1.0, 4.0], [3.0, 2.0], [5.0, 0.6]])
    rad = np.array([0.5, 0.5, 0.5])
    mass = np.pi * (2 * rad) ** 2 / 4
    inertia = mass * (2 * rad) ** 2 / 8
    vel = np.array([[1.0, 0.0], [0.0, 2.0], [0.0, 0.0]])
    spin = np.array([0.0, 0.0, 3.0])
    prof = np.zeros((N_PROF, 8))
    gs = np.zeros(N_GS)
    sample_grains(pos, vel, spin, rad, mass, inertia, 3, length, gap, 2.0, 6.0, 4.0, prof, gs,
                  True)
    area = math.pi * 0.25 + 0.5 * math.pi * 0.25  # one whole, one half (centre on the edge)
    assert gs[GS_PHI_BULK] == pytest.approx(area / (length * 4.0), abs=EXACT)
    assert gs[GS_N_BULK] == 2  # centres at z = 4 and z = 2 (edge included)
    ke = 0.5 * (mass[0] * 1.0 + mass[1] * 4.0 + inertia[2] * 9.0)
    assert gs[GS_KE] == pytest.approx(ke, abs=EXACT)
    assert prof[PR_AREA].sum() == pytest.approx(3 * math.pi * 0.25, abs=EXACT)
