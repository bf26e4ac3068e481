"""Is a run's record stationary? First half against second half of P(t) and phi_bulk(t).

The engine's `stationary` attribute tests P and tau only; a bulk that is still compacting
(the lowest phi of the paper cell keeps compacting for ~200 strain at fixed L) shows in
phi_bulk first. The criterion is the engine's, the replica policy's one test
(granwaves.contract.replicas; docs/model.md, "Run scalars and stationarity"): each half of
the record cut into blocks, the halves' means must differ by at most a few combined block
standard errors, for each series. Runs that fail are left out of the pooled values and the
fits, and listed (docs/analysis.md).

The block error of the bulk phi, which the run file does not store, comes from the same
series: `phi_bulk_stderr` (block spread over DEFAULT_MEAN_BLOCKS blocks, as the steady-state
P).
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from granwaves.analysis.defaults import DEFAULT_MEAN_BLOCKS
from granwaves.analysis.series import AnalysisError, check_finite
from granwaves.contract.replicas import halves_drift, passes

#: run-file series tested, and the name each goes by in the attributes
SERIES = {"pressure": "pressure", "phi_bulk_series": "phi_bulk"}


def record_stationarity(ds: xr.Dataset) -> dict:
    """Attributes of the analysis file from a run file's series:

    stationarity_<name>_drift, stationarity_<name>_drift_error (name: pressure, phi_bulk;
    units of the series), stationarity_passed (1 if every series passes; the engine's P and
    tau test is the run's `stationary`), stationarity_failures (the names that failed, or
    "none"), phi_bulk_stderr and phi_bulk_n_blocks (block error of the record mean).
    A series whose drift and error are both 0 (a constant) passes.
    """
    out, failed = {}, []
    for variable, name in SERIES.items():
        if variable not in ds:
            raise AnalysisError(f"run file: variable {variable!r} is missing; allowed: a run "
                                "file as described in docs/run-file.md")
        drift, error = halves_drift(check_finite(variable, ds[variable].values))
        out[f"stationarity_{name}_drift"] = drift
        out[f"stationarity_{name}_drift_error"] = error
        if not passes(drift, error):
            failed.append(name)
    out["stationarity_passed"] = int(not failed)
    out["stationarity_failures"] = ", ".join(failed) or "none"
    phi = check_finite("phi_bulk_series", ds["phi_bulk_series"].values)
    blocks = np.array([b.mean() for b in np.array_split(phi, DEFAULT_MEAN_BLOCKS)])
    out["phi_bulk_stderr"] = float(blocks.std(ddof=1) / math.sqrt(DEFAULT_MEAN_BLOCKS))
    out["phi_bulk_n_blocks"] = DEFAULT_MEAN_BLOCKS
    return out
