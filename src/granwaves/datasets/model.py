"""continuum.nc: the continuum model at the fitted rheology (docs/continuum.md): resonance
curves for the configured g values, g fitted to the forced runs' |chi_z| near the model's
resonance, and the no-free-parameter frequencies of Fig. 2a.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import xarray as xr

from granwaves.continuum.fit import fit_bulk_viscosity
from granwaves.continuum.forced import (
    frequency_prediction,
    resonance_curves,
    standing_wave_frequency,
)
from granwaves.datasets.cf import finish, var
from granwaves.datasets.defaults import (
    DEFAULT_G_VALUES,
    DEFAULT_N_OMEGA,
    DEFAULT_OMEGA_RATIO_RANGE,
)
from granwaves.datasets.rheology_fit import rheology_of

# DEM points used by the g fit: omega within this factor of the model's resonance.
G_FIT_WINDOW = (0.7, 1.4)
# The Fig. 2a model line: N_PREDICTION phi values over the measured range +- PHI_MARGIN
# (each needs a root search of the forced problem), kept PHI_MARGIN away from phi_c.
N_PREDICTION = 25
PHI_MARGIN = 0.005


def reduce_continuum(rheology: xr.Dataset, spontaneous: xr.Dataset, forced: xr.Dataset,
                     g_values: Sequence[float] = DEFAULT_G_VALUES,
                     omega_ratio_range: tuple[float, float] = DEFAULT_OMEGA_RATIO_RANGE,
                     n_omega: int = DEFAULT_N_OMEGA) -> xr.Dataset:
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
