"""The local rheology f(phi), mu(phi): values, derivatives, and the inputs it refuses."""

import math

import pytest

from granwaves.continuum.rheology_law import TRULSSON_2012_2D, ModelInputError, Rheology

DERIVATIVE_REL_TOL = 1e-7   # central difference against the analytic derivative
STEP = 1e-4                 # of phi_c - phi: the scale on which f and mu vary


@pytest.mark.parametrize("phi", [0.5, 0.78, 0.81, 0.816])
def test_derivatives_match_finite_differences(phi):
    r = TRULSSON_2012_2D
    h = STEP * (r.phi_c - phi)
    assert r.f_prime(phi) == pytest.approx((r.f(phi + h) - r.f(phi - h)) / (2 * h),
                                           rel=DERIVATIVE_REL_TOL)
    assert r.mu_prime(phi) == pytest.approx((r.mu(phi + h) - r.mu(phi - h)) / (2 * h),
                                            rel=DERIVATIVE_REL_TOL)


def test_values_and_limits():
    r = TRULSSON_2012_2D
    eps = 0.037
    assert r.f(r.phi_c - eps) == pytest.approx(0.33**2 / eps**2)
    assert r.mu(r.phi_c - 1e-9) == pytest.approx(r.mu_c, abs=1e-8)       # mu -> mu_c at jamming
    assert r.mu(1e-9) == pytest.approx(r.mu_c + r.delta_mu / (1 + 0.36 * 0.33 / (0.817 - 1e-9)))
    assert r.mu_prime(0.8) < 0.0                                          # mu falls towards mu_c
    local = r.at(0.8)
    assert (local.phi, local.f, local.mu, local.g) == (0.8, r.f(0.8), r.mu(0.8), 2.0)


@pytest.mark.parametrize("phi", [0.817, 0.9, 0.0, -0.1, math.nan, "abc"])
def test_refuses_phi_outside_the_flowing_side(phi):
    with pytest.raises(ModelInputError, match=r"phi: .*allowed: 0 < phi < phi_c = 0.817"):
        TRULSSON_2012_2D.at(phi)


@pytest.mark.parametrize("key, value, allowed", [
    ("b", 0.0, "f'"),            # f' = 0: no dynamical compressibility
    ("b", -0.3, "b > 0"),
    ("a", 0.0, "a > 0"),
    ("phi_c", 1.2, "0 < phi_c < 1"),
    ("mu_c", -0.1, "mu_c >= 0"),
    ("delta_mu", math.inf, "finite"),
    ("g", -1.0, "g >= 0"),
    ("g", True, "a finite number"),
])
def test_refuses_bad_parameters(key, value, allowed):
    params = dict(phi_c=0.817, a=0.36, b=0.33, mu_c=0.28, delta_mu=0.57, g=2.0)
    params[key] = value
    with pytest.raises(ModelInputError, match=rf"rheology\.{key}: .*allowed: .*{allowed}"):
        Rheology(**params)


def test_replace_validates():
    assert TRULSSON_2012_2D.replace(g=0.0).g == 0.0
    with pytest.raises(ModelInputError, match="rheology.g"):
        TRULSSON_2012_2D.replace(g=-2.0)
