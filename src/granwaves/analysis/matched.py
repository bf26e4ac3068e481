"""Comparisons at a matched state: two conditions compared at one bulk phi, each run
corrected to it by the local slope of the quantity against the runs' own phi_bulk.

A quantity y (omega_0, Q, a resonance, a peak amplitude) moves steeply with the bulk
area fraction near jamming (omega_0 by ~4 % per 0.001 at phi 0.78), and two conditions'
runs land at bulk phi that differ by 0.001-0.003. Compared as measured, such offsets pass
for effects of the parameter varied. Here, in log space (the quantities are positive and
their changes relative):

- **Local slope** (`log_slope`): ordinary least squares of ln y on x over individual runs
  (x = phi_bulk for d ln y / d phi, or ln(phi_c - phi) for a local exponent), each run one
  point with equal weight (the runs' own errors are too noisy to weigh by, and the scatter
  between packings is part of what the line must carry); the slope's error from the
  residual scatter, Student-t with n - 2 dof.
- **Matched value** (`matched_value`): each run's ln y_i - s (x_i - x*) pooled over the
  condition's replicas by analysis.pooling.pool_replicas (equal records: the replica mean),
  with the within-run relative errors; the slope's error is common to the runs and added
  where two conditions are differenced.
- **Matched ratio** (`matched_ratio`): D = matched(ln y_a) - matched(ln y_b) at x*; its
  correction against the ratio as measured, -s (mean x_a - mean x_b), with the error
  |mean x_a - mean x_b| se(s); var D = se_a^2 + se_b^2 + (correction error)^2; a Welch-
  Satterthwaite dof over the three terms; a two-sided Student-t p-value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

from granwaves.analysis.pooling import PooledEstimate, pool_replicas
from granwaves.analysis.series import AnalysisError, check_finite


@dataclass(frozen=True)
class LogSlope:
    """d ln y / d x from individual runs: slope, stderr (from the residual scatter),
    dof = n - 2 (Student-t), n_points, the x range [x_low, x_high] it spans, and the
    residual standard deviation (of ln y about the line)."""

    slope: float
    stderr: float
    dof: float
    n_points: int
    x_low: float
    x_high: float
    residual_sd: float

    def p_value(self, target: float = 0.0) -> float:
        """Two-sided Student-t p of the slope against `target`."""
        return t_p_value((self.slope - target) / self.stderr, self.dof)


@dataclass(frozen=True)
class Runs:
    """One condition's runs: x [R] (e.g. phi_bulk), y [R] (> 0), y's within-run standard
    errors [R] (> 0, units of y) and their dof [R] (None: exact)."""

    x: np.ndarray
    y: np.ndarray
    stderr: np.ndarray
    dof: np.ndarray | None = None

    def __post_init__(self):
        x, y, s = (check_finite(n, v).ravel() for n, v in
                   (("x", self.x), ("y", self.y), ("stderr", self.stderr)))
        if not (x.size == y.size == s.size) or x.size == 0:
            raise AnalysisError(f"x, y, stderr: sizes {x.size}, {y.size}, {s.size}; allowed: "
                                "equal, one entry per run (>= 1)")
        if np.any(y <= 0) or np.any(s <= 0):
            raise AnalysisError(f"y, stderr: {y.tolist()}, {s.tolist()}; allowed: > 0 (the "
                                "comparison is of logarithms)")
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "y", y)
        object.__setattr__(self, "stderr", s)


@dataclass(frozen=True)
class MatchedRatio:
    """y_a / y_b at x = x_at: ratio (matched), raw_ratio (as measured, no correction),
    log_stderr (standard error of ln ratio: the ratio's relative error), correction
    (ln ratio matched - ln ratio measured) and its error (the slope's), dx (mean x_a -
    mean x_b), dof (Welch-Satterthwaite), t = ln ratio / log_stderr, p_value (two-sided
    Student-t); the two pooled sides (ln y at x_at) a and b."""

    ratio: float
    raw_ratio: float
    log_stderr: float
    correction: float
    correction_stderr: float
    dx: float
    dof: float
    t: float
    p_value: float
    a: PooledEstimate
    b: PooledEstimate


def t_p_value(t: float, dof: float) -> float:
    """Two-sided p of a t statistic with dof degrees of freedom (inf: normal)."""
    dist = stats.norm if math.isinf(dof) else stats.t(dof)
    return float(2 * dist.sf(abs(t)))


def welch_dof(variances, dofs) -> float:
    """Welch-Satterthwaite dof of a sum of independent terms with variances [k] and dofs
    [k] (inf: exact); inf if every term is exact, NaN if every variance is 0."""
    v = np.asarray(variances, dtype=float)
    nu = np.asarray(dofs, dtype=float)
    if not np.any(v > 0):
        return math.nan
    finite = np.isfinite(nu) & (v > 0)
    if not finite.any():
        return math.inf
    return float(v.sum() ** 2 / np.sum(v[finite] ** 2 / nu[finite]))


def log_slope(x, y) -> LogSlope:
    """d ln y / d x by ordinary least squares over the runs x [n], y [n] (> 0), n >= 3 with
    at least 2 distinct x; the error from the residual scatter (Student-t, n - 2 dof)."""
    x = check_finite("x", x).ravel()
    y = check_finite("y", y).ravel()
    if x.size != y.size or x.size < 3:
        raise AnalysisError(f"x, y: sizes {x.size}, {y.size}; allowed: equal, >= 3 runs (a "
                            "line and its scatter)")
    if np.any(y <= 0):
        raise AnalysisError(f"y: {y.tolist()}; allowed: > 0 (the slope is of ln y)")
    if np.unique(x).size < 2:
        raise AnalysisError(f"x: {x.tolist()}; allowed: at least 2 distinct values")
    sxx = float(np.sum((x - x.mean()) ** 2))
    ly = np.log(y)
    slope = float(np.sum((x - x.mean()) * (ly - ly.mean())) / sxx)
    resid = ly - ly.mean() - slope * (x - x.mean())
    dof = x.size - 2
    sd = math.sqrt(float(np.sum(resid**2)) / dof)
    return LogSlope(slope=slope, stderr=sd / math.sqrt(sxx), dof=float(dof),
                    n_points=int(x.size), x_low=float(x.min()), x_high=float(x.max()),
                    residual_sd=sd)


def matched_value(runs: Runs, slope: LogSlope, x_at: float) -> PooledEstimate:
    """ln y of one condition at x = x_at: its runs corrected by the slope and pooled
    (pool_replicas: the relative within-run errors, their dof). The slope's own error is
    not in it (it is common to every condition corrected by it: matched_ratio adds it)."""
    corrected = np.log(runs.y) - slope.slope * (runs.x - x_at)
    return pool_replicas(corrected, runs.stderr / runs.y, runs.dof)


def matched_ratio(a: Runs, b: Runs, slope: LogSlope, x_at: float) -> MatchedRatio:
    """y_a / y_b at x = x_at, each side's runs corrected by `slope` (module docstring)."""
    pa, pb = matched_value(a, slope, x_at), matched_value(b, slope, x_at)
    dx = float(a.x.mean() - b.x.mean())
    correction = -slope.slope * dx
    correction_err = abs(dx) * slope.stderr
    diff = pa.value - pb.value
    raw = diff - correction
    variances = (pa.stderr**2, pb.stderr**2, correction_err**2)
    err = math.sqrt(sum(variances))
    dof = welch_dof(variances, (pa.interval_dof, pb.interval_dof, slope.dof))
    t = diff / err
    return MatchedRatio(ratio=math.exp(diff), raw_ratio=math.exp(raw), log_stderr=err,
                        correction=correction, correction_stderr=correction_err, dx=dx,
                        dof=dof, t=t, p_value=t_p_value(t, dof), a=pa, b=pb)
