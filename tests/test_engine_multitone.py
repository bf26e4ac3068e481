"""Several forcing tones in one run measure the same response as one tone per run, as the
forced study uses them: three tones of F/sqrt(3) each (the total power of
one tone of F) against one tone of F per run, at three frequencies, in one cell of fixed
length (forced runs take their reference's L).

Slow: a spontaneous reference run of the paper cell (2000 grains, H = 40 d, phi 0.78, kn =
1e5; 82 strain) that sets the cell length and the force per grain, as the workflow sets them
for its forced runs, then four forced runs of 362 strain each (~25 min on one core).

Why F/sqrt(3) and not F per tone: the summed forcing shifts the mean state. At a fixed L
three tones of F each gave P = 66.3 and bulk phi 0.7837 against P = 51.8-60.0 and 0.7783-0.7818
for the single tones (README). That shift is a change of the base flow, not cross-talk, so
the comparison below allows for it explicitly: each run's omega* scales as sqrt(P) (the
paper's units), so a P difference moves a tone along the response curve by
d ln omega = -ln(P_multi/P_single)/2, whose effect (slope of the multi run's own curve times
that shift) is added in quadrature to the lock-in errors. This test therefore checks the
tones' independence (no cross-talk, no lock-in leakage, no interaction beyond the base
state); the base-state shift itself is not resolved by four runs (the single runs' P
scatter by ~7 % at one L: the wall layers remember their history) and is checked where it
matters, by the forced study's amplitude variants (forced.nc: linearity test, P per point).
"""

import numpy as np
import pytest
from engine_states import EARLIER_NUMERICS

from granwaves.analysis.summary import forced_response
from granwaves.config import RunConfig
from granwaves.engine.run import simulate

pytestmark = pytest.mark.slow

CELL = {**EARLIER_NUMERICS, "n_grains": 2000, "gap_height": 40.0, "phi": 0.78, "kn": 1.0e5,
        "restitution": 0.5,
        "growth_strain": 2.0, "transient_strain": 60.0, "record_strain": 300.0,
        "samples_per_strain": 40.0, "checkpoint_every_strain": 0.0, "seed": 1}
# The reference run: the L feedback on the bulk phi during the transient, a record for P and
# the number density n.
REFERENCE = {**CELL, "record_strain": 20.0, "forcing": []}
# Force density of one tone [P/d]; a force per grain f = FORCE_DENSITY P / n (d = 1), as
# the workflow converts its forcing_amplitude: the paper's F_z^ref ~ 0.025 P/d. Not
# stronger: the study found the response near resonance already amplitude-dependent at
# 0.0288 P/d per tone (README, linearity), and a single tone of F must stay linear here.
FORCE_DENSITY = 0.025
# Below, near and above the resonance (omega* ~ 3.3 for this cell in the paper study's
# runs); incommensurate.
OMEGAS = (1.8, 3.6, 6.0)
N_SIGMA = 3.0


@pytest.fixture(scope="module")
def reference():
    """(cell length [d], force per grain of one tone) from the spontaneous reference run."""
    ds = simulate(RunConfig.from_dict(REFERENCE), progress=None)
    return ds.attrs["cell_length"], FORCE_DENSITY * ds.attrs["pressure"] / ds.attrs[
        "number_density"]


def _run(cell_length, tones):
    cfg = RunConfig.from_dict({**CELL, "cell_length": cell_length, "forcing": [
        {"direction": "z", "amplitude": a, "angular_frequency": w} for w, a in tones]})
    ds = simulate(cfg, progress=None)
    return forced_response(ds).sel(component="z"), float(ds.attrs["pressure"])


@pytest.fixture(scope="module")
def runs(reference):
    cell_length, force = reference
    multi = _run(cell_length, [(w, force / np.sqrt(3.0)) for w in OMEGAS])
    singles = [_run(cell_length, [(w, force)]) for w in OMEGAS]
    return multi, singles


def test_multi_tone_matches_single_tones(runs):
    (multi, p_multi), singles = runs
    log_omega = np.log(multi.angular_frequency.values)
    for name in ("chi_amplitude", "phase"):
        slope = np.gradient(multi[name].values, log_omega)  # d value / d ln omega
        for q, (single, p_single) in enumerate(singles):
            m = multi.isel(tone=q)
            s = single.isel(tone=0)
            assert float(m.angular_frequency) == float(s.angular_frequency) == OMEGAS[q]
            diff = float(m[name] - s[name])
            if name == "phase":
                diff = (diff + np.pi) % (2 * np.pi) - np.pi
            base = slope[q] * 0.5 * np.log(p_multi / p_single)
            err = float(np.sqrt(m[f"{name}_stderr"] ** 2 + s[f"{name}_stderr"] ** 2
                                + base ** 2))
            assert abs(diff) < N_SIGMA * err, (OMEGAS[q], name, float(m[name]),
                                               float(s[name]), err, p_multi, p_single)

