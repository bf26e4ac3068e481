"""The omega* estimators (one record each, under every name each goes by) and the spectrum
estimates an analysis file holds."""

from __future__ import annotations

from granwaves.contract import units
from granwaves.contract.records import Estimator, SpectrumEstimate

_OMEGA = units.ANGULAR_FREQUENCY
ACF_METHOD = "autocorrelation_first_maximum"
GAUSSIAN_METHOD = "gaussian_peak"
OSCILLATOR_METHOD = "damped_oscillator_fit"
JACKKNIFE = "delete-one-block jackknife"
BLOCK_SPREAD = ("delete-one-group jackknife over n_blocks groups of Welch segments (analyses "
                "made before it: spread of the per-block fits / sqrt(n_blocks))")

ESTIMATORS = (
    Estimator("autocorrelation", "omega_star_autocorrelation", ACF_METHOD, "omega_star",
              "autocorrelation first maximum",
              "2 pi / tau_1, tau_1 the first maximum of the autocorrelation of u_hat_z after "
              f"its first zero (cubic-refined; the paper's); standard error: {JACKKNIFE}"),
    Estimator("gaussian_peak", "omega_peak_gaussian", GAUSSIAN_METHOD, "gaussian_centre",
              "Gaussian PSD peak",
              "centre of a Gaussian fitted to the Welch PSD above half its height; standard "
              f"error: {BLOCK_SPREAD}"),
    Estimator("damped_oscillator", "omega0_oscillator", OSCILLATOR_METHOD, "oscillator_omega0",
              "damped-oscillator fit",
              "omega_0 of a damped-oscillator line shape fitted to the whole PSD peak; "
              f"standard error: {BLOCK_SPREAD}"),
)
ESTIMATOR_BY_NAME = {e.name: e for e in ESTIMATORS}
ESTIMATOR_NAMES = tuple(ESTIMATOR_BY_NAME)
#: The omega* the datasets call omega_star unless the workflow config chooses another: the
#: published study's (config/config.yaml), so that a run analysed by hand gives its numbers.
DEFAULT_ESTIMATOR = "damped_oscillator"

SPECTRUM_ESTIMATES = (
    SpectrumEstimate("omega_star_autocorrelation", "omega_star", ACF_METHOD, _OMEGA,
                     "omega* from the first maximum of the autocorrelation",
                     f"standard error of omega_star_autocorrelation ({JACKKNIFE})"),
    SpectrumEstimate("omega_peak_gaussian", "gaussian_centre", GAUSSIAN_METHOD, _OMEGA,
                     "centre of a Gaussian fit of the PSD peak",
                     "standard error of omega_peak_gaussian (block spread)"),
    SpectrumEstimate("fwhm_gaussian", "gaussian_fwhm", GAUSSIAN_METHOD, _OMEGA,
                     "FWHM of the Gaussian fit of the PSD peak",
                     "standard error of fwhm_gaussian (block spread)"),
    SpectrumEstimate("omega0_oscillator", "oscillator_omega0", OSCILLATOR_METHOD, _OMEGA,
                     "omega_0 of a damped-oscillator fit of the PSD",
                     "standard error of omega0_oscillator (block spread)"),
    SpectrumEstimate("quality_oscillator", "oscillator_quality", OSCILLATOR_METHOD,
                     units.DIMENSIONLESS,
                     "quality factor Q of the damped-oscillator fit",
                     "standard error of quality_oscillator (block spread)"),
    SpectrumEstimate("fwhm_oscillator", "oscillator_fwhm", OSCILLATOR_METHOD, _OMEGA,
                     "FWHM of the damped-oscillator line",
                     "standard error of fwhm_oscillator (block spread)"),
)
SPECTRUM_ESTIMATE_BY_NAME = {q.name: q for q in SPECTRUM_ESTIMATES}
#: The spectrum estimates stacked into spontaneous.nc (each with its _stderr).
SPONTANEOUS_ESTIMATES = ("omega_star_autocorrelation", "omega_peak_gaussian",
                         "omega0_oscillator", "fwhm_gaussian")
