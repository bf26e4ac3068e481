"""Per-mode spectra (analysis/modes.py; docs/analysis.md, "Modes"): the projections of a field
of known modal content, and omega_0, Q and the polarisation of each mode recovered from
synthetic records of known spectra."""

import math

import numpy as np
import pytest
import synthetic_runs as syn

from granwaves.analysis.modes import polarisation
from granwaves.analysis.per_run import analyse_run
from granwaves.analysis.synthetic import damped_oscillator_noise
from granwaves.config import RunConfig
from granwaves.contract.analysis_file import MODE_ANALYSIS
from granwaves.contract.check import check
from granwaves.measure.sample import mode_projections

GAP = 40.0
AMPLITUDES_Z = (0.7, -0.3, 0.45, 0.2)     # u_z = sum_n A_n sin(n pi z / H)
AMPLITUDES_X = (0.1, 0.5, -0.25, 0.35)
PROJ_ABS_TOL = 0.02                       # sampling noise of 40000 random grains


def test_a_field_of_four_modes_projects_each_on_its_own_amplitude():
    """u = sum_n A_n sin(n pi z/H) over a uniform density: the projection of mode n gives A_n
    for n = 1..4 at once (each mode's normalisation, and no leak between modes)."""
    rng = np.random.default_rng(3)
    n = 40000
    pos = np.column_stack([rng.uniform(0, 50, n), rng.uniform(0, GAP, n)])
    mass = rng.uniform(0.2, 1.8, n)
    vel = np.zeros_like(pos)
    for m, (az, ax) in enumerate(zip(AMPLITUDES_Z, AMPLITUDES_X, strict=True), start=1):
        profile = np.sin(m * math.pi * pos[:, 1] / GAP)
        vel[:, 1] += az * profile
        vel[:, 0] += ax * profile
    ux, uz = np.zeros(5), np.zeros(5)
    mode_projections(pos, vel, mass, n, GAP, ux, uz)
    assert uz == pytest.approx([*AMPLITUDES_Z, 0.0], abs=PROJ_ABS_TOL)
    assert ux == pytest.approx([*AMPLITUDES_X, 0.0], abs=PROJ_ABS_TOL)


# ------------------------------------------------------------------ synthetic records
DT = 0.05                                  # the synthetic run file's sampling interval
OMEGA0 = (3.0, 6.5, 10.0)                  # modes 1..3 [rad per code time]
QUALITY = (4.0, 2.5, 1.5)
OVERDAMPED_Q = 0.3                         # mode 4: no oscillation
RATIO = 0.6 * np.exp(2.3j)                 # u_x = RATIO u_z (+ independent noise)
X_NOISE = 0.5                              # rms of that noise over rms of RATIO u_z


def _phase_shifted(z, ratio, noise):
    """ratio * z in the convention u = Re[A exp(i omega t)] (numpy's rfft of a cos wave has
    its positive-frequency coefficient along A), plus `noise`, scaled to X_NOISE of its rms."""
    shifted = np.fft.irfft(ratio * np.fft.rfft(z), n=z.size)
    return shifted + X_NOISE * noise * shifted.std() / noise.std()


@pytest.fixture(scope="module")
def analysis():
    cfg = RunConfig.from_dict({"phi": 0.78, "n_grains": 200, "gap_height": 12.0, "kn": 1e4,
                               "record_strain": 4000.0, "n_modes": 4})
    ds = syn.run_dataset(cfg, seed=1)
    rng = np.random.default_rng(11)
    n_time = ds.sizes["time"]
    z = np.empty((4, n_time))
    x = np.empty((4, n_time))
    for i, (w0, q) in enumerate(zip((*OMEGA0, 14.0), (*QUALITY, OVERDAMPED_Q), strict=True)):
        z[i] = damped_oscillator_noise(rng, n_time, DT, w0, q)
        # noise of the same spectrum, independent: coherence 1 / (1 + X_NOISE^2) at the peak
        x[i] = _phase_shifted(z[i], RATIO, damped_oscillator_noise(rng, n_time, DT, w0, q))
    ds["u_hat_z"].values[:] = z
    ds["u_hat_x"].values[:] = x
    return analyse_run(ds, "damped_oscillator", n_blocks=4)


def test_each_mode_gives_its_omega0_and_quality(analysis):
    """The damped-oscillator fit of each mode's u_hat_z recovers its known omega_0 and Q, within
    3 block standard errors plus the estimator's bias of ~0.5 % (docs/analysis.md)."""
    for n, (w0, q) in enumerate(zip(OMEGA0, QUALITY, strict=True), start=1):
        fit = analysis.sel(mode=n, component="z")
        assert str(fit["mode_status"].values) == "ok"
        for name, truth in (("omega0", w0), ("quality", q)):
            value, err = float(fit[f"mode_{name}"]), float(fit[f"mode_{name}_stderr"])
            assert abs(value - truth) < 3 * err + 0.005 * truth, (n, name, value, err)
            assert err < 0.1 * truth


def test_mode_1_is_the_study_spectrum(analysis):
    z1 = analysis.sel(mode=1, component="z")
    assert float(z1["mode_omega0"]) == analysis.attrs["omega0_oscillator"]
    assert float(z1["mode_quality"]) == analysis.attrs["quality_oscillator"]


def test_an_overdamped_mode_is_nan_with_its_reason(analysis):
    fit = analysis.sel(mode=4, component="z")
    assert np.isnan(float(fit["mode_omega0"])) and np.isnan(float(fit["mode_quality"]))
    assert str(fit["mode_status"].values).startswith(("overdamped", "drowned", "no "))
    assert str(analysis["mode_polarisation_status"].sel(mode=4).values).startswith("no u_hat_z")


def test_the_polarisation_of_each_mode(analysis):
    """u_x = r u_z + independent noise of the same spectrum and X_NOISE of its rms: |r| and
    arg r recovered (the noise does not bias S_zx / S_zz), and the coherence is
    1 / (1 + X_NOISE^2)."""
    coherence = 1 / (1 + X_NOISE**2)
    for n in (1, 2, 3):
        s = analysis.sel(mode=n)
        for name, truth in (("amplitude", abs(RATIO)), ("phase", np.angle(RATIO))):
            value = float(s[f"mode_polarisation_{name}"])
            err = float(s[f"mode_polarisation_{name}_stderr"])
            assert abs(value - truth) < 3 * err + 0.01, (n, name, value, err)
        assert float(s["mode_coherence"]) == pytest.approx(coherence, abs=0.05)


def test_polarisation_refuses_more_groups_than_segments():
    t = np.arange(1000) * DT
    with pytest.raises(ValueError, match="n_blocks"):
        polarisation(t, np.sin(t), np.cos(t), 600, 1.0, 2.0, 4)


def test_the_mode_variables_follow_the_contract(analysis):
    spec = MODE_ANALYSIS
    names = list(spec.variable_entries())
    part = analysis[[n for n in names if n not in analysis.coords]]
    part.attrs = {k: analysis.attrs[k] for k in spec.attribute_entries()}
    assert check(part, spec) == []
