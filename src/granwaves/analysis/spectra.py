"""Spontaneous oscillations (docs/model.md, "Analysis"): autocorrelation, Welch PSD and fits of its
peak.

Three estimators of the spontaneous angular frequency, each named where it is reported:
  "autocorrelation_first_maximum"  the paper's: omega* = 2 pi / tau_1, tau_1 the first maximum
                                   of C(tau) after its first zero (cubic-refined);
  "gaussian_peak"                  centre of a Gaussian fitted to the top of the PSD peak
                                   (and its FWHM, the paper's coherence measure);
  "damped_oscillator_fit"          omega_0 and Q of a damped-harmonic-oscillator line shape
                                   fitted to the whole peak (uses the record more efficiently).
Uncertainties come from the delete-one-group jackknife (docs/analysis.md, "Errors"): for
the peak fits, the Welch segments of the whole record in n_blocks contiguous groups, each
fit repeated on the PSD of the other groups' segments; for the autocorrelation, the record in
n_blocks blocks, omega* repeated on the pooled autocovariance of the other blocks. Every
value is the whole record's, and every jackknife sample holds (n_blocks - 1)/n_blocks of
it, so 8 groups cost no resolution: a peak fit on 1/8 of a 60-period record would have
about 1 segment of 10 periods.

Units: time and angular frequency in the caller's units (code time, rad per code time).
D(omega) is one-sided per unit angular frequency: integral_0^inf D domega = variance.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import optimize
from scipy import signal as sps

from granwaves.analysis.blocks import Estimate, from_jackknife, from_stderr
from granwaves.analysis.series import AnalysisError, block_slices, check_series
from granwaves.contract.estimators import ACF_METHOD, GAUSSIAN_METHOD, OSCILLATOR_METHOD

# The estimators' labels (the `estimator` of their Estimates), declared in granwaves.contract.
ACF, GAUSSIAN, DHO = ACF_METHOD, GAUSSIAN_METHOD, OSCILLATOR_METHOD
LINE_SHAPES = ("velocity", "position")
# The top of the autocorrelation lobe fitted by the refining cubic: C >= this fraction of max.
REFINE_LEVEL = 0.8
# The lobe's maximum must exceed this many Bartlett standard errors of C to count as an
# oscillation (otherwise it is the noise of the estimated C around zero).
LOBE_SIGNIFICANCE = 2.0
# Welch: segments of the whole record at least this (50 % overlap), and at least one per
# jackknife group.
MIN_SEGMENTS = 8
# The Gaussian is fitted where D >= this fraction of the peak (the paper's FWHM is at 0.5).
GAUSSIAN_LEVEL = 0.5
MIN_PEAK_BINS = 5
# A coarse PSD peak this many times its lowest nonzero frequency's bin is a peak (the
# guess where the autocorrelation has none; the study's slowest peak, phi 0.74, is ~70x).
PEAK_OVER_LOWEST = 2.0
# Default Welch segment, in periods of the ACF's omega*: a peak of FWHM omega*/4 (the
# paper's) then spans 7 frequency bins, enough for the Gaussian fit of a block's noisy PSD.
SEGMENT_PERIODS = 28.0


# ---------------------------------------------------------------------- autocorrelation
def autocorrelation(signal, max_lag: int) -> np.ndarray:
    """Normalised autocorrelation C(lag) = <s(t) s(t + lag)> / <s^2>, mean removed.

    signal: [..., n_time]; max_lag: largest lag in samples (< n_time).
    Returns [..., max_lag + 1] with C[..., 0] = 1 (each lag averaged over its n - lag pairs).
    """
    s = np.asarray(signal, dtype=float)
    n = s.shape[-1]
    if not 0 < max_lag < n:
        raise AnalysisError(f"max_lag: {max_lag!r}; allowed: 0 < max_lag < {n} samples")
    s = s - s.mean(axis=-1, keepdims=True)
    spec = np.fft.rfft(s, n=2 * n, axis=-1)
    raw = np.fft.irfft(spec * np.conj(spec), n=2 * n, axis=-1)[..., : max_lag + 1]
    raw = raw / (n - np.arange(max_lag + 1))
    if np.any(raw[..., 0] <= 0):
        raise AnalysisError("signal: a series is constant; allowed: a fluctuating signal")
    return raw / raw[..., :1]


def first_maximum_after_zero(corr, lag_step: float, n_samples: int | None = None) -> float:
    """Lag tau_1 of the first maximum of C after its first zero crossing [lag_step units].

    corr: [n_lag] from autocorrelation() of a series of n_samples. The maximum of the first
    positive lobe that follows the first negative one, refined by a least-squares cubic
    over the top of that lobe (C >= REFINE_LEVEL * its maximum). AnalysisError if C has no
    such lobe within n_lag, or (n_samples given) if the lobe is below LOBE_SIGNIFICANCE
    Bartlett standard errors, sqrt((1 + 2 sum_{j<lag} C_j^2) / n_samples).
    """
    corr = np.asarray(corr, dtype=float)
    negative = np.flatnonzero(corr < 0)
    if negative.size == 0:
        raise AnalysisError("autocorrelation: no zero crossing within max_lag; allowed: a "
                            "longer max_lag or an oscillating signal")
    back_up = np.flatnonzero(corr[negative[0]:] > 0)
    if back_up.size == 0:
        raise AnalysisError("autocorrelation: C stays negative after its first zero within "
                            "max_lag (no oscillation, or max_lag too short)")
    start = negative[0] + back_up[0]
    down = np.flatnonzero(corr[start:] < 0)
    if down.size == 0:
        raise AnalysisError("autocorrelation: the lobe after the first zero is not closed "
                            "within max_lag; allowed: a longer max_lag")
    lobe = np.arange(start, start + down[0])
    peak = lobe[np.argmax(corr[lobe])]
    if n_samples is not None:
        noise = np.sqrt((1 + 2 * np.sum(corr[1:peak] ** 2)) / n_samples)
        if corr[peak] < LOBE_SIGNIFICANCE * noise:
            raise AnalysisError(f"autocorrelation: the lobe after the first zero peaks at "
                                f"C={corr[peak]:.3g}, below {LOBE_SIGNIFICANCE:g} x its noise "
                                f"{noise:.3g} ({n_samples} samples): no significant "
                                "oscillation; allowed: longer blocks (fewer blocks or a "
                                "longer record)")
    lo, hi = peak, peak
    while lo > lobe[0] and corr[lo - 1] >= REFINE_LEVEL * corr[peak]:
        lo -= 1
    while hi < lobe[-1] and corr[hi + 1] >= REFINE_LEVEL * corr[peak]:
        hi += 1
    # At least the three samples around the maximum, for a coarsely sampled lobe.
    top = np.arange(min(lo, peak - 1), max(hi, peak + 1) + 1)
    # A cubic, not a parabola: the lobe of a damped oscillation is skewed (a parabola over
    # its top 20 % puts the maximum ~0.3 % early at Q = 2).
    coef = np.polyfit(top - peak, corr[top], min(3, top.size - 1))
    roots = np.roots(np.polyder(coef))
    roots = roots[np.isreal(roots)].real
    is_max = ((roots >= top[0] - peak) & (roots <= top[-1] - peak)
              & (np.polyval(np.polyder(coef, 2), roots) < 0))
    shift = float(roots[is_max][np.argmin(np.abs(roots[is_max]))]) if is_max.any() else 0.0
    return (peak + shift) * lag_step


# ---------------------------------------------------------------------- PSD and peak fits
def welch_segments(signal, dt: float, nperseg: int, window: str = "hann"):
    """Windowed Fourier transforms of the Welch segments (50 % overlap, each segment's mean
    removed), scaled so that the mean over segments of conj(X) Y is the one-sided cross
    spectral density of x and y per unit angular frequency (scipy.signal.csd / 2 pi), and of
    |X|^2 the Welch PSD.

    signal: [..., n_time]; dt: sampling interval; nperseg: samples per segment.
    Returns (omega [n_freq] rad per time unit, X [..., n_segments, n_freq] complex).
    """
    x = np.asarray(signal, dtype=float)
    step = nperseg - nperseg // 2
    if not 2 <= nperseg <= x.shape[-1]:
        raise AnalysisError(f"nperseg: {nperseg!r}; allowed: 2 <= nperseg <= {x.shape[-1]} "
                            "samples")
    n_seg = _n_segments(x.shape[-1], nperseg)
    seg = x[..., np.arange(n_seg)[:, None] * step + np.arange(nperseg)]
    seg = seg - seg.mean(axis=-1, keepdims=True)
    win = sps.get_window(window, nperseg)
    spec = np.fft.rfft(seg * win, axis=-1) * np.sqrt(dt / (2 * np.pi * np.sum(win**2)))
    one_sided = np.full(spec.shape[-1], np.sqrt(2.0))
    one_sided[0] = 1.0
    if nperseg % 2 == 0:
        one_sided[-1] = 1.0
    return 2 * np.pi * np.fft.rfftfreq(nperseg, dt), spec * one_sided


def _n_segments(n_time: int, nperseg: int) -> int:
    """Welch segments of nperseg samples (50 % overlap) in n_time samples (0 if none)."""
    return max((n_time - nperseg) // (nperseg - nperseg // 2) + 1, 0) if nperseg >= 2 else 0


def welch_psd(signal, dt: float, nperseg: int, window: str = "hann"):
    """One-sided Welch PSD per unit angular frequency (50 % overlap, mean removed): the mean
    of the segments' |X|^2 (welch_segments; equal to scipy.signal.welch / 2 pi).

    signal: [..., n_time]; dt: sampling interval; nperseg: samples per segment.
    Returns (omega [n_freq] rad per time unit, D [..., n_freq] signal^2 per (rad/time)).
    """
    omega, spec = welch_segments(signal, dt, nperseg, window)
    return omega, np.mean(np.abs(spec) ** 2, axis=-2)


def jackknife_psds(periodograms, n_groups: int) -> np.ndarray:
    """The Welch PSD without each of n_groups contiguous groups of segments.

    periodograms: [n_segments, ...] (|X|^2 of welch_segments, or any per-segment spectra),
    n_segments >= n_groups. Returns [n_groups, ...]: row j the mean of the segments outside
    group j.
    """
    k = periodograms.shape[0]
    if not 2 <= n_groups <= k:
        raise AnalysisError(f"n_blocks: {n_groups!r} jackknife groups of {k} Welch segments; "
                            f"allowed: 2 <= n_blocks <= {k} (shorter segments or fewer groups)")
    total = periodograms.sum(axis=0)
    groups = np.array_split(np.arange(k), n_groups)
    return np.stack([(total - periodograms[g].sum(axis=0)) / (k - g.size) for g in groups])


def _peak_index(omega, psd, search):
    lo, hi = search
    inside = np.flatnonzero((omega > lo) & (omega < hi) & (omega > 0))
    if inside.size == 0:
        raise AnalysisError(f"peak search range: ({lo:.4g}, {hi:.4g}) holds no PSD bin; "
                            f"allowed: a range within (0, {omega[-1]:.4g})")
    return inside[np.argmax(psd[inside])]


@dataclass(frozen=True)
class GaussianPeak:
    """D(omega) ~ amplitude exp(-(omega - centre)^2 / (2 sigma^2)) near the peak.

    centre, fwhm = 2 sqrt(2 ln 2) sigma [rad/time]; amplitude [D units]; fit_range the
    (omega_lo, omega_hi) fitted (bins with D >= GAUSSIAN_LEVEL * peak, contiguous).
    """

    centre: float
    fwhm: float
    amplitude: float
    fit_range: tuple[float, float]


NAN_GAUSSIAN = GaussianPeak(np.nan, np.nan, np.nan, (np.nan, np.nan))


def fit_gaussian_peak(omega, psd, search=(0.0, np.inf), level: float = GAUSSIAN_LEVEL,
                      iterations: int = 3, fit_range: tuple[float, float] | None = None):
    """Fit a Gaussian to the top of the largest PSD peak inside `search` (rad/time).

    The first range is the contiguous run of bins with D >= level * (highest bin); it is then
    re-chosen as the bins where the fitted Gaussian is >= level of its own amplitude, so that
    a noisy highest bin does not set the range. fit_range (omega_lo, omega_hi) given: fit
    exactly those bins, once (the blocks of a record use the whole record's range, so that
    they differ by their noise only). A Gaussian fitted to an asymmetric peak centres near
    the midpoint of its half maxima, not exactly at its maximum.
    """
    omega = np.asarray(omega, dtype=float)
    psd = np.asarray(psd, dtype=float)
    if fit_range is not None:
        sel = np.flatnonzero((omega >= fit_range[0]) & (omega <= fit_range[1]))
        if sel.size < MIN_PEAK_BINS:
            raise AnalysisError(f"fit_range: {fit_range!r} holds {sel.size} PSD bins; "
                                f"allowed: >= {MIN_PEAK_BINS}")
        j = sel[np.argmax(psd[sel])]
        width = (omega[sel[-1]] - omega[sel[0]]) / (2 * np.sqrt(2 * np.log(1 / level)))
        return _gaussian_fit(omega, psd, sel, (psd[j], omega[j], width))
    # First range from a 3-bin running mean, so that one noisy dip does not cut the peak;
    # at least MIN_PEAK_BINS bins (the iterations then set the range from the fit itself).
    smooth = np.convolve(psd, np.ones(3) / 3, mode="same")
    i = _peak_index(omega, smooth, search)
    above = smooth >= level * smooth[i]
    lo = i
    while lo > 0 and above[lo - 1] and omega[lo - 1] > 0:
        lo -= 1
    hi = i
    while hi < omega.size - 1 and above[hi + 1]:
        hi += 1
    while hi - lo + 1 < MIN_PEAK_BINS and (lo > 1 or hi < omega.size - 1):
        lo, hi = max(lo - 1, 1), min(hi + 1, omega.size - 1)
    half_width = np.sqrt(2 * np.log(1 / level))  # in units of sigma, at `level`
    params = (psd[i], omega[i], max((omega[hi] - omega[lo]) / (2 * half_width),
                                    omega[1] - omega[0]))

    for _ in range(iterations):
        sel = np.arange(lo, hi + 1)
        if sel.size < MIN_PEAK_BINS:
            raise AnalysisError(f"PSD peak near omega={params[1]:.4g} spans {sel.size} bins "
                                f"above {level:g} of its height; allowed: >= {MIN_PEAK_BINS} "
                                "(use longer Welch segments)")
        peak = _gaussian_fit(omega, psd, sel, params)
        params = (peak.amplitude, peak.centre, peak.fwhm / (2 * np.sqrt(2 * np.log(2))))
        inside = np.flatnonzero(np.abs(omega - peak.centre) <= half_width * params[2])
        inside = inside[omega[inside] > 0]
        if inside.size == 0:
            break
        lo, hi = inside[0], inside[-1]
    return peak


def _gaussian_fit(omega, psd, sel, p0) -> GaussianPeak:
    def gauss(w, amp, centre, sig):
        return amp * np.exp(-0.5 * ((w - centre) / sig) ** 2)

    try:
        (amp, centre, sig), _ = optimize.curve_fit(gauss, omega[sel], psd[sel], p0=p0)
    except RuntimeError as err:
        raise AnalysisError(f"Gaussian fit of the PSD peak near omega={p0[1]:.4g} did not "
                            f"converge: {err}") from err
    return GaussianPeak(float(centre), float(2 * np.sqrt(2 * np.log(2)) * abs(sig)),
                        float(amp), (float(omega[sel[0]]), float(omega[sel[-1]])))


def oscillator_line(omega, amplitude, omega0, quality, baseline=0.0, line_shape="velocity"):
    """Spectrum of a noise-driven damped oscillator x'' + (omega0/Q) x' + omega0^2 x = noise.

    line_shape "velocity": D = amplitude (g w)^2 / ((w0^2 - w^2)^2 + (g w)^2) + baseline
    (the spectrum of x', peak exactly at w0, FWHM exactly g = w0/Q); "position": the spectrum
    of x, D = amplitude (g w0)^2 / ((w0^2 - w^2)^2 + (g w)^2) + baseline.
    """
    if line_shape not in LINE_SHAPES:
        raise AnalysisError(f"line_shape: {line_shape!r}; allowed: one of {list(LINE_SHAPES)}")
    omega = np.asarray(omega, dtype=float)
    g = omega0 / quality
    top = (g * omega) ** 2 if line_shape == "velocity" else (g * omega0) ** 2
    return amplitude * top / ((omega0**2 - omega**2) ** 2 + (g * omega) ** 2) + baseline


def oscillator_peak_and_fwhm(omega0, quality, line_shape="velocity"):
    """Closed-form peak position and FWHM of oscillator_line (no baseline) [rad/time].

    velocity: peak w0, FWHM g. position: peak sqrt(w0^2 - g^2/2), half maxima at
    w^2 = w_p^2 -/+ g w_d (w_d = sqrt(w0^2 - g^2/4)); NaN where a half maximum does not exist.
    """
    g = omega0 / quality
    if line_shape == "velocity":
        return float(omega0), float(g)
    wp2 = omega0**2 - g**2 / 2
    if wp2 <= 0:
        return float("nan"), float("nan")
    wd = np.sqrt(max(omega0**2 - g**2 / 4, 0.0))
    lo2, hi2 = wp2 - g * wd, wp2 + g * wd
    fwhm = np.sqrt(hi2) - np.sqrt(lo2) if lo2 > 0 else float("nan")
    return float(np.sqrt(wp2)), float(fwhm)


@dataclass(frozen=True)
class OscillatorFit:
    """Damped-oscillator fit of a PSD: omega0 [rad/time], quality Q, amplitude and baseline
    [D units], the line's own peak and FWHM, and the fitted range (omega_lo, omega_hi)."""

    omega0: float
    quality: float
    amplitude: float
    baseline: float
    peak: float
    fwhm: float
    line_shape: str
    fit_range: tuple[float, float]


def nan_oscillator(line_shape: str) -> OscillatorFit:
    """The OscillatorFit of a failed fit: every number NaN."""
    return OscillatorFit(*(6 * [np.nan]), line_shape, (np.nan, np.nan))


def fit_oscillator_peak(omega, psd, guess_centre: float, guess_fwhm: float,
                        line_shape: str = "velocity", fit_max: float = 3.0):
    """Fit oscillator_line to log D over 0 < omega <= fit_max * guess_centre.

    Welch estimates have a constant relative scatter, hence equal weights in log D.
    guess_centre, guess_fwhm: starting point (e.g. from fit_gaussian_peak) [rad/time].
    """
    omega = np.asarray(omega, dtype=float)
    psd = np.asarray(psd, dtype=float)
    sel = (omega > 0) & (omega <= fit_max * guess_centre) & (psd > 0)
    if sel.sum() < 8:
        raise AnalysisError(f"damped-oscillator fit: {int(sel.sum())} PSD bins below "
                            f"{fit_max:g} x {guess_centre:.4g}; allowed: >= 8 (longer segments)")
    x, logy = omega[sel], np.log(psd[sel])
    q0 = max(guess_centre / guess_fwhm, 0.3)
    p0 = np.array([np.log(psd[sel].max()), np.log(guess_centre), np.log(q0),
                   np.log(psd[sel].min() * 1e-2)])

    def resid(p):
        # clipped: a trial step of the optimiser may wander far in log space
        amp, w0, q, base = np.exp(np.clip(p, -300.0, 300.0))
        return np.log(oscillator_line(x, amp, w0, q, base, line_shape)) - logy

    sol = optimize.least_squares(resid, p0, method="lm")
    if not sol.success:
        raise AnalysisError(f"damped-oscillator fit did not converge: {sol.message}")
    amp, w0, q, base = (float(v) for v in np.exp(sol.x))
    if not all(0 < v < np.inf for v in (amp, w0, q)):
        # a noise spectrum with no peak sends the line's parameters to 0 or infinity
        raise AnalysisError(f"damped-oscillator fit: no finite line (omega0={w0:.3g}, "
                            f"Q={q:.3g}); allowed: a spectrum with a peak")
    peak, fwhm = oscillator_peak_and_fwhm(w0, q, line_shape)
    return OscillatorFit(w0, q, amp, base, peak, fwhm, line_shape, (float(x[0]), float(x[-1])))


# ---------------------------------------------------------------------- whole analysis
@dataclass(frozen=True)
class SpontaneousSpectrum:
    """Everything measured on one spontaneous record; every frequency names its estimator.

    lag [n_lag] (time units) and autocorrelation [n_lag] of the whole record; omega [n_freq]
    and psd [n_freq] (Welch over the whole record); the Estimates (jackknife uncertainties):
    omega_star (ACF), gaussian_centre, gaussian_fwhm, oscillator_omega0, oscillator_quality,
    oscillator_fwhm; the whole-record fits; and the settings used.
    """

    lag: np.ndarray
    autocorrelation: np.ndarray
    omega: np.ndarray
    psd: np.ndarray
    omega_star: Estimate
    gaussian_centre: Estimate
    gaussian_fwhm: Estimate
    oscillator_omega0: Estimate
    oscillator_quality: Estimate
    oscillator_fwhm: Estimate
    gaussian: GaussianPeak
    oscillator: OscillatorFit
    settings: dict = field(default_factory=dict)


def _acf_omega_star(corr, block_corr, block_var, dt, n_samples, block_len, unit):
    """(Estimate, status) of the autocorrelation estimator, its error by the delete-one-block
    jackknife: omega* of the record without block k, from the pooled autocovariance of the
    other blocks, C_(k) = sum_{b != k} var_b C_b / sum_{b != k} var_b. A lone block's lobe
    can drown in noise where three quarters of the record still hold a clear one (the
    paper cell at phi 0.78-0.79, Q ~ 1.3, 200-strain blocks). A record, or a jackknife
    sample, whose first lobe after zero is not significant gives NaN with its reason in
    status, not a number: the spectral estimators still apply."""
    nan = float("nan")
    n_blocks = len(block_corr)
    try:
        full = 2 * np.pi / first_maximum_after_zero(corr, dt, n_samples)
    except AnalysisError as err:
        return from_stderr(nan, nan, n_blocks, ACF, unit), f"whole record: {err}"
    values, problems = [], []
    weighted = block_corr * block_var[:, None]
    for k in range(n_blocks):
        rest = np.arange(n_blocks) != k
        pooled = weighted[rest].sum(axis=0) / block_var[rest].sum()
        try:
            values.append(2 * np.pi / first_maximum_after_zero(pooled, dt,
                                                                 (n_blocks - 1) * block_len))
        except AnalysisError as err:
            values.append(nan)
            problems.append(f"record without block {k}: {err}")
    return from_jackknife(full, values, ACF, unit), "; ".join(problems) or "ok"


def _psd_peak_guess(signal, dt) -> float:
    """Angular frequency of the highest bin of a coarse Welch PSD (segments of 1/16 record),
    the starting point when the autocorrelation gives none; AnalysisError if that bin is not
    PEAK_OVER_LOWEST x the lowest nonzero frequency's (no peak: a flat or falling spectrum
    whose noise, +-20 % over 31 segments, makes a bump)."""
    omega, psd = welch_psd(signal, dt, max(signal.shape[-1] // 16, 16))
    if psd.ndim > 1:  # quadratures: their mean PSD
        psd = psd.mean(axis=0)
    i = 1 + int(np.argmax(psd[1:]))
    if i == 1 or psd[i] < PEAK_OVER_LOWEST * psd[1]:
        raise AnalysisError("signal: no spectral peak (the PSD's highest bin is not "
                            f"{PEAK_OVER_LOWEST:g} x its lowest frequency's, "
                            f"{omega[1]:.4g}) and no significant autocorrelation "
                            "lobe; allowed: an oscillating signal or a longer record")
    return float(omega[i])


def _pooled_autocorrelation(signal, max_lag: int) -> tuple[np.ndarray, np.ndarray]:
    """The autocorrelation of the quadratures of one mode, signal [..., n_quadrature,
    n_time], pooled as one record: (sum_q var_q C_q / sum_q var_q [..., n_lag], the mean
    variance [...]) (the normalised autocovariance summed over the quadratures)."""
    var = signal.var(axis=-1)
    corr = autocorrelation(signal, max_lag)
    return (np.sum(corr * var[..., None], axis=-2) / var.sum(axis=-1)[..., None],
            var.mean(axis=-1))


def analyse_spontaneous(time, signal, n_blocks: int = 8,
                        segment_periods: float | None = None,
                        nperseg: int | None = None, window: str = "hann",
                        line_shape: str = "velocity", max_lag: int | None = None,
                        unit: str = "rad per time",
                        require_peak_fits: bool = True) -> SpontaneousSpectrum:
    """The spontaneous-oscillation analysis of one series u(t).

    time: [n_time] uniform; signal: [n_time], or [n_quadrature, n_time] the quadratures of
    one mode (the sin and cos projections of a periodic cell's mode n: one record of the
    complex amplitude): their autocorrelations pooled (variance-weighted), each Welch
    segment's periodogram their mean, so that every jackknife group holds every quadrature
    over the same span (the ACF's significance is judged on n_time samples, as one
    quadrature's: conservative). n_blocks: jackknife groups for the errors
    (module docstring; n_blocks - 1 dof). nperseg: Welch segment length in samples; None:
    segment_periods periods of the ACF's omega* (of the coarse PSD peak where the ACF gives
    none: see settings "autocorrelation_status"); segment_periods None: SEGMENT_PERIODS,
    shortened if needed so that the record holds max(MIN_SEGMENTS, n_blocks) segments (an
    explicit segment_periods or nperseg that does not fit is an error). max_lag: ACF lags in
    samples; None: a sixteenth of the record, at most half a block.
    require_peak_fits False: a Gaussian or oscillator fit that fails (whole record or a block)
    gives NaN estimates instead of an AnalysisError, with the reasons in settings
    "peak_fit_status" (the ACF's omega* does not need them).
    """
    time, signal, dt = check_series(time, signal)
    if signal.ndim not in (1, 2) or (signal.ndim == 2 and signal.shape[0] < 2):
        raise AnalysisError(f"signal: shape {signal.shape}; allowed: one series [n_time], or "
                            ">= 2 quadratures of one mode [n_quadrature, n_time]")
    quadratures = signal.ndim == 2
    n_time = signal.shape[-1]
    blocks = block_slices(n_time, n_blocks, 64, "the autocorrelation")
    block_len = blocks[0].stop
    max_lag = min(n_time // 16, block_len // 2) if max_lag is None else int(max_lag)
    if quadratures:
        corr, _ = _pooled_autocorrelation(signal, max_lag)
        block_corr, block_var = _pooled_autocorrelation(
            np.stack([signal[:, b] for b in blocks]), max_lag)
    else:
        corr = autocorrelation(signal, max_lag)
        block_signal = np.stack([signal[b] for b in blocks])
        block_corr, block_var = autocorrelation(block_signal, max_lag), block_signal.var(axis=1)
    omega_star, acf_status = _acf_omega_star(corr, block_corr, block_var, dt, n_time,
                                             block_len, unit)
    guess = omega_star.value if np.isfinite(omega_star.value) else _psd_peak_guess(signal, dt)

    min_segments = max(MIN_SEGMENTS, n_blocks)
    longest = 2 * n_time // (min_segments + 1)
    while longest > 2 and _n_segments(n_time, longest) < min_segments:
        longest -= 1
    if nperseg is None:
        periods = SEGMENT_PERIODS if segment_periods is None else segment_periods
        nperseg = int(round(periods * 2 * np.pi / (guess * dt)))
        if segment_periods is None:  # the default is shortened to fit the record
            nperseg = min(nperseg, longest)
    n_segments = _n_segments(n_time, nperseg)
    if n_segments < min_segments:
        raise AnalysisError(f"nperseg: {nperseg} (segment_periods={segment_periods}) gives "
                            f"{max(n_segments, 0)} Welch segments of the {n_time}-sample "
                            f"record; allowed: >= {min_segments} segments, i.e. nperseg <= "
                            f"{longest} (shorter segments, fewer jackknife groups or a longer "
                            "record)")
    search = (guess / 4, 4 * guess)
    omega, segments = welch_segments(signal, dt, nperseg, window)
    periodograms = np.abs(segments) ** 2
    if quadratures:  # one periodogram per segment: the quadratures' mean over the same span
        periodograms = periodograms.mean(axis=0)
    psd = periodograms.mean(axis=0)
    jack_psd = jackknife_psds(periodograms, n_blocks)
    failures: list[str] = []

    def fit(what, fitter, *args, **kwargs):
        try:
            return fitter(*args, **kwargs)
        except AnalysisError as err:
            if require_peak_fits:
                raise
            failures.append(f"{what}: {err}")
            return None

    gauss = fit("whole record", fit_gaussian_peak, omega, psd, search) or NAN_GAUSSIAN
    block_gauss = [fit(f"record without group {i}", fit_gaussian_peak, omega, p,
                       fit_range=gauss.fit_range)
                   if np.isfinite(gauss.centre) else None for i, p in enumerate(jack_psd)]
    block_gauss = [g or NAN_GAUSSIAN for g in block_gauss]
    # Without a Gaussian the oscillator starts from the ACF's omega* and the paper's FWHM
    # of about omega*/4.
    start = (gauss.centre, gauss.fwhm) if np.isfinite(gauss.centre) else (guess, guess / 4)
    osc = fit("whole record", fit_oscillator_peak, omega, psd, *start,
              line_shape) or nan_oscillator(line_shape)
    block_osc = [fit(f"record without group {i}", fit_oscillator_peak, omega, p, *start,
                     line_shape) or nan_oscillator(line_shape) for i, p in enumerate(jack_psd)]

    def est(full, jackknife, name, u=unit):
        return from_jackknife(full, jackknife, name, u)

    settings = {"n_blocks": n_blocks, "block_samples": block_len, "sampling_interval": dt,
                "welch_segments": n_segments,
                "error_method": "delete-one-group jackknife: Welch segments in n_blocks "
                                "groups (peak fits), record in n_blocks blocks (ACF)",
                "max_lag": max_lag, "welch_window": window, "welch_nperseg": nperseg,
                "welch_noverlap": nperseg // 2, "welch_segment_duration": nperseg * dt,
                "frequency_resolution": 2 * np.pi / (nperseg * dt),
                "gaussian_level": GAUSSIAN_LEVEL, "line_shape": line_shape,
                "peak_search_range": search, "autocorrelation_status": acf_status,
                "peak_fit_status": "; ".join(failures) or "ok"}
    return SpontaneousSpectrum(
        lag=np.arange(max_lag + 1) * dt, autocorrelation=corr, omega=omega, psd=psd,
        omega_star=omega_star,
        gaussian_centre=est(gauss.centre, [g.centre for g in block_gauss], GAUSSIAN),
        gaussian_fwhm=est(gauss.fwhm, [g.fwhm for g in block_gauss], GAUSSIAN),
        oscillator_omega0=est(osc.omega0, [o.omega0 for o in block_osc], DHO),
        oscillator_quality=est(osc.quality, [o.quality for o in block_osc], DHO, "1"),
        oscillator_fwhm=est(osc.fwhm, [o.fwhm for o in block_osc], DHO),
        gaussian=gauss, oscillator=osc, settings=settings)
