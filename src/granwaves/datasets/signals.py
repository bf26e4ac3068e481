"""signals.nc: what Fig. 1 and the Fig. 2 insets draw: the reference run's snapshot and
u_hat_z(t) trace, the autocorrelations of a sweep group and every run's spectrum."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

from granwaves.contract.catalogue import build_dataset
from granwaves.contract.run_file import SIGNAL_LABEL_KEYS as LABEL_KEYS
from granwaves.contract.run_file import SNAPSHOT
from granwaves.datasets.cf import in_group
from granwaves.errors import DatasetError

# Strain shown by Fig. 1b.
TRACE_STRAIN = 60.0


#: signals.nc's variables drawn from the reference run file alone (the rest come from
#: spontaneous.nc), and the reference's attributes it records.
REFERENCE_VARIABLES = (*SNAPSHOT, "u_hat_z", "trace_strain")
REFERENCE_ATTRS = ("cell_length", "gap_height", "pressure", "shear_rate_nominal", "phi_bulk",
                   "inertial_number")


@dataclass(frozen=True)
class Reference:
    """What signals.nc takes from its reference run: {name: values} of REFERENCE_VARIABLES
    and {name: value} of REFERENCE_ATTRS."""

    variables: dict[str, np.ndarray]
    attrs: dict[str, float]


def run_reference(reference: xr.Dataset) -> Reference:
    """The Reference of a run file: its snapshot and its u_hat_z(t) trace over TRACE_STRAIN
    (mode 1, in sqrt(P/rho), against gamma_dot t from the record's start)."""
    pressure = float(reference.attrs["pressure"])
    strain = reference["strain"].values
    keep = strain <= strain[0] + TRACE_STRAIN
    return Reference(
        {**{k: reference[k].values for k in SNAPSHOT},
         "u_hat_z": reference["u_hat_z"].sel(mode=1).values[keep] / np.sqrt(pressure),
         "trace_strain": strain[keep] - strain[0]},
        {k: float(reference.attrs[k]) for k in REFERENCE_ATTRS})


def carried_reference(published: xr.Dataset, reference_path: str) -> Reference:
    """The Reference a published signals.nc holds, for a reference published without its
    run file; DatasetError if that signals.nc is of another reference."""
    if published.attrs.get("reference_run") != reference_path:
        raise DatasetError(f"--carried: reference_run {published.attrs.get('reference_run')!r}"
                           f"; allowed: the signals.nc of reference {reference_path!r}")
    return Reference({k: published[k].values for k in REFERENCE_VARIABLES},
                     {k: float(published.attrs[k]) for k in REFERENCE_ATTRS})


def reduce_signals(reference: Reference, reference_path: str, spontaneous: xr.Dataset,
                   group: str) -> xr.Dataset:
    """results/datasets/signals.nc: the reference's snapshot and u_hat_z(t) trace
    (`reference`: run_reference of its run file, or carried_reference of the published
    signals.nc), the autocorrelations of the reference plus `group` (Fig. 1c) and every
    run's spectrum with its Gaussian fit (Fig. 2 insets)."""
    chosen = in_group(spontaneous, group) | (spontaneous["run"].values == reference_path)
    sub = spontaneous.isel(run=chosen)
    data = {
        **reference.variables,
        "autocorrelation": sub["autocorrelation"].values,
        "psd": spontaneous["psd"].values,
        "psd_gaussian_fit": spontaneous["psd_gaussian_fit"].values,
        "strain_lag": spontaneous["strain_lag"].values,
        "frequency": spontaneous["frequency"].values,
        **{k: spontaneous[k].values for k in spontaneous.coords if spontaneous[k].dims == ("run",)
           and k != "run_condition"},
        "c_run": sub["run"].values,
        **{f"c_{k}": sub[k].values for k in LABEL_KEYS},
    }
    return build_dataset("signals", data, "granwaves workflow-reduce signals",
                         {"reference_run": reference_path, **reference.attrs})
