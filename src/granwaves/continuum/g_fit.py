"""The bulk viscosity g from what g controls: the dissipative part of the forced response.

The forcing sin(pi z / H) between no-slip walls drives one mode exactly (docs/continuum.md),
so chi_z = [M(pi/H, omega)^-1]_zz and 1/chi_z = M_zz - M_xz M_zx / M_xx, with g only in
M_zz, as the real constant 2 g f k^2. In the lock-in's convention chi = |chi| exp(i alpha)
(u_hat = |chi| F sin(omega t + alpha)), Re(1/chi) = cos(alpha) / |chi| is the dissipation
(the force in phase with the velocity, per unit velocity) and Im(1/chi) the reactance, which
vanishes at the phase-zero resonance and is set by the compressibility f', not by g:

    1/chi(omega; g) = 1/chi(omega; 0) + g D(omega)      (D = 2 f k^2, real: exact, tested).

A model resonance that sits away from the DEM's is what a fit of |chi| at the DEM's
frequencies turns into a wrong g (the amplitude on a misplaced flank looks like damping).
Here two nuisance parameters take the offset instead: a frequency scale s (the model's
frequency dependence read at omega / s) and a reactive scale B on the reactance,

    1/chi_fit(omega) = Re T(omega / s; g) + i B Im T(omega / s; g),      T = 1/chi_model,

so that a shifted frequency axis (s, with B = 1) leaves g to be set by the dissipative part,
exactly. A sound speed off by a factor lambda is absorbed by s = B = lambda in the reactance
phi (omega - k^2 f' / omega) -> B phi (omega / s - s k^2 f' / omega), but the dissipation's
own frequency dependence (the coupling to u_x, large at low frequency) is then read at
omega / lambda: on responses built that way (lambda 0.85-1.1, no noise) g comes out 0.07-0.14
too high (lambda < 1) or 0.07 too low (lambda 1.1): about one 95 % half-width at g = 2 and
the study's noise, several at g = 0 (where the interval is narrow).

Likelihood: the lock-in's own errors, uncorrelated, on ln|chi| (relative amplitude error) and
alpha: 2 N residuals for N tones, dof = 2 N - 3. Profile likelihood: chi^2_p(g) = min over
(s, B) of chi^2 (g >= 0); the interval at confidence p is where chi^2_p(g) - chi^2_min <=
c q_p^2, with c = chi^2_min/dof where that exceeds 1 and q_p the interval quantile of
analysis.weighted_fit.goodness_of_fit (normal, or Student-t with dof once inflated): the
Delta chi^2 = 1 (x chi^2/dof) rule at one sigma.

fit_g(..., rescale=False) fixes s = B = 1: the model as it is, g its only parameter
(2 N - 1 dof), whose chi^2/dof says whether a rescaling is needed at all.

Units: omega [gamma_dot], |chi| [1/(rho gamma_dot)], alpha [rad] (docs/continuum.md); a DEM
run's omega / gamma_dot_bulk and |chi| gamma_dot_bulk.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize, stats
from scipy.interpolate import CubicSpline

from granwaves.analysis.weighted_fit import GoodnessOfFit, goodness_of_fit
from granwaves.continuum.forced import resonance_curves
from granwaves.continuum.rheology_law import ModelInputError, Rheology, require

FREQUENCY_SCALE_BOUNDS = (0.5, 2.0)
REACTIVE_SCALE_BOUNDS = (0.2, 5.0)
G_MAX = 50.0
# Interval ends to this fraction of the curvature's standard error of g, chi^2 of the
# nuisance minimisation to this relative tolerance: far below what the intervals resolve.
END_TOLERANCE = 1e-3
CHI2_RTOL = 1e-7
# Log-spaced frequencies of the tabulated model: the cubic spline of 1/chi is then exact to
# ~1e-7, far below the data's percent-level errors (tested against the solver).
N_TABLE = 160
ONE_SIGMA = float(stats.chi2.cdf(1.0, 1))  # 0.6827
CONFIDENCE = 0.95


@dataclass(frozen=True)
class InverseResponse:
    """1/chi_z of the model at one base state, tabulated for the g fit.

    phi, gap [d]; omega [n_table] gamma_dot, log-spaced; at_g0 [n_table] complex: 1/chi_z at
    g = 0 [rho gamma_dot]; per_g [n_table] complex: d(1/chi_z)/dg (real, 2 f k^2);
    resolution: Chebyshev degree of the solver (converged, forced.resonance_curves).
    """

    phi: float
    gap: float
    omega: np.ndarray
    at_g0: np.ndarray
    per_g: np.ndarray
    resolution: int

    def __post_init__(self):
        log_omega = np.log(self.omega)
        object.__setattr__(self, "_at_g0", CubicSpline(log_omega, self.at_g0))
        object.__setattr__(self, "_per_g", CubicSpline(log_omega, self.per_g))

    def __call__(self, omega, g: float) -> np.ndarray:
        """1/chi_z at omega [n] (inside the table) for bulk viscosity g: [n] complex."""
        log_omega = np.log(np.asarray(omega, dtype=float))
        return self._at_g0(log_omega) + g * self._per_g(log_omega)

    def covers(self, omega_min: float, omega_max: float) -> bool:
        return self.omega[0] <= omega_min and omega_max <= self.omega[-1]


def inverse_response(rheology: Rheology, phi: float, gap: float, omega_range,
                     n_omega: int = N_TABLE, resolution: int = 16) -> InverseResponse:
    """Tabulate 1/chi_z over omega_range = (omega_min, omega_max) [gamma_dot].

    From forced.resonance_curves at g = 0 and g = 1 (it checks the solver's convergence; 16
    is converged to ~1e-10 for these constant-coefficient problems, and 4x cheaper than the
    default 32). 1/chi is linear in g, so the difference is its slope.
    """
    lo, hi = (float(v) for v in omega_range)
    require("omega_range", omega_range, "0 < omega_min < omega_max", 0 < lo < hi)
    omega = np.geomspace(lo, hi, n_omega)
    inverse = []
    for g in (0.0, 1.0):
        curves = resonance_curves(rheology.replace(g=g), phi, gap, omega,
                                  resolution=resolution)
        inverse.append(1.0 / (curves["amplitude_z"].values
                              * np.exp(1j * curves["phase_z"].values)))
    return InverseResponse(phi=float(phi), gap=float(gap), omega=omega, at_g0=inverse[0],
                           per_g=inverse[1] - inverse[0], resolution=int(resolution))


@dataclass(frozen=True)
class GFit:
    """A fit of g: the fields every g fit reports.

    g: best fit (>= 0); interval_one_sigma, interval_95: (low, high) at 68.27 % and 95 %
    (low = 0 where the bound g = 0 is inside; high = inf where the interval reaches its upper
    end); goodness: chi^2_min, dof and the inflation of the intervals; n_points: data points
    fitted (tones, or modes); message: flags.
    """

    g: float
    interval_one_sigma: tuple[float, float]
    interval_95: tuple[float, float]
    goodness: GoodnessOfFit
    n_points: int
    message: str


@dataclass(frozen=True)
class ProfileGFit(GFit):
    """g from the profile likelihood (GFit), with its nuisance parameters: frequency_scale s,
    reactive_scale B at the best fit (1 without rescaling). Flags: g at its bound, s or B at
    theirs, open intervals."""

    frequency_scale: float = 1.0
    reactive_scale: float = 1.0


def profile_interval(profile, g_best: float, chi2_min: float, goodness: GoodnessOfFit,
                     curvature_sd: float, confidence: float, g_max: float = G_MAX):
    """(low, high) of g where profile(g) - chi2_min <= c q^2 (module docstring): c =
    goodness.error_scale^2, q = goodness.quantile(confidence); low = 0 where the bound g = 0
    is inside, high = inf where the interval reaches g_max. profile: g -> chi^2 minimised
    over the other parameters; curvature_sd: the standard error of g from the curvature at
    the best fit (sets the first steps and the ends' tolerance)."""
    root = goodness.error_scale * goodness.quantile(confidence)
    tolerance = END_TOLERANCE * curvature_sd

    # sqrt(Delta chi^2) - sqrt(threshold) is nearly linear in |g - g_best| (the profile is
    # nearly a parabola): a first step to the parabola's edge brackets the root, and brentq
    # then needs few profile evaluations.
    def excess(g):
        return math.sqrt(max(profile(g) - chi2_min, 0.0)) - root

    edge = 1.05 * curvature_sd * root
    low = 0.0
    if g_best > 0 and excess(0.0) > 0:
        trial = max(0.0, g_best - edge)
        inner = g_best if trial == 0.0 or excess(trial) > 0 else trial
        outer = trial if inner == g_best else 0.0
        low = optimize.brentq(excess, outer, inner, xtol=tolerance)
    high, previous, step = math.inf, g_best, edge
    while previous < g_max:  # upwards in doubling steps until the profile crosses
        trial = min(g_max, previous + step)
        if excess(trial) > 0:
            high = optimize.brentq(excess, previous, trial, xtol=tolerance)
            break
        previous, step = trial, 2 * step
    return float(low), float(high)


def wrapped_phase(angle):
    """angle [rad] (a number or an array) in [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


def _check_data(omega, amplitude, amplitude_stderr, phase, phase_stderr):
    arrays = {"omega": omega, "amplitude": amplitude, "amplitude_stderr": amplitude_stderr,
              "phase": phase, "phase_stderr": phase_stderr}
    arrays = {k: np.asarray(v, dtype=float).ravel() for k, v in arrays.items()}
    n = arrays["omega"].size
    problems = [f"{k}: shape {v.shape}; allowed: the shape of omega, ({n},)"
                for k, v in arrays.items() if v.shape != (n,)]
    problems += [f"{k}: {v.tolist()}; allowed: finite values > 0" for k, v in arrays.items()
                 if k != "phase" and v.shape == (n,) and not np.all(np.isfinite(v) & (v > 0))]
    if not np.all(np.isfinite(arrays["phase"])):
        problems.append(f"phase: {arrays['phase'].tolist()}; allowed: finite values [rad]")
    if n < 3:
        problems.append(f"omega: {n} tones; allowed: >= 3 (3 parameters from 2 N residuals)")
    if problems:
        raise ModelInputError(problems)
    return arrays


def fit_g(response: InverseResponse, omega, amplitude, amplitude_stderr, phase, phase_stderr,
          frequency_scale_bounds=FREQUENCY_SCALE_BOUNDS, g_max: float = G_MAX,
          sigma_dof: float = math.inf, rescale: bool = True) -> ProfileGFit:
    """Profile-likelihood fit of g to a measured response (module docstring).

    response: the model at the data's base state (inverse_response); omega, amplitude |chi|,
    amplitude_stderr, phase alpha, phase_stderr: [n_points] in model units (omega in
    gamma_dot, |chi| in 1/(rho gamma_dot), alpha in rad). frequency_scale_bounds: the range
    of s; the table must cover omega / s over it. sigma_dof: dof of the data's errors (e.g.
    lock-in blocks - 1), see goodness_of_fit. rescale: False fixes s = B = 1 (the model as it
    is, g its only parameter: dof = 2 N - 1).
    """
    if not rescale:
        return _fit_g_unscaled(response, omega, amplitude, amplitude_stderr, phase,
                               phase_stderr, g_max, sigma_dof)
    d = _check_data(omega, amplitude, amplitude_stderr, phase, phase_stderr)
    s_lo, s_hi = (float(v) for v in frequency_scale_bounds)
    require("frequency_scale_bounds", frequency_scale_bounds, "0 < low < 1 < high",
            0 < s_lo < 1 < s_hi)
    require("g_max", g_max, "> 0", g_max > 0)
    w = d["omega"]
    require("response", f"table {response.omega[0]:.4g}-{response.omega[-1]:.4g} gamma_dot",
            f"a table covering omega / s = {w.min() / s_hi:.4g}-{w.max() / s_lo:.4g}",
            response.covers(w.min() / s_hi, w.max() / s_lo))
    log_amp = np.log(d["amplitude"])
    rel_err = d["amplitude_stderr"] / d["amplitude"]

    def residuals(g, log_s, reactive):
        inverse = response(w / math.exp(log_s), g)
        chi = 1.0 / (inverse.real + 1j * reactive * inverse.imag)
        return np.concatenate([(np.log(np.abs(chi)) - log_amp) / rel_err,
                               wrapped_phase(np.angle(chi) - d["phase"]) / d["phase_stderr"]])

    nuisance_lo = [math.log(s_lo), REACTIVE_SCALE_BOUNDS[0]]
    nuisance_hi = [math.log(s_hi), REACTIVE_SCALE_BOUNDS[1]]

    # Start: s on a grid (one mode, one resonance: chi^2 in s has one deep minimum near the
    # right s), g from the measured dissipation cos(alpha)/|chi| against the model's at g = 0.
    dissipation = np.cos(d["phase"]) / d["amplitude"]
    start_s = np.geomspace(s_lo, s_hi, 41)

    def start_g(s):
        t = response(w / s, 0.0)
        per_g = (response(w / s, 1.0) - t).real
        return float(np.clip(np.median((dissipation - t.real) / per_g), 0.0, g_max))

    def start_chi2(s):
        return float(np.sum(residuals(start_g(s), math.log(s), 1.0) ** 2))

    s0 = min(start_s, key=start_chi2)
    best = optimize.least_squares(lambda p: residuals(*p), [start_g(s0), math.log(s0), 1.0],
                                  bounds=([0.0, *nuisance_lo], [g_max, *nuisance_hi]))
    g_best, log_s_best, b_best = best.x
    chi2_min = float(np.sum(best.fun**2))
    nuisance = [np.array([log_s_best, b_best])]  # the last profile's, a warm start

    def profile(g):
        # unbounded Levenberg-Marquardt (MINPACK, several times faster than the bounded
        # solver) from a start inside the bounds; bounded where it leaves them
        sol = optimize.least_squares(lambda p: residuals(g, *p), nuisance[0], method="lm",
                                     ftol=CHI2_RTOL)
        if np.any(sol.x < nuisance_lo) or np.any(sol.x > nuisance_hi):
            sol = optimize.least_squares(lambda p: residuals(g, *p), nuisance[0],
                                         bounds=(nuisance_lo, nuisance_hi))
        nuisance[0] = sol.x
        return float(np.sum(sol.fun**2))

    goodness = goodness_of_fit(chi2_min, 2 * w.size - 3, sigma_dof)
    jtj = best.jac.T @ best.jac
    curvature_sd = math.sqrt(max(np.linalg.pinv(jtj)[0, 0], 1e-12))

    def interval(confidence):
        return profile_interval(profile, g_best, chi2_min, goodness, curvature_sd,
                                confidence, g_max)

    flags = [goodness.message]
    if g_best <= 1e-9:
        flags.append("g at its bound 0")
    s_best = math.exp(log_s_best)
    if not s_lo * 1.001 < s_best < s_hi / 1.001:
        flags.append(f"frequency scale {s_best:.3g} at its bound {frequency_scale_bounds}")
    if not REACTIVE_SCALE_BOUNDS[0] * 1.001 < b_best < REACTIVE_SCALE_BOUNDS[1] / 1.001:
        flags.append(f"reactive scale {b_best:.3g} at its bound {REACTIVE_SCALE_BOUNDS}")
    one_sigma, wide = interval(ONE_SIGMA), interval(CONFIDENCE)
    if math.isinf(wide[1]):
        flags.append(f"the 95 % interval reaches g_max = {g_max:g}: no upper limit")
    return ProfileGFit(g=float(g_best), interval_one_sigma=one_sigma, interval_95=wide,
                       frequency_scale=s_best, reactive_scale=float(b_best),
                       goodness=goodness, n_points=int(w.size), message="; ".join(flags))


def _fit_g_unscaled(response: InverseResponse, omega, amplitude, amplitude_stderr, phase,
                    phase_stderr, g_max: float, sigma_dof: float) -> ProfileGFit:
    """fit_g with s = B = 1: chi^2(g) of the model as it is, 2 N - 1 dof."""
    d = _check_data(omega, amplitude, amplitude_stderr, phase, phase_stderr)
    require("g_max", g_max, "> 0", g_max > 0)
    w = d["omega"]
    require("response", f"table {response.omega[0]:.4g}-{response.omega[-1]:.4g} gamma_dot",
            f"a table covering omega = {w.min():.4g}-{w.max():.4g}",
            response.covers(w.min(), w.max()))
    log_amp = np.log(d["amplitude"])
    rel_err = d["amplitude_stderr"] / d["amplitude"]

    def residuals(p):
        chi = 1.0 / response(w, p[0])
        return np.concatenate([(np.log(np.abs(chi)) - log_amp) / rel_err,
                               wrapped_phase(np.angle(chi) - d["phase"]) / d["phase_stderr"]])

    def chi2(g):
        return float(np.sum(residuals([g]) ** 2))

    grid = np.concatenate([[0.0], np.geomspace(1e-2, g_max, 60)])
    g0 = float(min(grid, key=chi2))
    best = optimize.least_squares(residuals, [g0], bounds=([0.0], [g_max]))
    g_best, chi2_min = float(best.x[0]), float(np.sum(best.fun**2))
    goodness = goodness_of_fit(chi2_min, 2 * w.size - 1, sigma_dof)
    jtj = float(best.jac[:, 0] @ best.jac[:, 0])
    curvature_sd = math.sqrt(1.0 / max(jtj, 1e-12))
    one_sigma, wide = (profile_interval(chi2, g_best, chi2_min, goodness, curvature_sd, c,
                                        g_max) for c in (ONE_SIGMA, CONFIDENCE))
    flags = [goodness.message, "no rescaling (s = B = 1)"]
    if g_best <= 1e-9:
        flags.append("g at its bound 0")
    if math.isinf(wide[1]):
        flags.append(f"the 95 % interval reaches g_max = {g_max:g}: no upper limit")
    return ProfileGFit(g=g_best, interval_one_sigma=one_sigma, interval_95=wide,
                       frequency_scale=1.0, reactive_scale=1.0, goodness=goodness,
                       n_points=int(w.size), message="; ".join(flags))


def fit_g_at_state(rheology: Rheology, phi: float, gap: float, omega, amplitude,
                   amplitude_stderr, phase, phase_stderr,
                   frequency_scale_bounds=FREQUENCY_SCALE_BOUNDS, **kwargs) -> ProfileGFit:
    """fit_g with the model tabulated at (rheology, phi, gap) over the data's omega / s."""
    w = np.asarray(omega, dtype=float)
    s_lo, s_hi = frequency_scale_bounds if kwargs.get("rescale", True) else (1.0, 1.0)
    table = inverse_response(rheology, phi, gap, (0.99 * w.min() / s_hi,
                                                  1.01 * w.max() / s_lo))
    return fit_g(table, omega, amplitude, amplitude_stderr, phase, phase_stderr,
                 frequency_scale_bounds, **kwargs)
