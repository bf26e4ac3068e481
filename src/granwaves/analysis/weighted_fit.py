"""Weighted least squares that say when they do not fit.

chi^2 = sum_i ((y_i - model_i) / sigma_i)^2 with the given absolute errors sigma_i; with
dof = n_points - n_params, chi^2/dof ~ 1 (within ~sqrt(2/dof)) when the model and the errors
are right. When chi^2/dof > 1 the data scatter more than their errors say (errors
underestimated, or a model that misses something): the parameter covariance is multiplied by
chi^2/dof (errors by the Birge ratio sqrt(chi^2/dof)) and the intervals take the Student-t
quantile with dof degrees of freedom, because the error scale is then estimated from the
residuals. When chi^2/dof <= 1 the given errors are kept (never deflated) and the intervals
take the quantile of the errors' own degrees of freedom (normal where they are exact).
GoodnessOfFit carries that decision; pooling.py and continuum/g_fit.py use it too.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import optimize, stats

from granwaves.analysis.blocks import CONFIDENCE
from granwaves.analysis.series import AnalysisError, check_finite


@dataclass(frozen=True)
class GoodnessOfFit:
    """chi^2 of a fit against its given errors and what it does to the error bars.

    chi2, dof; chi2_per_dof (NaN for dof = 0); p_value = P(chi^2_dof >= chi2); inflated:
    chi2_per_dof > 1; error_scale = sqrt(chi2_per_dof) if inflated else 1 (multiplies every
    standard error); interval_dof: degrees of freedom of the interval quantile (dof if
    inflated, else those of the given errors, inf for exact errors).
    """

    chi2: float
    dof: int
    chi2_per_dof: float
    p_value: float
    inflated: bool
    error_scale: float
    interval_dof: float

    def quantile(self, confidence: float = CONFIDENCE) -> float:
        """Two-sided interval half-width in standard errors (Student-t or normal)."""
        p = 0.5 + 0.5 * confidence
        if math.isinf(self.interval_dof):
            return float(stats.norm.ppf(p))
        return float(stats.t.ppf(p, self.interval_dof))

    @property
    def message(self) -> str:
        if self.dof == 0:
            return "no degree of freedom left: goodness of fit not tested, errors as given"
        if self.inflated:
            return (f"chi2/dof = {self.chi2_per_dof:.3g} > 1 (p = {self.p_value:.2g}): errors "
                    f"inflated by {self.error_scale:.3g}, Student-t with {self.dof} dof")
        return f"chi2/dof = {self.chi2_per_dof:.3g} <= 1: errors as given"


def goodness_of_fit(chi2: float, dof: int, sigma_dof: float = math.inf) -> GoodnessOfFit:
    """GoodnessOfFit of a chi^2 with dof degrees of freedom (dof >= 0).

    sigma_dof: degrees of freedom of the given errors themselves (e.g. n_blocks - 1 for block
    standard errors), used for the interval when there is no inflation; inf: exact errors.
    """
    if not (isinstance(dof, int | np.integer) and dof >= 0):
        raise AnalysisError(f"dof: {dof!r}; allowed: an integer >= 0")
    if not (math.isfinite(chi2) and chi2 >= 0):
        raise AnalysisError(f"chi2: {chi2!r}; allowed: a finite number >= 0")
    if not sigma_dof > 0:
        raise AnalysisError(f"sigma_dof: {sigma_dof!r}; allowed: > 0 (inf for exact errors)")
    if dof == 0:
        return GoodnessOfFit(float(chi2), 0, math.nan, math.nan, False, 1.0, float(sigma_dof))
    per_dof = chi2 / dof
    inflated = per_dof > 1.0
    return GoodnessOfFit(chi2=float(chi2), dof=int(dof), chi2_per_dof=float(per_dof),
                         p_value=float(stats.chi2.sf(chi2, dof)), inflated=bool(inflated),
                         error_scale=float(math.sqrt(per_dof)) if inflated else 1.0,
                         interval_dof=float(dof) if inflated else float(sigma_dof))


@dataclass(frozen=True)
class WeightedFit:
    """Result of weighted_least_squares.

    names [n_par]; values [n_par]; covariance [n_par, n_par] (inflated when
    goodness.inflated) and stderr [n_par] = sqrt(diag); covariance_given: the covariance
    from the given errors alone; normalised_residuals [n_points] = (y - model) / sigma;
    goodness: chi^2/dof and the inflation decision.
    """

    names: tuple[str, ...]
    values: np.ndarray
    stderr: np.ndarray
    covariance: np.ndarray
    covariance_given: np.ndarray
    normalised_residuals: np.ndarray
    goodness: GoodnessOfFit

    def value(self, name: str) -> float:
        return float(self.values[self._index(name)])

    def interval(self, name: str, confidence: float = CONFIDENCE) -> tuple[float, float]:
        """(low, high): value -/+ goodness.quantile(confidence) x stderr."""
        i = self._index(name)
        half = self.goodness.quantile(confidence) * self.stderr[i]
        return float(self.values[i] - half), float(self.values[i] + half)

    def _index(self, name: str) -> int:
        if name not in self.names:
            raise AnalysisError(f"parameter: {name!r}; allowed: one of {list(self.names)}")
        return self.names.index(name)


def weighted_least_squares(model: Callable, x, y, sigma, p0, names=None,
                           bounds=(-np.inf, np.inf), sigma_dof: float = math.inf
                           ) -> WeightedFit:
    """Fit model(x, *params) to y [n_points] with absolute errors sigma [n_points].

    x: whatever model takes (an array [n_points] or a tuple of them); p0 [n_par]: start;
    names: parameter names (default p0, p1, ...); bounds as scipy.optimize.least_squares;
    sigma_dof: see goodness_of_fit. The covariance is (J^T J)^-1 of the normalised residuals
    at the solution, times chi^2/dof where that exceeds 1. AnalysisError if dof < 1, if the
    fit does not converge, or if the Jacobian is rank-deficient (a parameter the data do not
    determine).
    """
    y = check_finite("y", y)
    sigma = np.broadcast_to(check_finite("sigma", sigma), y.shape)
    p0 = check_finite("p0", p0).ravel()
    names = tuple(names) if names is not None else tuple(f"p{i}" for i in range(p0.size))
    if len(names) != p0.size:
        raise AnalysisError(f"names: {names!r}; allowed: one name per parameter ({p0.size})")
    if y.ndim != 1:
        raise AnalysisError(f"y: shape {y.shape}; allowed: one axis [n_points]")
    if np.any(sigma <= 0):
        raise AnalysisError(f"sigma: {sigma!r}; allowed: > 0")
    dof = y.size - p0.size
    if dof < 1:
        raise AnalysisError(f"y: {y.size} points for {p0.size} parameters; allowed: >= "
                            f"{p0.size + 1} (at least one degree of freedom)")

    def resid(p):
        return (y - np.asarray(model(x, *p), dtype=float)) / sigma

    sol = optimize.least_squares(resid, p0, bounds=bounds, x_scale="jac")
    if not sol.success:
        raise AnalysisError(f"weighted least squares did not converge: {sol.message}")
    jac = sol.jac
    rank = np.linalg.matrix_rank(jac)
    if rank < p0.size:
        raise AnalysisError(f"parameters {list(names)}: the Jacobian has rank {rank} < "
                            f"{p0.size}; allowed: data that determine every parameter")
    cov_given = np.linalg.inv(jac.T @ jac)
    goodness = goodness_of_fit(float(np.sum(sol.fun**2)), dof, sigma_dof)
    cov = cov_given * goodness.error_scale**2
    return WeightedFit(names=names, values=np.array(sol.x, dtype=float),
                       stderr=np.sqrt(np.diag(cov)), covariance=cov,
                       covariance_given=cov_given, normalised_residuals=np.array(sol.fun),
                       goodness=goodness)
