"""The comparison tables (results/tables/comparison.md) read their numbers from the datasets."""

from __future__ import annotations

import numpy as np
import pytest
import synthetic_runs as syn
import xarray as xr

from granwaves.datasets.cf import swept_coord
from granwaves.datasets.compare import PAPER, budget_rows, comparison_markdown, resonance_rows


def _datasets():
    data, _ = syn.cached_datasets()
    return data["spontaneous"], data["rheology"], data["forced"], data["continuum"]


def test_rheology_rows_are_the_fits_of_the_synthetic_law():
    text = comparison_markdown(*_datasets(), "phi_scan", "variants", "phi~0.78")
    for title in ("Rheology fits", "no-free-parameter prediction", "Fig. 1c",
                  "Forced resonance", "Bulk viscosity g"):
        assert title in text
    row = next(line for line in text.splitlines() if line.startswith("| phi_c |"))
    measured = float(row.split("|")[2].split("+-")[0])
    assert measured == pytest.approx(syn.PHI_C, abs=0.005)   # the law the runs were built on
    assert PAPER["phi_c"] in row
    # the synthetic forced phase is a constant -1.2 rad: no resonance in range, said so
    assert "does not cross zero" in text


def test_resonance_rows_group_a_series_by_its_swept_values_without_the_tones():
    """Two runs of three tones each form one series; the phase crosses zero at omega* x 1.1
    (a driven oscillator's tan(alpha) = (w0^2 - w^2) / (g w), w0 = 1.1 omega*). The series
    comes from the runs' swept values (data), whatever their run paths say."""
    ratios = np.array([0.4, 0.7, 1.0, 1.21, 1.5, 2.0])
    phase = np.arctan2(1.1**2 - ratios**2, 0.5 * ratios)
    star = 4.0  # omega*/gamma_dot of the reference
    runs = ["run-a"] * 3 + ["run-b"] * 3     # opaque names: nothing is parsed from them
    points = ([{"omega_ratio": [0.4, 1, 1.5], "phi": 0.78}] * 3
              + [{"omega_ratio": [0.7, 1.21, 2], "phi": 0.78}] * 3)
    order = [0, 2, 4, 1, 3, 5]
    forced = xr.Dataset(
        {"omega_ratio": ("point", ratios[order]), "phase_z": ("point", phase[order]),
         "phase_z_stderr": ("point", np.full(6, 0.02)),
         "omega_over_shear_rate": ("point", star * ratios[order])},
        coords={"run": ("point", runs), "param_phi": ("point", np.full(6, 0.78)),
                "swept_values": swept_coord("point", points)})
    continuum = xr.Dataset({"omega_resonance_forced": ("phi", [star * 1.05])},
                           coords={"phi": [0.78]})
    (name, measured, paper), = resonance_rows(forced, continuum)
    assert name.startswith("phi~0.78:")
    value, err = (float(v) for v in measured.split("+-"))
    assert value == pytest.approx(1.1, abs=3 * err + 0.02)
    assert "model (phase zero) 1.05" in paper


def test_the_error_budget_is_the_configured_one():
    """The budget rows compare each run's relative error with the targets given (config
    error_budget): a target met or missed shows in the row, from the dataset's numbers."""
    sp, _, fo, _ = _datasets()
    rows = budget_rows(sp, fo, omega_star_budget=0.0123, amplitude_budget=0.5)
    omega_rows = [r for r in rows if "omega* relative error" in r[0]]
    assert len(omega_rows) == sp.sizes["run"] and all(r[2] == "<= 1%" for r in omega_rows)
    assert all(r[2] == "<= 50%" for r in rows if "chi_z" in r[0])
