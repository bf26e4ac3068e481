"""What the datasets' readers and reducers share: opening a file, the coordinates that name
a dataset's runs (docs/workflow.md, "Datasets"). Their names, units, long names and the
provenance and discovery attributes come from the specs (granwaves.contract.build).

A run of a dataset is named by `run` (its path under results/runs/<study>: an identifier,
never parsed), `group` (the sweep groups holding it, comma-separated), `swept_values` (its
point as JSON {key: value}: the swept values that name it) and one `param_<key>` per swept key
(the run's configured value, for selections).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr

from granwaves.errors import DatasetError
from granwaves.io import read_netcdf

# What each dataset must hold as finite numbers for a finished workflow (workflow-check).
DATASET_KEYS = {"spontaneous": ("omega_star", "reduced_pressure", "mu", "phi_bulk"),
                "forced": ("response_z", "phase_z", "response_x"),
                "rheology": ("phi_c", "b", "mu_c"),
                "continuum": ("amplitude", "omega_resonance"),
                "signals": ("u_hat_z", "autocorrelation", "grain_x"),
                "dispersion": ("omega0", "model_omega0"),
                "bulk": ("omega0", "model_omega0_free")}
#: Datasets a study has only when it runs their cell, and the figure each one draws.
OPTIONAL_DATASETS = {"bulk": 5}


def open_dataset(file: str | Path) -> xr.Dataset:
    """The file's Dataset, loaded; DatasetError naming it if it is missing (InputFileError if
    it is not netCDF)."""
    file = Path(file)
    if not file.exists():
        raise DatasetError(f"{file}: missing; allowed: the workflow's run, analysis and "
                           "dataset files")
    return read_netcdf(file, "run, analysis or dataset file of the workflow")


def in_group(ds: xr.Dataset, group: str) -> np.ndarray:
    """Boolean mask [run] of the runs that belong to sweep group `group`."""
    return np.array([group in str(g).split(",") for g in ds["group"].values])


def swept_json(points) -> np.ndarray:
    """The `swept_values` coordinate's values from one point {key: value} per entry."""
    return np.asarray([json.dumps(p, sort_keys=True) for p in points])


def swept_values(ds: xr.Dataset) -> list[dict]:
    """Each entry's point {key: value}, read from the `swept_values` coordinate."""
    if "swept_values" not in ds.coords:
        raise DatasetError("swept_values: missing; allowed: a dataset reduced with a manifest "
                           "that gives each run's point (granwaves workflow-reduce)")
    return [json.loads(str(s)) for s in ds["swept_values"].values]
