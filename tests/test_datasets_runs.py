"""Reduce steps on synthetic run files with known answers (tests/synthetic_runs.py)."""

from __future__ import annotations

import numpy as np
import pytest
import synthetic_runs as syn

OMEGA_REL_TOL = 0.05      # Gaussian centre of a Q = 2.5 velocity peak vs omega0
CHI_REL_TOL = 0.01        # lock-in on a clean tone
PHASE_ABS_TOL = 0.01      # rad
PRESSURE_FIT_REL_TOL = 0.01
MU_C_ABS_TOL = 0.01
LINEAR_P_MIN = 0.01       # linearity_check's significance


@pytest.fixture(scope="module")
def ds():
    return syn.cached_datasets()[0]


def test_omega_star_recovered(ds):
    sp = ds["spontaneous"]
    rate = sp["shear_rate_bulk"].values
    np.testing.assert_allclose(sp["omega_star"].values * rate, syn.OMEGA0,
                               rtol=OMEGA_REL_TOL)
    assert np.all(sp["omega_star_stderr"].values > 0)


@pytest.mark.parametrize("comp, index", [("x", 0), ("z", 1)])
def test_forced_response_recovered(ds, comp, index):
    fo = ds["forced"]
    np.testing.assert_allclose(fo[f"chi_amplitude_{comp}"].values, syn.CHI[index],
                               rtol=CHI_REL_TOL)
    np.testing.assert_allclose(fo[f"phase_{comp}"].values, syn.ALPHA[index],
                               atol=PHASE_ABS_TOL)
    # paper units: |chi| sqrt(rho P) / d
    np.testing.assert_allclose(fo[f"response_{comp}"].values,
                               fo[f"chi_amplitude_{comp}"].values * np.sqrt(fo["pressure"]))


def test_forced_tones_follow_reference_omega_star(ds):
    fo, sp = ds["forced"], ds["spontaneous"]
    ref = {r: float(w) for r, w in zip(sp["run"].values, sp["omega_star"].values,
                                       strict=True)}
    for point in range(fo.sizes["point"]):
        phi = fo["param_phi"].values[point]
        omega_star = ref[f"phi~{phi:g}"]
        assert fo["omega_over_shear_rate"].values[point] == pytest.approx(
            fo["omega_ratio"].values[point] * omega_star, rel=1e-9)
    expected = [0.1 if "forcing_amplitude~0.1" in r else 0.05 for r in fo["run"].values]
    np.testing.assert_allclose(fo["forcing_in_P_per_d"].values, expected, rtol=0.01)


def test_linearity_tested_per_tone_across_amplitudes(ds):
    fo = ds["forced"]
    # tones 0.6, 1.3 and 1.0 of omega* at phi 0.78, each at F = 0.05 and 0.1 P/d
    assert sorted(fo["linearity_omega_ratio"].values.tolist()) == [0.6, 1.0, 1.3]
    assert np.all(fo["linearity_dof"].values == 2)
    assert np.all(fo["linearity_p_value"].values > LINEAR_P_MIN)  # the synthetic chi is linear


def test_rheology_fit_recovers_the_synthetic_law(ds):
    rh = ds["rheology"]
    assert float(rh["phi_c"]) == pytest.approx(syn.PHI_C, rel=PRESSURE_FIT_REL_TOL)
    assert float(rh["b"]) == pytest.approx(syn.B, rel=PRESSURE_FIT_REL_TOL)
    assert float(rh["mu_c"]) == pytest.approx(syn.MU_C, abs=MU_C_ABS_TOL)
    # omega* does not depend on phi here: its exponent must be reported unidentifiable
    assert np.isnan(float(rh["omega_star_exponent"]))


def test_groups_and_parameters_are_coordinates(ds):
    sp = ds["spontaneous"]
    assert set(sp["group"].values) == {"phi_scan", "variants"}
    assert "param_restitution" in sp.coords and "param_phi" in sp.coords


@pytest.mark.parametrize("name", ["spontaneous", "forced", "rheology", "continuum", "signals"])
def test_datasets_are_cf(name):
    import xarray as xr

    _, root = syn.cached_datasets()
    with xr.open_dataset(f"{root}/datasets/{name}.nc") as d:
        for v in list(d.data_vars) + list(d.coords):
            assert {"units", "long_name"} <= set(d[v].attrs), v
        assert d.attrs["Conventions"].startswith("CF-")
        assert "history" in d.attrs and "git_commit" in d.attrs


def test_spectrum_tries_segment_lengths_in_order():
    from granwaves.config import RunConfig
    from granwaves.datasets.runs import analyse_run

    cfg = RunConfig.from_dict({"n_grains": 200, "gap_height": 12.0, "record_strain": 1500.0})
    ds = syn.run_dataset(cfg, seed=0)
    # 2-period segments resolve no peak (too few bins): refused, then the next length is used
    out = analyse_run(ds, segment_periods=[2.0, syn.SEGMENT_PERIODS])
    assert "segment_periods=2:" in out.attrs["spectrum_refusals"]
    period_samples = 2 * np.pi / (syn.OMEGA0 / syn.SAMPLES_PER_STRAIN)
    assert out.attrs["setting_welch_nperseg"] == pytest.approx(
        syn.SEGMENT_PERIODS * period_samples, rel=0.1)
    assert out.attrs["omega_peak_gaussian"] == pytest.approx(syn.OMEGA0, rel=OMEGA_REL_TOL)


def test_spectrum_falls_back_to_nan_fits_when_every_length_is_refused():
    """Every listed segment length refused: the default length is used, the failed peak
    fits are NaN with their reasons, and omega* from the ACF is still measured."""
    from granwaves.config import RunConfig
    from granwaves.datasets.runs import analyse_run

    cfg = RunConfig.from_dict({"n_grains": 200, "gap_height": 12.0, "record_strain": 1500.0})
    ds = syn.run_dataset(cfg, seed=0)
    out = analyse_run(ds, segment_periods=[2.0, 1.5])
    refusals = out.attrs["spectrum_refusals"]
    assert "segment_periods=2:" in refusals and "segment_periods=1.5:" in refusals
    default = analyse_run(ds)   # the default length, which fits this synthetic peak
    assert out.attrs["setting_welch_nperseg"] == default.attrs["setting_welch_nperseg"]
    assert out.attrs["peak_fit_status"] == default.attrs["peak_fit_status"] == "ok"
    assert out.attrs["omega_star_autocorrelation"] == pytest.approx(syn.OMEGA0,
                                                                    rel=OMEGA_REL_TOL)


def test_undefined_omega_star_falls_back_and_leaves_the_exponent_fit(tmp_path):
    """A run whose chosen omega* is undefined (an overdamped peak: no ACF lobe) gets the
    next estimator's value, named, and the omega* power law is fitted without it."""
    from pathlib import Path

    import xarray as xr

    from granwaves.datasets import model as derived, runs as reduce
    from granwaves.pipeline.resolve import plan

    _, root = syn.cached_datasets()
    runs = [r for r in plan(syn.SYNTHETIC_CONFIG) if r.study == "spontaneous"]
    k = next(i for i, r in enumerate(runs) if "phi_scan" in r.groups)
    files = []
    for i, r in enumerate(runs):
        with xr.open_dataset(Path(root) / "spontaneous" / r.path / "analysis.nc") as a:
            a = a.load()
        if i == k:
            value, err, used = reduce.analysis_omega_star(a, "gaussian_peak")
            assert used == "gaussian_peak" and np.isfinite(value)
            for key in ("omega_peak_gaussian", "omega_peak_gaussian_stderr"):
                a.attrs[key] = np.nan
            value, err, used = reduce.analysis_omega_star(a, "gaussian_peak")
            assert used == "autocorrelation"
            assert (value, err) == (a.attrs["omega_star_autocorrelation"],
                                    a.attrs["omega_star_autocorrelation_stderr"])
        files.append(tmp_path / f"{i}.nc")
        a.to_netcdf(files[-1])
    manifest = [{"path": r.path, "groups": list(r.groups)} for r in runs]
    sp = reduce.reduce_spontaneous(files, manifest, estimator="gaussian_peak")
    used = sp["omega_star_estimator"].values
    assert used[k] == "autocorrelation" and np.all(np.delete(used, k) == "gaussian_peak")
    assert np.isfinite(sp["omega_star"].values).all()
    rh = derived.reduce_rheology(sp, "phi_scan")
    assert rh.attrs["omega_fit_left_out"] == f"{runs[k].path} (autocorrelation)"
