"""The local rheology of the paper (its Eqs. for f(phi) and mu(phi)) and the bulk viscosity g.

    P / (rho d^2 gamma_dot^2) = f(phi) = b^2 / (phi_c - phi)^2,
    mu(phi) = mu_c + delta_mu / (1 + a b / (phi_c - phi)),
    g(phi) = g (taken constant, the paper's g -> g_c hypothesis).

All quantities are dimensionless. `Rheology.at(phi)` evaluates the law and its derivatives at
one base-state volume fraction and refuses states where the linearised model is meaningless.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from granwaves.errors import ModelInputError


def require(name: str, value, allowed: str, ok: bool) -> None:
    """Raise ModelInputError naming `name`, its `value` and what is `allowed`, unless `ok`."""
    if not ok:
        raise ModelInputError([f"{name}: {value!r}; allowed: {allowed}"])


def require_positive(name: str, value) -> float:
    """`value` as a float, or ModelInputError unless it is finite and > 0."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ModelInputError([f"{name}: {value!r}; allowed: a finite number > 0"]) from None
    require(name, x, "a finite number > 0", math.isfinite(x) and x > 0.0)
    return x


@dataclass(frozen=True)
class LocalRheology:
    """The rheology and its derivatives at one base state (all dimensionless).

    phi: base volume fraction; f = P / (rho d^2 gamma_dot^2); f_prime = df/dphi (> 0);
    mu: effective friction; mu_prime = dmu/dphi (< 0 for the paper's law); g: bulk viscosity.
    """

    phi: float
    f: float
    f_prime: float
    mu: float
    mu_prime: float
    g: float


@dataclass(frozen=True)
class Rheology:
    """Parameters of the local rheology (dimensionless).

    phi_c: jamming volume fraction; a, b: the constants of f and mu (b > 0, a > 0);
    mu_c: friction at jamming; delta_mu: the rise of mu away from jamming (mu -> mu_c + delta_mu
    for phi_c - phi >> a b); g: rescaled bulk viscosity (constant, >= 0).
    """

    phi_c: float
    a: float
    b: float
    mu_c: float
    delta_mu: float
    g: float = 0.0

    def __post_init__(self):
        problems = []
        for name, allowed, ok in (
            ("phi_c", "0 < phi_c < 1", lambda v: 0.0 < v < 1.0),
            ("a", "a > 0", lambda v: v > 0.0),
            # f' = 2 b^2 / (phi_c - phi)^3 vanishes for b = 0: no compressibility, no wave.
            ("b", "b > 0 (f'(phi) = 2 b^2 / (phi_c - phi)^3 must be > 0)", lambda v: v > 0.0),
            ("mu_c", "mu_c >= 0", lambda v: v >= 0.0),
            ("delta_mu", "delta_mu >= 0", lambda v: v >= 0.0),
            ("g", "g >= 0", lambda v: v >= 0.0),
        ):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not (
                    math.isfinite(value) and ok(value)):
                problems.append(f"rheology.{name}: {value!r}; allowed: a finite number, {allowed}")
        if problems:
            raise ModelInputError(problems)

    def replace(self, **changes) -> Rheology:
        """A validated copy with some parameters changed (e.g. `g=0.0`)."""
        return dataclasses.replace(self, **changes)

    def check_phi(self, phi) -> float:
        """phi as a float, or ModelInputError unless 0 < phi < phi_c."""
        try:
            x = float(phi)
        except (TypeError, ValueError):
            x = math.nan
        require("phi", phi, f"0 < phi < phi_c = {self.phi_c!r} (the flowing side of jamming)",
                math.isfinite(x) and 0.0 < x < self.phi_c)
        return x

    def f(self, phi) -> float:
        """f(phi) = b^2 / (phi_c - phi)^2 = P / (rho d^2 gamma_dot^2)."""
        return self.b**2 / (self.phi_c - self.check_phi(phi)) ** 2

    def f_prime(self, phi) -> float:
        """df/dphi = 2 b^2 / (phi_c - phi)^3."""
        return 2.0 * self.b**2 / (self.phi_c - self.check_phi(phi)) ** 3

    def mu(self, phi) -> float:
        """mu(phi) = mu_c + delta_mu / (1 + a b / (phi_c - phi))."""
        eps = self.phi_c - self.check_phi(phi)
        return self.mu_c + self.delta_mu * eps / (eps + self.a * self.b)

    def mu_prime(self, phi) -> float:
        """dmu/dphi = -delta_mu a b / (phi_c - phi + a b)^2 (mu decreases towards mu_c)."""
        eps = self.phi_c - self.check_phi(phi)
        return -self.delta_mu * self.a * self.b / (eps + self.a * self.b) ** 2

    def at(self, phi) -> LocalRheology:
        """The law and its derivatives at the base state phi (checked: 0 < phi < phi_c)."""
        phi = self.check_phi(phi)
        local = LocalRheology(phi=phi, f=self.f(phi), f_prime=self.f_prime(phi),
                              mu=self.mu(phi), mu_prime=self.mu_prime(phi), g=float(self.g))
        require("f'(phi)", local.f_prime, "f' > 0 (a compressible base state)",
                local.f_prime > 0.0 and math.isfinite(local.f_prime))
        return local


# The 2D values of Trulsson et al. 2012 quoted by the paper, for *comparison* only (tests,
# docs). mu_c is not given by the paper: 0.28 is our test value (typical of 2D disks with
# mu_p = 0.4); g = 2 is the paper's own fit. The workflow uses the parameters fitted to its
# DEM runs instead.
TRULSSON_2012_2D = Rheology(phi_c=0.817, a=0.36, b=0.33, mu_c=0.28, delta_mu=0.57, g=2.0)
