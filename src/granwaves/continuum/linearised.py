"""The linearised equations about homogeneous simple shear (docs/continuum.md, Eqs. L1-L4).

Base state: u = (gamma_dot z, 0, 0), uniform phi, P = rho d^2 f gamma_dot^2. Perturbations
u^1(z) exp(i omega t) with no x dependence (waves along z, "sagittal"). In the units of this
package (rho = d = gamma_dot = 1), with phi^1 = i phi (d u_z / dz) / omega from continuity,

    sigma^1_xz = 2 f mu u_x' + i (f mu)' phi / omega u_z'
    sigma^1_zz = -2 f u_x' + [2 (mu + g) f - i f' phi / omega] u_z'

(' = d/dz on u, d/dphi on f and mu), i.e. sigma^1 = C u', and the momentum equations are

    phi (i omega I + N) u - C u'' = F,      N = [[0, 1], [0, 0]],

N carrying the advection of the base flow by u_z (the term gamma_dot u_z of the x equation).
A plane wave u ~ exp(i k z) gives the sagittal matrix M(k, omega) = phi (i omega I + N) + k^2 C,
whose determinant is the dispersion relation. Vectors are ordered (x, z).
"""

from __future__ import annotations

import numpy as np

from granwaves.continuum.rheology_law import LocalRheology

ADVECTION = np.array([[0.0, 1.0], [0.0, 0.0]])


def stress_matrix(local: LocalRheology, omega: float, viscous_scale: float = 1.0) -> np.ndarray:
    """C, shape [2, 2] complex: (sigma^1_xz, sigma^1_zz) = C (u_x', u_z') [rho d^2 gamma_dot^2].

    omega: angular frequency [gamma_dot], real > 0 or complex; viscous_scale multiplies every
    stress term that comes from a strain-rate perturbation (1: the constitutive law; 0: the
    inviscid limit, where only the dynamical compressibility f' and the friction change
    (f mu)' remain).
    """
    f, phi = local.f, local.phi
    s = viscous_scale
    friction_change = f * local.mu_prime + local.mu * local.f_prime  # d(f mu)/dphi
    return np.array([
        [2.0 * f * local.mu * s, 1j * friction_change * phi / omega],
        [-2.0 * f * s, 2.0 * (local.mu + local.g) * f * s - 1j * local.f_prime * phi / omega],
    ], dtype=complex)


def inertia_matrix(local: LocalRheology, omega: float) -> np.ndarray:
    """phi (i omega I + N), shape [2, 2] complex: inertia plus advection by the base flow."""
    return local.phi * (1j * omega * np.eye(2) + ADVECTION)


def sagittal_matrix(local: LocalRheology, k, omega, viscous_scale: float = 1.0) -> np.ndarray:
    """M(k, omega) = phi (i omega I + N) + k^2 C, shape [2, 2]: M u = F for u ~ exp(i k z).

    k [1/d] and omega [gamma_dot] may be complex (a dispersion root).
    """
    return inertia_matrix(local, omega) + k**2 * stress_matrix(local, omega, viscous_scale)
