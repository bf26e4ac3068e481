"""Forced records sized from a study's measured |chi_z| errors (config/config.yaml, budget).

    python benchmarks/forced_records.py results/datasets/forced.nc [--target 0.065]
        [--error-noise 0.2] [--budget 0.10]

Model: log(relative error of |chi_z|) = series scale + tone factor - log(record strain) / 2,
least squares over every point of forced.nc (a series: one replica's runs, as the comparison
counts them; a tone: its omega / omega*). For each row of tones (one run) it prints the
record that brings the row's largest predicted error to --target, and the number of points
expected above --budget when each error bar scatters about the prediction by --error-noise
in log (about 1/sqrt(2 (n_blocks - 1)) for a lock-in of n_blocks blocks, plus the model's
own misfit), with the cost of the forced records relative to the dataset's.
"""

from __future__ import annotations

import argparse

import numpy as np
import xarray as xr
from scipy import stats

from granwaves.datasets.compare import forced_series

FORCED_TRANSIENT = 15.0   # strain before each forced record (config/config.yaml)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("forced", help="a study's forced.nc")
    ap.add_argument("--target", type=float, default=0.065,
                    help="largest predicted relative error per row")
    ap.add_argument("--error-noise", type=float, default=0.2,
                    help="scatter of an error bar about its prediction [log]")
    ap.add_argument("--budget", type=float, default=0.10, help="the budget per point")
    args = ap.parse_args()

    ds = xr.open_dataset(args.forced)
    rel = (ds["chi_amplitude_z_stderr"] / ds["chi_amplitude_z"]).values
    record = ds["param_record_strain"].values
    runs = ds["run"].values.astype(str)
    tone = np.round(ds["omega_ratio"].values, 3)
    series = np.empty(rel.size, dtype=object)
    for name, idx in forced_series(ds).items():
        series[idx] = name
    # relative cost per strain ~ steps per strain ~ sqrt(kn) (dt ~ t_c ~ 1/sqrt(kn))
    cost_per_strain = np.sqrt(ds["param_kn"].values)
    names, tones = sorted(set(series)), sorted(set(tone))
    design = np.zeros((rel.size, len(names) + len(tones)))
    for i in range(rel.size):
        design[i, names.index(series[i])] = 1
        design[i, len(names) + tones.index(tone[i])] = 1
    y = np.log(rel) + 0.5 * np.log(record)
    coef, _, rank, _ = np.linalg.lstsq(design, y, rcond=None)
    pred = design @ coef                                     # log(error * sqrt(record))
    misfit = np.sqrt(np.sum((y - pred) ** 2) / (rel.size - rank))
    print(f"{rel.size} points, {len(names)} series, {len(tones)} tones; residual "
          f"{misfit:.3f} in log (the noise of one error bar plus the model's misfit)")
    old_cost = new_cost = expected = 0.0
    print(f"{'run (row of tones)':70s} {'record':>7s} {'sized':>6s} {'largest %':>9s}")
    for run in sorted(set(runs)):
        m = runs == run
        need = float(np.exp(2 * (pred[m].max() - np.log(args.target))))
        sized = 10 * np.ceil(need / 10)
        predicted = np.exp(pred[m]) / np.sqrt(sized)
        z = np.log(args.budget / predicted) / args.error_noise
        expected += float(np.sum(stats.norm.sf(z)))
        old_cost += (record[m][0] + FORCED_TRANSIENT) * cost_per_strain[m][0]
        new_cost += (sized + FORCED_TRANSIENT) * cost_per_strain[m][0]
        print(f"{run[:70]:70s} {record[m][0]:7.0f} {sized:6.0f} {100 * predicted.max():9.1f}")
    print(f"target {args.target:.3g}: forced cost x {new_cost / old_cost:.3f}; expected points "
          f"above {args.budget:.0%}: {expected:.2f} of {rel.size}")


if __name__ == "__main__":
    main()
