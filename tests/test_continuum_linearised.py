"""The linear operator against the nonlinear constitutive law and equations.

Two independent checks: finite differences of the nonlinear stress tensor (always), and a
symbolic linearisation of the full momentum and continuity equations (needs sympy, in the
`test` extra).
"""

import math

import numpy as np
import pytest

from granwaves.continuum.linearised import sagittal_matrix, stress_matrix
from granwaves.continuum.rheology_law import TRULSSON_2012_2D, Rheology

FD_REL_TOL = 1e-6      # central differences of the nonlinear stress, amplitude 1e-6
SYMBOLIC_REL_TOL = 1e-12
RHEOLOGY = Rheology(phi_c=0.817, a=0.36, b=0.33, mu_c=0.28, delta_mu=0.57, g=1.3)


def nonlinear_stress(rheology, phi, grad):
    """sigma_ij / (rho d^2) of the paper's Eq. (1) in 2D (x, z); grad[i, j] = d_i u_j."""
    gd = grad + grad.T
    norm = math.sqrt(0.5 * np.sum(gd * gd))
    return rheology.f(phi) * norm * (-norm * np.eye(2) + rheology.mu(phi) * gd
                                     + rheology.g * np.trace(gd) * np.eye(2))


@pytest.mark.parametrize("phi, omega", [(0.78, 3.0), (0.8, 0.4), (0.81, 20.0)])
def test_stress_matrix_is_the_derivative_of_the_nonlinear_law(phi, omega):
    """sigma^1 = C u' with phi^1 = i phi u_z' / omega (continuity), real and imaginary parts
    probed separately: a real phi^1 amplitude comes from an imaginary u_z'."""
    c = stress_matrix(RHEOLOGY.at(phi), omega)
    h = 1e-6
    base = np.array([[0.0, 1.0], [0.0, 0.0]])  # d_z u_x = gamma_dot = 1
    for col, (dux, duz) in enumerate(((1.0, 0.0), (0.0, 1.0))):
        # velocity-gradient part (real u'), then the volume-fraction part (u_z' = -i omega/phi)
        grad = base + h * np.array([[0.0, 0.0], [dux, duz]])
        grad_m = base - h * np.array([[0.0, 0.0], [dux, duz]])
        d_sigma = (nonlinear_stress(RHEOLOGY, phi, grad)
                   - nonlinear_stress(RHEOLOGY, phi, grad_m)) / (2 * h)
        expect_real = np.array([d_sigma[0, 1], d_sigma[1, 1]])  # (sigma_xz, sigma_zz)
        assert c[:, col].real == pytest.approx(expect_real, rel=FD_REL_TOL, abs=1e-6)
    dphi = (np.array([[nonlinear_stress(RHEOLOGY, phi + s * h, base)[0, 1],
                       nonlinear_stress(RHEOLOGY, phi + s * h, base)[1, 1]] for s in (1, -1)]))
    d_sigma_dphi = (dphi[0] - dphi[1]) / (2 * h)
    # phi^1 = i phi u_z' / omega: the imaginary part of C[:, z] is d sigma / d phi * phi / omega
    assert c[:, 1].imag == pytest.approx(d_sigma_dphi * phi / omega, rel=FD_REL_TOL)
    assert c[:, 0].imag == pytest.approx([0.0, 0.0], abs=1e-12)


def test_symbolic_linearisation_of_the_full_equations():
    sp = pytest.importorskip("sympy")
    z, t, eps = sp.symbols("z t epsilon", real=True)
    om, k, phi0 = sp.symbols("Omega K phi", positive=True)
    fs, mus = sp.Function("f"), sp.Function("mu")
    g = sp.Symbol("g")
    ux_a, uz_a, ph_a = sp.symbols("U_x U_z Phi")
    wave = sp.exp(sp.I * om * t + sp.I * k * z)
    ux, uz, ph = z + eps * ux_a * wave, eps * uz_a * wave, phi0 + eps * ph_a * wave
    grad = {("x", "x"): 0, ("x", "z"): sp.diff(ux, z), ("z", "x"): 0, ("z", "z"): sp.diff(uz, z)}
    gd = {(i, j): grad[i, j] + grad[j, i] for i in "xz" for j in "xz"}
    trace = gd["x", "x"] + gd["z", "z"]
    norm = sp.sqrt(sum(v**2 for v in gd.values()) / 2)
    sigma = {ij: fs(ph) * norm * (-norm * int(ij[0] == ij[1]) + mus(ph) * gd[ij]
                                  + g * trace * int(ij[0] == ij[1])) for ij in gd}
    vel = {"x": ux, "z": uz}
    # D/Dt = d_t + u . grad: only z derivatives (no x dependence), so u_z d_z.
    momentum = [ph * (sp.diff(vel[i], t) + uz * sp.diff(vel[i], z)) - sp.diff(sigma["z", i], z)
                for i in "xz"]
    continuity = sp.diff(ph, t) + uz * sp.diff(ph, z) + ph * sp.diff(uz, z)

    def linear(expr):
        return sp.simplify(sp.diff(expr, eps).subs(eps, 0) / wave)

    phi1 = sp.solve(linear(continuity), ph_a)[0]
    rows = [sp.expand(linear(e).subs(ph_a, phi1)) for e in momentum]
    sym = sp.Matrix([[sp.diff(r, ux_a), sp.diff(r, uz_a)] for r in rows])
    phi, kk, w = 0.79, 0.3, 2.5
    loc = RHEOLOGY.at(phi)
    x = sp.Symbol("x")
    values = {phi0: phi, k: kk, om: w, g: RHEOLOGY.g}
    subs_f = {fs(phi0): loc.f, mus(phi0): loc.mu,
              sp.Subs(sp.Derivative(fs(x), x), x, phi0): loc.f_prime,
              sp.Subs(sp.Derivative(mus(x), x), x, phi0): loc.mu_prime}
    derivs = {sp.Derivative(fs(phi0), phi0): loc.f_prime,
              sp.Derivative(mus(phi0), phi0): loc.mu_prime}
    numeric = np.array(sym.subs(derivs).subs(subs_f).subs(values).evalf(), dtype=complex)
    assert numeric == pytest.approx(sagittal_matrix(loc, kk, w), rel=SYMBOLIC_REL_TOL)


def test_inviscid_operator_keeps_only_compressibility_and_friction_change():
    loc = TRULSSON_2012_2D.at(0.8)
    c = stress_matrix(loc, 2.0, viscous_scale=0.0)
    assert c.real == pytest.approx(np.zeros((2, 2)))
    assert c[1, 1].imag == pytest.approx(-loc.f_prime * loc.phi / 2.0)
