"""Pooling R independent replicas of one condition (different packings, same parameters).

Each replica i gives a value y_i with a within-run standard error s_i (with nu_i degrees of
freedom) from a record of length L_i. The replicas' true values can differ by more than
s_i: the base state itself varies between packings (at one cell length P scatters by ~7 %),
so the error of a condition must hold that between-run scatter, which no single run can see.

The weights must not hinge on the s_i themselves: an error estimated from a few blocks
scatters by tens of per cent, and inverse-variance weights 1/s_i^2 then hand a replica whose
error came out small by chance most of the weight (3 replicas, 2-block errors: one replica
held ~97 % of a condition). The within-run variance is one quantity of the condition,
var_i = c / L_i (a run's variance falls as 1/record), estimated once from all replicas:

    c = sum_i nu_i s_i^2 L_i / sum_i nu_i          (pooled, nu_c = sum_i nu_i dof)

Method (random effects with a pooled within-run variance):
 1. Fixed-effect weights w_i = L_i / c (equal records: equal weights 1/R), mean
    m = sum w y / sum w, within-run error 1/sqrt(sum w) (nu_c dof), and the test
    chi^2 = sum w_i (y_i - m)^2 with R - 1 dof (the Birge ratio is sqrt(chi^2/(R-1))).
 2. chi^2 <= R - 1 (no scatter beyond the within-run errors): value m, error 1/sqrt(sum w),
    interval Student-t with nu_c dof.
 3. chi^2 > R - 1: between-run variance tau^2 = (chi^2 - (R-1)) / (sum w - sum w^2 / sum w)
    (DerSimonian-Laird), weights w*_i = 1/(c / L_i + tau^2), value m* = sum w* y / sum w*,
    error sqrt(q* / sum w*) with q* = sum w*_i (y_i - m*)^2 / (R - 1) (Hartung-Knapp),
    interval Student-t with R - 1 dof. For equal records this is the plain replica mean
    with the error std(y) / sqrt(R): the error is then max(std(y), sqrt(c / L)) / sqrt(R).
Each pooled value reports its largest replica weight (1/R for equal records, whatever the
s_i). Coverage on synthetic ensembles (tests/test_analysis_pooling.py): 93-98 % from no
scatter to 5x the within-run errors, and 94-96 % where one replica's error estimate is 5x
too small (7-dof errors, scatter 0-3x), where inverse-variance weights with the same
random-effects switch covered 79-93 % (4000 ensembles each).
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

FIXED = ("record-weighted mean, pooled within-run error (no scatter beyond it), Student-t "
         "with the pooled dof")
RANDOM = ("random effects: pooled within-run variance, DerSimonian-Laird tau, Hartung-Knapp "
          "error, Student-t R-1 dof")
SINGLE = "single replica: its within-run error, between-run scatter unknown"
MEAN = "replica mean, error from the scatter between replicas (no within-run errors)"


@dataclass(frozen=True)
class PooledEstimate:
    """A condition's value pooled over its replicas (units of the replicas' values).

    value, stderr; ci_low, ci_high at `confidence`; interval_dof (inf: normal quantile);
    n_replicas; within_stderr = 1/sqrt(sum w) with the pooled within-run variance (what the
    within-run errors alone give); max_weight: the largest replica's share of the value;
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
    max_weight: float
    confidence: float = CONFIDENCE


def _within_dof(within_dof, n: int) -> np.ndarray:
    if within_dof is None:
        return np.full(n, np.inf)
    nu = np.broadcast_to(np.asarray(within_dof, dtype=float), (n,))
    if np.any(~(nu > 0)):
        raise AnalysisError(f"within_dof: {within_dof!r}; allowed: > 0 per replica (e.g. "
                            "n_blocks - 1), or None for exact errors")
    return nu


def _record_lengths(record_lengths, n: int) -> np.ndarray:
    if record_lengths is None:
        return np.ones(n)
    lengths = np.broadcast_to(np.asarray(record_lengths, dtype=float), (n,))
    if np.any(~(lengths > 0) | ~np.isfinite(lengths)):
        raise AnalysisError(f"record_lengths: {record_lengths!r}; allowed: finite > 0 per "
                            "replica, or None for equal records")
    return lengths / lengths.mean()


def pool_replicas(values, stderrs, within_dof=None, record_lengths=None,
                  confidence: float = CONFIDENCE) -> PooledEstimate:
    """Pool replicas: values [R] and their within-run stderrs [R] (> 0), R >= 1.

    within_dof: degrees of freedom of each stderr (scalar or [R], e.g. n_blocks - 1), or
    None if they are exact. record_lengths [R] (any unit): the replicas' records, None for
    equal ones (the replicas of one condition). Method in the module docstring.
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
    lengths = _record_lengths(record_lengths, y.size)
    n = y.size
    # the pooled within-run variance per unit record, and its dof (inf: exact errors)
    exact = not np.all(np.isfinite(nu))
    dof_weights = np.ones(n) if exact else nu
    c = float(np.sum(dof_weights * s**2 * lengths) / dof_weights.sum())
    nu_within = math.inf if exact else float(nu.sum())
    w = lengths / c
    mean = float(np.sum(w * y) / w.sum())
    within = float(1.0 / math.sqrt(w.sum()))
    chi2 = float(np.sum(w * (y - mean) ** 2))
    test = goodness_of_fit(chi2, n - 1, nu_within)
    birge = math.sqrt(test.chi2_per_dof) if n > 1 else math.nan
    if not test.inflated:
        value, stderr, tau, dof, weights = mean, within, 0.0, nu_within, w
        method = SINGLE if n == 1 else FIXED
    else:
        tau2 = (chi2 - (n - 1)) / (w.sum() - np.sum(w**2) / w.sum())
        weights = 1.0 / (c / lengths + tau2)
        value = float(np.sum(weights * y) / weights.sum())
        q_re = float(np.sum(weights * (y - value) ** 2) / (n - 1))
        stderr = math.sqrt(max(q_re, 1.0) / weights.sum())
        tau, dof, method = math.sqrt(tau2), float(n - 1), RANDOM
    p = 0.5 + 0.5 * confidence
    half = stderr * float(stats.norm.ppf(p) if math.isinf(dof) else stats.t.ppf(p, dof))
    return PooledEstimate(value=value, stderr=stderr, ci_low=value - half,
                          ci_high=value + half, interval_dof=dof, n_replicas=n,
                          within_stderr=within, between_sd=tau, birge_ratio=birge,
                          test=test, method=method,
                          max_weight=float(weights.max() / weights.sum()),
                          confidence=confidence)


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
                          test=test, method=MEAN, max_weight=1.0 / n,
                          confidence=confidence)
