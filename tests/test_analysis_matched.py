"""Comparisons at a matched state (analysis.matched) and the fits they lean on, on synthetic
runs with a known slope, offset and ratio."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from granwaves.analysis.lockin import amplitude_at
from granwaves.analysis.matched import (
    Runs,
    log_slope,
    matched_ratio,
    matched_value,
    t_p_value,
    welch_dof,
)
from granwaves.analysis.rheology import fit_omega_exponent_free
from granwaves.analysis.series import AnalysisError

#: The reference's local slope d ln omega_0 / d phi near phi 0.78 (~4 % per 0.001).
SLOPE = 40.0
TRIALS = 2000


def _scan(rng, slope=SLOPE, sd=0.03, phis=(0.77, 0.78, 0.79), per=3, jitter=0.0005):
    """Runs of three neighbouring conditions: ln y = ln 4.4 + slope (phi - 0.78) + noise."""
    x = np.repeat(phis, per) + rng.normal(0, jitter, len(phis) * per)
    y = 4.4 * np.exp(slope * (x - 0.78) + rng.normal(0, sd, x.size))
    return x, y


def test_log_slope_finds_the_slope_and_its_interval_covers():
    rng = np.random.default_rng(1)
    hits, slopes = 0, []
    for _ in range(TRIALS):
        x, y = _scan(rng)
        s = log_slope(x, y)
        assert s.dof == x.size - 2 and s.n_points == x.size
        slopes.append(s.slope)
        hits += abs(s.slope - SLOPE) <= stats.t.ppf(0.975, s.dof) * s.stderr
    assert np.mean(slopes) == pytest.approx(SLOPE, rel=0.02)
    assert 0.93 <= hits / TRIALS <= 0.97


def test_log_slope_refuses_what_has_no_line():
    with pytest.raises(AnalysisError, match="at least 2 distinct"):
        log_slope([0.78, 0.78, 0.78], [1.0, 1.1, 1.2])
    with pytest.raises(AnalysisError, match=">= 3 runs"):
        log_slope([0.77, 0.78], [1.0, 1.1])
    with pytest.raises(AnalysisError, match="> 0"):
        log_slope([0.77, 0.78, 0.79], [1.0, -1.1, 1.2])


def _condition(rng, ratio, phi_offset, n=3, sd=0.03, err=0.03):
    """A condition of n replicas at phi 0.78 + phi_offset whose y at phi 0.78 is ratio x the
    reference's, each with a within-run relative error `err` (7 dof) and a scatter sd."""
    x = 0.78 + phi_offset + rng.normal(0, 0.0003, n)
    y = ratio * 4.4 * np.exp(SLOPE * (x - 0.78) + rng.normal(0, sd, n))
    return Runs(x, y, err * y * np.sqrt(rng.chisquare(7, n) / 7), np.full(n, 7.0))


def test_matched_ratio_removes_the_phi_offset_and_its_p_value_is_uniform():
    """No effect, but the variant's runs sit 0.002 above the reference's in phi_bulk: as
    measured it reads +8 %, matched it is 1 within its error, and p < 0.05 in at most ~5 %
    of the ensembles (the correction's error, from the slope, included; the pooling's
    Hartung-Knapp floor makes it a little conservative: 2-3 %)."""
    rng = np.random.default_rng(2)
    ratios, raws, low_p, hits = [], [], 0, 0
    for _ in range(TRIALS):
        slope = log_slope(*_scan(rng))
        ref = _condition(rng, 1.0, 0.0)
        variant = _condition(rng, 1.0, 0.002)
        m = matched_ratio(variant, ref, slope, 0.78)
        ratios.append(m.ratio)
        raws.append(m.raw_ratio)
        low_p += m.p_value < 0.05
        hits += abs(math.log(m.ratio)) <= stats.t.ppf(0.975, m.dof) * m.log_stderr
        assert m.correction == pytest.approx(-slope.slope * m.dx)
        assert math.log(m.ratio) - math.log(m.raw_ratio) == pytest.approx(m.correction)
    assert np.median(raws) == pytest.approx(math.exp(SLOPE * 0.002), rel=0.01)
    assert np.median(ratios) == pytest.approx(1.0, abs=0.005)
    assert 0.015 <= low_p / TRIALS <= 0.065
    assert 0.935 <= hits / TRIALS <= 0.985


def test_matched_ratio_finds_a_real_effect_at_matched_phi():
    """A variant 13 % below the reference at the same phi, measured 0.001 above it: the
    matched ratio is 0.87 and significant with six replicas each."""
    rng = np.random.default_rng(3)
    slope = log_slope(*_scan(rng, per=6))
    m = matched_ratio(_condition(rng, 0.87, 0.001, n=6), _condition(rng, 1.0, 0.0, n=6),
                      slope, 0.78)
    assert m.ratio == pytest.approx(0.87, rel=0.04)
    assert m.raw_ratio > m.ratio
    assert m.p_value < 0.01


def test_matched_value_of_one_condition_is_its_runs_moved_along_the_slope():
    runs = Runs(np.array([0.779, 0.781]), np.array([4.0, 4.0 * math.exp(SLOPE * 0.002)]),
                np.array([0.1, 0.1]), np.array([7.0, 7.0]))
    slope = log_slope(*_scan(np.random.default_rng(4), sd=1e-6))
    est = matched_value(runs, slope, 0.78)
    assert math.exp(est.value) == pytest.approx(4.0 * math.exp(SLOPE * 0.001), rel=1e-4)
    assert est.max_weight == pytest.approx(0.5)


def test_welch_dof_and_t_p_value():
    assert welch_dof([1.0, 1.0], [4.0, 4.0]) == pytest.approx(8.0)
    assert welch_dof([1.0, 0.0], [3.0, 1.0]) == pytest.approx(3.0)
    assert math.isinf(welch_dof([1.0, 2.0], [math.inf, math.inf]))
    assert t_p_value(0.0, 3.0) == pytest.approx(1.0)
    assert t_p_value(1.96, math.inf) == pytest.approx(0.05, abs=1e-3)
    assert t_p_value(3.182, 3.0) == pytest.approx(0.05, abs=1e-3)


def _velocity_response(omega, omega0, quality):
    """|u / F| of a driven damped oscillator (unit mass): largest, 1 / gamma, at omega0."""
    gamma = omega0 / quality
    return omega / np.sqrt((omega0**2 - omega**2) ** 2 + (gamma * omega) ** 2)


def test_amplitude_at_the_phase_zero_is_the_driven_oscillators_peak():
    """The study's tones around omega_0 = 4.4 (Q 1.5): the parabola through the four tones
    around the peak reads 1/gamma to 1 %, and its error covers the noise's scatter."""
    omega0, quality = 4.4, 1.5
    ratios = np.array([0.4, 0.55, 0.7, 0.84, 0.97, 1.09, 1.21, 1.35, 1.61, 1.83, 2.07, 2.35])
    omega = omega0 * ratios
    exact = amplitude_at(omega, _velocity_response(omega, omega0, quality),
                         np.full(omega.size, 0.01), omega0)
    assert exact["status"] == "ok" and exact["n_points"] == 4
    assert exact["amplitude"] == pytest.approx(quality / omega0, rel=0.01)
    rng = np.random.default_rng(5)
    truth = exact["amplitude"]
    z = []
    for _ in range(500):
        amp = _velocity_response(omega, omega0, quality)
        err = 0.04 * amp
        got = amplitude_at(omega, amp + rng.normal(0, err), err, omega0)
        z.append((got["amplitude"] - truth) / got["stderr"])
    assert np.std(z) == pytest.approx(1.0, abs=0.15)


def test_amplitude_at_says_when_it_cannot_interpolate():
    omega = np.array([1.0, 2.0, 3.0])
    out = amplitude_at(omega, np.ones(3), np.ones(3), 5.0)
    assert math.isnan(out["amplitude"]) and "outside" in out["status"]
    with pytest.raises(AnalysisError, match="amplitude_stderr"):
        amplitude_at(omega, np.ones(3), np.zeros(3), 2.0)


def test_power_law_with_phi_c_free_recovers_exponent_and_phi_c():
    rng = np.random.default_rng(6)
    phi = np.repeat([0.74, 0.76, 0.77, 0.78, 0.79, 0.80], 3) + rng.normal(0, 3e-4, 18)
    omega = 0.01 * (0.817 - phi) ** -1.5
    err = 0.02 * omega
    fit = fit_omega_exponent_free(phi, omega * np.exp(rng.normal(0, 0.02, phi.size)), err)
    assert fit.values["exponent"] == pytest.approx(-1.5, abs=3 * fit.stderr["exponent"])
    assert fit.values["phi_c"] == pytest.approx(0.817, abs=3 * fit.stderr["phi_c"])
    assert fit.dof == phi.size - 3
