"""Weighted least squares with a goodness-of-fit check, on synthetic data with known answers.

A straight line and a power law (the shape of the omega* exponent fit) with Gaussian noise:
with the errors the fit is told, chi^2/dof ~ 1 and nothing is inflated; with errors
understated 3x, chi^2/dof ~ 9, the errors grow by sqrt(chi^2/dof) and the 95 % interval
covers the truth at the nominal rate again (it would cover ~40 % uninflated).
"""

import math

import numpy as np
import pytest

from granwaves.analysis.series import AnalysisError
from granwaves.analysis.weighted_fit import goodness_of_fit, weighted_least_squares

N_TRIALS = 400
# 95 % intervals over 400 trials: binomial standard deviation 1.1 %, so 92-98 % is ~3 sigma.
COVERAGE_RANGE = (0.92, 0.98)


def line(x, a, b):
    return a + b * x


def power_law(x, prefactor, exponent):
    return prefactor * x**exponent


def trials(model, truth, x, sigma_true, sigma_told, seed):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(N_TRIALS):
        exact = model(x, *truth)
        y = exact + sigma_true * rng.standard_normal(x.size)
        out.append(weighted_least_squares(model, x, y, sigma_told, p0=np.array(truth) * 1.1,
                                          names=("first", "second")))
    return out


def coverage(fits, truth, name, index):
    inside = [lo <= truth[index] <= hi for lo, hi in (f.interval(name) for f in fits)]
    return float(np.mean(inside))


@pytest.mark.parametrize("model, truth", [(line, (1.0, 2.0)), (power_law, (3.0, -1.5))])
def test_correct_errors_give_chi2_per_dof_near_one_and_no_inflation(model, truth):
    x = np.linspace(0.02, 0.08, 8) if model is power_law else np.linspace(0, 1, 8)
    sigma = 0.05 * model(x, *truth) if model is power_law else np.full(x.size, 0.1)
    fits = trials(model, truth, x, sigma, sigma, seed=1)
    per_dof = np.array([f.goodness.chi2_per_dof for f in fits])
    assert 0.9 < per_dof.mean() < 1.1  # E = 1, sd of the mean sqrt(2/6)/20 = 0.03
    for f in fits:
        assert f.goodness.inflated == (f.goodness.chi2_per_dof > 1)
        expected = f.goodness.error_scale**2 * f.covariance_given
        np.testing.assert_allclose(f.covariance, expected)
        if not f.goodness.inflated:
            np.testing.assert_array_equal(f.covariance, f.covariance_given)
    # no deflation below 1, modest widening above: coverage at or a little over nominal
    cover = coverage(fits, truth, "second", 1)
    assert COVERAGE_RANGE[0] <= cover <= 0.99, cover


@pytest.mark.parametrize("model, truth", [(line, (1.0, 2.0)), (power_law, (3.0, -1.5))])
def test_understated_errors_are_inflated_and_then_cover_at_the_nominal_rate(model, truth):
    x = np.linspace(0.02, 0.08, 8) if model is power_law else np.linspace(0, 1, 8)
    sigma = 0.05 * model(x, *truth) if model is power_law else np.full(x.size, 0.1)
    fits = trials(model, truth, x, 3 * sigma, sigma, seed=2)
    per_dof = np.array([f.goodness.chi2_per_dof for f in fits])
    assert 8 < per_dof.mean() < 10  # (3 sigma / sigma)^2 = 9
    assert np.mean([f.goodness.inflated for f in fits]) > 0.98
    for f in fits:
        ratio = f.stderr / np.sqrt(np.diag(f.covariance_given))
        np.testing.assert_allclose(ratio, f.goodness.error_scale)
        assert f.goodness.interval_dof == f.goodness.dof == 6
    cover = coverage(fits, truth, "second", 1)
    assert COVERAGE_RANGE[0] <= cover <= COVERAGE_RANGE[1], cover
    # the same intervals without the inflation cover far too rarely
    raw = [abs(f.values[1] - truth[1]) <= 1.96 * math.sqrt(f.covariance_given[1, 1])
           for f in fits]
    assert np.mean(raw) < 0.6


def test_goodness_of_fit_decisions():
    g = goodness_of_fit(12.0, 4)
    assert g.inflated and g.error_scale == pytest.approx(math.sqrt(3.0))
    assert g.quantile() == pytest.approx(2.7764451, rel=1e-6)  # t_{0.975, 4}
    assert "inflated" in g.message
    ok = goodness_of_fit(2.0, 4, sigma_dof=9)
    assert not ok.inflated and ok.error_scale == 1.0
    assert ok.quantile() == pytest.approx(2.2621572, rel=1e-6)  # t_{0.975, 9}
    assert goodness_of_fit(2.0, 4).quantile() == pytest.approx(1.959964, rel=1e-6)
    none = goodness_of_fit(0.0, 0)
    assert not none.inflated and math.isnan(none.chi2_per_dof)
    assert "not tested" in none.message


def test_bad_input_names_the_key():
    x = np.linspace(0, 1, 5)
    with pytest.raises(AnalysisError, match="sigma"):
        weighted_least_squares(line, x, x, np.zeros(5), (0.0, 1.0))
    with pytest.raises(AnalysisError, match="2 points for 2 parameters"):
        weighted_least_squares(line, x[:2], x[:2], 0.1, (0.0, 1.0))
    with pytest.raises(AnalysisError, match="rank"):
        weighted_least_squares(lambda x, a, b: (a + b) * x, x, x, 0.1, (0.0, 1.0))
    with pytest.raises(AnalysisError, match="dof"):
        goodness_of_fit(1.0, -1)
