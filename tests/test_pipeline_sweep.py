"""Canonical paths, sweep expansion, run resolution and the generated run schema."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from granwaves.config import json_schema
from granwaves.pipeline.resolve import PlanError, forced_run_config, plan, runtime_minutes
from granwaves.pipeline.sweep import canonical, parse_path, point_path

REPO = Path(__file__).resolve().parents[1]
REL_TOL = 1e-12


@pytest.mark.parametrize("value, text", [
    (0.78, "0.78"), (0.780, "0.78"), ("7.8e-1", "0.78"), (1e4, "10000"), (10000, "10000"),
    ("1e5", "100000"), (1e-5, "1e-05"), ([0.5, 1.1], "0.5+1.1"), ("uniform", "uniform"),
])
def test_canonical(value, text):
    assert canonical(value) == text


def test_path_round_trip():
    point = {"phi": 0.78, "omega_ratio": [0.4, 0.97], "kn": 100000}
    path = point_path(point)
    assert path == "kn~100000/omega_ratio~0.4+0.97/phi~0.78"
    assert parse_path(path) == point


def _config(**forced_axes):
    return {"studies": {
        "spontaneous": {"sweeps": [{"name": "s", "axes": {"phi": [0.76, 0.78, 0.780]}}]},
        "forced": {"base": {"forcing_amplitude": 0.025}, "sweeps": [
            {"name": "f", "axes": {"phi": [0.76], "omega_ratio": [[0.5, 1.5]],
                                   **forced_axes}}]}}}


def test_plan_dedupes_and_links_forced_runs_to_their_reference():
    runs = {(r.study, r.path): r for r in plan(_config(record_strain=[50.0]))}
    assert ("spontaneous", "phi~0.78") in runs and len(runs) == 3
    forced = runs[("forced", "omega_ratio~0.5+1.5/phi~0.76/record_strain~50")]
    assert forced.reference == "phi~0.76"  # a record length is not physics


def test_forced_tones_from_reference():
    run = next(r for r in plan(_config()) if r.study == "forced")
    cfg = forced_run_config(run.values, run.forcing, pressure=80.0, number_density=0.9,
                            omega_star=5.0, cell_length=57.5)
    assert [t.angular_frequency for t in cfg.forcing] == [2.5, 7.5]
    assert cfg.cell_length == 57.5  # the reference's cell: no feedback of its own
    # F = 0.025 P/d is a force density: per grain f = F / n.
    assert cfg.forcing[0].amplitude == pytest.approx(0.025 * 80.0 / 0.9, rel=REL_TOL)


@pytest.mark.parametrize("axes, key", [({"phi": [0.95]}, "phi"), ({"restitusion": [0.5]},
                                                                   "restitusion"),
                                       ({"kn": ["soft"]}, "kn")])
def test_bad_axis_value_names_its_key(axes, key):
    cfg = {"studies": {"spontaneous": {"sweeps": [{"axes": axes}]}}}
    with pytest.raises(PlanError, match=key):
        plan(cfg)


def test_runtime_grows_with_stiffness():
    soft, stiff = (next(iter(plan({"run_defaults": {"kn": kn}, "studies": {"spontaneous": {
        "sweeps": [{"axes": {"phi": [0.78]}}]}}}))).config for kn in (1e4, 1e6))
    assert runtime_minutes(stiff) > runtime_minutes(soft)


def test_generated_run_schema_is_current():
    on_disk = json.loads((REPO / "workflow/schemas/run.schema.json").read_text())
    assert on_disk == json.loads(json.dumps(json_schema())), \
        "regenerate: granwaves schema > workflow/schemas/run.schema.json"
