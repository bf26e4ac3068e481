"""The run file's spec: what `granwaves simulate` writes (docs/run-file.md), and the
selections of its names the readers use.

The forcing tones: a run file's `forcing_force_per_grain` is the force per grain f of each
tone (code units), where the workflow's `forcing_amplitude` axis and the datasets give the
force density n f in units of the run's P/d (`forcing_in_P_per_d`): two quantities, two names.
"""

from __future__ import annotations

import dataclasses
import json
from typing import Any

from granwaves.config import TONE_DIRECTIONS, RunConfig
from granwaves.contract import units as U
from granwaves.contract.records import Entry, FileSpec, Section
from granwaves.contract.records import attribute as _attr
from granwaves.contract.records import entry as _e
from granwaves.versions import PHYSICS_ATTR

#: The forcing direction flag: the integer code of a tone's direction (the run file's
#: forcing_direction, the engine's tone codes) is its index in config.TONE_DIRECTIONS.
DIRECTION_FLAGS = dict(enumerate(TONE_DIRECTIONS))
#: Units of the forcing axes of the forced study (not RunConfig fields): forcing_amplitude is
#: the force density n f in units of the run's P/d.
FORCING_AXIS_UNITS = {"omega_ratio": U.DIMENSIONLESS,
                      "forcing_amplitude": U.PAPER_FORCE_DENSITY,
                      "forcing_direction": U.DIMENSIONLESS}
#: Unit of every run parameter: RunConfig's field metadata, plus the forcing axes.
PARAMETER_UNITS = {**{f.name: f.metadata["unit"] for f in dataclasses.fields(RunConfig)},
                   **FORCING_AXIS_UNITS}

#: The mode coordinate of every file that holds the projections on sin(n pi z / H).
MODE = _e("mode", "mode", "1", "n of the projection on sin(n pi z / H)", "1..n_modes")
_RUN_COORDS = Section("Coordinates", (
    _e("time", "time", U.TIME, "time since the start of the record",
       "engine time minus record_start_time (the transient is not recorded)"),
    _e("strain", "time", "1", "nominal strain since the record start", "shear_rate * time"),
    MODE,
    _e("z", "z", U.LENGTH, "bin centre above the bottom wall",
       "centre of a profile bin, from the bottom wall line"),
), "Dimensions without a coordinate: `grain` (free grains), `wall_grain`, `tone`.")

_SERIES_NOTE = (
    "Sample k (k = 0, 1, ...) is taken at engine step record_start + (k + 1) * "
    "steps_per_sample - 1; the wall stresses of a sample are the average over the "
    "steps_per_sample steps that end with it, every other series is the instantaneous "
    "value at that step.")
_RUN_SERIES = Section("Time series (sampled `samples_per_strain` times per unit strain)", (
    *(_e(f"u_hat_{c}", ("mode", "time"), U.VELOCITY,
         f"projection of v_{c} on sin(n pi z/H), 2 sum m v sin / sum m",
         f"2 sum_j m_j v_{c},j sin(n pi z_j/H) / sum_j m_j over the free grains (Lees-Edwards "
         "cell: sin(2 pi n z_j / L_z), L_z = gap_height)")
      for c in ("x", "z")),
    *(_e(f"u_hat_{c}_cos", ("mode", "time"), U.VELOCITY,
         f"projection of v_{c} on cos(2 pi n z/L_z), 2 sum m v cos / sum m",
         f"Lees-Edwards cell only: 2 sum_j m_j v_{c},j cos(2 pi n z_j/L_z) / sum_j m_j",
         optional=True)
      for c in ("x", "z")),
    *(_e(f"density_hat_{f}", ("mode", "time"), "1",
         f"projection of the mass density on {f}(2 pi n z/L_z), 2 sum m {f} / sum m",
         f"Lees-Edwards cell only: the amplitude A of a density rho0 (1 + A {f}(k_n z))",
         optional=True)
      for f in ("sin", "cos")),
    _e("pressure_bottom", "time", U.STRESS,
       "normal force per unit length on the bottom wall, compressive > 0",
       "normal force per unit length the grains exert on the bottom wall (wall cell only)",
       optional=True),
    _e("pressure_top", "time", U.STRESS,
       "normal force per unit length on the top wall, compressive > 0",
       "normal force per unit length the grains exert on the top wall (wall cell only)",
       optional=True),
    _e("shear_stress_bottom", "time", U.STRESS,
       "tangential force per unit length on the bottom wall",
       "signed so that steady shear gives > 0 (wall cell only)", optional=True),
    _e("shear_stress_top", "time", U.STRESS, "tangential force per unit length on the top wall",
       "signed so that steady shear gives > 0 (wall cell only)", optional=True),
    *(_e(f"bulk_stress_{ij}", "time", U.STRESS, f"bulk stress {ij}, central half, tension > 0",
         "contact virial + kinetic stress in the central half of the gap (the whole "
         "Lees-Edwards cell)"
         + (" (so bulk_stress_zz ~ -pressure)" if ij == "zz" else ""))
      for ij in ("xx", "zz", "xz")),
    _e("kinetic_energy", "time", U.ENERGY, "kinetic energy of the free grains (trans + rot)",
       "translation + rotation, free grains"),
    _e("max_overlap", "time", U.LENGTH, "largest contact overlap", "over the contacts"),
    _e("mean_overlap", "time", U.LENGTH, "mean contact overlap", "over the contacts"),
    _e("n_contacts", "time", "1", "grain-grain plus grain-wall contacts",
       "number of contacts"),
    _e("phi_bulk_series", "time", "1", "area fraction of the central half of the gap",
       "exact disk-slab areas; its mean is the phi_bulk attribute"),
    _e("pressure", "time", U.STRESS, "mean wall normal stress P(t)",
       "mean of pressure_bottom and pressure_top (Lees-Edwards cell: -bulk_stress_zz)"),
    _e("shear_stress", "time", U.STRESS, "mean wall shear stress tau(t)",
       "mean of shear_stress_bottom and shear_stress_top (Lees-Edwards cell: "
       "bulk_stress_xz)"),
), _SERIES_NOTE)

_RUN_PROFILES = Section("Profiles (time averages over the record, bins of `profile_bin_width`)", (
    _e("phi_profile", "z", "1", "area fraction of free grains", "per bin"),
    _e("u_x_profile", "z", U.VELOCITY, "mean u_x (mass)", "mass-weighted mean u_x per bin"),
    _e("u_x_rms", "z", U.VELOCITY, "rms of u_x about the bin mean",
       "velocity fluctuation along x"),
    _e("u_z_rms", "z", U.VELOCITY, "rms of u_z about the bin mean",
       "velocity fluctuation along z"),
))

_FORCING_NOTE = (
    "The forcing phase is sin(omega * (time + record_start_time)), with `record_start_time` "
    "an attribute, so that readers can rebuild the forcing exactly.")
_RUN_FORCING = Section("Forcing (one entry per tone; empty for a spontaneous run)", (
    _e("forcing_direction", "tone", "1", "forcing direction",
       " / ".join(f'"{d}" = {k}' for k, d in DIRECTION_FLAGS.items())
       + " (flag_values, flag_meanings)",
       fixed_attrs={"flag_values": tuple(DIRECTION_FLAGS),
                    "flag_meanings": " ".join(TONE_DIRECTIONS)}),
    _e("forcing_force_per_grain", "tone", U.FORCE, "force per grain f of the tone",
       "f of f_i = f sin(omega t) sin(pi z_i / H) on every free grain"),
    _e("forcing_angular_frequency", "tone", U.ANGULAR_FREQUENCY, "omega",
       "angular frequency of the tone"),
), _FORCING_NOTE)

#: The final state's variables (signals.nc carries the reference run's).
SNAPSHOT = ("grain_x", "grain_z", "grain_diameter", "wall_x", "wall_z", "wall_diameter")
_RUN_SNAPSHOT = Section("Snapshot (the final state; figure 1a draws it)", (
    _e("grain_x", "grain", U.LENGTH, "free grain centre x", "final state"),
    _e("grain_z", "grain", U.LENGTH, "free grain centre z", "final state"),
    _e("grain_diameter", "grain", U.LENGTH, "free grain diameter", "free grains"),
    _e("wall_x", "wall_grain", U.LENGTH, "wall grain centre x", "final state (wall cell only)",
       optional=True),
    _e("wall_z", "wall_grain", U.LENGTH, "wall grain centre z", "fixed (wall cell only)",
       optional=True),
    _e("wall_diameter", "wall_grain", U.LENGTH, "wall grain diameter",
       "glued grains (wall cell only)", optional=True),
))

_RUN_MEASURED = Section("Measured scalars of the record", (
    _attr("pressure", U.STRESS, "P: mean wall normal stress", "time average of pressure"),
    _attr("shear_stress", U.STRESS, "tau: mean wall shear stress",
          "time average of shear_stress"),
    _attr("mu", "1", "mu = tau / P on the walls", "ratio of the two averages"),
    _attr("phi_bulk", "1", "measured bulk area fraction (central half of the gap)",
          "time average of phi_bulk_series"),
    _attr("phi_global", "1", "global area fraction", "free-grain area / (L H)"),
    _attr("shear_rate_bulk", U.RATE, "bulk shear rate (central half of the gap)",
          "least-squares slope of u_x_profile over the bins whose centres lie in "
          "[H/4, 3H/4]"),
    _attr("shear_rate_nominal", U.RATE, "nominal shear rate V/H",
          "the shear_rate parameter"),
    _attr("inertial_number", "1", "inertial number I (bulk shear rate)",
          "shear_rate_bulk / sqrt(P) (rho = d = 1)"),
    _attr("kappa_n", "1", "kappa_n = kn / P", "normal stiffness over the pressure"),
    _attr("kappa_t", "1", "kappa_t = kt / P", "tangential stiffness over the pressure"),
    _attr("number_density", U.NUMBER_DENSITY, "number density of free grains in the bulk",
          "free-grain centres per area in the central half, time average"),
    _attr("forcing_in_P_per_d", U.PAPER_FORCE_DENSITY, "force density of each tone",
          "JSON list, n f / (P/d) per tone"),
    _attr("time_step", U.TIME, "integration time step", "the resolved dt"),
    _attr("contact_duration", U.TIME, "contact duration t_c of the lightest pair",
          "of two grains of diameter_min"),
    _attr("cell_length", U.LENGTH, "cell length L",
          "final L (fed back on the bulk phi during the transient, or the configured one); "
          "replaces the cell_length parameter"),
    _attr("record_start_time", U.TIME, "engine time at the start of the record",
          "the forcing phase origin of the record"),
    _attr("stationary", "1", "1 if the first and second halves of the record agree",
          "P and tau: the halves' means differ by less than 3 combined block standard "
          "errors (5 blocks per half); 0 for a record of fewer than 20 samples"),
    _attr("phi_target_missed", "1", "1 if the measured bulk phi missed its target",
          "|phi_bulk - phi| > phi_tolerance (the run is kept)"),
))

_RUN_DIAGNOSTICS = Section("Engine diagnostics", (
    _attr("phi_bulk_std", "1", "standard deviation of phi_bulk_series", "over the samples"),
    _attr("preparation_strain", "1", "strain of the growth phase",
          "sheared while the grains grow, before the transient"),
    _attr("steps_per_sample", "1", "engine steps between two samples", "per sample"),
    _attr("n_steps", "1", "engine steps of the whole run", "growth + transient + record"),
    _attr("neighbour_rebuilds", "1", "rebuilds of the neighbour list", "over the run"),
    _attr("wall_grains_per_wall", "1", "glued grains per wall", "on each wall"),
    _attr("wall_grain_spacing", U.LENGTH, "distance between neighbouring wall grains",
          "L / wall_grains_per_wall"),
    _attr("wall_shift_bottom", U.LENGTH, "x shift of the bottom wall at the end",
          "modulo L"),
    _attr("image_offset", U.LENGTH, "x offset of the top wall (Lees-Edwards cell: of the "
          "image above) from the bottom wall at the end",
          "modulo L; gamma_dot L_z t in a Lees-Edwards cell, where a restart needs it"),
    _attr("length_feedback", "", "history of the cell-length feedback",
          "JSON list of [strain, bulk phi of the window, L during the window, L estimate "
          "L phi / target] per correction of L"),
    _attr("pressure_drift", U.STRESS, "second-half minus first-half mean of P",
          "the stationarity test of `stationary`"),
    _attr("pressure_drift_error", U.STRESS, "combined block standard error of pressure_drift",
          "5 blocks per half"),
    _attr("shear_stress_drift", U.STRESS, "second-half minus first-half mean of tau",
          "the stationarity test of `stationary`"),
    _attr("shear_stress_drift_error", U.STRESS,
          "combined block standard error of shear_stress_drift", "5 blocks per half"),
    _attr("mean_overlap_record", U.LENGTH, "time average of mean_overlap", "over the record"),
    _attr("n_free_grains", "1", "number of free grains", "as simulated"),
))

PROVENANCE = (
    _attr("granwaves_version", "", "package version", "granwaves.__version__"),
    _attr("git_commit", "", "commit of the source tree",
          "git rev-parse HEAD of granwaves' own checkout, '-dirty' if its code (src, "
          "workflow, config) is modified, 'unknown' outside one (an installed copy)"),
    _attr("created", "", "creation time (UTC, ISO 8601)",
          "the only attribute that differs between two identical runs"),
    _attr("Conventions", "", "CF-1.10", "netCDF conventions"),
)


def _config_entry(f: dataclasses.Field) -> Entry:
    encoding = {"forcing": " (JSON list of {direction, amplitude, angular_frequency})"}
    none = " (None stored as the string \"none\")" if f.default is None else ""
    return _attr(f.name, f.metadata["unit"], f.metadata["doc"],
                 f.metadata["doc"] + encoding.get(f.name, "") + none)


_MEASURED_NAMES = {e.name for e in _RUN_MEASURED.entries}
_RUN_CONFIG = Section(
    "Run parameters (every resolved RunConfig field under its own name)",
    (*(_config_entry(f) for f in dataclasses.fields(RunConfig) if f.name not in _MEASURED_NAMES),
     _attr("config_json", "", "the whole resolved RunConfig", "JSON, keys sorted")),
    "Units, bounds and defaults: `granwaves schema`.")

RUN_FILE = FileSpec(
    "The run file",
    "`granwaves simulate` writes one netCDF file per run: the contract between the engine "
    "(writer) and the analysis and workflow (readers). Code units: rho = d = 1, time in code "
    "units (the nominal shear rate is the `shear_rate` attribute). Every variable carries "
    "`units` and `long_name`; readers use only what is listed here.",
    (_RUN_COORDS, _RUN_SERIES, _RUN_PROFILES, _RUN_FORCING, _RUN_SNAPSHOT),
    (_RUN_CONFIG, _RUN_MEASURED, _RUN_DIAGNOSTICS, Section("Provenance", (
        *PROVENANCE,
        _attr(PHYSICS_ATTR, "1", "version of the engine's physics",
              "granwaves.versions.PHYSICS_VERSION: the workflow reuses only run files of the "
              "current one (docs/workflow.md)"))),
     ),
)
RUN_VARIABLES = RUN_FILE.variable_entries()
RUN_ATTRIBUTES = RUN_FILE.attribute_entries()
#: The run-file variables that are coordinates.
RUN_COORDS = tuple(e.name for e in _RUN_COORDS.entries)
#: The variables of one cell only (the run file's `cell` attribute): the Lees-Edwards cell's
#: projections on cos and of the density, and the walls' series and snapshot.
LEES_EDWARDS_ONLY = ("u_hat_x_cos", "u_hat_z_cos", "density_hat_sin", "density_hat_cos")
WALL_CELL_ONLY = ("pressure_bottom", "pressure_top", "shear_stress_bottom",
                  "shear_stress_top", "wall_x", "wall_z", "wall_diameter")

#: Run-file attributes the per-run summary reports beside P, tau and mu.
RUN_SCALARS = ("phi_bulk", "phi_global", "inertial_number", "kappa_n", "kappa_t",
               "shear_rate_nominal", "shear_rate_bulk", "number_density", "stationary",
               "phi_target_missed", "transient_strain")
#: Run-file attributes the datasets carry per run: {name: (units, long_name)}.
RUN_ATTRS = {n: (RUN_ATTRIBUTES[n].units, RUN_ATTRIBUTES[n].long_name)
             for n in ("phi_bulk", "phi_global", "inertial_number", "kappa_n", "kappa_t",
                       "shear_rate_bulk", "shear_rate_nominal", "number_density",
                       "stationary", "phi_target_missed")}
#: RunConfig fields spontaneous.nc carries per run: {name: long_name}.
CONFIG_KEYS = {"restitution": "restitution coefficient e", "kn": "normal stiffness kn",
               "kt_ratio": "kt / kn", "gap_height": "H between the wall lines",
               "n_grains": "number of free grains"}
#: Variables of spontaneous.nc that label a Fig. 1c curve (signals.nc: c_<key>).
SIGNAL_LABEL_KEYS = ("kappa_n", "kappa_t", "restitution", "phi_bulk")
def config_attrs(cfg: RunConfig) -> dict[str, Any]:
    """The run-parameter attributes of a run file: every RunConfig field under its own name
    (the tones as JSON, None as "none") and config_json."""
    out = {}
    for key, value in cfg.to_dict().items():
        if key == "forcing":
            value = json.dumps(value)
        elif value is None:
            value = "none"
        out[key] = value
    out["config_json"] = cfg.to_json()
    return out
