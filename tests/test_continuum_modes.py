"""The model per mode sin(n pi z / H) (continuum/modes.py; docs/continuum.md, "Modes of the
gap"): the forced problem of mode n has the exact single-mode solution, mode 1 is the
study's prediction, and the free and forced readings agree where the line is narrow."""

import math

import numpy as np
import pytest

from granwaves.continuum.forced import projected_amplitude
from granwaves.continuum.linearised import sagittal_matrix
from granwaves.continuum.modes import (
    RESOLUTION_PER_MODE,
    mode_model,
    single_mode_response,
)
from granwaves.continuum.per_run import mode_prediction
from granwaves.continuum.rheology_law import TRULSSON_2012_2D, ModelInputError

GAP = 40.0
PHI = 0.78


@pytest.mark.parametrize("mode", [1, 2, 3, 4])
def test_the_forced_problem_of_mode_n_is_solved_by_that_mode(mode):
    """Forcing sin(n pi z/H) between no-slip walls, projected on it: the collocation solution
    equals the single-mode A = -i M(k_n, omega)^-1 e_z to 1e-8 (uniform coefficients)."""
    omegas = np.array([0.5, 1.0, 1.7]) * mode * 5.0
    exact = single_mode_response(TRULSSON_2012_2D, PHI, GAP, mode, omegas)
    for j, w in enumerate(omegas):
        solved = projected_amplitude(TRULSSON_2012_2D, PHI, GAP, w, mode=mode,
                                     resolution=RESOLUTION_PER_MODE * mode)
        np.testing.assert_allclose(solved, exact[:, j], rtol=1e-8,
                                   atol=1e-8 * np.abs(exact[:, j]).max())


def test_mode_1_is_the_study_prediction():
    """n = 1 gives per_run.mode_prediction's numbers (the collocation at degree 16)."""
    for g in (0.0, 2.0):
        law = TRULSSON_2012_2D.replace(g=g)
        values, status = mode_model(law, PHI, GAP, 1)
        study = mode_prediction(law, PHI, GAP)
        assert status == "ok"
        for key in study:
            assert values[key] == pytest.approx(study[key], rel=1e-7), key


def test_free_pole_is_a_root_of_the_dispersion_relation():
    law = TRULSSON_2012_2D
    for mode in (1, 2, 3):
        values, _ = mode_model(law, PHI, GAP, mode)
        k = mode * math.pi / GAP
        # the pole w_d + i g/2 from omega_0 = |pole| and Q = |pole| / (2 Im pole)
        imag = values["omega0_free"] / (2 * values["quality_free"])
        pole = complex(math.sqrt(values["omega0_free"] ** 2 - imag**2), imag)
        m = sagittal_matrix(law.at(PHI), k, pole)
        assert abs(np.linalg.det(m)) < 1e-9 * np.abs(m).max() ** 2


def test_free_and_forced_readings_agree_on_a_narrow_line_and_part_on_a_broad_one():
    """g = 0, mode 1 (Q ~ 5): the oscillator fit of the forced spectrum and the free pole give
    omega_0 within 0.5 % and Q within 3 %; g = 2, mode 4 (Q ~ 0.5) they part by > 10 %."""
    narrow, _ = mode_model(TRULSSON_2012_2D.replace(g=0.0), PHI, GAP, 1)
    assert narrow["omega0_oscillator"] == pytest.approx(narrow["omega0_free"], rel=0.005)
    assert narrow["quality_oscillator"] == pytest.approx(narrow["quality_free"], rel=0.03)
    broad, _ = mode_model(TRULSSON_2012_2D, PHI, GAP, 4)
    assert abs(broad["omega0_oscillator"] / broad["omega0_free"] - 1) > 0.1


def test_an_overdamped_free_mode_is_nan_with_its_reason():
    values, status = mode_model(TRULSSON_2012_2D, 0.80, GAP, 4)
    assert np.isnan(values["omega0_free"]) and "overdamped" in status
    assert np.isfinite(values["omega0_oscillator"])   # the forced line is still fitted


def test_bad_mode_is_refused():
    with pytest.raises(ModelInputError, match="mode"):
        single_mode_response(TRULSSON_2012_2D, PHI, GAP, 0, [1.0])
    with pytest.raises(ModelInputError, match="mode"):
        projected_amplitude(TRULSSON_2012_2D, PHI, GAP, 1.0, mode=1.5)

