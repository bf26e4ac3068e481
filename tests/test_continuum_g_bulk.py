"""g in the Lees-Edwards cell (continuum.g_bulk): from the forced response at k_1 and from the
modes' damping, on synthetic data made by the periodic model at a known g."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

from granwaves.continuum import g_bulk, periodic
from granwaves.continuum.rheology_law import TRULSSON_2012_2D, ModelInputError
from granwaves.response import response_from_complex_amplitude

PHI = 0.78
K = periodic.cell_wavenumbers(80.0, 4)
# the study's three-tone series around the resonance (4 series of 3 tones, over omega_0)
RATIOS = np.array([0.4, 0.97, 1.61, 0.55, 1.09, 1.83, 0.7, 1.21, 2.07, 0.84, 1.35, 2.35])
REL_ERR, PHASE_ERR = 0.05, 0.05  # the lock-in's errors in forced.nc at phi 0.78


def _state(g=2.0, **kwargs):
    return dataclasses.replace(g_bulk.bulk_state(TRULSSON_2012_2D, PHI, **kwargs), g=g)


def _tones(local):
    return RATIOS * float(periodic.periodic_modes_at(local, K[0]).omega0)


def _synthetic_response(local, omega, rng):
    chi = periodic.periodic_chi_at(local, K[0], omega, "z")[1]
    amplitude, phase = response_from_complex_amplitude(chi, 1.0)
    return (amplitude * np.exp(rng.normal(0, REL_ERR, omega.size)),
            phase + rng.normal(0, PHASE_ERR, omega.size))


def test_inverse_response_is_linear_in_g_and_is_the_model():
    local = _state()
    table = g_bulk.periodic_inverse_response(local, K[0], (1.0, 20.0))
    omega = np.array([2.0, 5.3, 11.0])
    for g in (0.0, 0.7, 2.0, 6.0):
        chi = periodic.periodic_chi_at(dataclasses.replace(local, g=g), K[0], omega)[1]
        amplitude, phase = response_from_complex_amplitude(chi, 1.0)
        assert np.allclose(table(omega, g), 1.0 / (amplitude * np.exp(1j * phase)),
                           rtol=1e-6, atol=0)


def test_bulk_state_anchors_pressure_and_friction():
    law = TRULSSON_2012_2D.at(PHI)
    anchored = g_bulk.bulk_state(TRULSSON_2012_2D, PHI, pressure=2 * law.f, friction=0.4)
    assert anchored.f == pytest.approx(2 * law.f)
    assert anchored.f_prime / anchored.f == pytest.approx(law.f_prime / law.f)
    assert anchored.mu == 0.4 and anchored.mu_prime == law.mu_prime
    with pytest.raises(ModelInputError, match="pressure"):
        g_bulk.bulk_state(TRULSSON_2012_2D, PHI, pressure=-1.0)


def test_noiseless_response_recovers_g_with_no_rescaling_needed():
    for g in (0.5, 2.0, 5.0):
        local = _state(g)
        omega = _tones(local)
        chi = periodic.periodic_chi_at(local, K[0], omega, "z")[1]
        amp, phase = response_from_complex_amplitude(chi, 1.0)
        fit = g_bulk.fit_g_bulk_response(local, K[0], omega, amp, REL_ERR * amp, phase,
                                         np.full(omega.size, PHASE_ERR))
        assert fit.unscaled.g == pytest.approx(g, abs=1e-5)
        assert fit.unscaled.goodness.chi2 < 1e-8
        assert fit.unscaled.goodness.dof == 2 * omega.size - 1
        assert fit.rescaled.g == pytest.approx(g, abs=1e-3)
        assert fit.rescaled.frequency_scale == pytest.approx(1.0, abs=1e-3)


def test_response_fit_covers_the_true_g_at_the_nominal_rate():
    """200 noisy series at g = 2 (5 % amplitude, 0.05 rad phase errors): the unscaled 95 %
    interval holds g in 0.91-0.99 of them (the binomial 99.9 % range of 0.95 over 200) and
    the mean g is unbiased within 3 standard errors of the mean."""
    rng = np.random.default_rng(20261224)
    local = _state(2.0)
    omega = _tones(local)
    hits, values = 0, []
    for _ in range(200):
        amp, phase = _synthetic_response(local, omega, rng)
        fit = g_bulk.fit_g_bulk_response(local, K[0], omega, amp, REL_ERR * amp, phase,
                                         np.full(omega.size, PHASE_ERR))
        low, high = fit.unscaled.interval_95
        hits += low <= 2.0 <= high
        values.append(fit.unscaled.g)
    assert 0.91 <= hits / 200 <= 0.99
    assert abs(np.mean(values) - 2.0) < 3 * np.std(values) / math.sqrt(200)


def test_a_wrong_sound_speed_shows_in_the_unscaled_chi2():
    """The fit can fail: a response whose compressibility is 20 % off the model's gives an
    unscaled chi^2/dof far above 1, which the rescaled fit brings down."""
    rng = np.random.default_rng(3)
    local = _state(2.0)
    omega = _tones(local)
    stiffer = dataclasses.replace(local, f_prime=1.44 * local.f_prime)
    amp, phase = _synthetic_response(stiffer, omega, rng)
    fit = g_bulk.fit_g_bulk_response(local, K[0], omega, amp, REL_ERR * amp, phase,
                                     np.full(omega.size, PHASE_ERR))
    assert fit.unscaled.goodness.chi2_per_dof > 10
    assert fit.rescaled.goodness.chi2_per_dof < fit.unscaled.goodness.chi2_per_dof / 5


def test_quality_table_interpolation_is_far_below_the_errors():
    local = _state()
    g = np.array([0.3, 1.7, 3.1])
    direct = g_bulk.model_quality(local, K[:2], g, "free")
    fit_grid = g_bulk.model_quality(local, K[:2], g_bulk.QUALITY_G_GRID[:33], "free")
    interp = PchipInterpolator(g_bulk.QUALITY_G_GRID[:33], fit_grid, axis=0)(g)
    assert np.max(np.abs(interp / direct - 1)) < 1e-3


@pytest.mark.parametrize("reading", g_bulk.READINGS)
def test_noiseless_quality_recovers_g(reading):
    local = _state(1.5)
    q = g_bulk.model_quality(local, K[:2], [1.5], reading)[0]
    fit = g_bulk.fit_g_from_quality(local, K[:2], q, 0.05 * q, reading)
    assert fit.g == pytest.approx(1.5, abs=2e-3)
    assert fit.interval_95[0] < 1.5 < fit.interval_95[1]


def test_quality_fit_covers_the_true_g_at_the_nominal_rate():
    """300 sets of Q_1..Q_3 (free reading, 5 % errors) at g = 2: 95 % coverage in 0.92-0.98
    (binomial 99.9 % range over 300), the intervals inflated by chi^2/dof where > 1."""
    rng = np.random.default_rng(11)
    local = _state(2.0)
    k = K[:3]
    q_true = g_bulk.model_quality(local, k, [2.0], "free")[0]
    hits = 0
    for _ in range(300):
        q = q_true * (1 + rng.normal(0, 0.05, k.size))
        fit = g_bulk.fit_g_from_quality(local, k, q, 0.05 * q_true, "free")
        hits += fit.interval_95[0] <= 2.0 <= fit.interval_95[1]
    assert 0.92 <= hits / 300 <= 0.98


def test_quality_fit_refuses_bad_input():
    local = _state()
    with pytest.raises(ModelInputError, match="shapes"):
        g_bulk.fit_g_from_quality(local, K[:2], [1.0], [0.1])
    with pytest.raises(ModelInputError, match="reading"):
        g_bulk.fit_g_from_quality(local, K[:1], [1.0], [0.1], "pole")


def test_per_mode_error_dof_combine_by_the_modes_weight_in_g():
    """One dof per mode: equal ones are the scalar's (never more: the modes' errors come from
    the same replicas); a mode that barely constrains g (an error 100 x the others') with
    few dof does not set the intervals' quantile."""
    local = _state(2.0)
    k = K[:3]
    q = g_bulk.model_quality(local, k, [2.0], "oscillator")[0]
    err = 0.05 * q
    scalar = g_bulk.fit_g_from_quality(local, k, q, err, sigma_dof=7.0)
    per_mode = g_bulk.fit_g_from_quality(local, k, q, err, sigma_dof=[7.0, 7.0, 7.0])
    assert per_mode.goodness.interval_dof == pytest.approx(7.0)
    assert per_mode.interval_95 == pytest.approx(scalar.interval_95)
    loose = np.array([1.0, 1.0, 100.0]) * err
    mixed = g_bulk.fit_g_from_quality(local, k, q, loose, sigma_dof=[20.0, 20.0, 1.0])
    assert 19.0 < mixed.goodness.interval_dof < 20.0
    assert g_bulk.combined_dof([1.0, 1.0], [4.0, np.inf]) == pytest.approx(16.0)
    with pytest.raises(ModelInputError, match="sigma_dof"):
        g_bulk.fit_g_from_quality(local, k, q, err, sigma_dof=[7.0, 7.0])
