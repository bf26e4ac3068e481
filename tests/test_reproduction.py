"""The reproduction check (granwaves.datasets.reproduction, `granwaves reproduction-check`)
on two synthetic studies of different seeds: numbers drawn about the same truth with their
standard errors agree; one deliberately moved by 10 standard errors is flagged; a number a
dataset does not hold gets a row saying so."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from granwaves.cli import main
from granwaves.datasets.reproduction import (
    HEADLINES,
    NOT_IN_DATASET,
    compare_studies,
    load_study,
)
from granwaves.io import write_netcdf

RUNS = ["phi~0.76/seed~1", "phi~0.78/seed~1", "phi~0.8/seed~1"]
TRUTH = {"phi_c": 0.82, "b": 0.33, "mu_c": 0.28, "delta_mu": 0.5, "a": 0.4,
         "omega_star_exponent": 1.5, "omega_star_prefactor": 20.0}
OMEGA0 = np.array([6.0, 8.0, 10.0])
REL_ERR = 0.02


def _study(seed: int) -> dict[str, xr.Dataset]:
    """Datasets of one synthetic study: each number is the truth plus its standard error
    times a normal draw of this seed. No quality_oscillator: it is not in the dataset."""
    rng = np.random.default_rng(seed)

    def draw(x):
        return x + REL_ERR * abs(x) * rng.standard_normal(np.shape(x))
    rheology = xr.Dataset({**{k: ((), draw(v)) for k, v in TRUTH.items()},
                           **{f"{k}_stderr": ((), REL_ERR * abs(v)) for k, v in TRUTH.items()}})
    spontaneous = xr.Dataset(
        {"omega0_oscillator": ("run", draw(OMEGA0)),
         "omega0_oscillator_stderr": ("run", REL_ERR * OMEGA0),
         "omega_star": ("run", draw(OMEGA0 / 2)),
         "omega_star_stderr": ("run", REL_ERR * OMEGA0 / 2)},
        coords={"run": RUNS})
    phase = np.array([1.0, 0.4, -0.3, -1.0]) + 0.01 * rng.standard_normal(4)
    forced = xr.Dataset(
        {"omega_ratio": ("point", [0.5, 0.9, 1.2, 1.6]), "phase_z": ("point", phase),
         "phase_z_stderr": ("point", np.full(4, 0.05))},
        coords={"swept_values": ("point", ['{"phi": 0.78}'] * 4)})
    continuum = xr.Dataset({"g_fitted": ("phi", draw(np.array([2.0]))),
                            "g_fitted_stderr": ("phi", [0.04])}, coords={"phi": [0.78]})
    study = {"rheology": rheology, "spontaneous": spontaneous, "forced": forced,
             "continuum": continuum}
    for ds in study.values():
        ds.attrs["git_commit"] = f"commit{seed}"
    return study


def _verdicts(rows):
    return {(r.headline.variable, r.entry): r.verdict for r in rows}


def test_two_seeds_agree_and_a_perturbed_number_is_flagged():
    published, reproduced = _study(1), _study(2)
    verdicts = _verdicts(compare_studies(published, reproduced))
    assert verdicts[("quality_oscillator", "")] == f"{NOT_IN_DATASET} (both)"
    judged = {k: v for k, v in verdicts.items() if not v.startswith(NOT_IN_DATASET)}
    assert len(judged) == len(TRUTH) + 2 * len(RUNS) + 1 + 1
    assert all(v == "agrees" for v in judged.values()), judged
    assert ("resonance_over_omega_star", "series=phi~0.78") in judged

    reproduced["spontaneous"]["omega0_oscillator"][1] += 10 * REL_ERR * OMEGA0[1]
    reproduced["rheology"]["phi_c"] += 10 * REL_ERR * TRUTH["phi_c"]
    flagged = {k for k, v in _verdicts(compare_studies(published, reproduced)).items()
               if v.startswith("DIFFERS")}
    assert flagged == {("omega0_oscillator", "run=phi~0.78/seed~1"), ("phi_c", "")}


def test_missing_runs_and_datasets_are_named():
    published, reproduced = _study(1), _study(2)
    reproduced["spontaneous"] = reproduced["spontaneous"].isel(run=[0, 1])
    del reproduced["continuum"]
    verdicts = _verdicts(compare_studies(published, reproduced))
    assert verdicts[("omega0_oscillator", "run=phi~0.8/seed~1")] == \
        "only in the published study"
    assert verdicts[("g_fitted", "")] == "dataset missing (reproduction)"


@pytest.mark.parametrize("perturb, status", [(0.0, 0), (10.0, 1)])
def test_the_command_prints_the_table_and_fails_on_a_difference(tmp_path, capsys, perturb,
                                                                 status):
    for root, seed in (("published", 1), ("reproduction", 2)):
        study = _study(seed)
        if root == "reproduction":
            study["rheology"]["b"] += perturb * REL_ERR * TRUTH["b"]
        for name, ds in study.items():
            write_netcdf(ds, tmp_path / root / "datasets" / f"{name}.nc")
    out_md = tmp_path / "check.md"
    assert main(["reproduction-check", str(tmp_path / "published"),
                 str(tmp_path / "reproduction"), "-o", str(out_md)]) == status
    text = capsys.readouterr().out
    assert text == out_md.read_text()
    assert "with another seed" in text and "within their combined errors" in text
    assert "commit commit1" in text and "commit commit2" in text
    b_row = next(line for line in text.splitlines() if "(`b`)" in line)
    assert b_row.endswith("| DIFFERS |" if perturb else "| agrees |")
    assert f"| {NOT_IN_DATASET} (both) |" in text
    assert len(HEADLINES) <= sum(line.startswith("| ") for line in text.splitlines())


def test_the_command_refuses_a_reproduction_without_datasets(tmp_path, capsys):
    assert main(["reproduction-check", str(tmp_path), str(tmp_path / "none")]) == 2
    assert "no dataset" in capsys.readouterr().err


TINY_RESULTS = os.environ.get("GRANWAVES_TINY_RESULTS")


@pytest.mark.skipif(not TINY_RESULTS, reason="needs a finished tiny study: .ci/run sets "
                    "GRANWAVES_TINY_RESULTS to its results root")
def test_on_the_tiny_study_a_perturbed_copy_is_flagged(tmp_path, capsys):
    """The CI's tiny study against a copy of its datasets with one number moved by 10 of its
    standard errors: that number, and only it, differs."""
    published = Path(TINY_RESULTS)
    reproduction = tmp_path / "reproduction"
    shutil.copytree(published / "datasets", reproduction / "datasets")
    rows = compare_studies(load_study(published), load_study(reproduction))
    assert not any(r.differs for r in rows)
    moved = next(r for r in rows if r.headline.dataset == "rheology" and not r.note
                 and np.isfinite(r.published_stderr) and r.published_stderr > 0)
    file = reproduction / "datasets" / "rheology.nc"
    with xr.open_dataset(file) as ds:
        ds = ds.load()
    ds[moved.headline.variable] = ds[moved.headline.variable] + 10 * moved.published_stderr
    write_netcdf(ds, file)
    assert main(["reproduction-check", str(published), str(reproduction)]) == 1
    out = capsys.readouterr().out
    print(out)
    differs = [line for line in out.splitlines() if line.endswith("| DIFFERS |")]
    assert len(differs) == 1 and f"(`{moved.headline.variable}`)" in differs[0]
