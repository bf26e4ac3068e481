"""Input checks shared by every estimator: a clear error before any number is computed.

A time series is `time` [n_time] (uniformly sampled, strictly increasing) and `signal`
[..., n_time] (leading axes are independent series, e.g. trials or modes).
"""

from __future__ import annotations

import numpy as np

from granwaves.errors import AnalysisError

# Relative spread of the sampling interval accepted as "uniform" (float round-off of t = i dt).
UNIFORM_SAMPLING_RTOL = 1e-6


def check_finite(name: str, values) -> np.ndarray:
    """`values` as a float array; AnalysisError if any entry is NaN or infinite."""
    arr = np.asarray(values, dtype=float)
    bad = ~np.isfinite(arr)
    if bad.any():
        first = np.unravel_index(np.argmax(bad), arr.shape)
        raise AnalysisError(f"{name}: {int(bad.sum())} non-finite value(s) (first at index "
                            f"{tuple(int(i) for i in first)}: {arr[first]!r}); allowed: "
                            "finite numbers only")
    return arr


def check_series(time, signal, name: str = "signal") -> tuple[np.ndarray, np.ndarray, float]:
    """Validate a uniformly sampled series; return (time, signal, dt).

    time: [n_time] strictly increasing, uniform spacing; signal: [..., n_time], finite.
    """
    time = check_finite("time", time)
    signal = check_finite(name, signal)
    if time.ndim != 1 or time.size < 3:
        raise AnalysisError(f"time: shape {time.shape}; allowed: one axis of >= 3 samples")
    if signal.shape[-1] != time.size:
        raise AnalysisError(f"{name}: last axis has {signal.shape[-1]} samples but time has "
                            f"{time.size}; allowed: equal lengths")
    steps = np.diff(time)
    dt = float(np.mean(steps))
    if dt <= 0 or np.max(np.abs(steps - dt)) > UNIFORM_SAMPLING_RTOL * dt:
        raise AnalysisError(f"time: sampling interval ranges over [{steps.min():.6g}, "
                            f"{steps.max():.6g}]; allowed: strictly increasing, uniform to "
                            f"a relative {UNIFORM_SAMPLING_RTOL:g}")
    return time, signal, dt


def block_slices(n_time: int, n_blocks: int, min_samples: int, why: str) -> list[slice]:
    """Split [0, n_time) into `n_blocks` consecutive equal blocks of >= min_samples each.

    `why` says what needs min_samples (it goes into the error). The last n_time % n_blocks
    samples are dropped so that every block has the same length.
    """
    if not isinstance(n_blocks, int | np.integer) or n_blocks < 2:
        raise AnalysisError(f"n_blocks: {n_blocks!r}; allowed: an integer >= 2 (the block "
                            "spread is the uncertainty)")
    length = n_time // n_blocks
    if length < min_samples:
        raise AnalysisError(f"n_blocks: {n_blocks} blocks of a {n_time}-sample series have "
                            f"{length} samples each; {why} needs >= {min_samples} per block; "
                            f"allowed: n_blocks <= {max(n_time // max(min_samples, 1), 0)} or "
                            "a longer record")
    return [slice(i * length, (i + 1) * length) for i in range(n_blocks)]
