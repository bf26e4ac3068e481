"""Reduce steps on synthetic run files with known answers (tests/synthetic_runs.py)."""

from __future__ import annotations

import numpy as np
import pytest
import synthetic_runs as syn

OMEGA_REL_TOL = 0.03      # omega* against its exact target (1500 strain, Q = 2.5)
CHI_REL_TOL = 0.01        # lock-in on a clean tone
PRESSURE_REL_TOL = 0.005  # P measured over 2000 samples of 5 % white noise: 0.1 % stderr
PHASE_ABS_TOL = 0.01      # rad
PRESSURE_FIT_REL_TOL = 0.01
MU_C_ABS_TOL = 0.01
LINEAR_P_MIN = 0.01       # linearity_check's significance


@pytest.fixture(scope="module")
def ds():
    return syn.cached_datasets()[0]


def test_omega_star_recovered(ds):
    """The study's estimator (config/config.yaml) measures its own exact target on every
    run; the three estimators' targets differ by more than the tolerance."""
    sp = ds["spontaneous"]
    estimator = syn.PRODUCTION_ESTIMATOR
    assert sp.attrs["omega_star_estimator"] == estimator
    assert np.all(sp["omega_star_estimator"].values == estimator)
    rate = sp["shear_rate_bulk"].values
    np.testing.assert_allclose(sp["omega_star"].values * rate,
                               syn.expected_omega_star(estimator), rtol=OMEGA_REL_TOL)
    assert np.all(sp["omega_star_stderr"].values > 0)
    targets = sorted(syn.expected_omega_star(e) for e in ("gaussian_peak", "autocorrelation",
                                                          "damped_oscillator"))
    assert min(np.diff(targets) / targets[1:]) > OMEGA_REL_TOL / 2


@pytest.mark.parametrize("comp, index", [("x", 0), ("z", 1)])
def test_forced_response_recovered(ds, comp, index):
    fo = ds["forced"]
    np.testing.assert_allclose(fo[f"chi_amplitude_{comp}"].values, syn.CHI[index],
                               rtol=CHI_REL_TOL)
    np.testing.assert_allclose(fo[f"phase_{comp}"].values, syn.ALPHA[index],
                               atol=PHASE_ABS_TOL)
    # paper units, |chi| sqrt(rho P) / d, from the synthetic law's P at each run's phi
    expected = syn.CHI[index] * np.sqrt(syn.pressure_of(fo["param_phi"].values))
    np.testing.assert_allclose(fo[f"response_{comp}"].values, expected,
                               rtol=CHI_REL_TOL + PRESSURE_REL_TOL)


def test_forced_tones_follow_reference_omega_star(ds):
    """Each tone sits at omega_ratio x the omega* of its reference (the spontaneous run of
    the same phi), and its force density is the configured amplitude in P/d."""
    from granwaves.datasets.cf import swept_values
    from granwaves.datasets.model import FORCING_KEYS
    from granwaves.points import point_path

    fo, sp = ds["forced"], ds["spontaneous"]
    reference = {point_path(p): float(w) for p, w in zip(swept_values(sp),
                                                         sp["omega_star"].values, strict=True)}
    for point, p in enumerate(swept_values(fo)):
        omega_star = reference[point_path({k: v for k, v in p.items()
                                           if k not in FORCING_KEYS})]
        assert fo["omega_over_shear_rate"].values[point] == pytest.approx(
            fo["omega_ratio"].values[point] * omega_star, rel=1e-9)
    base = syn.SYNTHETIC_CONFIG["studies"]["forced"]["base"]["forcing_amplitude"]
    expected = [p.get("forcing_amplitude", base) for p in swept_values(fo)]
    assert sorted(set(expected)) == [0.05, 0.1]
    np.testing.assert_allclose(fo["forcing_in_P_per_d"].values, expected, rtol=0.01)
    np.testing.assert_array_equal(fo["param_forcing_amplitude"].values, expected)


def test_linearity_tested_per_tone_across_amplitudes(ds):
    fo = ds["forced"]
    # tones 0.6, 1.3 and 1.0 of omega* at phi 0.78, each at F = 0.05 and 0.1 P/d
    assert sorted(fo["linearity_omega_ratio"].values.tolist()) == [0.6, 1.0, 1.3]
    assert np.all(fo["linearity_dof"].values == 2)
    assert np.all(fo["linearity_p_value"].values > LINEAR_P_MIN)  # the synthetic chi is linear


def test_linearity_pairs_runs_of_different_record_lengths():
    """A run at 2F recorded for less strain than the run at F is compared with it (the
    record keys are not physics); another seed is not; a chi that halves at 2F fails."""
    from granwaves.datasets.runs import _linearity

    points = [{"phi": 0.78, "record_strain": 130.0}, {"phi": 0.78, "forcing_amplitude": 0.03},
              {"phi": 0.78, "seed": 2}]
    col = {"omega_ratio": np.full(3, 1.09), "forcing_in_P_per_d": np.array([0.015, 0.03, 0.015]),
           "chi_real_z": np.array([1.0, 1.0, 1.0]), "chi_imag_z": np.array([0.5, 0.5, 0.5]),
           "chi_real_z_stderr": np.full(3, 0.05), "chi_imag_z_stderr": np.full(3, 0.05)}
    out = _linearity(points, col)
    assert out["linearity_run"].size == 1
    assert out["linearity_run"].item() == "phi~0.78"
    assert out["linearity_p_value"].item() > LINEAR_P_MIN
    col["chi_real_z"] = np.array([1.0, 0.5, 1.0])
    assert _linearity(points, col)["linearity_p_value"].item() < LINEAR_P_MIN


def test_rheology_fit_recovers_the_synthetic_law(ds):
    rh = ds["rheology"]
    assert float(rh["phi_c"]) == pytest.approx(syn.PHI_C, rel=PRESSURE_FIT_REL_TOL)
    assert float(rh["b"]) == pytest.approx(syn.B, rel=PRESSURE_FIT_REL_TOL)
    assert float(rh["mu_c"]) == pytest.approx(syn.MU_C, abs=MU_C_ABS_TOL)
    # omega* does not depend on phi here: its exponent must be reported unidentifiable
    assert np.isnan(float(rh["omega_star_exponent"]))


def test_groups_and_swept_values_are_coordinates(ds):
    """The swept values are data: each run's point from the plan, and param_<key> per swept
    key, valued from the run's config where its point does not name the key."""
    from granwaves.datasets.cf import swept_values

    sp = ds["spontaneous"]
    assert set(sp["group"].values) == {"phi_scan", "variants"}
    points = swept_values(sp)
    assert {"phi": 0.78, "restitution": 0.2} in points and {"phi": 0.72} in points
    for p, e in zip(points, sp["param_restitution"].values, strict=True):
        assert e == p.get("restitution", 0.5)   # RunConfig's default e


@pytest.mark.parametrize("name", ["spontaneous", "forced", "rheology", "continuum", "signals"])
def test_datasets_are_cf(name):
    import xarray as xr

    _, root = syn.cached_datasets()
    with xr.open_dataset(f"{root}/datasets/{name}.nc") as d:
        for v in list(d.data_vars) + list(d.coords):
            assert {"units", "long_name"} <= set(d[v].attrs), v
        assert d.attrs["Conventions"].startswith("CF-")
        assert "history" in d.attrs and "git_commit" in d.attrs


def test_undefined_omega_star_falls_back_and_leaves_the_exponent_fit(tmp_path, monkeypatch):
    """A run whose chosen omega* is undefined (an overdamped peak: no ACF lobe, analysed with
    the autocorrelation estimator) keeps the stand-in its analysis named, and the omega*
    power law is fitted without it."""
    from pathlib import Path

    import xarray as xr

    from granwaves.analysis.per_run import analyse_run
    from granwaves.config import RunConfig
    from granwaves.datasets import rheology_fit, runs
    from granwaves.io import write_netcdf
    from granwaves.pipeline.resolve import plan

    _, root = syn.cached_datasets()
    planned = [r for r in plan(syn.SYNTHETIC_CONFIG) if r.study == "spontaneous"
               and r.config.cell == "walls"]
    k = next(i for i, r in enumerate(planned) if "phi_scan" in r.groups)
    files = []
    for i, r in enumerate(planned):
        folder = Path(root) / "spontaneous" / r.path
        files.append(folder / "analysis.nc")
        with xr.open_dataset(files[-1]) as cached:
            reuse = cached.attrs["omega_star_requested"] == "autocorrelation"
        if i == k or not reuse:
            if i == k:
                monkeypatch.setattr(syn, "QUALITY", 0.4)   # overdamped: no ACF maximum
                run = syn.run_dataset(RunConfig.from_dict(r.values), seed=i)
            else:
                with xr.open_dataset(folder / "run.nc") as cached_run:
                    run = cached_run.load()
            files[-1] = tmp_path / f"{i}.nc"
            write_netcdf(analyse_run(run, "autocorrelation", syn.SEGMENT_PERIODS), files[-1])
    manifest = [{"path": r.path, "groups": list(r.groups), "point": r.point} for r in planned]
    sp = runs.reduce_spontaneous(files, manifest)
    assert sp.attrs["omega_star_estimator"] == "autocorrelation"
    used = sp["omega_star_estimator"].values
    assert used[k] == "gaussian_peak" and np.all(np.delete(used, k) == "autocorrelation")
    assert np.isfinite(sp["omega_star"].values).all()
    rh = rheology_fit.reduce_rheology(sp, "phi_scan")
    # the condition whose only replica has no ACF omega* is left out of the power law
    from granwaves.points import condition_path

    assert rh.attrs["omega_fit_left_out"] == (f"{condition_path(planned[k].point)} (no "
                                              "replica by autocorrelation)")


def test_reduce_refuses_analyses_of_different_estimators(tmp_path):
    from granwaves.analysis.per_run import analyse_run
    from granwaves.config import RunConfig
    from granwaves.datasets import runs
    from granwaves.errors import DatasetError
    from granwaves.io import write_netcdf

    run = syn.run_dataset(RunConfig.from_dict({"n_grains": 200, "gap_height": 12.0,
                                               "record_strain": 600.0}), seed=1)
    files = [tmp_path / "a.nc", tmp_path / "b.nc"]
    for file, estimator in zip(files, ("autocorrelation", "damped_oscillator"), strict=True):
        write_netcdf(analyse_run(run, estimator, syn.SEGMENT_PERIODS), file)
    manifest = [{"path": f"phi~0.7{i}", "groups": ["g"], "point": {"phi": 0.7}}
                for i in range(2)]
    with pytest.raises(DatasetError, match=r"omega_star_requested: \['autocorrelation', "
                                           r"'damped_oscillator'\]"):
        runs.reduce_spontaneous(files, manifest)
    with pytest.raises(DatasetError, match=r"manifest\[0\]: \['point'\] missing"):
        runs.reduce_spontaneous(files, [{"path": "p", "groups": []}] * 2)
