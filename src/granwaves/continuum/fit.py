"""Fit of the bulk viscosity g to measured resonance amplitudes (the paper's single free
parameter of the forced problem)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from granwaves.continuum.forced import projected_amplitude
from granwaves.continuum.rheology_law import ModelInputError, Rheology, require


@dataclass(frozen=True)
class BulkViscosityFit:
    """g and its one-sigma uncertainty g_error; chi2 and dof of the fit; n_points used.

    With measured errors (absolute), chi2 / dof near 1 says the model describes the data;
    without them the residual scatter sets the error (chi2 is then the sum of squared relative
    residuals).
    """

    g: float
    g_error: float
    chi2: float
    dof: int
    n_points: int


def fit_bulk_viscosity(rheology: Rheology, phi, gap: float, omega, amplitude,
                       amplitude_error=None, g_bounds=(0.0, 100.0)) -> BulkViscosityFit:
    """Least-squares g for measured |u_hat_z| / F_z near the resonance (force along z).

    rheology: the other parameters (phi_c, a, b, mu_c, delta_mu), held fixed; its g is the
    starting point. phi: base volume fraction, scalar or one per point (a joint fit of several
    volume fractions). gap: H [d]. omega [gamma_dot], amplitude [1/(rho gamma_dot)] and
    amplitude_error (same units, optional): shape [n_points]. Select the points near the
    resonance: that is where g matters (the tails hardly depend on it).
    """
    omega = np.asarray(omega, dtype=float).ravel()
    amplitude = np.asarray(amplitude, dtype=float).ravel()
    phis = np.broadcast_to(np.asarray(phi, dtype=float), omega.shape)
    problems = []
    if amplitude.shape != omega.shape:
        problems.append(f"amplitude: shape {amplitude.shape}; allowed: the shape of omega, "
                        f"{omega.shape}")
    if omega.size < 2:
        problems.append(f"omega: {omega.size} points; allowed: at least 2 points")
    if not (np.all(np.isfinite(amplitude)) and np.all(amplitude > 0)):
        problems.append(f"amplitude: {amplitude.tolist()}; allowed: finite values > 0")
    if amplitude_error is None:
        sigma, absolute = amplitude, False  # relative residuals, scale from the scatter
    else:
        sigma = np.broadcast_to(np.asarray(amplitude_error, dtype=float), omega.shape)
        absolute = True
        if not (np.all(np.isfinite(sigma)) and np.all(sigma > 0)):
            problems.append(f"amplitude_error: {sigma.tolist()}; allowed: finite values > 0")
    if problems:
        raise ModelInputError(problems)
    lo, hi = g_bounds
    require("g_bounds", g_bounds, "0 <= low < high", 0.0 <= lo < hi)

    def residuals(params):
        model_r = rheology.replace(g=float(params[0]))
        model = np.array([abs(projected_amplitude(model_r, p, gap, w)[1])
                          for p, w in zip(phis, omega, strict=True)])
        return (model - amplitude) / sigma

    start = min(max(float(rheology.g), lo), hi)
    sol = least_squares(residuals, x0=[start], bounds=([lo], [hi]), x_scale=[1.0],
                        diff_step=1e-6)
    if not sol.success:
        raise ModelInputError([f"fit: least squares failed ({sol.message}); allowed: data "
                               "that a single g describes"])
    dof = omega.size - 1
    chi2 = float(np.sum(sol.fun**2))
    jtj = float(sol.jac[:, 0] @ sol.jac[:, 0])
    variance = (1.0 if absolute else chi2 / dof) / jtj if jtj > 0 else math.inf
    return BulkViscosityFit(g=float(sol.x[0]), g_error=math.sqrt(variance), chi2=chi2, dof=dof,
                            n_points=int(omega.size))
