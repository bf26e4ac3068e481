"""The wall layers' share of the DEM-model frequency offset: mode 1 of the continuum model on
each run's measured base state against the uniform model (g = 2), at the study's fitted
rheology (the README's "The wider gap" numbers).

    .venv/bin/python benchmarks/base_state_shift.py WORKDIR RUN_PATH [RUN_PATH ...]

WORKDIR: where the study ran (it needs the run files, which are not published); RUN_PATH:
spontaneous run paths under <root>/runs/spontaneous, e.g. phi~0.78/seed~1. A few minutes per
H = 80 run.
"""

import argparse
from pathlib import Path

import xarray as xr

from granwaves.continuum.base_state import predict_run_on_base_state
from granwaves.datasets.rheology_fit import rheology_of


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("workdir", type=Path)
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--root", default="results", help="the study's results root")
    args = parser.parse_args()
    root = args.workdir / args.root
    law = rheology_of(xr.open_dataset(root / "datasets" / "rheology.nc"), g=2.0)
    for path in args.runs:
        with xr.open_dataset(root / "runs" / "spontaneous" / path / "run.nc") as ds:
            run = ds.load()
        p = predict_run_on_base_state(run, law, n_modes=1)
        base = float(p["omega0_oscillator"].values[0])
        uniform = float(p["omega0_oscillator_uniform"].values[0])
        print(f"{path}: omega_0/gamma_dot base state {base:.3f}, uniform {uniform:.3f}, "
              f"shift {base / uniform - 1:+.1%}", flush=True)


if __name__ == "__main__":
    main()
