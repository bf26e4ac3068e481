"""The model evaluated at each run's own state, with the error of its bulk phi propagated."""

import math

import numpy as np
import pytest

from granwaves.continuum.dispersion import sagittal_omega
from granwaves.continuum.per_run import FREQUENCIES, PREDICTED, mode_prediction, predict_run
from granwaves.continuum.rheology_law import TRULSSON_2012_2D, ModelInputError

GAP = 40.0
RHEOLOGY = TRULSSON_2012_2D  # g = 2
PHI_STDERR = 0.002           # the study's bulk-phi tolerance


@pytest.fixture(scope="module")
def two_runs():
    """Two synthetic runs a phi tolerance's width apart, with different bulk shear rates."""
    return (predict_run(RHEOLOGY, GAP, 0.778, PHI_STDERR, 0.84, 0.01),
            predict_run(RHEOLOGY, GAP, 0.782, PHI_STDERR, 0.86, 0.01))


def test_two_runs_at_different_bulk_phi_get_different_predictions(two_runs):
    low, high = two_runs
    for name in FREQUENCIES:
        per_gamma = [run.value[name] / run.shear_rate_bulk for run in two_runs]
        # stiffer closer to phi_c: the resonance rises with phi (model units)
        assert per_gamma[1] > per_gamma[0] * 1.04, name
        assert high.value[name] != low.value[name]
    # closer to phi_c the mode is more damped: Q ~ gamma_dot / ((2 mu_c + g)(phi_c/phi - 1)
    # omega) ~ (phi_c - phi)^(1/2), since omega ~ (phi_c - phi)^(-3/2) (docs/continuum.md)
    assert high.value["quality_oscillator"] < low.value["quality_oscillator"]


def test_propagated_phi_error_matches_a_finite_difference_derivative(two_runs):
    run = two_runs[0]
    # 20x smaller than the run's stderr (the oscillator fit's own convergence noise, ~1e-7,
    # spoils derivatives below ~1e-5)
    h = 1e-4
    up, down = (mode_prediction(RHEOLOGY, run.phi_bulk + s, GAP) for s in (h, -h))
    for name in PREDICTED:
        rate = run.shear_rate_bulk if name in FREQUENCIES else 1.0
        from_phi = abs(up[name] - down[name]) / (2 * h) * PHI_STDERR * rate
        from_rate = run.value[name] * 0.01 / run.shear_rate_bulk if name in FREQUENCIES else 0
        assert run.stderr[name] == pytest.approx(math.hypot(from_phi, from_rate), rel=0.02)
    # and analytically for pi c / H, c^2 = f' = 2 b^2 / (phi_c - phi)^3: d ln omega / d phi =
    # 3 / (2 (phi_c - phi)); the difference over +-stderr exceeds the tangent by
    # (5/2)(7/2)/6 (stderr / (phi_c - phi))^2 = 0.4 % here
    omega = run.value["omega_standing_wave"]
    analytic = omega * 1.5 / (RHEOLOGY.phi_c - run.phi_bulk) * PHI_STDERR
    assert run.stderr["omega_standing_wave"] == pytest.approx(
        math.hypot(analytic, omega * 0.01 / run.shear_rate_bulk), rel=0.006)
    # the ends are the model at phi -/+ stderr
    assert run.at_phi_low["omega_phase_zero"] < run.value["omega_phase_zero"] < \
        run.at_phi_high["omega_phase_zero"]


def test_frequencies_scale_with_the_run_shear_rate_and_q_does_not():
    slow, fast = (predict_run(RHEOLOGY, GAP, 0.78, 0.0, rate) for rate in (0.8, 1.0))
    for name in FREQUENCIES:
        assert fast.value[name] / slow.value[name] == pytest.approx(1.25, rel=1e-12)
        assert slow.stderr[name] == 0.0
    assert fast.value["quality_oscillator"] == pytest.approx(
        slow.value["quality_oscillator"], rel=1e-9)


def test_oscillator_fit_of_the_model_spectrum_measures_the_mode():
    """The fit's omega_0 and Q against the complex eigenfrequency of the sagittal mode at
    k = pi/H (an oscillator's roots have |omega| = omega_0, Im omega = omega_0 / (2 Q))."""
    for phi, g in ((0.76, 2.0), (0.78, 2.0), (0.78, 0.0), (0.80, 2.0)):
        law = RHEOLOGY.replace(g=g)
        pred = mode_prediction(law, phi, GAP)
        root = sagittal_omega(law, phi, math.pi / GAP).propagating
        assert pred["omega0_oscillator"] == pytest.approx(abs(root), rel=0.02)
        assert pred["quality_oscillator"] == pytest.approx(abs(root) / (2 * root.imag),
                                                           rel=0.03)
        assert pred["omega_phase_zero"] < pred["omega0_oscillator"]
    # g changes Q, not the phase zero
    damped, free = (mode_prediction(RHEOLOGY.replace(g=g), 0.78, GAP) for g in (2.0, 0.0))
    assert damped["omega_phase_zero"] == pytest.approx(free["omega_phase_zero"], rel=1e-9)
    assert damped["quality_oscillator"] < 0.5 * free["quality_oscillator"]


def test_bad_state_names_the_key():
    with pytest.raises(ModelInputError, match="phi_bulk"):
        predict_run(RHEOLOGY, GAP, RHEOLOGY.phi_c - 0.001, PHI_STDERR, 1.0)
    with pytest.raises(ModelInputError, match="phi_bulk_stderr"):
        predict_run(RHEOLOGY, GAP, 0.78, -0.001, 1.0)
    with pytest.raises(ModelInputError, match="shear_rate_bulk"):
        predict_run(RHEOLOGY, GAP, 0.78, PHI_STDERR, 0.0)
    assert np.isfinite(predict_run(RHEOLOGY, GAP, 0.78, 0.0, 1.0).value["omega_phase_zero"])
