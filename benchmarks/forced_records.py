"""Forced records sized from a study's measured |chi_z| errors (config/config.yaml, budget).

    python benchmarks/forced_records.py [EARLIER_forced.nc ...] results/datasets/forced.nc
        [--target 0.065] [--error-noise 0.2] [--budget 0.10]

Model: log(relative error of |chi_z|) = series scale + tone factor - log(record strain) / 2
(+ one offset per earlier study), least squares over every point of the datasets given (a
series: one replica's runs, as the comparison counts them; a tone: its omega / omega*). Several
studies of the same series pin the tone factors down better than one (each study's own fit
moves a row's record by tens of %); the offsets keep each study's overall level (its lock-in
settings) out of the others'. For each row of tones (one run) of the last dataset it prints
the record that brings the row's largest predicted error to --target, and the number of its
points expected above --budget when each error bar scatters about the prediction by
--error-noise in log (about 1/sqrt(2 (n_blocks - 1)) for a lock-in of n_blocks blocks, plus
the model's own misfit), with the cost of the forced records relative to the last
dataset's.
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
    ap.add_argument("forced", nargs="+",
                    help="forced.nc of one or more studies; the last one is sized")
    ap.add_argument("--target", type=float, default=0.065,
                    help="largest predicted relative error per row")
    ap.add_argument("--error-noise", type=float, default=0.2,
                    help="scatter of an error bar about its prediction [log]")
    ap.add_argument("--budget", type=float, default=0.10, help="the budget per point")
    args = ap.parse_args()

    points = [_points(xr.open_dataset(path), k) for k, path in enumerate(args.forced)]
    rel, record, runs, tone, series, cost_per_strain, study = (
        np.concatenate(column) for column in zip(*points, strict=True))
    last = study == len(args.forced) - 1
    names, tones = sorted(set(series)), sorted(set(tone))
    design = np.zeros((rel.size, len(names) + len(tones) + len(args.forced) - 1))
    for i in range(rel.size):
        design[i, names.index(series[i])] = 1
        design[i, len(names) + tones.index(tone[i])] = 1
        if not last[i]:
            design[i, len(names) + len(tones) + study[i]] = 1
    y = np.log(rel) + 0.5 * np.log(record)
    coef, _, rank, _ = np.linalg.lstsq(design, y, rcond=None)
    pred = design @ coef                                     # log(error * sqrt(record))
    misfit = np.sqrt(np.sum((y - pred) ** 2) / (rel.size - rank))
    print(f"{rel.size} points of {len(args.forced)} studies, {len(names)} series, "
          f"{len(tones)} tones; residual "
          f"{misfit:.3f} in log (the noise of one error bar plus the model's misfit)")
    old_cost = new_cost = expected = 0.0
    print(f"{'run (row of tones)':70s} {'record':>7s} {'sized':>6s} {'largest %':>9s}")
    for run in sorted(set(runs[last])):
        m = last & (runs == run)
        need = float(np.exp(2 * (pred[m].max() - np.log(args.target))))
        sized = 10 * np.ceil(need / 10)
        predicted = np.exp(pred[m]) / np.sqrt(sized)
        z = np.log(args.budget / predicted) / args.error_noise
        expected += float(np.sum(stats.norm.sf(z)))
        old_cost += (record[m][0] + FORCED_TRANSIENT) * cost_per_strain[m][0]
        new_cost += (sized + FORCED_TRANSIENT) * cost_per_strain[m][0]
        print(f"{run[:70]:70s} {record[m][0]:7.0f} {sized:6.0f} {100 * predicted.max():9.1f}")
    print(f"target {args.target:.3g}: forced cost x {new_cost / old_cost:.3f}; expected points "
          f"above {args.budget:.0%}: {expected:.2f} of {int(last.sum())}")


def _points(ds: xr.Dataset, study: int) -> tuple[np.ndarray, ...]:
    """Per forced point of one study: relative error of |chi_z|, record strain, run, tone
    (omega / omega*), series, relative cost per strain, and the study's index."""
    series = np.empty(ds.sizes["point"], dtype=object)
    for name, idx in forced_series(ds).items():
        series[idx] = name
    # relative cost per strain ~ steps per strain ~ sqrt(kn) (dt ~ t_c ~ 1/sqrt(kn))
    return ((ds["chi_amplitude_z_stderr"] / ds["chi_amplitude_z"]).values,
            ds["param_record_strain"].values, ds["run"].values.astype(str),
            np.round(ds["omega_ratio"].values, 3), series, np.sqrt(ds["param_kn"].values),
            np.full(ds.sizes["point"], study))


if __name__ == "__main__":
    main()
