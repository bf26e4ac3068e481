"""Spatial sort of the grains: a renumbering that changes no physics."""

import copy

import numpy as np

from granwaves.config import RunConfig
from granwaves.engine.advance import advance
from granwaves.engine.neighbours import listed_pairs
from granwaves.engine.ordering import sort_grains
from granwaves.engine.run import prepared_state

SAME_ABS_TOL = 1e-9  # [d]: sums reordered only (round-off)


def _pairs(state, ids):
    """{(original i, original j): xi} of the contacts with a tangential history."""
    rows, js = listed_pairs(state.pairs, state.n_free)
    hist = state.pairs.hist[:rows.size]
    return {tuple(sorted((ids[i], ids[j]))): h for i, j, h in zip(rows, js, hist, strict=True)
            if h != 0.0 and j < state.n_free}


def test_sort_renumbers_without_changing_the_trajectory():
    cfg = RunConfig.from_dict({"n_grains": 300, "gap_height": 16.0, "kn": 1e5,
                               "growth_strain": 1.0, "transient_strain": 1.0,
                               "record_strain": 1.0, "checkpoint_every_strain": 0.0})
    state, _ = prepared_state(cfg, "record")
    plain, moved = copy.deepcopy(state), copy.deepcopy(state)
    new_id = sort_grains(moved, cell=0.9)  # another cell than the run uses: a new order
    assert not np.array_equal(new_id, np.arange(state.n_free))
    original = np.empty_like(new_id)
    original[new_id] = np.arange(state.n_free)  # sorted grain k was grain original[k]
    for st in (plain, moved):
        advance(st, 300, cfg.shear_rate, cfg.contact_duration)
    np.testing.assert_allclose(moved.grains.pos[:state.n_free], plain.grains.pos[original],
                               atol=SAME_ABS_TOL)
    np.testing.assert_array_equal(moved.grains.diameter, plain.grains.diameter[original])
    a, b = _pairs(plain, np.arange(state.n_free)), _pairs(moved, original)
    assert len(a) > 50 and set(a) == set(b)
    assert max(abs(a[k] - b[k]) for k in a) < SAME_ABS_TOL
    # every free pair sits in the row of its smaller index (the row a rebuild searches)
    rows, js = listed_pairs(moved.pairs, moved.n_free)
    assert np.all(js > rows)
    assert np.all(np.diff(rows) >= 0)  # grouped by rows, as nbr_start says
    np.testing.assert_array_equal(np.bincount(rows, minlength=moved.n_free),
                                  np.diff(moved.pairs.nbr_start))
