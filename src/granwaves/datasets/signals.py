"""signals.nc: what Fig. 1 and the Fig. 2 insets draw: the reference run's snapshot and
u_hat_z(t) trace, the autocorrelations of a sweep group and every run's spectrum."""

from __future__ import annotations

import numpy as np
import xarray as xr

from granwaves.datasets.cf import finish, in_group, var
from granwaves.errors import DatasetError
from granwaves.runfile import SIGNAL_LABEL_KEYS as LABEL_KEYS

# Strain shown by Fig. 1b.
TRACE_STRAIN = 60.0


#: signals.nc's variables drawn from the reference run file alone (the rest come from
#: spontaneous.nc), and the reference's attributes it records.
REFERENCE_VARIABLES = ("grain_x", "grain_z", "grain_diameter", "wall_x", "wall_z",
                       "wall_diameter", "u_hat_z")
REFERENCE_ATTRS = ("cell_length", "gap_height", "pressure", "shear_rate_nominal", "phi_bulk",
                   "inertial_number")


def run_reference(reference: xr.Dataset) -> xr.Dataset:
    """What signals.nc takes from the reference run file (REFERENCE_VARIABLES, the
    trace_strain coordinate, REFERENCE_ATTRS): its snapshot and its u_hat_z(t) trace over
    TRACE_STRAIN, in sqrt(P/rho) over gamma_dot t."""
    pressure = float(reference.attrs["pressure"])
    strain = reference["strain"].values
    keep = strain <= strain[0] + TRACE_STRAIN
    u = reference["u_hat_z"].sel(mode=1).values[keep] / np.sqrt(pressure)
    data = {
        "grain_x": var("grain", reference["grain_x"].values, "d", "free grain centre x"),
        "grain_z": var("grain", reference["grain_z"].values, "d", "free grain centre z"),
        "grain_diameter": var("grain", reference["grain_diameter"].values, "d",
                              "free grain diameter"),
        "wall_x": var("wall_grain", reference["wall_x"].values, "d", "wall grain centre x"),
        "wall_z": var("wall_grain", reference["wall_z"].values, "d", "wall grain centre z"),
        "wall_diameter": var("wall_grain", reference["wall_diameter"].values, "d",
                             "wall grain diameter"),
        "u_hat_z": var("trace_strain", u, "sqrt(P/rho)",
                       "u_hat_z(t): projection of u_z on sin(pi z/H)"),
    }
    coords = {"trace_strain": ("trace_strain", strain[keep] - strain[0],
                               {"units": "1", "long_name": "gamma_dot t (nominal)"})}
    return xr.Dataset(data, coords=coords,
                      attrs={k: float(reference.attrs[k]) for k in REFERENCE_ATTRS})


def carried_reference(published: xr.Dataset, reference_path: str) -> xr.Dataset:
    """run_reference's part of a published signals.nc, for a reference published without
    its run file; DatasetError if that signals.nc is of another reference."""
    if published.attrs.get("reference_run") != reference_path:
        raise DatasetError(f"--carried: reference_run {published.attrs.get('reference_run')!r}"
                           f"; allowed: the signals.nc of reference {reference_path!r}")
    return xr.Dataset({k: published[k] for k in REFERENCE_VARIABLES},
                      attrs={k: float(published.attrs[k]) for k in REFERENCE_ATTRS})


def reduce_signals(reference: xr.Dataset, reference_path: str, spontaneous: xr.Dataset,
                   group: str) -> xr.Dataset:
    """results/datasets/signals.nc: the reference's snapshot and u_hat_z(t) trace
    (`reference`: run_reference of its run file, or carried_reference of the published
    signals.nc), the autocorrelations of the reference plus `group` (Fig. 1c) and every
    run's spectrum with its Gaussian fit (Fig. 2 insets)."""
    chosen = in_group(spontaneous, group) | (spontaneous["run"].values == reference_path)
    sub = spontaneous.isel(run=chosen)
    data = {
        **{k: reference[k] for k in REFERENCE_VARIABLES},
        "autocorrelation": var(("c_run", "strain_lag"), sub["autocorrelation"].values, "1",
                               "normalised autocorrelation C of u_hat_z"),
        "psd": var(("run", "frequency"), spontaneous["psd"].values,
                   spontaneous["psd"].attrs["units"], "PSD D(omega) of u_hat_z"),
        "psd_gaussian_fit": var(("run", "frequency"), spontaneous["psd_gaussian_fit"].values,
                                spontaneous["psd"].attrs["units"], "Gaussian fit of D"),
    }
    coords = {
        "strain_lag": spontaneous["strain_lag"],
        "frequency": spontaneous["frequency"],
        "run": spontaneous["run"].drop_vars("run_condition"),
        "c_run": ("c_run", sub["run"].values, {"units": "1", "long_name": "run path"}),
        **{f"c_{k}": ("c_run", sub[k].values, dict(sub[k].attrs)) for k in LABEL_KEYS},
    }
    return finish(xr.Dataset(data, coords=coords), "granwaves workflow-reduce signals",
                  reference_run=reference_path, **reference.attrs)
