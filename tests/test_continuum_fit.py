"""Fit of the bulk viscosity g on synthetic resonance amplitudes made by the model itself."""

import numpy as np
import pytest

from granwaves.continuum import forced as F
from granwaves.continuum.fit import fit_bulk_viscosity
from granwaves.continuum.rheology_law import TRULSSON_2012_2D, ModelInputError

R = TRULSSON_2012_2D
GAP = 40.0
EXACT_TOL = 1e-6        # noiseless data: g recovered to this
NOISE = 0.03            # relative noise on the synthetic amplitudes
PULL_TOL = 0.35         # the spread of g over seeds vs the quoted error: ratio within 1 +- this
N_SEEDS = 16
NEAR_RESONANCE = np.linspace(0.7, 1.4, 10)  # omega / (pi c / H)


def synthetic(phi, g):
    omega = F.standing_wave_frequency(R, phi, GAP) * NEAR_RESONANCE
    amp = np.array([abs(F.projected_amplitude(R.replace(g=g), phi, GAP, w)[1]) for w in omega])
    return omega, amp


@pytest.mark.parametrize("g_true, g_start", [(2.0, 0.5), (0.3, 5.0), (6.0, 1.0)])
def test_recovers_g_from_noiseless_data(g_true, g_start):
    omega, amp = synthetic(0.78, g_true)
    fit = fit_bulk_viscosity(R.replace(g=g_start), 0.78, GAP, omega, amp)
    assert fit.g == pytest.approx(g_true, abs=EXACT_TOL)
    assert fit.chi2 < 1e-12 and fit.dof == omega.size - 1


def test_quoted_error_matches_the_scatter():
    """Over seeds, the fitted g scatter by about the quoted one-sigma error (the error is
    honest), and the mean is unbiased within it."""
    omega, amp = synthetic(0.78, 2.0)
    rng = np.random.default_rng(4)
    fits = [fit_bulk_viscosity(R.replace(g=1.0), 0.78, GAP, omega,
                               amp * (1 + NOISE * rng.standard_normal(amp.size)),
                               amplitude_error=NOISE * amp) for _ in range(N_SEEDS)]
    g = np.array([f.g for f in fits])
    quoted = np.mean([f.g_error for f in fits])
    assert np.std(g, ddof=1) / quoted == pytest.approx(1.0, abs=PULL_TOL)
    assert abs(g.mean() - 2.0) < 3 * quoted / np.sqrt(N_SEEDS)
    assert np.mean([f.chi2 / f.dof for f in fits]) == pytest.approx(1.0, abs=0.4)


def test_joint_fit_over_volume_fractions():
    parts = [synthetic(phi, 1.5) for phi in (0.77, 0.79)]
    omega = np.concatenate([p[0] for p in parts])
    amp = np.concatenate([p[1] for p in parts])
    phis = np.repeat([0.77, 0.79], [parts[0][0].size, parts[1][0].size])
    fit = fit_bulk_viscosity(R, phis, GAP, omega, amp)
    assert fit.g == pytest.approx(1.5, abs=EXACT_TOL) and fit.n_points == omega.size


@pytest.mark.parametrize("omega, amp, err, match", [
    ([5.0], [0.3], None, "omega: 1 points"),
    ([5.0, 6.0], [0.3], None, "amplitude: shape"),
    ([5.0, 6.0], [0.3, -0.1], None, r"amplitude: \[0.3, -0.1\]; allowed: finite values > 0"),
    ([5.0, 6.0], [0.3, 0.2], [0.01, 0.0], "amplitude_error"),
    ([5.0, -6.0], [0.3, 0.2], None, "omega: -6.0"),
])
def test_refuses_bad_data(omega, amp, err, match):
    with pytest.raises(ModelInputError, match=match):
        fit_bulk_viscosity(R, 0.78, GAP, omega, amp, amplitude_error=err)
