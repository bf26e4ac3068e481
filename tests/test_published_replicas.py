"""The published datasets (results/datasets) pool exactly the replicas that the replica
policy (granwaves.contract.replicas) selects, from each run's verdict recomputed from its
published analysis file (results/runs)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from granwaves.analysis import pooling
from granwaves.analysis.pooling import pool_replicas
from granwaves.contract.replicas import Replicas, run_verdict, select_conditions
from granwaves.points import condition_path

RESULTS = Path(__file__).resolve().parents[1] / "results"


def _analysis(path: str) -> dict:
    with xr.open_dataset(RESULTS / "runs" / "spontaneous" / path / "analysis.nc") as a:
        return dict(a.attrs)


def _selection(ds: xr.Dataset) -> tuple[dict[str, Replicas], list[tuple[bool, str]]]:
    """The policy's replicas of each condition, and each run's verdict, from the analysis
    files."""
    verdicts = [run_verdict(_analysis(str(r))) for r in ds["run"].values]
    run_condition = [condition_path(json.loads(str(p))) for p in ds["swept_values"].values]
    members = {str(c): [i for i, rc in enumerate(run_condition) if rc == c]
               for c in ds["condition"].values}
    return select_conditions(members, [ok for ok, _ in verdicts]), verdicts


def _check_verdicts(ds: xr.Dataset, verdicts) -> None:
    assert ds["stationarity_passed"].values.astype(bool).tolist() == [ok for ok, _ in verdicts]
    assert ds["stationarity_failures"].values.tolist() == [f for _, f in verdicts]


def _pooled_value(values, stderrs, dof) -> float:
    """The replicas with a value pooled: by their errors where each has one, else their
    mean (docs/analysis.md, "Replicas and conditions")."""
    ok = np.isfinite(values)
    if not ok.any():
        return np.nan
    if np.all(np.isfinite(stderrs[ok]) & (stderrs[ok] > 0)):
        return pool_replicas(values[ok], stderrs[ok], dof[ok]).value
    return float(values[ok].mean())


# The methods of the current pooling: a dataset made with an earlier one (the published
# study's inverse-variance weights) is checked by its runs and the range of their values.
CURRENT_METHODS = {pooling.FIXED, pooling.RANDOM, pooling.SINGLE, pooling.MEAN}


def _check(ds, selection, value, stderr, pooled, dof, stationary_var, n_pooled_var,
           methods=None) -> int:
    """Every condition's pooled value is the pooling of the selected runs (the current
    pooling's value where `methods` [condition] names it, else a value within the selected
    runs' range); returns how many conditions leave a replica out (where the check tells the
    rule from pooling all)."""
    runs = [str(r) for r in ds["run"].values]
    left_out = 0
    for c, rep in enumerate(selection.values()):
        sel = list(rep.pooled)
        if methods is None or str(methods[c]) in CURRENT_METHODS:
            expected = _pooled_value(value[sel], stderr[sel], dof[sel])
            np.testing.assert_allclose(pooled[c], expected, rtol=1e-12, equal_nan=True,
                                       err_msg=f"condition {c}: not the pooling of {sel}")
        else:
            ok = np.isfinite(value[sel])
            assert value[sel][ok].min() <= pooled[c] <= value[sel][ok].max(), \
                f"condition {c}: {pooled[c]} outside the values of {sel}"
        assert ds["condition_runs"].values[c] == ", ".join(runs[i] for i in rep.pooled)
        assert int(ds[n_pooled_var].values[c]) == len(rep.pooled)
        assert int(ds[stationary_var].values[c]) == int(rep.stationary)
        left_out += len(rep.pooled) < len(rep.members)
    return left_out


def test_spontaneous_nc_pools_the_selected_replicas():
    ds = xr.load_dataset(RESULTS / "datasets" / "spontaneous.nc")
    selection, verdicts = _selection(ds)
    _check_verdicts(ds, verdicts)
    dof = np.array([_analysis(str(r))["omega0_oscillator_n_blocks"] - 1.0
                    for r in ds["run"].values])
    left_out = _check(ds, selection, ds["omega0_over_shear_rate"].values,
                      ds["omega0_over_shear_rate_stderr"].values,
                      ds["pooled_omega0_over_shear_rate"].values, dof,
                      "condition_stationary", "n_pooled",
                      ds["pooled_omega0_over_shear_rate_method"].values)
    assert left_out > 0


def test_dispersion_nc_pools_the_selected_replicas():
    ds = xr.load_dataset(RESULTS / "datasets" / "dispersion.nc")
    selection, verdicts = _selection(ds)
    dof = np.array([_analysis(str(r))["mode_n_blocks"] - 1.0 for r in ds["run"].values])
    left_out = 0
    for mode in ds["mode"].values:
        for component in ds["component"].values:
            one = ds.sel(mode=mode, component=component)
            left_out += _check(ds, selection, one["omega0"].values, one["omega0_stderr"].values,
                               one["pooled_omega0"].values, dof, "condition_stationary",
                               "condition_n_pooled")
    assert left_out > 0
    _check_verdicts(ds, verdicts)
    for c, rep in enumerate(selection.values()):
        assert ds["condition_phi_bulk"].values[c] == pytest.approx(
            ds["phi_bulk"].values[list(rep.pooled)].mean(), rel=1e-12)


#: Each pooled quantity of spontaneous.nc with a per-run value: the analysis estimate whose
#: blocks give its errors' dof (None: no within-run error, pooled as the replica mean).
PER_RUN_SOURCES = {"omega0_over_shear_rate": "omega0_oscillator",
                   "quality_oscillator": "quality_oscillator",
                   "fwhm_over_shear_rate": "fwhm_oscillator",
                   "omega_acf_over_shear_rate": "omega_star_autocorrelation",
                   "pressure": "pressure", "reduced_pressure": "pressure", "mu": "mu",
                   "phi_bulk": "phi_bulk", "shear_rate_bulk": None}


@pytest.mark.parametrize("name", list(PER_RUN_SOURCES))
def test_every_pooled_quantity_of_spontaneous_nc_pools_the_selected_replicas(name):
    """Not only omega_0: each pooled quantity with a per-run value (a dataset made before a
    quantity was kept per run skips it) pools the policy's replicas."""
    ds = xr.load_dataset(RESULTS / "datasets" / "spontaneous.nc")
    if name not in ds:
        pytest.skip(f"{name}: not kept per run in this dataset")
    selection, _ = _selection(ds)
    source = PER_RUN_SOURCES[name]
    runs = [str(r) for r in ds["run"].values]
    values = ds[name].values
    if source is None:
        for c, rep in enumerate(selection.values()):
            sel = list(rep.pooled)
            np.testing.assert_allclose(ds[f"pooled_{name}"].values[c], values[sel].mean(),
                                       rtol=1e-12)
        return
    dof = np.array([_analysis(r)[f"{source}_n_blocks"] - 1.0 for r in runs])
    _check(ds, selection, values, ds[f"{name}_stderr"].values, ds[f"pooled_{name}"].values,
           dof, "condition_stationary", "n_pooled", ds[f"pooled_{name}_method"].values)


def test_continuum_nc_pools_the_selected_replicas():
    """The model at each run's own state, pooled per condition over the policy's replicas:
    within their values (the published continuum.nc predates the current pooling)."""
    sp = xr.load_dataset(RESULTS / "datasets" / "spontaneous.nc")
    model = xr.load_dataset(RESULTS / "datasets" / "continuum.nc")
    selection, _ = _selection(sp)
    assert model.sizes["condition"] == len(selection)
    for name in ("model_omega0", "model_quality", "model_omega_phase_zero"):
        for c, rep in enumerate(selection.values()):
            values = model[name].values[list(rep.pooled)]
            pooled = model[f"{name}_pooled"].values[c]
            ok = np.isfinite(values)
            if ok.any():
                assert values[ok].min() - 1e-12 <= pooled <= values[ok].max() + 1e-12, \
                    f"{name}, condition {c}: {pooled} outside {values[ok]}"


def test_rheology_nc_fits_the_conditions_with_a_stationary_replica():
    """The fits' points: the scan's conditions the rule leaves a stationary replica, each at
    its pooled phi_bulk."""
    sp = xr.load_dataset(RESULTS / "datasets" / "spontaneous.nc")
    rheology = xr.load_dataset(RESULTS / "datasets" / "rheology.nc")
    selection, _ = _selection(sp)
    group = rheology.attrs["fitted_group"]
    in_group = [str(c) for c, g in zip(sp["condition"].values, sp["condition_group"].values,
                                       strict=True) if group in str(g).split(",")]
    expected = [c for c in in_group if selection[c].stationary]
    assert sorted(map(str, rheology["fitted_condition"].values)) == sorted(expected)
    phi = dict(zip(map(str, sp["condition"].values), sp["pooled_phi_bulk"].values,
                   strict=True))
    np.testing.assert_allclose(rheology["phi_fitted"].values,
                               [phi[str(c)] for c in rheology["fitted_condition"].values])


def test_the_matched_comparisons_use_the_selected_replicas():
    """comparison.md's matched-state sections read each condition's runs through the same
    rule: the same replicas as the policy's, every one with a value."""
    from granwaves.datasets.matched import selected_runs, spontaneous_quantity

    ds = xr.load_dataset(RESULTS / "datasets" / "spontaneous.nc")
    selection, _ = _selection(ds)
    assert selected_runs(ds) == {c: rep.pooled for c, rep in selection.items()}
    runs = spontaneous_quantity(ds, "omega0_over_shear_rate")
    for c, rep in selection.items():
        phi = ds["phi_bulk"].values[list(rep.pooled)]
        np.testing.assert_array_equal(np.sort(runs[c].x), np.sort(phi))
