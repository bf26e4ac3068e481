"""The clamped spring-dashpot law: e(zeta) inverted exactly, and its limits."""

import math
import subprocess
import sys

import pytest

from granwaves.binary_collision import (
    contact_duration,
    damping_coefficient,
    damping_ratio,
    restitution_from_damping_ratio,
)

REL_TOL = 1e-10


@pytest.mark.parametrize("e", [0.05, 0.1, 0.3, 0.5, 0.9, 0.99])
def test_inversion_returns_e(e):
    assert restitution_from_damping_ratio(damping_ratio(e)) == pytest.approx(e, rel=REL_TOL)


def test_textbook_damping_gives_higher_e_once_clamped():
    """SPEC §2: the textbook zeta for e = 0.1 returns about 0.25 with the clamp."""
    e = 0.1
    zeta_textbook = -math.log(e) / math.sqrt(math.pi**2 + math.log(e) ** 2)
    assert restitution_from_damping_ratio(zeta_textbook) == pytest.approx(0.2527, abs=1e-3)
    assert damping_ratio(e) > 1.0  # e = 0.1 needs an overdamped spring once clamped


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
