"""What every dataset shares: CF attributes on each variable, provenance, and the coordinates
that name its runs (docs/workflow.md, "Datasets").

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
from granwaves.io import provenance_attrs, read_netcdf
from granwaves.runfile import SWEPT_VALUES_LONG_NAME
from granwaves.versions import REDUCTION_ATTR, reduction_code

#: The datasets' `references` (CF): where the project, its data and its method are described.
REFERENCES = ("granwaves: docs/results.md (the published datasets: how to open, redraw and "
              "reproduce them), docs/workflow.md, docs/model.md; after M. Trulsson, "
              "M. Bouzid, P. Claudin and B. Andreotti, \"Dynamical compressibility of dense "
              "granular shear flows\"")

# What each dataset must hold as finite numbers for a finished workflow (workflow-check).
DATASET_KEYS = {"spontaneous": ("omega_star", "reduced_pressure", "mu", "phi_bulk"),
                "forced": ("response_z", "phase_z", "response_x"),
                "rheology": ("phi_c", "b", "mu_c"),
                "continuum": ("amplitude", "omega_resonance"),
                "signals": ("u_hat_z", "autocorrelation", "grain_x"),
                "dispersion": ("omega0", "model_omega0")}


def var(dims, values, units: str, long_name: str, **attrs):
    """A (dims, values, attrs) triple with the CF attributes every variable carries."""
    return (dims, values, {"units": units, "long_name": long_name, **attrs})


def finish(ds: xr.Dataset, history: str, **attrs) -> xr.Dataset:
    """Add Conventions/history/provenance (the commit, the reduction code's hash) and the CF
    `source`/`references`; refuse any variable or coordinate lacking `units` or
    `long_name`."""
    missing = [n for n in list(ds.data_vars) + list(ds.coords)
               if not {"units", "long_name"} <= set(ds[n].attrs)]
    if missing:
        raise DatasetError(f"variables without units/long_name: {missing}; allowed: every "
                           "variable and coordinate has both (CF)")
    provenance = provenance_attrs()
    source = (f"granwaves {provenance['granwaves_version']} (commit "
              f"{provenance['git_commit']}): 2D DEM of a granular Couette cell, its spectral "
              "and lock-in analysis and the continuum model")
    ds.attrs.update({**provenance, "history": history, REDUCTION_ATTR: reduction_code(),
                     "source": source, "references": REFERENCES, **attrs})
    return ds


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


def swept_coord(dim: str, points) -> tuple:
    """The `swept_values` coordinate along `dim` from one point {key: value} per entry."""
    return (dim, np.asarray([json.dumps(p, sort_keys=True) for p in points]),
            {"units": "1", "long_name": SWEPT_VALUES_LONG_NAME})


def swept_values(ds: xr.Dataset) -> list[dict]:
    """Each entry's point {key: value}, read from the `swept_values` coordinate."""
    if "swept_values" not in ds.coords:
        raise DatasetError("swept_values: missing; allowed: a dataset reduced with a manifest "
                           "that gives each run's point (granwaves workflow-reduce)")
    return [json.loads(str(s)) for s in ds["swept_values"].values]
