"""Run parameters: the one schema (docs/workflow.md) used by the API, the CLI and the workflow.

Code units: grain density rho = 1 (2D, mass per area), mean diameter d = 1, time as set
by `shear_rate` (the nominal V/H). Every field below carries its unit, its bounds and a
one-line description in its metadata; `json_schema()` turns the same table into the JSON
schema that the Snakemake workflow validates its config against, so the bounds live in
exactly one place.

    cfg = RunConfig.from_dict({"phi": 0.78, "restitution": 0.5})
    cfg = cfg.replace(kn=1e5)            # validated again
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from granwaves.errors import ConfigError, did_you_mean


def _param(default, doc: str, unit: str = "1", *, minimum=None, maximum=None,
           exclusive_minimum=None, exclusive_maximum=None, enum=None):
    meta = {"doc": doc, "unit": unit, "minimum": minimum, "maximum": maximum,
            "exclusive_minimum": exclusive_minimum, "exclusive_maximum": exclusive_maximum,
            "enum": enum}
    return field(default=default, metadata=meta)


# The forcing directions; a direction's index here is its integer code (the engine's tone
# codes, the run file's forcing_direction flag).
TONE_DIRECTIONS = ("x", "z")
# The largest time step, as a fraction of the lightest pair's contact duration: velocity
# Verlet on the damped spring stays stable well beyond (about 0.6 t_c); 0.25 still resolves
# the lightest collision in four steps.
MAX_DT_FRACTION = 0.25
# The smallest: 1e4 steps per lightest collision, far past any convergence need (and a time
# step that cannot underflow).
MIN_DT_FRACTION = 1.0e-4
# The clamped law's damping ratio is found for e down to ~1e-12; the paper's range is 0.1-0.9.
MIN_RESTITUTION = 1.0e-3


# RunConfig fields that change how a run is recorded or started, not the system it simulates: a
# forced run's reference is the spontaneous run that agrees with it on every other field.
RECORD_KEYS = ("transient_strain", "record_strain", "samples_per_strain", "n_modes",
               "profile_bin_width", "checkpoint_every_strain", "threads", "neighbour_skin",
               "start_from")


@dataclass(frozen=True)
class Tone:
    """One forcing tone: f_i = amplitude sin(angular_frequency t) sin(pi z_i / H) along
    `direction`, on every free grain (z from the bottom wall line, docs/model.md, "Conventions").

    amplitude: force per grain [rho d^3 gamma_dot^2 in code units, i.e. m d / t^2];
    angular_frequency: [rad per code time unit].
    """

    direction: str = "z"
    amplitude: float = 0.0
    angular_frequency: float = 1.0


@dataclass(frozen=True)
class RunConfig:
    """All parameters of one DEM run (code units rho = d = 1)."""

    # --- reproducibility
    seed: int = _param(0, "random seed of the packing (same seed -> same run)", minimum=0)
    # --- grains and cell
    n_grains: int = _param(2000, "number of free grains", minimum=50, maximum=10_000_000)
    gap_height: float = _param(40.0, "H: distance between the lines through the wall grains' "
                               "centres", "d", minimum=5.0)
    cell: str = _param("walls", "the cell: \"walls\" (grains between two rough walls at z = 0 "
                       "and gap_height, sheared by the walls) or \"lees_edwards\" (periodic "
                       "in x and z, the images along z sliding at shear_rate * gap_height: "
                       "the bulk without walls; gap_height is its period L_z, phi its global "
                       "area fraction, the cell length fixed by them)",
                       enum=["walls", "lees_edwards"])
    phi: float = _param(0.78, "target *bulk* area fraction (central half of the gap, sheared)",
                        exclusive_minimum=0.0, exclusive_maximum=0.9)
    cell_length: float | None = _param(None, "fixed cell length L (None: L fed back on the "
                                       "bulk phi during the transient); a forced run takes "
                                       "its spontaneous reference's final L", "d",
                                       exclusive_minimum=0.0, maximum=1.0e6)
    start_from: str | None = _param(None, "run file (netCDF) of a finished run of the same "
                                    "grains whose final state this run starts from instead "
                                    "of a new packing: grains, walls and cell length "
                                    "(cell_length must be its L), velocities on the nominal "
                                    "shear profile, no growth; a forced run starts from its "
                                    "spontaneous reference (docs/workflow.md)", "path")
    phi_tolerance: float = _param(0.002, "largest allowed |measured bulk phi - phi| before the "
                                  "run reports a miss", exclusive_minimum=0.0, maximum=0.05)
    diameter_min: float = _param(0.5, "smallest free-grain diameter", "d", minimum=0.01)
    diameter_max: float = _param(1.5, "largest free-grain diameter", "d",
                                 exclusive_minimum=0.0)
    diameter_distribution: str = _param("uniform", "distribution of free-grain diameters "
                                        "between diameter_min and diameter_max",
                                        enum=["uniform", "uniform_area"])
    wall_grain_diameter: float = _param(1.0, "diameter of the (monodisperse) glued wall "
                                        "grains", "d", exclusive_minimum=0.0, maximum=2.0)
    # --- contact law
    kn: float = _param(1.0e6, "normal spring stiffness", "rho d^2 gamma_dot^2",
                       exclusive_minimum=0.0)
    kt_ratio: float = _param(0.5, "kt / kn (tangential spring)", minimum=0.0, maximum=2.0)
    restitution: float = _param(0.5, "normal restitution coefficient e of a binary collision "
                                "(force clamped repulsive)", minimum=MIN_RESTITUTION, maximum=1.0)
    friction: float = _param(0.4, "Coulomb friction coefficient mu_p (grain-grain and "
                             "grain-wall)", minimum=0.0, maximum=10.0)
    # --- integration
    # 0.08 and a 0.3 d skin: the published study's converged numerics (docs/engine.md,
    # "Convergence of the numerical parameters"; BENCHMARKS.md, "Skin at the study's time
    # step"), so that a run config written by hand costs and means what a study run does.
    dt_fraction: float = _param(0.08, "time step as a fraction of the contact duration t_c of "
                                "the lightest pair (0.25 at most: ~4 steps per lightest "
                                "collision; docs/engine.md gives the measured convergence)",
                                minimum=MIN_DT_FRACTION, maximum=MAX_DT_FRACTION)
    dt: float | None = _param(None, "explicit time step (overrides dt_fraction); refused "
                              "outside [1e-4, 0.25] t_c of the lightest pair", "1/gamma_dot",
                              exclusive_minimum=0.0)
    # 0.3: at dt_fraction 0.08 a 0.1 d list is rebuilt every ~30 steps; 0.3 d is ~6 % faster
    # per particle-step at 2000 and 8000 grains (BENCHMARKS.md). Exact at any value.
    neighbour_skin: float = _param(0.3, "Verlet-list skin", "d", exclusive_minimum=0.0,
                                   maximum=2.0)
    threads: int = _param(1, "CPU threads of one run; the kernels are serial (so that -j2 "
                          "runs two jobs), parallel kernels are not written yet", minimum=1,
                          maximum=1)
    # --- protocol
    shear_rate: float = _param(1.0, "nominal shear rate V/H (walls at +-V/2)",
                               "gamma_dot", exclusive_minimum=0.0)
    growth_strain: float = _param(2.0, "preparation: strain sheared while the grains grow "
                                  "from their lattice size to their diameters", "1",
                                  minimum=0.05, maximum=100.0)
    transient_strain: float = _param(100.0, "strain sheared (after preparation) and discarded "
                                     "before recording", "1", minimum=0.0)
    record_strain: float = _param(200.0, "strain recorded after the transient", "1",
                                  exclusive_minimum=0.0)
    samples_per_strain: float = _param(50.0, "time-series samples per unit strain", "1",
                                       minimum=1.0, maximum=1.0e5)
    n_modes: int = _param(3, "projections on sin(n pi z/H) for n = 1..n_modes", minimum=1,
                          maximum=20)
    profile_bin_width: float = _param(1.0, "width of the z bins of the profiles", "d",
                                      minimum=0.05, maximum=10.0)
    forcing: tuple[Tone, ...] = _param((), "bulk forcing tones (empty: spontaneous run)")
    # --- reliability
    checkpoint_every_strain: float = _param(10.0, "strain between checkpoints (0: none)",
                                            minimum=0.0)
    max_overlap: float = _param(0.1, "blow-up bound on overlap / smaller diameter",
                                exclusive_minimum=0.0, maximum=0.5)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> RunConfig:
        """Build and validate. Unknown keys, wrong types and out-of-range values are errors
        that name the key, the value given and what is allowed."""
        if not isinstance(values, Mapping):
            raise ConfigError([f"run configuration must be a mapping, got {values!r}"])
        problems: list[str] = []
        names = [f.name for f in dataclasses.fields(cls)]
        kwargs: dict[str, Any] = {}
        for key, value in values.items():
            if key not in names:
                problems.append(f"{key}: unknown key (given {value!r})"
                                f"{did_you_mean(key, names)}; allowed keys: "
                                f"{', '.join(names)}")
                continue
            kwargs[key] = value
        for f in dataclasses.fields(cls):
            if f.name in kwargs:
                try:
                    kwargs[f.name] = _coerce(f, kwargs[f.name])
                except ValueError as err:
                    problems.append(str(err))
                    del kwargs[f.name]
        if problems:
            raise ConfigError(problems)
        cfg = cls(**kwargs)
        cfg.validate()
        return cfg

    def replace(self, **changes: Any) -> RunConfig:
        """A validated copy with some fields changed."""
        return RunConfig.from_dict({**self.to_dict(), **changes})

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (JSON/YAML-able), the inverse of from_dict."""
        out = dataclasses.asdict(self)
        out["forcing"] = [dataclasses.asdict(t) for t in self.forcing]
        return out

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True)

    # ------------------------------------------------------------------ derived values
    @property
    def wall_velocity(self) -> float:
        """V: the walls move at +V/2 (top) and -V/2 (bottom) along x [d per code time]."""
        return self.shear_rate * self.gap_height

    @property
    def lees_edwards(self) -> bool:
        """True for the periodic cell with sliding images (no walls)."""
        return self.cell == "lees_edwards"

    @property
    def kt(self) -> float:
        return self.kt_ratio * self.kn

    @property
    def lightest_reduced_mass(self) -> float:
        """m* of the lightest pair (two grains of diameter_min), rho = 1: m = pi d^2 / 4."""
        return 0.5 * math.pi * self.diameter_min**2 / 4.0

    @property
    def contact_duration(self) -> float:
        """t_c of the lightest pair [code time] (clamped law, granwaves.binary_collision)."""
        from granwaves.binary_collision import contact_duration

        return contact_duration(self.kn, self.restitution, self.lightest_reduced_mass)

    @property
    def time_step(self) -> float:
        """The integration time step [code time]."""
        return self.dt if self.dt is not None else self.dt_fraction * self.contact_duration

    @property
    def mean_grain_area(self) -> float:
        """<pi d^2 / 4> of the diameter distribution [d^2]."""
        a, b = self.diameter_min, self.diameter_max
        if self.diameter_distribution == "uniform":
            mean_d2 = (a * a + a * b + b * b) / 3.0
        else:  # uniform in d^2
            mean_d2 = 0.5 * (a * a + b * b)
        return math.pi * mean_d2 / 4.0

    @property
    def free_grain_area(self) -> float:
        """Expected total area of the free grains, n_grains <pi d^2 / 4> [d^2]."""
        return self.n_grains * self.mean_grain_area

    # ------------------------------------------------------------------ validation
    def validate(self) -> None:
        """Bounds of every field, then the checks that involve several fields."""
        problems = []
        for f in dataclasses.fields(self):
            problems += _check_bounds(f, getattr(self, f.name))
        if problems:
            raise ConfigError(problems)
        problems += self._cross_checks()
        if problems:
            raise ConfigError(problems)

    def _cross_checks(self) -> list[str]:
        p = []
        if self.diameter_min > self.diameter_max:
            p.append(f"diameter_min: {self.diameter_min!r} is larger than diameter_max="
                     f"{self.diameter_max!r}; allowed: diameter_min <= diameter_max")
        if self.gap_height < 5.0 * max(self.diameter_max, self.wall_grain_diameter):
            p.append(f"gap_height: {self.gap_height!r} is too small for grains up to "
                     f"{self.diameter_max!r} d; allowed: gap_height >= 5 * diameter_max")
        # Cell length that holds n_grains at phi over the gap: must fit several big grains.
        length = self.free_grain_area / (self.phi * self.gap_height)
        if length < 5.0 * self.diameter_max:
            p.append(f"n_grains: {self.n_grains!r} gives a cell length {length:.3g} d for "
                     f"gap_height={self.gap_height!r}, phi={self.phi!r}; allowed: enough grains "
                     f"for a length >= 5 * diameter_max = {5 * self.diameter_max:.3g} d")
        if self.cell_length is not None:
            fraction = self.free_grain_area / (self.cell_length * self.gap_height)
            if self.cell_length < 5.0 * self.diameter_max or fraction >= 0.9:
                p.append(f"cell_length: {self.cell_length!r} d holds the grains at a global "
                         f"area fraction {fraction:.3g}; allowed: cell_length >= 5 * "
                         f"diameter_max = {5 * self.diameter_max:.3g} d and a global area "
                         "fraction below 0.9")
        if self.lees_edwards and self.cell_length is not None and self.start_from is None:
            p.append(f"cell_length: {self.cell_length!r} with cell lees_edwards; allowed: "
                     "none (the cell length is the grains' area / (phi * gap_height)), "
                     "except for a run started from another (start_from)")
        if self.dt is not None and not p:
            t_c = self.contact_duration
            if not MIN_DT_FRACTION * t_c <= self.dt <= MAX_DT_FRACTION * t_c:
                p.append(f"dt: {self.dt!r} is out of range for kn={self.kn!r} "
                         f"(contact duration of the lightest pair t_c={t_c:.4g}); allowed: "
                         f"{MIN_DT_FRACTION:g} t_c <= dt <= {MAX_DT_FRACTION} t_c = "
                         f"{MAX_DT_FRACTION * t_c:.4g}")
        for i, tone in enumerate(self.forcing):
            if tone.angular_frequency <= 0.0 or not math.isfinite(tone.angular_frequency):
                p.append(f"forcing[{i}].angular_frequency: {tone.angular_frequency!r}; "
                         "allowed: a finite number > 0")
            if tone.amplitude < 0.0 or not math.isfinite(tone.amplitude):
                p.append(f"forcing[{i}].amplitude: {tone.amplitude!r}; allowed: a finite "
                         "number >= 0")
        return p


# ---------------------------------------------------------------------- helpers
_TYPES = {"int": int, "float": float, "str": str, "float | None": float, "str | None": str}


def _coerce(f: dataclasses.Field, value: Any) -> Any:
    """Type-check one value: a number in any notation (int, float, numeric string) where a
    float belongs; where an int belongs, one without a fractional part."""
    if f.name == "forcing":
        return _coerce_forcing(value)
    kind = f.type if isinstance(f.type, str) else f.type.__name__
    if kind.endswith("| None") and value is None:
        return None
    want = _TYPES[kind]
    if want in (int, float) and isinstance(value, str):
        # a number spelt as a string (JSON, a dict built by hand) is that number
        with contextlib.suppress(ValueError):
            value = float(value)
    if want is int and isinstance(value, float) and value.is_integer():
        value = int(value)   # 8e3 grains are 8000 grains: a number in any notation
    ok = (isinstance(value, want) or (want is float and isinstance(value, int))) and not (
        isinstance(value, bool))
    if not ok:
        raise ValueError(f"{f.name}: {value!r} has type {type(value).__name__}; allowed: "
                         f"{'a number' if want is float else want.__name__}")
    if want is float:
        try:
            value = float(value)
        except OverflowError:
            raise ValueError(f"{f.name}: {value!r} is beyond the range of a float; allowed: "
                             "a finite number") from None
        if not math.isfinite(value):
            raise ValueError(f"{f.name}: {value!r}; allowed: a finite number")
    return value


def _coerce_forcing(value: Any) -> tuple[Tone, ...]:
    if isinstance(value, Mapping):
        value = [value]
    if not isinstance(value, list | tuple):
        raise ValueError(f"forcing: {value!r}; allowed: a list of tones "
                         "{direction, amplitude, angular_frequency}")
    tones = []
    allowed = {f.name for f in dataclasses.fields(Tone)}
    for i, item in enumerate(value):
        if isinstance(item, Tone):
            tones.append(item)
            continue
        if not isinstance(item, Mapping) or set(item) - allowed:
            raise ValueError(f"forcing[{i}]: {item!r}; allowed: a mapping with keys "
                             f"{sorted(allowed)}")
        direction = item.get("direction", "z")
        if direction not in TONE_DIRECTIONS:
            raise ValueError(f"forcing[{i}].direction: {direction!r}; allowed: "
                             f"{list(TONE_DIRECTIONS)}")
        nums = {}
        for key in ("amplitude", "angular_frequency"):
            v = item.get(key, getattr(Tone, key))
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise ValueError(f"forcing[{i}].{key}: {v!r}; allowed: a number")
            nums[key] = float(v)
        tones.append(Tone(direction=direction, **nums))
    return tuple(tones)


def _check_bounds(f: dataclasses.Field, value: Any) -> list[str]:
    m = f.metadata
    if value is None or not m:
        return []
    if m["enum"] is not None:
        return [] if value in m["enum"] else [
            f"{f.name}: {value!r}; allowed: one of {m['enum']}"]
    if not isinstance(value, int | float):
        return []
    checks = [("minimum", lambda v, b: v >= b, ">="), ("maximum", lambda v, b: v <= b, "<="),
              ("exclusive_minimum", lambda v, b: v > b, ">"),
              ("exclusive_maximum", lambda v, b: v < b, "<")]
    lo_hi = [f"{sym} {m[k]}" for k, _, sym in checks if m[k] is not None]
    for key, ok, _ in checks:
        if m[key] is not None and not ok(value, m[key]):
            return [f"{f.name}: {value!r} is out of range; allowed: {' and '.join(lo_hi)}"
                    f" [{m['unit']}]"]
    return []


def json_schema() -> dict[str, Any]:
    """JSON schema (draft 2020-12) of a run configuration, generated from RunConfig.

    The workflow validates each study's run parameters against it; the cross-field checks
    (dt against kn, geometry) run in RunConfig.validate when each run is resolved.
    """
    props: dict[str, Any] = {}
    json_names = {"minimum": "minimum", "maximum": "maximum",
                  "exclusive_minimum": "exclusiveMinimum",
                  "exclusive_maximum": "exclusiveMaximum", "enum": "enum"}
    for f in dataclasses.fields(RunConfig):
        m = f.metadata
        if f.name == "forcing":
            props[f.name] = {
                "type": "array", "description": m["doc"],
                "items": {"type": "object", "additionalProperties": False, "properties": {
                    "direction": {"enum": list(TONE_DIRECTIONS)},
                    "amplitude": {"type": "number", "minimum": 0},
                    "angular_frequency": {"type": "number", "exclusiveMinimum": 0}}}}
            continue
        kind = f.type if isinstance(f.type, str) else f.type.__name__
        json_type = {"int": "integer", "float": "number", "str": "string",
                     "float | None": ["number", "null"], "str | None": ["string", "null"]}[kind]
        prop = {"type": json_type, "description": f"{m['doc']} [{m['unit']}]",
                "default": f.default}
        prop.update({json_names[k]: m[k] for k in json_names if m[k] is not None})
        props[f.name] = prop
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": "granwaves run configuration", "type": "object",
            "additionalProperties": False, "properties": props}


def load_yaml(path: str, overrides: list[str] | None = None) -> RunConfig:
    """Read a YAML run config and apply `key=value` overrides (values parsed as YAML), both
    through granwaves.yamlfile (numbers in any notation; a bad file is one line)."""
    from granwaves.yamlfile import parse_yaml, read_yaml

    values = read_yaml(path, "run configuration") or {}
    if not isinstance(values, dict):
        raise ConfigError([f"{path}: the file must hold a mapping of run parameters"])
    for item in overrides or []:
        key, sep, raw = item.partition("=")
        if not sep or not key:
            raise ConfigError([f"--set {item!r}: allowed form is key=value"])
        values[key.strip()] = parse_yaml(raw, f"--set {item!r}")
    return RunConfig.from_dict(values)
