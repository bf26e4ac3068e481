"""The analysis of a spontaneous Lees-Edwards run file (analysis/lees_edwards.py): every mode
from both quadratures, sin and cos(k_n z), with known answers (tests/synthetic_runs.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import synthetic_runs as syn

from granwaves.analysis.lees_edwards import is_lees_edwards
from granwaves.analysis.per_run import analyse_run
from granwaves.analysis.series import AnalysisError
from granwaves.analysis.summary import spontaneous_spectrum
from granwaves.config import RunConfig
from granwaves.contract.analysis_file import LEES_EDWARDS_ANALYSIS

WITHIN_STDERR = 4.0
BIAS = 0.005              # the estimator's bias on a velocity line (docs/analysis.md)
DENSITY_BIAS = 0.01       # the position line's broad low-frequency shoulder
CFG = RunConfig(cell="lees_edwards", phi=syn.LE_PHI, n_grains=200, gap_height=12.0, kn=1.0e4,
                transient_strain=5.0, record_strain=1500.0, n_modes=3)


@pytest.fixture(scope="module")
def run():
    return syn.lees_edwards_dataset(CFG, seed=2)


@pytest.fixture(scope="module")
def analysis(run):
    return analyse_run(run, "damped_oscillator", segment_periods=syn.SEGMENT_PERIODS)


def _close(value, err, truth, bias):
    return abs(value - truth) < WITHIN_STDERR * err + bias * truth


def test_each_mode_from_both_quadratures_gives_its_omega0_and_quality(analysis):
    for n, (w0, q) in enumerate(zip(syn.LE_OMEGA0, syn.LE_QUALITY, strict=True), start=1):
        for c in ("x", "z"):
            fit = analysis.sel(mode=n, component=c)
            assert str(fit["mode_status"].values) == "ok"
            for name, truth in (("omega0", w0), ("quality", q)):
                value, err = float(fit[f"mode_{name}"]), float(fit[f"mode_{name}_stderr"])
                assert _close(value, err, truth, BIAS), (n, c, name, value, err)
                assert 0 < err < 0.1 * truth


def test_the_density_modes_and_wavenumbers(analysis):
    for n, (w0, q) in enumerate(zip(syn.LE_OMEGA0, syn.LE_QUALITY, strict=True), start=1):
        s = analysis.sel(mode=n)
        assert str(s["density_status"].values) == "ok"
        for name, truth in (("omega0", w0), ("quality", q)):
            value, err = float(s[f"density_{name}"]), float(s[f"density_{name}_stderr"])
            assert _close(value, err, truth, DENSITY_BIAS), (n, name, value, err)
        assert float(s["mode_wavenumber"]) == pytest.approx(2 * math.pi * n / CFG.gap_height)


def test_the_pooled_psd_is_the_mean_of_the_quadratures(run, analysis):
    """Same Welch segments: the two-quadrature PSD is exactly the mean of each one's."""
    nperseg = int(analysis.attrs["setting_welch_nperseg"])
    sin = spontaneous_spectrum(run, "z", 1, nperseg=nperseg, require_peak_fits=False)
    cos = spontaneous_spectrum(run.assign(u_hat_z=run["u_hat_z_cos"]), "z", 1,
                               nperseg=nperseg, require_peak_fits=False)
    np.testing.assert_allclose(analysis["psd"].values,
                               (sin["psd"].values + cos["psd"].values) / 2, rtol=1e-12)


def test_both_quadratures_halve_the_variance_of_the_fits(run, analysis):
    """Two independent records of each mode: the errors fall by about sqrt(2) against the
    sin projection alone (the ratio averaged over modes and components)."""
    ratios = []
    for n in (1, 2, 3):
        for c in ("x", "z"):
            one = spontaneous_spectrum(run, c, n, segment_periods=syn.SEGMENT_PERIODS)
            ratios.append(float(analysis.sel(mode=n, component=c)["mode_omega0_stderr"])
                          / one.attrs["omega0_oscillator_stderr"])
    assert 0.4 < np.mean(ratios) < 0.9, ratios


def test_the_analysis_file_is_its_spec_and_names_its_cell(analysis):
    declared = set(LEES_EDWARDS_ANALYSIS.variable_entries())
    assert set(analysis.variables) == declared
    assert analysis.attrs["cell"] == "lees_edwards" and is_lees_edwards(analysis)
    assert analysis.attrs["signal"] == "u_hat_z, u_hat_z_cos"
    assert analysis.attrs["stationarity_passed"] == 1


def test_a_wall_cell_run_has_no_quadratures_or_density():
    cfg = RunConfig(n_grains=200, gap_height=12.0, kn=1.0e4, record_strain=600.0, n_modes=2)
    ds = syn.run_dataset(cfg, seed=1)
    assert not is_lees_edwards(ds)
    out = analyse_run(ds, "damped_oscillator", segment_periods=syn.SEGMENT_PERIODS)
    assert "density_omega0" not in out and "cell" not in out.attrs
    assert out.attrs["signal"] == "u_hat_z"


def test_an_unknown_cell_is_refused(run):
    bad = run.copy()
    bad.attrs["cell"] = "torus"
    with pytest.raises(AnalysisError, match="cell: 'torus'; allowed"):
        is_lees_edwards(bad)
