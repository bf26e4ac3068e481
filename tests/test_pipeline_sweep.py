"""Canonical paths, sweep expansion, run resolution, the generated run schema and the
workflow schema's defaults."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import yaml

from granwaves.config import RunConfig, json_schema
from granwaves.errors import ConfigError, PlanError, SweepError
from granwaves.pipeline.resolve import (
    DEFAULT_RESULTS_ROOT,
    RUNTIME_FLOOR_MINUTES,
    forced_run_config,
    plan,
    runtime_minutes,
    simulate_priority,
    total_strain,
)
from granwaves.pipeline.sweep import expand_group
from granwaves.points import (
    canonical,
    condition_path,
    group_replicas,
    normalise,
    parse_value,
    point_path,
)

REPO = Path(__file__).resolve().parents[1]
REL_TOL = 1e-12


@pytest.mark.parametrize("value, text", [
    (0.78, "0.78"), (0.780, "0.78"), ("7.8e-1", "0.78"), (1e4, "10000"), (10000, "10000"),
    ("1e5", "100000"), (1e-5, "1e-05"), ([0.5, 1.1], "0.5+1.1"), ("uniform", "uniform"),
])
def test_canonical(value, text):
    assert canonical(value) == text


def test_path_names_the_point_and_values_round_trip():
    point = {"phi": 0.78, "omega_ratio": [0.4, 0.97], "kn": 100000}
    assert point_path(point) == "kn~100000/omega_ratio~0.4+0.97/phi~0.78"
    assert point_path({}) == "base"
    for key, value in point.items():
        assert parse_value(canonical(value)) == normalise(value) == value, key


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
    # the swept values travel as data beside the path that names them
    assert forced.point == {"omega_ratio": [0.5, 1.5], "phi": 0.76, "record_strain": 50}
    assert forced.forcing == {"omega_ratio": [0.5, 1.5], "forcing_amplitude": 0.025}
    assert runs[("spontaneous", "phi~0.76")].point == {"phi": 0.76}


def test_forced_reference_is_the_planned_condition_whatever_its_record():
    config = _config()
    config["studies"]["spontaneous"]["sweeps"] = [
        {"name": "s", "axes": {"phi": [0.76], "record_strain": [150.0],
                               "transient_strain": [250.0]}}]
    runs = {(r.study, r.path): r for r in plan(config)}
    spontaneous = [path for study, path in runs if study == "spontaneous"]
    assert spontaneous == ["phi~0.76/record_strain~150/transient_strain~250"]
    assert runs[("forced", "omega_ratio~0.5+1.5/phi~0.76")].reference == spontaneous[0]
    # another physics (kn) still plans a reference of its own at the base record
    config["studies"]["forced"]["sweeps"][0]["axes"]["kn"] = [5.0e4]
    runs = {(r.study, r.path): r for r in plan(config)}
    assert runs[("forced", "kn~50000/omega_ratio~0.5+1.5/phi~0.76")].reference == \
        "kn~50000/phi~0.76"


def test_forced_tones_from_reference():
    run = next(r for r in plan(_config()) if r.study == "forced")
    cfg = forced_run_config(run.values, run.forcing, pressure=80.0, number_density=0.9,
                            omega_star=5.0, cell_length=57.5)
    assert [t.angular_frequency for t in cfg.forcing] == [2.5, 7.5]
    assert cfg.cell_length == 57.5  # the reference's cell: no feedback of its own
    # F = 0.025 P/d is a force density: per grain f = F / n.
    assert cfg.forcing[0].amplitude == pytest.approx(0.025 * 80.0 / 0.9, rel=REL_TOL)


def test_forced_record_too_short_for_its_lockin_blocks_is_refused():
    """A record whose lock-in blocks cannot hold a period of the lowest tone is refused when
    its config is written, naming record_strain and the shortest record that would do."""
    run = next(r for r in plan(_config()) if r.study == "forced")
    kwargs = dict(pressure=80.0, number_density=0.9, omega_star=5.0, cell_length=57.5)
    period = 2 * math.pi / 2.5                    # lowest tone 0.5 omega*
    fits = math.floor(run.config.record_strain * 0.98 / period)
    forced_run_config(run.values, run.forcing, lockin_blocks=fits, **kwargs)
    with pytest.raises(ConfigError, match=r"record_strain: .*allowed: >= \d+ for "
                       rf"{fits + 1} lock-in blocks"):
        forced_run_config(run.values, run.forcing, lockin_blocks=fits + 1, **kwargs)


@pytest.mark.parametrize("axes, key", [({"phi": [0.95]}, "phi"), ({"restitusion": [0.5]},
                                                                   "restitusion"),
                                       ({"kn": ["soft"]}, "kn")])
def test_bad_axis_value_names_its_key(axes, key):
    cfg = {"studies": {"spontaneous": {"sweeps": [{"axes": axes}]}}}
    with pytest.raises(PlanError, match=key):
        plan(cfg)


ZIP_TONES = [[0.40, 0.97, 1.61], [0.55, 1.09, 1.83]]


def _zip_config(**group):
    return {"studies": {"spontaneous": {"sweeps": [{"axes": {"phi": [0.78]}}]},
                        "forced": {"base": {"forcing_amplitude": 0.025},
                                   "sweeps": [{"name": "variants", **group}]}}}


def test_zip_rows_go_together_in_product_with_the_axes():
    config = _zip_config(axes={"phi": [0.78], "seed": [1, 2, 3]},
                         zip={"omega_ratio": ZIP_TONES, "record_strain": [90.0, 200.0]})
    forced = [r for r in plan(config) if r.study == "forced"]
    assert len(forced) == 6
    # each row of tones with its own record, never crossed with the other row's
    assert [(r.point["seed"], r.point["omega_ratio"], r.values["record_strain"])
            for r in forced] == [(seed, tones, record) for seed in (1, 2, 3)
                                 for tones, record in zip(ZIP_TONES, (90.0, 200.0), strict=True)]
    # a record is not physics: both rows of a seed share its spontaneous reference
    assert [r.reference for r in forced] == [f"phi~0.78/seed~{s}" for s in (1, 2, 3)
                                             for _ in ZIP_TONES]


def test_zip_alone_and_the_order_of_points():
    rows = expand_group(None, "g", {"seed": [1, 2], "record_strain": [90.0, 200.0]})
    assert rows == [{"seed": 1, "record_strain": 90.0}, {"seed": 2, "record_strain": 200.0}]
    assert expand_group({}, "g", {"seed": [1]}) == [{"seed": 1}]
    assert expand_group({"phi": [0.7, 0.8]}, "g", {"seed": [1, 2]}) == [
        {"phi": 0.7, "seed": 1}, {"phi": 0.7, "seed": 2},
        {"phi": 0.8, "seed": 1}, {"phi": 0.8, "seed": 2}]
    assert expand_group({"phi": [0.7], "seed": [1, 2]}) == [{"phi": 0.7, "seed": 1},
                                                            {"phi": 0.7, "seed": 2}]


WHERE = "studies.forced.sweeps[0] (variants)"


@pytest.mark.parametrize("group, problem", [
    ({"axes": {"phi": [0.78]}, "zip": {"omega_ratio": ZIP_TONES, "record_strain": [90.0]}},
     f"{WHERE}.zip: lists of lengths omega_ratio 2, record_strain 1; allowed: lists of one "
     "length (row i takes the i-th value of each)"),
    ({"axes": {"phi": [0.78]}, "zip": {"record_strain": 90.0}},
     f"{WHERE}.zip.record_strain: 90.0; allowed: a non-empty list"),
    ({"axes": {"phi": [0.78]}, "zip": {"record_strain": []}},
     f"{WHERE}.zip.record_strain: []; allowed: a non-empty list"),
    ({"axes": {"phi": [0.78]}, "zip": [90.0]},
     f"{WHERE}.zip: [90.0]; allowed: a mapping axis -> list of values"),
    ({"axes": {"phi": [0.78], "seed": [1]}, "zip": {"seed": [1, 2]}},
     f"{WHERE}.zip.seed: [1, 2], also in {WHERE}.axes; allowed: each axis in axes or in zip, "
     "not both"),
    ({"axes": {}, "zip": {}},
     f"{WHERE}.axes: {{}}; allowed: a mapping axis -> list of values (or a non-empty zip)"),
    ({"axis": {"phi": [0.78]}},
     f"{WHERE}.axis: unknown key (given {{'phi': [0.78]}}) (did you mean 'axes'?); allowed: "
     "axes, name, zip"),
    ({"axes": {"phi": [0.78]}, "zipped": {"seed": [1]}},
     f"{WHERE}.zipped: unknown key (given {{'seed': [1]}}) (did you mean 'zip'?); allowed: "
     "axes, name, zip"),
])
def test_bad_zip_or_group_key_names_its_path(group, problem):
    with pytest.raises(PlanError) as err:
        plan(_zip_config(**group))
    assert problem in err.value.problems


def test_the_workflow_schema_takes_a_zip_group():
    from granwaves.pipeline.workflow_config import schema_problems

    config = yaml.safe_load((REPO / "config/config.yaml").read_text())
    config["studies"]["forced"]["sweeps"].append(
        {"name": "variants", "zip": {"omega_ratio": ZIP_TONES, "record_strain": [90.0, 200.0]}})
    assert schema_problems(config) == []


def test_expand_group_says_every_problem_at_once():
    with pytest.raises(SweepError) as err:
        expand_group({"phi": []}, "g", {"seed": [1, 2], "kn": [1e5], "phi": 7})
    assert err.value.problems == [
        "g.axes.phi: []; allowed: a non-empty list",
        "g.zip.phi: 7; allowed: a non-empty list",
        "g.zip: lists of lengths seed 2, kn 1; allowed: lists of one length "
        "(row i takes the i-th value of each)"]


def test_runtime_grows_with_stiffness():
    # records long enough that neither request sits at the runtime floor
    soft, stiff = (next(iter(plan({"run_defaults": {"kn": kn, "record_strain": 20000.0},
                                   "studies": {"spontaneous": {
        "sweeps": [{"axes": {"phi": [0.78]}}]}}}))).config for kn in (1e4, 1e6))
    assert runtime_minutes(soft) > RUNTIME_FLOOR_MINUTES
    assert runtime_minutes(stiff) > runtime_minutes(soft)


def test_generated_run_schema_is_current():
    on_disk = json.loads((REPO / "workflow/schemas/run.schema.json").read_text())
    assert on_disk == json.loads(json.dumps(json_schema())), \
        "regenerate: granwaves schema > workflow/schemas/run.schema.json"


def test_schema_defaults_are_the_packages():
    """A key the config leaves out gets the package's default (the rules pass only the keys
    that are set); the schema's `default`s say the same."""
    from granwaves.analysis import defaults as analysis
    from granwaves.datasets import defaults as datasets

    props = yaml.safe_load((REPO / "workflow/schemas/config.schema.yaml").read_text())[
        "properties"]

    def default(section, key):
        return props[section]["properties"][key]["default"]

    assert default("analysis", "omega_star_estimator") == analysis.DEFAULT_ESTIMATOR
    assert default("analysis", "spectrum_blocks") == analysis.DEFAULT_SPECTRUM_BLOCKS
    assert default("analysis", "lockin_blocks") == analysis.DEFAULT_LOCKIN_BLOCKS
    assert (default("continuum", "omega_ratio_min"), default("continuum", "omega_ratio_max")) \
        == datasets.DEFAULT_OMEGA_RATIO_RANGE
    assert default("continuum", "n_omega") == datasets.DEFAULT_N_OMEGA
    assert default("error_budget", "omega0") == datasets.DEFAULT_OMEGA0_BUDGET
    assert default("error_budget", "forced_amplitude") == datasets.DEFAULT_AMPLITUDE_BUDGET
    assert props["results_root"]["default"] == DEFAULT_RESULTS_ROOT


def test_replicas_of_a_condition_are_grouped_by_everything_but_the_seed():

    points = [{"phi": 0.78, "seed": 1}, {"phi": 0.8, "seed": 1}, {"phi": 0.78, "seed": 2},
              {"phi": 0.78, "restitution": 0.1, "seed": 1}, {"phi": 0.780, "seed": 3}]
    assert group_replicas(points) == {"phi~0.78": [0, 2, 4], "phi~0.8": [1],
                                      "phi~0.78/restitution~0.1": [3]}
    assert condition_path({"seed": 2}) == "base"


def test_a_condition_is_its_physics_not_its_seed_or_record():
    points = [{"phi": 0.76, "seed": 1, "record_strain": 150.0},
              {"phi": 0.76, "seed": 2, "neighbour_skin": 0.3}, {"phi": 0.76, "kn": 5e4}]
    assert condition_path(points[0]) == "phi~0.76"
    assert group_replicas(points) == {"phi~0.76": [0, 1], "kn~50000/phi~0.76": [2]}


def test_forced_runs_can_start_from_their_reference():
    config = {**_config(), "results_root": "results-x"}
    config["studies"]["forced"]["start_from_reference"] = True
    runs = {(r.study, r.path): r for r in plan(config)}
    forced = runs[("forced", "omega_ratio~0.5+1.5/phi~0.76")]
    assert forced.values["start_from"] == "results-x/runs/spontaneous/phi~0.76/run.nc"
    spontaneous = runs[("spontaneous", "phi~0.76")].config
    assert spontaneous.start_from is None
    # no preparation: the planned cost is the transient and the record
    cfg = RunConfig.from_dict(forced.values)
    assert total_strain(cfg) == cfg.transient_strain + cfg.record_strain
    config["studies"]["spontaneous"]["start_from_reference"] = True
    with pytest.raises(PlanError, match="only under studies.forced"):
        plan(config)


def test_runs_with_a_checkpoint_first_then_the_longest():
    short, long = RunConfig(record_strain=50.0), RunConfig(record_strain=500.0, n_grains=8000)
    assert simulate_priority(long, False) > simulate_priority(short, False)
    assert simulate_priority(short, True) > simulate_priority(long, False)
