"""`make plan`: a Snakemake dry run's output read for the runs it schedules (pipeline.dry_run)
and `granwaves workflow-estimate --dry-run-log` pricing only those."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from granwaves.cli import main
from granwaves.errors import PlanError
from granwaves.pipeline.dry_run import read_dry_run
from granwaves.pipeline.resolve import cpu_seconds, plan
from granwaves.pipeline.workflow_config import read_workflow_config

REPO = Path(__file__).resolve().parents[1]
TABLE = """Job stats:
job         count
--------  -------
simulate        2
all             1
total           3
"""


def simulate_line(root: str, key: str) -> str:
    """The simulate rule's shell command as a dry run with --printshellcmds shows it."""
    return (f"Shell command: touch {root}/logs/simulate/{key}.log.attempts && granwaves "
            f"simulate {root}/runs/{key}/config.yaml -o {root}/runs/{key}/run.nc >> "
            f"{root}/logs/simulate/{key}.log.attempts 2>&1")


def dry_run_text(root: str, keys: list[str]) -> str:
    return "\n".join(["granwaves: 2 files made by other analysis code than this checkout's, "
                      "remade:", "  results/x/analysis.nc", "Building DAG of jobs...", TABLE,
                      *[simulate_line(root, k) for k in keys], TABLE,
                      "This was a dry-run (flag -n)."])


def test_the_scheduled_runs_and_one_job_table():
    keys = ["spontaneous/phi~0.78/seed~1", "forced/omega_ratio~0.4+0.97/phi~0.78/seed~1"]
    dry = read_dry_run(dry_run_text("results", keys), "results")
    assert dry.keys == set(keys)
    assert dry.job_table == TABLE.strip() and dry.job_table.count("Job stats") == 1
    assert dry.notes == ("granwaves: 2 files made by other analysis code than this "
                         "checkout's, remade:",)


def test_nothing_to_do_schedules_nothing():
    dry = read_dry_run("Building DAG of jobs...\nNothing to be done (all requested files are "
                       "present and up to date).\n", "results")
    assert dry.keys == frozenset() and dry.job_table == ""


@pytest.mark.parametrize("text, message", [
    ("Building DAG of jobs...\nWorkflowError: granwaves: not on PATH\n", "did not finish"),
    (dry_run_text("elsewhere", ["spontaneous/phi~0.78"]), "allowed: a run under results/runs/"),
])
def test_a_failed_or_foreign_dry_run_is_refused(text, message):
    with pytest.raises(PlanError, match=message):
        read_dry_run(text, "results")


def test_workflow_estimate_prices_only_the_runs_left(tmp_path, capsys):
    config = str(REPO / "config" / "test.yaml")
    runs = plan(read_workflow_config(config))
    root = "results-tiny"
    left = runs[:3]
    log = tmp_path / "dry-run.txt"
    log.write_text(dry_run_text(root, [f"{r.study}/{r.path}" for r in left]))
    assert main(["workflow-estimate", "--summary", "-j2", "--dry-run-log", str(log),
                 config]) == 0
    out = capsys.readouterr().out
    assert f"left to run: 3 of the {len(runs)} planned runs" in out
    total = re.search(r"total +3 runs +([0-9.]+) CPU-hours", out)
    assert total and float(total.group(1)) == pytest.approx(
        sum(cpu_seconds(r.config) for r in left) / 3600, abs=0.006)
    log.write_text(dry_run_text(root, ["spontaneous/phi~0.5/seed~9"]))
    assert main(["workflow-estimate", "--dry-run-log", str(log), config]) == 2
    assert "does not plan" in capsys.readouterr().err
