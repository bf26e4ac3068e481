"""The continuum model's prediction for one run, at that run's own measured state.

Every DEM run (and every variant: e, kappa_n, kappa_t) is compared with the model evaluated
at its own bulk phi and bulk shear rate, not at one phi per target: near phi 0.78 a bulk phi
anywhere inside a +-0.002 tolerance moves the prediction by several per cent.

Predicted for the mode sin(pi z / H) (k = pi / H), named like the DEM estimators they face:
  omega_standing_wave  pi c / H, c = gamma_dot d sqrt(f'(phi)): undamped, no free parameter;
  omega_phase_zero     where the forced u_hat_z is in phase with the force (independent of
                       g): the counterpart of a forced run's phase zero;
  omega0_oscillator,   the damped-oscillator fit (analysis.spectra.fit_oscillator_peak,
  quality_oscillator   velocity line) of the model's spectrum |chi_z(omega)|^2, i.e. of the
                       mode driven by white noise: the counterpart of a spontaneous run's
                       omega_0 and Q from the same fit (they depend on g).
Frequencies are in the run's code units (the model's omega / gamma_dot times the run's
gamma_dot_bulk, rad per code time); Q is dimensionless.

Uncertainty: each quantity F is evaluated at phi - sigma_phi, phi and phi + sigma_phi; its
standard error from phi is |F(phi + sigma) - F(phi - sigma)| / 2 (the central-difference
derivative times sigma), and the two ends are kept as well (close to phi_c the prediction is
far from linear in phi). The shear rate's error adds F sigma_gamma / gamma for frequencies,
in quadrature. The rheology parameters are taken as given (their own errors are not
propagated here).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from granwaves.analysis.spectra import OscillatorFit, fit_oscillator_peak
from granwaves.continuum.forced import (
    resonance_curves,
    standing_wave_frequency,
    zero_phase_frequency,
)
from granwaves.continuum.rheology_law import Rheology, require
from granwaves.contract import units as U

FREQUENCIES = ("omega_standing_wave", "omega_phase_zero", "omega0_oscillator")
PREDICTED = (*FREQUENCIES, "quality_oscillator")
# The model spectrum for the oscillator fit: uniform bins (as a Welch PSD's) up to the fit's
# upper end, 3 x the phase-zero frequency.
N_SPECTRUM = 150
SPECTRUM_SPAN = 3.0


def spectrum_frequencies(omega_phase_zero: float) -> np.ndarray:
    """The model spectrum's N_SPECTRUM uniform bins up to SPECTRUM_SPAN x omega_phase_zero
    (same units as omega_phase_zero)."""
    return omega_phase_zero * SPECTRUM_SPAN * np.arange(1, N_SPECTRUM + 1) / N_SPECTRUM


def fit_spectrum(omega_phase_zero: float, power) -> OscillatorFit:
    """The damped-oscillator fit (velocity line) of a model spectrum `power` [N_SPECTRUM] on
    spectrum_frequencies(omega_phase_zero), started at the phase zero with Q = 2. The fit
    takes every bin: its window ends a hair past the last one, which one rounding would
    otherwise put in or out (and so flip the fit between neighbouring phi)."""
    return fit_oscillator_peak(spectrum_frequencies(omega_phase_zero), power, omega_phase_zero,
                               omega_phase_zero / 2, "velocity",
                               fit_max=SPECTRUM_SPAN * (1 + 1e-9))


def mode_prediction(rheology: Rheology, phi: float, gap: float,
                    resolution: int = 16) -> dict[str, float]:
    """PREDICTED at base state phi between walls gap [d] apart, in model units.

    Frequencies in gamma_dot, quality dimensionless; rheology with its g (the oscillator fit
    depends on it). resolution: Chebyshev degree (16 is converged to ~1e-10 here; the
    solver checks it).
    """
    phase_zero = zero_phase_frequency(rheology, phi, gap, resolution=resolution)
    curves = resonance_curves(rheology, phi, gap, spectrum_frequencies(phase_zero),
                              resolution=resolution)
    fit = fit_spectrum(phase_zero, curves["amplitude_z"].values ** 2)
    return {"omega_standing_wave": standing_wave_frequency(rheology, phi, gap),
            "omega_phase_zero": phase_zero, "omega0_oscillator": fit.omega0,
            "quality_oscillator": fit.quality}


@dataclass(frozen=True)
class RunPrediction:
    """The model at one run's state, with the error its measured state carries.

    phi_bulk, phi_bulk_stderr, shear_rate_bulk [1/code time], shear_rate_bulk_stderr: the
    run's state; value, stderr: {name: float} for PREDICTED at phi_bulk (frequencies in rad
    per code time); at_phi_low, at_phi_high: the same at phi_bulk -/+ phi_bulk_stderr (equal
    to value where that stderr is 0); units: {name: unit}.
    """

    phi_bulk: float
    phi_bulk_stderr: float
    shear_rate_bulk: float
    shear_rate_bulk_stderr: float
    value: dict
    stderr: dict
    at_phi_low: dict
    at_phi_high: dict
    units: dict


def predict_run(rheology: Rheology, gap: float, phi_bulk: float, phi_bulk_stderr: float,
                shear_rate_bulk: float, shear_rate_bulk_stderr: float = 0.0,
                resolution: int = 16) -> RunPrediction:
    """The model's mode-1 prediction at a run's measured bulk phi and bulk shear rate.

    rheology: the fitted parameters and g; gap: H [d]; phi_bulk and its standard error;
    shear_rate_bulk [1/code time] and its standard error. Module docstring for the method.
    """
    for name, value, ok in (
            ("phi_bulk_stderr", phi_bulk_stderr, math.isfinite(phi_bulk_stderr)
             and phi_bulk_stderr >= 0),
            ("shear_rate_bulk", shear_rate_bulk, math.isfinite(shear_rate_bulk)
             and shear_rate_bulk > 0),
            ("shear_rate_bulk_stderr", shear_rate_bulk_stderr,
             math.isfinite(shear_rate_bulk_stderr) and shear_rate_bulk_stderr >= 0)):
        require(name, value, "a finite number >= 0 (> 0 for the rate)", ok)
    phi_c = rheology.phi_c
    require("phi_bulk", phi_bulk, f"0 < phi_bulk - stderr and phi_bulk + stderr < phi_c = "
            f"{phi_c!r} (stderr {phi_bulk_stderr!r})",
            0 < phi_bulk - phi_bulk_stderr and phi_bulk + phi_bulk_stderr < phi_c)

    def in_code_units(model):
        return {k: v * shear_rate_bulk if k in FREQUENCIES else v for k, v in model.items()}

    centre = in_code_units(mode_prediction(rheology, phi_bulk, gap, resolution))
    if phi_bulk_stderr > 0:
        low, high = (in_code_units(mode_prediction(rheology, p, gap, resolution))
                     for p in (phi_bulk - phi_bulk_stderr, phi_bulk + phi_bulk_stderr))
    else:
        low = high = centre
    stderr = {}
    for name in PREDICTED:
        from_phi = abs(high[name] - low[name]) / 2
        from_rate = (centre[name] * shear_rate_bulk_stderr / shear_rate_bulk
                     if name in FREQUENCIES else 0.0)
        stderr[name] = math.hypot(from_phi, from_rate)
    units = {name: U.ANGULAR_FREQUENCY if name in FREQUENCIES else U.DIMENSIONLESS
             for name in PREDICTED}
    return RunPrediction(phi_bulk=float(phi_bulk), phi_bulk_stderr=float(phi_bulk_stderr),
                         shear_rate_bulk=float(shear_rate_bulk),
                         shear_rate_bulk_stderr=float(shear_rate_bulk_stderr), value=centre,
                         stderr=stderr, at_phi_low=low, at_phi_high=high, units=units)
