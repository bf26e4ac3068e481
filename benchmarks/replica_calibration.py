"""The within-run errors calibrated on the study's own independent replicas.

    .venv/bin/python benchmarks/replica_calibration.py [results/datasets/spontaneous.nc]
        [--min-replicas 6]

For each condition of spontaneous.nc with at least --min-replicas stationary replicas (the
one replica rule's selection), each estimator the study reports: every replica predicted
from the others (leave-one-out, their line against phi_bulk, at its own phi_bulk:
analysis.calibration.replica_calibration), its reported error against the scatter the
predictions leave, and the coverage of its 68 % and 95 % Student-t intervals. With R
replicas a coverage is known to about sqrt(0.95 * 0.05 / R) (+-7 % at R = 10). Prints a
Markdown table for docs/analysis.md ("Errors").
"""

from __future__ import annotations

import argparse

import numpy as np
import xarray as xr

from granwaves.analysis.calibration import replica_calibration
from granwaves.analysis.series import AnalysisError

#: Estimator -> (variable of spontaneous.nc, its stderr, corrected to a common phi_bulk).
ESTIMATORS = {
    "omega_0 (oscillator fit)": ("omega0_oscillator", "omega0_oscillator_stderr", True),
    "Q (oscillator fit)": ("quality_oscillator", "quality_oscillator_stderr", True),
    "FWHM (oscillator fit)": ("fwhm_oscillator", "fwhm_oscillator_stderr", True),
    "omega* (ACF first maximum)": ("omega_star_autocorrelation",
                                   "omega_star_autocorrelation_stderr", True),
    "P": ("pressure", "pressure_stderr", True),
    "mu": ("mu", "mu_stderr", True),
    "phi_bulk": ("phi_bulk", "phi_bulk_stderr", False),
}
DOF = 7  # the study's 8 jackknife groups / blocks per run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dataset", nargs="?", default="results/datasets/spontaneous.nc")
    parser.add_argument("--min-replicas", type=int, default=6)
    args = parser.parse_args()
    with xr.open_dataset(args.dataset) as ds:
        ds = ds.load()
    print("| condition | estimator | corrected to phi_bulk | predicted sd (rms) | observed sd "
          "| ratio | rms z | 68 % | 95 % | replicas |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for k, condition in enumerate(ds["condition"].values):
        runs = (ds["run_condition"].values == condition) & (ds["stationary"].values == 1)
        if runs.sum() < args.min_replicas:
            continue
        label = str(ds["condition_swept_values"].values[k]) or str(condition)
        phi = ds["phi_bulk"].values[runs]
        for name, (var, err, corrected) in ESTIMATORS.items():
            if var not in ds:
                continue
            try:
                row = replica_calibration(name, ds[var].values[runs], ds[err].values[runs],
                                          DOF, phi if corrected else None)
            except AnalysisError as exc:  # too few finite values: say so in the table
                print(f"| {label} | {name} | | {exc} | | | | | | |")
                continue
            print(f"| {label} | {name} | {'yes' if corrected else 'no'} | "
                  f"{row.predicted_sd:.3g} | {row.observed_sd:.3g} | {row.ratio:.2f} | "
                  f"{row.rms_z:.2f} | {row.coverage_68:.2f} | {row.coverage_95:.2f} | "
                  f"{row.n_replicas} |")
    print(f"\n(errors with {DOF} dof; z from the leave-one-out prediction; a Student-t_{DOF} "
          f"z has rms {np.sqrt(DOF / (DOF - 2)):.2f})")


if __name__ == "__main__":
    main()
