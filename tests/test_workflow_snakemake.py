"""The caching contract and config validation, through Snakemake itself (SPEC §1, §7).

The workflow runs in a scratch copy with a stand-in `granwaves` on PATH that only creates
the files each rule names (-o/--pdf/--png): the jobs Snakemake schedules are real, the
numbers are not (the engine is not exercised here).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from granwaves.pipeline.resolve import plan

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
TIMEOUT_S = 120
FAKE = """#!/usr/bin/env bash
# Stand-in for granwaves: create the files named after its output options.
while [ $# -gt 0 ]; do
  case "$1" in
    -o|--output|--pdf|--png|--fit-csv|--runs-csv)
      mkdir -p "$(dirname "$2")"; echo x > "$2"; shift;;
  esac
  shift
done
"""


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    wd = tmp_path_factory.mktemp("wf")
    shutil.copy(REPO / "Snakefile", wd)
    shutil.copytree(REPO / "workflow", wd / "workflow")
    shutil.copytree(REPO / "config", wd / "config")
    shutil.copytree(REPO / "src" / "granwaves", wd / "src" / "granwaves",
                    ignore=shutil.ignore_patterns("__pycache__"))
    bindir = wd / "bin"
    bindir.mkdir()
    (bindir / "granwaves").write_text(FAKE)
    (bindir / "granwaves").chmod(0o755)
    return wd


def smk(wd, *args, config="config/test.yaml"):
    env = {**os.environ, "PATH": f"{wd / 'bin'}:{os.environ['PATH']}"}
    return subprocess.run([SNAKEMAKE, "--configfile", config, *args], cwd=wd, env=env,
                          capture_output=True, text=True, timeout=TIMEOUT_S)


def scheduled(wd, config="config/test.yaml") -> dict[str, int]:
    """{rule: count} of the jobs a dry run would execute."""
    res = smk(wd, "-n", "--quiet", "rules", config=config)
    assert res.returncode == 0, res.stderr
    counts = {}
    for line in (res.stdout + res.stderr).splitlines():
        m = re.match(r"^(\w+)\s+(\d+)$", line.strip())
        if m and m.group(1) != "total":
            counts[m.group(1)] = int(m.group(2))
    return counts


def variant_config(wd, name, edit) -> str:
    cfg = yaml.safe_load((wd / "config" / "test.yaml").read_text())
    edit(cfg)
    path = wd / "config" / name
    path.write_text(yaml.safe_dump(cfg))
    return f"config/{name}"


@pytest.fixture(scope="module")
def complete(workdir):
    res = smk(workdir, "-j2")
    assert res.returncode == 0, res.stderr[-3000:]
    return workdir


def test_complete_run_leaves_nothing_to_do(complete):
    assert scheduled(complete) == {}
    for n in (1, 2, 3):
        assert (complete / f"results/figures/fig{n}.png").exists()
    logs = list((complete / "logs" / "simulate").rglob("*.log"))
    runs = plan(yaml.safe_load((complete / "config" / "test.yaml").read_text()))
    assert len(logs) == len(runs)  # one log per run job


def test_one_new_axis_value_schedules_only_its_run_and_dependents(complete):
    cfg = variant_config(complete, "more.yaml", lambda c: c["studies"]["spontaneous"]
                         ["sweeps"][0]["axes"]["phi"].append(0.765))
    jobs = scheduled(complete, cfg)
    assert jobs.get("simulate") == 1 and jobs.get("analyse") == 1
    assert jobs.get("run_config_spontaneous") == 1 and "run_config_forced" not in jobs
    assert "reduce_forced" not in jobs
    assert {"reduce_spontaneous", "reduce_rheology", "figure"} <= set(jobs)


def test_equal_values_are_one_run(complete):
    def respell(c):
        axes = c["studies"]["spontaneous"]["sweeps"][0]["axes"]
        axes["phi"] = [f"{v:.4e}" for v in axes["phi"]]  # e.g. "7.8000e-01" for 0.78
        c["run_defaults"]["kn"] = int(c["run_defaults"]["kn"])
    assert scheduled(complete, variant_config(complete, "respelt.yaml", respell)) == {}


def test_new_axis_needs_no_code_change(complete):
    cfg = variant_config(complete, "axis.yaml", lambda c: c["studies"]["spontaneous"]
                         ["sweeps"][1]["axes"].update(friction=[0.4, 0.6]))
    jobs = scheduled(complete, cfg)
    assert jobs.get("simulate") == 1  # friction 0.4 is the base value: the existing run
    res = smk(complete, "-n", "--quiet", "all", config=cfg)
    assert "friction~0.6" in res.stdout + res.stderr


def test_plotting_option_reruns_only_that_figure(complete):
    cfg = variant_config(complete, "fig3.yaml", lambda c: c["figures"].update(fig3_phi=0.76))
    assert scheduled(complete, cfg) == {"figure": 1, "all": 1}
    cfg = variant_config(complete, "dpi.yaml", lambda c: c["figures"].update(dpi=120))
    assert scheduled(complete, cfg) == {"figure": 3, "all": 1}


def test_figure_code_change_reruns_only_figures(complete):
    module = complete / "src/granwaves/figures/fig2.py"
    time.sleep(1.1)
    module.write_text(module.read_text() + "\n")
    jobs = scheduled(complete)
    assert set(jobs) == {"figure", "all"} and jobs["figure"] == 1


@pytest.mark.parametrize("edit, names", [
    (lambda c: c["studies"]["spontaneous"]["sweeps"][0]["axes"].update(phii=[0.7]), "phii"),
    (lambda c: c["run_defaults"].update(kn="stiff"), "kn"),
    (lambda c: c["studies"]["spontaneous"]["sweeps"][0]["axes"].update(phi=[1.2]), "phi"),
    (lambda c: c.update(figurs={}), "figurs"),
])
def test_bad_config_stops_before_any_job(workdir, edit, names):
    cfg = variant_config(workdir, "bad.yaml", edit)
    res = smk(workdir, "-n", config=cfg)
    assert res.returncode != 0
    assert names in res.stdout + res.stderr
    assert "Job stats" not in res.stdout + res.stderr


def test_lint_is_clean(workdir):
    res = smk(workdir, "--lint")
    assert res.returncode == 0
    assert "Lints for" not in res.stdout + res.stderr


def test_report_holds_the_three_figures(complete):
    res = smk(complete, "--report", "report.html")
    assert res.returncode == 0, res.stderr[-2000:]
    html = (complete / "report.html").read_text(errors="replace")
    for name in ("fig1.png", "fig2.png", "fig3.png", "rheology_fit.csv", "runs.csv"):
        assert name in html


BLOWING_UP_RUN = "spontaneous/phi~0.8/"
FAKE_BLOWUP = f"""#!/usr/bin/env bash
# Stand-in whose simulate of {BLOWING_UP_RUN} fails like a real blow-up (engine tests show
# that `granwaves simulate` then exits 3 and writes no output); everything else succeeds.
if [ "$1" = simulate ] && [[ "$*" == *{BLOWING_UP_RUN}* ]]; then
  echo "granwaves simulate: simulation blew up at step 123" >&2; exit 3
fi
""" + FAKE.split("\n", 2)[2]


def test_blown_up_run_fails_alone_with_keep_going(workdir, tmp_path):
    """SPEC §7 / issue 7 item 3: the sweep goes on; Snakemake reports the one failed job."""
    wd = tmp_path / "wf"
    shutil.copytree(workdir, wd, ignore=shutil.ignore_patterns("results", "logs", ".snakemake"))
    (wd / "bin" / "granwaves").write_text(FAKE_BLOWUP)
    res = smk(wd, "-j2", "--keep-going", "all")
    assert res.returncode != 0
    failed = re.findall(r"Error in rule (\w+):", res.stderr)
    assert failed == ["simulate"], res.stderr[-2000:]
    root = wd / "results" / "runs"
    assert not (root / BLOWING_UP_RUN / "run.nc").exists()
    for run in plan(yaml.safe_load((wd / "config" / "test.yaml").read_text())):
        needs_failed = f"{run.study}/{run.path}/" == BLOWING_UP_RUN or (
            run.reference is not None and f"spontaneous/{run.reference}/" == BLOWING_UP_RUN)
        assert (root / run.study / run.path / "run.nc").exists() != needs_failed, run.path
