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
import heapq
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from granwaves.config import RECORD_KEYS, TONE_DIRECTIONS, RunConfig, Tone
from granwaves.errors import ConfigError, GranwavesError, PlanError
from granwaves.pipeline.sweep import check_group_keys, expand_group, reduce_point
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

# Cost of a study run per free-grain step [ns]: the time of one of two runs side by side on
# a 2-core machine (`snakemake -j2`), from the studies' own runs (BENCHMARKS.md, "Workflow")
# scaled by the engine's A/Bs under -j2 since (BENCHMARKS.md, "Engine: the packed step loop"
# and "Engine: numpy's error model"). It grows with the time step, as a fraction of the
# lightest pair's t_c: the grains move farther per step, so the neighbour list is rebuilt
# more often. 0.08: the published study's median of 27.0 ns on the AMD EPYC (Zen 5) that
# ran it (25.8-40.5 over kn 3e4-6e5 on the Intel Xeon before it, 35.0 median) x 0.81, the
# packed loop's after/before, x 0.85, the numpy error model's (measured on a Zen 2); 0.02:
# the Xeon's 22.7 ns x 27.0 / 35.0 x 0.81 x 0.85 (not measured on its own). Linear in
# between, flat outside.
NS_BY_DT_FRACTION = ((0.02, 12.1), (0.08, 18.6))
# ... and with the number of grains (the engine's N scaling, BENCHMARKS.md: 500 grains 0.95x
# the 2000-grain rate; the published study's 8000-grain runs, median 39.8 ns, 1.14x), in
# log N, flat outside.
NS_FACTOR_BY_GRAINS = ((500, 0.95), (2000, 1.0), (8000, 1.14))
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
    if (studies.get("spontaneous") or {}).get("start_from_reference"):
        problems.append("studies.spontaneous.start_from_reference: true; allowed: only under "
                        "studies.forced (a forced run starts from its spontaneous reference)")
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
        check_group_keys(group, where)
        for values in expand_group(group.get("axes"), where, group.get("zip")):
            point = run_point(base, values, path_keys)
            full = {**base, **point}
            run_values = _run_values(full)
            forcing = {k: normalise(full[k], k) for k in FORCING_AXES if k in full}
            _validate(where, run_values, forcing, study)
            reference = None
            if study == "forced":
                physical = _physical(run_values)
                # a spontaneous run of the same physics, whatever its record: its own
                # condition (a record sized for a peak is not a different reference)
                planned = [r for (s, _), r in runs.items()
                           if s == "spontaneous" and _physical(r.values) == physical]
                if planned:
                    reference = planned[0].path
                else:
                    ref_point = run_point(spont_base, physical, path_keys)
                    reference = point_path(ref_point)
                    ref_values = _run_values({**spont_base, **ref_point})
                    _validate(f"{where} (its spontaneous reference)", ref_values, {},
                              "spontaneous")
                    _add(runs, Run("spontaneous", reference, ref_values, ("reference",),
                                   ref_point))
                if config["studies"]["forced"].get("start_from_reference", False):
                    run_values["start_from"] = (f"{results_root(config)}/runs/spontaneous/"
                                                f"{reference}/run.nc")
            _add(runs, Run(study, point_path(point), run_values, (name,), point, forcing,
                           reference))


def _physical(values: Mapping[str, Any]) -> dict[str, Any]:
    """A run's values without its record keys: what makes it the same physics."""
    return {k: v for k, v in values.items() if k not in RECORD_KEYS and k != "forcing"}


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
                      cell_length: float, lockin_blocks: int | None = None) -> RunConfig:
    """The forced run's RunConfig: one tone per omega_ratio (docs/workflow.md), in the cell of
    its reference.

    pressure: P of the reference run [rho d gamma_dot^2 in code units, force per length];
    number_density: n of its free grains in the bulk [1/d^2]; omega_star: its spontaneous
    angular frequency [rad per code time]; cell_length: its final L [d], kept fixed so that
    the forced flow has the reference's volume (a feedback of its own would land its bulk
    phi, hence P and omega*, a few 0.001 away: P changes by ~5 % per 0.001 near phi 0.78).
    A force density F = forcing_amplitude * P / d is a force per grain f = F / n (the
    paper's F = (4 phi / pi d^2) f with the measured n). lockin_blocks: the analysis' lock-in
    blocks; if given, a record whose blocks cannot hold a period of the lowest tone is
    refused here, before the run is simulated for nothing.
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
    cfg = RunConfig.from_dict({**run_values, "forcing": tones, "cell_length": cell_length})
    if lockin_blocks is not None:
        _check_lockin_blocks(cfg, min(float(r) for r in ratios), lockin_blocks)
    return cfg


# A lock-in block is a little shorter than record / n_blocks (the record's last samples that
# do not fill a block are dropped); a period must fit in it with this margin.
BLOCK_MARGIN = 0.98


def _check_lockin_blocks(cfg: RunConfig, lowest_ratio: float, lockin_blocks: int) -> None:
    """ConfigError if a lock-in block of cfg's record is shorter than its lowest tone's
    period (times BLOCK_MARGIN)."""
    period = 2 * math.pi / min(t.angular_frequency for t in cfg.forcing)   # code time
    block = cfg.record_strain / cfg.shear_rate / lockin_blocks * BLOCK_MARGIN
    if period > block:
        shortest = math.ceil(period * lockin_blocks * cfg.shear_rate / BLOCK_MARGIN)
        raise ConfigError([f"record_strain: {cfg.record_strain:g}; allowed: >= {shortest} for "
                           f"{lockin_blocks} lock-in blocks (analysis.lockin_blocks): the "
                           f"lowest tone, {lowest_ratio:g} omega*, has a period of "
                           f"{period:.4g} code time, longer than a block ({block:.4g}); a "
                           "longer record or fewer lock-in blocks"])


def total_strain(cfg: RunConfig) -> float:
    """Planned strain of a run: preparation (none when it starts from another run's final
    state), transient and record."""
    preparation = 0.0 if cfg.start_from is not None else PREPARATION_STRAIN
    return preparation + cfg.transient_strain + cfg.record_strain


def particle_steps(cfg: RunConfig) -> float:
    """Planned steps x free grains of a run (preparation, transient and record; the engine
    counts free grains)."""
    return total_strain(cfg) / (cfg.shear_rate * cfg.time_step) * cfg.n_grains


def simulate_priority(cfg: RunConfig, resumable: bool) -> int:
    """Scheduling priority of a run's job (higher first): runs with a checkpoint resume
    first, then the costliest (longest first keeps every core busy to the end of a study,
    where the last long run would otherwise run alone): planned particle-steps in units of
    1e8, below the resume bonus."""
    bonus = 10**6
    return bonus * int(resumable) + min(int(particle_steps(cfg) / 1e8), bonus - 1)


def _interpolate(x: float, table: Sequence[tuple[float, float]]) -> float:
    """Piecewise-linear y(x) through the (x, y) rows of `table` (x increasing), flat
    outside (pure Python: the DAG imports this module)."""
    if x <= table[0][0]:
        return table[0][1]
    for (x0, y0), (x1, y1) in zip(table, table[1:], strict=False):
        if x <= x1:
            return y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    return table[-1][1]


def ns_per_particle_step(cfg: RunConfig) -> float:
    """Expected cost of a run per free-grain step [ns] (NS_BY_DT_FRACTION x
    NS_FACTOR_BY_GRAINS, the latter in log N)."""
    rate = _interpolate(cfg.time_step / cfg.contact_duration, NS_BY_DT_FRACTION)
    log_factors = [(math.log(n), f) for n, f in NS_FACTOR_BY_GRAINS]
    return rate * _interpolate(math.log(cfg.n_grains), log_factors)


def cpu_seconds(cfg: RunConfig) -> float:
    """Expected CPU time of a run [s]: particle_steps x ns_per_particle_step (the forcing does
    not change the time step, so a forced run's values suffice)."""
    return particle_steps(cfg) * ns_per_particle_step(cfg) * 1e-9


def wall_seconds(costs: Sequence[float], jobs: int, busy: Sequence[float] = ()) -> float:
    """Expected wall time [s] of runs costing `costs` [CPU s each, one core each], started in
    order, each in the first of `jobs` slots to free up, as Snakemake starts jobs with -j
    jobs; `busy`: seconds left to runs already running, each in a slot of its own (so at
    least that many slots)."""
    slots = list(busy) + [0.0] * max(0, jobs - len(busy))
    heapq.heapify(slots)
    for cost in costs:
        heapq.heappush(slots, heapq.heappop(slots) + cost)
    return max(slots, default=0.0)


def cost_lines(runs: Sequence[Run], jobs: int) -> list[str]:
    """The cost of a plan: one line per study and one for the whole plan, with the
    expected wall time with `jobs` runs at a time (wall_seconds, in plan order)."""
    if jobs < 1:
        raise PlanError([f"jobs: {jobs!r}; allowed: an integer >= 1 (runs at a time)"])
    seconds = [cpu_seconds(r.config) for r in runs]
    lines = []
    for study in dict.fromkeys(r.study for r in runs):
        mine = [s for s, r in zip(seconds, runs, strict=True) if r.study == study]
        lines.append(f"{study:<12} {len(mine):3d} runs  {sum(mine) / 3600:7.2f} CPU-hours")
    steps = [particle_steps(r.config) for r in runs]
    mean_ns = sum(seconds) / sum(steps) * 1e9 if runs else 0.0
    lines.append(f"{'total':<12} {len(runs):3d} runs  {sum(seconds) / 3600:7.2f} CPU-hours, "
                 f"{wall_seconds(seconds, jobs) / 3600:.2f} h wall with -j{jobs} (at "
                 f"{mean_ns:.1f} ns per particle-step on average, the measured rate of two "
                 "runs side by side on a 2-core machine)")
    return lines


def runtime_minutes(cfg: RunConfig) -> int:
    """Requested wall time of a run [min]: cpu_seconds x margin, at least the floor."""
    return max(RUNTIME_FLOOR_MINUTES, math.ceil(cpu_seconds(cfg) * RUNTIME_MARGIN / 60.0))


def mem_mb(cfg: RunConfig) -> int:
    """Requested memory of a run [MB]: interpreter + numba, plus the recorded time series."""
    samples = cfg.record_strain * cfg.samples_per_strain
    series = samples * (4 * cfg.n_modes + 16) * 8
    return int(600 + 3 * series / 1e6)
