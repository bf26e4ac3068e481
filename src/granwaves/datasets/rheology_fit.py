"""rheology.nc: the local rheology fitted to the spontaneous conditions (docs/continuum.md):
f(phi) = b^2 / (phi_c - phi)^2, mu(phi) and the omega_0 power law, and the continuum
model's Rheology at those fits.

Each point of a fit is a condition of the fitted sweep group, its replicas pooled
(spontaneous.nc, dim `condition`; errors hold the scatter between replicas); conditions with
no stationary replica are left out and named. Every fit reports chi^2/dof and inflates its
errors by sqrt(chi^2/dof) where that exceeds 1 (analysis.rheology.with_goodness_of_fit).
The omega power law is fitted with the pooled phi's error carried as an effective variance,
and again without its lowest phi. The paper's values are never an input; a parameter the fit
cannot identify is stored as NaN with the fit's message.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from granwaves.analysis.rheology import (
    FitResult,
    fit_friction,
    fit_omega_exponent,
    fit_pressure,
    with_goodness_of_fit,
)
from granwaves.analysis.series import AnalysisError
from granwaves.continuum.rheology_law import Rheology
from granwaves.contract.catalogue import build_dataset
from granwaves.datasets.conditions import in_condition_group
from granwaves.errors import DatasetError

N_PHI_GRID = 200
#: The fits of rheology.nc, each with chi2_per_dof, dof and error_scale variables.
FITS = ("pressure_fit", "friction_fit", "omega_fit", "omega_fit_without_lowest_phi")


def _fit_vars(fit, prefix: str = "") -> tuple[dict, dict]:
    """A fit's parameters and their errors {name: value} (NaN where not identified), and
    each parameter's fit_message {name: {fit_message}}."""
    out, messages = {}, {}
    for name in fit.names:
        value, err = fit.values[name], fit.stderr[name]
        out[prefix + name] = np.nan if value is None else value
        out[prefix + name + "_stderr"] = np.nan if err is None else err
        messages[prefix + name] = {"fit_message": fit.message}
    return out, messages


def _goodness_vars(name: str, goodness) -> dict:
    nan = goodness is None
    return {f"{name}_chi2_per_dof": np.nan if nan else goodness.chi2_per_dof,
            f"{name}_dof": np.nan if nan else float(goodness.dof),
            f"{name}_error_scale": np.nan if nan else goodness.error_scale}


def _omega_fit(phi, phi_err, omega, omega_err, pressure_fit):
    """The omega power law with the phi error as an effective variance: sigma_log^2 =
    (s_omega/omega)^2 + (x s_phi / (phi_c - phi))^2, x from a first fit without it."""
    first = fit_omega_exponent(phi, omega, omega_err, pressure_fit)
    exponent = first.values["exponent"]
    if exponent is None:
        return with_goodness_of_fit(first)
    phi_c = pressure_fit.values["phi_c"]
    log_sigma = np.hypot(omega_err / omega, exponent * phi_err / (phi_c - phi))
    return with_goodness_of_fit(fit_omega_exponent(phi, omega, omega * log_sigma,
                                                   pressure_fit))


def _unfitted(names, message) -> FitResult:
    return FitResult(names=names, values=dict.fromkeys(names), stderr=dict.fromkeys(names),
                     covariance=np.full((len(names),) * 2, np.nan), residuals=np.array([]),
                     chi2=np.nan, dof=0, identifiable=dict.fromkeys(names, False),
                     message=message)


def reduce_rheology(spontaneous: xr.Dataset, group: str) -> xr.Dataset:
    """results/datasets/rheology.nc: f(phi), mu(phi) and omega_0(phi_c - phi) fits over the
    pooled conditions of sweep group `group`.

    Scalars phi_c, b (Eq. 2), mu_c, delta_mu, a (Eq. 3), the omega* prefactor and exponent
    (the study's estimator: omega_0 in config/config.yaml), with and without the lowest phi,
    each with its standard error; chi^2/dof of each fit; the mean FWHM/omega_0; the fitted
    curves on a phi grid.
    """
    in_group = in_condition_group(spontaneous, group)
    if not in_group.any():
        raise DatasetError(f"rheology.group: {group!r} holds no spontaneous run; allowed: "
                           f"a sweep group name of the spontaneous study")
    stationary = spontaneous["condition_stationary"].values.astype(bool)
    sel = spontaneous.isel(condition=in_group & stationary)
    non_stationary = spontaneous["condition"].values[in_group & ~stationary]
    if sel.sizes["condition"] == 0:
        raise DatasetError(f"rheology.group: {group!r}: no condition has a stationary "
                           f"replica ({', '.join(non_stationary)}); allowed: stationary runs")

    def pooled(name):
        return sel[f"pooled_{name}"].values, sel[f"pooled_{name}_stderr"].values

    phi, phi_err = pooled("phi_bulk")
    f, f_err = pooled("reduced_pressure")
    mu, mu_err = pooled("mu")
    pf, p_good = with_goodness_of_fit(fit_pressure(phi, f, f_err))
    mf, m_good = with_goodness_of_fit(fit_friction(phi, mu, pf, mu_err))
    # the exponent from the chosen estimator's replicas only; conditions with none (the
    # estimator undefined for every replica) are left out, and named
    omega, omega_err = pooled("omega_star")
    ok = np.isfinite(omega) & np.isfinite(omega_err) & (omega_err > 0)
    phi_err = np.where(np.isfinite(phi_err), phi_err, 0.0)  # one replica, no block error
    of, o_good = _omega_fit(phi[ok], phi_err[ok], omega[ok], omega_err[ok], pf)
    lowest = sel["condition"].values[ok][np.argmin(phi[ok])]
    rest = ok & (sel["condition"].values != lowest)
    try:
        ol, l_good = _omega_fit(phi[rest], phi_err[rest], omega[rest], omega_err[rest], pf)
    except AnalysisError as err:
        ol, l_good = _unfitted(("prefactor", "exponent"), str(err)), None
    data, messages = {}, {}
    for fit, prefix in ((pf, ""), (mf, ""), (of, "omega_star_"),
                        (ol, "omega_star_without_lowest_phi_")):
        values, message = _fit_vars(fit, prefix)
        data.update(values)
        messages.update(message)
    for name, goodness in zip(FITS, (p_good, m_good, o_good, l_good), strict=True):
        data.update(_goodness_vars(name, goodness))
    ratio = pooled("fwhm_over_shear_rate")[0] / pooled("omega0_over_shear_rate")[0]
    ratio = ratio[np.isfinite(ratio)]
    data["fwhm_over_omega0_mean"] = float(np.mean(ratio)) if ratio.size else np.nan
    data["fwhm_over_omega0_stderr"] = (float(np.std(ratio, ddof=1) / np.sqrt(ratio.size))
                                       if ratio.size > 1 else np.nan)
    data["phi_fitted"] = phi
    data["fitted_condition"] = sel["condition"].values
    if pf.all_identifiable:
        phi_c, b = pf.values["phi_c"], pf.values["b"]
        grid = np.linspace(phi.min() - 0.01, min(phi.max() + 0.01, phi_c - 1e-3), N_PHI_GRID)
        data["phi_grid"] = grid
        data["f_fit"] = b**2 / (phi_c - grid) ** 2
    chosen = spontaneous.attrs["omega_star_estimator"]
    left_out = [f"{c} (no replica by {chosen})" for c in sel["condition"].values[~ok]]
    attrs = {"fitted_group": group, "pressure_fit": pf.message, "friction_fit": mf.message,
             "omega_fit": of.message, "omega_fit_without_lowest_phi": ol.message,
             "omega_fit_estimator": chosen, "omega_fit_lowest_phi": str(lowest),
             "omega_fit_left_out": ", ".join(left_out) or "none",
             "non_stationary_left_out": ", ".join(non_stationary) or "none"}
    return build_dataset("rheology", data, "granwaves workflow-reduce rheology", attrs,
                         extra_attrs=messages)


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
