"""Datasets derived from the reduced ones: rheology fits, the continuum model at the fitted
rheology, and the signals that Fig. 1 and the Fig. 2 insets draw (SPEC §4-§6).

Fits use the measured bulk phi and the bulk shear rate; the paper's earlier values are never
an input. A parameter the fit cannot identify is stored as NaN with the fit's message.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import xarray as xr

from granwaves.analysis.rheology import fit_friction, fit_omega_exponent, fit_pressure
from granwaves.continuum.fit import fit_bulk_viscosity
from granwaves.continuum.forced import (
    frequency_prediction,
    resonance_curves,
    standing_wave_frequency,
)
from granwaves.continuum.rheology_law import Rheology
from granwaves.datasets.runs import TRACE_STRAIN, ReduceError, finish, in_group, var

# DEM points used by the g fit: omega within this factor of the model's resonance.
G_FIT_WINDOW = (0.7, 1.4)
N_PHI_GRID = 200
# The Fig. 2a model line: N_PREDICTION phi values over the measured range +- PHI_MARGIN
# (each needs a root search of the forced problem), kept PHI_MARGIN away from phi_c.
N_PREDICTION = 25
PHI_MARGIN = 0.005
# What labels a Fig. 1c curve.
LABEL_KEYS = ("kappa_n", "kappa_t", "restitution", "phi_bulk")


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
        raise ReduceError(f"rheology.group: {group!r} holds no spontaneous run; allowed: "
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
    """The continuum model's Rheology at the fitted parameters; ReduceError naming any
    parameter the fits could not identify."""
    names = ("phi_c", "a", "b", "mu_c", "delta_mu")
    values = {n: float(rheology[n]) for n in names}
    missing = [n for n, v in values.items() if not np.isfinite(v)]
    if missing:
        raise ReduceError(f"rheology: {missing} not identified "
                          f"({rheology.attrs.get('friction_fit', '')}); allowed: a phi range "
                          "that identifies every parameter of Eqs. 2-3")
    return Rheology(g=g, **values)


def reduce_continuum(rheology: xr.Dataset, spontaneous: xr.Dataset, forced: xr.Dataset,
                     g_values: Sequence[float], omega_ratio_range=(0.2, 2.6),
                     n_omega: int = 200) -> xr.Dataset:
    """results/datasets/continuum.nc: the model at the fitted rheology.

    For each target phi of the forced study (the model at its runs' mean measured phi_bulk,
    between walls H apart): the fitted
    g and the resonance curves [phi, g, omega] for g_values plus the fitted g, in paper units
    (omega d sqrt(rho/P), |chi| sqrt(rho P)/d); and the no-free-parameter frequencies on a
    phi grid for Fig. 2a: omega_1 = pi c / H (c = gamma_dot d sqrt(f')) and the forced
    solution's phase-zero resonance (g-free), all over the bulk gamma_dot.
    """
    law = rheology_of(rheology)
    gap = float(np.unique(spontaneous["gap_height"].values)[0])
    targets = forced["param_phi"].values  # runs at one target phi form one model phi
    phis = np.unique(targets)
    labels = [f"{g:g}" for g in g_values] + ["fitted"]
    amp = np.full((phis.size, len(labels), n_omega, 2), np.nan)
    phase = np.full_like(amp, np.nan)
    omega_paper = np.full((phis.size, n_omega), np.nan)
    g_fit = np.full(phis.size, np.nan)
    g_err = np.full(phis.size, np.nan)
    phis_mean = np.empty(phis.size)
    for i, phi_r in enumerate(phis):
        mask = targets == phi_r
        phi = phis_mean[i] = float(forced["phi_bulk"].values[mask].mean())
        f = law.f(phi)
        omega0 = standing_wave_frequency(law, phi, gap)
        omega = omega0 * np.geomspace(*omega_ratio_range, n_omega)
        scale = np.sqrt(f)  # chi [1/(rho gd)] -> chi sqrt(rho P)/d; omega [gd] -> / sqrt(f)
        rate = forced["shear_rate_bulk"].values[mask]
        dem_omega = forced["omega_code"].values[mask] / rate
        dem_amp = forced["chi_amplitude_z"].values[mask] * rate
        dem_err = forced["chi_amplitude_z_stderr"].values[mask] * rate
        near = (dem_omega > G_FIT_WINDOW[0] * omega0) & (dem_omega < G_FIT_WINDOW[1] * omega0)
        if near.sum() >= 2:
            fit = fit_bulk_viscosity(law, phi, gap, dem_omega[near], dem_amp[near],
                                     dem_err[near])
            g_fit[i], g_err[i] = fit.g, fit.g_error
        omega_paper[i] = omega / scale
        for j, g in enumerate([*g_values, g_fit[i]]):
            if not np.isfinite(g):
                continue
            curves = resonance_curves(law.replace(g=float(g)), phi, gap, omega)
            for k, c in enumerate(("x", "z")):
                amp[i, j, :, k] = curves[f"amplitude_{c}"].values * scale
                phase[i, j, :, k] = curves[f"phase_{c}"].values
    grid = np.linspace(float(spontaneous["phi_bulk"].min()) - PHI_MARGIN,
                       min(float(spontaneous["phi_bulk"].max()) + PHI_MARGIN,
                           law.phi_c - PHI_MARGIN), N_PREDICTION)
    prediction = frequency_prediction(law, grid, gap)
    resonance = frequency_prediction(law, phis_mean, gap)
    dims = ("phi", "g", "omega_index", "component")
    data = {
        "amplitude": var(dims, amp, "sqrt(P/rho) per (P/d)",
                         "model |u_hat| / F, projection on sin(pi z/H)"),
        "phase": var(dims, phase, "rad", "model phase alpha (u = |chi| F sin(omega t + "
                     "alpha))"),
        "omega_paper": var(("phi", "omega_index"), omega_paper, "sqrt(P/rho)/d",
                           "omega d sqrt(rho/P) of the model curves"),
        "g_fitted": var("phi", g_fit, "1", "bulk viscosity g fitted to the DEM |chi_z| "
                        f"within {G_FIT_WINDOW} x the model resonance"),
        "g_fitted_stderr": var("phi", g_err, "1", "one-sigma error of the fitted g"),
        "omega_1": var("phi_grid", prediction["standing_wave_frequency"].values, "1",
                       "pi c / H / gamma_dot, c = gamma_dot d sqrt(f'): undamped "
                       "fundamental standing wave, no free parameter"),
        "omega_resonance": var("phi_grid", prediction["zero_phase_frequency"].values, "1",
                               "omega / gamma_dot where the forced model's u_hat_z is in "
                               "phase with the force (independent of g: no free parameter)"),
        "omega_resonance_forced": var("phi", resonance["zero_phase_frequency"].values, "1",
                                      "model phase-zero resonance / gamma_dot at the forced "
                                      "runs' phi"),
    }
    coords = {
        "phi": ("phi", phis, {"units": "1", "long_name": "target phi of the forced runs"}),
        "phi_bulk": ("phi", phis_mean, {"units": "1", "long_name": "mean measured bulk phi "
                                                                   "of those runs (the model's)"}),
        "g": ("g", labels, {"units": "1", "long_name": "bulk viscosity g of the curve"}),
        "omega_index": ("omega_index", np.arange(n_omega),
                        {"units": "1", "long_name": "index along the model frequency axis"}),
        "component": ("component", ["x", "z"], {"units": "1",
                                                "long_name": "velocity component"}),
        "phi_grid": ("phi_grid", grid, {"units": "1", "long_name": "phi"}),
        "phi_c_minus_phi": ("phi_grid", law.phi_c - grid,
                            {"units": "1", "long_name": "phi_c - phi (fitted phi_c)"}),
    }
    return finish(xr.Dataset(data, coords=coords), "granwaves workflow-reduce continuum",
                  gap_height=gap, **{f"rheology_{k}": float(v) for k, v in
                                     vars(law).items() if k != "g"})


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
        "run": spontaneous["run"],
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
