"""The analysis file's spec: what `granwaves analyse` writes per mode of a spontaneous run."""

from __future__ import annotations

from granwaves.contract import units as U
from granwaves.contract.estimators import OSCILLATOR_METHOD
from granwaves.contract.records import FileSpec, Section
from granwaves.contract.records import attribute as _attr
from granwaves.contract.records import entry as _e

#: The per-mode variables of a spontaneous run's analysis file (analysis/modes.py).
MODE_ANALYSIS = FileSpec(
    "The analysis file: the spectrum of every mode (spontaneous runs)",
    "`granwaves analyse` adds these to a spontaneous run's analysis file (beside the mode-1 "
    "spectrum and the attributes of docs/analysis.md): for each mode n and component of "
    "u_hat, the damped-oscillator fit of its Welch PSD, and the polarisation of the mode "
    "from the cross-spectrum of u_hat_x and u_hat_z over the half-power band of the u_hat_z "
    "peak. A mode the fit cannot measure is NaN with the reason in `mode_status`.",
    (Section("Coordinates", (
        _e("mode", "mode", "1", "n of the projection on sin(n pi z / H)", "1..n_modes"),
        _e("component", "component", "1", "velocity component of u_hat", "x, z"),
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

