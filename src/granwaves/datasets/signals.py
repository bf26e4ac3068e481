"""signals.nc: what Fig. 1 and the Fig. 2 insets draw: the reference run's snapshot and
u_hat_z(t) trace, the autocorrelations of a sweep group and every run's spectrum."""

from __future__ import annotations

import numpy as np
import xarray as xr

from granwaves.contract.build import build_dataset
from granwaves.contract.run_file import SIGNAL_LABEL_KEYS as LABEL_KEYS
from granwaves.contract.run_file import SNAPSHOT
from granwaves.datasets.cf import in_group

# Strain shown by Fig. 1b.
TRACE_STRAIN = 60.0


def reduce_signals(reference: xr.Dataset, reference_path: str, spontaneous: xr.Dataset,
                   group: str) -> xr.Dataset:
    """results/datasets/signals.nc: the reference run's snapshot and u_hat_z(t) trace (in
    sqrt(P/rho) over gamma_dot t), the autocorrelations of the reference plus `group`
    (Fig. 1c) and every run's spectrum with its Gaussian fit (Fig. 2 insets)."""
    pressure = float(reference.attrs["pressure"])
    rate = float(reference.attrs["shear_rate_nominal"])
    strain = reference["strain"].values
    keep = strain <= strain[0] + TRACE_STRAIN
    u = reference["u_hat_z"].sel(mode=1).values[keep] / np.sqrt(pressure)
    chosen = in_group(spontaneous, group) | (spontaneous["run"].values == reference_path)
    sub = spontaneous.isel(run=chosen)
    data = {
        **{k: reference[k].values for k in SNAPSHOT},
        "u_hat_z": u,
        "autocorrelation": sub["autocorrelation"].values,
        "psd": spontaneous["psd"].values,
        "psd_gaussian_fit": spontaneous["psd_gaussian_fit"].values,
        "trace_strain": strain[keep] - strain[0],
        "strain_lag": spontaneous["strain_lag"].values,
        "frequency": spontaneous["frequency"].values,
        **{k: spontaneous[k].values for k in spontaneous.coords if spontaneous[k].dims == ("run",)
           and k != "run_condition"},
        "c_run": sub["run"].values,
        **{f"c_{k}": sub[k].values for k in LABEL_KEYS},
    }
    attrs = {"reference_run": reference_path,
             "cell_length": float(reference.attrs["cell_length"]),
             "gap_height": float(reference.attrs["gap_height"]), "pressure": pressure,
             "shear_rate_nominal": rate, "phi_bulk": float(reference.attrs["phi_bulk"]),
             "inertial_number": float(reference.attrs["inertial_number"])}
    return build_dataset("signals", data, "granwaves workflow-reduce signals", attrs)
