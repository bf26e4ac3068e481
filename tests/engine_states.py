"""Hand-made engine states for the engine tests: a few grains placed by hand, walls far
away unless the test puts a grain next to them."""

from __future__ import annotations

import copy
import functools

import numpy as np

from granwaves.config import RunConfig
from granwaves.engine.run import prepared_state
from granwaves.engine.state import State, new_state

#: The numerics the physics tests' tolerances were set at (the schema defaults until they
#: became the published study's 0.08 and 0.3 d): the tests that check a run's physics pass
#: them explicitly, so that their numbers do not move with the defaults.
EARLIER_NUMERICS = {"dt_fraction": 0.02, "neighbour_skin": 0.1}

#: A small sheared cell: 200 grains, H = 15 d, one strain of growth and one of transient.
SHEARED = {"n_grains": 200, "gap_height": 15.0, "kn": 1e5, "growth_strain": 1.0,
           "transient_strain": 1.0, "record_strain": 1.0, "checkpoint_every_strain": 0.0}


@functools.cache
def _sheared() -> tuple[RunConfig, State]:
    cfg = RunConfig.from_dict(SHEARED)
    return cfg, prepared_state(cfg, "record")[0]


def sheared_state() -> tuple[RunConfig, State]:
    """(config, a copy of the SHEARED cell's state at the start of its record), prepared
    once per test process."""
    cfg, state = _sheared()
    return cfg, copy.deepcopy(state)


def hand_made(cfg: RunConfig, x, z, d, vx=None, vz=None, length: float = 20.0) -> State:
    """State with free grains at (x, z) [d], diameters d, velocities (vx, vz), cell length
    `length`; the wall grains at their zero-shift positions; record arrays of one sample."""
    d = np.asarray(d, float)
    st = new_state(cfg, d, length, n_samples=1, n_sample_steps=10**9)
    n = d.size
    g = st.grains
    g.pos[:n, 0] = np.asarray(x, float) % length
    g.pos[:n, 1] = z
    g.pos[n:, 0] = g.wall_base
    g.vel[:, 0] = 0.0 if vx is None else vx
    g.vel[:, 1] = 0.0 if vz is None else vz
    st.meta = {"phase": "test"}
    return st
