"""Rheology fits on synthetic data with known parameters (docs/analysis.md, "Validation").

The generating values are the paper's earlier 2D ones (used here only as a synthetic truth):
phi_c = 0.817, b = 0.33, delta_mu = 0.57, a = 0.36, and mu_c = 0.28 (not given by the paper).
"""

import numpy as np
import pytest

from granwaves.analysis.rheology import (
    NOT_IDENTIFIABLE,
    fit_friction,
    fit_omega_exponent,
    fit_pressure,
    friction_law,
    pressure_law,
)
from granwaves.analysis.series import AnalysisError

TRUTH = {"phi_c": 0.817, "b": 0.33, "mu_c": 0.28, "delta_mu": 0.57, "a": 0.36}
EXPONENT, PREFACTOR = -1.5, 2.0
WITHIN_STDERR = 3.0          # docs/analysis.md, "Validation": within three reported standard errors
P_NOISE, MU_NOISE, OMEGA_NOISE = 0.03, 0.005, 0.05   # relative, absolute, relative
N_SEEDS = 60
COVERAGE_2SIGMA_MIN = 0.85   # |fit - truth| < 2 stderr in >= this fraction of the seeds
WIDE_PHI = np.linspace(0.60, 0.80, 12)
NARROW_PHI = np.linspace(0.795, 0.800, 6)


def synthetic(phi, rng):
    t = TRUTH
    f = pressure_law(phi, t["phi_c"], t["b"]) * (1 + P_NOISE * rng.standard_normal(phi.size))
    mu = friction_law(phi, t["mu_c"], t["delta_mu"], t["a"], t["phi_c"], t["b"])
    mu = mu + MU_NOISE * rng.standard_normal(phi.size)
    omega = PREFACTOR * (t["phi_c"] - phi) ** EXPONENT
    omega = omega * (1 + OMEGA_NOISE * rng.standard_normal(phi.size))
    return f, mu, omega


def fit_all(phi, rng):
    f, mu, omega = synthetic(phi, rng)
    pf = fit_pressure(phi, f, sigma=P_NOISE * f)
    return pf, fit_friction(phi, mu, pf, sigma=MU_NOISE), fit_omega_exponent(
        phi, omega, OMEGA_NOISE * omega, pf)


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_recovers_generating_parameters(seed):
    pf, mf, ef = fit_all(WIDE_PHI, np.random.default_rng(seed))
    for fit in (pf, mf, ef):
        assert fit.all_identifiable, fit.message
    for fit in (pf, mf):
        for name in fit.names:
            assert abs(fit.values[name] - TRUTH[name]) < WITHIN_STDERR * fit.stderr[name], name
    assert abs(ef.values["exponent"] - EXPONENT) < WITHIN_STDERR * ef.stderr["exponent"]
    assert pf.residuals.shape == WIDE_PHI.shape and pf.covariance.shape == (2, 2)
    assert mf.covariance.shape == (3, 3) and pf.dof == 10


def test_standard_errors_are_honest():
    """Over many seeds, |fit - truth| < 2 stderr about 95 % of the time for every parameter
    (the mu fit includes the propagated uncertainty of phi_c and b)."""
    hits = {name: 0 for name in (*TRUTH, "exponent")}
    for seed in range(N_SEEDS):
        pf, mf, ef = fit_all(WIDE_PHI, np.random.default_rng(1000 + seed))
        for fit in (pf, mf):
            for name in fit.names:
                hits[name] += abs(fit.values[name] - TRUTH[name]) < 2 * fit.stderr[name]
        hits["exponent"] += abs(ef.values["exponent"] - EXPONENT) < 2 * ef.stderr["exponent"]
    for name, n in hits.items():
        assert n / N_SEEDS >= COVERAGE_2SIGMA_MIN, (name, n / N_SEEDS)


def test_not_identifiable_is_said():
    """phi in [0.795, 0.800]: (phi_c - phi) spans a factor 1.3, mu(phi) is nearly linear there,
    and mu_c, delta_mu, a cannot be told apart: no numbers, a message instead."""
    pf, mf, _ = fit_all(NARROW_PHI, np.random.default_rng(5))
    assert pf.all_identifiable
    assert not mf.all_identifiable
    assert mf.message.startswith(NOT_IDENTIFIABLE)
    for name in mf.names:
        if not mf.identifiable[name]:
            assert mf.values[name] is None and mf.stderr[name] is None
    with pytest.raises(AnalysisError, match=NOT_IDENTIFIABLE):
        mf.require("delta_mu")


def test_noise_free_data_is_fitted_exactly():
    phi = WIDE_PHI
    t = TRUTH
    f = pressure_law(phi, t["phi_c"], t["b"])
    pf = fit_pressure(phi, f)
    assert pf.values["phi_c"] == pytest.approx(t["phi_c"], rel=1e-8)
    assert pf.values["b"] == pytest.approx(t["b"], rel=1e-7)
    assert np.max(np.abs(pf.residuals / f)) < 1e-7


@pytest.mark.parametrize("n_phi, fitter, match", [
    (3, "pressure", r"phi: 3 volume fractions for a 2-parameter fit .* allowed: >= 4"),
    (4, "friction", r"phi: 4 volume fractions for a 3-parameter fit .* allowed: >= 5"),
    (3, "exponent", r"phi: 3 volume fractions for a 2-parameter fit .* allowed: >= 4"),
])
def test_too_few_volume_fractions(n_phi, fitter, match):
    rng = np.random.default_rng(0)
    pf, *_ = fit_all(WIDE_PHI, rng)
    phi = WIDE_PHI[-n_phi:]
    f, mu, omega = synthetic(phi, rng)
    call = {"pressure": lambda: fit_pressure(phi, f),
            "friction": lambda: fit_friction(phi, mu, pf),
            "exponent": lambda: fit_omega_exponent(phi, omega, 0.05 * omega, pf)}[fitter]
    with pytest.raises(AnalysisError, match=match):
        call()


def test_bad_input():
    phi = WIDE_PHI
    f = pressure_law(phi, 0.817, 0.33)
    bad = f.copy()
    bad[3] = np.nan
    with pytest.raises(AnalysisError, match=r"reduced_pressure: 1 non-finite"):
        fit_pressure(phi, bad)
    with pytest.raises(AnalysisError, match="does not grow with phi"):
        fit_pressure(phi, f[::-1])
    pf = fit_pressure(phi, f)
    with pytest.raises(AnalysisError, match="allowed: phi < phi_c"):
        fit_friction(np.append(phi[1:], 0.83), np.full(phi.size, 0.4), pf)
