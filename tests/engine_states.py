"""Hand-made engine states for the engine tests: a few grains placed by hand, walls far
away unless the test puts a grain next to them."""

from __future__ import annotations

import numpy as np

from granwaves.config import RunConfig
from granwaves.engine.integrate import IS_REBUILD
from granwaves.engine.state import State, new_state


def hand_made(cfg: RunConfig, x, z, d, vx=None, vz=None, length: float = 20.0) -> State:
    """State with free grains at (x, z) [d], diameters d, velocities (vx, vz), cell length
    `length`; the wall grains at their zero-shift positions; record arrays of one sample."""
    d = np.asarray(d, float)
    st = new_state(cfg, d, length, n_samples=1, n_sample_steps=10**9)
    n = d.size
    a = st.arrays
    a["pos"][:n, 0] = np.asarray(x, float) % length
    a["pos"][:n, 1] = z
    a["pos"][n:, 0] = a["wall_base"]
    a["vel"][:, 0] = 0.0 if vx is None else vx
    a["vel"][:, 1] = 0.0 if vz is None else vz
    a["ist"][IS_REBUILD] = 1
    st.meta = {"phase": "test"}
    return st
