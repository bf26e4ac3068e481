"""g where the model is exact: the Lees-Edwards cell (docs/continuum.md, "g in the bulk").

In the periodic cell the mode exp(i k_n z) solves the linearised equations about homogeneous
simple shear exactly (periodic.py), so g can be fitted with no nuisance parameter:

* from the forced response chi_z(omega) at k_1 (complex, per tone): the likelihood of
  g_fit.fit_g (ln|chi| and the phase, the lock-in's errors), on the periodic model's
  1/chi_z, which is linear in g exactly as in the wall cell's single mode (g only adds the
  real 2 g f k^2 to M_zz: tested). Fitted twice: as it is (s = B = 1, g the only parameter)
  and with g_fit's frequency scale s and reactive scale B, so that the chi^2/dof of both say
  whether a rescaling is needed at all;
* from the damping of the spontaneous modes: the measured Q_n of modes n against the model's
  Q(k_n; g), read like the DEM's (the damped-oscillator fit of |chi_z|^2, "oscillator") or as
  the free mode's pole ("free"); chi^2 on Q with the measured errors, the profile-likelihood
  interval inflated by chi^2/dof where that exceeds 1 (g_fit.profile_interval).

The base state is the run's own: the law at its phi (as per_run.py), optionally anchored to
its measured pressure and friction (bulk_state). Model units: omega over the imposed shear
rate, |chi| in 1/(rho gamma_dot), k in 1/d.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize
from scipy.interpolate import PchipInterpolator

from granwaves.analysis.weighted_fit import goodness_of_fit
from granwaves.continuum.g_fit import (
    CONFIDENCE,
    FREQUENCY_SCALE_BOUNDS,
    G_MAX,
    N_TABLE,
    ONE_SIGMA,
    GFit,
    InverseResponse,
    ProfileGFit,
    fit_g,
    profile_interval,
)
from granwaves.continuum.periodic import periodic_chi_at, periodic_mode_model_at, periodic_modes_at
from granwaves.continuum.rheology_law import LocalRheology, ModelInputError, Rheology, require
from granwaves.response import response_from_complex_amplitude

READINGS = ("oscillator", "free")
# The model's Q(k; g) is tabulated on this g grid [1] (dense where the study's g lie) and
# interpolated monotonically; the interpolation error is far below the Q errors (tested).
QUALITY_G_GRID = np.concatenate([np.linspace(0.0, 4.0, 33), np.geomspace(4.25, G_MAX, 40)])


def bulk_state(rheology: Rheology, phi: float, pressure: float | None = None,
               friction: float | None = None) -> LocalRheology:
    """The homogeneous state of a Lees-Edwards run in model units (gamma_dot = 1).

    The law at phi (per_run.py's choice); with the run's measured pressure P [rho d^2
    gamma_dot^2] the state is anchored to it, f = P and f' = P f_law'/f_law (the law's
    compressibility per unit pressure, as base_state.py's K = P f'/f); with its measured
    friction mu = sigma_xz / P, mu = the measured one, mu' the law's. g is the rheology's.
    """
    local = rheology.at(phi)
    changes = {}
    if pressure is not None:
        require("pressure", pressure, "a finite number > 0 [rho d^2 gamma_dot^2]",
                math.isfinite(pressure) and pressure > 0)
        changes.update(f=float(pressure), f_prime=float(pressure) * local.f_prime / local.f)
    if friction is not None:
        require("friction", friction, "a finite number > 0", math.isfinite(friction)
                and friction > 0)
        changes["mu"] = float(friction)
    return dataclasses.replace(local, **changes)


def _response_chi(local: LocalRheology, k: float, omega) -> np.ndarray:
    """chi_z as |chi| exp(i alpha) in the lock-in's convention (u_hat = |chi| F sin(omega t +
    alpha)), the one g_fit's tables and data use."""
    amplitude, phase = response_from_complex_amplitude(periodic_chi_at(local, k, omega, "z")[1],
                                                       1.0)
    return amplitude * np.exp(1j * phase)


def periodic_inverse_response(local: LocalRheology, k: float, omega_range,
                              n_omega: int = N_TABLE) -> InverseResponse:
    """1/chi_z of the periodic cell's mode k [1/d] (force along z on sin(k z), projection on
    it) over omega_range [gamma_dot], tabulated for g_fit.fit_g: its value at g = 0 and its
    slope in g (exactly linear). gap is pi / k (the wall cell with the same single-mode
    response, docs/continuum.md), resolution 0 (algebraic, no collocation)."""
    lo, hi = (float(v) for v in omega_range)
    require("omega_range", omega_range, "0 < omega_min < omega_max", 0 < lo < hi)
    omega = np.geomspace(lo, hi, n_omega)
    inverse = [1.0 / _response_chi(dataclasses.replace(local, g=g), k, omega)
               for g in (0.0, 1.0)]
    return InverseResponse(phi=float(local.phi), gap=math.pi / float(k), omega=omega,
                           at_g0=inverse[0], per_g=inverse[1] - inverse[0], resolution=0)


@dataclass(frozen=True)
class BulkResponseFit:
    """g from a Lees-Edwards forced response: unscaled (s = B = 1) and rescaled (s, B free),
    each a g_fit.ProfileGFit with its chi^2/dof."""

    unscaled: ProfileGFit
    rescaled: ProfileGFit


def fit_g_bulk_response(local: LocalRheology, k: float, omega, amplitude, amplitude_stderr,
                        phase, phase_stderr, sigma_dof: float = math.inf,
                        g_max: float = G_MAX) -> BulkResponseFit:
    """g from chi_z at the tones omega [gamma_dot] of a force along z on sin(k z) (|chi|
    [1/(rho gamma_dot)] with its standard error, phase [rad] in the lock-in's convention with
    its standard error, shape [n_tones] >= 3), on the periodic model at `local`
    (bulk_state). sigma_dof: dof of the lock-in errors (blocks - 1)."""
    w = np.asarray(omega, dtype=float)
    require("omega", omega, "finite tones > 0 [gamma_dot]", w.size > 0
            and bool(np.all(np.isfinite(w) & (w > 0))))
    s_lo, s_hi = FREQUENCY_SCALE_BOUNDS
    table = periodic_inverse_response(local, k, (0.99 * w.min() / s_hi, 1.01 * w.max() / s_lo))
    data = (omega, amplitude, amplitude_stderr, phase, phase_stderr)
    return BulkResponseFit(
        unscaled=fit_g(table, *data, g_max=g_max, sigma_dof=sigma_dof, rescale=False),
        rescaled=fit_g(table, *data, g_max=g_max, sigma_dof=sigma_dof))


def model_quality(local: LocalRheology, k, g_values, reading: str = "oscillator") -> np.ndarray:
    """Q of the cell modes at wavenumbers k [1/d] (shape [n_k]) for each g of g_values:
    shape [n_g, n_k], NaN where the model has none (overdamped, or no fitted line).
    reading: "oscillator" (the damped-oscillator fit of the forced |chi_z|^2: the DEM's
    estimator) or "free" (|omega_p| / (2 Im omega_p) of the pole)."""
    require("reading", reading, f"one of {list(READINGS)}", reading in READINGS)
    ks = np.atleast_1d(np.asarray(k, dtype=float))
    out = np.full((len(g_values), ks.size), np.nan)
    for i, g in enumerate(g_values):
        state = dataclasses.replace(local, g=float(g))
        if reading == "free":
            out[i] = periodic_modes_at(state, ks).quality
        else:
            out[i] = [periodic_mode_model_at(state, float(kk))[0]["quality_oscillator"]
                      for kk in ks]
    return out


def combined_dof(information, dofs) -> float:
    """The dof of g's error from the modes' errors with dofs [n] (inf: exact), each mode
    weighted by its information on g [n] ((dQ/dg / sigma_Q)^2): Satterthwaite's for 1 / sum
    of the information, with the modes' relative errors of their errors taken as fully
    correlated (they are estimated from the same replicas), (sum w)^2 / (sum w /
    sqrt(nu))^2. Equal dofs give that dof, never more; a mode that barely constrains g
    does not set it. The smallest dof where no mode carries information."""
    w = np.asarray(information, dtype=float)
    nu = np.asarray(dofs, dtype=float)
    if not np.sum(w) > 0:
        return float(np.min(nu))
    spread = float(np.sum(w / np.sqrt(nu)))
    return math.inf if spread == 0 else float(np.sum(w) ** 2 / spread**2)


@dataclass(frozen=True)
class QualityGFit(GFit):
    """g from the modes' damping (g_fit.GFit; n_points: modes fitted, dof = n_points - 1;
    the 95 % interval's high end is inf where it reaches g_range's end), with reading: the
    model's Q reading and g_range: (0, the largest g where every fitted mode still has a
    model Q)."""

    reading: str = "oscillator"
    g_range: tuple[float, float] = (0.0, G_MAX)


def fit_g_from_quality(local: LocalRheology, k, quality, quality_stderr,
                       reading: str = "oscillator", sigma_dof=math.inf,
                       g_grid=QUALITY_G_GRID) -> QualityGFit:
    """g from the measured Q_n (with standard errors) of the cell modes at k_n [1/d] (shape
    [n_modes]; NaN entries are left out), against model_quality on g_grid (module
    docstring). sigma_dof: dof of the Q errors (e.g. the pooled replicas - 1; inf: exact),
    one number or one per mode (combined_dof)."""
    ks = np.atleast_1d(np.asarray(k, dtype=float))
    q = np.atleast_1d(np.asarray(quality, dtype=float))
    q_err = np.atleast_1d(np.asarray(quality_stderr, dtype=float))
    if not (ks.shape == q.shape == q_err.shape):
        raise ModelInputError([f"k, quality, quality_stderr: shapes {ks.shape}, {q.shape}, "
                               f"{q_err.shape}; allowed: one shape [n_modes]"])
    dofs = np.atleast_1d(np.asarray(sigma_dof, dtype=float))
    require("sigma_dof", sigma_dof, f"a number > 0 (inf: exact) or one per mode, {ks.shape}",
            dofs.shape in ((1,), ks.shape) and bool(np.all(dofs > 0)))
    keep = np.isfinite(q) & np.isfinite(q_err) & (q_err > 0)
    require("quality", quality, ">= 1 finite Q with an error > 0", int(keep.sum()) >= 1)
    ks, q, q_err = ks[keep], q[keep], q_err[keep]
    dofs = np.broadcast_to(dofs, keep.shape)[keep]
    grid = np.asarray(g_grid, dtype=float)
    table = model_quality(local, ks, grid, reading)
    finite = np.all(np.isfinite(table), axis=1)
    # the model's Q exists from g = 0 up to where the first fitted mode overdamps
    n_ok = int(np.argmin(finite)) if not finite.all() else grid.size
    require("model Q", f"finite up to g = {grid[max(n_ok - 1, 0)]:g}",
            "a model Q for every fitted mode on >= 4 grid values of g from 0", n_ok >= 4)
    grid, table = grid[:n_ok], table[:n_ok]
    curve = PchipInterpolator(grid, table, axis=0)
    g_hi = float(grid[-1])

    def chi2(g):
        return float(np.sum(((curve(g) - q) / q_err) ** 2))

    values = [chi2(g) for g in grid]
    i = int(np.argmin(values))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    best = optimize.minimize_scalar(chi2, bounds=(lo, hi), method="bounded",
                                    options={"xatol": 1e-8})
    g_best = float(best.x) if best.fun < values[i] else float(grid[i])
    chi2_min = chi2(g_best)
    slope = (curve(min(g_best + 1e-4, g_hi)) - curve(max(g_best - 1e-4, 0.0))) / (
        min(g_best + 1e-4, g_hi) - max(g_best - 1e-4, 0.0))
    information = (slope / q_err) ** 2  # each mode's share of 1 / var(g)
    curvature_sd = 1.0 / math.sqrt(max(float(np.sum(information)), 1e-12))
    goodness = goodness_of_fit(chi2_min, int(q.size - 1), combined_dof(information, dofs))
    one_sigma, wide = (profile_interval(chi2, g_best, chi2_min, goodness, curvature_sd, c,
                                        g_hi) for c in (ONE_SIGMA, CONFIDENCE))
    flags = [goodness.message]
    if g_best <= 1e-9:
        flags.append("g at its bound 0")
    if math.isinf(wide[1]):
        flags.append(f"the 95 % interval reaches g = {g_hi:g}, where a mode overdamps or "
                     "the grid ends: no upper limit")
    return QualityGFit(g=g_best, interval_one_sigma=one_sigma, interval_95=wide,
                       goodness=goodness, n_points=int(q.size), reading=reading,
                       g_range=(0.0, g_hi), message="; ".join(flags))
