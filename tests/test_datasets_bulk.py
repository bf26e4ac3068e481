"""bulk.nc (datasets/bulk.py) from the synthetic study's Lees-Edwards runs, whose modes have
known omega_0 and Q and a known power law in phi (tests/synthetic_runs.py); and the wall
cell's datasets without them."""

from __future__ import annotations

import json

import numpy as np
import pytest
import synthetic_runs as syn

from granwaves.continuum.periodic import periodic_mode_model
from granwaves.contract.catalogue import DATASETS
from granwaves.contract.check import check
from granwaves.datasets.rheology_fit import rheology_of
from granwaves.datasets.runs import reduce_spontaneous
from granwaves.errors import DatasetError

WITHIN_STDERR = 4.0
BIAS = 0.005


@pytest.fixture(scope="module")
def study():
    return syn.cached_datasets()


def _phi(ds, c):
    return json.loads(str(ds["condition_swept_values"].values[c]))["phi"]


def test_bulk_nc_equals_its_spec(study):
    assert check(study[0]["bulk"], DATASETS["bulk"]) == []


def test_pooled_modes_recover_the_known_omega0_and_quality(study):
    bulk = study[0]["bulk"]
    for c in range(bulk.sizes["condition"]):
        truth_w = syn.lees_edwards_omega0(_phi(bulk, c))  # shear rate 1: omega / gamma_dot
        for i, n in enumerate(bulk["mode"].values):
            for name, truth in (("omega0", truth_w[i]), ("quality", syn.LE_QUALITY[i])):
                for prefix, index in (("pooled_", (c, i, 1)), ("pooled_density_", (c, i))):
                    value = float(bulk[f"{prefix}{name}"].values[index])
                    err = float(bulk[f"{prefix}{name}_stderr"].values[index])
                    assert abs(value - truth) < WITHIN_STDERR * err + 2 * BIAS * truth, \
                        (c, n, prefix, name, value, err, truth)


def test_pooled_polarisation_is_the_known_ratio(study):
    """u_hat_x = 0.3 u_hat_z plus incoherent noise in the synthetic runs: |u_x / u_z| = 0.3,
    in phase, in every condition and mode, within 4 pooled errors (plus 1 %: the noise's
    share of the band's cross-spectrum); the pooled values are the replicas'."""
    bulk = study[0]["bulk"]
    for c in range(bulk.sizes["condition"]):
        for i in range(bulk.sizes["mode"]):
            for name, truth in (("amplitude", 0.3), ("phase", 0.0)):
                value = float(bulk[f"pooled_polarisation_{name}"].values[c, i])
                err = float(bulk[f"pooled_polarisation_{name}_stderr"].values[c, i])
                assert abs(value - truth) < WITHIN_STDERR * err + 0.003, (c, i, name, value)
    assert set(bulk["polarisation_status"].values.ravel()) == {"ok"}


def test_a_condition_pools_its_stationary_replicas_with_equal_weights(study):
    bulk = study[0]["bulk"]
    c = int(np.argmax(bulk["condition_n_replicas"].values))
    members = [r for r in range(bulk.sizes["run"])
               if str(bulk["run"].values[r]).split("/seed~")[0] == str(bulk["condition"].values[c])]
    stationary = int(bulk["stationarity_passed"].values[members].sum())
    assert bulk["condition_n_replicas"].values[c] == len(members) >= 3
    assert bulk["condition_n_pooled"].values[c] == stationary
    assert bulk["pooled_omega0_max_weight"].values[c, 0, 1] == pytest.approx(1 / stationary)
    assert bulk["pooled_n_replicas"].values[c, 0, 1] == stationary


def test_the_model_is_the_periodic_model_at_each_runs_phi(study):
    datasets = study[0]
    bulk = datasets["bulk"]
    law = rheology_of(datasets["rheology"])
    j = list(bulk["g_value"].values).index(2.0)
    for r in (0, bulk.sizes["run"] - 1):
        phi, k = float(bulk["phi_bulk"].values[r]), float(bulk["wavenumber"].values[r, 0])
        values, status = periodic_mode_model(law.replace(g=2.0), phi, k)
        assert float(bulk["model_omega0_free"].values[r, 0, j]) == values["omega0_free"]
        assert float(bulk["model_omega0"].values[r, 0, j]) == values["omega0_oscillator"]
        for name, key in (("model_polarisation", "polarisation_x"),
                          ("model_polarisation_band", "polarisation_band_x")):
            ratio = complex(values[f"{key}_real"], values[f"{key}_imag"])
            assert float(bulk[f"{name}_amplitude"].values[r, 0, j]) == abs(ratio)
            assert float(bulk[f"{name}_phase"].values[r, 0, j]) == pytest.approx(
                np.angle(ratio), abs=1e-12)
        assert k == pytest.approx(2 * np.pi / 80.0)
        assert str(bulk["model_status"].values[r, j]).startswith("ok") == (status == "ok")


def test_the_bulk_exponent_is_the_known_power_law(study):
    bulk = study[0]["bulk"]
    expo, err = float(bulk["bulk_exponent"]), float(bulk["bulk_exponent_stderr"])
    assert abs(expo - syn.LE_EXPONENT) < 3 * err + 0.02, (expo, err)
    assert np.isfinite(float(bulk["bulk_exponent_chi2_per_dof"]))
    assert float(bulk["bulk_exponent_dof"]) == bulk["stationarity_passed"].values.sum() - 2


def test_the_wall_cells_datasets_hold_no_lees_edwards_run(study):
    datasets = study[0]
    for name in ("spontaneous", "dispersion"):
        assert not [r for r in datasets[name]["run"].values if "lees_edwards" in str(r)]
    assert not [r for r in datasets["forced"]["run"].values if "lees_edwards" in str(r)]


def test_a_wall_cell_reducer_refuses_a_lees_edwards_analysis(study):
    root = study[1]
    bulk = study[0]["bulk"]
    path = str(bulk["run"].values[0])
    file = f"{root}/spontaneous/{path}/analysis.nc"
    entry = {"path": path, "groups": ["bulk"], "point": {"phi": 0.74}}
    with pytest.raises(DatasetError, match="lees_edwards cell; allowed: walls runs only"):
        reduce_spontaneous([file], [entry])


def test_the_exponent_and_fig5_take_the_bulk_phi_scan_only(study):
    """Runs of another sweep group (variants at one phi) are reduced beside the scan, but the
    exponent and Fig. 5's run panel leave them out: here the replicas 2 and 3 of one
    condition moved to a group of their own (its first replica keeps it in the scan)."""
    from granwaves.datasets.bulk import reduce_bulk
    from granwaves.figures.fig5 import _scan

    datasets, root = study
    bulk = datasets["bulk"]
    scan = str(bulk["group"].values[0]).split(",")[0]
    moved = np.array(["/seed~" in str(r) for r in bulk["run"].values])
    assert 0 < moved.sum() < bulk.sizes["run"]
    manifest = [{"path": str(bulk["run"].values[r]),
                 "groups": ["bulk_variants"] if moved[r]
                 else str(bulk["group"].values[r]).split(","),
                 "point": json.loads(str(bulk["swept_values"].values[r]))}
                for r in range(bulk.sizes["run"])]
    files = [f"{root}/spontaneous/{m['path']}/analysis.nc" for m in manifest]
    split = reduce_bulk(files, manifest, datasets["rheology"], [2.0, 0.0], scan_group=scan)
    assert split.attrs["scan_group"] == scan
    used = split.attrs["bulk_exponent_message"].split("runs: ")[1].split(", ")
    assert used and not set(used) & set(bulk["run"].values[moved])
    stationary = bulk["stationarity_passed"].values.astype(bool)
    assert float(split["bulk_exponent_dof"]) == (stationary & ~moved).sum() - 2
    assert list(_scan(split)[1]) == list(~moved)
    # every run in the scan: the exponent and the figure take them all
    assert list(_scan(bulk)[1]) == [True] * bulk.sizes["run"]
