"""The paper's closed forms near jamming, phi -> phi_c (docs/continuum.md, "Asymptotics").

Each function states the regime where it holds; tests/test_continuum_asymptotics.py checks it
against the full solution (dispersion.py) at phi_c - phi = 0.02, 0.005, 0.001. Where a printed
formula does not converge, the `_printed` function keeps the paper's form and the plain name
is our derivation. Units: omega [gamma_dot], k [1/d], speeds [d gamma_dot].
"""

from __future__ import annotations

import math

from granwaves.continuum.rheology_law import Rheology, require_positive


def _reduced(rheology: Rheology, phi) -> float:
    """phi_c / phi - 1 (> 0)."""
    return rheology.phi_c / rheology.check_phi(phi) - 1.0


def sound_speed(rheology: Rheology, phi) -> float:
    """c = gamma_dot d sqrt(f'(phi)) = sqrt(2) b / (phi_c - phi)^(3/2) (paper's Eq. cc).

    The two forms are identical for f = b^2 / (phi_c - phi)^2. The propagating branches'
    phase speed tends to c at fixed omega as phi -> phi_c.
    """
    return math.sqrt(rheology.at(phi).f_prime)


def transverse_quality_factor(rheology: Rheology, phi, omega) -> float:
    """Q ~ 1 / ((mu_c + g_c) (phi_c / phi - 1)) * gamma_dot / omega, fixed omega, phi -> phi_c."""
    omega = require_positive("omega", omega)
    return 1.0 / ((rheology.mu_c + rheology.g) * _reduced(rheology, phi) * omega)


def sagittal_quality_factor(rheology: Rheology, phi, omega) -> float:
    """Q ~ 1 / ((2 mu_c + g_c) (phi_c / phi - 1)) * gamma_dot / omega (our derivation).

    Fixed omega, phi -> phi_c. The shear viscosity enters twice: once directly in sigma_zz and
    once through the x motion of the elliptical polarisation; the printed form has an extra 2.
    """
    omega = require_positive("omega", omega)
    return 1.0 / ((2.0 * rheology.mu_c + rheology.g) * _reduced(rheology, phi) * omega)


def sagittal_quality_factor_printed(rheology: Rheology, phi, omega) -> float:
    """The paper's printed Q ~ 2 / ((2 mu_c + g_c) (phi_c / phi - 1)) * gamma_dot / omega.

    Twice the full solution's limit (docs/continuum.md): kept to document the slip.
    """
    return 2.0 * sagittal_quality_factor(rheology, phi, omega)


def sagittal_polarisation_propagating(rheology: Rheology, omega) -> complex:
    """u_x / u_z ~ -mu_c + i gamma_dot / omega of the propagating sagittal mode (elliptical).

    Fixed omega, phi -> phi_c.
    """
    omega = require_positive("omega", omega)
    return complex(-rheology.mu_c, 1.0 / omega)


def diffusive_wavenumber(rheology: Rheology, phi, omega) -> complex:
    """k d ~ (1 - i) / sqrt(2) sqrt(a phi_c omega (phi_c - phi) / (b gamma_dot delta_mu)).

    The printed formula, with its stray "w" read as omega. Holds for phi -> phi_c at low
    frequency, omega << phi_c delta_mu / (2 a b mu_c (mu_c + g)) (about 3 gamma_dot for the
    comparison preset); diffusive_wavenumber_finite_frequency lifts that condition. The root
    with Re k > 0 (the paper's + sign).
    """
    omega = require_positive("omega", omega)
    eps = rheology.phi_c - rheology.check_phi(phi)
    return (1 - 1j) / math.sqrt(2.0) * math.sqrt(
        rheology.a * rheology.phi_c * omega * eps / (rheology.b * rheology.delta_mu))


def diffusive_wavenumber_finite_frequency(rheology: Rheology, phi, omega) -> complex:
    """k^2 d^2 ~ -2 phi_c^2 omega (phi_c - phi) / (b^2 [4 mu_c (mu_c + g) omega - 2i phi_c
    delta_mu / (a b)]) (our derivation; Re k > 0), phi -> phi_c at any fixed omega.

    From k_1^2 k_2^2 = (product of the roots of the quadratic in k^2) with k_1^2 ~ omega^2 / f';
    it reduces to diffusive_wavenumber as omega -> 0.
    """
    omega = require_positive("omega", omega)
    eps = rheology.phi_c - rheology.check_phi(phi)
    r, pc = rheology, rheology.phi_c
    k2 = -2.0 * pc**2 * omega * eps / (r.b**2 * (4.0 * r.mu_c * (r.mu_c + r.g) * omega
                                               - 2j * pc * r.delta_mu / (r.a * r.b)))
    k = complex(k2) ** 0.5
    return k if k.real >= 0 else -k


def diffusive_polarisation(rheology: Rheology, phi, omega) -> complex:
    """u_x / u_z ~ -i / (1 - phi / phi_c) * gamma_dot / omega of the diffusive mode.

    Fixed omega, phi -> phi_c: |u_x / u_z| diverges, the mode becomes polarised along x.
    """
    omega = require_positive("omega", omega)
    phi = rheology.check_phi(phi)
    return -1j / ((1.0 - phi / rheology.phi_c) * omega)
