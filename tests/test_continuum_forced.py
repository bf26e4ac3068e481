"""The forced response between no-slip walls: the collocation BVP, its convergence, its
limits, the resonance frequency and the paper's g = 0 / g = 2 claim."""

import math

import numpy as np
import pytest

from granwaves.continuum import forced as F
from granwaves.continuum.asymptotics import sound_speed
from granwaves.continuum.linearised import sagittal_matrix
from granwaves.continuum.rheology_law import TRULSSON_2012_2D, ModelInputError
from granwaves.response import response_from_complex_amplitude

R = TRULSSON_2012_2D
GAP = 40.0
MODAL_REL_TOL = 1e-10        # collocation vs the closed-form single-mode solution
CONVERGED = 1e-6             # relative change between the two finest resolutions
UNDAMPED_REL_TOL = 1e-3      # peak vs pi c / H as the viscous terms are switched off
G_FREQUENCY_SHIFT = 0.05     # "a few per cent": |omega_peak(g=2) / omega_peak(g=0) - 1|
G_AMPLITUDE_RATIO = 2.0      # "markedly": peak amplitude ratio g = 0 over g = 2 above this


def modal_amplitude(phi, omega, direction="z"):
    """Closed form: u = A sin(pi z / H) solves the BVP exactly (the forcing profile already
    vanishes at both walls), with M(pi / H, omega) A = -i e_direction."""
    rhs = np.array([-1j, 0]) if direction == "x" else np.array([0, -1j])
    return np.linalg.solve(sagittal_matrix(R.at(phi), math.pi / GAP, omega), rhs)


@pytest.mark.parametrize("phi", [0.70, 0.78, 0.80, 0.812])
@pytest.mark.parametrize("ratio", [0.3, 1.0, 2.5])
@pytest.mark.parametrize("direction", ["z", "x"])
def test_collocation_reproduces_the_modal_solution(phi, ratio, direction):
    omega = ratio * F.standing_wave_frequency(R, phi, GAP)
    expect = modal_amplitude(phi, omega, direction)
    got = F.projected_amplitude(R, phi, GAP, omega, direction)
    assert np.abs(got - expect).max() < MODAL_REL_TOL * np.abs(expect).max()
    z, u = F.forced_profile(R, phi, GAP, omega, direction)
    assert z[0] == pytest.approx(GAP) and z[-1] == 0.0
    assert np.abs(u[:, [0, -1]]).max() < MODAL_REL_TOL * np.abs(expect).max()   # no slip
    profile = np.outer(expect, np.sin(math.pi * z / GAP))
    assert np.abs(u - profile).max() < MODAL_REL_TOL * np.abs(expect).max()


@pytest.mark.parametrize("phi", [0.78, 0.812])
def test_convergence_recorded_at_three_resolutions(phi):
    omega = F.standing_wave_frequency(R, phi, GAP) * np.array([0.5, 1.0, 2.0])
    ds = F.resonance_curves(R, phi, GAP, omega)
    assert ds.attrs["resolutions_checked"] == [16, 24, 32]
    assert ds.attrs["resolution"] == 32
    assert ds.attrs["convergence_relative_change"] < CONVERGED
    assert ds.attrs["convergence_relative_change_coarse"] < 1e-3


def test_unconverged_resolution_is_refused():
    with pytest.raises(ModelInputError, match=r"resolution: 8 gives a relative change"):
        F.resonance_curves(R, 0.78, GAP, [5.0], resolution=8)


def test_dataset_follows_the_response_convention():
    phi = 0.78
    omega = F.standing_wave_frequency(R, phi, GAP) * np.geomspace(0.3, 3, 9)
    ds = F.resonance_curves(R, phi, GAP, omega)
    assert set(ds.data_vars) == {"amplitude_z", "phase_z", "amplitude_x", "phase_x"}
    assert ds.amplitude_z.dims == ("omega",) and float(ds.g) == R.g
    assert ds.amplitude_z.attrs["units"] == "1/(rho gamma_dot)"
    assert ds.phase_x.attrs["units"] == "rad" and ds.omega.attrs["units"] == "gamma_dot"
    # u_hat(t) = |chi| sin(omega t + alpha) must equal Re[A exp(i omega t)] (unit force).
    t = np.linspace(0.0, 3.0, 7)
    for i, w in enumerate(omega):
        a = modal_amplitude(phi, w)
        for comp, amp in (("x", a[0]), ("z", a[1])):
            chi, alpha = float(ds[f"amplitude_{comp}"][i]), float(ds[f"phase_{comp}"][i])
            assert chi * np.sin(w * t + alpha) == pytest.approx((amp * np.exp(1j * w * t)).real,
                                                                rel=1e-9, abs=1e-12)
            assert (chi, alpha) == pytest.approx(response_from_complex_amplitude(amp, 1.0))


@pytest.mark.parametrize("phi", [0.75, 0.78, 0.80])
def test_undamped_limit_is_the_standing_wave(phi):
    """viscous_scale -> 0: the peak tends to pi c / H (c = sqrt(f'), k = pi / H) and its
    height grows as 1 / viscous_scale."""
    omega0 = F.standing_wave_frequency(R, phi, GAP)
    assert omega0 == pytest.approx(math.pi * sound_speed(R, phi) / GAP)
    peaks = [F.resonance_peak(R, phi, GAP, viscous_scale=s) for s in (1e-3, 1e-4)]
    for w, _ in peaks:
        assert w == pytest.approx(omega0, rel=UNDAMPED_REL_TOL)
    assert peaks[1][1] / peaks[0][1] == pytest.approx(10.0, rel=1e-2)
    # the phase goes through zero at resonance: velocity in phase with the force
    ds = F.resonance_curves(R, phi, GAP, [peaks[1][0]], viscous_scale=1e-4)
    assert abs(float(ds.phase_z[0])) < 1e-2
    zero = F.zero_phase_frequency(R, phi, GAP, viscous_scale=1e-4)
    assert zero == pytest.approx(omega0, rel=UNDAMPED_REL_TOL)


@pytest.mark.parametrize("phi", [0.76, 0.78, 0.797])
def test_resonance_is_at_pi_c_over_h_not_two_pi(phi):
    omega0 = F.standing_wave_frequency(R, phi, GAP)
    for g in (0.0, 2.0):
        w, _ = F.resonance_peak(R.replace(g=g), phi, GAP)
        assert abs(w / omega0 - 1) < 0.1          # within 10 % of pi c / H
        assert abs(w / (2 * omega0) - 1) > 0.4    # nowhere near 2 pi c / H
    assert F.standing_wave_frequency(R, phi, GAP, mode=2) == pytest.approx(2 * omega0)


@pytest.mark.parametrize("phi", [0.76, 0.78, 0.797])
def test_g_shifts_the_peak_little_but_changes_its_height(phi):
    """The paper's claim for g = 0 against g = 2 (checked: the shift is 2-3 %)."""
    w0, a0 = F.resonance_peak(R.replace(g=0.0), phi, GAP)
    w2, a2 = F.resonance_peak(R.replace(g=2.0), phi, GAP)
    assert abs(w2 / w0 - 1) < G_FREQUENCY_SHIFT
    assert a0 / a2 > G_AMPLITUDE_RATIO


@pytest.mark.parametrize("phi", [0.76, 0.78, 0.797, 0.807])
def test_zero_phase_frequency_does_not_depend_on_g(phi):
    """The g-free prediction of the resonance, close to pi c / H."""
    omega0 = F.standing_wave_frequency(R, phi, GAP)
    zeros = [F.zero_phase_frequency(R.replace(g=g), phi, GAP) for g in (0.0, 2.0, 10.0)]
    assert zeros == pytest.approx([zeros[0]] * 3, rel=1e-9)
    assert abs(zeros[0] / omega0 - 1) < G_FREQUENCY_SHIFT
    ds = F.resonance_curves(R, phi, GAP, [zeros[0]])
    assert abs(float(ds.phase_z[0])) < 1e-9


@pytest.mark.parametrize("kwargs, match", [
    (dict(gap=0.0), r"gap \(H\): 0.0; allowed: a finite number > 0"),
    (dict(gap=-40.0), r"gap \(H\): -40.0"),
    (dict(omega=0.0), r"omega: 0.0; allowed: a finite number > 0"),
    (dict(omega=-1.0), r"omega: -1.0"),
    (dict(phi=0.817), r"phi: 0.817; allowed: 0 < phi < phi_c"),
    (dict(direction="y"), r"direction: 'y'; allowed: one of \['x', 'z'\]"),
])
def test_refuses_bad_input(kwargs, match):
    args = dict(phi=0.78, gap=GAP, omega=5.0) | kwargs
    with pytest.raises(ModelInputError, match=match):
        F.projected_amplitude(R, **args)
    if "direction" not in kwargs:
        with pytest.raises(ModelInputError, match=match):
            F.resonance_curves(R, args["phi"], args["gap"], [1.0, args["omega"]])
