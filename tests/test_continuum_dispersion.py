"""Transverse and sagittal plane waves: roots of the dispersion relation, limits, observables."""

import numpy as np
import pytest

from granwaves.continuum import dispersion as D
from granwaves.continuum.linearised import sagittal_matrix
from granwaves.continuum.rheology_law import TRULSSON_2012_2D, ModelInputError, Rheology

ROOT_REL_TOL = 1e-10     # |det M| relative to the scale of the matrix entries
INVISCID_REL_TOL = 1e-12
WEAK_DAMPING_REL_TOL = 1e-3  # Q > 100: definitions differ at O(1/Q^2)
PHIS = [0.70, 0.78, 0.80, 0.812]
# No friction, no bulk viscosity: no dissipation and no friction change (mu' = 0).
INVISCID = Rheology(phi_c=0.817, a=0.36, b=0.33, mu_c=0.0, delta_mu=0.0, g=0.0)


def relative_det(phi, k, omega):
    m = sagittal_matrix(TRULSSON_2012_2D.at(phi), k, omega)
    scale = max(abs(m[0, 0] * m[1, 1]), abs(m[0, 1] * m[1, 0]))
    return abs(np.linalg.det(m)) / scale


@pytest.mark.parametrize("phi", PHIS)
@pytest.mark.parametrize("omega", [0.05, 1.0, 10.0])
def test_wavenumbers_are_roots(phi, omega):
    for k in D.sagittal_wavenumber(TRULSSON_2012_2D, phi, omega):
        assert k.real > 0 and k.imag < 0           # decays along its direction of travel
        assert relative_det(phi, k, omega) < ROOT_REL_TOL
    loc = TRULSSON_2012_2D.at(phi)
    k = D.transverse_wavenumber(TRULSSON_2012_2D, phi, omega)
    lhs = omega**2 / k**2
    assert lhs == pytest.approx(loc.f_prime + 2j * (loc.mu + loc.g) * loc.f * omega / phi,
                                rel=ROOT_REL_TOL)


@pytest.mark.parametrize("phi", PHIS)
@pytest.mark.parametrize("k", [0.01, np.pi / 40, 0.5])
def test_frequencies_are_roots(phi, k):
    roots = D.sagittal_omega(TRULSSON_2012_2D, phi, k)
    assert roots.diffusive.real == 0.0 and roots.diffusive.imag > 0   # non-oscillating, damped
    assert relative_det(phi, k, roots.diffusive) < ROOT_REL_TOL
    if np.isfinite(roots.propagating):
        assert roots.propagating.real > 0 and roots.propagating.imag > 0
        assert relative_det(phi, k, roots.propagating) < ROOT_REL_TOL
    w = D.transverse_omega(TRULSSON_2012_2D, phi, k)
    loc = TRULSSON_2012_2D.at(phi)
    assert w.imag > 0
    assert w**2 == pytest.approx(loc.f_prime * k**2 + 2j * (loc.mu + loc.g) * loc.f * k**2 * w
                                 / phi, rel=ROOT_REL_TOL)


def test_standing_wave_overdamped_very_close_to_jamming():
    """At fixed k the damping grows faster than the frequency as phi -> phi_c (Q ~ eps^1/2):
    the k = pi / 40 wave stops oscillating; the propagating root is reported as nan."""
    roots = D.sagittal_omega(TRULSSON_2012_2D, 0.816, np.pi / 40)
    assert np.isnan(roots.propagating)


@pytest.mark.parametrize("phi", PHIS)
def test_inviscid_limit_is_undamped_sound(phi):
    """mu = g = 0: transverse speed sqrt(f'); sagittal sqrt(f' + 2 f / phi), the extra 2 f /
    phi from the advection gamma_dot u_z feeding the shear-rate perturbation of P."""
    loc = INVISCID.at(phi)
    k = 0.07
    assert D.transverse_omega(INVISCID, phi, k) == pytest.approx(np.sqrt(loc.f_prime) * k,
                                                                 rel=INVISCID_REL_TOL)
    prop = D.sagittal_omega(INVISCID, phi, k).propagating
    assert prop == pytest.approx(np.sqrt(loc.f_prime + 2 * loc.f / phi) * k,
                                 rel=INVISCID_REL_TOL)


@pytest.mark.parametrize("phi", [0.80, 0.812])
def test_quality_factor_definitions_agree_at_weak_damping(phi):
    k_t = D.transverse_wavenumber(TRULSSON_2012_2D, phi, 0.01)
    q_spatial = D.quality_factor_spatial(k_t)
    q_temporal = D.quality_factor_temporal(D.transverse_omega(TRULSSON_2012_2D, phi, k_t.real))
    assert q_spatial > 100
    assert q_temporal == pytest.approx(q_spatial, rel=WEAK_DAMPING_REL_TOL)
    loc = TRULSSON_2012_2D.at(phi)
    paper = phi * loc.f_prime / (2 * (loc.mu + loc.g) * loc.f) / 0.01  # |Re k^2 / Im k^2|
    assert q_spatial == pytest.approx(paper, rel=WEAK_DAMPING_REL_TOL)


@pytest.mark.parametrize("phi", PHIS)
def test_polarisation_is_the_null_vector(phi):
    omega = 2.0
    for k in D.sagittal_wavenumber(TRULSSON_2012_2D, phi, omega):
        m = sagittal_matrix(TRULSSON_2012_2D.at(phi), k, omega)
        u = np.array([D.sagittal_polarisation(TRULSSON_2012_2D, phi, k, omega), 1.0])
        assert np.abs(m @ u).max() < ROOT_REL_TOL * np.abs(m).max() * np.abs(u).max()


def test_observables_on_known_values():
    assert D.phase_speed(3.0, 1.5 - 0.1j) == pytest.approx(2.0)
    assert D.quality_factor_spatial(1.0 - 0.05j) == pytest.approx(10.0)
    assert D.quality_factor_temporal(2.0 + 0.1j) == pytest.approx(10.0)


def test_vectorised_shapes():
    omega = np.geomspace(0.1, 10, 7)
    roots = D.sagittal_wavenumber(TRULSSON_2012_2D, 0.8, omega)
    assert roots.propagating.shape == roots.diffusive.shape == (7,)
    assert D.sagittal_omega(TRULSSON_2012_2D, 0.8, np.array([[0.1, 0.2]])).diffusive.shape == (1, 2)


@pytest.mark.parametrize("func, arg, name", [
    (D.transverse_omega, 0.0, "k"), (D.sagittal_omega, -1.0, "k"),
    (D.transverse_wavenumber, 0.0, "omega"), (D.sagittal_wavenumber, [1.0, -2.0], "omega"),
    (D.sagittal_wavenumber, np.nan, "omega"),
])
def test_refuses_non_positive_k_or_omega(func, arg, name):
    with pytest.raises(ModelInputError, match=rf"{name}: .*allowed: a finite number > 0"):
        func(TRULSSON_2012_2D, 0.8, arg)


def test_refuses_jammed_phi():
    with pytest.raises(ModelInputError, match="phi: 0.82"):
        D.sagittal_wavenumber(TRULSSON_2012_2D, 0.82, 1.0)
