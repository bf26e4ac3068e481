"""The paper's omega* (first maximum of the autocorrelation) against omega_0, by Q.

Three independent checks of acf_max_over_omega0: a numerical root search on the analytic
autocorrelation (no closed form), the package's estimator on that analytic C, and the
estimator on synthetic damped-oscillator records, whose mean must match the curve within its
sampling error.
"""

import numpy as np
import pytest
from scipy import optimize

from granwaves.analysis.estimator_bias import acf_max_over_omega0, measure_acf_max_over_omega0
from granwaves.analysis.series import AnalysisError
from granwaves.analysis.spectra import analyse_spontaneous, first_maximum_after_zero
from granwaves.analysis.synthetic import damped_oscillator_noise

STUDY_Q = (0.8, 1.0, 1.25, 1.5, 2.0, 3.0, 4.0)
# the estimator's cubic refinement over the top of the lobe: up to 3e-4 on the analytic C for
# Q from 0.8 to 10 at 32 or 78 samples per period (the ACF bias itself is several per cent)
REFINEMENT_TOL = 5e-4


def analytic_acf(lag, quality, line_shape):
    a = 0.5 / quality
    wd = np.sqrt(1 - a**2)
    sign = -1.0 if line_shape == "velocity" else 1.0
    return np.exp(-a * lag) * (np.cos(wd * lag) + sign * a / wd * np.sin(wd * lag))


def numerical_ratio(quality, line_shape):
    """2 pi / tau_1 from brentq on C (first zero) and C' (the extrema after it), omega_0 = 1."""
    def c(t):
        return analytic_acf(t, quality, line_shape)

    def dc(t):
        return (c(t + 1e-6) - c(t - 1e-6)) / 2e-6

    grid = np.linspace(1e-3, 20, 20001)
    zero = grid[np.flatnonzero(c(grid) < 0)[0]]
    after = grid[grid > zero]
    # first sign change of C' from + to - after the zero: the first maximum
    rising = np.flatnonzero((dc(after[:-1]) > 0) & (dc(after[1:]) <= 0))[0]
    tau = optimize.brentq(dc, after[rising], after[rising + 1], xtol=1e-13)
    return 2 * np.pi / tau


@pytest.mark.parametrize("line_shape", ["velocity", "position"])
def test_closed_form_matches_a_numerical_search_on_the_analytic_acf(line_shape):
    for q in STUDY_Q:
        assert acf_max_over_omega0(q, line_shape) == pytest.approx(
            numerical_ratio(q, line_shape), rel=1e-7)


def test_shape_of_the_curve():
    q = np.array(STUDY_Q)
    ratio = acf_max_over_omega0(q)
    assert ratio.shape == q.shape
    # several per cent above omega_0 for Q between 1 and 2; below 1 only under Q ~ 0.815
    assert np.all(ratio[(q >= 1) & (q <= 2)] > 1.035)
    assert acf_max_over_omega0(0.8) < 1 < acf_max_over_omega0(0.82)
    assert acf_max_over_omega0(200.0) - 1 == pytest.approx(1 / (2 * np.pi * 200), rel=0.01)
    np.testing.assert_allclose(acf_max_over_omega0(q, "position"), np.sqrt(1 - 0.25 / q**2))


def test_the_estimator_on_the_analytic_acf_returns_the_curve():
    dt = 2 * np.pi / 32
    lag = np.arange(2000) * dt
    for q in STUDY_Q:
        tau = first_maximum_after_zero(analytic_acf(lag, q, "velocity"), dt)
        assert 2 * np.pi / tau == pytest.approx(acf_max_over_omega0(q), abs=REFINEMENT_TOL)


@pytest.mark.parametrize("quality", [1.0, 1.5, 2.0, 3.0, 4.0])
def test_measured_bias_on_synthetic_records_matches_the_curve(quality):
    """4000-period records: the estimator's own finite-record bias is below its sampling
    error there for Q >= 1 (docs/analysis-estimators.md; at Q = 0.8 it needs longer, slow)."""
    m = measure_acf_max_over_omega0(quality, 4000, 24, np.random.default_rng(int(quality * 10)))
    assert m.n_failed == 0
    assert abs(m.mean - acf_max_over_omega0(quality)) <= 3 * m.stderr + REFINEMENT_TOL, m
    # the test can fail: omega_0 itself (ratio 1) is many standard errors away
    assert abs(m.mean - 1.0) > 5 * m.stderr


@pytest.mark.slow
def test_measured_bias_at_q_08_on_long_records():
    m = measure_acf_max_over_omega0(0.8, 40000, 60, np.random.default_rng(8))
    assert abs(m.mean - acf_max_over_omega0(0.8)) <= 3 * m.stderr + REFINEMENT_TOL, m


def test_measurement_goes_through_the_estimator_of_analyse_spontaneous():
    n_periods, spp, q = 1000, 32, 2.0
    measured = measure_acf_max_over_omega0(q, n_periods, 2, np.random.default_rng(5))
    signals = damped_oscillator_noise(np.random.default_rng(5), n_periods * spp,
                                      2 * np.pi / spp, 1.0, q, shape=(2,))
    time = np.arange(signals.shape[1]) * 2 * np.pi / spp
    values = [analyse_spontaneous(time, s).omega_star.value for s in signals]
    assert measured.mean == pytest.approx(np.mean(values), rel=1e-12)


def test_bad_quality_is_refused():
    with pytest.raises(AnalysisError, match="quality"):
        acf_max_over_omega0(0.5)
    with pytest.raises(AnalysisError, match="line_shape"):
        acf_max_over_omega0(2.0, "acceleration")
    with pytest.raises(AnalysisError, match="n_records"):
        measure_acf_max_over_omega0(2.0, 100, 1, np.random.default_rng(0))
