"""Synthetic signals with known answers, for the tests and the docs' checks.

damped_oscillator_noise: a stationary Gaussian series whose spectrum is exactly that of a
noise-driven damped harmonic oscillator x'' + (omega0/Q) x' + omega0^2 x = white noise
(its velocity or its position), synthesised in Fourier space: every Fourier mode of the
record gets an independent complex Gaussian amplitude of variance S(omega). The record is
periodic, which is immaterial for records much longer than the correlation time Q/omega0.
"""

from __future__ import annotations

import numpy as np

from granwaves.analysis.spectra import oscillator_line


def damped_oscillator_noise(rng: np.random.Generator, n_time: int, dt: float, omega0: float,
                            quality: float, line_shape: str = "velocity",
                            shape: tuple[int, ...] = ()) -> np.ndarray:
    """[*shape, n_time] series sampled every dt, spectrum oscillator_line(omega0, quality).

    Arbitrary overall scale (the estimators are scale-free)."""
    omega = 2 * np.pi * np.fft.rfftfreq(n_time, dt)
    spectrum = oscillator_line(omega, 1.0, omega0, quality, 0.0, line_shape)
    modes = (rng.standard_normal(shape + omega.shape)
             + 1j * rng.standard_normal(shape + omega.shape))
    return np.fft.irfft(np.sqrt(spectrum) * modes, n=n_time, axis=-1)
