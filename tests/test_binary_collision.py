"""The theory of one clamped binary collision: e(zeta) and t_c against a direct numerical
integration of the collision, the inversion zeta(e), and the limits."""

import math
import subprocess
import sys

import pytest
from scipy.integrate import solve_ivp

from granwaves.binary_collision import (
    contact_duration,
    damping_coefficient,
    damping_ratio,
    restitution_from_damping_ratio,
)

REL_TOL = 1e-10
ODE_REL_TOL = 1e-7  # the integrator's tolerances are 1e-12: e and t_c to ~1e-9


def _integrated_collision(zeta: float) -> tuple[float, float]:
    """(omega_0 t_c, e) of a head-on collision integrated numerically, independent of the
    closed forms: delta'' = -F with F = delta + 2 zeta delta' (omega_0 = 1, m* = 1) from
    delta = 0, delta' = 1, until the clamped force F first returns to zero."""
    def force(t, y):
        return y[0] + 2.0 * zeta * y[1]

    force.terminal, force.direction = True, -1.0
    sol = solve_ivp(lambda t, y: [y[1], -force(t, y)], (0.0, 100.0), [0.0, 1.0],
                    events=force, rtol=1e-12, atol=1e-14, method="DOP853")
    (t_end,), (y_end,) = sol.t_events[0], sol.y_events[0]
    return t_end, -y_end[1]


@pytest.mark.parametrize("zeta", [0.05, 0.3, 0.7, 1.0, 1.5, 3.0])
def test_closed_forms_match_the_integrated_collision(zeta):
    """Under-, critically and overdamped: the restitution and the contact duration of the
    closed forms are those of the integrated collision."""
    t_c, e = _integrated_collision(zeta)
    assert restitution_from_damping_ratio(zeta) == pytest.approx(e, rel=ODE_REL_TOL)
    assert contact_duration(1.0, e, 1.0) == pytest.approx(t_c, rel=ODE_REL_TOL)


@pytest.mark.parametrize("e", [0.05, 0.1, 0.3, 0.5, 0.9, 0.99])
def test_inversion_returns_e(e):
    assert restitution_from_damping_ratio(damping_ratio(e)) == pytest.approx(e, rel=REL_TOL)


def test_textbook_damping_gives_higher_e_once_clamped():
    """The textbook zeta for e = 0.1 (contact ending at delta = 0, the force allowed to turn
    attractive) returns a clearly larger e once the force is clamped (the integrated
    collision gives about 0.25); e = 0.1 needs an overdamped spring."""
    e = 0.1
    zeta_textbook = -math.log(e) / math.sqrt(math.pi**2 + math.log(e) ** 2)
    _, e_clamped = _integrated_collision(zeta_textbook)
    assert e_clamped > 2.0 * e
    assert restitution_from_damping_ratio(zeta_textbook) == pytest.approx(e_clamped,
                                                                          rel=ODE_REL_TOL)
    assert damping_ratio(e) > 1.0


def test_limits_and_continuity():
    assert contact_duration(1.0, 1.0, 1.0) == pytest.approx(math.pi)
    # critical damping: e = exp(-2), continuous from both sides
    for z in (1 - 1e-7, 1.0, 1 + 1e-7):
        assert restitution_from_damping_ratio(z) == pytest.approx(math.exp(-2), rel=1e-5)
    # weak damping: the clamp hardly matters, textbook formula recovered
    e = 0.999
    assert damping_ratio(e) == pytest.approx(-math.log(e) / math.pi, rel=1e-3)


def test_scaling_with_stiffness_and_mass():
    assert contact_duration(4.0, 0.5, 1.0) == pytest.approx(0.5 * contact_duration(1.0, 0.5, 1.0))
    assert damping_coefficient(4.0, 0.5, 9.0) == pytest.approx(6 * damping_coefficient(1, 0.5, 1))


@pytest.mark.parametrize("bad", [0.0, -0.1, 1.5])
def test_bad_restitution_refused(bad):
    with pytest.raises(ValueError, match="restitution"):
        damping_ratio(bad)


def test_config_and_the_collision_theory_do_not_import_numba():
    """Building the workflow's DAG imports granwaves.config, whose contact duration comes
    from this module: neither may import numba (nor set its cache directory)."""
    code = ("import sys, granwaves.config, granwaves.binary_collision;"
            "granwaves.config.RunConfig().contact_duration;"
            "assert 'numba' not in sys.modules, 'numba imported'")
    subprocess.run([sys.executable, "-c", code], check=True)
