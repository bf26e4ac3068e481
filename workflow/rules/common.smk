# Config validation, the run plan and path helpers. Everything here runs when the DAG is
# built, so a bad config, or a run on disk that is not the one planned at its path, stops
# the workflow before any job (docs/workflow.md).
import json
import shlex
import shutil
import sys
from pathlib import Path

from snakemake.utils import validate

# Parse-time imports come from this checkout, whether or not the package is installed.
sys.path.insert(0, str(Path(workflow.basedir) / "src"))
# The rules call `granwaves`: it must be on PATH unless jobs get their own conda env.
if shutil.which("granwaves") is None and not workflow.deployment_settings.deployment_method:
    raise WorkflowError("granwaves: not on PATH; allowed: run with the package's environment "
                        "active (e.g. `. .venv/bin/activate`, or `make reproduce`)")

from granwaves.errors import GranwavesError  # noqa: E402
from granwaves.pipeline.recorded import check_recorded  # noqa: E402
from granwaves.pipeline.resolve import (  # noqa: E402
    mem_mb,
    plan,
    reference_path,
    runtime_minutes,
)


validate(config, "../schemas/config.schema.yaml", set_default=False)
RUN_ROOT = "results/runs"
try:
    RUNS = {(r.study, r.path): r for r in plan(config)}
    check_recorded(RUNS.values(), RUN_ROOT)
except GranwavesError as err:
    raise WorkflowError(str(err)) from None


def cli_options(section, flags):
    """The command-line options of the keys of a config section that are set, e.g.
    '--blocks 4 --segment-periods 28 24'; a key left out takes the command's own default
    (defined once, in the package)."""
    words = []
    for key, flag in flags.items():
        if key in section:
            value = section[key]
            words += [flag, *(str(v) for v in (value if isinstance(value, list) else [value]))]
    return shlex.join(words)


ANALYSIS_OPTIONS = cli_options(config.get("analysis", {}), {
    "omega_star_estimator": "--estimator",
    "spectrum_blocks": "--blocks",
    "segment_periods": "--segment-periods",
})
DATASET_NAMES = ("spontaneous", "forced", "rheology", "continuum", "signals", "dispersion")
DATASETS = expand("results/datasets/{name}.nc", name=DATASET_NAMES)
TABLES = ["results/tables/rheology_fit.csv", "results/tables/runs.csv",
          "results/tables/comparison.md"]
FIGURES = expand("results/figures/fig{n}.{ext}", n=(1, 2, 3, 4), ext=("pdf", "png"))
FIGURE_MODULES = {n: f"src/granwaves/figures/fig{n}.py" for n in (1, 2, 3, 4)}
REFERENCE_PATH = reference_path(config, config["figures"]["reference"])
if ("spontaneous", REFERENCE_PATH) not in RUNS:
    raise WorkflowError(f"figures.reference: {config['figures']['reference']!r} is no "
                        f"spontaneous run of the plan (its path would be {REFERENCE_PATH}); "
                        f"allowed: values of a run in studies.spontaneous.sweeps")


wildcard_constraints:
    study="spontaneous|forced",
    path=r"[A-Za-z_]+~[^/]+(/[A-Za-z_]+~[^/]+)*",


def run_of(wildcards):
    key = (wildcards.study, wildcards.path)
    if key not in RUNS:
        raise WorkflowError(f"results/runs/{key[0]}/{key[1]}: no run of the plan has this path")
    return RUNS[key]


def run_file(study, path, name="run.nc"):
    return f"{RUN_ROOT}/{study}/{path}/{name}"


def study_files(study, name):
    return [run_file(s, p, name) for (s, p) in RUNS if s == study]


def quoted_json(value):
    """A shell word holding `value` as JSON (rules pass resolved parameters this way)."""
    return shlex.quote(json.dumps(value, sort_keys=True))


def manifest(study):
    """[{path, groups, point, forcing}] of a study's runs, in plan order, for the reduce
    commands: the swept values travel as data, never parsed back from the paths."""
    return quoted_json([{"path": r.path, "groups": list(r.groups), "point": r.point,
                         "forcing": r.forcing} for (s, _), r in RUNS.items() if s == study])
