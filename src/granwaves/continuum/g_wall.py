"""g in the wall cell from the model on the measured base state (docs/continuum.md, "g in the
wall cell").

The uniform model with a frequency scale s and a reactive scale B (g_fit.py) lets two
nuisance parameters absorb the wall layers' offset of the resonance. Here the resonance is
the base-state model's (base_state.py: phi0(z), gamma0(z), wall slip), so g is the only
parameter:

* likelihood: g_fit's (ln|chi| and the phase with the lock-in's errors, uncorrelated), each
  forced run on its own base state; 2 N - 1 dof;
* the absolute amplitude scale is **fixed** (A = 1): the base-state model gives the absolute
  response in the DEM's own normalisation (the force per grain as the force density
  phi0/phi_bulk F, the mass-weighted projection), so fixing it adds no assumption, while a
  free A leaves g to the phase and the line's shape alone, which is where the uniform fit
  lost it. The fit with A free is returned beside it (fit_with_free_amplitude) as a check;
* systematics: the choices the base state cannot measure, each refitted: where u_z = 0 (the
  wall lines or the wall grains' tops), the slip model (Navier or effective gap), the phi the
  model is evaluated at (each run's bulk phi -/+ an error), and, for a base state rebuilt
  from a template (layered_state), the template's layer width. The systematic parts are the
  largest deviations of g below and above the nominal choice's, added linearly to the ends of
  the statistical 95 % interval (low - below, high + above).

The model is exact in g: per forced tone, u_hat_z(g) = sum_j residues_j / (1 - g r_j) from one
eigendecomposition (base_state.projections_in_g), so the fit scans and profiles g freely.

Units: the base state's (base_state.py): omega over the bulk shear rate, |chi| in
1/(rho gamma_dot_bulk), z and lengths in d.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from granwaves.analysis.weighted_fit import goodness_of_fit
from granwaves.continuum import base_state as bs
from granwaves.continuum.g_fit import CONFIDENCE, G_MAX, ONE_SIGMA, GFit, profile_interval
from granwaves.continuum.rheology_law import ModelInputError, Rheology, require
from granwaves.response import response_from_complex_amplitude

#: g grid the fit scans first [1]: dense over the range the study's g lie in.
G_GRID = np.concatenate([np.linspace(0.0, 4.0, 33), np.geomspace(4.25, G_MAX, 24)])
RESOLUTION = 64
AMPLITUDE_SCALES = ("fixed", "free")
# The layered template (layered_state): layer width, shear-rate rise per unit phi drop (the
# default where only |omega| is calibrated; calibrate_template fits it to Q) and slip length,
# as measured at phi_bulk 0.78, H = 40 d (docs/continuum.md, "The model on the measured base
# state": phi 0.78 -> 0.73 over the first ~8 d, shear rate up to 1.4 gamma_dot_bulk, slip
# lengths 0.9-1.05 d); the widths bracket the template's systematic.
TEMPLATE_DECAY_LENGTH = 3.0
TEMPLATE_DECAY_LENGTHS_SYSTEMATIC = (2.0, 5.0)
TEMPLATE_RATE_PER_PHI = 8.0
TEMPLATE_SLIP_LENGTH = 1.0
TEMPLATE_WALL_RADIUS = 0.5
TEMPLATE_SAMPLES = 161
RATE_PER_PHI_MAX = 200.0
# The calibration's degree: mode 1 of the smooth template is converged to 1e-5 at 48 (64 and
# 96 agree to 3e-5), far below the targets' own errors.
CALIBRATION_RESOLUTION = 48


@dataclass(frozen=True)
class Choice:
    """The base-state choices of one fit: wall_position ("line", "surface"), slip_model
    ("navier", "effective_gap"), phi_shift (added to every run's phi), decay_length (the
    template's layer width [d]; None for a measured profile)."""

    wall_position: str = "line"
    slip_model: str = "navier"
    phi_shift: float = 0.0
    decay_length: float | None = None

    @property
    def key(self) -> str:
        """What differs from the nominal choice: "nominal", or e.g. "walls_surface",
        "slip_effective_gap", "phi_minus", "phi_plus", "layer_2d" joined by "+"."""
        parts = []
        if self.wall_position != "line":
            parts.append(f"walls_{self.wall_position}")
        if self.slip_model != "navier":
            parts.append(f"slip_{self.slip_model}")
        if self.phi_shift:
            parts.append("phi_minus" if self.phi_shift < 0 else "phi_plus")
        if self.decay_length not in (None, TEMPLATE_DECAY_LENGTH):
            parts.append(f"layer_{self.decay_length:g}d")
        return "+".join(parts) or "nominal"


def layered_state(rheology: Rheology, phi_bulk: float, gap: float, depth: float,
                  decay_length: float = TEMPLATE_DECAY_LENGTH,
                  wall_position: str = "line",
                  rate_per_phi: float = TEMPLATE_RATE_PER_PHI,
                  slip_length: float = TEMPLATE_SLIP_LENGTH,
                  wall_radius: float = TEMPLATE_WALL_RADIUS) -> bs.BaseState:
    """A wall-layered base state: phi0 = phi_bulk - depth w(z), gamma0 = 1 + rate_per_phi
    depth w(z), w = exp(-z / decay_length) + exp(-(H - z) / decay_length) (z from the bottom
    wall line), P = f(phi_bulk), Navier slip slip_length at the wall lines (slip_length +
    wall_radius from the wall surfaces: the same straight profile, base_state_from_run).
    wall_position: "line" (u_z = 0 at z = 0, H) or "surface" (at wall_radius, H - wall_radius).
    depth [1] >= 0, decay_length [d] > 0. The shape of a measured state (docs/continuum.md)
    where the run's profile is not at hand."""
    phi_bulk = rheology.check_phi(phi_bulk)
    require("depth", depth, f"0 <= depth < phi_bulk = {phi_bulk:.4g}",
            math.isfinite(depth) and 0 <= depth < phi_bulk)
    require("decay_length", decay_length, "> 0 [d]", decay_length > 0)
    require("wall_position", wall_position, f"one of {list(bs.WALL_POSITIONS)}",
            wall_position in bs.WALL_POSITIONS)
    z = np.linspace(0.0, gap, TEMPLATE_SAMPLES)
    w = np.exp(-z / decay_length) + np.exp(-(gap - z) / decay_length)
    inset = 0.0 if wall_position == "line" else wall_radius
    return bs.BaseState(z=z, phi=phi_bulk - depth * w, shear_rate=1.0 + rate_per_phi * depth * w,
                        gap=gap, pressure=rheology.f(phi_bulk), phi_reference=phi_bulk,
                        slip_length_bottom=slip_length + inset,
                        slip_length_top=slip_length + inset, wall_bottom=inset,
                        wall_top=gap - inset)


def mode1(rheology: Rheology, base: bs.BaseState, slip_model: str = "navier",
          resolution: int = RESOLUTION) -> tuple[float, float]:
    """(|omega|, Q = Re omega / (2 Im omega)) of the free mode 1 on base [gamma_ref]
    (base_state.free_modes); NaN if it does not oscillate."""
    omega = complex(bs.free_modes(rheology, base, 1, resolution, slip_model)[0])
    return abs(omega), omega.real / (2.0 * omega.imag)


def mode1_omega0(rheology: Rheology, base: bs.BaseState, slip_model: str = "navier",
                 resolution: int = RESOLUTION) -> float:
    """|omega| of the free mode 1 on base [gamma_ref], NaN if it does not oscillate."""
    return mode1(rheology, base, slip_model, resolution)[0]


def calibrate_depth(rheology: Rheology, phi_bulk: float, gap: float, omega0_target: float,
                    decay_length: float = TEMPLATE_DECAY_LENGTH,
                    rate_per_phi: float = TEMPLATE_RATE_PER_PHI,
                    resolution: int = CALIBRATION_RESOLUTION) -> float:
    """The depth of layered_state (walls at the lines, Navier slip) whose free mode 1 has
    |omega| = omega0_target [gamma_bulk] at the rheology's g. Refused where the target lies
    above the flat state's mode (no layer lowers it) or below what a layer with phi0 > 0.3
    gives."""
    require("omega0_target", omega0_target, "a finite number > 0 [gamma_bulk]",
            math.isfinite(omega0_target) and omega0_target > 0)

    def excess(depth):
        return mode1_omega0(rheology, layered_state(rheology, phi_bulk, gap, depth,
                                                    decay_length, rate_per_phi=rate_per_phi),
                            "navier", resolution) - omega0_target

    flat = excess(0.0)
    require("omega0_target", omega0_target, f"below the flat state's mode 1 "
            f"({flat + omega0_target:.4g} gamma_bulk with the template's slip)", flat > 0)
    high = min(0.05, 0.5 * (phi_bulk - 0.3))
    while excess(high) > 0:
        require("omega0_target", omega0_target, "reachable with a layer depth < "
                f"{phi_bulk - 0.3:.3g}", 2 * high < phi_bulk - 0.3)
        high *= 2
    return float(optimize.brentq(excess, 0.0, high, xtol=1e-6))


@dataclass(frozen=True)
class Template:
    """A calibrated layered_state: depth [1], rate_per_phi [1], decay_length [d]; omega0,
    quality: its mode 1 at the calibration g (gamma_bulk); mismatch: the largest relative
    miss of the targets (omega0 and, where given, Q)."""

    depth: float
    rate_per_phi: float
    decay_length: float
    omega0: float
    quality: float
    mismatch: float


def calibrate_template(rheology: Rheology, phi_bulk: float, gap: float, omega0_target: float,
                       quality_target: float | None = None,
                       decay_length: float = TEMPLATE_DECAY_LENGTH,
                       resolution: int = CALIBRATION_RESOLUTION) -> Template:
    """The layered template whose free mode 1 (walls at the lines, Navier slip, the
    rheology's g) is the measured base state's: |omega| = omega0_target and, where
    quality_target is given, Q = quality_target (depth and rate_per_phi both fitted: the
    layers' compliance sets the frequency, their shear rate, through eta = P / gamma0, the
    damping); else depth alone at TEMPLATE_RATE_PER_PHI. The targets: dispersion.nc's
    base_state_omega0 and base_state_quality of the reference condition."""
    depth = calibrate_depth(rheology, phi_bulk, gap, omega0_target, decay_length,
                            resolution=resolution)
    rate = TEMPLATE_RATE_PER_PHI
    if quality_target is not None:
        require("quality_target", quality_target, "a finite number > 0",
                math.isfinite(quality_target) and quality_target > 0)

        def misses(p):
            state = layered_state(rheology, phi_bulk, gap, p[0], decay_length,
                                  rate_per_phi=p[1])
            w, q = mode1(rheology, state, "navier", resolution)
            return [w / omega0_target - 1.0, q / quality_target - 1.0]

        fit = optimize.least_squares(misses, [depth, rate], bounds=([0.0, 0.0], [
            phi_bulk - 0.3, RATE_PER_PHI_MAX]), x_scale=[0.01, 1.0], xtol=1e-10,
                                     ftol=1e-12, gtol=1e-12)
        depth, rate = (float(v) for v in fit.x)
    state = layered_state(rheology, phi_bulk, gap, depth, decay_length, rate_per_phi=rate)
    omega0, quality = mode1(rheology, state, "navier", RESOLUTION)
    mismatch = abs(omega0 / omega0_target - 1.0)
    if quality_target is not None:
        mismatch = max(mismatch, abs(quality / quality_target - 1.0))
    return Template(depth=depth, rate_per_phi=rate, decay_length=float(decay_length),
                    omega0=omega0, quality=quality, mismatch=float(mismatch))


@dataclass(frozen=True)
class WallCellModel:
    """chi_z of the base-state model at the data's tones as an exact function of g
    (base_state.projections_in_g).

    omega [n] gamma_bulk (the tones of all runs, concatenated); residues, rates [n, m]
    complex: u_hat_z(g) = sum_j residues / (1 - g rates); choice: the base-state choices
    used; g_grid [n_g]: where the fit scans g first.
    """

    omega: np.ndarray
    residues: np.ndarray
    rates: np.ndarray
    choice: Choice
    g_grid: tuple = tuple(G_GRID)

    def __call__(self, g: float) -> np.ndarray:
        """chi_z = |chi| exp(i alpha) in the lock-in's convention (u_hat = |chi| F
        sin(omega t + alpha)) at every tone for bulk viscosity g: [n] complex."""
        u = np.sum(self.residues / (1.0 - g * self.rates), axis=1)
        amplitude, phase = response_from_complex_amplitude(u, 1.0)
        return amplitude * np.exp(1j * phase)


def wall_cell_model(rheology: Rheology, bases, omega, choice: Choice,
                    resolution: int = RESOLUTION) -> WallCellModel:
    """The model for runs on base states `bases` (one BaseState per run) with tones `omega`
    (one array [gamma_bulk] per run), under `choice`'s slip model (its wall position and phi
    are the bases' own)."""
    require("bases, omega", (len(bases), len(omega)), "one base state per run's tones",
            len(bases) == len(omega) and len(bases) > 0)
    parts = [bs.projections_in_g(rheology, base, w, 1, "z", resolution, choice.slip_model)
             for base, w in zip(bases, omega, strict=True)]
    return WallCellModel(omega=np.concatenate([np.asarray(w, float).ravel() for w in omega]),
                         residues=np.concatenate([r[1] for r, _ in parts]),
                         rates=np.concatenate([q for _, q in parts]), choice=choice)


@dataclass(frozen=True)
class WallGFit(GFit):
    """g on the base-state model, statistical part (g_fit.GFit; dof = 2 N - 1, one less with
    A free), with amplitude: "fixed" or "free" and amplitude_scale: A (1 when fixed)."""

    amplitude: str = "fixed"
    amplitude_scale: float = 1.0


def fit_g_wall(model: WallCellModel, amplitude, amplitude_stderr, phase, phase_stderr,
               amplitude_scale: str = "fixed", sigma_dof: float = math.inf) -> WallGFit:
    """g from the tones' |chi_z| [1/(rho gamma_bulk)] and phase [rad] with their standard
    errors (each [n], the order of model.omega), on `model`. amplitude_scale: "fixed" (A = 1,
    the module's choice) or "free" (ln A profiled: the weighted mean of the ln-amplitude
    residuals). sigma_dof: dof of the lock-in errors (blocks - 1)."""
    require("amplitude_scale", amplitude_scale, f"one of {list(AMPLITUDE_SCALES)}",
            amplitude_scale in AMPLITUDE_SCALES)
    arrays = [np.asarray(v, dtype=float).ravel() for v in (amplitude, amplitude_stderr, phase,
                                                           phase_stderr)]
    n = model.omega.size
    bad = [name for name, v in zip(("amplitude", "amplitude_stderr", "phase", "phase_stderr"),
                                   arrays, strict=True)
           if v.shape != (n,) or not np.all(np.isfinite(v))
           or (name != "phase" and not np.all(v > 0))]
    if bad:
        raise ModelInputError([f"{name}: shape or values; allowed: {n} finite values "
                               "(> 0 but the phase)" for name in bad])
    amp, amp_err, ph, ph_err = arrays
    log_amp, rel_err = np.log(amp), amp_err / amp
    free = amplitude_scale == "free"
    weights = 1.0 / rel_err**2

    def parts(g):
        chi = model(g)
        r_amp = (np.log(np.abs(chi)) - log_amp) / rel_err
        shift = -np.sum(weights * (np.log(np.abs(chi)) - log_amp)) / weights.sum() if free \
            else 0.0
        r_amp = r_amp + shift / rel_err
        r_phase = (np.angle(chi * np.exp(-1j * ph))) / ph_err
        return float(np.sum(r_amp**2) + np.sum(r_phase**2)), math.exp(shift)

    def chi2(g):
        return parts(g)[0]

    grid = np.asarray(model.g_grid)
    values = np.array([chi2(g) for g in grid])
    i = int(np.argmin(values))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    best = optimize.minimize_scalar(chi2, bounds=(lo, hi), method="bounded",
                                    options={"xatol": 1e-7})
    g_best = float(best.x) if best.fun <= values[i] else float(grid[i])
    chi2_min, scale_best = parts(g_best)
    goodness = goodness_of_fit(chi2_min, int(2 * n - 1 - free), sigma_dof)
    h = 1e-3 * max(1.0, g_best)
    left = max(g_best - h, 0.0)
    right = min(left + 2 * h, float(grid[-1]))
    centre = 0.5 * (left + right)
    second = (chi2(right) - 2 * chi2(centre) + chi2(left)) / (0.5 * (right - left)) ** 2
    curvature_sd = math.sqrt(2.0 / second) if second > 0 else 1.0
    one_sigma, wide = (profile_interval(chi2, g_best, chi2_min, goodness, curvature_sd, c,
                                        float(grid[-1])) for c in (ONE_SIGMA, CONFIDENCE))
    flags = [goodness.message]
    if g_best <= 1e-9:
        flags.append("g at its bound 0")
    if math.isinf(wide[1]):
        flags.append(f"the 95 % interval reaches g = {grid[-1]:g}: no upper limit")
    return WallGFit(g=g_best, interval_one_sigma=one_sigma, interval_95=wide,
                    amplitude_scale=scale_best, amplitude=amplitude_scale, goodness=goodness,
                    n_points=n, message="; ".join(flags))


@dataclass(frozen=True)
class RunSeries:
    """The forced runs of one condition: per run its bulk phi, its tones omega [gamma_bulk],
    |chi_z| [1/(rho gamma_bulk)], phase [rad] and their standard errors (lists of arrays, one
    per run); sigma_dof: dof of the lock-in errors."""

    phi_bulk: tuple
    omega: tuple
    amplitude: tuple
    amplitude_stderr: tuple
    phase: tuple
    phase_stderr: tuple
    sigma_dof: float = math.inf

    def data(self):
        return tuple(np.concatenate([np.asarray(a, float) for a in arr]) for arr in
                     (self.amplitude, self.amplitude_stderr, self.phase, self.phase_stderr))


@dataclass(frozen=True)
class WallCellG:
    """g of one condition in the wall cell, with its parts.

    nominal: the fit at the nominal choice (WallGFit, A fixed); free_amplitude: the same with A
    free (a check, not in the interval); by_choice: {Choice.key: g} of every alternative;
    systematic_low, systematic_high: the largest deviation of those below and above nominal.g
    (>= 0); interval_95: the statistical 95 % interval widened by them (low clipped at 0);
    choices: the choices fitted, the nominal one first.
    """

    nominal: WallGFit
    free_amplitude: WallGFit
    by_choice: dict
    systematic_low: float
    systematic_high: float
    interval_95: tuple[float, float]
    choices: tuple


def systematic_choices(phi_error: float, template: bool) -> tuple[Choice, ...]:
    """The nominal choice first (walls at the lines, Navier slip, the runs' own phi, the
    template's nominal width), then one change at a time."""
    width = TEMPLATE_DECAY_LENGTH if template else None
    out = [Choice(decay_length=width), Choice("surface", decay_length=width),
           Choice(slip_model="effective_gap", decay_length=width)]
    if phi_error > 0:
        out += [Choice(phi_shift=-phi_error, decay_length=width),
                Choice(phi_shift=phi_error, decay_length=width)]
    if template:
        out += [Choice(decay_length=w) for w in TEMPLATE_DECAY_LENGTHS_SYSTEMATIC]
    return tuple(out)


def fit_g_wall_cell(rheology: Rheology, series: RunSeries, base_of, choices,
                    resolution: int = RESOLUTION) -> WallCellG:
    """g of one condition with its systematics.

    base_of(phi, choice) -> BaseState: a run's base state at its bulk phi (shifted by the
    choice's phi_shift) under `choice` (e.g. layered_state at a calibrated depth, or
    base_state_from_run); choices: systematic_choices(...), the nominal one first.
    """
    data = series.data()
    fits = {}
    for choice in choices:
        bases = [base_of(phi + choice.phi_shift, choice) for phi in series.phi_bulk]
        model = wall_cell_model(rheology, bases, series.omega, choice, resolution=resolution)
        fits[choice] = model
    nominal_model = fits[choices[0]]
    nominal = fit_g_wall(nominal_model, *data, sigma_dof=series.sigma_dof)
    free = fit_g_wall(nominal_model, *data, "free", sigma_dof=series.sigma_dof)
    by_choice = {c.key: fit_g_wall(m, *data, sigma_dof=series.sigma_dof).g
                 for c, m in fits.items() if c != choices[0]}
    deviations = np.array([g - nominal.g for g in by_choice.values()] or [0.0])
    low_sys = float(max(0.0, -deviations.min()))
    high_sys = float(max(0.0, deviations.max()))
    low, high = nominal.interval_95
    return WallCellG(nominal=nominal, free_amplitude=free, by_choice=by_choice,
                     systematic_low=low_sys, systematic_high=high_sys,
                     interval_95=(max(0.0, low - low_sys), high + high_sys),
                     choices=tuple(choices))
