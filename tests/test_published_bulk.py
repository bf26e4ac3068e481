"""The published Lees-Edwards runs against the wall cell's bulk (results/, README "The bulk's
rheology is the wall cell's bulk rheology"): a linear flow across the whole cell, and the
wall cell's fitted rheology at the same phi within the stated tolerances."""

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from granwaves.datasets.conditions import in_condition_group
from granwaves.datasets.model import rheology_of

RESULTS = Path(__file__).resolve().parents[1] / "results"
SHEAR_RATE_TOL = 0.03  # bulk shear rate / imposed (a linear profile over the whole cell)
MU_REL_TOL = 0.015     # the bulk's mu against the wall cell's mu(phi)
P_REL_TOL = 0.04       # its P against f(phi): below it by up to 3.5 % (README)


def _bulk_analyses():
    return sorted((RESULTS / "runs" / "spontaneous").glob("cell~lees_edwards/**/analysis.nc"))


def test_the_bulk_flows_linearly_across_the_whole_cell():
    files = _bulk_analyses()
    if not files:
        pytest.skip("no published Lees-Edwards run")
    for f in files:
        with xr.open_dataset(f) as a:
            rate = a.attrs["shear_rate_bulk"] / a.attrs["shear_rate_nominal"]
        assert abs(rate - 1.0) < SHEAR_RATE_TOL, f


def test_the_bulk_has_the_wall_cell_s_rheology_at_the_same_phi():
    bulk_file = RESULTS / "datasets" / "bulk.nc"
    if not bulk_file.exists():
        pytest.skip("no published bulk.nc")
    bulk = xr.load_dataset(bulk_file)
    law = rheology_of(xr.load_dataset(RESULTS / "datasets" / "rheology.nc"))
    # the bulk's phi scan: the wall cell's grains (its variants' rheology is theirs: e = 0.9
    # flows at a P 6 % lower, README)
    scan = in_condition_group(bulk, bulk.attrs["scan_group"])
    assert scan.sum() >= 6
    for i in np.flatnonzero(scan):
        phi = float(bulk["condition_phi_bulk"][i])
        mu, p = float(bulk["pooled_mu"][i]), float(bulk["pooled_pressure_scaled"][i])
        assert np.isfinite(mu) and abs(mu / law.mu(phi) - 1.0) < MU_REL_TOL, phi
        assert np.isfinite(p) and abs(p / law.f(phi) - 1.0) < P_REL_TOL, phi
