"""Defaults a user can trust by hand: a run config written by hand resolves to the published
study's numerics, `granwaves analyse` to its estimator, and `granwaves check` prices the run
(tests/test_readme.py checks that examples/run.yaml resolves to the published reference
run)."""

from __future__ import annotations

import json
from pathlib import Path

import yaml

from granwaves.analysis.defaults import DEFAULT_ESTIMATOR
from granwaves.cli import main
from granwaves.config import RunConfig
from granwaves.pipeline.resolve import cpu_seconds

REPO = Path(__file__).resolve().parents[1]
STUDY = yaml.safe_load((REPO / "config" / "config.yaml").read_text())


def test_a_hand_written_run_has_the_studys_numerics():
    cfg = RunConfig()
    for key in ("dt_fraction", "neighbour_skin"):
        assert getattr(cfg, key) == STUDY["run_defaults"][key], key


def test_analyse_defaults_to_the_studys_estimator():
    assert DEFAULT_ESTIMATOR == STUDY["analysis"]["omega_star_estimator"]


def test_check_prints_the_resolved_config_and_its_cost(tmp_path, capsys):
    run = tmp_path / "run.yaml"
    run.write_text("phi: 0.76\nkn: 5.0e+4\nrecord_strain: 150\n")
    assert main(["check", str(run)]) == 0
    resolved, notes = capsys.readouterr().out.split("\n# ", 1)
    cfg = RunConfig.from_dict(json.loads(resolved))
    assert (cfg.phi, cfg.kn, cfg.dt_fraction) == (0.76, 5.0e4, 0.08)
    assert f"expected cost {cpu_seconds(cfg) / 3600:.3g} CPU-hours" in notes
