"""The uniform model in a periodic (Lees-Edwards) cell: continuum/periodic.py."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from granwaves.analysis.modes import polarisation
from granwaves.continuum import periodic
from granwaves.continuum.base_state import free_modes, uniform_base_state
from granwaves.continuum.dispersion import sagittal_omega
from granwaves.continuum.linearised import sagittal_matrix
from granwaves.continuum.modes import single_mode_response
from granwaves.continuum.rheology_law import TRULSSON_2012_2D
from granwaves.errors import ModelInputError

RHEOLOGY = TRULSSON_2012_2D
PHIS = (0.74, 0.76, 0.78, 0.80)


def _propagating(phi, k):
    return periodic.periodic_modes(RHEOLOGY, phi, k).omega


@pytest.mark.parametrize("phi", PHIS)
def test_eigenvalues_are_the_roots_of_the_sagittal_cubic(phi):
    ks = np.concatenate([periodic.cell_wavenumbers(40.0), periodic.cell_wavenumbers(160.0)])
    modes = periodic.periodic_modes(RHEOLOGY, phi, ks)
    roots = sagittal_omega(RHEOLOGY, phi, ks)
    np.testing.assert_allclose(modes.omega, roots.propagating, rtol=1e-10)
    np.testing.assert_allclose(modes.omega_diffusive, roots.diffusive, rtol=1e-10)
    assert np.all(modes.eigenvalues.imag > 0)  # every mode of the base state is damped


def test_periodic_mode_n_is_the_wall_cell_mode_n_on_half_the_height():
    # sin(n pi z / H) between no-slip walls H = L_z / 2 apart is the cell's mode k_n exactly
    # for a uniform state: an independent (Chebyshev, u_x, u_z, phi1) solver.
    length = 80.0
    walls = free_modes(RHEOLOGY, uniform_base_state(RHEOLOGY, 0.78, length / 2), n_modes=2,
                       resolution=24)
    np.testing.assert_allclose(walls, _propagating(0.78, periodic.cell_wavenumbers(length, 2)),
                               rtol=1e-10)


@pytest.mark.parametrize("phi", PHIS)
def test_polarisation_solves_the_linear_equations(phi):
    local = RHEOLOGY.at(phi)
    modes = periodic.periodic_modes(RHEOLOGY, phi, periodic.cell_wavenumbers(80.0))
    for k, omega, v in zip(modes.k, modes.omega, modes.polarisation, strict=True):
        if not math.isfinite(omega.real):
            continue
        a, b = periodic.fourier_operator(local, k)
        residual = (1j * omega * b - a) @ v
        assert np.abs(residual).max() < 1e-12 * np.abs(a).max() * np.abs(v).max()
        # the same mode in the existing 2 x 2 form and continuity, d_t phi1 = -phi d_z u_z
        m = sagittal_matrix(local, k, omega)
        assert np.abs(m @ v[:2]).max() < 1e-12 * np.abs(m).max() * np.abs(v).max()
        assert v[2] == pytest.approx(-phi * k / omega, rel=1e-12)


def test_long_wave_limit():
    # omega_p = c k + i Gamma k^2 + O(k^3): the relative error falls like k^2 (a wrong c or
    # Gamma would leave an O(1) or O(k) error); omega_d = i D k^2 (1 + O(k^2)).
    limit = periodic.long_wave_limit(RHEOLOGY, 0.78)
    ks = 1e-2 / 2.0 ** np.arange(4)
    modes = periodic.periodic_modes(RHEOLOGY, 0.78, ks)
    expected = limit["sound_speed"] * ks + 1j * limit["damping"] * ks**2
    error_p = np.abs(modes.omega / expected - 1)
    error_d = np.abs(modes.omega_diffusive / (1j * limit["diffusivity"] * ks**2) - 1)
    for error in (error_p, error_d):
        assert error[-1] < 2e-5
        np.testing.assert_allclose(error[:-1] / error[1:], 4.0, rtol=0.02)
    # the quality factor of a long wave: Q k -> c / (2 Gamma)
    assert modes.quality[-1] * ks[-1] == pytest.approx(
        limit["sound_speed"] / (2 * limit["damping"]), rel=1e-4)


@pytest.mark.parametrize("phi", (0.74, 0.80))
def test_short_wave_limit(phi):
    limit = periodic.short_wave_limit(RHEOLOGY, phi)
    ks = 10.0 * 2.0 ** np.arange(4)
    modes = periodic.periodic_modes(RHEOLOGY, phi, ks)
    assert np.all(np.isnan(modes.omega))  # overdamped: three imaginary roots
    rates = modes.eigenvalues.imag  # ordered by damping
    expected = np.stack([np.full(ks.shape, limit["friction"]), limit["shear"] * ks**2,
                         limit["compression"] * ks**2], axis=-1)
    assert np.abs(modes.eigenvalues.real).max() < 1e-9 * np.abs(modes.eigenvalues).max()
    error = np.abs(rates / expected - 1)
    assert error[-1].max() < 1e-4
    np.testing.assert_allclose(error[:-1] / error[1:], 4.0, rtol=0.05)


def _peak_and_width(k):
    """Frequency of the maximum of |chi_z|^2 and its full width at half maximum."""
    def power(w):
        return abs(periodic.periodic_chi(RHEOLOGY, 0.78, k, [w])[1, 0]) ** 2

    omega0 = float(periodic.periodic_modes(RHEOLOGY, 0.78, k).omega0)
    best = minimize_scalar(lambda w: -power(w), bounds=(0.8 * omega0, 1.2 * omega0),
                           method="bounded", options={"xatol": 1e-12 * omega0})
    half = power(best.x) / 2
    low = brentq(lambda w: power(w) - half, 1e-3 * omega0, best.x, xtol=1e-14 * omega0)
    high = brentq(lambda w: power(w) - half, best.x, 10 * omega0, xtol=1e-14 * omega0)
    return best.x, high - low


@pytest.mark.parametrize(("k", "peak_tolerance", "width_tolerance"),
                         [(0.005, 1e-6, 1e-8),               # Q = 24
                          (2 * math.pi / 80.0, 2e-3, 1e-4)])  # the cell's k_1 at L_z 80: Q 1.5
def test_forced_line_peaks_at_the_free_mode_with_its_width(k, peak_tolerance, width_tolerance):
    # A damped oscillator's velocity line peaks at |pole| with FWHM |pole| / Q; measured
    # offsets -2e-8, 4e-12 (Q 24) and -9.6e-4, 8.4e-6 (Q 1.5).
    modes = periodic.periodic_modes(RHEOLOGY, 0.78, k)
    peak, width = _peak_and_width(k)
    assert abs(peak / modes.omega0 - 1) < peak_tolerance
    assert abs(width * modes.quality / modes.omega0 - 1) < width_tolerance


@pytest.mark.parametrize("direction", ("x", "z"))
def test_forced_response_is_the_sum_over_the_free_modes(direction):
    # chi has poles at the three eigenvalues only, with the eigenvectors' residues.
    local, k = RHEOLOGY.at(0.78), 2 * math.pi / 80.0
    a, b = periodic.fourier_operator(local, k)
    lam, right = np.linalg.eig(np.linalg.solve(b, a))
    force = np.zeros(3, complex)
    force[periodic.DIRECTIONS.index(direction)] = -1j
    weights = np.linalg.solve(right, np.linalg.solve(b, force))
    omegas = np.linspace(0.1, 30.0, 40)
    modal = np.stack([right @ (weights / (1j * w - lam)) for w in omegas], axis=1)
    modal[2] *= -1j
    chi = periodic.periodic_chi(RHEOLOGY, 0.78, k, omegas, direction)
    assert np.abs(chi - modal).max() < 1e-12 * np.abs(chi).max()
    np.testing.assert_allclose(np.sort_complex(-1j * lam),
                               np.sort_complex(periodic.periodic_modes(RHEOLOGY, 0.78, k)
                                               .eigenvalues), rtol=1e-12)


def test_forced_velocity_is_the_wall_cells_single_mode_and_density_follows_continuity():
    k, phi = 2 * math.pi / 80.0, 0.78
    omegas = np.linspace(1.0, 15.0, 15)
    chi = periodic.periodic_chi(RHEOLOGY, phi, k, omegas, "z")
    # the wall cell's exact solution for sin(pi z / H) with H = pi / k
    np.testing.assert_allclose(chi[:2], single_mode_response(RHEOLOGY, phi, math.pi / k, 1,
                                                             omegas), rtol=1e-12)
    # u_z = chi_z sin(k z): i omega phi1 = -phi d_z u_z gives phi1 = i phi k chi_z / omega cos
    np.testing.assert_allclose(chi[2], 1j * phi * k * chi[1] / omegas, rtol=1e-12)


def test_response_dataset_sin_and_cos_profiles():
    k, phi = 2 * math.pi / 40.0, 0.76
    omegas = np.array([2.0, 5.0, 9.0])
    ds = periodic.periodic_response(RHEOLOGY, phi, k, omegas, "x")
    chi = ds["chi_real"] + 1j * ds["chi_imag"]
    sin, cos = chi.sel(forcing_profile="sin"), chi.sel(forcing_profile="cos")
    np.testing.assert_array_equal(sin.sel(field="u_z", projection="sin"),
                                  cos.sel(field="u_z", projection="cos"))
    for part, other in (("sin", "cos"), ("cos", "sin")):
        forced = chi.sel(forcing_profile=part)
        assert np.all(forced.sel(field=["u_x", "u_z"], projection=other) == 0)
        assert np.all(forced.sel(field="phi", projection=part) == 0)
    # continuity for cos forcing: u_z = chi cos(k z) -> phi1 = -i phi k chi / omega sin(k z)
    np.testing.assert_allclose(cos.sel(field="phi", projection="sin"),
                               -1j * phi * k * cos.sel(field="u_z", projection="cos") / omegas,
                               rtol=1e-12)
    assert ds["amplitude"].sel(forcing_profile="sin", field="u_x", projection="sin").values \
        == pytest.approx(np.abs(sin.sel(field="u_x", projection="sin").values))


def test_shear_rate_sets_the_time_unit():
    rate, k, phi = 2.5, 0.1, 0.78
    unit = periodic.periodic_modes(RHEOLOGY, phi, k)
    scaled = periodic.periodic_modes(RHEOLOGY, phi, k, shear_rate=rate)
    np.testing.assert_allclose(scaled.eigenvalues, rate * unit.eigenvalues, rtol=1e-12)
    assert scaled.quality == pytest.approx(unit.quality, rel=1e-12)
    np.testing.assert_allclose(scaled.polarisation, unit.polarisation * [1, 1, 1 / rate],
                               rtol=1e-12)
    omegas = np.array([1.0, 4.0])
    chi = periodic.periodic_chi(RHEOLOGY, phi, k, omegas, "z")
    chi_scaled = periodic.periodic_chi(RHEOLOGY, phi, k, rate * omegas, "z", shear_rate=rate)
    np.testing.assert_allclose(chi_scaled, chi / np.array([[rate], [rate], [rate**2]]),
                               rtol=1e-12)


def test_mode_model_of_the_cell():
    k = periodic.cell_wavenumbers(80.0, 1)[0]
    values, status = periodic.periodic_mode_model(RHEOLOGY, 0.78, k)
    assert status == "ok"
    assert set(values) == set(periodic.MODE_PREDICTED)
    modes = periodic.periodic_modes(RHEOLOGY, 0.78, k)
    assert values["omega0_free"] == modes.omega0
    # the oscillator reading of the forced line lies within 1 % of the free mode here
    assert values["omega0_oscillator"] == pytest.approx(values["omega0_free"], rel=0.01)
    assert values["quality_oscillator"] == pytest.approx(values["quality_free"], rel=0.02)
    assert values["omega_sound"] == pytest.approx(
        periodic.long_wave_limit(RHEOLOGY, 0.78)["sound_speed"] * k)
    # an overdamped mode: no free pole, and no oscillator line inside the fitted window
    values, status = periodic.periodic_mode_model(RHEOLOGY, 0.80, 0.6)
    assert "overdamped" in status
    assert math.isnan(values["omega0_free"]) and math.isnan(values["omega0_oscillator"])


@pytest.mark.parametrize(("call", "key"), [
    (lambda: periodic.periodic_modes(RHEOLOGY, 0.78, [0.1, -0.1]), "k"),
    (lambda: periodic.periodic_modes(RHEOLOGY, 0.78, 0.1, shear_rate=0.0), "shear_rate"),
    (lambda: periodic.periodic_chi(RHEOLOGY, 0.78, 0.1, [1.0], "y"), "direction"),
    (lambda: periodic.periodic_chi(RHEOLOGY, 0.78, 0.1, [1.0, 0.0]), "omega"),
    (lambda: periodic.periodic_modes(RHEOLOGY, 0.9, 0.1), "phi"),
    (lambda: periodic.cell_wavenumbers(80.0, 0), "n_modes"),
])
def test_bad_input_names_the_key(call, key):
    with pytest.raises(ModelInputError, match=key):
        call()


def _band_and_free(values):
    return (complex(values["polarisation_band_x_real"], values["polarisation_band_x_imag"]),
            complex(values["polarisation_x_real"], values["polarisation_x_imag"]))


def test_band_polarisation_is_the_analysis_estimator_on_model_made_series():
    """u_z, u_x made by the model's chi from a white force along z (phi 0.78, k_1 of L_z =
    80, Q 1.6), read by analysis.modes.polarisation over the model line's half-power band:
    the model's band reading within 4 block errors plus 0.5 %, its free-mode eigenvector
    far outside them (the band average is not the pole's ratio at this Q)."""
    k = periodic.cell_wavenumbers(80.0, 1)[0]
    values, status = periodic.periodic_mode_model(RHEOLOGY, 0.78, k)
    band, free = _band_and_free(values)
    n, dt = 2**17, 0.05
    omega = 2 * np.pi * np.fft.rfftfreq(n, dt)
    chi = np.zeros((3, omega.size), complex)
    chi[:, 1:] = periodic.periodic_chi(RHEOLOGY, 0.78, k, omega[1:], "z")
    force = np.fft.rfft(np.random.default_rng(4).standard_normal(n))
    u_z, u_x = (np.fft.irfft(chi[i] * force, n) for i in (1, 0))
    read = polarisation(dt * np.arange(n), u_z, u_x, 2048, values["omega0_oscillator"],
                        values["quality_oscillator"], 8)
    assert status == "ok"
    assert abs(read["amplitude"] - abs(band)) < 4 * read["amplitude_stderr"] + 0.005 * abs(band)
    assert abs(read["phase"] - np.angle(band)) < 4 * read["phase_stderr"] + 0.005
    assert abs(read["phase"] - np.angle(free)) > 100 * read["phase_stderr"]


def test_band_polarisation_tends_to_the_free_mode_where_the_line_is_sharp():
    """The band reading is the pole's ratio plus the other roots' share of the band: it
    falls as k (Q ~ 1/k: 12, 24, 47) falls."""
    offsets = [abs(np.divide(*_band_and_free(periodic.periodic_mode_model(
        RHEOLOGY, 0.78, k)[0])) - 1) for k in (0.01, 0.005, 0.0025)]
    assert offsets[0] > offsets[1] > offsets[2] and offsets[2] < 0.015
    # below the analysis's Q = 1/2 there is no polarisation to compare with
    assert math.isnan(periodic.band_polarisation_at(RHEOLOGY.at(0.78), 0.1, 5.0, 0.4).real)
