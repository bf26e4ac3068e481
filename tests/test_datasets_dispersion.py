"""dispersion.nc from synthetic analysis files of known per-mode spectra (datasets/dispersion.py):
per run and pooled per condition, the model per mode beside them, the contract, and the
fitted g as an input."""

import os

import numpy as np
import pytest
import synthetic_runs as syn
import xarray as xr

from granwaves.analysis.per_run import analyse_run
from granwaves.analysis.synthetic import damped_oscillator_noise
from granwaves.config import RunConfig
from granwaves.continuum.modes import mode_model
from granwaves.continuum.rheology_law import TRULSSON_2012_2D
from granwaves.contract.catalogue import DATASETS
from granwaves.contract.check import check
from granwaves.datasets.dispersion import NO_RUN_FILE, fitted_g_value, reduce_dispersion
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
    files, manifest, runs = [], [], []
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
            # flat profiles, no slip: u_x reaches the walls' -V/2, +V/2 (the uniform state)
            write_netcdf(ds, root / path / "run.nc")
            runs.append(root / path / "run.nc")
            write_netcdf(analyse_run(ds, "damped_oscillator", n_blocks=4), file)
            files.append(file)
            manifest.append({"path": path, "groups": ["phi_scan"],
                             "point": {**point, "seed": seed}})
    ds = reduce_dispersion(files, manifest, _rheology(), [2.0, 0.0], fitted_g="1.5",
                           scan_group="phi_scan")
    return ds, files, manifest, runs


def test_per_run_and_pooled_frequencies_are_the_known_ones(built):
    ds, _, _, _ = built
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
    ds, _, _, _ = built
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
    assert check(built[0], DATASETS["dispersion"]) == []


def test_a_run_beyond_phi_c_has_no_model_but_a_reason(built):
    _, files, manifest, _ = built
    rheology = _rheology()
    rheology["phi_c"] = ((), 0.76)   # below the phi 0.78 runs
    ds = reduce_dispersion(files, manifest, rheology, [2.0])
    assert np.isnan(ds["model_omega0"].values[3:]).all()
    assert all(str(s).startswith("no model") for s in ds["model_status"].values[3:, 0])
    assert np.isfinite(ds["model_omega0"].values[:3, 0]).all()


def test_fitted_g_from_a_number_or_a_dataset_variable(tmp_path):
    assert fitted_g_value(None) is None
    one = fitted_g_value("2.5")
    assert (one.at(0.7), one.at(0.9), one.source) == (2.5, 2.5, "2.5")
    file = tmp_path / "g.nc"
    xr.Dataset({"g": ((), 1.25), "g_per_phi": ("phi", [2.0, np.nan, 1.0])},
               coords={"phi_bulk": ("phi", [0.80, 0.79, 0.76])}).to_netcdf(file)
    assert fitted_g_value(f"{file}:g").at(0.5) == 1.25
    per_phi = fitted_g_value(f"{file}:g_per_phi")
    # the NaN fit is left out; linear in phi between the fits, NaN outside (no extrapolation)
    assert per_phi.at(0.76) == pytest.approx(1.0) and per_phi.at(0.80) == pytest.approx(2.0)
    assert per_phi.at(0.79) == pytest.approx(1.75)
    assert np.isnan(per_phi.at(0.759)) and np.isnan(per_phi.at(0.801))
    assert "NaN outside [0.7600, 0.8000]" in per_phi.describe()
    xr.Dataset({"g": ("phi", [1.0, 2.0])}).to_netcdf(tmp_path / "bare.nc")
    with pytest.raises(DatasetError, match="phi_bulk coordinate"):
        fitted_g_value(f"{tmp_path / 'bare.nc'}:g")
    with pytest.raises(DatasetError, match="missing"):
        fitted_g_value(f"{file}:nothing")
    with pytest.raises(DatasetError, match="a number or FILE"):
        fitted_g_value("two")
    with pytest.raises(DatasetError, match="g >= 0"):
        fitted_g_value("-1")


def test_a_g_fitted_per_phi_is_read_at_each_condition(built, tmp_path):
    """phi 0.78 lies between fits at 0.76 (g = 1) and 0.80 (g = 2): g = 1.5, its replicas'
    model that of g = 1.5; phi 0.74 lies below the fitted range: no fitted g, no model."""
    _, files, manifest, _ = built
    fit = tmp_path / "continuum.nc"
    xr.Dataset({"g_fitted": ("phi", [1.0, 2.0])},
               coords={"phi_bulk": ("phi", [0.76, 0.80])}).to_netcdf(fit)
    ds = reduce_dispersion(files, manifest, _rheology(), [2.0], fitted_g=f"{fit}:g_fitted")
    assert list(ds["g"].values) == ["2", "fitted"] and np.isnan(ds["g_value"].values[1])
    np.testing.assert_allclose(ds["condition_fitted_g"].values, [np.nan, 1.5])
    np.testing.assert_allclose(ds["fitted_g"].values, [np.nan] * 3 + [1.5] * 3)
    assert np.isnan(ds["model_omega0"].values[:3, :, 1]).all()
    assert all("no fitted g" in str(s) for s in ds["model_status"].values[:3, 1])
    values, _ = mode_model(TRULSSON_2012_2D.replace(g=1.5), float(ds["phi_bulk"][4]), GAP, 1)
    assert float(ds["model_omega0"].values[4, 0, 1]) == pytest.approx(
        values["omega0_oscillator"], rel=1e-6)
    assert "interpolated linearly in phi_bulk" in ds.attrs["fitted_g_mapping"]
    assert check(ds, DATASETS["dispersion"]) == []


def test_analysis_files_without_modes_are_refused(built, tmp_path):
    _, files, manifest, _ = built
    old = xr.open_dataset(files[0]).load()
    stale = tmp_path / "old.nc"
    old.drop_vars([v for v in old.data_vars if str(v).startswith("mode_")]).to_netcdf(stale)
    with pytest.raises(DatasetError, match="per-mode spectra"):
        reduce_dispersion([stale], manifest[:1], _rheology(), [2.0])


def test_without_run_files_there_is_no_base_state_model(built):
    ds = built[0]
    assert not [v for v in ds.variables if "base_state" in str(v)]
    assert ds.attrs["base_state_model"] == "none"


def test_the_base_state_model_of_flat_profiles_is_the_uniform_free_mode(built):
    """Flat phi(z), uniform shear, no slip: the measured base state is the uniform one, so
    its free modes are the sagittal roots at k_n (collocation against the closed form)."""
    _, files, manifest, runs = built
    ds = reduce_dispersion(files, manifest, _rheology(), [2.0], fitted_g="0.5", runs=runs)
    assert check(ds, DATASETS["dispersion"]) == []
    # an overdamped uniform mode (no propagating root at k_n) has no base-state root either
    overdamped = ~np.isfinite(ds["model_omega0_free"].values)
    assert overdamped.any() and (~overdamped).any()
    for r, j in np.ndindex(ds["base_state_status"].shape):
        status = str(ds["base_state_status"].values[r, j])
        assert (status == "ok") == (not overdamped[r, :, j].any()), status
    for name in ("omega0", "quality"):
        np.testing.assert_allclose(ds[f"base_state_{name}"].values,
                                   ds[f"model_{name}_free"].values, rtol=1e-7)
        np.testing.assert_allclose(ds[f"condition_base_state_{name}"].values[1],
                                   ds[f"base_state_{name}"].values[3:].mean(axis=0),
                                   rtol=1e-12)
    assert "free_modes_of_run" in ds.attrs["base_state_model"]


def test_runs_without_run_files_carry_the_published_base_state_over(built):
    """A run given as '-' takes its base state from the published dispersion.nc (same
    rheology fit and g), its status saying so; with another fit, none, and why."""
    _, files, manifest, runs = built
    published = reduce_dispersion(files, manifest, _rheology(), [2.0], fitted_g="0.5",
                                  runs=runs)
    runs = [NO_RUN_FILE] * 3 + runs[3:]
    ds = reduce_dispersion(files, manifest, _rheology(), [2.0], fitted_g="0.5", runs=runs,
                           carried=published)
    assert check(ds, DATASETS["dispersion"]) == []
    for name in ("omega0", "quality"):
        np.testing.assert_array_equal(ds[f"base_state_{name}"].values,
                                      published[f"base_state_{name}"].values)
    status = ds["base_state_status"].values
    assert all("(published: no run file here)" in str(s) for s in status[:3].ravel())
    assert "published" not in " ".join(str(s) for s in status[3:].ravel())
    # carried again from a dataset that carried them: still noted once
    again = reduce_dispersion(files, manifest, _rheology(), [2.0], fitted_g="0.5", runs=runs,
                              carried=ds)
    assert [str(s) for s in again["base_state_status"].values[:3].ravel()] == \
        [str(s) for s in status[:3].ravel()]
    assert all(str(s).count("(published: no run file here)") == 1 for s in status[:3].ravel())
    moved = _rheology().assign(phi_c=_rheology()["phi_c"] + 0.01)
    ds = reduce_dispersion(files, manifest, moved, [2.0], fitted_g="0.5", runs=[NO_RUN_FILE] * 6,
                           carried=published)
    assert np.isnan(ds["base_state_omega0"].values).all()
    assert all("another rheology fit" in str(s) for s in ds["base_state_status"].values.ravel())


def test_a_looser_wall_layer_lowers_mode_1(built, tmp_path):
    """phi lowered by 0.01 within 3 d of each wall (a dilated wall layer, as the DEM's): the
    layer is softer (K = 2 P / (phi_c - phi) smaller), so mode 1 comes down from the uniform
    model's; the bulk's phi_bulk and so the uniform model are unchanged."""
    _, files, manifest, runs = built
    run = xr.open_dataset(runs[4]).load()
    z = run["z"].values
    wall = (z < 3.0) | (z > GAP - 3.0)
    run["phi_profile"].values[wall] -= 0.01
    looser = tmp_path / "run.nc"
    write_netcdf(run, looser)
    ds = reduce_dispersion(files[4:5], manifest[4:5], _rheology(), [2.0], runs=[looser])
    base, uniform = ds["base_state_omega0"].values[0, :, 0], ds["model_omega0_free"].values[
        0, :, 0]
    assert base[0] < 0.98 * uniform[0], (base, uniform)


def test_run_files_must_match_the_analysis_files(built):
    _, files, manifest, runs = built
    with pytest.raises(DatasetError, match="one run file per analysis file"):
        reduce_dispersion(files, manifest, _rheology(), [2.0], runs=runs[:2])


def test_base_state_workers_solve_with_one_blas_thread(monkeypatch):
    # a scheduler sets the BLAS threads to the job's threads: each worker must use one
    from granwaves.datasets import dispersion
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "2")
    with dispersion._solver_pool(2) as pool:
        seen = list(pool.map(os.getenv, ["OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS"]))
    assert seen == ["1", "1"]
    assert os.environ["OPENBLAS_NUM_THREADS"] == "2"  # the parent's are given back


def test_a_non_stationary_replica_is_left_out_as_spontaneous_nc_leaves_it(built, tmp_path):
    """The replica policy in dispersion.nc: a replica whose record failed the stationarity
    check is left out of its condition's pooled values and means, the same runs as
    spontaneous.nc pools."""
    from granwaves.analysis.pooling import pool_replicas
    from granwaves.datasets.runs import reduce_spontaneous

    _, files, manifest, _ = built
    drifting = xr.load_dataset(files[2])
    drifting.attrs.update(stationarity_passed=0, stationarity_failures="phi_bulk")
    write_netcdf(drifting, tmp_path / "analysis.nc")
    files = [*files[:2], tmp_path / "analysis.nc", *files[3:]]
    ds = reduce_dispersion(files, manifest, _rheology(), [2.0])
    assert ds["stationarity_passed"].values.tolist() == [1, 1, 0, 1, 1, 1]
    assert ds["stationarity_failures"].values[2] == "phi_bulk"
    assert ds["condition_n_replicas"].values.tolist() == [3, 3]
    assert ds["condition_n_pooled"].values.tolist() == [2, 3]
    assert ds["condition_stationary"].values.tolist() == [1, 1]
    spontaneous = reduce_spontaneous(files, manifest)
    assert ds["condition_runs"].values.tolist() == spontaneous["condition_runs"].values.tolist()
    assert ds["condition_runs"].values[0] == "phi~0.74/seed~1, phi~0.74/seed~2"
    z = ds.sel(component="z").isel(mode=0)
    kept = z.isel(run=[0, 1])
    dof = xr.load_dataset(files[0]).attrs["mode_n_blocks"] - 1
    expected = pool_replicas(kept["omega0"].values, kept["omega0_stderr"].values, dof)
    assert float(z["pooled_omega0"].isel(condition=0)) == pytest.approx(expected.value)
    assert int(z["pooled_n_replicas"].isel(condition=0)) == 2
    assert float(ds["condition_phi_bulk"].values[0]) == pytest.approx(
        ds["phi_bulk"].values[:2].mean())
