"""A run on disk is reused only if its recorded config is the one planned at its path
(pipeline/recorded.py; through Snakemake in tests/test_workflow_snakemake.py)."""

from __future__ import annotations

import pytest
import yaml

from granwaves.errors import StaleRunError
from granwaves.pipeline.recorded import check_recorded, recorded_differences
from granwaves.pipeline.resolve import forced_run_config, plan


def _config(kt_ratio=0.5):
    return {"run_defaults": {"kt_ratio": kt_ratio},
            "studies": {
                "spontaneous": {"sweeps": [{"name": "s", "axes": {"phi": [0.76, 0.78]}}]},
                "forced": {"base": {"forcing_amplitude": 0.025}, "sweeps": [
                    {"name": "f", "axes": {"phi": [0.76], "omega_ratio": [[0.5, 1.5]]}}]}}}


def _record(root, run, cfg) -> None:
    folder = root / run.study / run.path
    folder.mkdir(parents=True)
    (folder / "config.yaml").write_text(yaml.safe_dump(cfg.to_dict(), sort_keys=True))


@pytest.fixture
def recorded(tmp_path):
    """Every run of _config() recorded as workflow-config writes it (forced: with tones)."""
    for run in plan(_config()):
        cfg = run.config if run.study == "spontaneous" else forced_run_config(
            run.values, run.forcing, pressure=80.0, number_density=0.9, omega_star=5.0,
            cell_length=57.5)
        _record(tmp_path, run, cfg)
    return tmp_path


def test_the_same_plan_reuses_every_run(recorded):
    check_recorded(plan(_config()), recorded)   # forced tones and L: resolved at job time


def test_changed_defaults_refuse_naming_each_path_and_key(recorded):
    """kt_ratio changed in run_defaults: the same paths now name other runs."""
    runs = plan(_config(kt_ratio=0.7))
    with pytest.raises(StaleRunError) as err:
        check_recorded(runs, recorded)
    problems = err.value.problems
    assert len(problems) == len(runs) == 3
    assert any("spontaneous/phi~0.78: kt_ratio 0.5 on disk, 0.7 planned" in p for p in problems)
    text = err.value.one_line()
    assert "move each folder named aside to keep it, or delete it to rerun it" in text
    assert "forced/omega_ratio~0.5+1.5/phi~0.76: kt_ratio" in text


def test_no_recorded_config_is_a_new_run_and_garbage_is_named(tmp_path):
    run = next(r for r in plan(_config()) if r.study == "spontaneous")
    assert recorded_differences(run, tmp_path) is None
    folder = tmp_path / run.study / run.path
    folder.mkdir(parents=True)
    (folder / "config.yaml").write_text("phi: [unclosed")
    assert "config.yaml: not a readable run config" in recorded_differences(run, tmp_path)
    (folder / "config.yaml").write_text(yaml.safe_dump({"phi": 0.76, "kn": "soft"}))
    assert "kn" in recorded_differences(run, tmp_path)
