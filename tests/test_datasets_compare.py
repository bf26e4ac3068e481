"""The comparison tables (results/tables/comparison.md) read their numbers from the datasets."""

from __future__ import annotations

import json

import numpy as np
import pytest
import synthetic_runs as syn
import xarray as xr

from granwaves.datasets.cf import swept_json
from granwaves.datasets.compare import (
    PAPER,
    budget_rows,
    bulk_g_rows,
    bulk_polarisation_rows,
    comparison_markdown,
    deviation,
    linearity_rows,
    resonance_rows,
)


def _datasets():
    data, _ = syn.cached_datasets()
    return data["spontaneous"], data["rheology"], data["forced"], data["continuum"]


def test_rheology_rows_are_the_fits_of_the_synthetic_law():
    text = comparison_markdown(*_datasets(), "phi_scan", "variants", "phi~0.78")
    for title in ("Rheology fits", "against the model at the replicas' own states",
                  "Fig. 1c", "Forced resonance", "Bulk viscosity g", "Error budget"):
        assert title in text
    row = next(line for line in text.splitlines() if line.startswith("| phi_c |"))
    measured = float(row.split("|")[2].split("+-")[0])
    assert measured == pytest.approx(syn.PHI_C, abs=0.005)   # the law the runs were built on
    assert PAPER["phi_c"] in row
    assert "chi2/dof" in text
    # the synthetic forced phase is a constant -1.2 rad: no resonance in range, said so
    assert "does not cross zero" in text
    # the replicated condition (phi 0.76, three seeds) is one row of the conditions table
    # (named by its physics, not its path)
    rows = [line for line in text.splitlines() if line.startswith("| phi = 0.76 |")]
    assert len(rows) == 1 and "| 3/3 |" in rows[0]


def _spontaneous_condition(name: str, point: dict, omega0: float, err: float) -> xr.Dataset:
    return xr.Dataset(
        {"pooled_omega0_over_shear_rate": ("condition", [omega0]),
         "pooled_omega0_over_shear_rate_stderr": ("condition", [err]),
         "pooled_omega0_over_shear_rate_dof": ("condition", [2.0]),
         "gap_height": ("run", [12.0])},
        coords={"condition": ("condition", [name]),
                "condition_swept_values": ("condition", [json.dumps(point)])})


def test_resonance_per_replica_pooled_and_against_the_spontaneous_omega0():
    """Two replicas (seeds 1, 2), each two runs of three tones: each replica's phase crosses
    zero at omega_0 = 1.1 x 4 (a driven oscillator's tan(alpha) = (w0^2 - w^2) / (g w));
    the replicas are pooled per condition and compared with the spontaneous omega_0 of the
    same condition, omega_0 against omega_0. The series come from the runs' swept values
    (data), whatever their run paths say, and a run recorded longer than its series' others
    stays in its series."""
    w0 = 4.4
    ratios = np.array([0.4, 0.7, 1.0, 1.21, 1.5, 2.0])
    omega = 4.0 * ratios
    phase = np.arctan2(w0**2 - omega**2, 0.5 * w0 * omega)
    tones = ([0.4, 1, 1.5], [0.7, 1.21, 2])
    order = [0, 2, 4, 1, 3, 5]
    points = [{"omega_ratio": tones[k // 3], "phi": 0.78, "seed": s,
               **({"record_strain": 150.0} if k // 3 else {})}
              for s in (1, 2) for k in range(6)]
    noise = np.random.default_rng(4).normal(0, 0.02, 12)
    forced = xr.Dataset(
        {"omega_ratio": ("point", np.tile(ratios[order], 2)),
         "phase_z": ("point", np.tile(phase[order], 2) + noise),
         "phase_z_stderr": ("point", np.full(12, 0.02)),
         "omega_over_shear_rate": ("point", np.tile(omega[order], 2)),
         "phi_bulk": ("point", np.full(12, 0.78)),
         "lockin_blocks": ("point", np.full(12, 16))},
        coords={"run": ("point", [f"run-{i // 3}" for i in range(12)]),  # opaque names
                "param_phi": ("point", np.full(12, 0.78)),
                "swept_values": ("point", swept_json(points))})
    spontaneous = _spontaneous_condition("phi~0.78", {"phi": 0.78}, w0, 0.05)
    rows = resonance_rows(forced, spontaneous, _datasets()[1])
    replicas = [r for r in rows if "replica " in r[0]]
    assert [r[0].split(":")[0] for r in replicas] == ["phi = 0.78, replica 1",
                                                      "phi = 0.78, replica 2"]
    (name, measured, other), = [r for r in rows if "replicas pooled" in r[0]]
    assert name.startswith("phi = 0.78:")
    value, err = (float(v) for v in measured.split(" (")[0].split("+-"))
    assert value == pytest.approx(w0, abs=3 * err + 0.03 * w0)
    assert "2 replicas" in measured and "spontaneous omega_0 of phi = 0.78" in other


def test_deviation_uses_the_quantile_of_its_degrees_of_freedom():
    """2 standard errors: p = 0.046 with a normal quantile, 0.18 with Student-t, 2 dof."""
    assert "p = 0.046, normal" in deviation(1.2, 0.1, 1.0)
    assert "p = 0.18, Student-t 2 dof" in deviation(1.2, 0.1, 1.0, 2.0)
    assert "+2.0 standard errors" in deviation(1.2, 0.1, 1.0)


def test_the_error_budget_is_the_configured_one():
    """The budget rows compare each condition's pooled relative error of omega_0 with the
    target given (config error_budget), and each forced point's |chi_z| error with its own:
    a target met or missed shows in the row, from the dataset's numbers."""
    sp, _, fo, _ = _datasets()
    rows = budget_rows(sp, fo, omega0_budget=0.0123, amplitude_budget=0.5)
    omega_rows = [r for r in rows if "pooled omega_0 relative error" in r[0]]
    assert len(omega_rows) == sp.sizes["condition"] and all(r[2] == "<= 1%" for r in omega_rows)
    rel = (sp["pooled_omega0_over_shear_rate_stderr"]
           / sp["pooled_omega0_over_shear_rate"]).values
    assert [("met" in r[1]) for r in omega_rows] == list(rel <= 0.0123)
    assert all(r[2] == "<= 50% per point" for r in rows if "chi_z" in r[0])
    tight = budget_rows(sp, fo, omega0_budget=1e-6)
    assert all("missed" in r[1] for r in tight if "omega_0" in r[0])


def test_linearity_rows_give_each_test_and_the_count():
    """One row per tone tested at several amplitudes, with its verdict at the dataset's
    significance, and the count; a dataset without such tones says so."""
    _, _, fo, _ = _datasets()
    rows = linearity_rows(fo)
    n = fo.sizes["linearity_test"]
    assert n >= 1 and len(rows) == n + 1
    passed = int(np.sum(fo["linearity_p_value"].values >= 0.01))
    assert rows[-1][1] == f"{passed} of {n}"
    assert all(r[2] in ("linear", "not linear") for r in rows[:-1])
    empty = fo.isel(linearity_test=slice(0, 0))
    assert linearity_rows(empty)[0][1] == "none"


def _g_fit(prefix: str, dim: str, values: dict) -> dict:
    """g.nc's fields of one fit along dim from {field suffix: values}."""
    return {f"{prefix}{k}": (dim, v) for k, v in values.items()}


def test_bulk_g_rows_put_the_damping_beside_the_forced_fit():
    """g from the damping per spontaneous Lees-Edwards condition, the forced fit of the
    condition that names it as its reference beside it, their distance in the one-sigma
    half-widths facing each other: (2.3 - 1.9) / hypot(2.3 - 2.1, 2.05 - 1.9) = 1.6."""
    spont, forced = "bulk_spontaneous_condition", "bulk_condition"
    fit = {"": [2.3, 1.3], "_one_sigma_low": [2.1, 1.2], "_one_sigma_high": [2.5, 1.4],
           "_95_low": [1.7, 1.1], "_95_high": [3.3, 1.6], "_chi2_per_dof": [1.9, 0.5],
           "_message": ["", ""]}
    g = xr.Dataset(
        {**_g_fit("g_damping", spont, fit), **_g_fit("g_damping_free", spont, fit),
         "g_damping_modes": (spont, ["1, 2, 3", "1, 2"]),
         "bulk_spontaneous_n_pooled": (spont, [3, 1]),
         **_g_fit("g_bulk", forced, {"": [1.9], "_one_sigma_low": [1.75],
                                     "_one_sigma_high": [2.05], "_95_low": [1.6],
                                     "_95_high": [2.3], "_chi2_per_dof": [8.9],
                                     "_message": [""]}),
         "bulk_reference_condition": (forced, ["a"])},
        coords={spont: ["a", "b"], forced: ["a-forced"]})
    rows = bulk_g_rows(g, {"a": "A", "b": "B"})
    assert rows[0][0] == "A (R = 3)" and rows[1][0] == "B (R = 1)"
    assert rows[0][1].startswith("2.3; 68 % [2.1, 2.5], 95 % [1.7, 3.3]; chi2/dof 1.9")
    assert rows[0][1].endswith("modes 1, 2, 3")
    assert rows[0][3].startswith("1.9; 68 % [1.75, 2.05]")
    assert rows[0][4].startswith("+1.6 standard errors from 0")
    assert rows[1][3] == "not forced"


def test_bulk_polarisation_rows_test_the_dem_against_both_model_readings():
    """The conditions at the swept phi only; the phase difference wrapped (3.1 against -3.1
    is -0.0832 rad, not 6.2)."""
    cmg = ("condition", "mode", "g")
    model = {"model_polarisation": (0.4, -3.1), "model_polarisation_band": (0.5, 2.9)}
    bulk = xr.Dataset(
        {"condition_swept_values": ("condition", [json.dumps({"phi": 0.78}),
                                                  json.dumps({"phi": 0.76})]),
         "condition_gap_height": ("condition", [80.0, 80.0]),
         **{f"pooled_polarisation_{q}{s}": (("condition", "mode"), np.full((2, 1), v))
            for q, values in (("amplitude", (0.46, 0.05, 14.0)), ("phase", (3.1, 0.1, 14.0)))
            for s, v in zip(("", "_stderr", "_dof"), values, strict=True)},
         **{f"condition_{name}_{q}": (cmg, np.full((2, 1, 1), v)) for name, values
            in model.items() for q, v in zip(("amplitude", "phase"), values, strict=True)}},
        coords={"condition": ["c78", "c76"], "mode": [1], "g_value": ("g", [2.0])})
    rows = bulk_polarisation_rows(bulk, 0.78)
    assert len(rows) == 1 and rows[0][0].startswith("phi = 0.78, mode 1 (k d = 0.0785)")
    assert rows[0][2] == "\\|u_x/u_z\\| 0.5, arg 2.9 rad"
    assert "ratio 1.15: +1.2 standard errors" in rows[0][5]
    assert "arg difference -0.0832 rad: -0.8 standard errors" in rows[0][5]
