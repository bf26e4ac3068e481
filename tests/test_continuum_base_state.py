"""The continuum model on a measured base state: the uniform limit (forced response and modes),
convergence with resolution, the WKB limit of a smooth profile, the wall-slip conditions and
the base state read from a run file."""

import math

import numpy as np
import pytest
import xarray as xr
from scipy.integrate import quad

from granwaves.continuum import base_state as B
from granwaves.continuum import forced as F
from granwaves.continuum.dispersion import sagittal_omega
from granwaves.continuum.linearised import sagittal_matrix
from granwaves.continuum.per_run import mode_prediction as uniform_mode_prediction
from granwaves.continuum.rheology_law import TRULSSON_2012_2D, ModelInputError

R = TRULSSON_2012_2D
GAP = 40.0
UNIFORM_REL_TOL = 1e-8   # the base-state solver on a flat state against the uniform solver


def sagittal_roots(phi, n_modes, gap=GAP, rheology=R):
    return np.array([sagittal_omega(rheology, phi, n * math.pi / gap).propagating
                     for n in range(1, n_modes + 1)])


def sampled_state(phi_of_z, n_samples=2001, phi_reference=0.78, gap=GAP, **slip):
    """A base state sampled finely from a function of z, uniform P = f(phi_reference) and
    the shear rate of the reference (gamma_ref = 1)."""
    z = np.linspace(0.0, gap, n_samples)
    return B.BaseState(z=z, phi=phi_of_z(z), shear_rate=np.ones_like(z), gap=gap,
                       pressure=R.f(phi_reference), phi_reference=phi_reference, **slip)


def wall_dips(z, depth=0.03, width=4.0, bulk=0.78, gap=GAP):
    """phi lowered in Gaussian wall layers (zero slope at the walls, smooth)."""
    return bulk - depth * (np.exp(-(z / width) ** 2) + np.exp(-((gap - z) / width) ** 2))


# ------------------------------------------------------------------ the uniform limit
@pytest.mark.parametrize("phi", [0.74, 0.78, 0.80])
def test_flat_state_modes_are_the_sagittal_roots(phi):
    modes = B.free_modes(R, B.uniform_base_state(R, phi, GAP), 4, resolution=32)
    roots = sagittal_roots(phi, 4)
    oscillating = np.isfinite(roots)
    assert oscillating[:2].all()
    assert np.array_equal(np.isfinite(modes), oscillating)  # overdamped where the roots are
    assert np.abs(modes[oscillating] / roots[oscillating] - 1).max() < UNIFORM_REL_TOL


@pytest.mark.parametrize("phi", [0.74, 0.80])
@pytest.mark.parametrize("ratio", [0.5, 1.0, 2.0])
@pytest.mark.parametrize("direction", ["z", "x"])
def test_flat_state_forced_response_is_the_uniform_solver(phi, ratio, direction):
    base = B.uniform_base_state(R, phi, GAP)
    omega = ratio * F.standing_wave_frequency(R, phi, GAP)
    got = B.projected_amplitude(R, base, omega, direction=direction, resolution=32)
    expect = F.projected_amplitude(R, phi, GAP, omega, direction)
    assert np.abs(got - expect).max() < UNIFORM_REL_TOL * np.abs(expect).max()
    # mode 2: the single-mode solution A sin(2 pi z / H), M(2 pi / H, omega) A = -i e_dir
    rhs = np.array([-1j, 0]) if direction == "x" else np.array([0, -1j])
    expect2 = np.linalg.solve(sagittal_matrix(R.at(phi), 2 * math.pi / GAP, omega), rhs)
    got2 = B.projected_amplitude(R, base, omega, mode=2, direction=direction, resolution=32)
    assert np.abs(got2 - expect2).max() < UNIFORM_REL_TOL * np.abs(expect2).max()


def test_flat_state_mode_prediction_is_the_per_run_convention():
    """Mode 1 of the base-state prediction on a flat state is per_run.mode_prediction (same
    phase zero, same oscillator fit), and the free mode is the sagittal root."""
    for g in (0.0, 2.0):
        law = R.replace(g=g)
        got = B.mode_prediction(law, B.uniform_base_state(law, 0.78, GAP), 1, resolution=32)
        expect = uniform_mode_prediction(law, 0.78, GAP)
        for name in ("omega_phase_zero", "omega0_oscillator", "quality_oscillator"):
            assert got[name][0] == pytest.approx(expect[name], rel=UNIFORM_REL_TOL), name
        root = sagittal_roots(0.78, 1, rheology=law)[0]
        assert got["omega0_mode"][0] == pytest.approx(abs(root), rel=UNIFORM_REL_TOL)
        assert got["quality_mode"][0] == pytest.approx(root.real / (2 * root.imag),
                                                       rel=UNIFORM_REL_TOL)


def test_flat_state_in_other_time_units_scales_the_frequencies():
    """gamma0 = a and P = f(phi) a^2 is the uniform flow with time in 1 / (a gamma_ref):
    every omega is a times the uniform one, Q unchanged (the closure through a uniform P)."""
    a = 1.7
    z = np.linspace(0.0, GAP, 41)
    state = B.BaseState(z=z, phi=np.full(41, 0.78), shear_rate=np.full(41, a), gap=GAP,
                        pressure=R.f(0.78) * a**2, phi_reference=0.78)
    assert np.abs(B.free_modes(R, state, 3, resolution=32) / (a * sagittal_roots(0.78, 3))
                  - 1).max() < UNIFORM_REL_TOL


# ------------------------------------------------------------------ resolution
def test_smooth_state_converges_spectrally():
    """An analytic profile: the error of modes 1 and 2 falls geometrically with the degree
    (measured: x 35, x 30 per 8 degrees, to 4e-10 at degree 40)."""
    state = sampled_state(wall_dips)
    reference = B.free_modes(R, state, 2, resolution=64)
    errors = [np.abs(B.free_modes(R, state, 2, resolution=n) / reference - 1).max()
              for n in (24, 32, 40)]
    assert errors[0] > 10 * errors[1] and errors[1] > 10 * errors[2]
    assert errors[2] < 1e-9


# ------------------------------------------------------------------ WKB
def test_smooth_profile_gives_the_wkb_frequency():
    """phi0 = 0.78 - 0.02 cos(pi z / H), inviscid (viscous_scale 0: the z equation is then
    (K q')' + omega^2 q = 0 with q = phi0 u_z, exactly). WKB: omega_n = n pi / T, T =
    int dz / c, c = sqrt(K). Its relative error is the Liouville correction
    T^2 <V> / (2 n^2 pi^2), V = m''(xi) / m, m = K^(1/4), xi = int dz / c: O((k L)^-2) with L
    = H / pi the profile's scale, so it holds for k L = n >~ 5 (at n = 1 the error is 4 %)."""
    def profile(z):
        return 0.78 - 0.02 * np.cos(math.pi * z / GAP)

    state = sampled_state(profile)
    pressure = state.pressure

    def speed(z):
        return np.sqrt(2 * pressure / (R.phi_c - profile(z)))

    travel = quad(lambda z: 1 / speed(z), 0, GAP, limit=200)[0]
    z = np.linspace(0, GAP, 40001)
    m = np.sqrt(speed(z))
    m_xixi = speed(z) * np.gradient(speed(z) * np.gradient(m, z), z)
    mean_v = np.trapezoid(m_xixi / m / speed(z), z) / travel
    modes = B.free_modes(R, state, 8, resolution=48, viscous_scale=0.0)
    assert np.abs(modes.imag).max() < 1e-10 * np.abs(modes).max()  # undamped
    n = np.arange(1, 9)
    wkb = n * math.pi / travel
    error = modes.real / wkb - 1
    liouville = mean_v * travel**2 / (2 * n**2 * math.pi**2)
    for i in range(4, 8):          # n = 5..8
        assert 0 < error[i] < 1.5 * liouville[i]
        assert abs(error[i] - liouville[i]) < 0.5 * liouville[i] * (5 / n[i]) ** 2
    # with the correction the remainder falls faster than n^-3
    remainder = np.abs(modes.real / np.sqrt(wkb**2 + mean_v) - 1)
    assert remainder[7] < remainder[4] * (5 / 8) ** 3
    # the uniform model at the mean phi is off by 2 %: the test tells the two apart
    uniform = n * math.pi * math.sqrt(R.at(0.78).f_prime) / GAP
    assert np.abs(modes.real / uniform - 1).min() > 0.015


# ------------------------------------------------------------------ walls
@pytest.mark.parametrize("slip_model", B.SLIP_MODELS)
def test_zero_slip_is_no_slip(slip_model):
    base = B.uniform_base_state(R, 0.78, GAP)
    assert np.abs(B.free_modes(R, base, 2, resolution=32, slip_model=slip_model)
                  / sagittal_roots(0.78, 2) - 1).max() < UNIFORM_REL_TOL
    # and a slip shifts the modes, continuously in the slip length
    root = sagittal_roots(0.78, 1)[0]
    shifts = [abs(B.free_modes(R, B.uniform_base_state(R, 0.78, GAP, length), 1,
                               resolution=32, slip_model=slip_model)[0] / root - 1)
              for length in (0.01, 0.02)]
    assert 1e-6 < shifts[0] and shifts[1] == pytest.approx(2 * shifts[0], rel=0.05)


def test_effective_gap_is_the_uniform_solver_on_the_wider_gap():
    """The Robin condition u = l u' on u_x and u_z is a no-slip wall l further out up to
    O((k l)^3): sin(k (z + l)) satisfies it with the residual (k l)^3 / 3. The difference
    from the uniform solver on H + 2 l falls like l^3."""
    def difference(length):
        base = B.uniform_base_state(R, 0.78, GAP, length)
        modes = B.free_modes(R, base, 2, resolution=40, slip_model="effective_gap")
        return np.abs(modes / sagittal_roots(0.78, 2, gap=GAP + 2 * length) - 1)

    d1, d2 = difference(1.0), difference(0.5)
    assert d1.max() < 2e-3
    assert list(d1 / d2) == pytest.approx([8.0, 8.0], rel=0.2)
    # the effective gap moves the impenetrable wall; the slip condition does not, so it
    # shifts mode 1 far less than H / (H + 2 l)
    slip = B.free_modes(R, B.uniform_base_state(R, 0.78, GAP, 1.0), 1, resolution=40)[0]
    gap_shift = abs(sagittal_roots(0.78, 1, gap=GAP + 2)[0] / sagittal_roots(0.78, 1)[0] - 1)
    assert abs(slip / sagittal_roots(0.78, 1)[0] - 1) < 0.5 * gap_shift


def test_slip_of_u_x_does_not_reach_the_inviscid_z_motion():
    """Without the strain-rate stresses the z equation does not involve u_x, so the slip of
    u_x cannot move the modes (the effective gap, which moves the u_z wall, does)."""
    base = B.uniform_base_state(R, 0.78, GAP, 1.0)
    no_slip = B.free_modes(R, B.uniform_base_state(R, 0.78, GAP), 2, resolution=32,
                           viscous_scale=0.0)
    slip = B.free_modes(R, base, 2, resolution=32, viscous_scale=0.0)
    assert np.abs(slip / no_slip - 1).max() < 1e-10
    wider = B.free_modes(R, base, 2, resolution=32, slip_model="effective_gap", viscous_scale=0.0)
    assert np.abs(wider / no_slip - 1).min() > 0.03


# ------------------------------------------------------------------ from a run file
def synthetic_run(phi_of_z, u_x_of_z, gap=GAP, bin_width=1.0, shear_rate=1.0,
                  shear_rate_bulk=0.9, phi_bulk=0.78):
    z = (np.arange(round(gap / bin_width)) + 0.5) * bin_width
    return xr.Dataset(
        {"phi_profile": ("z", phi_of_z(z)), "u_x_profile": ("z", u_x_of_z(z))},
        coords={"z": ("z", z)},
        attrs={"gap_height": gap, "profile_bin_width": bin_width, "wall_grain_diameter": 1.0,
               "shear_rate": shear_rate, "shear_rate_bulk": shear_rate_bulk,
               "phi_bulk": phi_bulk})


def test_base_state_from_a_run_recovers_known_profiles():
    """u_x linear with a slip u_s at both walls: l = u_s / gamma; a quadratic term is
    differentiated exactly (Savitzky-Golay, quadratic); the wall bins are left out."""
    rate, wall_speed = 0.9, 20.0            # V / 2 = shear_rate * H / 2
    slip = wall_speed - rate * GAP / 2      # 2.0
    run = synthetic_run(lambda z: np.where((z < 1) | (z > GAP - 1), 0.33, 0.78),
                        lambda z: rate * (z - GAP / 2), shear_rate_bulk=rate)
    base = B.base_state_from_run(run, R)
    assert base.z[0] == 1.5 and base.z[-1] == GAP - 1.5     # first and last bins dropped
    assert np.allclose(base.phi, 0.78) and np.allclose(base.shear_rate, 1.0)
    assert base.slip_length_bottom == pytest.approx(slip / rate)
    assert base.slip_length_top == pytest.approx(slip / rate)
    assert base.pressure == pytest.approx(R.f(0.78)) and base.phi_reference == 0.78
    curved = synthetic_run(lambda z: np.full_like(z, 0.78),
                           lambda z: rate * (z - GAP / 2) + 0.002 * (z - 10) ** 2)
    rates = B.base_state_from_run(curved, R).shear_rate * 0.9
    zs = np.arange(1.5, GAP - 1, 1.0)
    assert np.allclose(rates, rate + 0.004 * (zs - 10), rtol=1e-10)


def test_walls_at_the_wall_grains_surface():
    """wall_position "surface": u_z = 0 at d_w / 2 from the wall lines, the slip length
    measured from there (the same extrapolated line: l grows by d_w / 2); a uniform state
    between such walls has the sagittal roots of k = n pi / (H - d_w)."""
    run = synthetic_run(lambda z: np.full_like(z, 0.78), lambda z: 0.9 * (z - GAP / 2))
    line, surface = (B.base_state_from_run(run, R, p) for p in B.WALL_POSITIONS)
    assert (line.wall_bottom, line.wall_top) == (0.0, GAP)
    assert (surface.wall_bottom, surface.wall_top) == (0.5, GAP - 0.5)
    assert surface.slip_length_bottom == pytest.approx(line.slip_length_bottom + 0.5)
    flat = B.BaseState(z=np.array([0.0, GAP]), phi=np.full(2, 0.78), shear_rate=np.ones(2),
                       gap=GAP, pressure=R.f(0.78), phi_reference=0.78, wall_bottom=0.5,
                       wall_top=GAP - 0.5)
    assert np.abs(B.free_modes(R, flat, 2, resolution=32)
                  / sagittal_roots(0.78, 2, gap=GAP - 1) - 1).max() < UNIFORM_REL_TOL


def test_predict_run_on_a_flat_run_is_the_uniform_model():
    """A run with flat phi and a linear u_x that reaches the wall speeds (no slip): the
    base-state prediction equals the uniform one; the dataset names its fields and units."""
    run = synthetic_run(lambda z: np.full_like(z, 0.78), lambda z: 0.9 * (z - GAP / 2),
                        shear_rate=0.9, shear_rate_bulk=0.9)
    ds = B.predict_run_on_base_state(run, R, n_modes=1, resolution=32)
    assert ds.attrs["slip_length_bottom"] == pytest.approx(0.0, abs=1e-12)
    for name in B.MODE_PREDICTED:
        assert ds[name].dims == ("mode",) and ds[name].attrs["units"] == "1"
        assert float(ds[name][0]) == pytest.approx(float(ds[f"{name}_uniform"][0]), rel=1e-8)
    assert float(ds["omega0_mode"][0]) == pytest.approx(abs(sagittal_roots(0.78, 1)[0]),
                                                        rel=1e-8)
    assert float(ds.g) == R.g and float(ds.shear_rate_bulk) == 0.9
    assert ds.attrs["convergence_relative_change"] < B.CONVERGENCE_TOLERANCE


def test_wall_layers_lower_the_frequency():
    """A run whose phi drops and shear rate rises towards the walls (as measured): mode 1
    falls below the uniform model's, by more than the travel-time (WKB) estimate of the
    same layers, which is the wrong limit for layers thin beside the wavelength."""
    def phi(z):
        return wall_dips(z, depth=0.03, width=3.0)

    run = synthetic_run(phi, lambda z: 0.9 * (z - GAP / 2), shear_rate=0.9)
    ds = B.predict_run_on_base_state(run, R, n_modes=1, resolution=32)
    shift = float(ds.omega_mode[0] / ds.omega_mode_uniform[0]) - 1
    base = B.base_state_from_run(run, R)
    z = np.linspace(0, GAP, 4001)
    speed = np.sqrt(B.local_coefficients(R, base, z).compressibility)
    bulk_speed = math.sqrt(B.local_coefficients(R, base, [GAP / 2]).compressibility[0])
    wkb = GAP / bulk_speed / np.trapezoid(1 / speed, z) - 1
    assert shift < wkb < -0.005


def test_refuses_bad_input():
    z = np.linspace(0, GAP, 5)
    good = dict(z=z, phi=np.full(5, 0.78), shear_rate=np.ones(5), gap=GAP, pressure=100.0,
                phi_reference=0.78)
    for change, match in ((dict(z=z[::-1]), r"z: .*allowed: strictly increasing"),
                          (dict(phi=np.full(4, 0.78)), r"phi: .*shape \(5,\)"),
                          (dict(shear_rate=np.zeros(5)), r"shear_rate: .*> 0"),
                          (dict(slip_length_top=-0.5), r"slip_length_top: -0.5; allowed"),
                          (dict(pressure=0.0), r"pressure: 0.0"),
                          (dict(wall_bottom=GAP), r"wall_bottom, wall_top: .*allowed")):
        with pytest.raises(ModelInputError, match=match):
            B.BaseState(**(good | change))
    base = B.BaseState(**good)
    with pytest.raises(ModelInputError, match=r"slip_model: 'none'; allowed: one of"):
        B.free_modes(R, base, 1, slip_model="none")
    with pytest.raises(ModelInputError, match=r"phi: .*allowed: 0 < phi < phi_c"):
        B.free_modes(R, B.BaseState(**(good | dict(phi=np.full(5, 0.82)))), 1)
    run = synthetic_run(lambda z: np.full_like(z, 0.78), lambda z: 0.9 * (z - GAP / 2))
    without = run.copy()
    del without.attrs["shear_rate_bulk"]
    with pytest.raises(ModelInputError, match="run attribute shear_rate_bulk: missing"):
        B.base_state_from_run(without, R)
    fast = synthetic_run(lambda z: np.full_like(z, 0.78), lambda z: 1.2 * (z - GAP / 2))
    with pytest.raises(ModelInputError, match="measured wall slip_bottom: -"):
        B.base_state_from_run(fast, R)
