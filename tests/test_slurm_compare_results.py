"""tests/slurm/compare_results.py: two results folders agree only when their files and values do."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

_SPEC = importlib.util.spec_from_file_location(
    "compare_results", Path(__file__).parent / "slurm" / "compare_results.py")
compare_results = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(compare_results)

# A change far above the comparison's tolerance, and one far below it.
LARGE_CHANGE = 1e-6
ROUNDOFF_CHANGE = 1e-15


def _results(root: Path, scale: float = 1.0, created: str = "2026-01-01", extra: bool = False):
    ds = xr.Dataset({"pressure": ("phi", np.array([10.0, 20.0]) * scale)},
                    coords={"phi": [0.76, 0.78]}, attrs={"created": created, "study": "test"})
    (root / "datasets").mkdir(parents=True)
    ds.to_netcdf(root / "datasets" / "rheology.nc")
    (root / "figures").mkdir()
    (root / "figures" / "fig1.png").write_bytes(b"png" + created.encode())
    if extra:
        (root / "figures" / "fig2.png").write_bytes(b"png")
    return root


@pytest.mark.parametrize(("scale", "created", "extra", "agree"), [
    (1.0, "2026-01-02", False, True),                  # only the creation time differs
    (1.0 + ROUNDOFF_CHANGE, "2026-01-01", False, True),  # round-off
    (1.0 + LARGE_CHANGE, "2026-01-01", False, False),  # a real difference in a value
    (1.0, "2026-01-01", True, False),                  # a figure missing from one run
])
def test_compare(tmp_path, scale, created, extra, agree):
    a = _results(tmp_path / "a")
    b = _results(tmp_path / "b", scale=scale, created=created, extra=extra)
    assert (compare_results.compare(a, b) == []) is agree


def test_nan_attributes_and_provenance_agree(tmp_path):
    """A NaN estimate equals itself; the commit of a copy outside git ('unknown') is
    provenance, not a result; the CI report is not a workflow output."""
    for name, commit in (("a", "65cc031"), ("b", "unknown")):
        root = _results(tmp_path / name)
        ds = xr.Dataset({"omega": ("run", [1.0])},
                        attrs={"omega_stderr": np.nan, "git_commit": commit})
        ds.to_netcdf(root / "datasets" / "spontaneous.nc")
    (tmp_path / "a" / "report.html").write_text("<html/>")
    assert compare_results.compare(tmp_path / "a", tmp_path / "b") == []
    xr.Dataset(attrs={"omega_stderr": 1.0}).to_netcdf(tmp_path / "b" / "datasets" / "x.nc")
    xr.Dataset(attrs={"omega_stderr": np.nan}).to_netcdf(tmp_path / "a" / "datasets" / "x.nc")
    assert any("omega_stderr" in p for p in compare_results.compare(tmp_path / "a",
                                                                    tmp_path / "b"))
