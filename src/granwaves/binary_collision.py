"""The theory of one clamped binary collision: damping ratio, restitution, contact duration.

The engine's normal force (granwaves.engine.contacts.spring_dashpot; docs/model.md,
"Contact law") is a linear spring-dashpot clamped repulsive: F_n = kn * delta +
gamma_n * d(delta)/dt, set to zero whenever that sum is negative. This module solves the
head-on collision of two grains under that force alone, in closed form, to choose gamma_n
for a target restitution and to give the contact duration that sets the time step. Pure
Python and scipy: importing it does not import numba.

For a head-on binary collision of reduced mass m* the overlap obeys
m* delta'' + gamma_n delta' + kn delta = 0 while the force is positive; with
omega_0 = sqrt(kn / m*) and the damping ratio zeta = gamma_n / (2 sqrt(m* kn)), the
contact ends when the force (= -m* delta'') first vanishes, i.e. at delta'' = 0,
which comes *before* delta returns to zero. The restitution coefficient is then
e = -delta'(t_c) / delta'(0), a function of zeta only (Schwager & Pöschel, PRE 2007).

The textbook zeta = -ln e / sqrt(pi^2 + ln^2 e) assumes the contact ends at delta = 0
(attractive force allowed at the end): with the clamp it returns a larger e (0.25 for a
target of 0.1). Here e(zeta) is inverted numerically, exactly, once per e.
All times are in units of 1/omega_0 unless a function takes kn and m* explicitly.
"""

from __future__ import annotations

import math
from functools import lru_cache

from scipy.optimize import brentq


def _collision_end(zeta: float) -> tuple[float, float]:
    """Return (omega_0 * t_c, e) of a clamped head-on collision with damping ratio zeta.

    Closed forms of delta(t) for delta(0) = 0, delta'(0) = 1 (omega_0 = 1); the end time
    solves delta''(t) = 0 and e = -delta'(t_c).
    """
    if zeta < 0.0:
        raise ValueError(f"damping ratio zeta={zeta!r} must be >= 0")
    if zeta == 0.0:
        return math.pi, 1.0
    if zeta < 1.0:
        w = math.sqrt(1.0 - zeta * zeta)
        # delta'' ∝ e^{-zeta t} [(zeta^2 - w^2) sin wt - 2 zeta w cos wt] = 0
        wt = math.pi - math.atan2(2.0 * zeta * w, w * w - zeta * zeta)  # in (0, pi)
        t = wt / w
        v = math.exp(-zeta * t) * (math.cos(wt) - zeta / w * math.sin(wt))
        return t, -v
    if zeta == 1.0:
        # delta = t e^{-t}; delta'' = (t - 2) e^{-t} = 0 at t = 2; delta' = (1 - t) e^{-t}
        return 2.0, math.exp(-2.0)
    s = math.sqrt(zeta * zeta - 1.0)
    r1, r2 = -zeta + s, -zeta - s  # delta = (e^{r1 t} - e^{r2 t}) / (2 s)
    # delta'' = 0: r1^2 e^{r1 t} = r2^2 e^{r2 t}  ->  t = 2 ln(r2/r1) / (r1 - r2)
    t = 2.0 * math.log(r2 / r1) / (r1 - r2)
    v = (r1 * math.exp(r1 * t) - r2 * math.exp(r2 * t)) / (2.0 * s)
    return t, -v


def restitution_from_damping_ratio(zeta: float) -> float:
    """Restitution coefficient e of the clamped law for damping ratio zeta (>= 0)."""
    return _collision_end(zeta)[1]


@lru_cache(maxsize=256)
def damping_ratio(restitution: float) -> float:
    """Damping ratio zeta = gamma_n / (2 sqrt(m* kn)) whose clamped collision returns e.

    restitution: e in (0, 1]. e(zeta) decreases monotonically from 1 (zeta = 0) towards 0.
    """
    if not 0.0 < restitution <= 1.0:
        raise ValueError(f"restitution={restitution!r}: allowed range is (0, 1]")
    if restitution == 1.0:
        return 0.0
    hi = 1.0
    while restitution_from_damping_ratio(hi) > restitution:
        hi *= 2.0
        if hi > 1e8:
            raise ValueError(f"restitution={restitution!r} is too small to reach")
    return brentq(lambda z: restitution_from_damping_ratio(z) - restitution, 0.0, hi,
                  xtol=1e-15, rtol=1e-15)


def damping_coefficient(kn: float, restitution: float, reduced_mass: float) -> float:
    """gamma_n (force per unit overlap velocity) for a pair of reduced mass m*.

    kn: normal stiffness (force per length); reduced_mass: m* = m_i m_j / (m_i + m_j),
    or m_i for a wall contact (wall grain of infinite mass).
    """
    return 2.0 * damping_ratio(restitution) * math.sqrt(reduced_mass * kn)


def contact_duration(kn: float, restitution: float, reduced_mass: float) -> float:
    """Time t_c during which the clamped normal force of a binary collision is nonzero."""
    if kn <= 0.0 or reduced_mass <= 0.0:
        raise ValueError(f"kn={kn!r} and reduced_mass={reduced_mass!r} must be > 0")
    return _collision_end(damping_ratio(restitution))[0] / math.sqrt(kn / reduced_mass)
