"""The caching contract, config validation and the rule-to-CLI seam, through Snakemake
itself (docs/workflow.md).

The workflow runs in a scratch copy with a stand-in `granwaves` on PATH that only creates
the files each rule names (-o/--pdf/--png; workflow-config's holds its --values): the jobs
Snakemake schedules are real, the numbers are not. The stand-in also logs each call, and
test_every_workflow_command_runs_through_the_real_cli replays those calls, the rules' own
command lines, through the real `granwaves` on synthetic run files (tests/synthetic_runs.py)
in place of the DEM: every workflow command, no engine.
"""

from __future__ import annotations

import json
import os
import re
import resource
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import synthetic_runs as syn
import yaml

from granwaves.pipeline.resolve import plan

REPO = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
TIMEOUT_S = 120
#: The results root of config/test.yaml, the stand-in study's.
ROOT = yaml.safe_load((REPO / "config" / "test.yaml").read_text())["results_root"]
FAKE_BODY = """
# Log the call (one shell-quoted line, one write) where $GRANWAVES_CALLS names a file.
if [ -n "${GRANWAVES_CALLS:-}" ]; then
  printf '%s\\n' "$(printf '%q ' "$@")" >> "$GRANWAVES_CALLS"
fi
content=x
template=""
case "$1" in
  simulate) template=run.nc;;
  analyse) template=analysis.nc;;
  workflow-reduce) template=dataset.nc;;
esac
while [ $# -gt 0 ]; do
  case "$1" in
    --values) content="$2"; shift;;
    -o|--output|--pdf|--png|--fit-csv|--runs-csv)
      mkdir -p "$(dirname "$2")"
      if [ -n "$template" ]; then cp "$(dirname "$0")/templates/$template" "$2"
      else echo "$content" > "$2"; fi
      shift;;
  esac
  shift
done
"""
FAKE = """#!/usr/bin/env bash
# Stand-in for granwaves: create the files named after its output options (workflow-config's
# config.yaml holds the --values it was given; a run, analysis or dataset file is a netCDF
# file holding only the code version that granwaves would record in it).""" + FAKE_BODY


def write_templates(folder: Path) -> None:
    """The stand-in's netCDF outputs: the attributes that record the current code's versions
    (granwaves.versions), nothing else."""
    import netCDF4

    from granwaves import versions

    folder.mkdir(parents=True, exist_ok=True)
    for name, attrs in (("run.nc", {versions.PHYSICS_ATTR: versions.PHYSICS_VERSION}),
                        ("analysis.nc", {versions.ANALYSIS_ATTR: versions.analysis_code()}),
                        ("dataset.nc", {versions.REDUCTION_ATTR: versions.reduction_code()})):
        with netCDF4.Dataset(folder / name, "w") as nc:
            nc.setncatts(attrs)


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
    write_templates(bindir / "templates")
    return wd


def smk(wd, *args, config="config/test.yaml", timeout=TIMEOUT_S, **env_vars):
    env = {**os.environ, "PATH": f"{wd / 'bin'}:{os.environ['PATH']}", **env_vars}
    return subprocess.run([SNAKEMAKE, "--configfile", config, *args], cwd=wd, env=env,
                          capture_output=True, text=True, timeout=timeout)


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
        assert (complete / f"{ROOT}/figures/fig{n}.png").exists()
    logs = list((complete / ROOT / "logs" / "simulate").rglob("*.log"))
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
    assert scheduled(complete, cfg) == {"figure": 4, "all": 1}


def test_figure_code_change_reruns_only_figures(complete):
    module = complete / "src/granwaves/figures/fig2.py"
    time.sleep(1.1)
    module.write_text(module.read_text() + "\n")
    jobs = scheduled(complete)
    assert set(jobs) == {"figure", "all"} and jobs["figure"] == 1
    shared = complete / "src/granwaves/figures/common.py"   # the figures' shared style
    time.sleep(1.1)
    shared.write_text(shared.read_text() + "\n")
    assert scheduled(complete) == {"figure": 4, "all": 1}


@pytest.mark.parametrize("edit, names", [
    (lambda c: c["studies"]["spontaneous"]["sweeps"][0]["axes"].update(phii=[0.7]),
     "phii: unknown key (given 0.7) (did you mean 'phi'?)"),
    (lambda c: c["run_defaults"].update(kn="stiff"), "run_defaults.kn: 'stiff'"),
    (lambda c: c["studies"]["spontaneous"]["sweeps"][0]["axes"].update(phi=[1.2]), "phi"),
    (lambda c: c.update(figurs={}), "figurs: unknown key (given {}) (did you mean 'figures'?)"),
    (lambda c: c["run_defaults"].update(restitutoin=c["run_defaults"].pop("restitution")),
     "run_defaults.restitutoin: unknown key (given 0.5) (did you mean 'restitution'?)"),
])
def test_bad_config_stops_before_any_job(workdir, edit, names):
    """A mistake in the config: a few lines naming the key, not the whole schema."""
    cfg = variant_config(workdir, "bad.yaml", edit)
    res = smk(workdir, "-n", config=cfg)
    out = res.stdout + res.stderr
    assert res.returncode != 0
    assert names in out and len(out.splitlines()) < 10, out
    assert "Job stats" not in out


#: Snakemake's own command line, run in this process, which reports at its exit whether numba
#: was imported (atexit: after Snakemake's sys.exit).
NUMBA_PROBE = """
import atexit, sys
atexit.register(lambda: print("numba loaded:", "numba" in sys.modules, file=sys.__stderr__))
from snakemake.cli import main
sys.argv = ["snakemake", *sys.argv[1:]]
main()
"""


@pytest.mark.parametrize("config", ["config/config.yaml", "config/test.yaml"])
def test_building_the_dag_loads_no_numba(workdir, tmp_path, config):
    """A dry run of the study (and of the tiny study), from nothing on disk, plans every job
    without importing numba: the rules' Python reads configs, plans and code stamps only."""
    wd = tmp_path / "wf"
    shutil.copytree(workdir, wd, ignore=shutil.ignore_patterns("results", ROOT, ".snakemake"))
    env = {**os.environ, "PATH": f"{wd / 'bin'}:{os.environ['PATH']}"}
    res = subprocess.run([sys.executable, "-c", NUMBA_PROBE, "--configfile", config, "-n",
                          "--quiet", "rules"], cwd=wd, env=env, capture_output=True,
                         text=True, timeout=TIMEOUT_S)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "simulate" in res.stdout + res.stderr   # the DAG was built: runs are planned
    assert "numba loaded: False" in res.stderr, res.stderr[-3000:]


def test_numbers_in_any_notation_plan_the_same_jobs(workdir):
    """`kn: 2e5` (a string to Snakemake's YAML 1.1) in run_defaults and as an axis value is
    the same number as 2.0e+5 and 200000."""
    text = (workdir / "config" / "test.yaml").read_text()
    assert "kn: 2.0e+5" in text
    (workdir / "config" / "notation.yaml").write_text(text.replace("kn: 2.0e+5", "kn: 2e5"))
    (workdir / "config" / "plain.yaml").write_text(text.replace("kn: 2.0e+5", "kn: 200000"))
    assert scheduled(workdir, "config/notation.yaml") == scheduled(workdir) \
        == scheduled(workdir, "config/plain.yaml")


def test_broken_default_config_names_its_file_and_line(workdir, tmp_path):
    wd = tmp_path / "wf"
    shutil.copytree(workdir, wd, ignore=shutil.ignore_patterns("results", "logs", ".snakemake"))
    config = wd / "config" / "config.yaml"
    config.write_text(config.read_text() + "oops: [1, 2\n")
    env = {**os.environ, "PATH": f"{wd / 'bin'}:{os.environ['PATH']}"}
    res = subprocess.run([SNAKEMAKE, "-n"], cwd=wd, env=env, capture_output=True, text=True,
                         timeout=TIMEOUT_S)
    out = res.stdout + res.stderr
    lines = len(config.read_text().splitlines())
    assert res.returncode != 0
    assert f"config/config.yaml, line {lines + 1}, column 1: not valid YAML" in out, out


def test_a_run_made_with_other_defaults_is_refused_before_any_job(complete):
    """run_defaults changed under finished runs: their paths now name other runs. The
    workflow neither reruns them silently nor reuses them: it stops, naming each folder and
    key, and says how to go on."""
    cfg = variant_config(complete, "stale.yaml",
                         lambda c: c["run_defaults"].update(restitution=0.7))
    res = smk(complete, "-n", config=cfg)
    out = res.stdout + res.stderr
    assert res.returncode != 0 and "Job stats" not in out
    assert f"{ROOT}/runs/spontaneous/phi~0.74/seed~1: restitution 0.5 on disk, 0.7 planned" in out
    assert "move each folder named aside to keep it, or delete it to rerun it" in out


def test_lint_is_clean(workdir):
    res = smk(workdir, "--lint")
    assert res.returncode == 0
    assert "Lints for" not in res.stdout + res.stderr


def test_report_holds_the_four_figures(complete):
    res = smk(complete, "--report", "report.html")
    assert res.returncode == 0, res.stderr[-2000:]
    html = (complete / "report.html").read_text(errors="replace")
    for name in ("fig1.png", "fig2.png", "fig3.png", "fig4.png", "rheology_fit.csv",
                 "runs.csv"):
        assert name in html


BLOWING_UP_RUN = "spontaneous/phi~0.8/seed~1/"
FAKE_BLOWUP = f"""#!/usr/bin/env bash
# Stand-in whose simulate of {BLOWING_UP_RUN} fails like a real blow-up (engine tests show
# that `granwaves simulate` then exits 3 and writes no output); everything else succeeds.
if [ "$1" = simulate ] && [[ "$*" == *{BLOWING_UP_RUN}* ]]; then
  echo "granwaves simulate: simulation blew up at step 123" >&2; exit 3
fi
""" + FAKE_BODY


def test_blown_up_run_fails_alone_with_keep_going(workdir, tmp_path):
    """A blown-up run fails alone: the sweep goes on; Snakemake reports the one failed job."""
    wd = tmp_path / "wf"
    shutil.copytree(workdir, wd, ignore=shutil.ignore_patterns(ROOT, ".snakemake"))
    (wd / "bin" / "granwaves").write_text(FAKE_BLOWUP)
    res = smk(wd, "-j2", "--keep-going", "all")
    assert res.returncode != 0
    failed = re.findall(r"Error in rule (\w+):", res.stderr)
    assert failed == ["simulate"], res.stderr[-2000:]
    root = wd / ROOT / "runs"
    assert not (root / BLOWING_UP_RUN / "run.nc").exists()
    for run in plan(yaml.safe_load((wd / "config" / "test.yaml").read_text())):
        needs_failed = f"{run.study}/{run.path}/" == BLOWING_UP_RUN or (
            run.reference is not None and f"spontaneous/{run.reference}/" == BLOWING_UP_RUN)
        assert (root / run.study / run.path / "run.nc").exists() != needs_failed, run.path


FIGURE_DPI = 60
MIN_FIGURE_BYTES = 5_000


def _check_figure(number: int) -> None:
    """results/figures/fig<number>: a PDF and a PNG image, with the title and the datasets'
    provenance in the PNG's metadata (this checks the drawing, not results)."""
    import json

    from PIL import Image

    pdf, png = (Path(f"results/figures/fig{number}.{ext}") for ext in ("pdf", "png"))
    assert pdf.read_bytes().startswith(b"%PDF") and pdf.stat().st_size > MIN_FIGURE_BYTES
    with Image.open(png) as img:
        assert img.size[0] > 300 and img.size[1] > 200
        meta = img.info
    assert meta["Title"] == f"granwaves Fig. {number}"
    assert all("git_commit" in attrs for attrs in json.loads(meta["Subject"]).values())


def _replay_config() -> dict:
    """tests/synthetic_runs.py's study as a workflow config, analysed as config/config.yaml
    analyses the paper study (its omega* estimator), with short records and small figures."""
    cfg = yaml.safe_load(yaml.safe_dump(syn.SYNTHETIC_CONFIG))
    cfg["studies"]["spontaneous"]["base"]["record_strain"] = 600.0
    cfg["analysis"] = {"omega_star_estimator": syn.PRODUCTION_ESTIMATOR,
                       "segment_periods": [2.0, syn.SEGMENT_PERIODS]}
    cfg["continuum"].update(n_omega=30)
    cfg["figures"]["dpi"] = FIGURE_DPI
    cfg["error_budget"] = {"omega0": 0.04, "forced_amplitude": 0.2}
    return cfg


@pytest.fixture(scope="module")
def replayed(workdir, tmp_path_factory):
    """(workflow copy, replay folder, argvs): the command lines the rules ran on the replay
    config (the stand-in's study), replayed in order through the real CLI in the replay
    folder, with a synthetic run file for each `granwaves simulate`."""
    from granwaves.cli import main
    from granwaves.config import load_yaml

    wd = tmp_path_factory.mktemp("replay-wf")
    shutil.copytree(workdir, wd, dirs_exist_ok=True,
                    ignore=shutil.ignore_patterns("results", ROOT, ".snakemake"))
    (wd / "config" / "replay.yaml").write_text(yaml.safe_dump(_replay_config()))
    calls = wd / "calls.txt"
    res = smk(wd, "-j2", config="config/replay.yaml", GRANWAVES_CALLS=str(calls))
    assert res.returncode == 0, res.stderr[-3000:]
    argvs = [shlex.split(line) for line in calls.read_text().splitlines()]

    replay = tmp_path_factory.mktemp("replay")
    here = Path.cwd()
    os.chdir(replay)
    try:
        added = 0  # commands of the Lees-Edwards runs: the others keep the seeds they had
        for i, argv in enumerate(argvs):
            text = " ".join(argv)
            if argv[0] != "workflow-tables" and ("lees_edwards" in text or "bulk.nc" in text):
                added += 1
            if argv[0] == "simulate":
                cfg = load_yaml(argv[1])
                write = syn.write_lees_edwards_run if cfg.cell == "lees_edwards" else \
                    syn.write_run
                write(cfg, argv[argv.index("-o") + 1], seed=i - added)
            else:
                assert main(argv) == 0, argv
    finally:
        os.chdir(here)
    return wd, replay, argvs


def test_every_workflow_command_runs_through_the_real_cli(replayed, monkeypatch, capsys):
    """The command lines the rules run, replayed in order through the real CLI, with a
    synthetic run file for each `granwaves simulate`: every workflow-* command and
    `granwaves analyse` accept what the rules pass, and the study's own omega* estimator
    (config/config.yaml) goes end to end, from the analysis to the forced tones and the
    datasets."""
    from granwaves.cli import build_parser, main
    from granwaves.config import load_yaml

    wd, replay, argvs = replayed
    monkeypatch.chdir(replay)
    for command in ("workflow-estimate", "workflow-progress"):
        assert main([command, str(wd / "config" / "replay.yaml")]) == 0
    assert main(["workflow-check", "results"]) == 0
    for number in (1, 2, 3, 4, 5):
        _check_figure(number)
    Path("results/figures/fig3.pdf").unlink()
    assert main(["workflow-check", "results"]) == 1
    assert "fig3.pdf: missing or empty" in capsys.readouterr().err

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    workflow_commands = {c for c in sub.choices if c.startswith("workflow-")}
    used = {a[0] for a in argvs} | {"workflow-check", "workflow-estimate",
                                    "workflow-progress"}
    assert workflow_commands <= used and "analyse" in used

    import xarray as xr

    estimator = syn.PRODUCTION_ESTIMATOR
    with xr.open_dataset("results/datasets/spontaneous.nc") as sp:
        assert sp.attrs["omega_star_estimator"] == estimator
        np.testing.assert_allclose(sp["omega_star"].values * sp["shear_rate_bulk"].values,
                                   syn.expected_omega_star(estimator), rtol=0.03)
    # each forced run's tones: omega_ratio x its reference's omega* by that estimator
    for run in plan(_replay_config()):
        if run.study != "forced":
            continue
        with xr.open_dataset(f"results/runs/spontaneous/{run.reference}/analysis.nc") as a:
            assert a.attrs["omega_star_requested"] == estimator
            omega_star = a.attrs["omega_star"]
        tones = load_yaml(f"results/runs/forced/{run.path}/config.yaml").forcing
        ratios = run.forcing["omega_ratio"]
        np.testing.assert_allclose([t.angular_frequency for t in tones],
                                   np.atleast_1d(ratios) * omega_star, rtol=1e-12)
    text = Path("results/tables/comparison.md").read_text()
    assert "<= 4%" in text and "<= 20%" in text    # the configured error budget


def test_analyse_by_hand_with_the_study_config_prints_the_workflows_numbers(
        replayed, monkeypatch, capsys):
    """`granwaves analyse RUN.nc --config CONFIG`, by hand, prints the numbers the workflow's
    analyse job wrote for that run (the job was given the config's analysis section as
    options): omega_0 and omega* over the bulk shear rate, labelled, and the same summary."""
    import xarray as xr

    from granwaves.cli import main

    wd, replay, argvs = replayed
    monkeypatch.chdir(replay)
    config = str(wd / "config" / "replay.yaml")
    jobs = [a for a in argvs if a[0] == "analyse" and "/spontaneous/" in a[1]]
    # the rule passed the replay config's analysis section (not the package's defaults)
    assert jobs and all(shlex.join(a).count(f"--estimator {syn.PRODUCTION_ESTIMATOR} "
                                            f"--segment-periods 2.0 {syn.SEGMENT_PERIODS}")
                        for a in jobs)
    for job in jobs[:2]:
        run, analysis_file = job[1], job[job.index("-o") + 1]
        with xr.open_dataset(analysis_file) as analysis:
            rate = analysis.attrs["shear_rate_bulk"]
            omega0, omega_star = (analysis.attrs[k] for k in ("omega0_oscillator",
                                                              "omega_star"))
        capsys.readouterr()
        assert main(["analyse", run, "--config", config]) == 0
        text = capsys.readouterr().out
        assert re.search(rf"omega0_oscillator +{omega0:.4g} .*\(/gamma_dot_bulk "
                         rf"{omega0 / rate:.4g}\)", text), text
        assert f"omega*/gamma_dot_bulk {omega_star / rate:.4g} +- " in text
        assert main(["analyse", run, "--config", config, "--json"]) == 0
        spectrum = json.loads(capsys.readouterr().out)["spectrum"]
        assert spectrum["omega0_oscillator"] == omega0 and spectrum["omega_star"] == omega_star


def test_python_m_granwaves_is_granwaves(capsys):
    from granwaves.cli import main

    res = subprocess.run([sys.executable, "-m", "granwaves", "workflow-estimate",
                          str(REPO / "config" / "test.yaml")], capture_output=True, text=True,
                         timeout=TIMEOUT_S)
    assert res.returncode == 0, res.stderr
    assert main(["workflow-estimate", str(REPO / "config" / "test.yaml")]) == 0
    assert res.stdout == capsys.readouterr().out and "CPU-hours" in res.stdout
    res = subprocess.run([sys.executable, "-m", "granwaves", "check", "/nonexistent.yaml"],
                         capture_output=True, text=True, timeout=TIMEOUT_S)
    assert res.returncode != 0


def _files(root: Path) -> dict[str, tuple[int, int]]:
    """{path: (mtime_ns, size)} of every file under root."""
    return {str(p.relative_to(root)): (p.stat().st_mtime_ns, p.stat().st_size)
            for p in root.rglob("*") if p.is_file()}


def test_two_configs_never_touch_each_others_files(workdir, tmp_path):
    """Two studies whose run paths coincide (phi~0.78, ...) but whose runs differ (400 and
    600 grains), each in its own results root: running one never plans, rewrites or deletes
    the other's files, and afterwards the first has nothing to do."""
    wd = tmp_path / "wf"
    shutil.copytree(workdir, wd, ignore=shutil.ignore_patterns(ROOT, ".snakemake"))

    def other(c):
        c["results_root"] = "results-other"
        c["run_defaults"]["n_grains"] = 600
    config_b = variant_config(wd, "other.yaml", other)
    assert smk(wd, "-j2").returncode == 0  # study A: config/test.yaml
    before = _files(wd / ROOT)
    runs_b = plan(yaml.safe_load((wd / config_b).read_text()))
    jobs = scheduled(wd, config_b)
    assert jobs["simulate"] == len(runs_b) and jobs["analyse"] == len(runs_b)
    dry = smk(wd, "-n", config=config_b)
    assert dry.returncode == 0 and f"{ROOT}/" not in dry.stdout + dry.stderr
    res = smk(wd, "-j2", config=config_b)
    assert res.returncode == 0, res.stderr[-3000:]
    assert _files(wd / ROOT) == before
    assert scheduled(wd) == {}
    path = "runs/spontaneous/phi~0.78/seed~1/config.yaml"
    assert yaml.safe_load((wd / ROOT / path).read_text())["n_grains"] == 400
    assert yaml.safe_load((wd / "results-other" / path).read_text())["n_grains"] == 600
    assert (wd / "results-other/logs/simulate/spontaneous/phi~0.78/seed~1.log").exists()


def test_results_know_their_code(complete, tmp_path):
    """An edit of an analysis function recomputes the analyses and everything after them,
    not the runs; an edit of a reduction recomputes the datasets, not the analyses; a comment
    changes nothing; a new engine physics version stops the workflow before any job, naming
    each run file."""
    wd = tmp_path / "wf"
    shutil.copytree(complete, wd, symlinks=True)
    assert smk(wd, "-j2").returncode == 0  # up to date, whatever earlier tests edited
    assert scheduled(wd) == {}
    n_runs = len(plan(yaml.safe_load((wd / "config" / "test.yaml").read_text())))
    after_runs = {"reduce_spontaneous", "reduce_forced", "reduce_rheology", "reduce_signals",
                  "continuum", "tables", "compare", "figure"}

    analysis = wd / "src/granwaves/analysis/spectra.py"
    original = analysis.read_text()
    analysis.write_text(original + "\n\ndef _edited():\n    return 1\n")
    jobs = scheduled(wd)
    assert jobs["analyse"] == n_runs and after_runs <= set(jobs)
    assert jobs["code_stamp"] == 2  # the analysis code's and the reductions' (they call it)
    assert not {"simulate", "run_config_spontaneous", "run_config_forced"} & set(jobs)
    analysis.write_text(original + "\n# a comment is no code change\n")
    assert scheduled(wd) == {}
    analysis.write_text(original)

    reduction = wd / "src/granwaves/datasets/rheology_fit.py"
    reduction.write_text(reduction.read_text() + "\n\ndef _edited():\n    return 1\n")
    jobs = scheduled(wd)
    assert after_runs <= set(jobs) and jobs["code_stamp"] == 1
    assert "analyse" not in jobs and "simulate" not in jobs

    versions = wd / "src/granwaves/versions.py"
    text = versions.read_text()
    assert "\nPHYSICS_VERSION = 1\n" in text
    versions.write_text(text.replace("\nPHYSICS_VERSION = 1\n", "\nPHYSICS_VERSION = 2\n"))
    res = smk(wd, "-n")
    out = res.stdout + res.stderr
    assert res.returncode != 0 and "Job stats" not in out
    assert "made by another version of the engine's physics" in out
    assert (f"{ROOT}/runs/spontaneous/phi~0.74/seed~1/run.nc: physics version 1 on disk, 2 now"
            in out)


def test_figures_from_the_published_datasets_alone(replayed, tmp_path, monkeypatch):
    """A fresh clone that holds only the published datasets: the figures target schedules
    the figure and comparison jobs only (no run, analysis or reduction), draws them in under
    a minute, and an edited figure module redraws that figure only."""
    wd, replay, _ = replayed
    clone = tmp_path / "clone"
    shutil.copytree(wd, clone, ignore=shutil.ignore_patterns("results", ROOT, ".snakemake",
                                                             "bin", "calls.txt"))
    shutil.copytree(replay / "results" / "datasets", clone / "results" / "datasets")
    env = {**os.environ, "PATH": f"{Path(sys.executable).parent}:{os.environ['PATH']}"}

    def figures(*args):
        return subprocess.run([SNAKEMAKE, "figures", "--configfile", "config/replay.yaml",
                               "--config", "from_datasets=True", *args], cwd=clone, env=env,
                              capture_output=True, text=True, timeout=TIMEOUT_S)

    def jobs():
        res = figures("-n", "--quiet", "rules")
        assert res.returncode == 0, res.stderr[-3000:]
        return {m.group(1): int(m.group(2)) for m in
                re.finditer(r"^(\w+)\s+(\d+)$", res.stdout + res.stderr, re.M)
                if m.group(1) != "total"}

    assert jobs() == {"figure": 5, "compare": 1, "figures": 1}  # Fig. 5: the bulk runs
    # the work it takes (CPU seconds of Snakemake and its jobs), which a busy machine's
    # wall clock would overstate
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    res = figures("-j2")
    assert res.returncode == 0, res.stderr[-3000:]
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    assert (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime) < 60
    monkeypatch.chdir(clone)
    for number in (1, 2, 3):
        _check_figure(number)
    assert "omega" in Path("results/tables/comparison.md").read_text()
    assert sorted(p.name for p in Path("results").iterdir()) == [
        "datasets", "figures", "logs", "tables"]
    assert jobs() == {}
    module = clone / "src/granwaves/figures/fig2.py"
    time.sleep(1.1)
    module.write_text(module.read_text() + "\n")
    assert jobs() == {"figure": 1, "figures": 1}


def _fresh_clone_of(complete: Path, tmp_path: Path) -> Path:
    """A copy of a finished study as a fresh clone of a published one holds it: per run its
    config and analysis, the datasets, no run files, no Snakemake metadata, stamps or logs
    (the stand-in's spontaneous and forced datasets record their runs, as the real ones)."""
    import netCDF4

    wd = tmp_path / "clone"
    shutil.copytree(complete, wd, symlinks=True)
    shutil.rmtree(wd / ".snakemake")
    for name in ("plan", "code", "carried", "logs"):
        shutil.rmtree(wd / ROOT / name, ignore_errors=True)
    for run in (wd / ROOT / "runs").rglob("run.nc"):
        run.unlink()
    runs = plan(yaml.safe_load((wd / "config" / "test.yaml").read_text()))
    for study in ("spontaneous", "forced"):
        stat = (wd / ROOT / "datasets" / f"{study}.nc").stat()
        with netCDF4.Dataset(wd / ROOT / "datasets" / f"{study}.nc", "a") as nc:
            paths = [r.path for r in runs if r.study == study]
            nc.createDimension("run", len(paths))
            nc.createVariable("run", str, ("run",))[:] = np.array(paths, dtype=object)
        os.utime(wd / ROOT / "datasets" / f"{study}.nc", ns=(stat.st_atime_ns,
                                                              stat.st_mtime_ns))
    return wd


def test_a_published_study_is_extended_without_its_run_files(complete, tmp_path):
    """A fresh clone of a published study (analyses, no run files) has nothing to do; a new
    phi plans its own runs and the reductions after them only (no published run simulated
    or analysed again, no forced dataset); a new forced run on a published reference, which
    would start from its run file, is refused before any job, in a few lines."""
    wd = _fresh_clone_of(complete, tmp_path)
    # (figures only, where an earlier test edited a figure module of the copy)
    assert set(scheduled(wd)) <= {"figure", "all"}
    cfg = variant_config(wd, "more.yaml", lambda c: c["studies"]["spontaneous"]
                         ["sweeps"][0]["axes"]["phi"].append(0.765))
    jobs = scheduled(wd, cfg)
    assert jobs.get("simulate") == 1 and jobs.get("analyse") == 1
    assert jobs.get("run_config_spontaneous") == 1 and "run_config_forced" not in jobs
    assert "reduce_forced" not in jobs and "code_stamp" not in jobs
    assert {"reduce_spontaneous", "reduce_rheology", "reduce_signals", "reduce_dispersion",
            "continuum", "compare", "figure"} <= set(jobs)
    dry = smk(wd, "-n", config=cfg)
    assert "phi~0.765/seed~1" in dry.stdout and dry.stdout.count("rule simulate:") == 1

    cfg = variant_config(wd, "forced.yaml", lambda c: c["studies"]["forced"]["sweeps"][2]
                         ["axes"]["phi"].append(0.74))
    res = smk(wd, "-n", config=cfg)
    out = res.stdout + res.stderr
    assert res.returncode != 0 and "Job stats" not in out
    assert "reference is published without its run file" in out
    assert f"{ROOT}/runs/forced/omega_ratio~0.5+1.13/phi~0.74" in out, out


EXTENDING = """#!/usr/bin/env bash
# The real granwaves, but a synthetic run file for `simulate` (tests/synthetic_runs.py) and
# no engine compile.
case "$1" in
  workflow-compile) exit 0;;
  simulate) exec {python} -c 'import sys; sys.path.insert(0, "{tests}")
import synthetic_runs as syn
from granwaves.config import load_yaml
syn.write_run(load_yaml(sys.argv[1]), sys.argv[2], seed=7)' "$2" "$4";;
esac
exec {granwaves} "$@"
"""


def test_extended_datasets_hold_the_published_conditions_unchanged(replayed, tmp_path):
    """A fresh clone of a published study (the replayed synthetic one, without its run
    files), a phi appended to its scan, run through Snakemake with the real commands: the
    new runs alone are simulated and analysed; the datasets then hold every published run
    as it was (its measured values; forced.nc untouched, the reference's snapshot and trace
    carried over) plus the new ones; no published analysis is rewritten. The spectra sit on
    one axis for all runs, up to the lowest top frequency among them (a new run's Welch
    segment can lower it): compared on the published axis, to the resampling's error."""
    import xarray as xr

    wd, replay, _ = replayed
    clone = tmp_path / "clone"
    shutil.copytree(wd, clone, ignore=shutil.ignore_patterns("results", ROOT, ".snakemake",
                                                             "calls.txt"))
    shutil.copytree(replay / "results", clone / "results",
                    ignore=shutil.ignore_patterns("run.nc", "*.checkpoint*"))
    python = Path(sys.executable)
    (clone / "bin" / "granwaves").write_text(EXTENDING.format(
        python=python, tests=REPO / "tests", granwaves=python.with_name("granwaves")))
    assert set(scheduled(clone, "config/replay.yaml")) <= {"figure", "all"}
    # (after the clone's first DAG, which dates its datasets, tables and figures alike)
    published = _files(clone / "results")
    cfg = variant_config(clone, "more.yaml", lambda c: None)
    more = yaml.safe_load((clone / "config" / "replay.yaml").read_text())
    more["studies"]["spontaneous"]["sweeps"][0]["axes"]["phi"].append(0.77)
    (clone / cfg).write_text(yaml.safe_dump(more))
    jobs = scheduled(clone, cfg)
    assert jobs["simulate"] == 1 and jobs["analyse"] == 1 and "reduce_forced" not in jobs
    # the datasets only (the figures and tables after them are the other tests' business)
    res = smk(clone, "-j2", *(f"results/datasets/{n}.nc" for n in (
        "spontaneous", "forced", "signals", "dispersion")), config=cfg, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]

    after = _files(clone / "results")
    analyses = [p for p in published if p.endswith("analysis.nc")]
    assert all(after[p] == published[p] for p in analyses)  # no published analysis redone
    assert after["datasets/forced.nc"] == published["datasets/forced.nc"]
    new = "phi~0.77"
    with xr.open_dataset(replay / "results/datasets/spontaneous.nc") as old, \
            xr.open_dataset(clone / "results/datasets/spontaneous.nc") as ext:
        assert [r for r in ext["run"].values if r != new] == list(old["run"].values)
        assert new in ext["run"].values
        for name, variable in old.data_vars.items():
            if "run" not in variable.dims:
                continue
            published_run = ext[name].sel(run=old["run"])
            if "frequency" not in variable.dims:
                np.testing.assert_array_equal(published_run.values, variable.values,
                                              err_msg=name)
                continue
            shared = old["frequency"].values <= float(ext["frequency"][-1])
            resampled = published_run.interp(frequency=old["frequency"][shared]).values
            scale = np.abs(variable.values).max(axis=-1, keepdims=True)
            np.testing.assert_allclose(resampled / scale, variable.values[:, shared] / scale,
                                       rtol=0, atol=2e-3, err_msg=name)
    with xr.open_dataset(replay / "results/datasets/signals.nc") as old, \
            xr.open_dataset(clone / "results/datasets/signals.nc") as ext:
        for name in ("grain_x", "u_hat_z"):
            np.testing.assert_array_equal(ext[name].values, old[name].values)
        assert new in ext["run"].values
    with xr.open_dataset(replay / "results/datasets/dispersion.nc") as old, \
            xr.open_dataset(clone / "results/datasets/dispersion.nc") as ext:
        for name in ("omega0", "quality", "polarisation_amplitude"):
            np.testing.assert_array_equal(ext[name].sel(run=old["run"]).values,
                                          old[name].values)
        # the rheology fit moved with the new phi: no published base state is carried over
        status = ext["base_state_status"].sel(run=old["run"]).values
        assert all("another rheology fit" in s for s in status.ravel()), status
        assert np.isfinite(ext["base_state_omega0"].sel(run=new).values).any()
