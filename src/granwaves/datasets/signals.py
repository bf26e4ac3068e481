"""signals.nc: what Fig. 1 and the Fig. 2 insets draw: the reference run's snapshot and
u_hat_z(t) trace, the autocorrelations of a sweep group and every run's spectrum."""

from __future__ import annotations

import numpy as np
import xarray as xr

from granwaves.datasets.cf import finish, in_group, var
from granwaves.runfile import SIGNAL_LABEL_KEYS as LABEL_KEYS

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
        "autocorrelation": var(("c_run", "strain_lag"), sub["autocorrelation"].values, "1",
                               "normalised autocorrelation C of u_hat_z"),
        "psd": var(("run", "frequency"), spontaneous["psd"].values,
                   spontaneous["psd"].attrs["units"], "PSD D(omega) of u_hat_z"),
        "psd_gaussian_fit": var(("run", "frequency"), spontaneous["psd_gaussian_fit"].values,
                                spontaneous["psd"].attrs["units"], "Gaussian fit of D"),
    }
    coords = {
        "trace_strain": ("trace_strain", strain[keep] - strain[0],
                         {"units": "1", "long_name": "gamma_dot t (nominal)"}),
        "strain_lag": spontaneous["strain_lag"],
        "frequency": spontaneous["frequency"],
        "run": spontaneous["run"].drop_vars("run_condition"),
        "c_run": ("c_run", sub["run"].values, {"units": "1", "long_name": "run path"}),
        **{f"c_{k}": ("c_run", sub[k].values, dict(sub[k].attrs)) for k in LABEL_KEYS},
    }
    attrs = {"reference_run": reference_path,
             "cell_length": float(reference.attrs["cell_length"]),
             "gap_height": float(reference.attrs["gap_height"]), "pressure": pressure,
             "shear_rate_nominal": rate, "phi_bulk": float(reference.attrs["phi_bulk"]),
             "inertial_number": float(reference.attrs["inertial_number"])}
    return finish(xr.Dataset(data, coords=coords), "granwaves workflow-reduce signals",
                  **attrs)
