"""The continuum model on a measured base state (docs/continuum.md, "The model on the measured
base state").

The uniform solver (forced.py, dispersion.py) linearises about homogeneous simple shear
between no-slip walls. Here the base state is a steady shear flow whose volume fraction
phi0(z) and shear rate gamma0(z) vary across the gap, as the time-averaged profiles of a run
file do (wall layers), between walls that slip.

Units: rho = d = 1 and time in units of 1 / gamma_ref, a reference shear rate (for a run: its
bulk shear rate). So z, H and slip lengths are in d, gamma0 in gamma_ref, omega in gamma_ref,
the base pressure P in rho d^2 gamma_ref^2, velocities in d gamma_ref, force densities in
rho d gamma_ref^2 and a response |chi| in 1 / (rho gamma_ref).

Base state. Steady simple shear has d sigma_zz / dz = 0, so the pressure P is uniform across
the gap (exact, also in the DEM), while phi0 and the inertial number I = gamma0 / sqrt(P) vary.
The law sigma = f(phi) |gd| [-|gd| I + mu(phi) gd + g tr(gd) I] (docs/continuum.md) is
linearised about (phi0(z), gamma0(z)) with its pressure f(phi0) gamma0^2 set to the uniform P:
a measured profile is not a solution of the local law (the wall layers are non-local), and P
is the part of the base stress that momentum balance fixes. The linear stresses then need,
locally (' = d/dphi, evaluated at phi0(z)):

    K(z)   = P f'/f = 2 P / (phi_c - phi0)    compressibility dP/dphi at fixed shear rate
    S(z)   = P (f mu)'/f = P (mu' + mu f'/f)  friction change d sigma_xz / dphi
    eta(z) = P / gamma0(z)                    viscosity scale f |gd| of the base flow
    mu(z)  = mu(phi0),  g                     friction and bulk viscosity

    sigma1_xz = S phi1 + 2 mu eta u_x'
    sigma1_zz = -K phi1 - 2 eta u_x' + 2 (mu + g) eta u_z'
    phi0 (d_t u_x + gamma0 u_z) = d_z sigma1_xz + F_x,   phi0 d_t u_z = d_z sigma1_zz + F_z
    d_t phi1 = -d_z (phi0 u_z)

(' on u = d/dz). For uniform phi0, gamma0 = 1 and P = f(phi0) these are the uniform solver's
equations (linearised.py) term by term. The local wave speed is c(z) = sqrt(K): with P
uniform it goes as (phi_c - phi0)^(-1/2), not as the uniform model's (phi_c - phi)^(-3/2),
which holds at fixed shear rate. The base-state residual of the x momentum (mu(phi0) P is not
uniform where phi0 varies) is what the non-local wall layers balance; it is not part of the
linear problem. viscous_scale s multiplies every strain-rate term (eta), as in
linearised.stress_matrix.

Walls at z = z_b and z = z_t (the wall lines z = 0 and H by default): u_z = 0 (impenetrable)
and the Navier slip u_x = +l_b u_x' at z_b, u_x = -l_t u_x' at z_t, with the slip lengths of
the base flow (slip velocity over the wall shear rate): slip_model="navier", the model's
choice. slip_model="effective_gap" applies the same Robin condition to u_z too: both walls
then act as no-slip walls moved out by l_b and l_t (up to O((k l)^3), tested), the
effective-gap picture, which moves the impenetrable wall and is kept for comparison.

Forcing: the DEM's force f sin(omega t) sin(n pi z / H) acts on every free grain, so its
density follows the number density, taken proportional to phi0 (the grain sizes do not sort
across the gap): F(z) = F phi0(z) / phi_ref sin(n pi z / H), F the bulk force density.
Projection: the DEM's mass-weighted one, u_hat_n = 2 int phi0 u sin(n pi z / H) dz /
int phi0 dz (docs/model.md, "Mode projections"), (2 / H) int u sin for uniform phi0.

Numerics: Chebyshev collocation on [0, H] (chebyshev.py) in conservative form
d_z (c(z) d_z u); the base-state samples are interpolated onto the nodes by a cubic spline and
held constant outside their range. Free modes: the generalised eigenproblem in (u_x, u_z,
phi1) with lambda = i omega (exp(i omega t): damped modes have Im omega > 0). Convergence is
spectral for analytic profiles; a measured profile held constant near the walls has a kink,
so it converges algebraically (docs/continuum.md gives the measured orders).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import xarray as xr
from scipy.interpolate import CubicSpline
from scipy.signal import savgol_filter

from granwaves.continuum import chebyshev
from granwaves.continuum.forced import DIRECTIONS, phase_zero_crossing
from granwaves.continuum.per_run import fit_spectrum, spectrum_frequencies
from granwaves.continuum.rheology_law import ModelInputError, Rheology, require, require_positive
from granwaves.contract import units as U
from granwaves.io import provenance_attrs
from granwaves.response import response_from_complex_amplitude

SLIP_MODELS = ("navier", "effective_gap")
WALL_POSITIONS = ("line", "surface")
DEFAULT_RESOLUTION = 64        # Chebyshev degree: a measured state converges algebraically
# Largest relative change of the free modes from degree 3N/4 to N: a measured profile
# converges algebraically (~1e-4 at two nodes per bin, docs/continuum.md), far below what
# the profile's own scatter moves.
CONVERGENCE_TOLERANCE = 1e-3
MIN_MODE_OVERLAP = 0.5         # |<u_z, sin(n pi z/H)>| / norms: "mode n" of a uniform state
# Continuation of a mode from the uniform state: a step in the homotopy parameter is taken
# when the root moves by at most CONTINUATION_MAX_CHANGE of itself (else it is halved).
CONTINUATION_FIRST_STEP = 0.125
CONTINUATION_MAX_CHANGE = 0.05
CONTINUATION_MIN_STEP = 1e-3
# The shear rate of a measured profile: Savitzky-Golay, quadratic over 5 bins (exact for a
# profile quadratic on 5 d, the wall layers are ~5-10 d thick; one-bin differences of the
# time-averaged u_x scatter by ~3 % in the bulk).
SHEAR_RATE_WINDOW_BINS = 5
SHEAR_RATE_POLYORDER = 2
RUN_ATTRS = ("gap_height", "profile_bin_width", "wall_grain_diameter", "shear_rate",
             "shear_rate_bulk", "phi_bulk")
RUN_VARIABLES = ("phi_profile", "u_x_profile")
MODE_PREDICTED = ("omega_mode", "omega0_mode", "quality_mode", "omega_phase_zero",
                  "omega0_oscillator", "quality_oscillator")


def _finite_array(name: str, values, shape=None) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    require(name, values, "a 1-D array of finite numbers" + (f" of shape {shape}" if shape
                                                             else " with >= 2 entries"),
            arr.ndim == 1 and np.isfinite(arr).all()
            and (arr.shape == shape if shape else arr.size >= 2))
    return arr


@dataclass(frozen=True)
class BaseState:
    """A steady shear flow across the gap, sampled at z (model units: module docstring).

    z: sample positions [d], shape [n >= 2], strictly increasing inside [0, gap]; phi: base
    volume fraction at z [1], shape [n]; shear_rate: gamma0 = d u_x / dz at z [gamma_ref],
    shape [n], > 0; gap: H [d]; pressure: the uniform base P [rho d^2 gamma_ref^2];
    phi_reference: the bulk phi that the force density F refers to; slip_length_bottom,
    slip_length_top: Navier slip lengths l_b, l_t of the bottom and top walls [d] (>= 0;
    0: no slip); wall_bottom, wall_top: z_b, z_t, where the impenetrable walls are [d]
    (default 0 and gap: the wall lines; the forcing and the projections keep sin(n pi z / H)
    on the gap H). Between the walls and z[0], z[-1] the state is held at its end values.
    """

    z: np.ndarray
    phi: np.ndarray
    shear_rate: np.ndarray
    gap: float
    pressure: float
    phi_reference: float
    slip_length_bottom: float = 0.0
    slip_length_top: float = 0.0
    wall_bottom: float = 0.0
    wall_top: float | None = None

    def __post_init__(self):
        gap = require_positive("gap (H)", self.gap)
        z = _finite_array("z", self.z)
        require("z", self.z, f"strictly increasing, inside [0, gap = {gap!r}]",
                bool(np.all(np.diff(z) > 0)) and z[0] >= 0.0 and z[-1] <= gap)
        phi = _finite_array("phi", self.phi, z.shape)
        require("phi", self.phi, "values in (0, 1)", bool(np.all((phi > 0) & (phi < 1))))
        rate = _finite_array("shear_rate", self.shear_rate, z.shape)
        require("shear_rate", self.shear_rate, "values > 0 [gamma_ref]", bool(np.all(rate > 0)))
        require("phi_reference", self.phi_reference, "a number in (0, 1)",
                isinstance(self.phi_reference, int | float) and 0 < self.phi_reference < 1)
        top = gap if self.wall_top is None else self.wall_top
        require("wall_bottom, wall_top", (self.wall_bottom, top),
                f"0 <= wall_bottom < wall_top <= gap = {gap!r} [d]",
                all(isinstance(v, int | float) and math.isfinite(v) for v in (self.wall_bottom,
                                                                              top))
                and 0 <= self.wall_bottom < top <= gap)
        for name in ("slip_length_bottom", "slip_length_top"):
            value = getattr(self, name)
            require(name, value, "a finite number >= 0 [d] (0: no slip)",
                    isinstance(value, int | float) and math.isfinite(value) and value >= 0)
        for name, value in (("gap", gap), ("pressure", require_positive("pressure",
                                                                        self.pressure)),
                            ("z", z), ("phi", phi), ("shear_rate", rate),
                            ("phi_reference", float(self.phi_reference)),
                            ("slip_length_bottom", float(self.slip_length_bottom)),
                            ("slip_length_top", float(self.slip_length_top)),
                            ("wall_bottom", float(self.wall_bottom)), ("wall_top", float(top))):
            object.__setattr__(self, name, value)


def uniform_base_state(rheology: Rheology, phi: float, gap: float,
                       slip_length: float = 0.0) -> BaseState:
    """The homogeneous state of the uniform solver: phi0 = phi, gamma0 = 1 (gamma_ref is the
    base shear rate), P = f(phi), slip length slip_length [d] at both walls."""
    phi = rheology.check_phi(phi)
    gap = require_positive("gap (H)", gap)
    return BaseState(z=np.array([0.0, gap]), phi=np.full(2, phi), shear_rate=np.ones(2),
                     gap=gap, pressure=rheology.f(phi), phi_reference=phi,
                     slip_length_bottom=slip_length, slip_length_top=slip_length)


def _interpolate(z_samples: np.ndarray, values: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Cubic spline of the samples at z with zero slope at its ends, held at the end values
    outside: the held extension to the walls is then continuous with its first derivative."""
    spline = CubicSpline(z_samples, values, bc_type="clamped")
    return spline(np.clip(z, z_samples[0], z_samples[-1]))


@dataclass(frozen=True)
class LocalCoefficients:
    """The linear problem's coefficients at the points z (module docstring), shapes [n].

    phi: phi0 [1]; shear_rate: gamma0 [gamma_ref]; mu: mu(phi0) [1]; compressibility:
    K = P f'/f [rho d^2 gamma_ref^2]; friction_change: S = P (f mu)'/f [rho d^2 gamma_ref^2];
    viscosity: eta = P / gamma0 [rho d^2 gamma_ref]; g: the bulk viscosity [1].
    """

    phi: np.ndarray
    shear_rate: np.ndarray
    mu: np.ndarray
    compressibility: np.ndarray
    friction_change: np.ndarray
    viscosity: np.ndarray
    g: float


def local_coefficients(rheology: Rheology, base: BaseState, z) -> LocalCoefficients:
    """The coefficients of the linearised equations at the points z [d] (shape [n])."""
    z = np.asarray(z, dtype=float)
    phi = _interpolate(base.z, base.phi, z)
    rate = _interpolate(base.z, base.shear_rate, z)
    require("shear_rate", base.shear_rate, "a profile whose spline stays > 0",
            bool(np.all(rate > 0)))
    local = [rheology.at(p) for p in phi]
    f_ratio = np.array([loc.f_prime / loc.f for loc in local])
    mu = np.array([loc.mu for loc in local])
    mu_prime = np.array([loc.mu_prime for loc in local])
    p = base.pressure
    return LocalCoefficients(phi=phi, shear_rate=rate, mu=mu, compressibility=p * f_ratio,
                             friction_change=p * (mu_prime + mu * f_ratio),
                             viscosity=p / rate, g=float(rheology.g))


@dataclass(frozen=True)
class _Collocation:
    """The discrete problem (lambda B - A) v = rhs, v = (u_x, u_z, phi1) on the nodes z (from
    z_t down to z_b), wall rows of A replaced by the boundary conditions (B zero there)."""

    z: np.ndarray
    a: np.ndarray
    b: np.ndarray
    weights: np.ndarray   # mass-weighted projection: u_hat = (weights * sin) @ u
    phi: np.ndarray


def _collocation(rheology: Rheology, base: BaseState, resolution: int, slip_model: str,
                 viscous_scale: float) -> _Collocation:
    require("slip_model", slip_model, f"one of {list(SLIP_MODELS)}",
            slip_model in SLIP_MODELS)
    require("resolution", resolution, "an integer >= 8",
            isinstance(resolution, int | np.integer) and resolution >= 8)
    require("viscous_scale", viscous_scale, "a finite number >= 0",
            math.isfinite(viscous_scale) and viscous_scale >= 0)
    n = int(resolution)
    width = base.wall_top - base.wall_bottom
    z = base.wall_bottom + 0.5 * width * (1.0 + chebyshev.nodes(n))
    d = (2.0 / width) * chebyshev.differentiation_matrix(n)
    c = local_coefficients(rheology, base, z)
    s = viscous_scale

    def flux(coefficient):  # d_z (coefficient d_z .)
        return d @ (coefficient[:, None] * d)

    zero = np.zeros((n + 1, n + 1))
    a = np.block([
        [flux(2 * s * c.mu * c.viscosity), -np.diag(c.phi * c.shear_rate),
         d @ np.diag(c.friction_change)],
        [-flux(2 * s * c.viscosity), flux(2 * s * (c.mu + c.g) * c.viscosity),
         -d @ np.diag(c.compressibility)],
        [zero, -d @ np.diag(c.phi), zero]])
    b = np.diag(np.concatenate([c.phi, c.phi, np.ones(n + 1)]))
    robin = {"x": True, "z": slip_model == "effective_gap"}
    for block, comp in ((0, "x"), (1, "z")):
        for node, sign, length in ((0, 1.0, base.slip_length_top),
                                   (n, -1.0, base.slip_length_bottom)):
            row = block * (n + 1) + node
            a[row] = 0.0
            b[row] = 0.0
            # u = -l u' at z_t (node 0), u = +l u' at z_b (node n)
            a[row, block * (n + 1) + node] = 1.0
            if robin[comp]:
                a[row, block * (n + 1):(block + 1) * (n + 1)] += sign * length * d[node]
    weights = 0.5 * width * chebyshev.clenshaw_curtis_weights(n) * c.phi
    return _Collocation(z=z, a=a, b=b, weights=2.0 * weights / weights.sum(), phi=c.phi)


def _sine(system: _Collocation, gap: float, mode: int) -> np.ndarray:
    return np.sin(mode * math.pi * system.z / gap)


def _require_mode(mode) -> int:
    require("mode", mode, "an integer >= 1", isinstance(mode, int | np.integer) and mode >= 1)
    return int(mode)


def _forced_solution(system: _Collocation, base: BaseState, omega: float, mode: int,
                     direction: str) -> np.ndarray:
    n1 = system.z.size
    rhs = np.zeros(3 * n1, complex)
    row0 = DIRECTIONS.index(direction) * n1
    profile = system.phi / base.phi_reference * _sine(system, base.gap, mode)
    rhs[row0:row0 + n1] = -1j * profile
    for block in (0, 1):
        rhs[[block * n1, block * n1 + n1 - 1]] = 0.0
    v = np.linalg.solve(1j * omega * system.b - system.a, rhs)
    return v.reshape(3, n1)


def forced_profile(rheology: Rheology, base: BaseState, omega: float, mode: int = 1,
                   direction: str = "z", resolution: int = DEFAULT_RESOLUTION,
                   slip_model: str = "navier", viscous_scale: float = 1.0):
    """Complex amplitudes on the nodes for the force density F(z) sin(omega t), F = 1.

    F(z) = phi0(z) / phi_ref sin(mode pi z / H) along `direction`; omega [gamma_ref] > 0.
    Returns (z, u): z [d], shape [resolution + 1], from H down to 0; u, shape [3, resolution
    + 1] complex: (u_x, u_z) [d gamma_ref per rho d gamma_ref^2] and phi1 [1 per rho d
    gamma_ref^2], with u(z, t) = Re[u exp(i omega t)].
    """
    omega = require_positive("omega", omega)
    require("direction", direction, f"one of {list(DIRECTIONS)}", direction in DIRECTIONS)
    system = _collocation(rheology, base, resolution, slip_model, viscous_scale)
    return system.z, _forced_solution(system, base, omega, _require_mode(mode), direction)


def _projection(system: _Collocation, base: BaseState, mode: int, u: np.ndarray) -> np.ndarray:
    return u[:2] @ (system.weights * _sine(system, base.gap, mode))


def projected_amplitude(rheology: Rheology, base: BaseState, omega: float, mode: int = 1,
                        direction: str = "z", resolution: int = DEFAULT_RESOLUTION,
                        slip_model: str = "navier", viscous_scale: float = 1.0) -> np.ndarray:
    """(u_hat_x, u_hat_z), shape [2] complex: the mass-weighted projections on
    sin(mode pi z / H) of the response to the forcing of that mode, unit bulk force density
    [1 / (rho gamma_ref)]."""
    omega = require_positive("omega", omega)
    require("direction", direction, f"one of {list(DIRECTIONS)}", direction in DIRECTIONS)
    mode = _require_mode(mode)
    system = _collocation(rheology, base, resolution, slip_model, viscous_scale)
    return _projection(system, base, mode, _forced_solution(system, base, omega, mode,
                                                            direction))


# The expansion's check against a direct solve at g = 1 (relative): it is exact to rounding
# (1e-12 measured) whatever the conditioning of the eigenvectors (the rank-deficient g term
# leaves many zero rates, which 1 / (1 - g * 0) carries exactly).
G_EXPANSION_TOLERANCE = 1e-8


def projections_in_g(rheology: Rheology, base: BaseState, omega, mode: int = 1,
                     direction: str = "z", resolution: int = DEFAULT_RESOLUTION,
                     slip_model: str = "navier") -> tuple[np.ndarray, np.ndarray]:
    """projected_amplitude at each omega [gamma_ref] (shape [n_omega], > 0) as an exact
    function of the bulk viscosity g (the rheology's g is not used).

    g enters the discrete operator linearly, A(g) = A0 + g A1 (the term 2 g eta u_z' of
    sigma_zz; not the boundary rows), so with C = i omega B - A0 and C^-1 A1 = V diag(r) V^-1,

        u_hat(g) = sum_j residues_j / (1 - g r_j).

    Returns (residues [2, n_omega, m] complex: for u_hat_x, u_hat_z; rates [n_omega, m]
    complex), m = 3 (resolution + 1). Checked against a direct solve at g = 1 per omega.
    """
    omegas = np.atleast_1d(np.asarray(omega, dtype=float))
    for w in omegas:
        require_positive("omega", w)
    require("direction", direction, f"one of {list(DIRECTIONS)}", direction in DIRECTIONS)
    mode = _require_mode(mode)
    at_zero, at_one = (_collocation(rheology.replace(g=g), base, resolution, slip_model, 1.0)
                       for g in (0.0, 1.0))
    per_g = at_one.a - at_zero.a
    n1 = at_zero.z.size
    weights = at_zero.weights * _sine(at_zero, base.gap, mode)
    project = np.zeros((2, 3 * n1))
    project[0, :n1], project[1, n1:2 * n1] = weights, weights
    residues = np.empty((2, omegas.size, 3 * n1), complex)
    rates = np.empty((omegas.size, 3 * n1), complex)
    for j, w in enumerate(omegas):
        system = 1j * w * at_zero.b - at_zero.a
        response = _forced_solution(at_zero, base, w, mode, direction).ravel()
        rates[j], vectors = np.linalg.eig(np.linalg.solve(system, per_g))
        residues[:, j] = (project @ vectors) * np.linalg.solve(vectors, response)
        direct = _projection(at_one, base, mode, _forced_solution(at_one, base, w, mode,
                                                                  direction))
        expanded = np.sum(residues[:, j] / (1.0 - rates[j]), axis=1)
        change = float(np.max(np.abs(expanded - direct) / np.abs(direct)))
        if not change < G_EXPANSION_TOLERANCE:
            raise ModelInputError([f"omega {w:.4g}: the expansion in g is {change:.3g} off "
                                   f"the direct solve at g = 1; allowed: below "
                                   f"{G_EXPANSION_TOLERANCE:g}"])
    return residues, rates


def _rayleigh_quotient(a: np.ndarray, b: np.ndarray, lam: complex, right: np.ndarray,
                       left: np.ndarray, iterations: int = 4):
    """Two-sided Rayleigh-quotient iteration for A x = lambda B x from (lam, right, left):
    cubically convergent to the eigentriple nearest the start (to rounding, ~1e-14, where the
    QZ algorithm leaves up to ~1e-8 on the lowest mode beside the wall rows' infinite
    eigenvalues)."""
    for _ in range(iterations):
        shifted = a - lam * b
        try:
            right_new = np.linalg.solve(shifted, b @ right)
            left_new = np.linalg.solve(shifted.conj().T, b.conj().T @ left)
        except np.linalg.LinAlgError:  # exactly singular: lam is an eigenvalue to rounding
            break
        right, left = right_new, left_new
        right, left = right / np.linalg.norm(right), left / np.linalg.norm(left)
        lam = complex((left.conj() @ a @ right) / (left.conj() @ b @ right))
    return lam, right, left


def _uniform_modes(system: _Collocation, gap: float, n_modes: int):
    """[(lambda, right, left) or None] of a uniform state: mode n is the oscillating
    eigenvector that is sin(n pi z / H) (overlap >= MIN_MODE_OVERLAP; 1 up to rounding)."""
    lam, left, right = scipy.linalg.eig(system.a, system.b, left=True, right=True)
    n1 = system.z.size
    # oscillating roots: complex lambda = i omega, the member with Re omega > 0
    keep = np.flatnonzero(np.isfinite(lam) & (lam.imag > 1e-9 * np.abs(lam)))
    u_z = right[n1:2 * n1, keep]
    w = system.weights
    norm = np.sqrt(w @ np.abs(u_z) ** 2)
    out = []
    for n in range(1, n_modes + 1):
        sine = _sine(system, gap, n)
        overlap = np.abs((w * sine) @ u_z) / (norm * math.sqrt(w @ sine**2))
        i = keep[int(np.argmax(overlap))] if overlap.size else None
        out.append(None if i is None or overlap.max() < MIN_MODE_OVERLAP
                   else (lam[i], right[:, i], left[:, i]))
    return out


def _free_modes(rheology: Rheology, base: BaseState, n_modes: int, resolution: int,
                slip_model: str, viscous_scale: float) -> np.ndarray:
    """Mode n continued from the uniform state's k = n pi / H root (module docstring of
    free_modes); complex omega [gamma_ref], shape [n_modes]."""
    target = _collocation(rheology, base, resolution, slip_model, viscous_scale)
    # The uniform state at phi_ref with the same P and walls, no slip: its shear rate
    # sqrt(P / f) makes it the uniform model's state in other time units, so its modes are
    # sin(n pi (z - z_b) / (z_t - z_b)).
    rate = math.sqrt(base.pressure / rheology.f(base.phi_reference))
    flat = BaseState(z=np.array([0.0, base.gap]), phi=np.full(2, base.phi_reference),
                     shear_rate=np.full(2, rate), gap=base.gap, pressure=base.pressure,
                     phi_reference=base.phi_reference, wall_bottom=base.wall_bottom,
                     wall_top=base.wall_top)
    start = _collocation(rheology, flat, resolution, slip_model, viscous_scale)
    out = np.full(n_modes, np.nan + 0j)
    for n, triple in enumerate(_uniform_modes(start, base.gap, n_modes)):
        if triple is None:
            continue
        lam, right, left = triple
        t, step = 0.0, CONTINUATION_FIRST_STEP
        while t < 1.0:
            t_next = min(1.0, t + step)
            a = (1 - t_next) * start.a + t_next * target.a
            b = (1 - t_next) * start.b + t_next * target.b
            trial = _rayleigh_quotient(a, b, lam, right, left)
            if abs(trial[0] - lam) <= CONTINUATION_MAX_CHANGE * abs(lam):
                (lam, right, left), t, step = trial, t_next, 1.5 * step
                continue
            step /= 2
            if step < CONTINUATION_MIN_STEP:
                raise ModelInputError([f"mode {n + 1}: its root moves by more than "
                                       f"{CONTINUATION_MAX_CHANGE:.0%} within a step of "
                                       f"{CONTINUATION_MIN_STEP:g} from the uniform state; "
                                       "allowed: a base state whose modes can be followed"])
        omega = -1j * lam
        if omega.real > 1e-9 * abs(omega):  # still oscillating
            out[n] = omega
    return out


def free_modes(rheology: Rheology, base: BaseState, n_modes: int = 4,
               resolution: int = DEFAULT_RESOLUTION, slip_model: str = "navier",
               viscous_scale: float = 1.0) -> np.ndarray:
    """Complex omega [gamma_ref] of the free modes n = 1..n_modes, shape [n_modes].

    Mode n is the eigenvalue (Re omega > 0; Im omega > 0 when damped) continued from the
    oscillating root k = n pi / (z_t - z_b) of the uniform state at phi_ref (same P and
    walls, no slip), along
    the straight line between the two discrete problems, by Rayleigh-quotient steps that
    move the root by at most 5 % each: an eigenvector's overlap with sin(n pi z / H) does not
    name it on a strongly varying state (its local wavenumber drifts across the gap). nan
    where the uniform root does not oscillate or the continued one stops oscillating
    (overdamped). For a uniform state between no-slip walls these are the sagittal roots
    dispersion.sagittal_omega(n pi / H).
    """
    require("n_modes", n_modes, "an integer >= 1",
            isinstance(n_modes, int | np.integer) and n_modes >= 1)
    return _free_modes(rheology, base, int(n_modes), resolution, slip_model, viscous_scale)


def reference_standing_wave_frequency(rheology: Rheology, base: BaseState,
                                      mode: int = 1) -> float:
    """n pi c_ref / H [gamma_ref], c_ref^2 = K(phi_ref) = P f'/f at the bulk phi."""
    loc = rheology.at(base.phi_reference)
    return _require_mode(mode) * math.pi * math.sqrt(base.pressure * loc.f_prime / loc.f) \
        / base.gap


def _phase_z(system, base, omega, mode):
    amp = _projection(system, base, mode, _forced_solution(system, base, omega, mode, "z"))[1]
    return float(response_from_complex_amplitude(amp, 1.0)[1])


def _zero_phase(system: _Collocation, base: BaseState, omega_ref: float, mode: int,
                search=(0.5, 2.0)) -> float:
    """The sign change of the phase of u_hat_z nearest to omega_ref within search * omega_ref
    (forced.phase_zero_crossing, as forced.zero_phase_frequency)."""
    return phase_zero_crossing(lambda w: _phase_z(system, base, w, mode), omega_ref, search,
                               f"phase_z of mode {mode}: no zero crossing within {search} x "
                               f"{omega_ref:.4g} gamma_ref")


def mode_prediction(rheology: Rheology, base: BaseState, n_modes: int = 4,
                    resolution: int = DEFAULT_RESOLUTION, slip_model: str = "navier",
                    viscous_scale: float = 1.0) -> dict[str, np.ndarray]:
    """MODE_PREDICTED for modes n = 1..n_modes on the base state, each shape [n_modes].

    Free modes: omega_mode = Re omega, omega0_mode = |omega| [gamma_ref], quality_mode =
    Re omega / (2 Im omega). Forced (force sin(n pi z / H) along z, response projected on the
    same mode), per_run.mode_prediction's convention: omega_phase_zero, where u_hat_z is in
    phase with the force, and the damped-oscillator fit (velocity line) of |chi_z|^2 on
    N_SPECTRUM uniform frequencies up to SPECTRUM_SPAN x omega_phase_zero: omega0_oscillator
    [gamma_ref], quality_oscillator. nan where a mode has no oscillating root, no phase zero
    within 0.5-2 x n pi c_ref / H, or no oscillator fit.
    """
    system = _collocation(rheology, base, resolution, slip_model, viscous_scale)
    modes = _free_modes(rheology, base, n_modes, resolution, slip_model, viscous_scale)
    out = {name: np.full(n_modes, np.nan) for name in MODE_PREDICTED}
    out["omega_mode"], out["omega0_mode"] = modes.real, np.abs(modes)
    out["quality_mode"] = modes.real / (2.0 * modes.imag)
    for n in range(1, n_modes + 1):
        try:
            zero = _zero_phase(system, base, reference_standing_wave_frequency(
                rheology, base, n), n)
        except ModelInputError:
            continue
        chi_z = [_projection(system, base, n, _forced_solution(system, base, w, n, "z"))[1]
                 for w in spectrum_frequencies(zero)]
        out["omega_phase_zero"][n - 1] = zero
        try:
            fit = fit_spectrum(zero, np.abs(chi_z) ** 2)
        except ValueError:  # AnalysisError: the fit did not converge
            continue
        out["omega0_oscillator"][n - 1], out["quality_oscillator"][n - 1] = (fit.omega0,
                                                                             fit.quality)
    return out


def _required(run: xr.Dataset, attrs, variables):
    missing = [f"run attribute {k}: missing; allowed: a run file (docs/run-file.md)"
               for k in attrs if k not in run.attrs]
    missing += [f"run variable {k}: missing; allowed: a run file (docs/run-file.md)"
                for k in variables if k not in run]
    if missing:
        raise ModelInputError(missing)


def base_state_from_run(run: xr.Dataset, rheology: Rheology,
                        wall_position: str = "line") -> BaseState:
    """The measured base state of a run file, in model units (gamma_ref = shear_rate_bulk).

    - Bins clear of the wall grains only (bin edges at least wall_grain_diameter / 2 from the
      wall lines): in the first bin the free-grain area fraction counts the wall grains'
      half-disks as void, so it measures the wall, not the packing. The state is held at the
      first kept bin's values between it and the wall.
    - wall_position: where u_z = 0. "line": the wall lines z = 0, H (the model's convention,
      docs/model.md, "Conventions"): the held first-bin state fills the layer down to the
      wall grains' centres. "surface": the wall grains' tops z = d_w / 2, H - d_w / 2, the
      layer below them rigid. The first grain layer, where the continuum picture is weakest,
      carries much of the wall layers' compliance: the two bracket it (docs/continuum.md).
    - phi(z) = phi_profile on those bins; gamma0(z) = d u_x_profile / dz by a Savitzky-Golay
      filter (SHEAR_RATE_WINDOW_BINS, SHEAR_RATE_POLYORDER), over shear_rate_bulk.
    - Wall slip: the walls move at -V/2 (z = 0) and +V/2 (z = H), V = shear_rate * H
      (docs/model.md, "Conventions"). The smoothed u_x is extrapolated to the walls z_b, z_t
      with the held shear rate; slip velocity u_s = u_x(z_b) + V/2 (bottom), V/2 - u_x(z_t)
      (top); slip length l = u_s / gamma0 at the wall (so l_surface = l_line + d_w / 2: the
      same straight line). A negative slip is refused.
    - P = f(phi_bulk) (in rho d^2 shear_rate_bulk^2): the rheology's pressure of the bulk,
      uniform across the gap, so that the bulk is the uniform model's state and the
      difference with it is the wall layers' (the measured wall P differs from f(phi_bulk)
      by the rheology fit's residual); phi_reference = phi_bulk.
    """
    _required(run, RUN_ATTRS, RUN_VARIABLES)
    require("wall_position", wall_position, f"one of {list(WALL_POSITIONS)}",
            wall_position in WALL_POSITIONS)
    gap = require_positive("run attribute gap_height", run.attrs["gap_height"])
    width = require_positive("run attribute profile_bin_width", run.attrs["profile_bin_width"])
    wall_radius = 0.5 * require_positive("run attribute wall_grain_diameter",
                                         run.attrs["wall_grain_diameter"])
    rate_bulk = require_positive("run attribute shear_rate_bulk", run.attrs["shear_rate_bulk"])
    wall_speed = 0.5 * require_positive("run attribute shear_rate",
                                        run.attrs["shear_rate"]) * gap
    phi_bulk = rheology.check_phi(run.attrs["phi_bulk"])
    z = np.asarray(run["z"].values, dtype=float)
    kept = (z - 0.5 * width >= wall_radius - 1e-9) & (z + 0.5 * width <= gap - wall_radius
                                                      + 1e-9)
    require("run profiles", int(kept.sum()), f">= {SHEAR_RATE_WINDOW_BINS} bins clear of the "
            "wall grains", int(kept.sum()) >= SHEAR_RATE_WINDOW_BINS)
    z = z[kept]
    phi = np.asarray(run["phi_profile"].values, dtype=float)[kept]
    u_x = np.asarray(run["u_x_profile"].values, dtype=float)[kept]
    smooth = dict(window_length=SHEAR_RATE_WINDOW_BINS, polyorder=SHEAR_RATE_POLYORDER,
                  delta=width, mode="interp")
    u_smooth = savgol_filter(u_x, deriv=0, **smooth)
    rate = savgol_filter(u_x, deriv=1, **smooth)
    z_b, z_t = (0.0, gap) if wall_position == "line" else (wall_radius, gap - wall_radius)
    slip_bottom = u_smooth[0] - (z[0] - z_b) * rate[0] + wall_speed
    slip_top = wall_speed - (u_smooth[-1] + (z_t - z[-1]) * rate[-1])
    for name, value in (("slip_bottom", slip_bottom), ("slip_top", slip_top)):
        # rounding of a profile that reaches the wall speed exactly is not a negative slip
        require(f"measured wall {name}", float(value), "a slip velocity >= 0 (the walls drive "
                "the flow)", value >= -1e-9 * wall_speed)
    return BaseState(z=z, phi=phi, shear_rate=rate / rate_bulk, gap=gap,
                     pressure=rheology.f(phi_bulk), phi_reference=phi_bulk,
                     slip_length_bottom=max(float(slip_bottom / rate[0]), 0.0),
                     slip_length_top=max(float(slip_top / rate[-1]), 0.0),
                     wall_bottom=z_b, wall_top=z_t)


def _run_resolution(run: xr.Dataset, base: BaseState, resolution: int | None) -> int:
    """The Chebyshev degree for a run: resolution, by default two per profile bin."""
    if resolution is None:
        return 2 * round(base.gap / float(run.attrs["profile_bin_width"]))
    return resolution


def _convergence_change(rheology: Rheology, base: BaseState, fine: np.ndarray,
                        resolution: int, slip_model: str) -> float:
    """The largest relative change of the free modes `fine` (complex omega at `resolution`)
    from degree 3 resolution / 4; ModelInputError at or above CONVERGENCE_TOLERANCE."""
    coarse = free_modes(rheology, base, fine.size, (3 * resolution) // 4, slip_model)
    both = np.isfinite(fine) & np.isfinite(coarse)
    change = float(np.max(np.abs(fine[both] - coarse[both]) / np.abs(fine[both]),
                          initial=0.0))
    if not change < CONVERGENCE_TOLERANCE:
        raise ModelInputError([f"resolution: {resolution!r} gives a relative change "
                               f"{change:.3g} of the free modes from degree "
                               f"{(3 * resolution) // 4}; allowed: a resolution converged "
                               f"below {CONVERGENCE_TOLERANCE:g}"])
    return change


def free_modes_of_run(run: xr.Dataset, rheology: Rheology, n_modes: int = 4,
                      slip_model: str = "navier", wall_position: str = "line",
                      resolution: int | None = None) -> tuple[np.ndarray, float]:
    """(omega, change): the free modes n = 1..n_modes of a run on its measured base state
    (base_state_from_run), complex omega / shear_rate_bulk, shape [n_modes] (nan where a
    mode does not oscillate), and the convergence change (predict_run_on_base_state's,
    refused at or above CONVERGENCE_TOLERANCE). The free modes only: no forced spectrum,
    the cheap part of predict_run_on_base_state (same arguments)."""
    require("n_modes", n_modes, "an integer >= 1",
            isinstance(n_modes, int | np.integer) and n_modes >= 1)
    base = base_state_from_run(run, rheology, wall_position)
    resolution = _run_resolution(run, base, resolution)
    omega = free_modes(rheology, base, int(n_modes), resolution, slip_model)
    return omega, _convergence_change(rheology, base, omega, resolution, slip_model)


def predict_run_on_base_state(run: xr.Dataset, rheology: Rheology, n_modes: int = 4,
                              slip_model: str = "navier", wall_position: str = "line",
                              resolution: int | None = None) -> xr.Dataset:
    """The model's modes n = 1..n_modes for one run, on its measured base state and uniform.

    run: a run file (docs/run-file.md) as an xarray Dataset; rheology: the fitted parameters
    with the g wanted (a scalar coordinate of the result, so that several g concatenate
    along it); slip_model: "navier" (the model's choice) or "effective_gap"; wall_position:
    "line" or "surface" (base_state_from_run);
    resolution: Chebyshev degree, by default two per profile bin (nodes at most 0.8 bin apart
    at the centre, so that the spline through the bins is resolved).

    Returns a Dataset with dims (mode,) holding MODE_PREDICTED on the measured base state
    (base_state_from_run) and the same on the uniform state at the run's phi_bulk between
    no-slip walls (`<name>_uniform`, the uniform solver's prediction: identical to
    forced.py / dispersion.py, tested; between the wall lines). Frequencies are omega /
    shear_rate_bulk [1]; to rad per code time, multiply by the `shear_rate_bulk` variable.
    Attributes: the base state's walls, slip lengths and pressure, resolution and
    `convergence_relative_change` (the largest relative change of the free modes from
    degree 3 resolution / 4 to resolution, refused at or above CONVERGENCE_TOLERANCE).
    """
    require("n_modes", n_modes, "an integer >= 1",
            isinstance(n_modes, int | np.integer) and n_modes >= 1)
    n_modes = int(n_modes)
    base = base_state_from_run(run, rheology, wall_position)
    resolution = _run_resolution(run, base, resolution)
    uniform = uniform_base_state(rheology, base.phi_reference, base.gap)
    measured = mode_prediction(rheology, base, n_modes, resolution, slip_model)
    fine = measured["omega_mode"] * (1 + 0.5j / measured["quality_mode"])
    change = _convergence_change(rheology, base, fine, resolution, slip_model)
    reference = mode_prediction(rheology, uniform, n_modes, resolution)
    long_names = {
        "omega_mode": "Re omega of the free mode / gamma_dot_bulk",
        "omega0_mode": "|omega| of the free mode / gamma_dot_bulk",
        "quality_mode": "Re omega / (2 Im omega) of the free mode",
        "omega_phase_zero": "forced mode: u_hat_z in phase with the force, omega / "
                            "gamma_dot_bulk",
        "omega0_oscillator": "damped-oscillator fit of the forced |chi_z|^2: omega_0 / "
                             "gamma_dot_bulk",
        "quality_oscillator": "damped-oscillator fit of the forced |chi_z|^2: Q"}
    variables = {}
    for name in MODE_PREDICTED:
        for suffix, values, state in (("", measured, "measured base state"),
                                      ("_uniform", reference, "uniform state at phi_bulk, "
                                                              "no slip")):
            variables[name + suffix] = ("mode", values[name], {
                "units": "1", "long_name": f"{long_names[name]} ({state})"})
    variables["shear_rate_bulk"] = ((), float(run.attrs["shear_rate_bulk"]), {
        "units": U.RATE, "long_name": "bulk shear rate: the frequencies' unit"})
    coords = {"mode": ("mode", np.arange(1, n_modes + 1), {
                  "units": "1", "long_name": "n of the mode sin(n pi z / H)"}),
              "g": ((), float(rheology.g), {"units": "1", "long_name": "bulk viscosity g"})}
    attrs = {
        **provenance_attrs(), "model": "granwaves.continuum.base_state."
                                       "predict_run_on_base_state",
        "slip_model": slip_model, "wall_position": wall_position,
        "wall_bottom": base.wall_bottom, "wall_top": base.wall_top, "gap": base.gap,
        "phi_bulk": base.phi_reference,
        "pressure": base.pressure, "slip_length_bottom": base.slip_length_bottom,
        "slip_length_top": base.slip_length_top, "resolution": int(resolution),
        "convergence_relative_change": change,
        "units_system": "rho = d = gamma_dot_bulk = 1",
        "rheology": json.dumps({k: float(v) for k, v in vars(rheology).items() if k != "g"}),
    }
    return xr.Dataset(variables, coords=coords, attrs=attrs)
