"""The README's everyday tasks, each run as typed (or as its dry run) in a copy of the
checkout's files with this test's environment as its .venv: what a fresh clone would do.

Every row of the table must be checked here (test_every_row_is_checked): a new row needs its
check. The rows that extend a study (a new value, axis or replica) are the workflow's own
tests (tests/test_workflow_snakemake.py), which run Snakemake on them.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
TIMEOUT_S = 180
#: The first command of each row -> the test that checks it (or the workflow test that does).
ROWS = {
    "make figures": "test_make_figures_redraws_the_published_files_byte_for_byte",
    ".venv/bin/python examples/omega0_vs_phi.py": "test_the_example_draws_a_published_quantity",
    "make plan": "test_make_plan_prices_what_is_left_with_one_job_table",
    ".venv/bin/granwaves check examples/run.yaml":
        "test_the_example_run_config_is_the_published_run",
    ".venv/bin/granwaves simulate examples/run.yaml -o run.nc":
        "test_a_run_by_hand_is_checked_then_analysed",
    "CONFIG=config/test.yaml make study": "test_the_study_targets_run_the_workflow",
    "make study": "test_the_study_targets_run_the_workflow",
    "JOBS=1 make reproduce": "test_the_study_targets_run_the_workflow",
    ". .venv/bin/activate && snakemake --profile profiles/slurm":
        "test_the_cluster_command_finds_granwaves",
    # the workflow's tests run these through Snakemake
    "config/config.yaml": "test_one_new_axis_value_schedules_only_its_run_and_dependents",
    "axes": "test_new_axis_needs_no_code_change",
    "seed: [1, 2, 3]": "test_one_new_axis_value_schedules_only_its_run_and_dependents",
    "open a dataset": "test_the_dataset_snippet_runs",
}


def table_rows() -> list[tuple[str, str]]:
    """(task, first command in backquotes, or the task where none) of each row of the
    everyday-task table."""
    text = (REPO / "README.md").read_text()
    table = text.split("## Everyday tasks", 1)[1].split("\n\n", 2)[2].split("\n\n", 1)[0]
    rows = []
    for line in table.splitlines()[2:]:
        task, command = (cell.strip() for cell in line.strip("|").split("|", 1))
        found = re.search(r"`([^`]+)`", command)
        rows.append((task, found.group(1) if found else task))
    return rows


def test_every_row_is_checked():
    rows = table_rows()
    assert len(rows) >= 10
    unchecked = [command for _, command in rows if command not in ROWS]
    assert not unchecked, f"README rows without a check in {__file__}: {unchecked}"
    tests = (Path(__file__).read_text()
             + (REPO / "tests" / "test_workflow_snakemake.py").read_text())
    assert all(f"def {name}(" in tests for name in ROWS.values())


@pytest.fixture(scope="module")
def clone(tmp_path_factory):
    """The checkout's files that git tracks or would (a fresh clone's, with local edits),
    committed in a repository of their own, with this environment as their .venv."""
    if not (REPO / ".git").exists() or shutil.which("git") is None:
        pytest.skip("not a git checkout")
    if not Path(sys.executable).with_name("snakemake").exists():
        pytest.skip("no snakemake beside this python (the workflow extra)")
    root = tmp_path_factory.mktemp("clone")
    files = subprocess.run(["git", "ls-files", "-z", "--cached", "--others",
                            "--exclude-standard"], cwd=REPO, capture_output=True,
                           check=True).stdout.decode().split("\0")
    for name in filter(None, files):
        if (REPO / name).is_file():
            (root / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(REPO / name, root / name)
    (root / ".venv").symlink_to(Path(sys.prefix))
    # the venv is this one: make's install step must not reinstall it from the copy
    os.utime(root / "pyproject.toml", (0, 0))
    subprocess.run(["git", "init", "-q"], cwd=root, check=True)
    (root / ".git" / "info" / "exclude").write_text(".venv\n")  # a link: not the ignored dir
    for args in (["add", "-A"],
                 ["-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "-m", "c"]):
        subprocess.run(["git", *args], cwd=root, check=True, capture_output=True)
    return root


def shell(clone: Path, command: str, **env_vars) -> subprocess.CompletedProcess:
    """`command` in bash in the clone, as typed in a fresh shell (no venv on PATH)."""
    path = os.pathsep.join(p for p in os.environ["PATH"].split(os.pathsep)
                           if not Path(p, "granwaves").exists())
    env = {**os.environ, "PATH": path, **env_vars}
    env.pop("VIRTUAL_ENV", None)
    res = subprocess.run(["bash", "-c", command], cwd=clone, env=env, capture_output=True,
                         text=True, timeout=TIMEOUT_S)
    assert res.returncode == 0, f"{command}: {res.stdout[-2000:]}{res.stderr[-2000:]}"
    return res


def test_make_figures_redraws_the_published_files_byte_for_byte(clone):
    shell(clone, "make figures")
    status = subprocess.run(["git", "status", "--porcelain"], cwd=clone, capture_output=True,
                            text=True, check=True).stdout
    assert status == "", status


def test_the_example_draws_a_published_quantity(clone):
    import xarray as xr

    out = shell(clone, ".venv/bin/python examples/omega0_vs_phi.py").stdout
    assert (clone / "omega0_vs_phi.png").read_bytes()[:4] == b"\x89PNG"
    with xr.open_dataset(clone / "results" / "datasets" / "spontaneous.nc") as sp:
        scan = sp["condition_group"].values == "phi_scan"
        expected = sorted(zip(sp["pooled_phi_bulk"].values[scan],
                              sp["pooled_omega0_over_shear_rate"].values[scan], strict=True))
    rows = [line.split()[:2] for line in out.splitlines()[1:-1]]
    assert rows == [[f"{p:.4f}", f"{w:.3f}"] for p, w in expected]


def test_make_plan_prices_what_is_left_with_one_job_table(clone):
    out = shell(clone, "make plan").stdout
    # one job table, or none where a fresh clone of the finished study has nothing to do
    assert out.count("Job stats:") == 1 or "nothing to be done" in out, out
    left = re.search(r"left to run: (\d+) of the (\d+) planned runs", out)
    total = re.search(r"total +(\d+) runs +[0-9.]+ CPU-hours, [0-9.]+ h wall with -j2", out)
    assert left and total and int(total.group(1)) == int(left.group(1)), out
    jobs = re.search(r"^simulate +(\d+)$", out, re.M)
    assert int(left.group(1)) == (int(jobs.group(1)) if jobs else 0)


def test_the_example_run_config_is_the_published_run(clone):
    import json

    out = shell(clone, ".venv/bin/granwaves check examples/run.yaml").stdout
    resolved = json.loads(out.split("\n# ")[0])
    published = yaml.safe_load((clone / "results/runs/spontaneous/phi~0.78/seed~1/"
                                "config.yaml").read_text())
    assert resolved == published
    assert re.search(r"# expected cost [0-9.]+ CPU-hours", out)


def test_a_run_by_hand_is_checked_then_analysed(clone, tmp_path):
    """The row's two commands: simulate refuses to overwrite the run file (its first check,
    before any step; a real run takes minutes), and analyse reads a run file there (a
    synthetic one), with the study's estimator by default."""
    import synthetic_runs as syn

    from granwaves.config import RunConfig

    work = tmp_path / "by-hand"
    work.mkdir()
    (work / ".venv").symlink_to(clone / ".venv")
    shutil.copytree(clone / "examples", work / "examples")
    syn.write_run(RunConfig.from_dict({"phi": 0.78, "n_grains": 200, "gap_height": 12.0,
                                       "kn": 1.0e4, "record_strain": 1500.0}),
                  work / "run.nc")
    res = subprocess.run(["bash", "-c", ".venv/bin/granwaves simulate examples/run.yaml -o "
                          "run.nc"], cwd=work, capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and "run.nc: exists" in res.stderr
    out = shell(work, ".venv/bin/granwaves analyse run.nc").stdout
    assert "--estimator damped_oscillator" in out and "omega* by damped_oscillator" in out


def test_the_study_targets_run_the_workflow(clone):
    """make -n: the commands each target would run."""
    study = shell(clone, "make -n study").stdout
    assert "snakemake -j2 --profile profiles/local --configfile config/config.yaml" in study
    tiny = shell(clone, "CONFIG=config/test.yaml make -n study").stdout
    assert "--configfile config/test.yaml" in tiny
    one = shell(clone, "JOBS=1 make -n reproduce").stdout
    assert "snakemake -j1 " in one and "results_root=reproduction" in one


def test_the_cluster_command_finds_granwaves(clone):
    pytest.importorskip("snakemake_executor_plugin_slurm")
    out = shell(clone, ". .venv/bin/activate && snakemake --profile profiles/slurm "
                "--dry-run --quiet rules")
    text = out.stdout + out.stderr
    assert "not on PATH" not in out.stderr
    assert "simulate" in text or "Nothing to be done" in text, text


def test_the_dataset_snippet_runs(clone):
    text = (REPO / "README.md").read_text()
    snippet = text.split("```python\n", 1)[1].split("```", 1)[0]
    (clone / "snippet.py").write_text(snippet)
    out = shell(clone, ".venv/bin/python snippet.py").stdout
    assert out.startswith("granwaves ")
