"""The replica policy (granwaves.contract.replicas): a run's verdict and the replicas a
condition pools."""

from __future__ import annotations

from granwaves.contract.replicas import (
    ENGINE_FAILURE,
    halves_drift,
    passes,
    run_verdict,
    select_conditions,
    select_replicas,
)


def test_a_condition_pools_its_stationary_replicas_or_all_of_them_flagged():
    stationary = [True, False, True, False, False]
    assert select_replicas([0, 1, 2], stationary).pooled == (0, 2)
    assert select_replicas([0, 1, 2], stationary).stationary
    none = select_replicas([3, 4], stationary)
    assert none.pooled == (3, 4) and none.members == (3, 4) and not none.stationary
    both = select_conditions({"a": [0, 1, 2], "b": [3, 4]}, stationary)
    assert list(both) == ["a", "b"] and both["b"] == none


def test_a_run_is_stationary_only_if_the_engine_and_the_analysis_agree():
    ok = {"stationarity_failures": "none", "stationary": 1}
    assert run_verdict(ok) == (True, "none")
    assert run_verdict({**ok, "stationarity_failures": "phi_bulk"}) == (False, "phi_bulk")
    assert run_verdict({**ok, "stationary": 0}) == (False, ENGINE_FAILURE)
    assert run_verdict({"stationarity_failures": "pressure", "stationary": 0}) == (
        False, f"pressure, {ENGINE_FAILURE}")


def test_a_step_between_the_halves_fails_and_a_constant_passes():
    step = [0.0] * 20 + [1.0] * 20
    drift, error = halves_drift(step)
    assert drift == 1.0 and error == 0.0 and not passes(drift, error)
    assert passes(*halves_drift([2.5] * 40))
