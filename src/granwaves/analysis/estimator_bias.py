"""How far the paper's omega* (first maximum of the autocorrelation) sits from omega_0.

For the velocity v = x' of a damped oscillator x'' + (omega_0/Q) x' + omega_0^2 x = white
noise (the line shape "velocity" of spectra.oscillator_line), with a = omega_0 / (2Q),
w_d = sqrt(omega_0^2 - a^2) and theta = arcsin(1 / (2Q)):

    C_v(tau) = exp(-a tau) [cos(w_d tau) - (a / w_d) sin(w_d tau)]
             = exp(-a tau) cos(w_d tau + theta) / cos(theta),
    C_v'(tau) = -(omega_0^2 / w_d) exp(-a tau) sin(w_d tau + 2 theta),

so C_v has its first zero at w_d tau = pi/2 - theta, its minimum at pi - 2 theta and its
first maximum after that zero at w_d tau_1 = 2 pi - 2 theta. The paper's
omega* = 2 pi / tau_1 is therefore

    omega* / omega_0 = cos(theta) pi / (pi - theta)          (velocity),
    omega* / omega_0 = cos(theta) = sqrt(1 - 1/(4 Q^2))      (position: C_x' ~ -sin(w_d tau)),

exactly, for every Q > 1/2 (underdamped). For the velocity the ratio exceeds 1 for
Q > 0.815, peaks at 1.057 near Q = 1.49 and tends to 1 + 1/(2 pi Q) for large Q.

That is the infinite record. measure_acf_max_over_omega0 measures the same ratio through the
estimator of spectra.py (autocorrelation, first_maximum_after_zero with its significance
test) on synthetic records of a given length, where a weak second lobe adds a bias of its own
(docs/analysis-estimators.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from granwaves.analysis.series import AnalysisError
from granwaves.analysis.spectra import LINE_SHAPES, autocorrelation, first_maximum_after_zero
from granwaves.analysis.synthetic import damped_oscillator_noise


def _check_quality(quality) -> np.ndarray:
    q = np.asarray(quality, dtype=float)
    if not np.all(np.isfinite(q) & (q > 0.5)):
        raise AnalysisError(f"quality: {quality!r}; allowed: finite Q > 1/2 (an underdamped "
                            "oscillator: its autocorrelation has a second lobe)")
    return q


def acf_max_over_omega0(quality, line_shape: str = "velocity"):
    """omega* / omega_0 of the autocorrelation's first maximum after its first zero.

    quality: Q > 1/2, scalar or array [...]; line_shape: "velocity" (the paper's u_hat_z, a
    velocity) or "position". Returns the same shape as quality (dimensionless), exact for an
    infinitely long record (module docstring).
    """
    if line_shape not in LINE_SHAPES:
        raise AnalysisError(f"line_shape: {line_shape!r}; allowed: one of {list(LINE_SHAPES)}")
    theta = np.arcsin(0.5 / _check_quality(quality))
    ratio = np.cos(theta)
    if line_shape == "velocity":
        ratio = ratio * np.pi / (np.pi - theta)
    return ratio[()]


@dataclass(frozen=True)
class MeasuredRatio:
    """omega*/omega_0 measured on n_records synthetic records of n_periods periods each.

    mean and stderr (std / sqrt(n_used)) over the n_used records whose second lobe was
    significant; n_failed records had none (spectra.LOBE_SIGNIFICANCE), so their omega* is
    not a measurement and is left out; std: the scatter of one record's ratio.
    """

    quality: float
    n_periods: float
    mean: float
    stderr: float
    std: float
    n_used: int
    n_failed: int


def measure_acf_max_over_omega0(quality: float, n_periods: float, n_records: int,
                                rng: np.random.Generator, samples_per_period: int = 32,
                                line_shape: str = "velocity") -> MeasuredRatio:
    """omega*/omega_0 through the estimator of spectra.py on synthetic oscillator records.

    Each record: damped_oscillator_noise with omega_0 = 1, n_periods * samples_per_period
    samples; C from spectra.autocorrelation with the lags analyse_spontaneous uses (a quarter
    of one of its 4 default blocks), omega* = 2 pi / first_maximum_after_zero (cubic-refined,
    significance-tested on the record's length). 32 samples per period sample the lobe finely
    enough for the cubic (exact to < 1e-4 on the analytic C; 16 is 0.2 % off at Q = 2).
    """
    q = float(_check_quality(quality))
    if not (isinstance(n_records, int | np.integer) and n_records >= 2):
        raise AnalysisError(f"n_records: {n_records!r}; allowed: an integer >= 2")
    n_time = int(round(n_periods * samples_per_period))
    dt = 2 * np.pi / samples_per_period
    max_lag = n_time // 16
    if max_lag < 2 * samples_per_period:
        raise AnalysisError(f"n_periods: {n_periods!r}; allowed: >= 32 (the lags must reach "
                            "two periods)")
    values = []
    chunk = max(1, int(2**22 // n_time))  # records synthesised together, bounded memory
    for start in range(0, n_records, chunk):
        count = min(chunk, n_records - start)
        signals = damped_oscillator_noise(rng, n_time, dt, 1.0, q, line_shape, (count,))
        for corr in autocorrelation(signals, max_lag):
            try:
                values.append(2 * np.pi / first_maximum_after_zero(corr, dt, n_time))
            except AnalysisError:
                continue
    values = np.asarray(values)
    n_used = values.size
    std = float(values.std(ddof=1)) if n_used >= 2 else float("nan")
    return MeasuredRatio(quality=q, n_periods=float(n_periods),
                         mean=float(values.mean()) if n_used else float("nan"),
                         stderr=std / np.sqrt(n_used) if n_used >= 2 else float("nan"),
                         std=std, n_used=n_used, n_failed=n_records - n_used)
