"""The forced response between no-slip walls (docs/continuum.md, section "Forced problem").

A bulk force F sin(omega t) sin(pi z / H) along `direction` (z, as in the paper, or x) drives
the linearised equations (linearised.py) in 0 <= z <= H with u_x = u_z = 0 at z = 0 and
z = H. With the complex amplitudes u(z) exp(i omega t) and F sin(omega t) = Re[-i F exp(i omega
t)], the boundary-value problem

    phi (i omega I + N) u - C u'' = -i F sin(pi z / H) e_direction,   u(0) = u(H) = 0

is solved by Chebyshev collocation. The projection u_hat = (2 / H) int_0^H u sin(pi z / H) dz
(the DEM's normalisation for a uniform density, docs/model.md, "Mode projections") goes through
granwaves.response.response_from_complex_amplitude, so that amplitude and phase follow the
DEM lock-in's convention u_hat(t) = |chi| F sin(omega t + alpha).

Units: omega [gamma_dot], H [d], |chi| = velocity / force density [d gamma_dot / (rho d
gamma_dot^2) = 1 / (rho gamma_dot)], alpha [rad].
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr
from scipy.optimize import brentq, minimize_scalar

from granwaves.continuum import chebyshev
from granwaves.continuum.linearised import inertia_matrix, stress_matrix
from granwaves.continuum.rheology_law import ModelInputError, Rheology, require, require_positive
from granwaves.contract import units as U
from granwaves.io import provenance_attrs
from granwaves.response import response_from_complex_amplitude

DIRECTIONS = ("x", "z")
DEFAULT_RESOLUTION = 32          # Chebyshev polynomial degree of the finest solution
CONVERGENCE_TOLERANCE = 1e-6     # largest relative change allowed between the two finest
CHI_UNITS = U.SUSCEPTIBILITY  # velocity [d gamma_dot] per force density [rho d gamma_dot^2]


def forced_profile(rheology: Rheology, phi: float, gap: float, omega: float,
                   direction: str = "z", resolution: int = DEFAULT_RESOLUTION,
                   viscous_scale: float = 1.0, mode: int = 1):
    """Complex velocity amplitudes on the collocation nodes, for a unit force density with
    the profile sin(mode pi z / H) (mode 1: the study's forcing; docs/continuum.md).

    Returns (z, u): z [d], shape [resolution + 1], from H down to 0; u, shape [2, resolution
    + 1] complex, rows (u_x, u_z) [d gamma_dot per rho d gamma_dot^2], with u(z, t) =
    Re[u exp(i omega t)]. viscous_scale: see linearised.stress_matrix.
    """
    loc = rheology.at(phi)
    gap = require_positive("gap (H)", gap)
    omega = require_positive("omega", omega)
    require("direction", direction, f"one of {list(DIRECTIONS)}", direction in DIRECTIONS)
    require("resolution", resolution, "an integer >= 4",
            isinstance(resolution, int | np.integer) and resolution >= 4)
    _require_mode(mode)
    n = int(resolution)
    z = 0.5 * gap * (1.0 + chebyshev.nodes(n))
    d2 = (2.0 / gap) ** 2 * np.linalg.matrix_power(chebyshev.differentiation_matrix(n), 2)
    operator = (np.kron(inertia_matrix(loc, omega), np.eye(n + 1))
                - np.kron(stress_matrix(loc, omega, viscous_scale), d2))
    rhs = np.zeros(2 * (n + 1), complex)
    row0 = DIRECTIONS.index(direction) * (n + 1)
    rhs[row0:row0 + n + 1] = -1j * np.sin(mode * math.pi * z / gap)
    for wall in (0, n, n + 1, 2 * n + 1):  # u_x, u_z = 0 at z = H (node 0) and z = 0 (node n)
        operator[wall] = 0.0
        operator[wall, wall] = 1.0
        rhs[wall] = 0.0
    u = np.linalg.solve(operator, rhs).reshape(2, n + 1)
    return z, u


def projected_amplitude(rheology: Rheology, phi: float, gap: float, omega: float,
                        direction: str = "z", resolution: int = DEFAULT_RESOLUTION,
                        viscous_scale: float = 1.0, mode: int = 1) -> np.ndarray:
    """(u_hat_x, u_hat_z), shape [2] complex: projections on sin(mode pi z / H) of the
    response to the force profile sin(mode pi z / H), unit force density.

    u_hat = (2 / H) int_0^H u sin(mode pi z / H) dz, by Clenshaw-Curtis quadrature on the
    nodes (a mode of a few wavelengths needs a resolution of ~16 per mode number).
    """
    z, u = forced_profile(rheology, phi, gap, omega, direction, resolution, viscous_scale,
                          mode)
    weights = chebyshev.clenshaw_curtis_weights(resolution)  # on [-1, 1]: dz = (H/2) dx
    return u @ (weights * np.sin(mode * math.pi * z / gap))


def _require_mode(mode) -> None:
    require("mode", mode, "an integer >= 1 (the force profile sin(mode pi z / H))",
            isinstance(mode, int | np.integer) and mode >= 1)


def _amplitudes(rheology, phi, gap, omegas, direction, resolution, viscous_scale, mode):
    return np.array([projected_amplitude(rheology, phi, gap, w, direction, resolution,
                                         viscous_scale, mode) for w in omegas])


def standing_wave_frequency(rheology: Rheology, phi: float, gap: float, mode: int = 1) -> float:
    """omega_n = n pi c / H [gamma_dot], c = sqrt(f'(phi)) [d gamma_dot]: the undamped
    resonance of the mode sin(n pi z / H), the model's prediction with no free parameter."""
    gap = require_positive("gap (H)", gap)
    _require_mode(mode)
    return mode * math.pi * math.sqrt(rheology.at(phi).f_prime) / gap


def resonance_curves(rheology: Rheology, phi: float, gap: float, omega,
                     direction: str = "z", resolution: int = DEFAULT_RESOLUTION,
                     viscous_scale: float = 1.0, mode: int = 1) -> xr.Dataset:
    """Amplitude and phase of u_hat_x and u_hat_z versus omega, for the force along `direction`
    (profile and projection sin(mode pi z / H)).

    omega: angular frequencies > 0 [gamma_dot], shape [n_omega]. The solution is computed at
    three resolutions (resolution / 2, 3 resolution / 4, resolution); the largest relative
    change of (u_hat_x, u_hat_z) between the two finest is stored as `convergence_relative_change`
    and must stay below CONVERGENCE_TOLERANCE, otherwise ModelInputError asks for a higher
    resolution. Returns an xarray Dataset with dims (omega,): amplitude_z, phase_z,
    amplitude_x, phase_x, and scalar coordinate g.
    """
    omegas = np.atleast_1d(np.asarray(omega, dtype=float))
    require("omega", omega, "a non-empty 1-D array of finite numbers > 0",
            omegas.ndim == 1 and omegas.size > 0)
    for w in omegas:
        require_positive("omega", w)
    require("resolution", resolution, "an integer >= 8",
            isinstance(resolution, int | np.integer) and resolution >= 8)
    levels = (resolution // 2, (3 * resolution) // 4, int(resolution))
    coarse, medium, fine = (_amplitudes(rheology, phi, gap, omegas, direction, n, viscous_scale,
                                        mode) for n in levels)
    scale = np.abs(fine).max(axis=1)
    change = float((np.abs(fine - medium).max(axis=1) / scale).max())
    change_coarse = float((np.abs(medium - coarse).max(axis=1) / scale).max())
    if not change < CONVERGENCE_TOLERANCE:
        raise ModelInputError([f"resolution: {resolution!r} gives a relative change {change:.3g}"
                               f" between degrees {levels[1]} and {levels[2]}; allowed: a "
                               f"resolution converged below {CONVERGENCE_TOLERANCE:g}"])
    amp_x, phase_x = response_from_complex_amplitude(fine[:, 0], 1.0)
    amp_z, phase_z = response_from_complex_amplitude(fine[:, 1], 1.0)
    local = rheology.at(phi)
    common = {"convention": "u_hat(t) = amplitude * F * sin(omega t + phase), "
                            "granwaves.response.response_from_complex_amplitude"}
    variables = {}
    for comp, amp, phase in (("x", amp_x, phase_x), ("z", amp_z, phase_z)):
        variables[f"amplitude_{comp}"] = ("omega", amp, {
            "units": CHI_UNITS, "long_name": f"|u_hat_{comp}| / F_{direction} (projection on "
                                             "sin(pi z/H) per force density)", **common})
        variables[f"phase_{comp}"] = ("omega", phase, {
            "units": "rad", "long_name": f"phase of u_hat_{comp} relative to the forcing "
                                         "sin(omega t)", **common})
    attrs = {
        **provenance_attrs(), "model": "granwaves.continuum.forced.resonance_curves",
        "phi": local.phi, "gap": float(gap), "forcing_direction": direction,
        "forcing_profile": f"sin({mode} pi z / H), no-slip walls at z = 0 and z = H",
        "mode": int(mode),
        "units_system": "rho = d = gamma_dot = 1 (grain density, diameter, base shear rate)",
        "resolution": int(resolution), "resolutions_checked": list(levels),
        "convergence_relative_change": change,
        "convergence_relative_change_coarse": change_coarse,
        "viscous_scale": float(viscous_scale),
        "standing_wave_frequency": standing_wave_frequency(rheology, phi, gap, mode),
        "sound_speed": math.sqrt(local.f_prime), "f": local.f, "f_prime": local.f_prime,
        "mu": local.mu, "mu_prime": local.mu_prime,
        # g is the scalar coordinate, so that curves for several g concatenate along it.
        **{f"rheology_{k}": float(v) for k, v in vars(rheology).items() if k != "g"},
    }
    coords = {"omega": ("omega", omegas, {"units": U.RATE,
                                          "long_name": "forcing angular frequency / gamma_dot"}),
              "g": ((), float(rheology.g), {"units": "1", "long_name": "bulk viscosity g"})}
    return xr.Dataset(variables, coords=coords, attrs=attrs)


def resonance_peak(rheology: Rheology, phi: float, gap: float, direction: str = "z",
                   viscous_scale: float = 1.0, search=(0.05, 5.0),
                   resolution: int = DEFAULT_RESOLUTION):
    """(omega_peak [gamma_dot], amplitude_peak [1/(rho gamma_dot)]): the maximum of |u_hat_z|.

    Searched over omega in search * standing_wave_frequency: a log-spaced grid, then a bounded
    refinement around the grid maximum (tolerance 1e-10 on log omega). (|u_hat_x| has no
    comparable peak: it grows towards low frequency, where advection turns u_z into u_x.)
    """
    omega0 = standing_wave_frequency(rheology, phi, gap)
    grid = omega0 * np.geomspace(search[0], search[1], 121)

    def amplitude(log_omega):
        return abs(projected_amplitude(rheology, phi, gap, math.exp(log_omega), direction,
                                       resolution, viscous_scale)[1])

    values = [amplitude(math.log(w)) for w in grid]
    i = int(np.argmax(values))
    lo, hi = math.log(grid[max(i - 1, 0)]), math.log(grid[min(i + 1, grid.size - 1)])
    best = minimize_scalar(lambda s: -amplitude(s), bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-10})
    return math.exp(best.x), -best.fun


def zero_phase_frequency(rheology: Rheology, phi: float, gap: float, direction: str = "z",
                         viscous_scale: float = 1.0, search=(0.5, 2.0),
                         resolution: int = DEFAULT_RESOLUTION, mode: int = 1) -> float:
    """omega [gamma_dot] where the phase of u_hat_z crosses zero (velocity in phase with the
    force), the sign change nearest to n pi c / H within search * n pi c / H (n = mode).

    It does not depend on g: g only adds the real term 2 g f k^2 to M_zz, and alpha_z =
    -arg(M_zz - M_xz M_zx / M_xx) (docs/continuum.md), so the zero of Im(...) is g-free.
    """
    omega0 = standing_wave_frequency(rheology, phi, gap, mode)

    def phase(omega):
        amp = projected_amplitude(rheology, phi, gap, omega, direction, resolution,
                                  viscous_scale, mode)[1]
        return float(response_from_complex_amplitude(amp, 1.0)[1])

    return phase_zero_crossing(phase, omega0, search,
                               f"phase_z: no zero crossing within {search} n pi c / H")


def phase_zero_crossing(phase, omega_ref: float, search, problem: str) -> float:
    """omega where phase(omega) [rad] falls through zero, the sign change nearest to
    omega_ref within search * omega_ref (61 log-spaced points, then brentq to 1e-12);
    ModelInputError starting with `problem` where there is none."""
    grid = omega_ref * np.geomspace(search[0], search[1], 61)
    values = np.array([phase(w) for w in grid])
    # a genuine crossing, not the wrap of the phase at +-pi
    crossings = [i for i in range(grid.size - 1) if values[i] > 0 >= values[i + 1]
                 and values[i] - values[i + 1] < math.pi]
    if not crossings:
        raise ModelInputError([f"{problem} = [{grid[0]:.4g}, {grid[-1]:.4g}] gamma_dot; "
                               "allowed: a resonant state (widen `search`)"])
    i = min(crossings, key=lambda j: abs(math.log(grid[j] / omega_ref)))
    return brentq(phase, grid[i], grid[i + 1], xtol=1e-12 * omega_ref, rtol=1e-12)


def frequency_prediction(rheology: Rheology, phi, gap: float,
                         resolution: int = DEFAULT_RESOLUTION) -> xr.Dataset:
    """The model's resonance frequency of the mode sin(pi z / H) versus phi (Fig. 2a's line).

    phi: base volume fractions, shape [n_phi]. Returns a Dataset with dims (phi,):
    standing_wave_frequency = pi c / H (undamped, no free parameter) and zero_phase_frequency
    (the forced solution's phase-zero resonance, independent of g, so also free of adjustable
    parameters), both [gamma_dot], and phi_c_distance = phi_c - phi.
    """
    phis = np.atleast_1d(np.asarray(phi, dtype=float))
    require("phi", phi, "a non-empty 1-D array", phis.ndim == 1 and phis.size > 0)
    standing = [standing_wave_frequency(rheology, p, gap) for p in phis]
    zero = [zero_phase_frequency(rheology, p, gap, resolution=resolution) for p in phis]
    attrs = {"units": U.RATE}
    return xr.Dataset(
        {"standing_wave_frequency": ("phi", standing, {
            **attrs, "long_name": "pi c / H, c = gamma_dot d sqrt(f'(phi)) (k = pi / H)"}),
         "zero_phase_frequency": ("phi", zero, {
            **attrs, "long_name": "omega where the forced u_hat_z is in phase with the force "
                                  "(independent of g)"}),
         "phi_c_distance": ("phi", rheology.phi_c - phis, {"units": "1",
                                                           "long_name": "phi_c - phi"})},
        coords={"phi": ("phi", phis, {"units": "1", "long_name": "base volume fraction"})},
        attrs={**provenance_attrs(), "model": "granwaves.continuum.forced.frequency_prediction",
               "gap": float(gap), "resolution": int(resolution),
               "units_system": "rho = d = gamma_dot = 1",
               **{f"rheology_{k}": float(v) for k, v in vars(rheology).items() if k != "g"}})
