"""Are the lock-in's blocks independent? Its error bars at several block counts, on real runs.

    python benchmarks/lockin_blocks.py RESULTS_ROOT [--blocks 4 8 16 32]

For every forced run file under RESULTS_ROOT/runs/forced, the |chi_z| standard error of each
tone with each block count (analysis.summary.forced_response). Where the noise decorrelates
within a block, the expected error does not depend on the count and only its scatter shrinks
(~1/sqrt(2 (n - 1)) in log); blocks shorter than the noise's memory make the error bars too
small. Prints, per block count, the median and spread over all points of
log(stderr_n / stderr_8) and the number of points whose lowest tone is left with fewer than
one period per block (refused).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import xarray as xr

from granwaves.analysis.series import AnalysisError
from granwaves.analysis.summary import forced_response

REFERENCE_BLOCKS = 8


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root", type=Path, help="a study's results root (its runs/forced/**/run.nc)")
    ap.add_argument("--blocks", type=int, nargs="+", default=[4, 8, 16, 32])
    args = ap.parse_args()
    files = sorted((args.root / "runs" / "forced").rglob("run.nc"))
    if not files:
        raise SystemExit(f"{args.root}: no runs/forced/**/run.nc; allowed: a results root")
    counts = sorted(set(args.blocks) | {REFERENCE_BLOCKS})
    rel = {n: [] for n in counts}
    refused = {n: 0 for n in counts}
    for file in files:
        with xr.open_dataset(file) as ds:
            ds = ds.load()
        errors = {}
        for n in counts:
            try:
                errors[n] = forced_response(ds, n_blocks=n).sel(component="z")[
                    "chi_amplitude_stderr"].values
            except AnalysisError:
                refused[n] += 1
        for n in counts:
            if n in errors and REFERENCE_BLOCKS in errors:
                rel[n].append(np.log(errors[n] / errors[REFERENCE_BLOCKS]))
    print(f"{len(files)} forced runs; log(stderr with n blocks / with {REFERENCE_BLOCKS})")
    print(f"{'n':>4s} {'points':>6s} {'median':>8s} {'mean':>8s} {'sd':>6s} {'runs refused':>12s}")
    for n in counts:
        r = np.concatenate(rel[n]) if rel[n] else np.array([])
        if r.size:
            print(f"{n:4d} {r.size:6d} {np.median(r):8.3f} {r.mean():8.3f} {r.std(ddof=1):6.3f} "
                  f"{refused[n]:12d}")
        else:
            print(f"{n:4d} {0:6d} {'-':>8s} {'-':>8s} {'-':>6s} {refused[n]:12d}")


if __name__ == "__main__":
    main()
