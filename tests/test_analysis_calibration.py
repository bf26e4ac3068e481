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
