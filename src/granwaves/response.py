"""The one response convention of docs/model.md, "Conventions", shared by the DEM lock-in and the
continuum model.

A velocity response to a forcing F sin(omega t) is written
    u_hat(t) = |chi| F sin(omega t + alpha),
and with the complex amplitude A = (2/T) int u_hat(t) exp(-i omega t) dt (so that
u_hat(t) = Re[A exp(i omega t)] = |A| cos(omega t + arg A)), this gives
    |chi| = |A| / F,   alpha = arg(A) + pi/2   (wrapped to (-pi, pi]).
At resonance of a driven damped oscillator the velocity is in phase with the force:
alpha = 0.
"""

from __future__ import annotations

import numpy as np


def response_from_complex_amplitude(amplitude, forcing):
    """(|chi|, alpha) from the complex velocity amplitude A and the forcing amplitude F.

    amplitude: complex A (scalar or array) with u(t) = Re[A exp(i omega t)];
    forcing: F > 0, the force density amplitude (same shape or scalar).
    Returns |chi| = |A| / F (velocity per force density) and alpha in (-pi, pi] [rad].
    """
    amplitude = np.asarray(amplitude, dtype=complex)
    forcing = np.asarray(forcing, dtype=float)
    if np.any(forcing <= 0):
        raise ValueError(f"forcing amplitude must be > 0, got {forcing!r}")
    alpha = np.angle(amplitude * 1j)  # arg(A) + pi/2, wrapped
    return np.abs(amplitude) / forcing, alpha
