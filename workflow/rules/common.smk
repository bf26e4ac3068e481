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

from granwaves.analysis.defaults import CONFIG_OPTIONS, DEFAULT_LOCKIN_BLOCKS  # noqa: E402
from granwaves.errors import DatasetError, GranwavesError  # noqa: E402
from granwaves.io import checkpoint_path  # noqa: E402
from granwaves.pipeline.code_versions import (  # noqa: E402
    check_runs,
    code_stamp,
    mixed_datasets,
    remake,
    stale_files,
)
from granwaves.pipeline.recorded import check_recorded  # noqa: E402
from granwaves.pipeline.resolve import (  # noqa: E402
    mem_mb,
    plan,
    reference_path,
    results_root,
    runtime_minutes,
    simulate_priority,
)
from granwaves.pipeline.workflow_config import prepare_workflow_config  # noqa: E402
from granwaves.pipeline import scheduler_timers  # noqa: E402

scheduler_timers.apply()  # one pending re-evaluation timer, not one chain per ended job


prepare_workflow_config(config, error=WorkflowError)  # numbers in any notation; short errors
validate(config, "../schemas/config.schema.yaml", set_default=False)
# Every file of this study lies under its results root (config key results_root): runs,
# datasets, tables, figures and logs, so that two configs never touch each other's files.
# Rules spell each of their paths f"{ROOT}/...", with wildcards doubled, as in
# f"{ROOT}/runs/{{study}}/{{path}}/run.nc".
ROOT = results_root(config)
# from_datasets: draw the figures and the comparison from the datasets under ROOT, taken as
# sources (the Snakefile then leaves out the rules of runs, analyses and reductions).
FROM_DATASETS = config.get("from_datasets", False)
RUN_ROOT = f"{ROOT}/runs"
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


ANALYSIS_OPTIONS = cli_options(config.get("analysis", {}), CONFIG_OPTIONS)
# the forced analysis' lock-in blocks: a forced record too short for them is refused when
# its run config is written
LOCKIN_BLOCKS = (config.get("analysis") or {}).get("lockin_blocks", DEFAULT_LOCKIN_BLOCKS)
# The cells (RunConfig.cell): the wall cell's runs make the paper's datasets, the
# Lees-Edwards runs (the bulk without walls) bulk.nc and Fig. 5, where the plan has any.
WALLS, LEES_EDWARDS = "walls", "lees_edwards"
# (drawing from datasets: where its results root holds bulk.nc, as a study run before the
# Lees-Edwards cell does not)
HAS_BULK = any(r.study == "spontaneous" and r.config.cell == LEES_EDWARDS
               for r in RUNS.values()) and (not FROM_DATASETS
                                            or Path(f"{ROOT}/datasets/bulk.nc").exists())
# the Lees-Edwards forced runs: bulk_forced.nc (forced.nc's spec), read by g.nc
HAS_BULK_FORCED = HAS_BULK and any(r.study == "forced" and r.config.cell == LEES_EDWARDS
                                   for r in RUNS.values())
# g.nc (the g fits): made by every study with forced runs; drawn from where it exists
HAS_G = any(r.study == "forced" for r in RUNS.values()) and (
    not FROM_DATASETS or Path(f"{ROOT}/datasets/g.nc").exists())
DATASET_NAMES = ("spontaneous", "forced", "rheology", "continuum", "signals", "dispersion",
                 *(("bulk",) if HAS_BULK else ()),
                 *(("bulk_forced",) if HAS_BULK_FORCED else ()), *(("g",) if HAS_G else ()))
DATASETS = expand(f"{ROOT}/datasets/{{name}}.nc", name=DATASET_NAMES)
COMPARISON = f"{ROOT}/tables/comparison.md"
TABLES = [f"{ROOT}/tables/rheology_fit.csv", f"{ROOT}/tables/runs.csv", COMPARISON]
FIGURE_NUMBERS = (1, 2, 3, 4, *((5,) if HAS_BULK else ()))
FIGURES = expand(f"{ROOT}/figures/fig{{n}}.{{ext}}", n=FIGURE_NUMBERS, ext=("pdf", "png"))
FIGURE_MODULES = {n: f"src/granwaves/figures/fig{n}.py" for n in (1, 2, 3, 4, 5)}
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
        raise WorkflowError(f"{RUN_ROOT}/{key[0]}/{key[1]}: no run of the plan has this path")
    return RUNS[key]


def run_file(study, path, name="run.nc"):
    return f"{RUN_ROOT}/{study}/{path}/{name}"


# Jobs of seconds that unblock simulate jobs (run configs; analyses, which a forced run's
# config waits for) go before any simulate job, so that the longest runs can start first.
UNBLOCKING = 10**7


def priority_of(wildcards):
    """A simulate job's priority: resumable runs first, then the longest."""
    resumable = checkpoint_path(run_file(wildcards.study, wildcards.path)).exists()
    return simulate_priority(run_of(wildcards).config, resumable)


def in_cell(run, cell):
    """Whether a planned run is of `cell` (None: of any)."""
    return cell is None or run.config.cell == cell


def study_files(study, name, cell=None):
    """The files `name` of a study's runs (of `cell`); a published run's analysis file is
    ancient: a fresh clone dates every file by its checkout, in no order that says which
    was made from which, and a published analysis is not remade (it has no run file)."""
    published = globals().get("PUBLISHED", ())
    return [ancient(f) if name == "analysis.nc" and (s, p) in published else f
            for (s, p), r in RUNS.items() if s == study and in_cell(r, cell)
            for f in [run_file(s, p, name)]]


def quoted_json(value):
    """A shell word holding `value` as JSON (rules pass resolved parameters this way)."""
    return shlex.quote(json.dumps(value, sort_keys=True))


def manifest(study, cell=None):
    """[{path, groups, point, forcing}] of a study's runs (of `cell`: None, every cell), in
    plan order, for the reduce commands: the swept values travel as data, never parsed back
    from the paths."""
    return quoted_json([{"path": r.path, "groups": list(r.groups), "point": r.point,
                         "forcing": r.forcing} for (s, _), r in RUNS.items()
                        if s == study and in_cell(r, cell)])


# Results know their code (docs/workflow.md): run files of another engine physics stop the
# workflow; analysis files and datasets of other analysis or reduction code are remade (the
# rules that make them take CODE_STAMPS[kind] as an input: a file named by the code's hash).
# With datasets as sources, the datasets must at least agree with each other. (Once, in the
# main process: a cluster job's own Snakemake checks nothing again.)
CODE_STAMPS = {kind: code_stamp(ROOT, kind) for kind in ("analysis", "reduction")}
try:
    if not workflow.is_main_process:
        pass
    elif FROM_DATASETS:
        _missing = [f for f in DATASETS if not Path(f).exists()]
        if _missing:
            raise DatasetError(f"from_datasets: {', '.join(_missing)} missing; allowed: a "
                               "results root that holds every dataset (the published "
                               "results/, or a finished study's)")
        _mixed = mixed_datasets(DATASETS)
        if _mixed:
            raise DatasetError([f"reduction code {code}: {', '.join(files)}"
                                for code, files in _mixed.items()])
        if stale_files(DATASETS, "reduction"):
            print("granwaves: drawing from datasets made by other reduction code than this "
                  "checkout's (the datasets are the record; rerun the study to remake them)",
                  file=sys.stderr)
    else:
        check_runs(study_files("spontaneous", "run.nc") + study_files("forced", "run.nc"))
        _made = {"analysis": study_files("spontaneous", "analysis.nc")
                 + study_files("forced", "analysis.nc"), "reduction": DATASETS}
        for _kind, _files in _made.items():
            _stale = stale_files(_files, _kind)
            if _stale:
                print(f"granwaves: {len(_stale)} files made by other {_kind} code than this "
                      "checkout's, remade:\n  " + "\n  ".join(_stale), file=sys.stderr)
                remake(CODE_STAMPS[_kind], _stale)
except GranwavesError as err:
    raise WorkflowError(str(err)) from None


# Runs published without their run files (granwaves.pipeline.published; docs/results.md,
# "Extend the published study"): their analyses stand in for them, so that a new sweep value
# runs alone and extends the published datasets; signals.nc and dispersion.nc carry over
# what only run files hold (from copies under {ROOT}/carried: a dataset is its own
# reduction's output). Tracked files a study changed are named at every start.
from granwaves.pipeline.published import (  # noqa: E402
    CARRIED,
    CARRIED_FOLDER,
    align_mtimes,
    carried_datasets,
    changed_tracked_files,
    forced_on_published,
    published_runs,
    run_set_file,
    stamp_fresh_clone,
    without_run_file,
)

try:
    PUBLISHED = set() if FROM_DATASETS else published_runs(RUNS.values(), RUN_ROOT)
    CARRIED_DATASETS = {n: f"{ROOT}/{CARRIED_FOLDER}/{n}.nc" for n in CARRIED
                        if PUBLISHED and Path(f"{ROOT}/datasets/{n}.nc").exists()}
    if workflow.is_main_process and not FROM_DATASETS:
        forced_on_published(RUNS.values(), PUBLISHED, RUN_ROOT)
        if PUBLISHED:
            carried_datasets(f"{ROOT}/datasets", f"{ROOT}/{CARRIED_FOLDER}")
            _fresh_clone = not Path(CODE_STAMPS["reduction"]).exists()
            stamp_fresh_clone(CODE_STAMPS["reduction"], DATASETS, "reduction")
            if _fresh_clone and not stale_files(DATASETS, "reduction"):
                align_mtimes(DATASETS + TABLES + FIGURES
                             + [str(f) for f in Path("src/granwaves/figures").glob("*.py")])
            stamp_fresh_clone(CODE_STAMPS["analysis"], study_files("spontaneous", "analysis.nc")
                              + study_files("forced", "analysis.nc"), "analysis")
        _rerun = [r for r in without_run_file(RUNS.values(), RUN_ROOT)
                  if (r.study, r.path) not in PUBLISHED]
        if _rerun:
            print(f"granwaves: {len(_rerun)} published analyses were made by other analysis "
                  "code and their run files are not here: those runs are simulated again "
                  "(the code that made them extends the study without rerunning them)",
                  file=sys.stderr)
        _changed = changed_tracked_files(ROOT)
        if _changed:
            _listed = "\n  ".join(_changed)
            print(f"granwaves: {len(_changed)} tracked files under {ROOT}/ differ from the "
                  "last commit (a study in progress or stopped midway; a finished study "
                  f"makes them agree again, `git checkout -- {ROOT}` restores them):\n  "
                  f"{_listed}", file=sys.stderr)
except GranwavesError as err:
    raise WorkflowError(str(err)) from None


# The runs each study's dataset is reduced from, as a file that changes with them
# (run_set_file: Snakemake would not rerun a reduction for a new run by itself).
RUN_SETS = {name: run_set_file(f"{ROOT}/plan/{name}-runs.json",
                               [p for (s, p), r in RUNS.items() if s == study
                                and in_cell(r, cell)],
                               f"{ROOT}/datasets/{name}.nc")
            for name, study, cell in (("spontaneous", "spontaneous", WALLS),
                                      ("forced", "forced", WALLS),
                                      ("bulk", "spontaneous", LEES_EDWARDS),
                                      ("bulk_forced", "forced", LEES_EDWARDS))
            if (name != "bulk" or HAS_BULK) and (name != "bulk_forced" or HAS_BULK_FORCED)
            } if not FROM_DATASETS else {}


def run_input(study, path, name="run.nc"):
    """A run's file as a rule's input: none for a published run (its analysis stands in)."""
    return [] if (study, path) in PUBLISHED else [run_file(study, path, name)]


def analyse_inputs(wildcards):
    """The analyse rule's inputs: the run file and the analysis code's stamp; nothing for a
    published run, whose analysis file is kept as it is."""
    if (wildcards.study, wildcards.path) in PUBLISHED:
        return {}
    return {"run": run_file(wildcards.study, wildcards.path), "code": CODE_STAMPS["analysis"]}


def run_file_words(study, cell=None):
    """Per run of a study (of `cell`), its run file, or '-' for a published run (none here)."""
    return ["-" if (s, p) in PUBLISHED else run_file(s, p) for (s, p), r in RUNS.items()
            if s == study and in_cell(r, cell)]
