"""Verlet list: contact history survives rebuilds (issue 2, "What it must show" 1)."""

import copy

import numpy as np
import pytest
from engine_states import sheared_state

from granwaves.engine.advance import advance
from granwaves.engine.integrate import IS_REBUILD
from granwaves.engine.neighbours import listed_pairs

HISTORY_ABS_TOL = 1e-9  # [d]; forced rebuilds only reorder sums (round-off, ~1e-15)
LOST_HISTORY_MIN_DIFF = 1e-4  # [d]; what dropping the history at a rebuild does


def _pair_history(state):
    rows, js = listed_pairs(state.pair_i, state.nbr, state.nbr_start, state.n_free)
    return {(int(i), int(j)): h for i, j, h in zip(rows, js, state.hist[:rows.size], strict=True)
            if h != 0.0}


def _max_history_difference(a, b):
    ha, hb = _pair_history(a), _pair_history(b)
    keys = set(ha) | set(hb)
    return max(abs(ha.get(k, 0.0) - hb.get(k, 0.0)) for k in keys), len(keys)


@pytest.fixture(scope="module")
def sheared():
    return sheared_state()


def _run(cfg, state, rebuild_every=None, drop_history=False, n_steps=300):
    st = copy.deepcopy(state)
    chunk = rebuild_every or n_steps
    for _ in range(n_steps // chunk):
        if rebuild_every:
            st.ist[IS_REBUILD] = 1
            if drop_history:
                st.hist[:] = 0.0
        advance(st, chunk, cfg.shear_rate, cfg.contact_duration)
    return st


def test_history_same_with_and_without_forced_rebuilds(sheared):
    cfg, state = sheared
    plain = _run(cfg, state)
    rebuilt = _run(cfg, state, rebuild_every=10)
    diff, n_pairs = _max_history_difference(plain, rebuilt)
    assert n_pairs > 50  # many sticking contacts live through the 30 rebuilds
    assert diff < HISTORY_ABS_TOL
    assert np.max(np.abs(plain.pos - rebuilt.pos)) < HISTORY_ABS_TOL
    # the same comparison sees it when a rebuild forgets the history
    forgetful = _run(cfg, state, rebuild_every=10, drop_history=True)
    assert _max_history_difference(plain, forgetful)[0] > LOST_HISTORY_MIN_DIFF
