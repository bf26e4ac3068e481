"""The stationarity check of a record (analysis.stationarity) and what the datasets do with a
run that fails it (datasets.conditions: left out of its condition's pooled values)."""

from __future__ import annotations

import numpy as np
import pytest
import synthetic_runs as syn

from granwaves.analysis.series import AnalysisError
from granwaves.analysis.stationarity import record_stationarity
from granwaves.config import RunConfig
from granwaves.contract.replicas import halves_drift


@pytest.fixture(scope="module")
def run():
    return syn.run_dataset(RunConfig.from_dict({"n_grains": 200, "gap_height": 12.0,
                                                "record_strain": 200.0}), seed=3)


def test_a_steady_record_passes_and_a_compacting_bulk_fails(run):
    """White noise about a constant passes; a bulk phi that creeps by 0.002 over the record
    (the lowest phi of the paper cell compacting) fails on phi_bulk alone, P still steady."""
    rng = np.random.default_rng(5)
    n = run.sizes["time"]
    steady = run.copy(deep=True)
    steady["phi_bulk_series"].values[:] = 0.74 + 2e-4 * rng.standard_normal(n)
    checks = record_stationarity(steady)
    assert checks["stationarity_passed"] == 1 and checks["stationarity_failures"] == "none"
    # the block error of the mean, from 4 blocks (3 dof)
    assert checks["phi_bulk_stderr"] == pytest.approx(2e-4 / np.sqrt(n), rel=0.6)
    drifting = steady.copy(deep=True)
    drifting["phi_bulk_series"].values[:] += np.linspace(0, 0.002, n)
    checks = record_stationarity(drifting)
    assert checks["stationarity_passed"] == 0 and checks["stationarity_failures"] == "phi_bulk"
    assert checks["stationarity_phi_bulk_drift"] == pytest.approx(0.001, rel=0.1)


def test_a_drifting_pressure_fails(run):
    drifting = run.copy(deep=True)
    p = drifting["pressure"].values
    p += np.linspace(0, 0.5, p.size) * p.mean()
    assert record_stationarity(drifting)["stationarity_failures"] == "pressure"


def test_false_alarms_are_rare_on_white_noise():
    """3 combined standard errors with 5 blocks per half (4 dof each): a stationary series
    fails in about 1-2 % of records."""
    rng = np.random.default_rng(6)
    fails = sum(abs(d) > 3 * e for d, e in (halves_drift(rng.standard_normal(2000))
                                            for _ in range(400)))
    assert fails / 400 < 0.05


def test_short_series_are_refused():
    with pytest.raises(AnalysisError, match="series: 10 samples"):
        halves_drift(np.arange(10.0))


def test_a_non_stationary_replica_leaves_its_condition_pooled_value():
    """Three replicas of one condition, the third an outlier that failed the check: the
    pooled value is the other two's; a condition whose only replica failed is pooled over
    it and flagged."""
    from granwaves.contract.spontaneous import POOLED_QUANTITIES
    from granwaves.datasets.conditions import pool_conditions

    points = [{"phi": 0.78, "seed": s} for s in (1, 2, 3)] + [{"phi": 0.8, "seed": 1}]
    values = np.array([4.0, 4.02, 5.0, 6.0])
    errors = np.full(4, 0.02)
    quantities = {q: (values, errors, np.full(4, 3.0)) for q, *_ in POOLED_QUANTITIES}
    stationary = np.array([True, True, False, False])
    ds = pool_conditions([f"r{i}" for i in range(4)], points, ["g"] * 4, quantities,
                         stationary)
    assert ds["condition"].tolist() == ["phi~0.78", "phi~0.8"]
    assert ds["n_replicas"].tolist() == [3, 1]
    assert ds["n_pooled"].tolist() == [2, 1]
    assert ds["condition_stationary"].tolist() == [1, 0]
    assert ds["pooled_omega0_over_shear_rate"][0] == pytest.approx(4.01)
    assert ds["condition_runs"][0] == "r0, r1"
