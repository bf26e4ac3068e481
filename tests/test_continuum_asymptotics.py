"""The closed forms near jamming against the full dispersion relation (docs/continuum.md,
"Asymptotics near phi_c").

Each formula is compared at phi_c - phi = 0.02, 0.005, 0.001, in the regime where it is meant
to hold: quality factors, phase speed and polarisations at fixed omega / gamma_dot = 1, the
diffusive branch at low frequency omega / gamma_dot = 0.01 (its printed form neglects a term of
relative size ~ omega / 3). The relative difference must decrease and be below 5 % at 0.001.
"""

import numpy as np
import pytest

from granwaves.continuum import asymptotics as A
from granwaves.continuum import dispersion as D
from granwaves.continuum.rheology_law import TRULSSON_2012_2D, ModelInputError

R = TRULSSON_2012_2D
DISTANCES = (0.02, 0.005, 0.001)   # phi_c - phi
FINAL_REL_TOL = 0.05               # at phi_c - phi = 0.001
FIXED_OMEGA = 1.0                  # [gamma_dot]
LOW_OMEGA = 0.01                   # [gamma_dot], diffusive branch


def full_transverse_q(phi, w):
    return D.quality_factor_spatial(D.transverse_wavenumber(R, phi, w))


def full_sagittal_q(phi, w):
    return D.quality_factor_spatial(D.sagittal_wavenumber(R, phi, w).propagating)


def full_phase_speed(phi, w):
    return D.phase_speed(w, D.sagittal_wavenumber(R, phi, w).propagating)


def full_polarisation(phi, w):
    return D.sagittal_polarisation(R, phi, D.sagittal_wavenumber(R, phi, w).propagating, w)


def full_diffusive_k(phi, w):
    return D.sagittal_wavenumber(R, phi, w).diffusive


def full_diffusive_polarisation(phi, w):
    return D.sagittal_polarisation(R, phi, D.sagittal_wavenumber(R, phi, w).diffusive, w)


CASES = [  # (name, full solution, closed form, omega)
    ("transverse Q", full_transverse_q, lambda p, w: A.transverse_quality_factor(R, p, w),
     FIXED_OMEGA),
    ("sagittal Q (derived)", full_sagittal_q, lambda p, w: A.sagittal_quality_factor(R, p, w),
     FIXED_OMEGA),
    ("phase speed -> c", full_phase_speed, lambda p, w: A.sound_speed(R, p), FIXED_OMEGA),
    ("elliptical polarisation", full_polarisation,
     lambda p, w: A.sagittal_polarisation_propagating(R, w), FIXED_OMEGA),
    ("diffusive k (printed, w = omega)", full_diffusive_k,
     lambda p, w: A.diffusive_wavenumber(R, p, w), LOW_OMEGA),
    ("diffusive k (derived, any omega)", full_diffusive_k,
     lambda p, w: A.diffusive_wavenumber_finite_frequency(R, p, w), FIXED_OMEGA),
    ("diffusive polarisation", full_diffusive_polarisation,
     lambda p, w: A.diffusive_polarisation(R, p, w), FIXED_OMEGA),
]


@pytest.mark.parametrize("name, full, closed, omega", CASES, ids=[c[0] for c in CASES])
def test_closed_form_converges_to_full_solution(name, full, closed, omega):
    errors = []
    for eps in DISTANCES:
        phi = R.phi_c - eps
        exact = full(phi, omega)
        errors.append(abs(closed(phi, omega) - exact) / abs(exact))
    assert errors[0] > errors[1] > errors[2], errors
    assert errors[2] < FINAL_REL_TOL, errors


def test_printed_sagittal_q_is_twice_the_limit():
    """The paper prints Q ~ 2 / ((2 mu_c + g_c)(phi_c/phi - 1)) gamma_dot/omega: it does not
    converge to the full solution but to twice it (docs/continuum.md)."""
    phi = R.phi_c - 0.001
    ratio = A.sagittal_quality_factor_printed(R, phi, FIXED_OMEGA) / full_sagittal_q(phi,
                                                                                     FIXED_OMEGA)
    assert ratio == pytest.approx(2.0, rel=0.01)


def test_printed_diffusive_k_needs_low_frequency():
    """At omega = gamma_dot the printed diffusive k stays >10 % off as phi -> phi_c, while
    the finite-frequency form converges: the printed one is an omega -> 0 limit."""
    phi = R.phi_c - 0.001
    exact = full_diffusive_k(phi, FIXED_OMEGA)
    assert abs(A.diffusive_wavenumber(R, phi, FIXED_OMEGA) / exact - 1) > 0.1
    assert abs(A.diffusive_wavenumber_finite_frequency(R, phi, FIXED_OMEGA) / exact - 1) < 0.01


def test_finite_frequency_form_reduces_to_printed_at_low_frequency():
    phi = 0.8
    assert A.diffusive_wavenumber_finite_frequency(R, phi, 1e-8) == pytest.approx(
        A.diffusive_wavenumber(R, phi, 1e-8), rel=1e-7)


def test_sound_speed_power_law():
    eps = 0.03
    assert A.sound_speed(R, R.phi_c - eps) == pytest.approx(np.sqrt(2) * R.b / eps**1.5)


@pytest.mark.parametrize("func", [A.transverse_quality_factor, A.sagittal_quality_factor,
                                  A.diffusive_wavenumber, A.diffusive_polarisation])
def test_refuses_bad_omega_and_phi(func):
    with pytest.raises(ModelInputError, match="omega"):
        func(R, 0.8, 0.0)
    with pytest.raises(ModelInputError, match="phi"):
        func(R, 0.817, 1.0)
