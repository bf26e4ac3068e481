"""continuum.nc: the model evaluated at each run's own state (synthetic datasets)."""

from __future__ import annotations

import numpy as np
import pytest
import synthetic_runs as syn


@pytest.fixture(scope="module")
def datasets():
    return syn.cached_datasets()[0]


def _standing_wave(phi, phi_c, b, gap):
    """pi c / H / gamma_dot with c = gamma_dot d sqrt(f'), f = b^2 / (phi_c - phi)^2 (Eq. 2):
    the model's no-free-parameter frequency, written out here (rho = d = 1)."""
    return np.pi * np.sqrt(2.0 * b**2 / (phi_c - phi) ** 3) / gap


def test_each_run_gets_the_standing_wave_of_its_own_state(datasets):
    """Each run is compared with the model at its own measured phi_bulk: the standing-wave
    frequency is the closed form at the run's phi_bulk and the fitted phi_c, b (not the
    reducer's call), runs at different phi_bulk get different predictions, and the error is
    the closed form's slope times the run's phi error."""
    sp, co, rh = datasets["spontaneous"], datasets["continuum"], datasets["rheology"]
    phi, phi_err = sp["phi_bulk"].values, sp["phi_bulk_stderr"].values
    gap = sp["gap_height"].values
    phi_c, b = float(rh["phi_c"]), float(rh["b"])
    expected = _standing_wave(phi, phi_c, b, gap)
    np.testing.assert_allclose(co["model_omega_standing_wave"].values, expected, rtol=1e-9)
    i, j = int(np.argmin(phi)), int(np.argmax(phi))
    assert expected[j] > 1.5 * expected[i]
    # d/dphi of (phi_c - phi)^(-3/2) is 3/2 of it over (phi_c - phi)
    slope = 1.5 * expected / (phi_c - phi)
    np.testing.assert_allclose(co["model_omega_standing_wave_stderr"].values, slope * phi_err,
                               rtol=1e-3)


def test_the_fig2a_line_is_the_closed_form_on_its_grid(datasets):
    co, rh = datasets["continuum"], datasets["rheology"]
    grid = co["phi_grid"].values
    np.testing.assert_allclose(co["phi_c_minus_phi"].values, float(rh["phi_c"]) - grid)
    np.testing.assert_allclose(co["omega_1"].values, _standing_wave(
        grid, float(rh["phi_c"]), float(rh["b"]), float(co.attrs["gap_height"])), rtol=1e-9)


def test_the_model_resonance_lies_near_the_standing_wave(datasets):
    """At g = model_g the damped model's omega_0 at each run's state is that run's standing
    wave shifted by the damping, not another run's: within 30 % of the closed form, and
    ordered as the runs' phi_bulk (replicas share theirs)."""
    sp, co = datasets["spontaneous"], datasets["continuum"]
    phi = sp["phi_bulk"].values
    omega0 = co["model_omega0"].values
    wave = co["model_omega_standing_wave"].values
    ok = np.isfinite(omega0)
    assert ok.sum() >= 3
    np.testing.assert_allclose(omega0[ok], wave[ok], rtol=0.3)
    order = np.argsort(phi[ok])
    assert np.all(np.diff(omega0[ok][order]) >= 0)
    assert omega0[ok][order][-1] > 2 * omega0[ok][order][0]


def test_the_model_is_pooled_over_a_condition_replicas(datasets):
    """The replicated condition (phi 0.76, three seeds) has one pooled prediction, the
    replicas' mean where their states agree."""
    sp, co = datasets["spontaneous"], datasets["continuum"]
    c = sp["condition"].values.tolist().index("phi~0.76")
    runs = sp["run_condition"].values == "phi~0.76"
    assert runs.sum() == 3
    assert co["model_omega0_pooled"].values[c] == pytest.approx(
        co["model_omega0"].values[runs].mean(), rel=1e-6)
