"""The within-run errors are calibrated on synthetic records built like the study's phi 0.78
runs (analysis.calibration; the full table: benchmarks/error_calibration.py and
docs/analysis.md, "Errors").

150 records: the observed scatter of an estimator is known to ~6 %, a 95 % coverage to
~2 %, a 68 % one to ~4 %. The bounds are ~4 of those: an error model off by a factor 0.7 or
1.4 (a 2-block error with 1 dof is off by more than that in a third of the runs) fails.
"""

import numpy as np
import pytest

from granwaves.analysis.calibration import calibrate
from granwaves.analysis.series import AnalysisError

# The estimators the study reports and compares (the ACF's omega* and the Gaussian peak are
# kept beside them: their rows are checked more loosely below).
REPORTED = ("omega_0 (oscillator fit)", "Q (oscillator fit)", "FWHM (oscillator fit)", "P",
            "mu", "phi_bulk")


@pytest.fixture(scope="module")
def rows():
    return {r.name: r for r in calibrate("phi 0.78", 150, np.random.default_rng(7))}


def test_reported_estimators_predict_their_scatter_and_cover(rows):
    forced = [n for n in rows if n.startswith(("|chi|", "phase"))]
    assert len(forced) == 6
    for name in (*REPORTED, *forced):
        r = rows[name]
        assert r.dof >= 7, name
        assert r.n_trials == 150, name
        assert 0.75 <= r.predicted_sd / r.observed_sd <= 1.35, (name, r)
        assert 0.88 <= r.coverage_95_mean <= 0.995, (name, r)
        assert 0.55 <= r.coverage_68_mean <= 0.82, (name, r)
        # the estimators' own bias is small against their error: the truth is covered too
        assert abs(r.bias * r.truth) < 0.5 * r.observed_sd, (name, r)
        assert 0.85 <= r.coverage_95 <= 0.995, (name, r)


def test_kept_estimators_are_not_overconfident(rows):
    """The Gaussian peak's jackknife errors cover (a few run away: their rms is no measure);
    the ACF maximum, undefined in half the records of 60 periods at Q 1.6, under-covers
    somewhat (95 %: 0.85 over 1000 records; docs/analysis.md, "Errors")."""
    for name in ("Gaussian centre", "FWHM (Gaussian)"):
        assert 0.85 <= rows[name].coverage_95_mean <= 0.995, rows[name]
    acf = rows["omega* (ACF first maximum)"]
    assert 0.6 <= acf.predicted_sd / acf.observed_sd <= 1.4, acf
    assert 0.75 <= acf.coverage_95_mean, acf


def test_bad_input_names_the_key():
    with pytest.raises(AnalysisError, match="condition"):
        calibrate("phi 0.5", 20, np.random.default_rng(0))
    with pytest.raises(AnalysisError, match="n_trials"):
        calibrate("phi 0.78", 3, np.random.default_rng(0))


def _replica_trials(error_scale, n_trials=400, n_rep=10, sigma=0.1, seed=3):
    """Mean coverage and ratio of replica_calibration over synthetic conditions: R replicas
    at bulk phi scattered by 0.001 around 0.78, omega_0 = 4.4 + 40 (phi - 0.78) + N(0,
    sigma), each reporting an error with 7 dof (sigma sqrt(chi^2_7 / 7)) times error_scale."""
    from granwaves.analysis.calibration import replica_calibration

    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(n_trials):
        phi = 0.78 + rng.normal(0, 0.001, n_rep)
        values = 4.4 + 40.0 * (phi - 0.78) + rng.normal(0, sigma, n_rep)
        errors = error_scale * sigma * np.sqrt(rng.chisquare(7, n_rep) / 7)
        rows.append(replica_calibration("omega_0", values, errors, 7, phi))
    return (np.mean([r.coverage_68 for r in rows]), np.mean([r.coverage_95 for r in rows]),
            np.median([r.ratio for r in rows]))


def test_replica_calibration_covers_at_its_rates_and_fails_wrong_errors():
    """Leave-one-out against the other replicas' line in phi: right errors cover at 68 and
    95 %; errors 0.6x too small or 1.6x too large are caught."""
    c68, c95, ratio = _replica_trials(1.0)
    assert abs(c68 - 0.68) < 0.04 and abs(c95 - 0.95) < 0.025 and abs(ratio - 1) < 0.12
    c68, c95, ratio = _replica_trials(0.6)
    assert c95 < 0.88 and ratio < 0.75
    c68, c95, ratio = _replica_trials(1.6)
    assert c68 > 0.8 and ratio > 1.35


def test_replica_calibration_needs_enough_replicas():
    from granwaves.analysis.calibration import replica_calibration

    with pytest.raises(AnalysisError, match="omega_0: 4 replicas"):
        replica_calibration("omega_0", [1, 2, 3, 4], [0.1] * 4, 7, [0.78] * 4)
