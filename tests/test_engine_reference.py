"""The engine repeats the numbers of the engine before its packed step loop.

tests/data/engine_reference.npz holds a spontaneous and a forced short run written by the
engine of commit 34a62ec (tests/engine_reference.py). On the machine that wrote it the runs
are bit-identical (BENCHMARKS.md); on another CPU round-off may differ in the last bits and
grow over the run, so the test allows 1e-9 relative: a change of the physics or of the
order of a sum inside the step moves these numbers by far more.
"""

from pathlib import Path

import numpy as np
from engine_reference import reference_arrays

REFERENCE = Path(__file__).parent / "data" / "engine_reference.npz"


def test_runs_repeat_the_engine_before():
    with np.load(REFERENCE) as ref:
        expected = {k: ref[k] for k in ref.files}
    got = reference_arrays()
    assert sorted(got) == sorted(expected)
    for key, values in expected.items():
        scale = np.max(np.abs(values)) or 1.0
        np.testing.assert_allclose(got[key], values, rtol=1e-9, atol=1e-9 * scale,
                                   err_msg=key)
