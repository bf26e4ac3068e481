"""The analysis file's specs: what `granwaves analyse` writes, the spectrum and the modes
of a spontaneous run (SPONTANEOUS_ANALYSIS) or the lock-in of a forced run
(FORCED_ANALYSIS). Their global attributes (the estimates, the settings, the run's scalars)
are described in docs/analysis.md."""

from __future__ import annotations

from granwaves.contract import units as U
from granwaves.contract.estimators import OSCILLATOR_METHOD
from granwaves.contract.records import FileSpec, Section
from granwaves.contract.records import attribute as _attr
from granwaves.contract.records import entry as _e
from granwaves.contract.run_file import DIRECTION_FLAGS, MODE

#: The component coordinate of the files that hold both components of u_hat.
COMPONENT = _e("component", "component", "1", "velocity component of u_hat", "x, z")
#: The per-mode variables of a spontaneous run's analysis file (analysis/modes.py).
MODE_ANALYSIS = FileSpec(
    "The analysis file: the spectrum of every mode (spontaneous runs)",
    "`granwaves analyse` adds these to a spontaneous run's analysis file (beside the mode-1 "
    "spectrum and the attributes of docs/analysis.md): for each mode n and component of "
    "u_hat, the damped-oscillator fit of its Welch PSD, and the polarisation of the mode "
    "from the cross-spectrum of u_hat_x and u_hat_z over the half-power band of the u_hat_z "
    "peak. A mode the fit cannot measure is NaN with the reason in `mode_status`.",
    (Section("Coordinates", (
        MODE, COMPONENT,
        _e("mode_omega", "mode_omega", U.ANGULAR_FREQUENCY, "angular frequency of mode_psd",
           "uniform, 0 to the Nyquist frequency"),
    )),
     Section("Per mode and component", (
         _e("mode_omega0", ("mode", "component"), U.ANGULAR_FREQUENCY,
            "omega_0 of the damped-oscillator fit of the PSD of u_hat (mode n)",
            "NaN where the mode is not measured (mode_status)"),
         _e("mode_omega0_stderr", ("mode", "component"), U.ANGULAR_FREQUENCY,
            "standard error of mode_omega0 (block spread)", "block spread / sqrt(n_blocks)"),
         _e("mode_quality", ("mode", "component"), "1",
            "quality factor Q of the damped-oscillator fit (mode n)", "NaN as mode_omega0"),
         _e("mode_quality_stderr", ("mode", "component"), "1",
            "standard error of mode_quality (block spread)", "block spread / sqrt(n_blocks)"),
         _e("mode_status", ("mode", "component"), "1",
            "ok, or why the mode is not measured",
            "no fit / overdamped (Q < 1/2) / no peak (omega_0 outside the searched band) / "
            "drowned (line < 2 x its background, or omega_0 block error > 50 %)"),
         _e("mode_variance", ("mode", "component"), U.VELOCITY_SQUARED, "variance of u_hat",
            "over the record"),
         _e("mode_psd", ("mode", "component", "mode_omega"), U.VELOCITY_PSD,
            "Welch PSD D(omega) of u_hat (mode n)", "one-sided, integral = variance"),
     )),
     Section("Per mode", (
         _e("mode_polarisation_amplitude", "mode", "1",
            "|S_zx / S_zz|: |u_x / u_z| of the part of u_x coherent with u_z",
            "cross-spectra summed over the half-power band of the u_hat_z peak"),
         _e("mode_polarisation_amplitude_stderr", "mode", "1",
            "standard error of mode_polarisation_amplitude (block spread)", "blocks"),
         _e("mode_polarisation_phase", "mode", "rad",
            "arg(S_zx / S_zz): phase of u_x relative to u_z (> 0: u_x leads)",
            "u = Re[A exp(i omega t)], as the continuum model's u_x / u_z"),
         _e("mode_polarisation_phase_stderr", "mode", "rad",
            "standard error of mode_polarisation_phase (block spread)", "blocks"),
         _e("mode_coherence", "mode", "1", "coherence |S_zx|^2 / (S_xx S_zz) in that band",
            "1: u_x a linear response to u_z; 0: unrelated"),
         _e("mode_coherence_stderr", "mode", "1",
            "standard error of mode_coherence (block spread)", "blocks"),
         _e("mode_polarisation_status", "mode", "1", "ok, or why there is no polarisation",
            "no u_hat_z peak, or no cross-spectrum"),
     ))),
    (Section("Attributes", (
        _attr("mode_n_blocks", "1", "blocks of the per-mode errors", "the analysis's"),
        _attr("mode_estimator", "", "estimator of mode_omega0 and mode_quality",
              OSCILLATOR_METHOD),
    )),),
)



_ATTRIBUTES_ELSEWHERE = "docs/analysis.md"

#: The mode-1 spectrum of a spontaneous run (analysis.summary.spontaneous_spectrum); <signal>:
#: the series analysed (u_hat_z).
SPECTRUM_ANALYSIS = FileSpec(
    "The analysis file: the spectrum of a spontaneous run",
    "The autocorrelation and the one-sided Welch PSD (per unit angular frequency: its "
    "integral is the variance) of u_hat_z, mode 1, with the fitted lines whose parameters are "
    "the analysis file's estimates (attributes: docs/analysis.md).",
    (Section("Coordinates", (
        _e("lag", "lag", U.TIME, "time lag tau", "of the autocorrelation"),
        _e("strain_lag", "lag", "1", "gamma_dot tau (nominal shear rate)", "the same lag"),
        _e("omega", "omega", U.ANGULAR_FREQUENCY, "angular frequency", "of the PSD"),
    )),
     Section("Spectrum", (
         _e("autocorrelation", "lag", "1", "normalised autocorrelation C of <signal>",
            "C(0) = 1"),
         _e("psd", "omega", U.VELOCITY_PSD, "Welch PSD D(omega) of <signal>",
            "one-sided, integral = variance"),
         _e("psd_gaussian_fit", "omega", U.VELOCITY_PSD, "Gaussian fit of the peak",
            "the line of omega_peak_gaussian and fwhm_gaussian"),
         _e("psd_oscillator_fit", "omega", U.VELOCITY_PSD, "damped-oscillator fit of the peak",
            "the line of omega0_oscillator and quality_oscillator"),
     ))),
    (), _ATTRIBUTES_ELSEWHERE,
)

#: A spontaneous run's analysis file: its spectrum and its modes.
SPONTANEOUS_ANALYSIS = FileSpec(
    "analysis.nc of a spontaneous run", "The spectrum and the modes.",
    SPECTRUM_ANALYSIS.variables + MODE_ANALYSIS.variables, (), _ATTRIBUTES_ELSEWHERE)

_LOCKIN = ("component", "tone")


def _lockin_estimate(name: str, units: str, long_name: str) -> tuple:
    return (_e(name, _LOCKIN, units, long_name, "block mean of the lock-in"),
            _e(f"{name}_stderr", _LOCKIN, units, f"standard error of {name}", "block spread"),
            _e(f"{name}_ci_low", _LOCKIN, units, f"low end of the 95 % interval of {name}",
               "Student-t, n_blocks - 1 dof"),
            _e(f"{name}_ci_high", _LOCKIN, units, f"high end of the 95 % interval of {name}",
               "Student-t, n_blocks - 1 dof"))


#: The density modes and the cell of a Lees-Edwards run's analysis file
#: (analysis/lees_edwards.py).
DENSITY_MODE_ANALYSIS = FileSpec(
    "The analysis file: the density modes (spontaneous Lees-Edwards runs)",
    "A spontaneous Lees-Edwards run's analysis file holds the spectrum and the modes above, "
    "each mode n from its complex amplitude: the projections on sin(k_n z) and cos(k_n z), "
    "k_n = 2 pi n / L_z, taken as two quadratures of one record (the autocorrelation pooled, "
    "each Welch segment's periodogram their mean, so that every jackknife group holds both "
    "over the same span), for u_hat_x and u_hat_z, and the same for the mass-density "
    "contrast, fitted with the oscillator's position line (the density follows the "
    "displacement: its spectrum is the velocity's over omega^2) and NaN where it has no peak.",
    (Section("Per mode (Lees-Edwards cell)", (
        _e("mode_wavenumber", "mode", U.WAVENUMBER, "k_n = 2 pi n / L_z", "of each mode"),
        _e("density_omega0", "mode", U.ANGULAR_FREQUENCY,
           "omega_0 of the damped-oscillator fit (position line) of the density contrast's PSD",
           "NaN where there is no measured peak (density_status)"),
        _e("density_omega0_stderr", "mode", U.ANGULAR_FREQUENCY,
           "standard error of density_omega0 (block spread)", "block spread / sqrt(n_blocks)"),
        _e("density_quality", "mode", "1", "quality factor Q of that fit", "NaN as "
           "density_omega0"),
        _e("density_quality_stderr", "mode", "1",
           "standard error of density_quality (block spread)", "block spread / sqrt(n_blocks)"),
        _e("density_status", "mode", "1", "ok, or why the density mode is not measured",
           "as mode_status"),
        _e("density_variance", "mode", "1", "variance of the density contrast projections",
           "mean over sin and cos"),
        _e("density_psd", ("mode", "mode_omega"), U.DIMENSIONLESS_PSD,
           "Welch PSD of the density contrast (mode n, both quadratures)",
           "one-sided, integral = variance"),
    )),),
    (Section("Attributes", (
        _attr("cell", "", "the cell of the run", "lees_edwards"),
        _attr("mode_quadratures", "", "the run-file series analysed together per mode",
              "per component and the density, sin and cos"),
    )),),
)

#: A spontaneous Lees-Edwards run's analysis file: its spectrum, its modes, its density modes.
LEES_EDWARDS_ANALYSIS = FileSpec(
    "analysis.nc of a spontaneous Lees-Edwards run",
    "The spectrum and the modes, each from both quadratures, and the density modes.",
    SPONTANEOUS_ANALYSIS.variables + DENSITY_MODE_ANALYSIS.variables, (),
    _ATTRIBUTES_ELSEWHERE)

#: A forced run's analysis file (analysis.summary.forced_response).
FORCED_ANALYSIS = FileSpec(
    "The analysis file: the lock-in of a forced run",
    "The response of u_hat_x and u_hat_z (mode 1) at each forcing tone: u_hat(t) = |chi| F "
    "sin(omega (time + record_start_time) + alpha), F = n f the tone's force density "
    "(attributes: docs/analysis.md).",
    (Section("Coordinates", (
        COMPONENT,
        _e("angular_frequency", "tone", U.ANGULAR_FREQUENCY, "forcing angular frequency",
           "of the tone"),
        _e("forcing_density", "tone", U.FORCE_DENSITY, "force density F = n f of the tone",
           "n: the bulk number density"),
        _e("forcing_direction", "tone", "1", "forcing direction",
           " or ".join(DIRECTION_FLAGS.values())),
        _e("periods_per_block", "tone", "1", "forcing periods per lock-in block",
           "the record split into n_blocks blocks"),
    )),
     Section("Per component and tone", (
         *_lockin_estimate("chi_amplitude", U.SUSCEPTIBILITY, "|chi| = |A| / F"),
         *_lockin_estimate("phase", "rad", "phase alpha of u_hat"),
         _e("amplitude_real", _LOCKIN, U.VELOCITY, "Re A: in-phase amplitude of u_hat",
            "A = |chi| F exp(i alpha)"),
         _e("amplitude_imag", _LOCKIN, U.VELOCITY, "Im A: quadrature amplitude of u_hat",
            "A = |chi| F exp(i alpha)"),
         _e("amplitude_stderr_real", _LOCKIN, U.VELOCITY, "standard error of Re A",
            "block spread"),
         _e("amplitude_stderr_imag", _LOCKIN, U.VELOCITY, "standard error of Im A",
            "block spread"),
     ))),
    (), _ATTRIBUTES_ELSEWHERE,
)
