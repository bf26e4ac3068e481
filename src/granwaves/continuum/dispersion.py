"""Plane waves of the linearised model (docs/continuum.md, section 2).

Conventions: perturbations ~ exp(i omega t + i k x_n) with x_n = y (transverse) or z
(sagittal); omega in units of gamma_dot, k in units of 1/d. A damped wave has Im omega > 0 for
real k; for real omega the root with Re k > 0 is returned, which then has Im k < 0 (it travels
towards -x_n and decays along its way).

Quality factor (both definitions agree with the paper's |Re k^2 / Im k^2| to O(1/Q^2)):
    real omega (spatial):   Q = Re k / (2 |Im k|),  amplitude exp(-pi / Q) per wavelength;
    real k     (temporal):  Q = Re omega / (2 Im omega), amplitude exp(-pi / Q) per period.

Sagittal polynomials (from det M(k, omega) = 0, linearised.sagittal_matrix), W = omega, K = k:
    cubic in W:   -phi^2 W^3 + 2i (2 mu + g) f phi K^2 W^2
                  + [phi^2 f' + 2 f phi + 4 mu (mu + g) f^2 K^2] K^2 W + 2i phi f^2 mu' K^4 = 0
    quadratic in K^2:  f^2 [4 mu (mu + g) W + 2i phi mu'] K^4
                  + [2i (2 mu + g) f phi W^2 + (phi^2 f' + 2 f phi) W] K^2 - phi^2 W^3 = 0
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from granwaves.continuum.linearised import sagittal_matrix
from granwaves.continuum.rheology_law import Rheology, require_positive


class SagittalRoots(NamedTuple):
    """The two sagittal branches at one k or omega (complex, same shape as the input)."""

    propagating: np.ndarray
    diffusive: np.ndarray


def _positive_array(name: str, values) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    for v in arr.ravel():
        require_positive(name, v)
    return arr


def _principal_root(k2: np.ndarray) -> np.ndarray:
    """sqrt(k^2) with Re k >= 0."""
    k = np.sqrt(np.asarray(k2, dtype=complex))
    return np.where(k.real < 0, -k, k)


# ----------------------------------------------------------------------------- transverse
def transverse_omega(rheology: Rheology, phi: float, k):
    """Complex omega(k) [gamma_dot] of the transverse wave (along y), real k > 0 [1/d].

    omega^2 = f' k^2 + i 2 (mu + g) f k^2 omega / phi (the paper's Eq. disptrans); the root
    with Re omega >= 0 is returned (Im omega > 0: damped).
    """
    loc = rheology.at(phi)
    k = _positive_array("k", k)
    damping = 2.0 * (loc.mu + loc.g) * loc.f * k**2 / loc.phi
    return 0.5 * (1j * damping + np.sqrt(4.0 * loc.f_prime * k**2 - damping**2 + 0j))


def transverse_wavenumber(rheology: Rheology, phi: float, omega):
    """Complex k(omega) [1/d] of the transverse wave for real omega > 0 [gamma_dot], Re k > 0."""
    loc = rheology.at(phi)
    omega = _positive_array("omega", omega)
    return _principal_root(omega**2 / (loc.f_prime + 2j * (loc.mu + loc.g) * loc.f * omega
                                       / loc.phi))


# ----------------------------------------------------------------------------- sagittal
def sagittal_omega(rheology: Rheology, phi: float, k) -> SagittalRoots:
    """Complex omega(k) [gamma_dot] of the two sagittal branches (waves along z), real k > 0.

    With omega = i s the cubic has real coefficients: one real s (the diffusive, non-
    oscillating root omega = i s) and a conjugate pair, which gives the propagating pair
    (omega, -conj omega); `propagating` is the member with Re omega > 0. Where the three s are
    real (overdamped: no oscillating root, e.g. k = pi / H very close to phi_c) `propagating`
    is nan and `diffusive` the least damped root.
    """
    loc = rheology.at(phi)
    k = _positive_array("k", k)
    phi0, f, mu, g = loc.phi, loc.f, loc.mu, loc.g
    prop = np.full(k.shape, np.nan + 0j)
    diff = np.empty(k.shape, complex)
    for idx, kk in np.ndenumerate(k):
        k2 = kk * kk
        s = np.roots([phi0**2, -2.0 * (2 * mu + g) * f * phi0 * k2,
                      (phi0**2 * loc.f_prime + 2 * f * phi0 + 4 * mu * (mu + g) * f**2 * k2) * k2,
                      2.0 * phi0 * f**2 * loc.mu_prime * k2**2])
        # LAPACK returns real eigenvalues of the real companion matrix with Im exactly 0.
        real = np.sort(s[s.imag == 0].real)
        diff[idx] = 1j * real[0]
        if real.size == 1:
            pair = s[s.imag != 0]
            prop[idx] = max(1j * pair, key=lambda w: w.real)
    return SagittalRoots(prop[()], diff[()])


def sagittal_wavenumber(rheology: Rheology, phi: float, omega) -> SagittalRoots:
    """Complex k(omega) [1/d] of the two sagittal branches for real omega > 0, Re k > 0.

    `propagating` is the root whose k^2 lies closer to the positive real axis (it tends to
    omega / c near jamming), `diffusive` the other (k^2 nearly along -i: critically damped).
    """
    loc = rheology.at(phi)
    omega = _positive_array("omega", omega)
    phi0, f, mu, g = loc.phi, loc.f, loc.mu, loc.g
    a2 = f**2 * (4 * mu * (mu + g) * omega + 2j * phi0 * loc.mu_prime)
    a1 = 2j * (2 * mu + g) * f * phi0 * omega**2 + (phi0**2 * loc.f_prime + 2 * f * phi0) * omega
    a0 = -(phi0**2) * omega**3 + 0j
    # Cancellation-free quadratic formula: the two k^2 differ by orders of magnitude near phi_c.
    disc = np.sqrt(a1 * a1 - 4 * a2 * a0)
    sign = np.where((np.conj(a1) * disc).real >= 0, 1.0, -1.0)
    q = -0.5 * (a1 + sign * disc)
    r1, r2 = q / a2, a0 / q
    closer = np.abs(np.angle(r1)) <= np.abs(np.angle(r2))
    k_prop = _principal_root(np.where(closer, r1, r2))
    k_diff = _principal_root(np.where(closer, r2, r1))
    return SagittalRoots(k_prop[()], k_diff[()])


def sagittal_polarisation(rheology: Rheology, phi: float, k, omega):
    """u_x / u_z of the sagittal mode (k, omega), one complex root of the dispersion relation.

    From the x row of M(k, omega) u = 0: u_x / u_z = -M_xz / M_xx. Shapes of k and omega
    broadcast.
    """
    loc = rheology.at(phi)
    k, omega = np.broadcast_arrays(np.asarray(k, complex), np.asarray(omega, complex))
    out = np.empty(k.shape, complex)
    for idx in np.ndindex(k.shape):
        m = sagittal_matrix(loc, k[idx], omega[idx])
        out[idx] = -m[0, 1] / m[0, 0]
    return out[()]


# ----------------------------------------------------------------------------- observables
def phase_speed(omega, k):
    """Phase speed Re(omega) / Re(k) [d gamma_dot] of a mode (one of omega, k is real)."""
    return np.real(omega) / np.real(k)


def quality_factor_spatial(k):
    """Q = Re k / (2 |Im k|) of a wave at real omega (complex k with Re k > 0)."""
    k = np.asarray(k, complex)
    return (k.real / (2.0 * np.abs(k.imag)))[()]


def quality_factor_temporal(omega):
    """Q = Re omega / (2 Im omega) of a wave at real k (complex omega, Im omega > 0)."""
    omega = np.asarray(omega, complex)
    return (omega.real / (2.0 * omega.imag))[()]
