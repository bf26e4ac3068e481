"""Block statistics: one value, its standard error from the spread between blocks (or
between the delete-one-group jackknife estimates), and a Student-t confidence interval with
n_blocks - 1 degrees of freedom (few blocks: the t quantile, not 1.96).

The blocks must be longer than the correlation time of the signal, so that their values are
independent; the caller chooses them (series.block_slices).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy import stats

from granwaves.analysis.series import AnalysisError

CONFIDENCE = 0.95


@dataclass(frozen=True)
class Estimate:
    """A measured quantity with its block uncertainty.

    value: the estimate (from the whole record, or the mean of the blocks for linear
    estimators); stderr: standard error from the spread of the n_blocks block values, or of
    the n_blocks delete-one-group jackknife values (dof = n_blocks - 1 either way);
    ci_low, ci_high: value -/+ t_{(1+confidence)/2, n_blocks-1} stderr; estimator: how the
    value was obtained (e.g. "autocorrelation_first_maximum"); unit: its unit.
    Fields are floats, or arrays of the same shape for vectorised series.
    """

    value: float
    stderr: float
    ci_low: float
    ci_high: float
    n_blocks: int
    estimator: str
    unit: str
    confidence: float = CONFIDENCE

    @property
    def dof(self) -> int:
        """Degrees of freedom of stderr: the Student-t quantile of the interval and of any
        p-value formed with it."""
        return self.n_blocks - 1

    def as_dict(self, prefix: str) -> dict[str, float | int | str]:
        """Flat attributes `prefix`, `prefix_stderr`, ... (scalar estimates only)."""
        out = {}
        for key, val in asdict(self).items():
            name = prefix if key == "value" else f"{prefix}_{key}"
            out[name] = val.item() if isinstance(val, np.generic) else val
        return out


def student_t_factor(n_blocks: int, confidence: float = CONFIDENCE) -> float:
    """Half-width of the interval in units of the standard error (n_blocks - 1 dof)."""
    return float(stats.t.ppf(0.5 + 0.5 * confidence, n_blocks - 1))


def from_blocks(block_values, estimator: str, unit: str, value=None,
                confidence: float = CONFIDENCE) -> Estimate:
    """Estimate from block values [..., n_blocks] (NaN-free; n_blocks >= 2).

    value: the whole-record estimate [...] for nonlinear estimators; None: the block mean.
    stderr = std(block values, ddof=1) / sqrt(n_blocks).
    """
    block_values = np.asarray(block_values, dtype=float)
    n = block_values.shape[-1]
    center = block_values.mean(axis=-1) if value is None else np.asarray(value, dtype=float)
    stderr = block_values.std(axis=-1, ddof=1) / np.sqrt(n)
    half = student_t_factor(n, confidence) * stderr
    return Estimate(value=_scalar(center), stderr=_scalar(stderr),
                    ci_low=_scalar(center - half), ci_high=_scalar(center + half),
                    n_blocks=n, estimator=estimator, unit=unit, confidence=confidence)


def from_jackknife(value, jackknife_values, estimator: str, unit: str,
                   confidence: float = CONFIDENCE) -> Estimate:
    """Estimate of a nonlinear statistic from the delete-one-group jackknife.

    value: the whole-record estimate [...]; jackknife_values [..., J]: the estimate with group
    j of the record left out (J >= 2 groups of about equal size). stderr = sqrt((J - 1)/J
    sum_j (theta_j - mean)^2), J - 1 dof; NaN where any jackknife value is NaN. Each jackknife
    estimate uses (J - 1)/J of the record, so a fit that needs the whole record's resolution
    and averaging stays as stable as on the whole record, unlike a fit on 1/J of it.
    """
    theta = np.asarray(jackknife_values, dtype=float)
    n = theta.shape[-1]
    if n < 2:
        raise AnalysisError(f"jackknife_values: {n} group(s); allowed: >= 2")
    spread = np.sum((theta - theta.mean(axis=-1, keepdims=True)) ** 2, axis=-1)
    return from_stderr(value, np.sqrt((n - 1) / n * spread), n, estimator, unit, confidence)


def from_stderr(value, stderr, n_blocks: int, estimator: str, unit: str,
                confidence: float = CONFIDENCE) -> Estimate:
    """Estimate from a value and a standard error already propagated from n_blocks blocks."""
    value = np.asarray(value, dtype=float)
    stderr = np.asarray(stderr, dtype=float)
    half = student_t_factor(n_blocks, confidence) * stderr
    return Estimate(value=_scalar(value), stderr=_scalar(stderr), ci_low=_scalar(value - half),
                    ci_high=_scalar(value + half), n_blocks=n_blocks, estimator=estimator,
                    unit=unit, confidence=confidence)


def _scalar(x: np.ndarray):
    return float(x) if np.ndim(x) == 0 else x
