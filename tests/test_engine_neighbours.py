"""Verlet list: contact history survives rebuilds, and the rebuild test never lets the list
go stale."""

import copy

import numpy as np
import pytest
from engine_states import sheared_state

from granwaves.engine.advance import advance
from granwaves.engine.neighbours import listed_pairs

HISTORY_ABS_TOL = 1e-9  # [d]; forced rebuilds only reorder sums (round-off, ~1e-15)
LOST_HISTORY_MIN_DIFF = 1e-4  # [d]; what dropping the history at a rebuild does


def _pair_history(state):
    rows, js = listed_pairs(state.pairs, state.n_free)
    return {(int(i), int(j)): h
            for i, j, h in zip(rows, js, state.pairs.hist[:rows.size], strict=True) if h != 0.0}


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
            st.counters = st.counters._replace(rebuild=True)
            if drop_history:
                st.pairs.hist[:] = 0.0
        advance(st, chunk, cfg.shear_rate, cfg.contact_duration)
    return st


def test_history_same_with_and_without_forced_rebuilds(sheared):
    cfg, state = sheared
    plain = _run(cfg, state)
    rebuilt = _run(cfg, state, rebuild_every=10)
    diff, n_pairs = _max_history_difference(plain, rebuilt)
    assert n_pairs > 50  # many sticking contacts live through the 30 rebuilds
    assert diff < HISTORY_ABS_TOL
    assert np.max(np.abs(plain.grains.pos - rebuilt.grains.pos)) < HISTORY_ABS_TOL
    # the same comparison sees it when a rebuild forgets the history
    forgetful = _run(cfg, state, rebuild_every=10, drop_history=True)
    assert _max_history_difference(plain, forgetful)[0] > LOST_HISTORY_MIN_DIFF


def _touching_pairs(state) -> set:
    """Every touching pair (free i, then free j > i or a wall grain), by brute force, with
    the walls where the next step puts them (their shifts are already advanced)."""
    n = state.n_free
    g, c = state.grains, state.counters
    pos = g.pos.copy()
    shift = np.where(np.arange(pos.shape[0] - n) < state.params.n_wall_bottom,
                     c.shift_bottom, c.shift_top)
    pos[n:, 0] = (g.wall_base + shift) % state.length
    dx = pos[None, :, 0] - pos[:n, None, 0]
    dx -= state.length * np.round(dx / state.length)
    dz = pos[None, :, 1] - pos[:n, None, 1]
    touching = np.hypot(dx, dz) < g.rad[:n, None] + g.rad[None, :]
    i, j = np.nonzero(np.triu(touching, k=1))
    return set(zip(i.tolist(), j.tolist(), strict=True))


def test_rebuild_test_never_lets_the_list_miss_a_contact(sheared):
    """With a thin skin (0.03 d, so that the rebuild test fires often), every touching pair
    is listed after each of 1500 steps, and the run follows the one that rebuilds at every
    step (the exact contact set) to round-off; a list never rebuilt after its first build
    misses contacts within the same steps."""
    cfg, state = sheared
    n_steps = 1500

    def thin_skin_run(every_step: bool, never_after_first: bool = False):
        st = copy.deepcopy(state)
        st.params = st.params._replace(skin=0.03)
        st.counters = st.counters._replace(rebuild=True)
        missed = 0
        for k in range(n_steps):
            if every_step:
                st.counters = st.counters._replace(rebuild=True)
            advance(st, 1, cfg.shear_rate, cfg.contact_duration)
            if k == 0 and never_after_first:
                # the test never fires; the list keeps its reach
                st.params = st.params._replace(skin=1e3)
            rows, js = listed_pairs(st.pairs, st.n_free)
            missed += len(_touching_pairs(st) - set(zip(rows.tolist(), js.tolist(),
                                                        strict=True)))
        return st, missed

    exact, _ = thin_skin_run(every_step=True)
    tested, missed = thin_skin_run(every_step=False)
    assert tested.counters.n_rebuilds - state.counters.n_rebuilds >= 10
    assert missed == 0
    assert np.max(np.abs(tested.grains.pos - exact.grains.pos)) < HISTORY_ABS_TOL
    stale, missed_stale = thin_skin_run(every_step=False, never_after_first=True)
    assert missed_stale > 0
    assert np.max(np.abs(stale.grains.pos - exact.grains.pos)) > 1e3 * HISTORY_ABS_TOL
