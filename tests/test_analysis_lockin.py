"""Lock-in amplifier: convention, coverage of its 95 % intervals at SNR 0.3, two tones
without cross-talk, linearity check, bad input (docs/analysis.md, "Validation")."""

import math

import numpy as np
import pytest

from granwaves.analysis.lockin import linearity_check, lockin
from granwaves.analysis.series import AnalysisError

EXACT_ATOL = 1e-9
N_TRIALS = 200                 # docs/analysis.md, "Validation": >= 100 seeded trials
COVERAGE_RANGE = (0.88, 0.99)  # docs/analysis.md, "Validation": the 95 % intervals contain the
                               # truth this often
SNR = 0.3                      # tone amplitude / noise rms
CROSSTALK_SIGMAS = 0.1         # change of tone 1 when tone 2 is added, in stderr of tone 1
DT = 0.05
TIME_OFFSET = 13.1             # record_start_time: the forcing is sin(omega (t + offset))


def _time(n):
    return np.arange(n) * DT


def wrap(angle):
    return np.angle(np.exp(1j * np.asarray(angle)))


@pytest.mark.parametrize("omega, alpha", [(2.3, 0.7), (0.91, -2.9), (5.0, np.pi / 2)])
def test_convention_noise_free(omega, alpha):
    """u = A sin(omega (t + offset) + alpha) gives |chi| = A / F and phase alpha exactly."""
    t = _time(8000)
    amp, force = 0.37, 2.5
    u = amp * np.sin(omega * (t + TIME_OFFSET) + alpha)
    res = lockin(t, u, [omega], n_blocks=4, forcing_density=force, time_offset=TIME_OFFSET)
    assert res.chi_amplitude.value[0] == pytest.approx(amp / force, abs=EXACT_ATOL)
    assert wrap(res.phase.value[0] - alpha) == pytest.approx(0.0, abs=EXACT_ATOL)
    assert res.periods_per_block[0] == pytest.approx(2000 * DT * omega / (2 * np.pi))


@pytest.fixture(scope="module")
def trials():
    """N_TRIALS records of one tone in white noise at SNR 0.3, analysed in one call."""
    rng = np.random.default_rng(2026)
    t = _time(20_000)
    omega, amp, alpha = 2.3, 1.0, 0.7
    noise = rng.standard_normal((N_TRIALS, t.size)) * amp / SNR
    u = amp * np.sin(omega * (t + TIME_OFFSET) + alpha) + noise
    return amp, alpha, lockin(t, u, [omega], n_blocks=5, time_offset=TIME_OFFSET)


def test_coverage_of_95_percent_intervals(trials):
    amp, alpha, res = trials
    a, p = res.chi_amplitude, res.phase
    assert a.confidence == 0.95 and a.n_blocks == 5  # Student-t with 4 dof
    inside_amp = (a.ci_low[:, 0] <= amp) & (amp <= a.ci_high[:, 0])
    inside_phase = np.abs(wrap(p.value[:, 0] - alpha)) <= (p.ci_high - p.value)[:, 0]
    for coverage in (inside_amp.mean(), inside_phase.mean()):
        assert COVERAGE_RANGE[0] <= coverage <= COVERAGE_RANGE[1], coverage


def test_normal_quantile_would_undercover(trials):
    """With 5 blocks, +-1.96 stderr (instead of Student-t) covers visibly less."""
    amp, _, res = trials
    a = res.chi_amplitude
    normal = np.mean(np.abs(a.value[:, 0] - amp) <= 1.96 * a.stderr[:, 0])
    student = np.mean((a.ci_low[:, 0] <= amp) & (amp <= a.ci_high[:, 0]))
    assert normal < student


def test_two_tones_without_crosstalk():
    """A tone 20x stronger at 1.37 omega leaves tone 1 unchanged (to 0.1 stderr), although
    single-tone demodulation over the same window would leak far more than the noise."""
    rng = np.random.default_rng(7)
    t = _time(12_000)
    w1, w2, w_empty = 1.1, 1.1 * 1.37, 2.9
    noise = rng.standard_normal(t.size) * 1.0
    tone1 = 0.3 * np.sin(w1 * (t + TIME_OFFSET) + 0.4)
    tone2 = 6.0 * np.sin(w2 * (t + TIME_OFFSET) - 1.2)
    tones = [w1, w2, w_empty]
    alone = lockin(t, tone1 + noise, tones, n_blocks=6, time_offset=TIME_OFFSET)
    both = lockin(t, tone1 + tone2 + noise, tones, n_blocks=6, time_offset=TIME_OFFSET)
    se1 = np.hypot(both.amplitude_stderr_real[0], both.amplitude_stderr_imag[0])
    assert abs(both.amplitude[0] - alone.amplitude[0]) < CROSSTALK_SIGMAS * se1
    assert abs(both.chi_amplitude.value[0] - 0.3) < 3 * both.chi_amplitude.stderr[0]
    assert abs(both.chi_amplitude.value[1] - 6.0) < 3 * both.chi_amplitude.stderr[1]
    # the empty frequency: consistent with zero
    assert abs(both.amplitude[2].real) < 3 * both.amplitude_stderr_real[2]
    assert abs(both.amplitude[2].imag) < 3 * both.amplitude_stderr_imag[2]
    # the setup discriminates: naive (2/N) sum u exp(-i w1 t) over the first block's window
    n_win = t.size // 6
    tw = t[:n_win] + TIME_OFFSET
    leak = abs(2 / n_win * np.sum(tone2[:n_win] * np.exp(-1j * w1 * tw)))
    assert leak > 3 * se1 * np.sqrt(6)  # > 3 stderr of a single block


def test_whole_block_used_at_a_fraction_of_a_period():
    """Blocks of 1.5 periods: the joint fit over the whole block gives the white-noise
    error of all its samples, sqrt(2 / n) sigma per quadrature (within 10 %), not the
    sqrt(1.5) larger error of one whole period, and an unbiased amplitude."""
    rng = np.random.default_rng(11)
    omega, amp, sigma, n_blocks = 1.3, 1.0, 2.0, 40
    n = int(round(n_blocks * 1.5 * 2 * np.pi / (omega * DT)))
    t = _time(n)
    u = amp * np.sin(omega * (t + TIME_OFFSET) + 0.3) + sigma * rng.standard_normal((400, n))
    res = lockin(t, u, [omega], n_blocks=n_blocks, time_offset=TIME_OFFSET)
    assert res.periods_per_block[0] == pytest.approx(1.5, rel=1e-3)
    white = sigma * np.sqrt(2 / n)
    quadrature = np.sqrt((res.amplitude_stderr_real**2 + res.amplitude_stderr_imag**2) / 2)
    assert np.mean(quadrature) == pytest.approx(white, rel=0.10)
    spread = np.std(res.chi_amplitude.value[:, 0])
    assert np.mean(res.chi_amplitude.value) == pytest.approx(amp, abs=3 * spread / 20)


def test_vectorised_over_leading_axes():
    t = _time(4000)
    u = np.stack([np.sin(1.5 * t), 2 * np.cos(1.5 * t)])[:, None, :] * np.ones((1, 3, 1))
    res = lockin(t, u, [1.5], n_blocks=4)
    assert res.amplitude.shape == (2, 3, 1)
    assert res.chi_amplitude.value[1, 2, 0] == pytest.approx(2.0, abs=EXACT_ATOL)
    assert res.phase.value[1, 0, 0] == pytest.approx(np.pi / 2, abs=EXACT_ATOL)


def test_linearity_check():
    f = np.array([0.5, 1.0, 2.0])
    err = np.full(3, 0.02)
    rng = np.random.default_rng(3)
    linear = (0.8 - 0.3j) + (rng.standard_normal(3) + 1j * rng.standard_normal(3)) * 0.02
    out = linearity_check(f, linear, err, err)
    assert out["linear"] and out["dof"] == 4
    softening = linear * np.array([1.0, 0.9, 0.8])  # |chi| drops 20 % at twice the force
    assert not linearity_check(f, softening, err, err)["linear"]


@pytest.mark.parametrize("omega, n_blocks, match", [
    (0.01, 4, r"angular_frequency: 0.01 has period .* longer than a block"),
    (200.0, 4, r"angular_frequency: 200 has period .* < 4 samples"),
    (-1.0, 4, r"angular_frequencies: .*allowed: one or more numbers > 0"),
    (1.0, 5000, r"n_blocks: 5000 blocks"),
])
def test_bad_input(omega, n_blocks, match):
    t = _time(4000)
    with pytest.raises(AnalysisError, match=match):
        lockin(t, np.sin(t), [omega], n_blocks=n_blocks)


def test_bad_input_nan_and_repeated_tone():
    t = _time(4000)
    u = np.sin(t)
    u[7] = np.inf
    with pytest.raises(AnalysisError, match=r"signal: 1 non-finite"):
        lockin(t, u, [1.0])
    with pytest.raises(AnalysisError, match="repeats a tone"):
        lockin(t, np.sin(t), [1.0, 1.0])
    with pytest.raises(AnalysisError, match=">= 2 distinct amplitudes"):
        linearity_check([1.0], [1.0 + 0j], [0.1], [0.1])


def test_phase_zero_resonance_of_a_driven_oscillator():
    """The velocity of x'' + g x' + w0^2 x = F sin(w t) is in phase with the force at w0
    exactly: tan(alpha) = (w0^2 - w^2) / (g w). With noisy phases the estimated resonance
    lies within its error bars (3 sigma), and the error bar scales with the noise. A straight
    line through four points of the arctan misses them by more than phase errors of 0.01-0.02
    rad: chi^2/dof > 1 says so and the error is widened to cover the line's own bias."""
    from granwaves.analysis.lockin import phase_zero_resonance

    w0, gamma = 1.3, 0.5
    omega = w0 * np.array([0.4, 0.55, 0.7, 0.84, 0.97, 1.09, 1.21, 1.35, 1.61, 1.83, 2.07])
    exact = np.arctan2(w0**2 - omega**2, gamma * omega)
    clean = phase_zero_resonance(omega, exact, np.full(omega.size, 0.01))
    assert clean["omega"] == pytest.approx(w0, rel=0.02)   # a line through a smooth arctan
    assert clean["chi2_per_dof"] > 1
    assert abs(clean["omega"] - w0) < 3 * clean["stderr"]
    z = np.random.default_rng(3).standard_normal(omega.size)
    errs = []
    for noise in (0.02, 0.08):
        res = phase_zero_resonance(omega, exact + noise * z,
                                   np.full(omega.size, noise))
        assert res["status"] == "ok" and res["n_points"] == 4
        assert abs(res["omega"] - w0) < 3 * res["stderr"] + 0.02 * w0
        errs.append((res["stderr"], res["chi2_per_dof"]))
    # at 0.08 rad the noise dominates the line's misfit: no inflation, error ~ 4x that of the
    # errors as given at 0.02 (the misfit inflates the latter)
    assert errs[1][1] <= 1 < errs[0][1]
    assert errs[1][0] == pytest.approx(4 * errs[0][0] / math.sqrt(errs[0][1]), rel=0.15)


def test_phase_zero_resonance_outside_the_range_is_nan_with_reason():
    from granwaves.analysis.lockin import phase_zero_resonance

    res = phase_zero_resonance([1.0, 2.0, 3.0], [0.9, 0.5, 0.2], [0.1, 0.1, 0.1])
    assert np.isnan(res["omega"]) and "does not cross zero" in res["status"]
    with pytest.raises(AnalysisError, match="phase_stderr"):
        phase_zero_resonance([1.0, 2.0], [0.5, -0.5], [0.1, 0.0])
