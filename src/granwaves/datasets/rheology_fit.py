"""rheology.nc: the local rheology fitted to the spontaneous runs (docs/continuum.md):
f(phi) = b^2 / (phi_c - phi)^2, mu(phi) and the omega* power law, and the continuum model's
Rheology at those fits.

Fits use the measured bulk phi and the bulk shear rate; the paper's values are never an
input. A parameter the fit cannot identify is stored as NaN with the fit's message.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from granwaves.analysis.rheology import fit_friction, fit_omega_exponent, fit_pressure
from granwaves.continuum.rheology_law import Rheology
from granwaves.datasets.cf import finish, in_group, var
from granwaves.errors import DatasetError

N_PHI_GRID = 200


def _fit_vars(fit, units: dict, prefix: str = "") -> dict:
    out = {}
    for name in fit.names:
        value, err = fit.values[name], fit.stderr[name]
        out[prefix + name] = var((), np.nan if value is None else value, units[name],
                                 f"fitted {name}", fit_message=fit.message)
        out[prefix + name + "_stderr"] = var((), np.nan if err is None else err, units[name],
                                             f"standard error of {name}")
    return out


def reduce_rheology(spontaneous: xr.Dataset, group: str) -> xr.Dataset:
    """results/datasets/rheology.nc: f(phi), mu(phi) and omega*(phi_c - phi) fits.

    Scalars phi_c, b (Eq. 2), mu_c, delta_mu, a (Eq. 3), the omega* prefactor and exponent,
    each with its standard error; the mean FWHM/omega*; and the fitted curves on a phi grid.
    """
    sel = spontaneous.isel(run=in_group(spontaneous, group))
    if sel.sizes["run"] == 0:
        raise DatasetError(f"rheology.group: {group!r} holds no spontaneous run; allowed: "
                          f"a sweep group name of the spontaneous study")
    phi = sel["phi_bulk"].values
    pf = fit_pressure(phi, sel["reduced_pressure"].values,
                      sel["reduced_pressure_stderr"].values)
    mf = fit_friction(phi, sel["mu"].values, pf, sel["mu_stderr"].values)
    # the exponent from one estimator only: runs whose omega* another estimator stood in
    # for (the chosen one undefined there) are left out, and named
    chosen = spontaneous.attrs["omega_star_estimator"]
    same = sel["omega_star_estimator"].values == chosen
    of = fit_omega_exponent(phi[same], sel["omega_star"].values[same],
                            sel["omega_star_stderr"].values[same], pf)
    data = {**_fit_vars(pf, {"phi_c": "1", "b": "1"}),
            **_fit_vars(mf, {"mu_c": "1", "delta_mu": "1", "a": "1"}),
            **_fit_vars(of, {"prefactor": "1", "exponent": "1"}, "omega_star_")}
    ratio = sel["fwhm_over_omega_star"].values[same]
    data["fwhm_over_omega_star_mean"] = var((), float(np.mean(ratio)), "1",
                                            "mean FWHM / omega* over the runs of the omega* "
                                            "fit")
    data["fwhm_over_omega_star_stderr"] = var((), float(np.std(ratio, ddof=1)
                                                        / np.sqrt(ratio.size)), "1",
                                              "standard error of that mean")
    data["phi_fitted"] = var("fitted_run", phi, "1", "measured bulk phi of the fitted runs")
    coords = {"fitted_run": ("fitted_run", sel["run"].values,
                             {"units": "1", "long_name": "spontaneous run path"})}
    if pf.all_identifiable:
        phi_c, b = pf.values["phi_c"], pf.values["b"]
        grid = np.linspace(phi.min() - 0.01, min(phi.max() + 0.01, phi_c - 1e-3), N_PHI_GRID)
        coords["phi_grid"] = ("phi_grid", grid, {"units": "1", "long_name": "phi"})
        data["f_fit"] = var("phi_grid", b**2 / (phi_c - grid) ** 2, "1",
                            "fitted f(phi) = b^2 / (phi_c - phi)^2")
    return finish(xr.Dataset(data, coords=coords), "granwaves workflow-reduce rheology",
                  fitted_group=group, pressure_fit=pf.message, friction_fit=mf.message,
                  omega_fit=of.message, omega_fit_estimator=chosen,
                  omega_fit_left_out=", ".join(
                      f"{r} ({e})" for r, e in zip(sel["run"].values[~same],
                                                  sel["omega_star_estimator"].values[~same],
                                                  strict=True)) or "none")


def rheology_of(rheology: xr.Dataset, g: float = 0.0) -> Rheology:
    """The continuum model's Rheology at the fitted parameters; DatasetError naming any
    parameter the fits could not identify."""
    names = ("phi_c", "a", "b", "mu_c", "delta_mu")
    values = {n: float(rheology[n]) for n in names}
    missing = [n for n, v in values.items() if not np.isfinite(v)]
    if missing:
        raise DatasetError(f"rheology: {missing} not identified "
                          f"({rheology.attrs.get('friction_fit', '')}); allowed: a phi range "
                          "that identifies every parameter of Eqs. 2-3")
    return Rheology(g=g, **values)
