"""Pooling R independent replicas of one condition (different packings, same parameters).

Each replica i gives a value y_i with a within-run standard error s_i (block errors). The
replicas' true values can differ by more than s_i: the base state itself varies between
packings (at one cell length P scatters by ~7 %), so the error of a condition must hold that
between-run scatter, which no single run can see.

Method (random effects, the DerSimonian-Laird / Hartung-Knapp combination of meta-analysis):
 1. Fixed-effect test: weights w_i = 1/s_i^2, mean m = sum w y / sum w and
    chi^2 = sum w_i (y_i - m)^2 with R - 1 dof (the Birge ratio is sqrt(chi^2/(R-1))).
 2. chi^2 <= R - 1 (no scatter beyond the within-run errors): value m, error
    1/sqrt(sum w), interval quantile from the within-run errors' own degrees of freedom
    (Welch-Satterthwaite, nu = (sum w)^2 / sum(w_i^2 / nu_i); normal if they are exact). No
    needless inflation.
 3. chi^2 > R - 1: between-run variance tau^2 = (chi^2 - (R-1)) / (sum w - sum w^2 / sum w)
    (method of moments), weights w*_i = 1/(s_i^2 + tau^2), value m* = sum w* y / sum w*, error
    sqrt(max(q*, 1) / sum w*) with q* = sum w*_i (y_i - m*)^2 / (R - 1) (Hartung-Knapp,
    floored at the model variance), interval Student-t with R - 1 dof: the scatter is then
    estimated from R values. For equal s_i this is the Birge-ratio inflation of the mean's
    error. On synthetic ensembles of R = 3 (tests/test_analysis_pooling.py) the plain
    DerSimonian-Laird error with a normal quantile covers 80 % at a scatter 5x the within-run
    errors; this combination covers 93-98 % from no scatter to 5x, equal or unequal s_i,
    exact or 3-dof errors.
A single replica (R = 1) returns its own value and error, with the between-run scatter
unknown (birge_ratio NaN). A quantity without within-run errors (the bulk shear rate, a
profile slope) is pooled by mean_of_replicas: the mean, std / sqrt(R), Student-t R - 1 dof.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

from granwaves.analysis.blocks import CONFIDENCE
from granwaves.analysis.series import AnalysisError, check_finite
from granwaves.analysis.weighted_fit import GoodnessOfFit, goodness_of_fit

FIXED = "inverse-variance mean, within-run errors (no scatter beyond them)"
RANDOM = "random effects: DerSimonian-Laird tau, Hartung-Knapp error, Student-t R-1 dof"
SINGLE = "single replica: its within-run error, between-run scatter unknown"
MEAN = "replica mean, error from the scatter between replicas (no within-run errors)"


@dataclass(frozen=True)
class PooledEstimate:
    """A condition's value pooled over its replicas (units of the replicas' values).

    value, stderr; ci_low, ci_high at `confidence`; interval_dof (inf: normal quantile);
    n_replicas; within_stderr = 1/sqrt(sum 1/s_i^2) (what the within-run errors alone give);
    between_sd = tau, the estimated scatter of the replicas' true values (0 when none is
    detected); birge_ratio = sqrt(chi^2/(R-1)) of the fixed-effect test; test: its
    GoodnessOfFit; method: FIXED, RANDOM or SINGLE.
    """

    value: float
    stderr: float
    ci_low: float
    ci_high: float
    interval_dof: float
    n_replicas: int
    within_stderr: float
    between_sd: float
    birge_ratio: float
    test: GoodnessOfFit
    method: str
    confidence: float = CONFIDENCE


def _within_dof(within_dof, n: int) -> np.ndarray:
    if within_dof is None:
        return np.full(n, np.inf)
    nu = np.broadcast_to(np.asarray(within_dof, dtype=float), (n,))
    if np.any(~(nu > 0)):
        raise AnalysisError(f"within_dof: {within_dof!r}; allowed: > 0 per replica (e.g. "
                            "n_blocks - 1), or None for exact errors")
    return nu


def pool_replicas(values, stderrs, within_dof=None,
                  confidence: float = CONFIDENCE) -> PooledEstimate:
    """Pool replicas: values [R] and their within-run stderrs [R] (> 0), R >= 1.

    within_dof: degrees of freedom of each stderr (scalar or [R], e.g. n_blocks - 1), or
    None if they are exact. Method in the module docstring.
    """
    y = check_finite("values", values).ravel()
    s = check_finite("stderrs", stderrs).ravel()
    if y.size == 0 or s.shape != y.shape:
        raise AnalysisError(f"values, stderrs: shapes {np.shape(values)}, {np.shape(stderrs)}; "
                            "allowed: equal, one entry per replica (>= 1)")
    if np.any(s <= 0):
        raise AnalysisError(f"stderrs: {s.tolist()}; allowed: > 0")
    if not 0 < confidence < 1:
        raise AnalysisError(f"confidence: {confidence!r}; allowed: 0 < confidence < 1")
    nu = _within_dof(within_dof, y.size)
    n = y.size
    w = 1.0 / s**2
    mean = float(np.sum(w * y) / w.sum())
    within = float(1.0 / math.sqrt(w.sum()))
    # Welch-Satterthwaite dof of 1/sum(w) (inf when every error is exact)
    nu_within = float(w.sum() ** 2 / np.sum(w**2 / nu)) if np.all(np.isfinite(nu)) else math.inf
    chi2 = float(np.sum(w * (y - mean) ** 2))
    test = goodness_of_fit(chi2, n - 1, nu_within)
    birge = math.sqrt(test.chi2_per_dof) if n > 1 else math.nan
    if not test.inflated:
        value, stderr, tau, dof = mean, within, 0.0, nu_within
        method = SINGLE if n == 1 else FIXED
    else:
        tau2 = (chi2 - (n - 1)) / (w.sum() - np.sum(w**2) / w.sum())
        w_re = 1.0 / (s**2 + tau2)
        value = float(np.sum(w_re * y) / w_re.sum())
        q_re = float(np.sum(w_re * (y - value) ** 2) / (n - 1))
        stderr = math.sqrt(max(q_re, 1.0) / w_re.sum())
        tau, dof, method = math.sqrt(tau2), float(n - 1), RANDOM
    p = 0.5 + 0.5 * confidence
    half = stderr * float(stats.norm.ppf(p) if math.isinf(dof) else stats.t.ppf(p, dof))
    return PooledEstimate(value=value, stderr=stderr, ci_low=value - half,
                          ci_high=value + half, interval_dof=dof, n_replicas=n,
                          within_stderr=within, between_sd=tau, birge_ratio=birge,
                          test=test, method=method, confidence=confidence)


def mean_of_replicas(values, confidence: float = CONFIDENCE) -> PooledEstimate:
    """Pool replicas that carry no within-run error: values [R] (R >= 1).

    The mean, its standard error std(ddof=1) / sqrt(R) with a Student-t R - 1 dof interval,
    between_sd = std (all the scatter is taken as between runs); R = 1: the value with NaN
    errors. within_stderr and birge_ratio are NaN (there are no within-run errors).
    """
    y = check_finite("values", values).ravel()
    if y.size == 0:
        raise AnalysisError("values: empty; allowed: one value per replica (>= 1)")
    n = y.size
    value = float(y.mean())
    sd = float(y.std(ddof=1)) if n > 1 else math.nan
    stderr = sd / math.sqrt(n)
    half = stderr * float(stats.t.ppf(0.5 + 0.5 * confidence, n - 1)) if n > 1 else math.nan
    test = goodness_of_fit(0.0, 0)
    return PooledEstimate(value=value, stderr=stderr, ci_low=value - half,
                          ci_high=value + half, interval_dof=float(n - 1), n_replicas=n,
                          within_stderr=math.nan, between_sd=sd, birge_ratio=math.nan,
                          test=test, method=MEAN, confidence=confidence)
