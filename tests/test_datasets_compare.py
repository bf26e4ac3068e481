"""The comparison tables (results/tables/comparison.md) read their numbers from the datasets."""

from __future__ import annotations

import numpy as np
import pytest
import synthetic_runs as syn
import xarray as xr

from granwaves.datasets.cf import swept_json
from granwaves.datasets.compare import (
    PAPER,
    budget_rows,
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
    rows = [line for line in text.splitlines() if line.startswith("| phi~0.76 |")]
    assert len(rows) == 1 and "| 3/3 |" in rows[0]


def _spontaneous_condition(name: str, omega0: float, err: float) -> xr.Dataset:
    return xr.Dataset(
        {"pooled_omega0_over_shear_rate": ("condition", [omega0]),
         "pooled_omega0_over_shear_rate_stderr": ("condition", [err]),
         "pooled_omega0_over_shear_rate_dof": ("condition", [2.0]),
         "gap_height": ("run", [12.0])},
        coords={"condition": ("condition", [name])})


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
    spontaneous = _spontaneous_condition("phi~0.78", w0, 0.05)
    rows = resonance_rows(forced, spontaneous, _datasets()[1])
    replicas = [r for r in rows if "seed~" in r[0]]
    assert [r[0].split(":")[0] for r in replicas] == ["phi~0.78/seed~1", "phi~0.78/seed~2"]
    (name, measured, other), = [r for r in rows if "replicas pooled" in r[0]]
    assert name.startswith("phi~0.78:")
    value, err = (float(v) for v in measured.split(" (")[0].split("+-"))
    assert value == pytest.approx(w0, abs=3 * err + 0.03 * w0)
    assert "2 replicas" in measured and "spontaneous omega_0 of phi~0.78" in other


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
