"""The continuum model's frequency and damping of every mode sin(n pi z / H) of the gap
(docs/continuum.md, "Modes of the gap").

Two predictions per mode n, k_n = n pi / H, both in model units (omega over gamma_dot):

- free mode: the propagating root omega_n of the sagittal dispersion relation at real k_n
  (dispersion.sagittal_omega), given as the damped oscillator with that pole: omega_0 =
  |omega_n| and Q = |omega_n| / (2 Im omega_n) (the pole w_d + i g/2 of x'' + g x' + w0^2 x
  has |pole| = w0), and its polarisation u_x / u_z (sagittal_polarisation);
- forced resonance between the walls: the response chi(omega) to the bulk force
  sin(n pi z / H) sin(omega t) between no-slip walls, projected on sin(n pi z / H), read as
  a spontaneous run is read (the recipe of per_run.mode_prediction, the study's mode-1
  prediction): omega_0 and Q of the damped-oscillator fit of |chi_z|^2 over N_SPECTRUM
  uniform bins up to SPECTRUM_SPAN x the phase-zero frequency, the phase-zero frequency
  itself (forced.zero_phase_frequency, by collocation) and the undamped n pi c / H.

With uniform coefficients u = A sin(n pi z / H), M(k_n, omega) A = -i F e_z, solves the forced
problem and its four wall conditions exactly (docs/continuum.md, "Forced problem"), so the
spectrum is computed from that 2 x 2 solution (`single_mode_response`, equal to the
collocation solution to 1e-8: tests), which a spectrum of 150 frequencies per mode and g needs
(the collocation of mode 4 takes 64 Chebyshev degrees). Both predictions come from the same
response at k_n; they differ where that response is not a single damped-oscillator line
(docs/continuum.md).
"""

from __future__ import annotations

import math

import numpy as np

from granwaves.continuum.dispersion import sagittal_omega, sagittal_polarisation
from granwaves.continuum.forced import standing_wave_frequency, zero_phase_frequency
from granwaves.continuum.linearised import sagittal_matrix
from granwaves.continuum.per_run import fit_spectrum, spectrum_frequencies
from granwaves.continuum.rheology_law import Rheology, require
from granwaves.errors import GranwavesError

# Chebyshev degree per mode number for the phase zero: mode n spans n half-wavelengths.
RESOLUTION_PER_MODE = 16
FREE = ("omega0_free", "quality_free", "polarisation_amplitude", "polarisation_phase")
FORCED = ("omega0_oscillator", "quality_oscillator")
G_FREE = ("omega_phase_zero", "omega_standing_wave")


def _require_mode(mode) -> int:
    require("mode", mode, "an integer >= 1", isinstance(mode, int | np.integer) and mode >= 1)
    return int(mode)


def single_mode_response(rheology: Rheology, phi: float, gap: float, mode: int,
                         omega) -> np.ndarray:
    """(u_hat_x, u_hat_z) [2, n_omega] complex per unit force density along z with profile
    sin(mode pi z / H), projected on that profile: A = -i M(k_n, omega)^-1 e_z
    [1/(rho gamma_dot)], the exact solution of the forced problem for a uniform base state.
    omega [gamma_dot] > 0, shape [n_omega]."""
    k = _require_mode(mode) * math.pi / gap
    loc = rheology.at(phi)
    omegas = np.atleast_1d(np.asarray(omega, dtype=float))
    return np.stack([np.linalg.solve(sagittal_matrix(loc, k, w), [0.0, -1j])
                     for w in omegas], axis=1)


def free_mode(rheology: Rheology, phi: float, gap: float, mode: int) -> dict[str, float]:
    """FREE of mode n = `mode` at phi between walls gap [d] apart (NaN where the mode is
    overdamped: no propagating root at k_n)."""
    k = _require_mode(mode) * math.pi / gap
    pole = complex(sagittal_omega(rheology, phi, k).propagating)
    if not math.isfinite(pole.real):
        return dict.fromkeys(FREE, math.nan)
    ratio = complex(sagittal_polarisation(rheology, phi, k, pole))
    return {"omega0_free": abs(pole), "quality_free": abs(pole) / (2 * pole.imag),
            "polarisation_amplitude": abs(ratio),
            "polarisation_phase": math.atan2(ratio.imag, ratio.real)}


def g_free_frequencies(rheology: Rheology, phi: float, gap: float, mode: int
                       ) -> dict[str, float]:
    """G_FREE of mode n: the forced phase-zero frequency (collocation, 16 n degrees) and
    n pi c / H [gamma_dot]; neither depends on g. ModelInputError where the phase of u_hat_z
    does not cross zero within (0.5, 2) n pi c / H."""
    mode = _require_mode(mode)
    return {"omega_phase_zero": zero_phase_frequency(
                rheology, phi, gap, resolution=RESOLUTION_PER_MODE * mode, mode=mode),
            "omega_standing_wave": standing_wave_frequency(rheology, phi, gap, mode)}


def forced_oscillator(rheology: Rheology, phi: float, gap: float, mode: int,
                      omega_phase_zero: float) -> dict[str, float]:
    """FORCED of mode n: the damped-oscillator fit (velocity line) of |chi_z|^2 on N_SPECTRUM
    uniform bins up to SPECTRUM_SPAN x omega_phase_zero [gamma_dot], started at the phase
    zero with Q = 2 (per_run.mode_prediction's recipe). AnalysisError if the fit fails."""
    chi_z = single_mode_response(rheology, phi, gap, mode,
                                 spectrum_frequencies(omega_phase_zero))[1]
    fit = fit_spectrum(omega_phase_zero, np.abs(chi_z) ** 2)
    return {"omega0_oscillator": fit.omega0, "quality_oscillator": fit.quality}


def mode_model(rheology: Rheology, phi: float, gap: float, mode: int,
               g_free: dict | None = None) -> tuple[dict, str]:
    """({FREE, FORCED and G_FREE: value}, status) of mode n at base state phi, gap [d].

    Model units: frequencies over gamma_dot. g_free: G_FREE already computed for this phi,
    gap and mode (they do not depend on g), else computed here. A part the model cannot give
    (an overdamped free mode, no phase zero, a failed oscillator fit) is NaN, its reason in
    status ("ok" if none).
    """
    out = free_mode(rheology, phi, gap, mode)
    problems = [] if math.isfinite(out["omega0_free"]) else ["free mode overdamped at k_n"]
    try:
        g_free = g_free or g_free_frequencies(rheology, phi, gap, mode)
        out.update(g_free)
        out.update(forced_oscillator(rheology, phi, gap, mode, g_free["omega_phase_zero"]))
    except GranwavesError as err:
        out.update({k: out.get(k, math.nan) for k in (*FORCED, *G_FREE)})
        problems.append(f"forced resonance: {err}")
    return out, "; ".join(problems) or "ok"
