"""The datasets pass the CF 1.10 and ACDD 1.3 checks of the IOOS compliance checker: no check
of high priority fails, but for the one documented absence (no CF standard_name fits a
quantity of a non-dimensionalised granular flow: granwaves.contract.discovery). Checked on
the datasets the synthetic study writes (through the same builder as the workflow's) and on
the published ones (results/datasets/)."""

import warnings
from importlib.metadata import version
from pathlib import Path

import pytest
import synthetic_runs as syn

from granwaves.contract.catalogue import DATASETS
from granwaves.contract.check import check

checker = pytest.importorskip("compliance_checker.runner")

PUBLISHED = Path(__file__).resolve().parents[1] / "results" / "datasets"
CHECKS = ("cf:1.10", "acdd:1.3")
#: The only message a failing high-priority check may hold.
NO_STANDARD_NAME = "standard_name"
#: A checker exception on string coordinates (a limitation of the checker, not of the data).
CHECKER_LIMITS = {"check_coordinate_variables_strict_monotonicity"}


def high_priority_failures(path: Path) -> list[str]:
    """Each failed high-priority check of `path` with its messages, and each check that
    raised (but those of CHECKER_LIMITS)."""
    suite = checker.CheckSuite()
    suite.load_all_available_checkers()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = suite.load_dataset(str(path))
        try:
            results = suite.run_all(ds, list(CHECKS), skip_checks=[])
        finally:  # a netCDF4 handle left to the collector can crash a later open
            ds.close()
    out = []
    for name, (groups, errors) in results.items():
        out += [f"{name} {check}: raised {err[0]!r}" for check, err in errors.items()
                if check not in CHECKER_LIMITS]
        for item in suite.build_structure(name, groups, path.name)["high_priorities"]:
            failed = item.value[0] < item.value[1] if isinstance(item.value, tuple) \
                else not item.value
            msgs = [m for m in item.msgs if m != NO_STANDARD_NAME]
            if failed and msgs:
                out.append(f"{name} {item.name}: {msgs}")
    return out


def _passes(path: Path, kind: str) -> None:
    import xarray as xr

    with xr.open_dataset(path) as ds:
        assert check(ds, DATASETS[kind]) == []
        assert ds.attrs["product_version"] == version("granwaves")
    assert high_priority_failures(path) == []


# (bulk_forced.nc: forced.nc's spec; the synthetic study has no Lees-Edwards forced run)
@pytest.mark.parametrize("kind", [k for k in DATASETS if k != "bulk_forced"])
def test_a_reduced_dataset_equals_its_spec_and_passes_cf_and_acdd(kind):
    _, root = syn.cached_datasets()
    _passes(Path(root) / "datasets" / f"{kind}.nc", kind)


@pytest.mark.parametrize("kind", list(DATASETS))
def test_published_dataset_equals_its_spec_and_passes_cf_and_acdd(kind):
    _passes(PUBLISHED / f"{kind}.nc", kind)


def test_the_check_fails_a_dataset_without_discovery_metadata(tmp_path):
    """The oracle can fail: a reduced dataset without its title and with a unit UDUNITS
    cannot parse is refused."""
    import xarray as xr

    _, root = syn.cached_datasets()
    with xr.open_dataset(Path(root) / "datasets" / "rheology.nc") as ds:
        bad = ds.load()
    assert high_priority_failures(Path(root) / "datasets" / "rheology.nc") == []
    del bad.attrs["title"]
    bad["phi_c"].attrs["units"] = "code force/length"
    bad.to_netcdf(tmp_path / "bad.nc")
    failures = "\n".join(high_priority_failures(tmp_path / "bad.nc"))
    assert "title" in failures
    assert "UDUNITS" in failures
