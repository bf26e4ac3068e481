"""dispersion.nc from synthetic analysis files of known per-mode spectra (datasets/dispersion.py):
per run and pooled per condition, the model per mode beside them, the contract, and the
fitted g as an input."""

import numpy as np
import pytest
import synthetic_runs as syn
import xarray as xr

from granwaves import runfile
from granwaves.analysis.per_run import analyse_run
from granwaves.analysis.synthetic import damped_oscillator_noise
from granwaves.config import RunConfig
from granwaves.continuum.modes import mode_model
from granwaves.continuum.rheology_law import TRULSSON_2012_2D
from granwaves.datasets.dispersion import fitted_g_value, reduce_dispersion
from granwaves.errors import DatasetError
from granwaves.io import write_netcdf

DT = 0.05
GAP = 12.0
CONDITIONS = ({"phi": 0.74}, {"phi": 0.78})
OMEGA0 = {0.74: (2.0, 4.2), 0.78: (3.0, 6.0)}   # modes 1, 2 [rad per code time]
QUALITY = (3.0, 2.0)
SEEDS = (1, 2, 3)


def _rheology() -> xr.Dataset:
    law = TRULSSON_2012_2D
    return xr.Dataset({k: ((), float(getattr(law, k))) for k in
                       ("phi_c", "a", "b", "mu_c", "delta_mu")})


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    root = tmp_path_factory.mktemp("dispersion")
    files, manifest = [], []
    rng = np.random.default_rng(5)
    for point in CONDITIONS:
        for seed in SEEDS:
            cfg = RunConfig.from_dict({**point, "seed": seed, "n_grains": 200,
                                       "gap_height": GAP, "kn": 1e4, "record_strain": 2000.0,
                                       "n_modes": 2})
            ds = syn.run_dataset(cfg, seed=seed)
            n_time = ds.sizes["time"]
            for i, (w0, q) in enumerate(zip(OMEGA0[point["phi"]], QUALITY, strict=True)):
                ds["u_hat_z"].values[i] = damped_oscillator_noise(rng, n_time, DT, w0, q)
                ds["u_hat_x"].values[i] = 0.1 * rng.standard_normal(n_time)
            path = f"phi~{point['phi']}/seed~{seed}"
            file = root / path / "analysis.nc"
            write_netcdf(analyse_run(ds, "damped_oscillator", n_blocks=4), file)
            files.append(file)
            manifest.append({"path": path, "groups": ["phi_scan"],
                             "point": {**point, "seed": seed}})
    ds = reduce_dispersion(files, manifest, _rheology(), [2.0, 0.0], fitted_g="1.5",
                           scan_group="phi_scan")
    return ds, files, manifest


def test_per_run_and_pooled_frequencies_are_the_known_ones(built):
    ds, _, _ = built
    assert list(ds["condition"].values) == ["phi~0.74", "phi~0.78"]
    assert ds["condition_n_replicas"].values.tolist() == [3, 3]
    for c, point in enumerate(CONDITIONS):
        for i, (w0, q) in enumerate(zip(OMEGA0[point["phi"]], QUALITY, strict=True)):
            # the synthetic runs shear at the nominal rate, so omega / gamma_dot = omega
            sel = ds.isel(condition=c, mode=i).sel(component="z")
            assert int(sel["pooled_n_replicas"]) == 3
            for name, truth in (("omega0", w0), ("quality", q)):
                value, err = float(sel[f"pooled_{name}"]), float(sel[f"pooled_{name}_stderr"])
                assert abs(value - truth) < 3 * err + 0.005 * truth, (c, i, name, value, err)
    # u_hat_x is white noise: no mode, no pooled value, and the reason per run
    assert np.isnan(ds["pooled_omega0"].sel(component="x").values).all()
    assert all(s != "ok" for s in ds["status"].sel(component="x").values.ravel())


def test_the_model_is_each_runs_own(built):
    ds, _, _ = built
    assert list(ds["g"].values) == ["2", "0", "fitted"]
    assert ds["g_value"].values.tolist() == [2.0, 0.0, 1.5]
    r = 4   # phi 0.78, seed 2
    phi = float(ds["phi_bulk"].values[r])
    for i, n in enumerate(ds["mode"].values):
        values, _ = mode_model(TRULSSON_2012_2D.replace(g=1.5), phi, GAP, int(n))
        got = float(ds["model_omega0"].values[r, i, 2])
        # the phase zero is computed once per mode (g-free to ~1e-9), so the fit agrees to 1e-6
        assert got == pytest.approx(values["omega0_oscillator"], rel=1e-6)
        assert float(ds["model_omega_phase_zero"].values[r, i]) == pytest.approx(
            values["omega_phase_zero"], rel=1e-6)
    np.testing.assert_allclose(ds["wavenumber"].values[r], np.pi * np.array([1, 2]) / GAP)
    mean = ds["model_omega0"].values[3:6].mean(axis=0)
    np.testing.assert_allclose(ds["condition_model_omega0"].values[1], mean, rtol=1e-12)


def test_dispersion_holds_exactly_the_contract(built):
    assert runfile.check(built[0], runfile.DATASETS["dispersion"]) == []


def test_a_run_beyond_phi_c_has_no_model_but_a_reason(built):
    _, files, manifest = built
    rheology = _rheology()
    rheology["phi_c"] = ((), 0.76)   # below the phi 0.78 runs
    ds = reduce_dispersion(files, manifest, rheology, [2.0])
    assert np.isnan(ds["model_omega0"].values[3:]).all()
    assert all(str(s).startswith("no model") for s in ds["model_status"].values[3:, 0])
    assert np.isfinite(ds["model_omega0"].values[:3, 0]).all()


def test_fitted_g_from_a_number_or_a_dataset_variable(tmp_path):
    assert fitted_g_value(None) == (None, "none")
    assert fitted_g_value("2.5") == (2.5, "2.5")
    file = tmp_path / "g.nc"
    xr.Dataset({"g": ((), 1.25), "g_per_phi": ("phi", [1.0, 2.0])}).to_netcdf(file)
    assert fitted_g_value(f"{file}:g") == (1.25, f"{file}:g")
    with pytest.raises(DatasetError, match="scalar"):
        fitted_g_value(f"{file}:g_per_phi")
    with pytest.raises(DatasetError, match="missing"):
        fitted_g_value(f"{file}:nothing")
    with pytest.raises(DatasetError, match="a number or FILE"):
        fitted_g_value("two")


def test_analysis_files_without_modes_are_refused(built, tmp_path):
    _, files, manifest = built
    old = xr.open_dataset(files[0]).load()
    stale = tmp_path / "old.nc"
    old.drop_vars([v for v in old.data_vars if str(v).startswith("mode_")]).to_netcdf(stale)
    with pytest.raises(DatasetError, match="per-mode spectra"):
        reduce_dispersion([stale], manifest[:1], _rheology(), [2.0])
