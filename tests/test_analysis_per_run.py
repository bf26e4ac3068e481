"""The one per-run analysis (analysis/per_run.py): Welch segment retries, the NaN fallback of
the peak fits and the omega* estimator's fallback order, on synthetic run files with known
answers (tests/synthetic_runs.py: a damped velocity oscillator of known omega0 and Q)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import synthetic_runs as syn

from granwaves.analysis.defaults import OMEGA_STAR_FALLBACK
from granwaves.analysis.per_run import analyse_run, choose_omega_star
from granwaves.analysis.series import AnalysisError
from granwaves.config import RunConfig

OMEGA_REL_TOL = 0.03      # each estimator against its exact target on 1500 strain units
OVERDAMPED_Q = 0.4        # the ACF's lobe after its first zero is then within its noise
CFG = RunConfig.from_dict({"n_grains": 200, "gap_height": 12.0, "record_strain": 1500.0})


@pytest.fixture(scope="module")
def run():
    return syn.run_dataset(CFG, seed=0)


@pytest.fixture(scope="module")
def overdamped():
    mp = pytest.MonkeyPatch()
    mp.setattr(syn, "QUALITY", OVERDAMPED_Q)
    try:
        return syn.run_dataset(CFG, seed=0)
    finally:
        mp.undo()


def test_spectrum_tries_segment_lengths_in_order(run):
    # 2-period segments resolve no peak (too few bins): refused, then the next length is used
    out = analyse_run(run, segment_periods=[2.0, syn.SEGMENT_PERIODS])
    assert "segment_periods=2:" in out.attrs["spectrum_refusals"]
    period_samples = 2 * np.pi / (syn.OMEGA0 / syn.SAMPLES_PER_STRAIN)
    assert out.attrs["setting_welch_nperseg"] == pytest.approx(
        syn.SEGMENT_PERIODS * period_samples, rel=0.1)
    assert out.attrs["omega_peak_gaussian"] == pytest.approx(
        syn.expected_omega_star("gaussian_peak"), rel=OMEGA_REL_TOL)


def test_spectrum_falls_back_to_nan_fits_when_every_length_is_refused(run):
    """Every listed segment length refused: the default length is used, the failed peak
    fits are NaN with their reasons, and omega* from the ACF is still measured."""
    out = analyse_run(run, estimator="autocorrelation", segment_periods=[2.0, 1.5])
    refusals = out.attrs["spectrum_refusals"]
    assert "segment_periods=2:" in refusals and "segment_periods=1.5:" in refusals
    default = analyse_run(run)   # the default length, which fits this synthetic peak
    assert default.attrs["spectrum_refusals"] == "none"
    assert out.attrs["setting_welch_nperseg"] == default.attrs["setting_welch_nperseg"]
    assert out.attrs["peak_fit_status"] == default.attrs["peak_fit_status"] == "ok"
    assert out.attrs["omega_star"] == out.attrs["omega_star_autocorrelation"]
    assert out.attrs["omega_star"] == pytest.approx(syn.expected_omega_star("autocorrelation"),
                                                    rel=OMEGA_REL_TOL)


@pytest.mark.parametrize("estimator", ["gaussian_peak", "autocorrelation",
                                       "damped_oscillator"])
def test_each_estimator_measures_its_own_target(run, estimator):
    out = analyse_run(run, estimator=estimator, segment_periods=syn.SEGMENT_PERIODS)
    assert out.attrs["omega_star_estimator"] == out.attrs["omega_star_requested"] == estimator
    assert out.attrs["omega_star"] == pytest.approx(syn.expected_omega_star(estimator),
                                                    rel=OMEGA_REL_TOL)
    assert 0 < out.attrs["omega_star_stderr"] < OMEGA_REL_TOL * out.attrs["omega_star"]


def test_undefined_estimator_gives_way_to_the_next_defined_one(overdamped):
    """An overdamped peak (Q = 0.4) has no ACF maximum: the autocorrelation's omega* is NaN
    and the next of OMEGA_STAR_FALLBACK stands in, named, with its own error bar."""
    out = analyse_run(overdamped, estimator="autocorrelation",
                      segment_periods=syn.SEGMENT_PERIODS)
    assert math.isnan(out.attrs["omega_star_autocorrelation"])
    stand_in = next(e for e in OMEGA_STAR_FALLBACK if e != "autocorrelation")
    assert out.attrs["omega_star_estimator"] == stand_in == "gaussian_peak"
    assert out.attrs["omega_star_requested"] == "autocorrelation"
    assert (out.attrs["omega_star"], out.attrs["omega_star_stderr"]) == (
        out.attrs["omega_peak_gaussian"], out.attrs["omega_peak_gaussian_stderr"])
    assert np.isfinite(out.attrs["omega_star"]) and out.attrs["omega_star_stderr"] > 0


def test_choose_omega_star_order_and_refusals():
    nan = math.nan
    attrs = {"omega_peak_gaussian": nan, "omega_peak_gaussian_stderr": nan,
             "omega_star_autocorrelation": nan, "omega_star_autocorrelation_stderr": nan,
             "omega0_oscillator": 7.0, "omega0_oscillator_stderr": 0.1}
    assert choose_omega_star(attrs, "gaussian_peak") == (7.0, 0.1, "damped_oscillator")
    attrs["omega0_oscillator"] = nan
    value, err, used = choose_omega_star(attrs, "gaussian_peak")
    assert math.isnan(value) and math.isnan(err) and used == "gaussian_peak"
    with pytest.raises(AnalysisError, match="omega_star estimator: 'acf'; allowed: one of"):
        choose_omega_star(attrs, "acf")


def test_forced_run_gets_the_lockin_and_no_omega_star():
    tone = {"direction": "z", "amplitude": 0.05, "angular_frequency": 6.0}
    forced = syn.run_dataset(RunConfig.from_dict({"n_grains": 200, "gap_height": 12.0,
                                                  "record_strain": 100.0, "forcing": [tone]}),
                             seed=3)
    out = analyse_run(forced, n_blocks_lockin=5)
    assert out.attrs["n_blocks"] == 5 and "omega_star" not in out.attrs
    np.testing.assert_allclose(out["chi_amplitude"].values[:, 0], syn.CHI, rtol=0.05)
