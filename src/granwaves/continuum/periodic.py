"""The uniform model in a periodic (Lees-Edwards) cell (docs/continuum.md, "The bulk without
walls").

A Lees-Edwards cell of height L_z is periodic in z with the images sliding by gamma_dot L_z t.
Fields that depend on z only are not advected by the base shear (u.grad = gamma_dot z d_x
gives nothing), so the cell's modes are exp(i k_n z), k_n = 2 pi n / L_z, exact solutions of
the linearised equations about homogeneous simple shear (linearised.py, L1-L4) with no
boundary condition to satisfy. For each k the problem is algebraic: with the state
v = (u_x, u_z, phi1) ~ exp(i omega t + i k z) and the base shear rate s (in 1/time),

    phi (d_t u_x + s u_z) = d_z sigma1_xz,   phi d_t u_z = d_z sigma1_zz,
    d_t phi1 = -phi d_z u_z,
    sigma1_xz = s^2 (f mu)' phi1 + 2 s f mu d_z u_x,
    sigma1_zz = -s^2 f' phi1 - 2 s f d_z u_x + 2 s (mu + g) f d_z u_z,

give i omega B v = A(k) v, B = diag(phi, phi, 1),

    A(k) = [[-2 s f mu k^2,  -s phi,             i k s^2 (f mu)'],
            [ 2 s f k^2,     -2 s (mu + g) f k^2, -i k s^2 f'    ],
            [ 0,             -i k phi,            0              ]].

(The stresses are those of linearised.stress_matrix with phi1 kept as a variable; s = 1 is
the package's model units. rho = d = 1.) Its three eigenvalues are the roots of the
sagittal cubic (dispersion.py): a propagating pair omega_p, -conj(omega_p) and a diffusive
root i s_d, or three imaginary roots where the pair is overdamped.

Polarisation: the eigenvector of omega_p normalised to u_z = 1, for exp(i omega t + i k z);
this wave travels towards -z, its partner -conj(omega_p) (towards +z) has (conj u_x, 1,
-conj phi1). The standing wave u = (u_x, 1) sin(k z) exp(i omega t) carries the density
-i phi1 cos(k z) exp(i omega t).

Forced response: a force density F sin(omega t) p(z) e_a along a = x or z, p = sin(k z) or
cos(k z). The exp(+-i k z) parts have operators A(k), A(-k) = J A(k) J, J = diag(1, 1, -1),
so the velocity keeps the forcing's profile and the density takes the profile shifted by a
quarter wavelength, p(z + pi / (2 k)) (cos for sin, -sin for cos):

    u(z, t) = Re[chi_u F exp(i omega t)] p(z),
    phi1(z, t) = Re[chi_phi F exp(i omega t)] p(z + pi / (2 k)),
    (chi_u, i chi_phi) = -i (i omega B - A(k))^-1 e_a,

and the projections of u on p(z + pi / (2 k)) and of phi1 on p(z) vanish exactly. chi_u is the
projection (2/L_z) int u p dz per unit F, the DEM's normalisation (docs/model.md,
"Mode projections"); the (2 x 2) velocity block equals -i M(k, omega)^-1 e_a
(linearised.sagittal_matrix).

Units: k [1/d]; the shear rate s sets the time unit of omega (rad per time unit of s; s = 1:
omega / gamma_dot); velocities [d s], force densities [rho d s^2], chi_u [1/(rho s)],
chi_phi [1/(rho d s^2)], the polarisation's phi1 per u_z [1/(d s)].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from granwaves.analysis.modes import MIN_QUALITY
from granwaves.continuum.forced import DIRECTIONS, phase_zero_crossing
from granwaves.continuum.per_run import SPECTRUM_SPAN, fit_spectrum, spectrum_frequencies
from granwaves.continuum.rheology_law import LocalRheology, Rheology, require, require_positive
from granwaves.errors import GranwavesError
from granwaves.io import provenance_attrs
from granwaves.response import response_from_complex_amplitude

NAN = complex(math.nan, math.nan)
FIELDS = ("u_x", "u_z", "phi")
PROFILES = ("sin", "cos")
# Frequencies of the half-power band the model's polarisation is read over (a band
# integral: the DEM's Welch bins are finer than the model spectrum's).
BAND_POINTS = 201
# Where the phase zero of chi_z is looked for, in units of the long-wave c k.
PHASE_ZERO_SEARCH = (0.3, 3.0)
MODE_PREDICTED = ("omega_sound", "omega_real", "omega_imag", "omega0_free", "quality_free",
                  "polarisation_x_real", "polarisation_x_imag", "polarisation_phi_real",
                  "polarisation_phi_imag", "omega_phase_zero", "omega0_oscillator",
                  "quality_oscillator", "polarisation_band_x_real", "polarisation_band_x_imag")


def cell_wavenumbers(length_z: float, n_modes: int = 4) -> np.ndarray:
    """k_n = 2 pi n / L_z [1/d], n = 1..n_modes, of a periodic cell L_z [d] high."""
    length_z = require_positive("length_z", length_z)
    require("n_modes", n_modes, "an integer >= 1",
            isinstance(n_modes, int | np.integer) and n_modes >= 1)
    return 2.0 * math.pi * np.arange(1, n_modes + 1) / length_z


def fourier_operator(local: LocalRheology, k: float, shear_rate: float = 1.0):
    """(A, B), each [3, 3]: i omega B v = A v for v = (u_x, u_z, phi1) ~ exp(i omega t + i k z)
    (module docstring). k [1/d] real; shear_rate s > 0 [1/time]."""
    f, phi, mu, g, s = local.f, local.phi, local.mu, local.g, shear_rate
    friction_change = f * local.mu_prime + mu * local.f_prime  # d(f mu)/dphi
    k2 = k * k
    a = np.array([[-2.0 * s * f * mu * k2, -s * phi, 1j * k * s * s * friction_change],
                  [2.0 * s * f * k2, -2.0 * s * (mu + g) * f * k2, -1j * k * s * s * local.f_prime],
                  [0.0, -1j * k * phi, 0.0]], dtype=complex)
    return a, np.diag([phi, phi, 1.0]).astype(complex)


def _wavenumbers(k) -> np.ndarray:
    arr = np.asarray(k, dtype=float)
    for v in arr.ravel():
        require_positive("k", v)
    return arr


@dataclass(frozen=True)
class PeriodicModes:
    """The free modes exp(i omega t + i k z) of the periodic cell at each k (arrays shaped
    like k; the last axis of `eigenvalues`, `polarisation` has 3 entries).

    eigenvalues: the three complex omega [rad per time unit of shear_rate], by increasing
    Re omega, imaginary roots by increasing Im omega (-conj(omega_p), diffusive, omega_p, or
    three imaginary roots; Im omega > 0: damped); omega: omega_p (Re omega > 0), nan where
    the pair is overdamped; omega0, quality: the damped oscillator with that pole, |omega_p| and
    |omega_p| / (2 Im omega_p) (as modes.free_mode); omega_diffusive: the least damped
    imaginary root; polarisation: (u_x, u_z, phi1) of omega_p with u_z = 1 (u_x / u_z
    dimensionless, phi1 / u_z [1/(d shear_rate)]), nan where overdamped.
    """

    k: np.ndarray
    eigenvalues: np.ndarray
    omega: np.ndarray
    omega0: np.ndarray
    quality: np.ndarray
    omega_diffusive: np.ndarray
    polarisation: np.ndarray


def _modes_at(local: LocalRheology, k: float, shear_rate: float):
    a, b = fourier_operator(local, k, shear_rate)
    lam, vectors = np.linalg.eig(np.linalg.solve(b, a))
    omega = -1j * lam
    oscillating = np.abs(omega.real) > 1e-9 * np.abs(omega).max()
    # by Re omega, the imaginary roots (Re omega: rounding) between the pair, by damping
    order = np.lexsort((omega.imag, np.where(oscillating, omega.real, 0.0)))
    omega, vectors, oscillating = omega[order], vectors[:, order], oscillating[order]
    imaginary = 1j * omega[~oscillating].imag
    diffusive = imaginary[np.argmin(imaginary.imag)] if imaginary.size else NAN
    if not oscillating[-1]:
        return omega, NAN, diffusive, np.full(3, NAN)
    v = vectors[:, -1]
    return omega, omega[-1], diffusive, v / v[1]


def periodic_modes(rheology: Rheology, phi: float, k, shear_rate: float = 1.0) -> PeriodicModes:
    """The free modes at wavenumbers k [1/d] (scalar or array, > 0) of homogeneous simple
    shear at phi and shear_rate [1/time], with the rheology's g (its only free parameter)."""
    return periodic_modes_at(rheology.at(phi), k, shear_rate)


def periodic_modes_at(local: LocalRheology, k, shear_rate: float = 1.0) -> PeriodicModes:
    """periodic_modes at a given local state (f, f', mu, mu', g at the base phi: e.g. one
    anchored to a run's measured P and mu, g_bulk.bulk_state)."""
    shear_rate = require_positive("shear_rate", shear_rate)
    ks = _wavenumbers(k)
    eig = np.empty((*ks.shape, 3), complex)
    pole = np.empty(ks.shape, complex)
    diffusive = np.empty(ks.shape, complex)
    pol = np.empty((*ks.shape, 3), complex)
    for idx, kk in np.ndenumerate(ks):
        eig[idx], pole[idx], diffusive[idx], pol[idx] = _modes_at(local, float(kk), shear_rate)
    return PeriodicModes(k=ks[()], eigenvalues=eig, omega=pole[()], omega0=np.abs(pole)[()],
                         quality=(np.abs(pole) / (2.0 * pole.imag))[()],
                         omega_diffusive=diffusive[()], polarisation=pol)


def sound_speed(local: LocalRheology, shear_rate: float = 1.0) -> float:
    """The long-wave sound speed c = s sqrt(f' + 2 f / phi) [d s] (long_wave_limit)."""
    return shear_rate * math.sqrt(local.f_prime + 2.0 * local.f / local.phi)


def long_wave_limit(rheology: Rheology, phi: float, shear_rate: float = 1.0) -> dict:
    """The k -> 0 limits of the roots (docs/continuum.md): omega_p = c k + i Gamma k^2 + O(k^3)
    and omega_d = i D k^2 + O(k^4), with

        c^2 = s^2 (f' + 2 f / phi),  Gamma = s (f / phi) [2 mu + g + f mu' / (f' + 2 f / phi)],
        D = -2 s f^2 mu' / (phi f' + 2 f) (> 0: mu' < 0).

    c includes the advection term 2 f / phi (exact at all phi; sqrt(f') is its jamming limit).
    Returns {"sound_speed": c [d s], "damping": Gamma [d^2 s], "diffusivity": D [d^2 s]}.
    """
    loc = rheology.at(phi)
    s = require_positive("shear_rate", shear_rate)
    c2 = loc.f_prime + 2.0 * loc.f / loc.phi
    return {"sound_speed": sound_speed(loc, s),
            "damping": s * loc.f / loc.phi * (2 * loc.mu + loc.g + loc.f * loc.mu_prime / c2),
            "diffusivity": -2.0 * s * loc.f**2 * loc.mu_prime / (loc.phi * c2)}


def short_wave_limit(rheology: Rheology, phi: float, shear_rate: float = 1.0) -> dict:
    """The k -> infinity limits of the three (imaginary) roots, each to O(1/k^2) relative:

        omega = i 2 s (mu + g) f k^2 / phi   (compression: longitudinal viscosity),
        omega = i 2 s mu f k^2 / phi         (shear diffusion),
        omega = -i s phi mu' / (2 mu (mu + g))   (finite: the friction change (f mu)').

    Returns {"compression": 2 (mu + g) f / phi [d^2 s], "shear": 2 mu f / phi [d^2 s],
    "friction": the finite rate [s]} (omega = i x k^2, i x k^2, i x). Distinct for g > 0; for
    g = 0 the first two coincide at leading order.
    """
    loc = rheology.at(phi)
    s = require_positive("shear_rate", shear_rate)
    return {"compression": 2.0 * s * (loc.mu + loc.g) * loc.f / loc.phi,
            "shear": 2.0 * s * loc.mu * loc.f / loc.phi,
            "friction": -s * loc.phi * loc.mu_prime / (2.0 * loc.mu * (loc.mu + loc.g))}


def _require_direction(direction: str) -> int:
    require("direction", direction, f"one of {list(DIRECTIONS)}", direction in DIRECTIONS)
    return DIRECTIONS.index(direction)


def periodic_chi(rheology: Rheology, phi: float, k: float, omega, direction: str = "z",
                 shear_rate: float = 1.0) -> np.ndarray:
    """(chi_ux, chi_uz, chi_phi), shape [3, n_omega] complex: the response to the force
    density F sin(omega t) p(z) along `direction` (module docstring): velocities on p(z)
    [1/(rho s)], the density on p(z + pi / (2 k)) [1/(rho d s^2)], the same for p = sin(k z) and
    cos(k z). With u_hat(t) = Re[chi F exp(i omega t)]; |chi| and the phase of
    granwaves.response.response_from_complex_amplitude follow. omega > 0 [rad per time unit
    of shear_rate], shape [n_omega]."""
    return periodic_chi_at(rheology.at(phi), k, omega, direction, shear_rate)


def periodic_chi_at(local: LocalRheology, k: float, omega, direction: str = "z",
                    shear_rate: float = 1.0) -> np.ndarray:
    """periodic_chi at a given local state (as periodic_modes_at)."""
    shear_rate = require_positive("shear_rate", shear_rate)
    k = require_positive("k", k)
    row = _require_direction(direction)
    omegas = np.atleast_1d(np.asarray(omega, dtype=float))
    require("omega", omega, "a non-empty 1-D array of finite numbers > 0",
            omegas.ndim == 1 and omegas.size > 0)
    for w in omegas:
        require_positive("omega", w)
    a, b = fourier_operator(local, k, shear_rate)
    force = np.zeros(3, complex)
    force[row] = -1j  # F sin(omega t) = Re[-i F exp(i omega t)]
    out = np.stack([np.linalg.solve(1j * w * b - a, force) for w in omegas], axis=1)
    out[2] *= -1j  # the density on p(z + pi/(2k)) is -i times the amplitude of exp(i k z)
    return out


def periodic_response(rheology: Rheology, phi: float, k: float, omega, direction: str = "z",
                      shear_rate: float = 1.0) -> xr.Dataset:
    """The forced response as a dataset, dims (forcing_profile: sin, cos; field: u_x, u_z,
    phi; projection: sin, cos; omega): chi_real, chi_imag (u_hat(t) = Re[chi F exp(i omega
    t)], per unit force density), amplitude |chi| and phase (response convention). Entries
    that vanish by symmetry (velocity on the other profile, density on the forcing's) are
    exact zeros. Units in the module docstring."""
    chi = periodic_chi(rheology, phi, k, omega, direction, shear_rate)
    table = np.zeros((2, 3, 2, chi.shape[1]), complex)
    table[0, :2, 0] = table[1, :2, 1] = chi[:2]  # velocities on the forcing's profile
    table[0, 2, 1] = chi[2]                      # sin forcing: density on cos(k z)
    table[1, 2, 0] = -chi[2]                     # cos forcing: density on -sin(k z)
    amplitude, phase = response_from_complex_amplitude(table, 1.0)
    local = rheology.at(phi)
    dims = ("forcing_profile", "field", "projection", "omega")
    units = {"units": "u_x, u_z: 1/(rho shear_rate); phi: 1/(rho d shear_rate^2)"}
    return xr.Dataset(
        {"chi_real": (dims, table.real, {**units, "long_name": "Re chi"}),
         "chi_imag": (dims, table.imag, {**units, "long_name": "Im chi"}),
         "amplitude": (dims, amplitude, {**units, "long_name": "|chi|"}),
         "phase": (dims, phase, {"units": "rad", "long_name": "phase relative to the forcing "
                                 "sin(omega t): u_hat(t) = |chi| F sin(omega t + phase)"})},
        coords={"forcing_profile": list(PROFILES), "field": list(FIELDS),
                "projection": list(PROFILES),
                "omega": ("omega", np.atleast_1d(np.asarray(omega, float)),
                          {"units": "rad per time unit of shear_rate"})},
        attrs={**provenance_attrs(), "model": "granwaves.continuum.periodic.periodic_response",
               "phi": local.phi, "k": float(k), "shear_rate": float(shear_rate),
               "forcing_direction": direction, "g": float(rheology.g),
               "forcing": "F sin(omega t) p(k z) along forcing_direction, p = forcing_profile",
               "projection": "(2 / L_z) int q(z) p(k z) dz, p = projection",
               **{f"rheology_{key}": float(v) for key, v in vars(rheology).items()
                  if key != "g"}})


def band_polarisation_at(local: LocalRheology, k: float, omega0: float, quality: float,
                         shear_rate: float = 1.0) -> complex:
    """u_x / u_z as analysis.modes.polarisation reads a mode, on the response to a white force
    along z on sin(k z): S_zx / S_zz = int conj(chi_z) chi_x / int |chi_z|^2 over the
    half-power band omega0 (1 -/+ 1/(2 Q)) of the line (omega0 [rad per time unit of
    shear_rate], Q: its oscillator fit), on BAND_POINTS uniform frequencies; NaN below
    Q = MIN_QUALITY (the analysis measures no polarisation there)."""
    if not quality >= MIN_QUALITY:
        return NAN
    half = omega0 / (2.0 * quality)
    omega = np.linspace(omega0 - half, omega0 + half, BAND_POINTS)
    chi_x, chi_z = periodic_chi_at(local, k, omega[omega > 0], "z", shear_rate)[:2]
    return complex(np.sum(np.conj(chi_z) * chi_x) / np.sum(np.abs(chi_z) ** 2))


def periodic_mode_model(rheology: Rheology, phi: float, k: float,
                        shear_rate: float = 1.0) -> tuple[dict, str]:
    """({MODE_PREDICTED: value}, status) of the cell mode at k [1/d] (e.g. cell_wavenumbers).

    The free mode (periodic_modes: its pole, omega0, Q and polarisation) and the forced line
    read as a spontaneous spectrum is read (as modes.forced_oscillator for the wall cell): the
    phase zero of chi_z for a force along z, omega0, Q of the damped-oscillator fit of
    |chi_z|^2 on per_run.spectrum_frequencies(phase zero), and the polarisation u_x / u_z as
    the analysis reads it over that fit's half-power band (band_polarisation_at:
    polarisation_band_x, a force along z alone). omega_sound = c k (long_wave_limit).
    Frequencies in rad per time unit of shear_rate. A part the model cannot give (an
    overdamped free mode, no phase zero within PHASE_ZERO_SEARCH c k, a failed fit) is NaN,
    its reason in status ("ok" if none).
    """
    return periodic_mode_model_at(rheology.at(phi), k, shear_rate)


def periodic_mode_model_at(local: LocalRheology, k: float,
                           shear_rate: float = 1.0) -> tuple[dict, str]:
    """periodic_mode_model at a given local state (as periodic_modes_at)."""
    modes = periodic_modes_at(local, k, shear_rate)
    pole, pol = complex(modes.omega), modes.polarisation
    omega_sound = sound_speed(local, require_positive("shear_rate", shear_rate)) * k
    out = {"omega_sound": omega_sound, "omega_real": pole.real, "omega_imag": pole.imag,
           "omega0_free": float(modes.omega0), "quality_free": float(modes.quality),
           "polarisation_x_real": pol[0].real, "polarisation_x_imag": pol[0].imag,
           "polarisation_phi_real": pol[2].real, "polarisation_phi_imag": pol[2].imag}
    problems = [] if math.isfinite(pole.real) else ["free mode overdamped at k"]

    def phase(w):
        chi = periodic_chi_at(local, k, [w], "z", shear_rate)[1]
        return float(response_from_complex_amplitude(chi, 1.0)[1][0])

    try:
        zero = phase_zero_crossing(phase, omega_sound, PHASE_ZERO_SEARCH,
                                   "phase_z: no zero crossing within")
        chi_z = periodic_chi_at(local, k, spectrum_frequencies(zero), "z", shear_rate)[1]
        with np.errstate(over="ignore", invalid="ignore"):  # a line without a peak
            fit = fit_spectrum(zero, np.abs(chi_z) ** 2)
        # an overdamped line has no peak: the fit then runs off the window it was given
        require("omega0_oscillator", fit.omega0, f"inside the fitted window (0, "
                f"{SPECTRUM_SPAN:g} x phase zero = {SPECTRUM_SPAN * zero:.4g}]",
                0 < fit.omega0 <= SPECTRUM_SPAN * zero)
        out.update(omega_phase_zero=zero, omega0_oscillator=fit.omega0,
                   quality_oscillator=fit.quality)
        ratio = band_polarisation_at(local, k, fit.omega0, fit.quality, shear_rate)
        out.update(polarisation_band_x_real=ratio.real, polarisation_band_x_imag=ratio.imag)
    except GranwavesError as err:
        out.update({key: out.get(key, math.nan) for key in MODE_PREDICTED})
        problems.append(f"forced line: {err}")
    return {key: float(out[key]) for key in MODE_PREDICTED}, "; ".join(problems) or "ok"
