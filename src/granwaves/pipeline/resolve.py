"""From the workflow config to one validated run per job (docs/workflow.md).

`plan(config)` expands every study into `Run`s at DAG time and validates each with
`RunConfig.from_dict`, so a bad value stops the workflow before any job, naming the key.
A forced run's tones are resolved only at job time (`forced_run_config`), from its
*reference*: the spontaneous run of the same physical system, whose pressure P turns the
amplitude given in P/d into a force per grain and whose omega* scales `omega_ratio`.
`runtime_minutes` sizes the job from its steps x grains.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from granwaves.config import TONE_DIRECTIONS, RunConfig, Tone
from granwaves.errors import ConfigError, GranwavesError, PlanError
from granwaves.pipeline.sweep import expand_group, reduce_point
from granwaves.points import normalise, point_path

STUDIES = ("spontaneous", "forced")

#: The folder of a study's files (runs, datasets, tables, figures, logs) when its config
#: names none (config key results_root): config/config.yaml's, the published reference.
DEFAULT_RESULTS_ROOT = "results"

# Forcing axes of the forced study (not RunConfig fields: resolved at job time).
FORCING_AXES = {
    "omega_ratio": "tone angular frequencies in units of the reference run's omega* (a list: "
                   "several incommensurate tones in one run) [1]",
    "forcing_amplitude": "force density amplitude F of each tone [P/d of the reference run]",
    "forcing_direction": f"direction of the tones, one of {list(TONE_DIRECTIONS)}",
}

# Keys named in every run's path even where they equal the base (a phi~0.78/ folder reads
# better than base/).
DEFAULT_PATH_KEYS = ("phi",)

# RunConfig fields that change how a run is recorded, not the system it simulates: a forced
# run's reference is the spontaneous run that agrees with it on every other field.
RECORD_KEYS = ("transient_strain", "record_strain", "samples_per_strain", "n_modes",
               "profile_bin_width", "checkpoint_every_strain", "threads")

# Cost of a study run per free-grain step [ns]: two paper-cell runs side by side on an idle
# 2-core machine (`snakemake -j2`) each reported 22.4-22.9 ns in their progress lines, the
# rate of one run alone (BENCHMARKS.md, "Workflow"). Runtime requests add RUNTIME_MARGIN.
NS_PER_PARTICLE_STEP = 22.7
RUNTIME_MARGIN = 2.0
# A scheduler kills a job at its runtime request: short runs also pay a cold numba compile
# (up to ~20 s) and a busy node, which a pure steps x grains estimate misses.
RUNTIME_FLOOR_MINUTES = 10
PREPARATION_STRAIN = 10.0


@dataclass(frozen=True)
class Run:
    """One run = one job = one file <results root>/runs/<study>/<path>/run.nc."""

    study: str
    path: str                         # point_path(point)
    values: dict[str, Any]            # RunConfig fields (forcing excluded for forced runs)
    groups: tuple[str, ...]           # names of the sweep groups that hold this point
    point: dict[str, Any] = field(default_factory=dict)     # the swept values its path names
    forcing: dict[str, Any] = field(default_factory=dict)   # FORCING_AXES values
    reference: str | None = None      # path of the spontaneous reference (forced runs)

    @property
    def config(self) -> RunConfig:
        return RunConfig.from_dict(self.values)


def results_root(config: Mapping[str, Any]) -> str:
    """The config's results root (results_root), without a trailing slash."""
    return str(config.get("results_root", DEFAULT_RESULTS_ROOT)).rstrip("/")


def study_base(config: Mapping[str, Any], study: str) -> dict[str, Any]:
    """Fully resolved base of a study: RunConfig defaults < run_defaults < study base."""
    base = RunConfig().to_dict()
    base.update(config.get("run_defaults") or {})
    base.update(config["studies"][study].get("base") or {})
    return base


def plan(config: Mapping[str, Any]) -> list[Run]:
    """Every run of every study, validated; forced references are added to the
    spontaneous runs (group 'reference') when no sweep holds them."""
    problems: list[str] = []
    runs: dict[tuple[str, str], Run] = {}
    studies = config.get("studies") or {}
    for study in studies:
        if study not in STUDIES:
            problems.append(f"studies.{study}: unknown study; allowed: {list(STUDIES)}")
    for study in [s for s in STUDIES if s in studies]:
        try:
            _plan_study(config, study, runs)
        except GranwavesError as err:
            problems += err.problems
    if problems:
        raise PlanError(problems)
    return list(runs.values())


def _plan_study(config, study, runs) -> None:
    base = study_base(config, study)
    path_keys = config.get("path_keys", DEFAULT_PATH_KEYS)
    unknown = [k for k in path_keys if k not in base and k not in FORCING_AXES]
    if unknown:
        raise PlanError([f"path_keys: {unknown!r}; allowed: RunConfig fields or "
                         f"{list(FORCING_AXES)}"])
    spont_base = study_base(config, "spontaneous") if "spontaneous" in config["studies"] \
        else RunConfig().to_dict()
    for i, group in enumerate(config["studies"][study].get("sweeps") or []):
        name = group.get("name", f"sweep{i}")
        where = f"studies.{study}.sweeps[{i}] ({name})"
        for values in expand_group(group.get("axes"), where):
            point = run_point(base, values, path_keys)
            full = {**base, **point}
            run_values = _run_values(full)
            forcing = {k: normalise(full[k], k) for k in FORCING_AXES if k in full}
            _validate(where, run_values, forcing, study)
            reference = None
            if study == "forced":
                physical = {k: v for k, v in run_values.items()
                            if k not in RECORD_KEYS and k != "forcing"}
                ref_point = run_point(spont_base, physical, path_keys)
                reference = point_path(ref_point)
                ref_values = _run_values({**spont_base, **ref_point})
                _validate(f"{where} (its spontaneous reference)", ref_values, {},
                          "spontaneous")
                _add(runs, Run("spontaneous", reference, ref_values, ("reference",),
                               ref_point))
            _add(runs, Run(study, point_path(point), run_values, (name,), point, forcing,
                           reference))


def _run_values(full: Mapping[str, Any]) -> dict[str, Any]:
    """The RunConfig fields of a resolved point, normalised (canonical values)."""
    return {k: v if k == "forcing" else normalise(v, k)
            for k, v in full.items() if k not in FORCING_AXES}


def run_point(base: Mapping[str, Any], values: Mapping[str, Any],
              path_keys: Sequence[str] = DEFAULT_PATH_KEYS) -> dict[str, Any]:
    """The point (path values) of a run given by `values` over a study's full `base`:
    what differs from the base, plus the path_keys always."""
    point = reduce_point(values, base)
    full = {**base, **point}
    point.update({k: normalise(full[k], k) for k in path_keys})
    return point


def reference_path(config: Mapping[str, Any], values: Mapping[str, Any]) -> str:
    """Path of the spontaneous run given by `values` over the spontaneous base."""
    return point_path(run_point(study_base(config, "spontaneous"), values,
                                config.get("path_keys", DEFAULT_PATH_KEYS)))


def _add(runs: dict, run: Run) -> None:
    key = (run.study, run.path)
    if key in runs:
        old = runs[key]
        groups = old.groups + tuple(g for g in run.groups if g not in old.groups)
        if "reference" in groups and len(groups) > 1:
            groups = tuple(g for g in groups if g != "reference")
        runs[key] = dataclasses.replace(old, groups=groups)
    else:
        runs[key] = run


def _validate(where: str, run_values: dict, forcing: dict, study: str) -> None:
    try:
        RunConfig.from_dict(run_values)
    except ConfigError as err:
        raise PlanError([f"{where}: {p}" for p in err.problems]) from None
    if study == "spontaneous":
        extra = sorted(forcing)
        if extra or run_values.get("forcing"):
            raise PlanError([f"{where}: {', '.join(extra) or 'forcing'}: forcing in the "
                             "spontaneous study; allowed: forcing axes only in 'forced'"])
        return
    problems = []
    ratios = forcing.get("omega_ratio")
    ratios = ratios if isinstance(ratios, list) else [ratios]
    if any(not isinstance(r, int | float) or isinstance(r, bool) or not r > 0
           for r in ratios):
        problems.append(f"{where}: omega_ratio: {forcing.get('omega_ratio')!r}; allowed: a "
                        "number > 0 or a list of numbers > 0")
    amp = forcing.get("forcing_amplitude")
    if isinstance(amp, bool) or not isinstance(amp, int | float) or not 0 < amp <= 1:
        problems.append(f"{where}: forcing_amplitude: {amp!r}; allowed: a number in (0, 1] "
                        "[P/d]")
    direction = forcing.get("forcing_direction", "z")
    if direction not in TONE_DIRECTIONS:
        problems.append(f"{where}: forcing_direction: {direction!r}; allowed: one of "
                        f"{list(TONE_DIRECTIONS)}")
    if run_values.get("forcing"):
        problems.append(f"{where}: forcing: set by the workflow from omega_ratio, "
                        "forcing_amplitude and forcing_direction; allowed: leave it out")
    if problems:
        raise PlanError(problems)


def forced_run_config(run_values: Mapping[str, Any], forcing: Mapping[str, Any], *,
                      pressure: float, number_density: float, omega_star: float,
                      cell_length: float) -> RunConfig:
    """The forced run's RunConfig: one tone per omega_ratio (docs/workflow.md), in the cell of
    its reference.

    pressure: P of the reference run [rho d gamma_dot^2 in code units, force per length];
    number_density: n of its free grains in the bulk [1/d^2]; omega_star: its spontaneous
    angular frequency [rad per code time]; cell_length: its final L [d], kept fixed so that
    the forced flow has the reference's volume (a feedback of its own would land its bulk
    phi, hence P and omega*, a few 0.001 away: P changes by ~5 % per 0.001 near phi 0.78).
    A force density F = forcing_amplitude * P / d is a force per grain f = F / n (the
    paper's F = (4 phi / pi d^2) f with the measured n).
    """
    for name, value in (("pressure", pressure), ("number_density", number_density),
                        ("omega_star", omega_star), ("cell_length", cell_length)):
        if not (math.isfinite(value) and value > 0):
            raise ConfigError([f"reference {name}: {value!r}; allowed: a finite number > 0 "
                               "(the spontaneous reference run must be valid)"])
    ratios = forcing["omega_ratio"]
    ratios = ratios if isinstance(ratios, list) else [ratios]
    per_grain = forcing["forcing_amplitude"] * pressure / number_density
    tones = [Tone(direction=forcing.get("forcing_direction", "z"), amplitude=per_grain,
                  angular_frequency=float(r) * omega_star) for r in ratios]
    return RunConfig.from_dict({**run_values, "forcing": tones, "cell_length": cell_length})


def total_strain(cfg: RunConfig) -> float:
    return PREPARATION_STRAIN + cfg.transient_strain + cfg.record_strain


def cpu_seconds(cfg: RunConfig) -> float:
    """Expected CPU time of a run [s]: steps x free grains x NS_PER_PARTICLE_STEP (the engine
    counts free grains; the forcing does not change the time step, so a forced run's values
    suffice)."""
    steps = total_strain(cfg) / (cfg.shear_rate * cfg.time_step)
    return steps * cfg.n_grains * NS_PER_PARTICLE_STEP * 1e-9


def runtime_minutes(cfg: RunConfig) -> int:
    """Requested wall time of a run [min]: cpu_seconds x margin, at least the floor."""
    return max(RUNTIME_FLOOR_MINUTES, math.ceil(cpu_seconds(cfg) * RUNTIME_MARGIN / 60.0))


def mem_mb(cfg: RunConfig) -> int:
    """Requested memory of a run [MB]: interpreter + numba, plus the recorded time series."""
    samples = cfg.record_strain * cfg.samples_per_strain
    series = samples * (4 * cfg.n_modes + 16) * 8
    return int(600 + 3 * series / 1e6)
