"""Run-file measurements (summary.py) and `granwaves analyse` (per_run.py), on synthetic run
files with known answers (tests/synthetic_runs.py: a damped oscillator for u_hat_z, known
chi and alpha per tone for forced runs)."""

import json

import numpy as np
import pytest
import synthetic_runs as sr
import xarray as xr
import yaml

from granwaves.analysis.commands import format_summary
from granwaves.analysis.per_run import analyse_run, summarise
from granwaves.analysis.series import AnalysisError
from granwaves.analysis.summary import (
    forced_linearity,
    forced_response,
    spontaneous_spectrum,
    steady_state,
)
from granwaves.cli import main
from granwaves.config import RunConfig
from granwaves.io import write_netcdf

WITHIN_STDERR = 4.0
CHI_RTOL = 0.05          # forced runs carry 1e-4 noise on a 2e-4 to 2e-3 signal
PHASE_ATOL = 0.05
OMEGA0_RTOL = 0.05       # the synthetic oscillator is integrated with dt/10 Euler-Cromer
BASE = {"n_grains": 200, "gap_height": 12.0, "kn": 1.0e4, "phi": 0.78}
TONES = [{"direction": "z", "amplitude": 0.05, "angular_frequency": 6.0},
         {"direction": "z", "amplitude": 0.04, "angular_frequency": 9.7}]


@pytest.fixture(scope="module")
def spontaneous_run():
    return sr.run_dataset(RunConfig.from_dict({**BASE, "record_strain": 600.0}), seed=1)


@pytest.fixture(scope="module")
def forced_run():
    return sr.run_dataset(RunConfig.from_dict({**BASE, "record_strain": 100.0,
                                               "forcing": TONES}), seed=3)


def test_forced_response_recovers_chi_and_phase(forced_run):
    fr = forced_response(forced_run)
    assert fr.sizes == {"component": 2, "tone": 2}
    for i, c in enumerate(("x", "z")):
        sel = fr.sel(component=c)
        assert np.all(np.abs(sel.chi_amplitude - sr.CHI[i]) < WITHIN_STDERR
                      * sel.chi_amplitude_stderr)
        assert np.all(np.abs(sel.phase - sr.ALPHA[i]) < WITHIN_STDERR * sel.phase_stderr)
        np.testing.assert_allclose(sel.chi_amplitude, sr.CHI[i], rtol=CHI_RTOL)
        np.testing.assert_allclose(sel.phase, sr.ALPHA[i], atol=PHASE_ATOL)
        assert np.all(sel.chi_amplitude_ci_low < sel.chi_amplitude)
    force = forced_run.attrs["number_density"] * np.array([t["amplitude"] for t in TONES])
    np.testing.assert_allclose(fr.forcing_density, force)


def test_spontaneous_spectrum_names_its_estimators(spontaneous_run, tmp_path):
    spec = spontaneous_spectrum(spontaneous_run, segment_periods=sr.SEGMENT_PERIODS)
    a = spec.attrs
    assert a["omega_star_autocorrelation_estimator"] == "autocorrelation_first_maximum"
    assert a["omega_peak_gaussian_estimator"] == "gaussian_peak"
    assert a["omega0_oscillator_estimator"] == "damped_oscillator_fit"
    assert a["omega0_oscillator"] == pytest.approx(sr.OMEGA0, rel=OMEGA0_RTOL)
    assert a["omega0_oscillator_ci_low"] < a["omega0_oscillator"] < a["omega0_oscillator_ci_high"]
    assert a["setting_welch_window"] == "hann"
    np.testing.assert_allclose(spec.strain_lag, spec.lag * a["shear_rate_nominal"])
    # the psd integrates to the variance of the signal (one-sided, per rad/time)
    var = spontaneous_run.u_hat_z.sel(mode=1).values.var()
    assert np.trapezoid(spec.psd, spec.omega) == pytest.approx(var, rel=0.05)
    write_netcdf(spec, tmp_path / "spectrum.nc")
    with xr.open_dataset(tmp_path / "spectrum.nc") as back:
        assert back.attrs["omega0_oscillator"] == a["omega0_oscillator"]


def test_steady_state(spontaneous_run):
    """P and mu recover the synthetic law; P's block error is the error of a mean of white
    noise: 5 % of P over the square root of the number of samples (8 blocks: the estimate
    itself scatters by ~27 %, hence the factor 2.5)."""
    s = steady_state(spontaneous_run)
    p = sr.pressure_of(BASE["phi"])
    assert abs(s["pressure"].value - p) < 4 * s["pressure"].stderr
    assert s["mu"].value == pytest.approx(sr.mu_of(BASE["phi"]), rel=0.01)
    white = 0.05 * p / np.sqrt(spontaneous_run.sizes["time"])
    assert white / 2.5 < s["pressure"].stderr < 2.5 * white
    assert s["pressure"].estimator == "record_mean" and s["pressure"].n_blocks == 8


def test_summary_is_json_and_printable(spontaneous_run, forced_run):
    for ds in (spontaneous_run, forced_run):
        summary = summarise(analyse_run(ds, segment_periods=sr.SEGMENT_PERIODS))
        json.dumps(summary)
        text = format_summary(summary)
        assert "P (wall mean)" in text
    assert "omega_star_autocorrelation" in format_summary(summarise(analyse_run(
        spontaneous_run, segment_periods=sr.SEGMENT_PERIODS)))
    assert "u_hat_z: |chi|" in format_summary(summarise(analyse_run(forced_run)))


def test_cli_analyse(forced_run, tmp_path, capsys):
    path = tmp_path / "run.nc"
    write_netcdf(forced_run, path)
    assert main(["analyse", str(path)]) == 0
    assert "lock-in (8 blocks)" in capsys.readouterr().out
    assert main(["analyse", str(path), "--json", "--lockin-blocks", "4"]) == 0
    assert json.loads(capsys.readouterr().out)["lockin"]["n_blocks"] == 4
    assert main(["analyse", str(tmp_path / "missing.nc")]) == 2
    assert "missing.nc" in capsys.readouterr().err
    assert main(["analyse", str(path), "--lockin-blocks", "1"]) == 2  # refused, one line
    err = capsys.readouterr().err.strip()
    assert err.startswith("granwaves analyse: ") and "\n" not in err


def test_cli_analyse_gives_omega_over_the_bulk_shear_rate(spontaneous_run, tmp_path, capsys):
    """omega* over the bulk shear rate, labelled, as the datasets give it: a run whose bulk
    rate is 0.8 of the nominal one shows omega*/gamma_dot_bulk = target / 0.8; the analysis
    file written with -o holds the same omega* and the options it was made with (the
    workflow's analyse job is this command)."""
    run = spontaneous_run.copy()
    run.attrs["shear_rate_bulk"] = 0.8 * run.attrs["shear_rate_nominal"]
    path, out = tmp_path / "run.nc", tmp_path / "analysis.nc"
    write_netcdf(run, path)
    options = ["--estimator", "damped_oscillator", "--segment-periods", str(sr.SEGMENT_PERIODS)]
    assert main(["analyse", str(path), *options, "-o", str(out), "--json"]) == 0
    spectrum = json.loads(capsys.readouterr().out)["spectrum"]
    assert spectrum["omega_star_estimator"] == "damped_oscillator"
    assert spectrum["omega_star_over_shear_rate_bulk"] == pytest.approx(
        sr.expected_omega_star("damped_oscillator") / 0.8, rel=OMEGA0_RTOL)
    with xr.open_dataset(out) as analysis:
        assert analysis.attrs["omega_star"] == spectrum["omega_star"]
        assert analysis.attrs["history"].startswith(
            f"granwaves analyse {path} --estimator damped_oscillator --blocks 8 ")
    assert main(["analyse", str(path), *options]) == 0
    text = capsys.readouterr().out
    assert "divided by the bulk shear rate (measured) 0.8," in text
    assert ("omega* by damped_oscillator: omega*/gamma_dot_bulk "
            f"{spectrum['omega_star_over_shear_rate_bulk']:.4g} +- ") in text
    omega0 = spectrum["omega0_oscillator"]
    assert f"(/gamma_dot_bulk {omega0 / 0.8:.4g})" in text
    assert "(/gamma_dot_bulk" not in next(line for line in text.splitlines()
                                          if line.lstrip().startswith("quality_oscillator"))


def test_cli_analyse_takes_the_options_of_a_study_config(spontaneous_run, tmp_path, capsys):
    """--config: the config's analysis section sets the options the command line leaves
    unset; the printout names the options used and where they came from."""
    path, config = tmp_path / "run.nc", tmp_path / "study.yaml"
    write_netcdf(spontaneous_run, path)
    config.write_text(yaml.safe_dump({"studies": {}, "analysis": {
        "omega_star_estimator": "damped_oscillator", "spectrum_blocks": 3,
        "segment_periods": [1.0, sr.SEGMENT_PERIODS]}}))
    by_hand = ["--estimator", "damped_oscillator", "--blocks", "3", "--segment-periods", "1.0",
               str(sr.SEGMENT_PERIODS)]
    assert main(["analyse", str(path), *by_hand, "--json"]) == 0
    expected = json.loads(capsys.readouterr().out)
    assert main(["analyse", str(path), "--config", str(config), "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == expected
    assert expected["spectrum"]["omega0_oscillator_n_blocks"] == 3
    assert main(["analyse", str(path), "--config", str(config), "--blocks", "2"]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first.startswith("options           --estimator damped_oscillator --blocks 2 ")
    assert f"then {config}'s analysis" in first
    assert main(["analyse", str(path)]) == 0
    assert "a study's: --config its config" in capsys.readouterr().out


def test_bad_run_files(spontaneous_run, forced_run):
    with pytest.raises(AnalysisError, match="no tones"):
        forced_response(spontaneous_run)
    no_density = forced_run.copy()
    no_density.attrs = {k: v for k, v in forced_run.attrs.items() if k != "number_density"}
    with pytest.raises(AnalysisError, match="attribute 'number_density' is missing"):
        forced_response(no_density)
    with pytest.raises(AnalysisError, match=r"mode: 7 not in u_hat_z; allowed: \[1, 2, 3\]"):
        spontaneous_spectrum(spontaneous_run, mode=7)
    with pytest.raises(AnalysisError, match="component: 'y'"):
        spontaneous_spectrum(spontaneous_run, component="y")
    broken = forced_run.copy(deep=True)
    broken["u_hat_x"][0, 5] = np.nan
    with pytest.raises(AnalysisError, match="u_hat_x: 1 non-finite"):
        forced_response(broken)


def test_forced_linearity_across_runs():
    """Synthetic runs respond linearly (chi fixed): linear; a response that saturates (chi
    scaled down 30 % at the larger force) is flagged."""
    runs = [forced_response(sr.run_dataset(RunConfig.from_dict(
        {**BASE, "record_strain": 100.0, "forcing": [{**TONES[0], "amplitude": amp}]}),
        seed=10 + i)) for i, amp in enumerate((0.03, 0.06))]
    assert forced_linearity(runs, "z")["linear"]
    saturated = runs[1].copy()
    for name in ("amplitude_real", "amplitude_imag"):
        saturated[name] = saturated[name] * 0.7
    out = forced_linearity([runs[0], saturated], "z")
    assert not out["linear"] and out["forcing_density"][1] > out["forcing_density"][0]
    other = forced_response(sr.run_dataset(RunConfig.from_dict(
        {**BASE, "record_strain": 100.0, "forcing": [{**TONES[1]}]}), seed=3))
    with pytest.raises(AnalysisError, match="angular_frequency: .* differ"):
        forced_linearity([runs[0], other])
