"""Spontaneous-oscillation estimators on a noise-driven damped oscillator (docs/analysis.md,
"Validation").

The exact targets are computed here from the oscillator's analytic autocorrelation and
spectrum, independently of the package: for Q = 2 the autocorrelation's first maximum and
the spectral peak differ from omega0 by several per cent, so an estimator that returned
omega0 (or the other estimator's value) fails.
"""

import numpy as np
import pytest
from scipy import optimize

from granwaves.analysis.series import AnalysisError
from granwaves.analysis.spectra import (
    ACF,
    DHO,
    GAUSSIAN,
    analyse_spontaneous,
    autocorrelation,
    first_maximum_after_zero,
    oscillator_peak_and_fwhm,
)
from granwaves.analysis.synthetic import damped_oscillator_noise

OMEGA_RTOL = 0.03        # docs/analysis.md, "Validation": omega* and spectral peak within 3 %
FWHM_RTOL = 0.15         # docs/analysis.md, "Validation": FWHM within 15 %
QUALITY_RTOL = 0.15
ERROR_BAR_SIGMAS = 5.0   # |estimate - exact| within this many block standard errors ...
DHO_SYSTEMATIC_RTOL = 0.005  # ... plus, for the oscillator fit, its ~0.15 % bias (Hann window
                             # smoothing, log fit), many sigma in this 4e4-period record
SAMPLES_PER_PERIOD = 50
N_TIME = 2**21           # ~4e4 periods of omega0: the Gaussian FWHM scatters ~4 %


def exact_acf_maximum(omega0, q, line_shape):
    """First maximum of the analytic autocorrelation after its first zero -> 2 pi / tau."""
    g = omega0 / q
    wd = np.sqrt(omega0**2 - g**2 / 4)
    sign = 1.0 if line_shape == "position" else -1.0

    def neg_c(tau):
        return -np.exp(-g * tau / 2) * (np.cos(wd * tau) + sign * g / (2 * wd)
                                        * np.sin(wd * tau))

    res = optimize.minimize_scalar(neg_c, bounds=(np.pi / wd, 3 * np.pi / wd),
                                   method="bounded", options={"xatol": 1e-10})
    return 2 * np.pi / res.x


def exact_peak_and_fwhm(omega0, q, line_shape, midpoint=False):
    """Peak and FWHM of the analytic spectrum, on a fine grid (midpoint=True: also the
    midpoint of the half maxima, where a symmetric Gaussian fit centres)."""
    w = np.linspace(1e-4, 4 * omega0, 400_001)
    g = omega0 / q
    top = (g * w) ** 2 if line_shape == "velocity" else (g * omega0) ** 2
    s = top / ((omega0**2 - w**2) ** 2 + (g * w) ** 2)
    above = w[s >= s.max() / 2]
    out = (w[np.argmax(s)], above[-1] - above[0])
    return out + (0.5 * (above[0] + above[-1]),) if midpoint else out


CASES = [("velocity", 2.0), ("velocity", 4.0), ("position", 2.0), ("position", 4.0)]


@pytest.fixture(scope="module", params=CASES, ids=[f"{k}-Q{q:g}" for k, q in CASES])
def analysed(request):
    line_shape, q = request.param
    omega0 = 1.3
    dt = 2 * np.pi / (omega0 * SAMPLES_PER_PERIOD)
    rng = np.random.default_rng(12345)
    x = damped_oscillator_noise(rng, N_TIME, dt, omega0, q, line_shape)
    res = analyse_spontaneous(np.arange(N_TIME) * dt, x, n_blocks=8, segment_periods=32,
                              line_shape=line_shape)
    return line_shape, omega0, q, res


def test_targets_differ_from_omega0():
    """The test can tell the estimators apart: at Q = 2 the targets are > 3 % from omega0."""
    assert abs(exact_acf_maximum(1.0, 2.0, "velocity") - 1.0) > OMEGA_RTOL
    assert abs(exact_peak_and_fwhm(1.0, 2.0, "position")[0] - 1.0) > OMEGA_RTOL


def test_autocorrelation_first_maximum(analysed):
    line_shape, omega0, q, res = analysed
    exact = exact_acf_maximum(omega0, q, line_shape)
    assert res.omega_star.estimator == ACF
    assert res.omega_star.value == pytest.approx(exact, rel=OMEGA_RTOL)
    assert abs(res.omega_star.value - exact) < ERROR_BAR_SIGMAS * res.omega_star.stderr


def test_spectral_peak_and_fwhm(analysed):
    """The damped-oscillator fit finds the spectral peak; the Gaussian (symmetric) centres at
    the midpoint of the half maxima, which for Q = 2 lies ~3 % from the peak."""
    line_shape, omega0, q, res = analysed
    peak, fwhm, midpoint = exact_peak_and_fwhm(omega0, q, line_shape, midpoint=True)
    assert res.oscillator.peak == pytest.approx(peak, rel=OMEGA_RTOL)
    assert res.oscillator_fwhm.value == pytest.approx(fwhm, rel=FWHM_RTOL)
    assert res.gaussian_centre.estimator == GAUSSIAN
    assert res.gaussian_centre.value == pytest.approx(midpoint, rel=OMEGA_RTOL)
    assert res.gaussian_fwhm.value == pytest.approx(fwhm, rel=FWHM_RTOL)


def test_oscillator_fit_returns_omega0_and_q(analysed):
    line_shape, omega0, q, res = analysed
    assert res.oscillator_omega0.estimator == DHO
    assert res.oscillator_omega0.value == pytest.approx(omega0, rel=OMEGA_RTOL)
    assert abs(res.oscillator_omega0.value - omega0) < (
        ERROR_BAR_SIGMAS * res.oscillator_omega0.stderr + DHO_SYSTEMATIC_RTOL * omega0)
    assert res.oscillator_quality.value == pytest.approx(q, rel=QUALITY_RTOL)


def test_settings_recorded(analysed):
    *_, res = analysed
    s = res.settings
    assert s["welch_window"] == "hann" and s["welch_nperseg"] > 0
    assert s["frequency_resolution"] == pytest.approx(2 * np.pi / s["welch_segment_duration"])


@pytest.mark.parametrize("line_shape", ["velocity", "position"])
@pytest.mark.parametrize("q", [1.5, 2.0, 10.0])
def test_closed_form_peak_and_fwhm(line_shape, q):
    peak, fwhm = oscillator_peak_and_fwhm(1.0, q, line_shape)
    grid_peak, grid_fwhm = exact_peak_and_fwhm(1.0, q, line_shape)
    assert peak == pytest.approx(grid_peak, abs=2e-5)
    assert fwhm == pytest.approx(grid_fwhm, abs=2e-5)


def test_closed_form_fwhm_undefined_without_lower_half_maximum():
    """Position spectrum at Q = 0.9: D(0) is above half the peak, no lower half maximum."""
    assert np.isnan(oscillator_peak_and_fwhm(1.0, 0.9, "position")[1])


def test_autocorrelation_of_a_cosine():
    """C of cos(w t) is cos(w tau); its first maximum after zero is one period."""
    dt, period = 0.01, 1.7
    t = np.arange(20000) * dt
    c = autocorrelation(np.cos(2 * np.pi * t / period), 600)
    assert c[0] == 1.0
    assert first_maximum_after_zero(c, dt) == pytest.approx(period, rel=1e-3)


def _series(n=4096, dt=0.1):
    rng = np.random.default_rng(0)
    return np.arange(n) * dt, damped_oscillator_noise(rng, n, dt, 1.0, 4.0)


def test_bad_input_nan():
    t, x = _series()
    x[100] = np.nan
    with pytest.raises(AnalysisError, match=r"signal: 1 non-finite value.*index \(100,\)"):
        analyse_spontaneous(t, x)


@pytest.mark.parametrize("n_blocks, match", [
    (400, r"n_blocks: 400 blocks .* needs >= 64 per block"),
    (1, r"n_blocks: 1; allowed: an integer >= 2"),
    (2, r"gives 3 Welch segments .* allowed: >= 8 segments"),
])
def test_bad_input_too_short_for_blocks(n_blocks, match):
    t, x = _series()
    with pytest.raises(AnalysisError, match=match):
        analyse_spontaneous(t, x, n_blocks=n_blocks, segment_periods=32)


def test_bad_input_nonuniform_time_and_length():
    t, x = _series()
    t2 = t.copy()
    t2[10:] += 0.05
    with pytest.raises(AnalysisError, match="time: sampling interval"):
        analyse_spontaneous(t2, x)
    with pytest.raises(AnalysisError, match="equal lengths"):
        analyse_spontaneous(t, x[:-1])


def test_no_oscillation_is_said():
    """An overdamped (Q = 0.3) position signal has no positive lobe after the first zero."""
    dt, n = 0.05, 2**15
    x = damped_oscillator_noise(np.random.default_rng(1), n, dt, 1.0, 0.3, "position")
    with pytest.raises(AnalysisError, match="no spectral peak"):
        analyse_spontaneous(np.arange(n) * dt, x)


def test_jackknife_error_of_omega_star_matches_its_scatter():
    """Q = 1.3 (about the paper cell's peak), 4 blocks of ~160 periods: over 20 realisations
    the delete-one-block jackknife errors match the actual scatter of omega* (measured:
    mean error 0.75 x the scatter; 0.89 is the mean of an exact 3-dof standard error), and
    the estimator's bias stays a fraction of the 5 % budget (measured -2.2 %)."""
    dt, n, n_real = 2 * np.pi / 50, 2**15, 20
    exact = exact_acf_maximum(1.0, 1.3, "velocity")
    values, errors = [], []
    for seed in range(n_real):
        x = damped_oscillator_noise(np.random.default_rng(100 + seed), n, dt, 1.0, 1.3)
        res = analyse_spontaneous(np.arange(n) * dt, x, n_blocks=4, segment_periods=16,
                                  require_peak_fits=False)
        assert res.settings["autocorrelation_status"] == "ok"
        values.append(res.omega_star.value)
        errors.append(res.omega_star.stderr)
    scatter = np.std(values, ddof=1)
    assert 0.5 < np.mean(errors) / scatter < 1.5
    assert abs(np.mean(values) - exact) < 0.04 * exact


def test_insignificant_autocorrelation_lobe_gives_nan_not_a_number():
    """Q = 1 over a short record: even the whole record's lobe is in the noise of C, so
    omega* from the autocorrelation is NaN with its reason, not a number."""
    dt, n = 2 * np.pi / 50, 2**11
    x = damped_oscillator_noise(np.random.default_rng(4), n, dt, 1.0, 1.0)
    res = analyse_spontaneous(np.arange(n) * dt, x, n_blocks=4, nperseg=128,
                              require_peak_fits=False)
    assert np.isnan(res.omega_star.value) and np.isnan(res.omega_star.stderr)
    assert "no significant oscillation" in res.settings["autocorrelation_status"]


def test_failed_peak_fits_are_nan_with_their_reason_when_not_required():
    """A sharp peak (Q = 10) at 3-period Welch segments spans too few bins for the Gaussian:
    by default that is an AnalysisError; with require_peak_fits=False the Gaussian estimates
    are NaN with the reason, and the ACF's omega*, which needs no fit, is still measured."""
    dt, n = 2 * np.pi / 50, 2**16
    x = damped_oscillator_noise(np.random.default_rng(7), n, dt, 1.0, 10.0)
    t = np.arange(n) * dt
    with pytest.raises(AnalysisError, match="bins"):
        analyse_spontaneous(t, x, n_blocks=4, segment_periods=3)
    res = analyse_spontaneous(t, x, n_blocks=4, segment_periods=3, require_peak_fits=False)
    assert np.isnan(res.gaussian_centre.value) and np.isnan(res.gaussian_fwhm.stderr)
    assert "whole record" in res.settings["peak_fit_status"]
    assert "bins" in res.settings["peak_fit_status"]
    assert res.omega_star.value == pytest.approx(exact_acf_maximum(1.0, 10.0, "velocity"),
                                                 rel=OMEGA_RTOL)
    # 80-period segments: FWHM = omega0 / Q spans 8 bins
    ok = analyse_spontaneous(t, x, n_blocks=4, segment_periods=80, require_peak_fits=False)
    assert ok.settings["peak_fit_status"] == "ok"
    assert ok.gaussian_centre.value == pytest.approx(1.0, rel=OMEGA_RTOL)
