"""The g fit that a frequency offset cannot bias, on model-generated responses with known g.

Synthetic data: the forced model (forced.resonance_curves, the Chebyshev solver at degree 16,
converged to ~1e-10 here) at the study's 12 tones, its frequency axis shifted by 10-20 %
(the data at omega are the model at omega / s), |chi| with relative errors drawn in 3-8 % and
phases with 0.05 rad, as the study's lock-in measured them.
"""

import math

import numpy as np
import pytest

from granwaves.continuum.fit import fit_bulk_viscosity
from granwaves.continuum.forced import resonance_curves, zero_phase_frequency
from granwaves.continuum.g_fit import fit_g, fit_g_at_state, inverse_response
from granwaves.continuum.rheology_law import TRULSSON_2012_2D, ModelInputError

PHI, GAP = 0.78, 40.0
# the study's tones, in units of the data's resonance (config/config.yaml)
TONE_RATIOS = np.array([0.40, 0.55, 0.70, 0.84, 0.97, 1.09, 1.21, 1.35, 1.61, 1.83, 2.07,
                        2.35])
PHASE_ERROR = 0.05
RESOLUTION = 16


@pytest.fixture(scope="module")
def model():
    resonance = zero_phase_frequency(TRULSSON_2012_2D, PHI, GAP, resolution=RESOLUTION)
    table = inverse_response(TRULSSON_2012_2D, PHI, GAP,
                             (0.99 * TONE_RATIOS[0] * 0.8 * resonance / 2,
                              1.01 * TONE_RATIOS[-1] * 1.2 * resonance / 0.5))
    return resonance, table


def synthetic_response(rng, resonance, g, shift, noisy=True):
    """(omega, |chi|, its stderr, alpha, its stderr) of the model at g, axis shifted."""
    omega = shift * resonance * TONE_RATIOS
    curves = resonance_curves(TRULSSON_2012_2D.replace(g=g), PHI, GAP, omega / shift,
                              resolution=RESOLUTION)
    amplitude, phase = curves["amplitude_z"].values, curves["phase_z"].values
    relative = rng.uniform(0.03, 0.08, omega.size)
    if noisy:
        amplitude = amplitude * (1 + relative * rng.standard_normal(omega.size))
        phase = phase + PHASE_ERROR * rng.standard_normal(omega.size)
    return (omega, amplitude, relative * curves["amplitude_z"].values, phase,
            np.full(omega.size, PHASE_ERROR))


def shifts(rng, n):
    """10-20 % lower or higher, at random."""
    return np.where(rng.random(n) < 0.5, rng.uniform(0.8, 0.9, n), rng.uniform(1.1, 1.2, n))


def run_trials(model, g_values, n_per_g, seed, error_understatement=1.0):
    resonance, table = model
    rng = np.random.default_rng(seed)
    rows = []
    for g in g_values:
        for shift in shifts(rng, n_per_g):
            omega, amp, amp_err, phase, phase_err = synthetic_response(rng, resonance, g, shift)
            fit = fit_g(table, omega, amp, amp_err / error_understatement, phase,
                        phase_err / error_understatement)
            rows.append((g, shift, fit))
    return rows


def covered(rows, which):
    return np.array([getattr(f, which)[0] <= g <= getattr(f, which)[1] for g, _, f in rows])


def test_inverse_response_is_linear_in_g_and_matches_the_solver(model):
    resonance, table = model
    omega = resonance * np.array([0.37, 0.93, 1.41, 2.9])  # off the table's grid
    for g in (0.0, 2.5, 7.0):
        curves = resonance_curves(TRULSSON_2012_2D.replace(g=g), PHI, GAP, omega,
                                  resolution=RESOLUTION)
        direct = 1 / (curves["amplitude_z"].values * np.exp(1j * curves["phase_z"].values))
        np.testing.assert_allclose(table(omega, g), direct, rtol=1e-6)
    # g adds the real dissipation 2 f k^2 per unit g at every frequency (k = pi / H)
    slope = 2 * TRULSSON_2012_2D.f(PHI) * (math.pi / GAP) ** 2
    np.testing.assert_allclose(table.per_g, slope, rtol=1e-8)
    # Re(1/chi) > 0: the response dissipates; the reactance Im(1/chi) = phi (omega - k^2 f' /
    # omega) + coupling goes from negative to positive through the phase zero
    inverse = table(resonance * np.array([0.9, 1.0, 1.1]), 2.0)
    assert np.all(inverse.real > 0)
    assert inverse.imag[0] < 0 < inverse.imag[2] and abs(inverse.imag[1]) < 1e-6


def test_noise_free_shifted_response_gives_g_exactly_where_the_amplitude_fit_does_not(model):
    resonance, table = model
    rng = np.random.default_rng(0)
    omega, amp, amp_err, phase, phase_err = synthetic_response(rng, resonance, 2.0, 0.85,
                                                               noisy=False)
    fit = fit_g(table, omega, amp, amp_err, phase, phase_err)
    assert fit.g == pytest.approx(2.0, abs=1e-3)
    assert fit.frequency_scale == pytest.approx(0.85, rel=1e-4)
    assert fit.reactive_scale == pytest.approx(1.0, rel=1e-3)
    assert fit.goodness.chi2 < 1e-4
    # the |chi| fit at the data's frequencies within (0.7, 1.4) x the model resonance (the
    # window of the current reduction) cannot describe the same exact data, and its g moves
    near = (omega > 0.7 * resonance) & (omega < 1.4 * resonance)
    old = fit_bulk_viscosity(TRULSSON_2012_2D, PHI, GAP, omega[near], amp[near],
                             amp_err[near])
    assert old.chi2 / old.dof > 10
    assert abs(old.g - 2.0) > 0.05


def test_g_recovered_within_its_interval_from_shifted_noisy_responses(model):
    """60 trials (15 at each g): the 95 % profile interval holds the true g in >= 90 %."""
    rows = run_trials(model, (0.0, 1.0, 2.0, 4.0), 15, seed=1)
    cover95, cover68 = covered(rows, "interval_95"), covered(rows, "interval_one_sigma")
    assert cover95.mean() >= 0.9, cover95.mean()
    assert 0.5 <= cover68.mean() <= 0.85, cover68.mean()
    for g_true in (0.0, 1.0, 2.0, 4.0):
        assert cover95[[g == g_true for g, _, _ in rows]].mean() >= 0.8
    # the nuisance parameters take the offset: s is the shift, B stays near 1
    s_error = [abs(f.frequency_scale / shift - 1) for _, shift, f in rows]
    assert np.max(s_error) < 0.03
    assert all(0.85 < f.reactive_scale < 1.15 for _, _, f in rows)
    # and the intervals are informative: g = 2 is excluded when the truth is 0 or 4
    for g, _, f in rows:
        if g in (0.0, 4.0):
            assert not f.interval_95[0] <= 2.0 <= f.interval_95[1]


@pytest.mark.slow
def test_g_coverage_calibration_long():
    resonance = zero_phase_frequency(TRULSSON_2012_2D, PHI, GAP, resolution=RESOLUTION)
    table = inverse_response(TRULSSON_2012_2D, PHI, GAP,
                             (0.99 * TONE_RATIOS[0] * 0.8 * resonance / 2,
                              1.01 * TONE_RATIOS[-1] * 1.2 * resonance / 0.5))
    rows = run_trials((resonance, table), (0.0, 1.0, 2.0, 4.0), 100, seed=2)
    assert 0.92 <= covered(rows, "interval_95").mean() <= 0.99
    # at g = 0 the bound lies inside the interval whenever the best fit sits on it (about
    # half the trials), so the one-sigma interval is checked where the truth is inside
    inside = [row for row in rows if row[0] > 0]
    assert 0.6 <= covered(inside, "interval_one_sigma").mean() <= 0.78
    # errors understated 2x: chi^2/dof ~ 4, the intervals widen by ~2 and still cover
    rows = run_trials((resonance, table), (0.0, 2.0), 100, seed=3, error_understatement=2.0)
    assert np.mean([f.goodness.inflated for _, _, f in rows]) > 0.95
    assert covered(rows, "interval_95").mean() >= 0.9


def test_underestimated_errors_inflate_the_interval(model):
    resonance, table = model
    rng = np.random.default_rng(4)
    data = synthetic_response(rng, resonance, 2.0, 1.15)
    honest = fit_g(table, *data)
    omega, amp, amp_err, phase, phase_err = data
    told = fit_g(table, omega, amp, amp_err / 3, phase, phase_err / 3)
    assert told.goodness.inflated and "inflated" in told.message
    assert told.goodness.chi2_per_dof == pytest.approx(9 * honest.goodness.chi2_per_dof,
                                                       rel=1e-3)
    width = told.interval_95[1] - told.interval_95[0]
    honest_width = honest.interval_95[1] - honest.interval_95[0]
    # same data, errors told 3x smaller: chi^2 is 9x everywhere, so the widths differ only by
    # the threshold, c q^2 (c = chi^2/dof if > 1, q the normal or Student-t quantile)
    expected = (told.goodness.quantile() * told.goodness.error_scale / 3
                / (honest.goodness.quantile() * honest.goodness.error_scale))
    assert width / honest_width == pytest.approx(expected, rel=0.05)


def test_fit_at_state_tabulates_the_model_itself():
    rng = np.random.default_rng(6)
    resonance = zero_phase_frequency(TRULSSON_2012_2D, PHI, GAP, resolution=RESOLUTION)
    data = synthetic_response(rng, resonance, 1.0, 0.88, noisy=False)
    fit = fit_g_at_state(TRULSSON_2012_2D, PHI, GAP, *data)
    assert fit.g == pytest.approx(1.0, abs=1e-3)


def test_bad_input_names_the_key(model):
    resonance, table = model
    omega = resonance * TONE_RATIOS
    ones = np.ones(omega.size)
    with pytest.raises(ModelInputError, match="response"):
        fit_g(table, omega * 10, ones, 0.05 * ones, 0 * ones, 0.05 * ones)
    with pytest.raises(ModelInputError, match="amplitude_stderr"):
        fit_g(table, omega, ones, 0 * ones, 0 * ones, 0.05 * ones)
    with pytest.raises(ModelInputError, match="phase: shape"):
        fit_g(table, omega, ones, 0.05 * ones, ones[:3], 0.05 * ones)
    with pytest.raises(ModelInputError, match="tones"):
        fit_g(table, omega[:2], ones[:2], 0.05 * ones[:2], 0 * ones[:2], 0.05 * ones[:2])
    with pytest.raises(ModelInputError, match="frequency_scale_bounds"):
        fit_g(table, omega, ones, 0.05 * ones, 0 * ones, 0.05 * ones, (1.1, 2.0))
