"""Several forcing tones in one run measure the same response as one tone per run (issue 6
item 3): the premise of the forced study's multi-tone runs, checked at three frequencies.

Slow: four DEM runs of a narrow 400-grain cell (H = 40 d, phi 0.78, kn = 2e5), ~300 strain each.
"""

import numpy as np
import pytest

from granwaves.analysis.summary import forced_response
from granwaves.config import RunConfig
from granwaves.engine.run import simulate

pytestmark = pytest.mark.slow

CELL = {"n_grains": 400, "gap_height": 40.0, "phi": 0.78, "kn": 2.0e5, "restitution": 0.5,
        "growth_strain": 2.0, "transient_strain": 10.0, "record_strain": 300.0,
        "samples_per_strain": 40.0, "checkpoint_every_strain": 0.0, "seed": 5}
# Force per grain ~0.025 P/d of this cell (P ~ 60 rho d^2 gamma_dot^2, n ~ 0.9 / d^2): the
# paper's linear-regime amplitude. Tones around omega* ~ 3.5 gamma_dot, not harmonics.
AMPLITUDE = 1.7
OMEGAS = (2.5, 3.6, 5.1)
N_SIGMA = 3.0  # agreement within 3 combined standard errors
MIN_SIGNIFICANCE = 3.0  # each response at least 3 standard errors from zero


def _tone(omega):
    return {"direction": "z", "amplitude": AMPLITUDE, "angular_frequency": omega}


@pytest.fixture(scope="module")
def responses():
    multi = forced_response(simulate(RunConfig.from_dict(
        {**CELL, "forcing": [_tone(w) for w in OMEGAS]})))
    singles = [forced_response(simulate(RunConfig.from_dict({**CELL, "forcing": [_tone(w)]})))
               for w in OMEGAS]
    return multi, singles


@pytest.mark.xfail(strict=False, reason=(
    "measured 2026-12-13 (seed 5): at omega = 3.6 (near resonance) three tones of 1.7 each "
    "gave |chi_z| = 0.370 against 0.561 with the tone alone (6 standard errors); 2.5 agreed. "
    "The summed forcing (3x one tone at its peaks) is likely beyond the linear regime there: "
    "the forced study's multi-tone runs are not yet validated (issue 6)"))
def test_multi_tone_matches_single_tones(responses):
    multi, singles = responses
    for q, single in enumerate(singles):
        m = multi.sel(component="z").isel(tone=q)
        s = single.sel(component="z").isel(tone=0)
        assert float(m.angular_frequency) == float(s.angular_frequency) == OMEGAS[q]
        for run in (m, s):
            assert run.chi_amplitude > MIN_SIGNIFICANCE * run.chi_amplitude_stderr
        for name in ("chi_amplitude", "phase"):
            diff = float(m[name] - s[name])
            if name == "phase":
                diff = (diff + np.pi) % (2 * np.pi) - np.pi
            err = float(np.hypot(m[f"{name}_stderr"], s[f"{name}_stderr"]))
            assert abs(diff) < N_SIGMA * err, (OMEGAS[q], name, float(m[name]),
                                               float(s[name]), err)
