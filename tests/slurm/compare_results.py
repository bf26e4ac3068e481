"""Compare the results folders of two workflow runs of the same config (tests/slurm/run.sh).

    python tests/slurm/compare_results.py LOCAL_RESULTS SLURM_RESULTS

The same files must exist in both (datasets, run files, figures); every netCDF file must hold
the same variables with the same values (to RELATIVE_TOLERANCE: the same code on the same
machine; only the summation order of a reduction may differ) and the same attributes except
those that name when or where a file was made. Figures are compared by name and non-zero size:
their bytes carry creation dates. Exit status 0 when they agree, 1 with the differences listed.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import xarray as xr

RELATIVE_TOLERANCE = 1e-12
# Attributes allowed to differ between two runs of the same config: time stamps, and the
# commit (a copy of the tree outside git records 'unknown').
VOLATILE_ATTRS = {"created", "history", "git_commit", "source"}
# Files of a results folder that are not workflow outputs (`snakemake --report` in CI).
NOT_OUTPUTS = {"report.html"}
FIGURE_SUFFIXES = {".pdf", ".png", ".svg"}


def _files(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")
            if p.is_file() and not p.name.startswith(".") and p.name not in NOT_OUTPUTS}


def _attrs(obj) -> dict:
    return {k: v for k, v in obj.attrs.items() if k not in VOLATILE_ATTRS}


def _same_attr(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    numeric = np.issubdtype(a.dtype, np.number) and np.issubdtype(b.dtype, np.number)
    return bool(np.array_equal(a, b, equal_nan=numeric))


def compare_netcdf(a: Path, b: Path) -> list[str]:
    """Differences between two netCDF files (empty when they agree)."""
    out = []
    with xr.open_dataset(a) as da, xr.open_dataset(b) as db:
        names_a, names_b = set(da.variables), set(db.variables)
        if names_a != names_b:
            out.append(f"variables differ: only in {a}: {sorted(names_a - names_b)}, "
                       f"only in {b}: {sorted(names_b - names_a)}")
        for name in sorted(names_a & names_b):
            va, vb = da[name], db[name]
            if va.dims != vb.dims or va.shape != vb.shape:
                out.append(f"{name}: dims {va.dims}{va.shape} vs {vb.dims}{vb.shape}")
                continue
            xa, xb = va.values, vb.values
            if np.issubdtype(xa.dtype, np.number):
                if not np.allclose(xa, xb, rtol=RELATIVE_TOLERANCE, atol=0.0, equal_nan=True):
                    diff = np.nanmax(np.abs(xa.astype(float) - xb.astype(float)))
                    out.append(f"{name}: values differ (max |difference| {diff:.3g})")
            elif not np.array_equal(xa, xb):
                out.append(f"{name}: values differ")
            if _attrs(va).keys() != _attrs(vb).keys() or not all(
                    _same_attr(_attrs(va)[k], _attrs(vb)[k]) for k in _attrs(va)):
                out.append(f"{name}: attributes differ")
        ga, gb = _attrs(da), _attrs(db)
        for key in sorted(set(ga) | set(gb)):
            if key not in ga or key not in gb or not _same_attr(ga[key], gb[key]):
                out.append(f"global attribute {key!r}: {ga.get(key)!r} vs {gb.get(key)!r}")
    return out


def compare(root_a: Path, root_b: Path) -> list[str]:
    """Differences between two results folders (empty when they agree)."""
    files_a, files_b = _files(root_a), _files(root_b)
    problems = []
    if not files_a:
        problems.append(f"{root_a}: no files")
    for name in sorted(files_a ^ files_b):
        where = root_a if name in files_a else root_b
        problems.append(f"{name}: only in {where}")
    for name in sorted(files_a & files_b):
        pa, pb = root_a / name, root_b / name
        if pa.suffix == ".nc":
            problems += [f"{name}: {p}" for p in compare_netcdf(pa, pb)]
        elif pa.suffix in FIGURE_SUFFIXES and (pa.stat().st_size == 0 or pb.stat().st_size == 0):
            problems.append(f"{name}: empty figure")
    return problems


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__.splitlines()[2].strip(), file=sys.stderr)
        return 2
    root_a, root_b = Path(argv[0]), Path(argv[1])
    problems = compare(root_a, root_b)
    for p in problems:
        print(f"  differs: {p}")
    n_nc = sum(name.endswith(".nc") for name in _files(root_a))
    n_fig = sum(Path(name).suffix in FIGURE_SUFFIXES for name in _files(root_a))
    verdict = "DIFFER" if problems else "agree"
    print(f"  {len(_files(root_a))} files ({n_nc} netCDF, {n_fig} figures): {verdict}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
