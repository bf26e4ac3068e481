"""Lock-in amplifier for the forced response (docs/model.md, "Forced response and lock-in"), one or
several tones per record.

For each block, the complex amplitudes A_j with u(t) ~ Re[A_j exp(i omega_j t)] of all
tones come from one least-squares fit of a constant and a cos + b sin per tone over the whole
block. Over an integer number of periods the single-tone estimate (2/T) int u exp(-i omega t)
dt and this fit coincide; over any other window the joint fit still leaks nothing from one
tone (or the mean) into another, so no part of a block is dropped: a block holding 1.5
periods of the lowest tone uses all its samples, where the largest integer number of periods
would use 2/3 of them (sqrt(1.5) x the error). The record value is the mean of the blocks;
its error bars come from the block spread (Student-t, n_blocks - 1 dof).

Time origin: `time` is the record time; the forcing is sin(omega (time + time_offset)) (the
run file's record_start_time), so phases are relative to the forcing itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from granwaves.analysis.blocks import Estimate, from_stderr
from granwaves.analysis.series import AnalysisError, block_slices, check_finite, check_series
from granwaves.analysis.weighted_fit import goodness_of_fit
from granwaves.response import response_from_complex_amplitude

LOCKIN = "lockin_block_mean"
# Samples per period below which the sampled tone is too coarse to be demodulated.
MIN_SAMPLES_PER_PERIOD = 4


@dataclass(frozen=True)
class LockinResult:
    """Lock-in of a series [..., n_time] at n_tones tones.

    angular_frequency [n_tones]; periods_per_block [n_tones] (periods of each tone in a block);
    block_amplitude [..., n_tones, n_blocks] complex; amplitude [..., n_tones] complex (block
    mean), amplitude_stderr_real/imag [..., n_tones]; forcing_density [n_tones] F (1 if not
    given); chi_amplitude |A|/F and phase alpha (u = |chi| F sin(omega t + alpha)) as
    Estimates with delta-method standard errors from the block covariance of (Re A, Im A)
    (the phase interval is value -/+ its half-width and may reach past +-pi).
    """

    angular_frequency: np.ndarray
    periods_per_block: np.ndarray
    block_amplitude: np.ndarray
    amplitude: np.ndarray
    amplitude_stderr_real: np.ndarray
    amplitude_stderr_imag: np.ndarray
    forcing_density: np.ndarray
    chi_amplitude: Estimate
    phase: Estimate


def _check_tones(angular_frequencies, duration: float, dt: float) -> np.ndarray:
    omegas = np.atleast_1d(check_finite("angular_frequencies", angular_frequencies))
    if omegas.ndim != 1 or omegas.size == 0 or np.any(omegas <= 0):
        raise AnalysisError(f"angular_frequencies: {omegas!r}; allowed: one or more numbers "
                            "> 0 [rad per time]")
    if np.unique(omegas).size != omegas.size:
        raise AnalysisError(f"angular_frequencies: {omegas!r} repeats a tone; allowed: "
                            "distinct tones")
    periods = 2 * np.pi / omegas
    for w, p in zip(omegas, periods, strict=True):
        if p > duration:
            raise AnalysisError(f"angular_frequency: {w:.6g} has period {p:.6g}, longer than a "
                                f"block of {duration:.6g}; allowed: periods that fit in a "
                                "block (fewer blocks or a longer record)")
        if p < MIN_SAMPLES_PER_PERIOD * dt:
            raise AnalysisError(f"angular_frequency: {w:.6g} has period {p:.6g} < "
                                f"{MIN_SAMPLES_PER_PERIOD} samples of {dt:.6g}; allowed: "
                                f"omega <= {2 * np.pi / (MIN_SAMPLES_PER_PERIOD * dt):.6g}")
    return omegas


def lockin(time, signal, angular_frequencies, n_blocks: int = 8, forcing_density=1.0,
           time_offset: float = 0.0, unit: str = "velocity per force density") -> LockinResult:
    """Complex amplitudes of `signal` at each tone, per block and for the record.

    time: [n_time] uniform (record time); signal: [..., n_time]; angular_frequencies:
    [n_tones] rad per time; forcing_density: F per tone [n_tones] or scalar (> 0), the force
    per unit area of the forcing; time_offset: forcing phase origin (sin(omega (t + offset))).
    """
    time, signal, dt = check_series(time, signal)
    blocks = block_slices(time.size, n_blocks, 2 * MIN_SAMPLES_PER_PERIOD, "the lock-in")
    block_len = blocks[0].stop
    omegas = _check_tones(angular_frequencies, block_len * dt, dt)
    forcing = np.broadcast_to(np.asarray(forcing_density, dtype=float), omegas.shape)
    lead = signal.shape[:-1]
    flat = signal.reshape(-1, time.size)
    periods = block_len * dt * omegas / (2 * np.pi)
    t_abs = time + time_offset
    k = omegas.size
    amps = np.empty((flat.shape[0], k, n_blocks), dtype=complex)
    for b, blk in enumerate(blocks):
        t = t_abs[blk.start: blk.start + block_len]
        phase = np.outer(t, omegas)
        design = np.column_stack([np.ones_like(t), np.cos(phase), np.sin(phase)])
        coef, *_ = np.linalg.lstsq(design, flat[:, blk.start: blk.start + block_len].T,
                                   rcond=None)
        amps[:, :, b] = (coef[1: 1 + k] - 1j * coef[1 + k: 1 + 2 * k]).T
    amps = amps.reshape(lead + (omegas.size, n_blocks))
    return _summarise(amps, omegas, periods, forcing, unit)


def _summarise(amps, omegas, periods, forcing, unit) -> LockinResult:
    n_blocks = amps.shape[-1]
    mean = amps.mean(axis=-1)
    re, im = amps.real, amps.imag
    var_re = re.var(axis=-1, ddof=1) / n_blocks
    var_im = im.var(axis=-1, ddof=1) / n_blocks
    cov = ((re - re.mean(-1, keepdims=True)) * (im - im.mean(-1, keepdims=True))).sum(-1) / (
        (n_blocks - 1) * n_blocks)
    x, y = mean.real, mean.imag
    mod2 = x * x + y * y
    chi, alpha = response_from_complex_amplitude(mean, forcing)
    var_mod = (x * x * var_re + y * y * var_im + 2 * x * y * cov) / mod2
    var_alpha = (y * y * var_re + x * x * var_im - 2 * x * y * cov) / mod2**2
    chi_est = from_stderr(chi, np.sqrt(var_mod) / forcing, n_blocks, LOCKIN, unit)
    phase_est = from_stderr(alpha, np.sqrt(var_alpha), n_blocks, LOCKIN, "rad")
    return LockinResult(angular_frequency=omegas, periods_per_block=periods,
                        block_amplitude=amps, amplitude=mean,
                        amplitude_stderr_real=np.sqrt(var_re),
                        amplitude_stderr_imag=np.sqrt(var_im), forcing_density=forcing,
                        chi_amplitude=chi_est, phase=phase_est)


def linearity_check(forcing_density, chi, chi_stderr_real, chi_stderr_imag,
                    significance: float = 0.01) -> dict:
    """Is the complex response chi = A / F the same at every forcing amplitude?

    forcing_density [n_amp] (distinct amplitudes at one tone); chi [n_amp] complex;
    chi_stderr_real/imag [n_amp]. Chi-square of the n_amp values about their weighted mean
    (real and imaginary parts, 2 (n_amp - 1) dof). Returns the weighted mean, chi2, dof,
    p_value, the largest deviation in standard errors, and linear = p_value >= significance.
    """
    forcing = check_finite("forcing_density", forcing_density)
    chi = np.asarray(chi, dtype=complex)
    s_re = check_finite("chi_stderr_real", chi_stderr_real)
    s_im = check_finite("chi_stderr_imag", chi_stderr_imag)
    if forcing.size < 2 or np.unique(forcing).size != forcing.size:
        raise AnalysisError(f"forcing_density: {forcing!r}; allowed: >= 2 distinct amplitudes")
    if not (chi.shape == s_re.shape == s_im.shape == forcing.shape):
        raise AnalysisError("chi, chi_stderr_real, chi_stderr_imag: shapes "
                            f"{chi.shape}, {s_re.shape}, {s_im.shape}; allowed: all "
                            f"{forcing.shape} like forcing_density")
    if np.any(s_re <= 0) or np.any(s_im <= 0):
        raise AnalysisError("chi_stderr: allowed: > 0 (an error bar is needed to judge)")
    w_re, w_im = 1 / s_re**2, 1 / s_im**2
    mean = (np.sum(w_re * chi.real) / w_re.sum()) + 1j * (np.sum(w_im * chi.imag) / w_im.sum())
    z_re = (chi.real - mean.real) / s_re
    z_im = (chi.imag - mean.imag) / s_im
    chi2 = float(np.sum(z_re**2 + z_im**2))
    dof = 2 * (forcing.size - 1)
    p_value = float(stats.chi2.sf(chi2, dof))
    return {"chi_mean": complex(mean), "chi2": chi2, "dof": dof, "p_value": p_value,
            "max_deviation_in_stderr": float(np.max(np.hypot(z_re, z_im))),
            "linear": p_value >= significance, "significance": significance}


def _tones_in_order(omega, values, stderr, name: str):
    """A forced response's tones checked (finite, 1-D, one length, errors > 0, distinct
    frequencies) and sorted by omega: (omega, values, stderr)."""
    omega = check_finite("omega", omega)
    y = check_finite(name, values)
    err = check_finite(f"{name}_stderr", stderr)
    if not (omega.shape == y.shape == err.shape) or omega.ndim != 1:
        raise AnalysisError(f"omega, {name}, {name}_stderr: shapes {omega.shape}, {y.shape}, "
                            f"{err.shape}; allowed: three 1-D arrays of one length")
    if np.any(err <= 0):
        raise AnalysisError(f"{name}_stderr: allowed: > 0 for every point")
    order = np.argsort(omega)
    if np.unique(omega).size != omega.size:
        raise AnalysisError("omega: repeated values; allowed: distinct frequencies")
    return omega[order], y[order], err[order]


def phase_zero_resonance(omega, phase, phase_stderr, points_per_side: int = 2) -> dict:
    """The resonance of a forced response: where its phase crosses zero from above.

    omega [n] (any unit, distinct), phase [n] and phase_stderr [n] [rad] (u = |chi| F
    sin(omega t + alpha): alpha > 0 below the resonance, < 0 above it, as for a driven
    oscillator's velocity). A straight line is fitted (weighted least squares) to the
    points_per_side points on each side of the first + to - sign change in omega order;
    its zero and the zero's standard error (from the fit's covariance, inflated by
    sqrt(chi^2/dof) where the points scatter about the line more than their errors say:
    analysis.weighted_fit.goodness_of_fit) are returned with the points used and chi^2/dof.
    NaN, with the reason, where the phase does not cross zero inside the sampled range.
    """
    w, a, s = _tones_in_order(omega, phase, phase_stderr, "phase")
    down = np.flatnonzero((a[:-1] > 0) & (a[1:] <= 0))
    if down.size == 0:
        return {"omega": np.nan, "stderr": np.nan, "n_points": 0, "chi2_per_dof": np.nan,
                "status": f"the phase does not cross zero between omega {w[0]:.4g} and "
                          f"{w[-1]:.4g}"}
    i = int(down[0])
    sel = slice(max(i + 1 - points_per_side, 0), min(i + 1 + points_per_side, w.size))
    x, y, wt = w[sel], a[sel], 1.0 / s[sel] ** 2
    # y = c0 + c1 (x - x0), x0 the weighted mean, so c0 and c1 are uncorrelated
    x0 = np.sum(wt * x) / wt.sum()
    sxx = np.sum(wt * (x - x0) ** 2)
    c1 = np.sum(wt * (x - x0) * y) / sxx
    c0 = np.sum(wt * y) / wt.sum()
    zero = x0 - c0 / c1
    # delta method: d zero / d c0 = -1/c1, d zero / d c1 = c0 / c1^2
    var = (1.0 / wt.sum()) / c1**2 + (c0 / c1**2) ** 2 / sxx
    goodness = goodness_of_fit(float(np.sum(wt * (y - c0 - c1 * (x - x0)) ** 2)), x.size - 2)
    return {"omega": float(zero), "stderr": float(np.sqrt(var)) * goodness.error_scale,
            "n_points": int(x.size), "chi2_per_dof": goodness.chi2_per_dof, "status": "ok"}


def amplitude_at(omega, amplitude, amplitude_stderr, omega_at: float,
                 omega_at_stderr: float = 0.0, points_per_side: int = 2) -> dict:
    """A forced response's amplitude at one frequency between its tones (the peak: at the
    phase zero, where a driven oscillator's velocity response is largest).

    omega [n] (distinct), amplitude [n] and amplitude_stderr [n] (> 0), omega_at inside
    the sampled range, omega_at_stderr its error (units of omega). A parabola is fitted
    (weighted least squares) to the points_per_side tones on each side of omega_at and
    evaluated there; the error from the fit's covariance (inflated by sqrt(chi^2/dof) where
    the tones scatter beyond their errors) and from omega_at's error through the parabola's
    slope. Returns {amplitude, stderr, n_points, chi2_per_dof, status}: NaN, with the
    reason, where omega_at is outside the tones or fewer than 3 tones are around it.
    """
    w, a, s = _tones_in_order(omega, amplitude, amplitude_stderr, "amplitude")
    nan = {"amplitude": np.nan, "stderr": np.nan, "n_points": 0, "chi2_per_dof": np.nan}
    if not (np.isfinite(omega_at) and w[0] <= omega_at <= w[-1]):
        return {**nan, "status": f"omega {omega_at:.4g} outside the tones {w[0]:.4g}-"
                                 f"{w[-1]:.4g}"}
    i = int(np.searchsorted(w, omega_at))  # w[i-1] < omega_at <= w[i]
    sel = slice(max(i - points_per_side, 0), min(i + points_per_side, w.size))
    x, y, wt = w[sel] - omega_at, a[sel], 1.0 / s[sel] ** 2
    if x.size < 3:
        return {**nan, "status": f"{x.size} tones around omega {omega_at:.4g}; allowed: >= 3"}
    design = np.column_stack([np.ones_like(x), x, x**2])
    cov = np.linalg.inv(design.T @ (design * wt[:, None]))
    coef = cov @ (design.T @ (wt * y))
    goodness = goodness_of_fit(float(np.sum(wt * (y - design @ coef) ** 2)), x.size - 3)
    # at x = 0 the value is coef[0] and the slope coef[1]
    var = cov[0, 0] * goodness.error_scale**2 + (coef[1] * omega_at_stderr) ** 2
    return {"amplitude": float(coef[0]), "stderr": float(np.sqrt(var)),
            "n_points": int(x.size), "chi2_per_dof": goodness.chi2_per_dof, "status": "ok"}
