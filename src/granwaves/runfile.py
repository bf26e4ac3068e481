"""The contract between the stages, declared once: the names, units, CF long names and
one-line meanings of the run file's and the datasets' variables and attributes, and the
omega* estimators (one record each).

The engine's writer and the synthetic test runs build run files with `run_dataset`, which
refuses a name the contract does not hold or a missing one; the readers (analysis, reducers)
import their selections of names from here; `check` compares a file with the contract, and
docs/run-file.md is rendered from it (`granwaves contract --markdown > docs/run-file.md`; a
test fails when the page is stale).

Pure Python: importing this module imports neither numba nor xarray.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from granwaves.config import TONE_DIRECTIONS, RunConfig
from granwaves.errors import ContractError
from granwaves.versions import PHYSICS_ATTR, REDUCTION_ATTR

# ---------------------------------------------------------------------- records


@dataclass(frozen=True)
class Entry:
    """One variable or attribute of a file.

    dims: the variable's dimensions (() for a scalar or a global attribute); units and
    long_name: the CF attributes every variable carries (for a global attribute, the unit
    of its value, "" for text); meaning: one line for the reader. optional: present only
    where the meaning says so. fixed_attrs: further attributes of fixed value written with
    the variable; extra_attrs: further attributes whose value varies, {name: meaning}.
    family: a pattern such as "param_<key>" shared by entries rendered as one row.
    """

    name: str
    dims: tuple[str, ...]
    units: str
    long_name: str
    meaning: str
    optional: bool = False
    fixed_attrs: Mapping[str, Any] = field(default_factory=dict)
    extra_attrs: Mapping[str, str] = field(default_factory=dict)
    family: str = ""


@dataclass(frozen=True)
class Section:
    """Entries shown under one heading, with a Markdown note (conventions) below it."""

    title: str
    entries: tuple[Entry, ...]
    note: str = ""


@dataclass(frozen=True)
class FileSpec:
    """The variables (coordinates first) and global attributes of one kind of file."""

    title: str
    intro: str
    variables: tuple[Section, ...]
    attributes: tuple[Section, ...]

    def variable_entries(self) -> dict[str, Entry]:
        return {e.name: e for s in self.variables for e in s.entries}

    def attribute_entries(self) -> dict[str, Entry]:
        return {e.name: e for s in self.attributes for e in s.entries}


@dataclass(frozen=True)
class Estimator:
    """One omega* estimator, under every name it goes by.

    name: its name in the workflow config (analysis.omega_star_estimator), the CLI
    (--estimator) and the datasets (omega_star_estimator); variable: the attribute of the
    analysis file and the variable of spontaneous.nc that hold its omega* [rad per code
    time]; method: the `estimator` of its analysis.blocks.Estimate (stored as
    <variable>_estimator); result_field: the analysis.spectra.SpontaneousSpectrum field;
    label: for figure legends and tables; description: what it measures and how its
    standard error is obtained.
    """

    name: str
    variable: str
    method: str
    result_field: str
    label: str
    description: str


@dataclass(frozen=True)
class SpectrumEstimate:
    """A measured quantity of a spontaneous spectrum, stored in the analysis file as the
    attributes <name>, <name>_stderr, _ci_low, _ci_high, _n_blocks, _estimator, _unit,
    _confidence (analysis.blocks.Estimate.as_dict)."""

    name: str
    result_field: str
    method: str
    units: str
    long_name: str
    stderr_long_name: str


# ---------------------------------------------------------------------- shared vocabulary

#: The forcing direction flag: the integer code of a tone's direction (the run file's
#: forcing_direction, the engine's tone codes) is its index in config.TONE_DIRECTIONS.
DIRECTION_FLAGS = dict(enumerate(TONE_DIRECTIONS))

ACF_METHOD = "autocorrelation_first_maximum"
GAUSSIAN_METHOD = "gaussian_peak"
OSCILLATOR_METHOD = "damped_oscillator_fit"
JACKKNIFE = "delete-one-block jackknife"
BLOCK_SPREAD = ("delete-one-group jackknife over n_blocks groups of Welch segments (analyses "
                "made before it: spread of the per-block fits / sqrt(n_blocks))")

ESTIMATORS = (
    Estimator("autocorrelation", "omega_star_autocorrelation", ACF_METHOD, "omega_star",
              "autocorrelation first maximum",
              "2 pi / tau_1, tau_1 the first maximum of the autocorrelation of u_hat_z after "
              f"its first zero (cubic-refined; the paper's); standard error: {JACKKNIFE}"),
    Estimator("gaussian_peak", "omega_peak_gaussian", GAUSSIAN_METHOD, "gaussian_centre",
              "Gaussian PSD peak",
              "centre of a Gaussian fitted to the Welch PSD above half its height; standard "
              f"error: {BLOCK_SPREAD}"),
    Estimator("damped_oscillator", "omega0_oscillator", OSCILLATOR_METHOD, "oscillator_omega0",
              "damped-oscillator fit",
              "omega_0 of a damped-oscillator line shape fitted to the whole PSD peak; "
              f"standard error: {BLOCK_SPREAD}"),
)
ESTIMATOR_BY_NAME = {e.name: e for e in ESTIMATORS}
ESTIMATOR_NAMES = tuple(ESTIMATOR_BY_NAME)
#: The omega* the datasets call omega_star unless the workflow config chooses another: the
#: published study's (config/config.yaml), so that a run analysed by hand gives its numbers.
DEFAULT_ESTIMATOR = "damped_oscillator"

_OMEGA_UNITS = "rad per code time"
SPECTRUM_ESTIMATES = (
    SpectrumEstimate("omega_star_autocorrelation", "omega_star", ACF_METHOD, _OMEGA_UNITS,
                     "omega* from the first maximum of the autocorrelation",
                     f"standard error of omega_star_autocorrelation ({JACKKNIFE})"),
    SpectrumEstimate("omega_peak_gaussian", "gaussian_centre", GAUSSIAN_METHOD, _OMEGA_UNITS,
                     "centre of a Gaussian fit of the PSD peak",
                     "standard error of omega_peak_gaussian (block spread)"),
    SpectrumEstimate("fwhm_gaussian", "gaussian_fwhm", GAUSSIAN_METHOD, _OMEGA_UNITS,
                     "FWHM of the Gaussian fit of the PSD peak",
                     "standard error of fwhm_gaussian (block spread)"),
    SpectrumEstimate("omega0_oscillator", "oscillator_omega0", OSCILLATOR_METHOD, _OMEGA_UNITS,
                     "omega_0 of a damped-oscillator fit of the PSD",
                     "standard error of omega0_oscillator (block spread)"),
    SpectrumEstimate("quality_oscillator", "oscillator_quality", OSCILLATOR_METHOD, "1",
                     "quality factor Q of the damped-oscillator fit",
                     "standard error of quality_oscillator (block spread)"),
    SpectrumEstimate("fwhm_oscillator", "oscillator_fwhm", OSCILLATOR_METHOD, _OMEGA_UNITS,
                     "FWHM of the damped-oscillator line",
                     "standard error of fwhm_oscillator (block spread)"),
)
SPECTRUM_ESTIMATE_BY_NAME = {q.name: q for q in SPECTRUM_ESTIMATES}
#: The spectrum estimates stacked into spontaneous.nc (each with its _stderr).
SPONTANEOUS_ESTIMATES = ("omega_star_autocorrelation", "omega_peak_gaussian",
                         "omega0_oscillator", "fwhm_gaussian")

#: Units of the forcing axes of the forced study (not RunConfig fields).
FORCING_AXIS_UNITS = {"omega_ratio": "1", "forcing_amplitude": "P/d", "forcing_direction": "1"}
#: Unit of every run parameter: RunConfig's field metadata, plus the forcing axes.
PARAMETER_UNITS = {**{f.name: f.metadata["unit"] for f in dataclasses.fields(RunConfig)},
                   **FORCING_AXIS_UNITS}

# ---------------------------------------------------------------------- the run file

_STRESS = "code force/length"
_VELOCITY = "d gamma_dot"


def _e(name, dims, units, long_name, meaning="", **kw) -> Entry:
    dims = (dims,) if isinstance(dims, str) else tuple(dims)
    return Entry(name, dims, units, long_name, meaning or long_name, **kw)


def _attr(name, units, long_name, meaning="", **kw) -> Entry:
    return _e(name, (), units, long_name, meaning, **kw)


_RUN_COORDS = Section("Coordinates", (
    _e("time", "time", "code time", "time since the start of the record",
       "engine time minus record_start_time (the transient is not recorded)"),
    _e("strain", "time", "1", "nominal strain since the record start", "shear_rate * time"),
    _e("mode", "mode", "1", "n of the projection on sin(n pi z / H)", "1..n_modes"),
    _e("z", "z", "d", "bin centre above the bottom wall",
       "centre of a profile bin, from the bottom wall line"),
), "Dimensions without a coordinate: `grain` (free grains), `wall_grain`, `tone`.")

_SERIES_NOTE = (
    "Sample k (k = 0, 1, ...) is taken at engine step record_start + (k + 1) * "
    "steps_per_sample - 1; the wall stresses of a sample are the average over the "
    "steps_per_sample steps that end with it, every other series is the instantaneous "
    "value at that step.")
_RUN_SERIES = Section("Time series (sampled `samples_per_strain` times per unit strain)", (
    *(_e(f"u_hat_{c}", ("mode", "time"), f"{_VELOCITY} (code velocity)",
         f"projection of v_{c} on sin(n pi z/H), 2 sum m v sin / sum m",
         f"2 sum_j m_j v_{c},j sin(n pi z_j/H) / sum_j m_j over the free grains")
      for c in ("x", "z")),
    _e("pressure_bottom", "time", _STRESS,
       "normal force per unit length on the bottom wall, compressive > 0",
       "normal force per unit length the grains exert on the bottom wall"),
    _e("pressure_top", "time", _STRESS,
       "normal force per unit length on the top wall, compressive > 0",
       "normal force per unit length the grains exert on the top wall"),
    _e("shear_stress_bottom", "time", _STRESS,
       "tangential force per unit length on the bottom wall",
       "signed so that steady shear gives > 0"),
    _e("shear_stress_top", "time", _STRESS, "tangential force per unit length on the top wall",
       "signed so that steady shear gives > 0"),
    *(_e(f"bulk_stress_{ij}", "time", _STRESS, f"bulk stress {ij}, central half, tension > 0",
         "contact virial + kinetic stress in the central half of the gap"
         + (" (so bulk_stress_zz ~ -pressure)" if ij == "zz" else ""))
      for ij in ("xx", "zz", "xz")),
    _e("kinetic_energy", "time", "code energy", "kinetic energy of the free grains (trans + rot)",
       "translation + rotation, free grains"),
    _e("max_overlap", "time", "d", "largest contact overlap", "over the contacts"),
    _e("mean_overlap", "time", "d", "mean contact overlap", "over the contacts"),
    _e("n_contacts", "time", "1", "grain-grain plus grain-wall contacts",
       "number of contacts"),
    _e("phi_bulk_series", "time", "1", "area fraction of the central half of the gap",
       "exact disk-slab areas; its mean is the phi_bulk attribute"),
    _e("pressure", "time", _STRESS, "mean wall normal stress P(t)",
       "mean of pressure_bottom and pressure_top"),
    _e("shear_stress", "time", _STRESS, "mean wall shear stress tau(t)",
       "mean of shear_stress_bottom and shear_stress_top"),
), _SERIES_NOTE)

_RUN_PROFILES = Section("Profiles (time averages over the record, bins of `profile_bin_width`)", (
    _e("phi_profile", "z", "1", "area fraction of free grains", "per bin"),
    _e("u_x_profile", "z", _VELOCITY, "mean u_x (mass)", "mass-weighted mean u_x per bin"),
    _e("u_x_rms", "z", _VELOCITY, "rms of u_x about the bin mean",
       "velocity fluctuation along x"),
    _e("u_z_rms", "z", _VELOCITY, "rms of u_z about the bin mean",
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
    _e("forcing_amplitude", "tone", "code force", "force per grain f",
       "f of f_i = f sin(omega t) sin(pi z_i / H) on every free grain"),
    _e("forcing_angular_frequency", "tone", "rad / code time", "omega",
       "angular frequency of the tone"),
), _FORCING_NOTE)

_RUN_SNAPSHOT = Section("Snapshot (the final state; figure 1a draws it)", (
    _e("grain_x", "grain", "d", "final x", "free grain centre"),
    _e("grain_z", "grain", "d", "final z", "free grain centre"),
    _e("grain_diameter", "grain", "d", "grain diameter", "free grain diameter"),
    _e("wall_x", "wall_grain", "d", "final wall-grain x", "wall grain centre"),
    _e("wall_z", "wall_grain", "d", "wall-grain z", "wall grain centre"),
    _e("wall_diameter", "wall_grain", "d", "wall-grain diameter", "wall grain diameter"),
))

_RUN_MEASURED = Section("Measured scalars of the record", (
    _attr("pressure", _STRESS, "P: mean wall normal stress", "time average of pressure"),
    _attr("shear_stress", _STRESS, "tau: mean wall shear stress",
          "time average of shear_stress"),
    _attr("mu", "1", "mu = tau / P on the walls", "ratio of the two averages"),
    _attr("phi_bulk", "1", "measured bulk area fraction (central half of the gap)",
          "time average of phi_bulk_series"),
    _attr("phi_global", "1", "global area fraction", "free-grain area / (L H)"),
    _attr("shear_rate_bulk", "1/time (code)", "bulk shear rate (central half of the gap)",
          "least-squares slope of u_x_profile over the bins whose centres lie in "
          "[H/4, 3H/4]"),
    _attr("shear_rate_nominal", "1/time (code)", "nominal shear rate V/H",
          "the shear_rate parameter"),
    _attr("inertial_number", "1", "inertial number I (bulk shear rate)",
          "shear_rate_bulk / sqrt(P) (rho = d = 1)"),
    _attr("kappa_n", "1", "kappa_n = kn / P", "normal stiffness over the pressure"),
    _attr("kappa_t", "1", "kappa_t = kt / P", "tangential stiffness over the pressure"),
    _attr("number_density", "1/d^2", "number density of free grains in the bulk",
          "free-grain centres per area in the central half, time average"),
    _attr("forcing_in_P_per_d", "P/d", "force density of each tone",
          "JSON list, n f / (P/d) per tone"),
    _attr("time_step", "code time", "integration time step", "the resolved dt"),
    _attr("contact_duration", "code time", "contact duration t_c of the lightest pair",
          "of two grains of diameter_min"),
    _attr("cell_length", "d", "cell length L",
          "final L (fed back on the bulk phi during the transient, or the configured one); "
          "replaces the cell_length parameter"),
    _attr("record_start_time", "code time", "engine time at the start of the record",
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
    _attr("wall_grain_spacing", "d", "distance between neighbouring wall grains",
          "L / wall_grains_per_wall"),
    _attr("wall_shift_bottom", "d", "x shift of the bottom wall at the end",
          "modulo L"),
    _attr("length_feedback", "", "history of the cell-length feedback",
          "JSON list of [strain, bulk phi of the window, L during the window, L estimate "
          "L phi / target] per correction of L"),
    _attr("pressure_drift", _STRESS, "second-half minus first-half mean of P",
          "the stationarity test of `stationary`"),
    _attr("pressure_drift_error", _STRESS, "combined block standard error of pressure_drift",
          "5 blocks per half"),
    _attr("shear_stress_drift", _STRESS, "second-half minus first-half mean of tau",
          "the stationarity test of `stationary`"),
    _attr("shear_stress_drift_error", _STRESS,
          "combined block standard error of shear_stress_drift", "5 blocks per half"),
    _attr("mean_overlap_record", "d", "time average of mean_overlap", "over the record"),
    _attr("n_free_grains", "1", "number of free grains", "as simulated"),
))

_PROVENANCE = (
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
        *_PROVENANCE,
        _attr(PHYSICS_ATTR, "1", "version of the engine's physics",
              "granwaves.versions.PHYSICS_VERSION: the workflow reuses only run files of the "
              "current one (docs/workflow.md)"))),
     ),
)
RUN_VARIABLES = RUN_FILE.variable_entries()
RUN_ATTRIBUTES = RUN_FILE.attribute_entries()
#: The run-file variables that are coordinates.
RUN_COORDS = tuple(e.name for e in _RUN_COORDS.entries)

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

# ---------------------------------------------------------------------- the datasets

_DATASET_ATTRS = (*_PROVENANCE,
                  _attr("history", "", "the command that wrote the file",
                        "granwaves workflow-reduce <kind>"),
                  _attr(REDUCTION_ATTR, "", "hash of the analysis and reduction code",
                        "granwaves.versions.reduction_code(): the workflow recomputes a "
                        "dataset whose hash is not the current one (docs/workflow.md)"),
                  _attr("source", "", "what made the file", "the project, its version and "
                        "commit (CF)"),
                  _attr("references", "", "where the project and its method are described",
                        "the project's repository and docs/results.md (CF)"))
_PAPER_CHI = "sqrt(P/rho) per (P/d)"
_CODE_CHI = "d per code time per force density (code)"
_PAPER_OMEGA = "sqrt(P/rho)/d"
_DATASET_PRESSURE = "rho d gamma_dot^2 (code)"
_PSD_PER_FREQUENCY = "(d gamma_dot)^2 / gamma_dot"


def _params(dim: str) -> tuple[Entry, ...]:
    """param_<key>: one coordinate per swept key (RunConfig field or forcing axis)."""
    return tuple(_e(f"param_{k}", dim, u, f"run parameter {k} (target, as configured)",
                    "the value of a swept key, one coordinate per key swept in the study "
                    "(units: RunConfig's, or P/d for forcing_amplitude)",
                    optional=True, family="param_<key>")
                 for k, u in PARAMETER_UNITS.items() if k != "omega_ratio")


#: The long name of the datasets' `swept_values` coordinate (granwaves.datasets.cf).
SWEPT_VALUES_LONG_NAME = ("the run's swept values (its point), JSON {key: value}; its run "
                          "path names the same")


def _run_coords(study: str, dim: str) -> tuple[Entry, ...]:
    return (_e("run", dim, "1", f"run path (key~value under results/runs/{study})",
               "the run's folder under results/runs/" + study),
            _e("group", dim, "1", "sweep groups holding the run", "comma-separated"),
            _e("swept_values", dim, "1", SWEPT_VALUES_LONG_NAME,
               "the swept values that name the run, from the workflow's plan (datasets "
               "read them, never the path)"),
            *_params(dim))


def _from_run(name: str, dim: str) -> Entry:
    e = RUN_ATTRIBUTES[name]
    return _e(name, dim, e.units, e.long_name, e.meaning)


_OMEGA_STAR_STDERR = ("standard error of omega* / gamma_dot (the estimator's: "
                      f"{JACKKNIFE} for autocorrelation, block spread for the peak fits)")

#: Quantities of spontaneous.nc pooled over the replicas of a condition (dim `condition`):
#: (name of the per-run variable, units, long name). Pooled as docs/analysis.md says.
POOLED_QUANTITIES = (
    ("omega0_over_shear_rate", "1", "omega_0 / gamma_dot (damped-oscillator fit, bulk rate)"),
    ("quality_oscillator", "1", "Q of the damped-oscillator fit"),
    ("fwhm_over_shear_rate", "1", "FWHM / gamma_dot of the damped-oscillator fit "
     "(omega_0 / Q)"),
    ("omega_acf_over_shear_rate", "1", "the paper's omega*: first maximum of the "
     "autocorrelation / gamma_dot (bulk)"),
    ("omega_star", "1", "the study's omega* / gamma_dot (bulk), replicas of the chosen "
     "estimator only"),
    ("pressure", _DATASET_PRESSURE, "P: mean normal stress on the walls"),
    ("reduced_pressure", "1", "P / (rho d^2 gamma_dot^2), bulk shear rate"),
    ("mu", "1", "mu = tau / P on the walls"),
    ("phi_bulk", "1", "measured bulk area fraction"),
    ("shear_rate_bulk", "1/time (code)", "bulk shear rate"),
)
#: What each pooled quantity carries beside its value: suffix -> (units: "same" or "1",
#: long-name template with {q} the quantity's long name, meaning).
POOLED_FIELDS = {
    "": ("same", "{q}, pooled over the condition's replicas",
         "random-effects mean where the replicas scatter beyond their errors, else the "
         "inverse-variance mean; the replica mean where a run has no error of its own"),
    "_stderr": ("same", "standard error of the pooled {q}",
                "holds the scatter between replicas (analysis.pooling)"),
    "_between_sd": ("same", "between-replica standard deviation of {q}",
                    "tau of the random-effects model (0 where none is detected)"),
    "_birge_ratio": ("1", "Birge ratio of {q} over the replicas",
                     "sqrt(chi^2/(R-1)) of the replicas about their weighted mean"),
    "_dof": ("1", "degrees of freedom of the pooled {q}'s interval",
             "Student-t quantile of its 95 % interval (inf: normal)"),
    "_method": ("1", "pooling method of {q}", "analysis.pooling's method text"),
}


def _pooled_entries() -> tuple[Entry, ...]:
    out = []
    for name, units, long in POOLED_QUANTITIES:
        for suffix, (u, template, meaning) in POOLED_FIELDS.items():
            out.append(_e(f"pooled_{name}{suffix}", "condition", units if u == "same" else u,
                          template.format(q=long), meaning, family=f"pooled_<q>{suffix}"))
    return tuple(out)


_SPONTANEOUS = FileSpec(
    "spontaneous.nc",
    "One entry per spontaneous run (dim `run`), from the runs' analysis files, and per "
    "condition (dim `condition`: the runs that differ only by their seed) the replicas "
    "pooled.",
    (Section("Coordinates", (
        *_run_coords("spontaneous", "run"),
        _e("strain_lag", "strain_lag", "1", "gamma_dot tau (nominal shear rate)",
           "common lag axis of the autocorrelations"),
        _e("frequency", "frequency", "1", "omega / gamma_dot (nominal)",
           "common frequency axis of the spectra"),
        _e("run_condition", "run", "1", "condition of the run (its swept values without "
           "the seed and the record keys)",
           "points.condition_path: the `condition` its replicas are pooled in"),
        _e("condition", "condition", "1", "condition: swept values without the seed and "
           "the record keys", "points.condition_path of its replicas' points"),
        _e("condition_group", "condition", "1", "sweep groups holding the condition's runs",
           "comma-separated"),
        _e("condition_swept_values", "condition", "1", "the condition's swept values, JSON "
           "{key: value}", "its replicas' point without the seed and the record keys"),
    )),
     Section("Per run", (
         *(e for q in SPONTANEOUS_ESTIMATES for e in (
             _e(q, "run", SPECTRUM_ESTIMATE_BY_NAME[q].units,
                SPECTRUM_ESTIMATE_BY_NAME[q].long_name, "code units"),
             _e(f"{q}_stderr", "run", SPECTRUM_ESTIMATE_BY_NAME[q].units,
                SPECTRUM_ESTIMATE_BY_NAME[q].stderr_long_name, "code units"))),
         _e("omega_star", "run", "1", "spontaneous angular frequency omega* / gamma_dot (bulk)",
            "the chosen estimator's omega* (or its stand-in's, see omega_star_estimator) over "
            "the bulk shear rate",
            extra_attrs={"estimator": "the estimator chosen for the study"}),
         _e("omega_star_stderr", "run", "1", _OMEGA_STAR_STDERR, "over the bulk shear rate"),
         _e("omega_star_estimator", "run", "1",
            "estimator of the run's omega* (<chosen> unless it is undefined for the run)",
            "the chosen estimator, or where it is undefined for the run its stand-in "
            "(docs/workflow.md)"),
         _e("omega0_over_shear_rate", "run", "1",
            "omega_0 / gamma_dot (damped-oscillator fit, bulk rate)",
            "omega0_oscillator over the bulk shear rate: the frequency compared"),
         _e("omega0_over_shear_rate_stderr", "run", "1",
            "standard error of omega_0 / gamma_dot", "block spread"),
         _e("fwhm_over_shear_rate", "run", "1", "FWHM / gamma_dot of the damped-oscillator "
            "fit (omega_0 / Q)", "fwhm_oscillator over the bulk shear rate"),
         _e("fwhm_over_shear_rate_stderr", "run", "1", "standard error of FWHM / gamma_dot",
            "block spread"),
         _e("fwhm_over_omega0", "run", "1", "FWHM / omega_0 of the damped-oscillator fit (1/Q)",
            "centre and width from the same fit"),
         _e("omega_acf_over_shear_rate", "run", "1", "the paper's omega*: first maximum of "
            "the autocorrelation / gamma_dot (bulk)", "omega_star_autocorrelation over the "
            "bulk shear rate; NaN where the lobe is not significant"),
         _e("omega_acf_over_shear_rate_stderr", "run", "1", "standard error of the ACF's "
            f"omega* / gamma_dot ({JACKKNIFE})", "NaN where undefined"),
         _e("phi_bulk_stderr", "run", "1", "standard error of the record's bulk phi (blocks)",
            "analysis.stationarity"),
         _e("stationarity_passed", "run", "1", "1 if the record's halves agree in P and "
            "phi_bulk (and the engine's P and tau test passed)",
            "runs with 0 are left out of the pooled values and the fits"),
         _e("stationarity_failures", "run", "1", "series whose halves disagree",
            "pressure, phi_bulk, or the engine's P/tau test (engine), or none"),
         _e("pressure", "run", _DATASET_PRESSURE, "P: mean normal stress on the walls",
            "time average of the run's pressure"),
         _e("pressure_stderr", "run", _DATASET_PRESSURE, "standard error of P (blocks)",
            "block spread"),
         _e("reduced_pressure", "run", "1", "P / (rho d^2 gamma_dot^2), bulk shear rate",
            "the paper's f(phi)"),
         _e("reduced_pressure_stderr", "run", "1", "standard error of P / (rho d^2 gamma_dot^2)",
            "block spread"),
         _e("mu", "run", "1", "mu = tau / P on the walls", "ratio of the record means"),
         _e("mu_stderr", "run", "1", "standard error of mu", "block spread"),
         *(_from_run(n, "run") for n in RUN_ATTRS),
         *(_e(k, "run", PARAMETER_UNITS[k], long, "the run's parameter")
           for k, long in CONFIG_KEYS.items()),
     )),
     Section("Stacked curves", (
         _e("autocorrelation", ("run", "strain_lag"), "1",
            "normalised autocorrelation C of u_hat_z", "C(gamma_dot tau), mode 1"),
         _e("psd", ("run", "frequency"), _PSD_PER_FREQUENCY,
            "Welch PSD D(omega) of u_hat_z, per unit omega/gamma_dot",
            "one-sided, integral over omega/gamma_dot = variance"),
         _e("psd_gaussian_fit", ("run", "frequency"), _PSD_PER_FREQUENCY,
            "Gaussian fit of the PSD peak, per unit omega/gamma_dot",
            "the line of omega_peak_gaussian and fwhm_gaussian"),
     )),
     Section("Per condition (replicas pooled)", (
         _e("n_replicas", "condition", "1", "runs of the condition", "its replicas"),
         _e("n_pooled", "condition", "1", "replicas pooled (stationary records)",
            "n_replicas less the non-stationary runs"),
         _e("condition_stationary", "condition", "1", "1 if at least one replica is "
            "stationary", "conditions with 0 (pooled over all replicas) are left out of "
            "the fits"),
         _e("condition_runs", "condition", "1", "runs pooled", "comma-separated paths"),
         *_pooled_entries(),
         _e("acf_over_omega0_expected", "condition", "1", "ACF omega* / omega_0 expected "
            "for a damped oscillator of the pooled Q", "analysis.estimator_bias."
            "acf_max_over_omega0 (infinite record); NaN for Q <= 1/2"),
         _e("acf_over_omega0_expected_stderr", "condition", "1", "its error from that of Q",
            "half the change over Q -/+ its standard error"),
         _e("acf_over_omega0_measured", "condition", "1", "pooled ACF omega* / pooled "
            "omega_0", "to be read against acf_over_omega0_expected"),
         _e("acf_over_omega0_measured_stderr", "condition", "1", "its standard error",
            "both pooled errors in quadrature"),
     ))),
    (Section("Attributes", (*_DATASET_ATTRS,
                            _attr("omega_star_estimator", "", "the estimator chosen for the "
                                  "study", f"one of {list(ESTIMATOR_NAMES)}"),
                            _attr("non_stationary_runs", "", "runs whose record failed the "
                                  "stationarity check", "path (what failed), or none"))),),
)


def _forced_component(c: str) -> tuple[Entry, ...]:
    return (
        _e(f"response_{c}", "point", _PAPER_CHI, f"|u_hat_{c}| / F (paper units)",
           f"|chi_{c}| sqrt(rho P) / d"),
        _e(f"response_{c}_stderr", "point", _PAPER_CHI,
           f"standard error of |u_hat_{c}| / F (blocks)", "block spread of the lock-in"),
        _e(f"chi_amplitude_{c}", "point", _CODE_CHI, f"|u_hat_{c}| / F (code units)",
           "amplitude of the response per unit force density"),
        _e(f"chi_amplitude_{c}_stderr", "point", _CODE_CHI, f"standard error of |u_hat_{c}| / F",
           "block spread of the lock-in"),
        _e(f"phase_{c}", "point", "rad",
           f"phase alpha of u_hat_{c} = |chi| F sin(omega t + alpha)",
           "t = time + record_start_time"),
        _e(f"phase_{c}_stderr", "point", "rad", f"standard error of alpha_{c}",
           "block spread of the lock-in"),
    )


_FORCED = FileSpec(
    "forced.nc",
    "One entry per (run, tone) (dim `point`), and the linearity tests (dim `linearity_test`).",
    (Section("Coordinates", (
        *_run_coords("forced", "point"),
        _e("linearity_run", "linearity_test", "1", "run path without its amplitude",
           "the runs compared by one test"),
        _e("linearity_omega_ratio", "linearity_test", "1", "omega / omega*",
           "the tone compared by one test"),
    )),
     Section("Per point", (
         _e("omega_code", "point", _OMEGA_UNITS, "forcing angular frequency", "code units"),
         _e("omega_over_shear_rate", "point", "1", "omega / gamma_dot (bulk)",
            "over the run's bulk shear rate"),
         _e("omega_paper", "point", _PAPER_OMEGA, "omega d sqrt(rho/P)", "paper units"),
         _e("omega_ratio", "point", "1", "omega / omega* of the spontaneous reference run "
            "(target)", "as configured"),
         _e("forcing_in_P_per_d", "point", "P/d", "force density F = n f of the tone",
            "in units of the run's P/d"),
         _e("pressure", "point", _DATASET_PRESSURE, "P of the run", "time average"),
         _e("lockin_blocks", "point", "1",
            "blocks of the lock-in (its errors have lockin_blocks - 1 dof)",
            "the analysis' n_blocks"),
         *_forced_component("x"), *_forced_component("z"),
         *(_from_run(n, "point") for n in ("phi_bulk", "kappa_n", "inertial_number",
                                           "shear_rate_bulk")),
     )),
     Section("Linearity tests (a tone measured at several forcing amplitudes)", (
         _e("linearity_p_value", "linearity_test", "1",
            "p-value: chi_z the same at every forcing amplitude", "chi-square test"),
         _e("linearity_chi2", "linearity_test", "1",
            "chi-square of chi_z about its weighted mean", "complex chi = A / F"),
         _e("linearity_dof", "linearity_test", "1", "degrees of freedom", "of the test"),
         _e("linearity_max_deviation", "linearity_test", "1",
            "largest deviation from the mean [standard errors]", "over the amplitudes"),
     ))),
    (Section("Attributes", _DATASET_ATTRS),),
)


def _fit(name: str, *, prefixed: str = "", message: bool = True) -> tuple[Entry, ...]:
    full = prefixed + name
    extra = {"fit_message": "the fit's verdict (identified or why not)"} if message else {}
    return (_e(full, (), "1", f"fitted {name}", "NaN where the fit cannot identify it",
               extra_attrs=extra),
            _e(f"{full}_stderr", (), "1", f"standard error of {name}", "from the fit"))


_RHEOLOGY_FITS = ("pressure_fit", "friction_fit", "omega_fit", "omega_fit_without_lowest_phi")


def _goodness(fit: str) -> tuple[Entry, ...]:
    return (_e(f"{fit}_chi2_per_dof", (), "1", f"chi^2 per degree of freedom of the {fit}",
               "against the pooled errors; NaN where not fitted", family="<fit>_chi2_per_dof"),
            _e(f"{fit}_dof", (), "1", f"degrees of freedom of the {fit}",
               "points - parameters", family="<fit>_dof"),
            _e(f"{fit}_error_scale", (), "1", f"factor applied to the {fit}'s errors "
               "(sqrt(chi^2/dof) where > 1)", "1 where chi^2/dof <= 1",
               family="<fit>_error_scale"))


_RHEOLOGY = FileSpec(
    "rheology.nc",
    "Fits over the pooled conditions of one sweep group: f(phi) = b^2 / (phi_c - phi)^2, "
    "mu(phi) and omega*(phi_c - phi) (omega* the study's estimator), with chi^2/dof and "
    "errors inflated by sqrt(chi^2/dof) where it exceeds 1.",
    (Section("Coordinates", (
        _e("fitted_condition", "fitted_condition", "1", "spontaneous condition",
           "the conditions fitted (stationary replicas pooled)"),
        _e("phi_grid", "phi_grid", "1", "phi", "present when phi_c and b are identified",
           optional=True),
    )),
     Section("Fits", (
         *_fit("phi_c"), *_fit("b"), *_fit("mu_c"), *_fit("delta_mu"), *_fit("a"),
         *_fit("prefactor", prefixed="omega_star_"), *_fit("exponent", prefixed="omega_star_"),
         *_fit("prefactor", prefixed="omega_star_without_lowest_phi_"),
         *_fit("exponent", prefixed="omega_star_without_lowest_phi_"),
         *(e for fit in _RHEOLOGY_FITS for e in _goodness(fit)),
         _e("fwhm_over_omega0_mean", (), "1", "mean FWHM / omega_0 (damped-oscillator fit) "
            "over the fitted conditions", "the paper's coherence measure, centre and width "
            "from one fit"),
         _e("fwhm_over_omega0_stderr", (), "1", "standard error of that mean (spread over "
            "the conditions)", "spread over the conditions"),
         _e("phi_fitted", "fitted_condition", "1", "pooled bulk phi of the fitted conditions",
            "pooled_phi_bulk"),
         _e("f_fit", "phi_grid", "1", "fitted f(phi) = b^2 / (phi_c - phi)^2",
            "present when phi_c and b are identified", optional=True),
     ))),
    (Section("Attributes", (
        *_DATASET_ATTRS,
        _attr("fitted_group", "", "the sweep group fitted", "rheology.group"),
        _attr("pressure_fit", "", "message of the f(phi) fit", "identified or why not"),
        _attr("friction_fit", "", "message of the mu(phi) fit", "identified or why not"),
        _attr("omega_fit", "", "message of the omega* fit", "identified or why not"),
        _attr("omega_fit_without_lowest_phi", "", "message of the omega* fit without its "
              "lowest phi", "identified or why not"),
        _attr("omega_fit_estimator", "", "estimator of the omega* fit",
              "the study's; conditions with no replica by it are left out"),
        _attr("omega_fit_lowest_phi", "", "condition of the lowest phi of the omega* fit",
              "the point the second fit leaves out"),
        _attr("omega_fit_left_out", "", "conditions left out of the omega* fit",
              "condition (why), or none"),
        _attr("non_stationary_left_out", "", "conditions of the group with no stationary "
              "replica, left out of every fit", "condition paths, or none"),
    )),),
)

#: long_name of each g-fit variable of continuum.nc (the contract and the dataset use these).
G_FIT_LONG_NAMES = {"g_fitted": "bulk viscosity g fitted to the forced response (dissipative part, "
                       "profile likelihood)",
          "g_one_sigma_low": "lower end of g's 68.27 % profile-likelihood interval",
          "g_one_sigma_high": "upper end of g's 68.27 % profile-likelihood interval",
          "g_95_low": "lower end of g's 95 % profile-likelihood interval",
          "g_95_high": "upper end of g's 95 % profile-likelihood interval",
          "g_fit_chi2_per_dof": "chi^2 per degree of freedom of the g fit",
          "g_frequency_scale": "frequency scale s of the g fit (model read at omega / s)",
          "g_reactive_scale": "reactive scale B of the g fit"}
_RUN_MODEL = {"model_omega_standing_wave": "model pi c / H / gamma_dot at the run's state",
              "model_omega_phase_zero": "model phase-zero frequency / gamma_dot at the run's "
                                        "state",
              "model_omega0": "model omega_0 / gamma_dot (damped-oscillator fit of the model "
                              "spectrum) at the run's state",
              "model_quality": "model Q (damped-oscillator fit of the model spectrum) at the "
                               "run's state"}


def _run_model_entries() -> tuple[Entry, ...]:
    out = []
    for name, long in _RUN_MODEL.items():
        out += [_e(name, "run", "1", long, "continuum.per_run.predict_run at the run's "
                   "phi_bulk and bulk shear rate, g = model_g", family="model_<q>"),
                _e(f"{name}_stderr", "run", "1", f"its error from the run's phi_bulk error: "
                   f"{name}", "central difference over phi -/+ its error",
                   family="model_<q>_stderr"),
                _e(f"{name}_pooled", "condition", "1", f"{long}, pooled over the condition's "
                   "replicas", "as the DEM values (datasets.conditions)",
                   family="model_<q>_pooled"),
                _e(f"{name}_pooled_stderr", "condition", "1", f"standard error of the pooled "
                   f"{name}", "holds the scatter of the replicas' states",
                   family="model_<q>_pooled_stderr")]
    return tuple(out)


_CONTINUUM = FileSpec(
    "continuum.nc",
    "The continuum model at the fitted rheology: resonance curves per forced phi and g, g "
    "fitted to the forced response, the model at each spontaneous run's own state (dim "
    "`run`) pooled per condition (dim `condition`), and the no-free-parameter frequencies of "
    "Fig. 2a.",
    (Section("Coordinates", (
        _e("phi", "phi", "1", "target phi of the forced runs", "one model phi per target"),
        _e("phi_bulk", "phi", "1", "mean measured bulk phi of the fitted condition (the "
           "model's)", "the phi the model curves and the g fit use"),
        _e("g_condition", "phi", "1", "forced condition of the g fit",
           "the reference series at the phi: fewest swept keys beyond phi, then most points "
           "(all its replicas)"),
        _e("g_reference_condition", "phi", "1", "its spontaneous reference condition",
           "its swept values without the forcing keys and the seed"),
        _e("g", "g", "1", "bulk viscosity g of the curve", "continuum.g_values, then 'fitted'"),
        _e("omega_index", "omega_index", "1", "index along the model frequency axis",
           "see omega_paper"),
        _e("component", "component", "1", "velocity component", "x, z"),
        _e("phi_grid", "phi_grid", "1", "phi", "phi axis of the Fig. 2a prediction"),
        _e("phi_c_minus_phi", "phi_grid", "1", "phi_c - phi (fitted phi_c)",
           "abscissa of Fig. 2a"),
        _e("run", "run", "1", "run path (key~value under results/runs/spontaneous)",
           "the spontaneous runs, as spontaneous.nc"),
        _e("condition", "condition", "1", "condition: swept values without the seed and "
           "the record keys", "as spontaneous.nc"),
    )),
     Section("Model", (
         _e("amplitude", ("phi", "g", "omega_index", "component"), _PAPER_CHI,
            "model |u_hat| / F, projection on sin(pi z/H)", "paper units"),
         _e("phase", ("phi", "g", "omega_index", "component"), "rad",
            "model phase alpha (u = |chi| F sin(omega t + alpha))", "of the model response"),
         _e("omega_paper", ("phi", "omega_index"), _PAPER_OMEGA,
            "omega d sqrt(rho/P) of the model curves", "paper units"),
         *(_e(k, "phi", "1", v, "continuum.g_fit.fit_g_at_state; NaN where it could not be "
              "fitted", family="g_<field>") for k, v in G_FIT_LONG_NAMES.items()),
         _e("g_fit_message", "phi", "1", "the g fit's flags", "goodness of fit, bounds "
            "reached, or why no fit"),
         _e("omega_1", "phi_grid", "1", "pi c / H / gamma_dot, c = gamma_dot d sqrt(f'): "
            "undamped fundamental standing wave, no free parameter", "Fig. 2a dashed line"),
         _e("omega_resonance", "phi_grid", "1", "omega / gamma_dot where the forced model's "
            "u_hat_z is in phase with the force (independent of g: no free parameter)",
            "Fig. 2a line"),
         _e("omega_resonance_forced", "phi", "1", "model phase-zero resonance / gamma_dot at "
            "the fitted condition's phi", "at phi_bulk"),
         *_run_model_entries(),
     ))),
    (Section("Attributes", (
        *_DATASET_ATTRS,
        _attr("gap_height", "d", "H of the runs", "the model's gap"),
        _attr("model_g", "1", "g of the per-run predictions", "the first of "
              "continuum.g_values"),
        *(_attr(f"rheology_{k}", "1", f"fitted {k} the model uses", "from rheology.nc")
          for k in ("phi_c", "a", "b", "mu_c", "delta_mu")),
    )),),
)

_SIGNALS = FileSpec(
    "signals.nc",
    "What Fig. 1 and the Fig. 2 insets draw: the reference run's snapshot and u_hat_z trace, "
    "the Fig. 1c autocorrelations (dim `c_run`) and every run's spectrum.",
    (Section("Coordinates", (
        _e("trace_strain", "trace_strain", "1", "gamma_dot t (nominal)", "of the trace"),
        _e("strain_lag", "strain_lag", "1", "gamma_dot tau (nominal shear rate)",
           "as spontaneous.nc"),
        _e("frequency", "frequency", "1", "omega / gamma_dot (nominal)", "as spontaneous.nc"),
        *_run_coords("spontaneous", "run"),
        _e("c_run", "c_run", "1", "run path", "the runs of the Fig. 1c group and the reference"),
        *(_e(f"c_{k}", "c_run", e.units, e.long_name, "the spontaneous.nc variable that "
             "labels a Fig. 1c curve", family="c_<key>")
          for k in SIGNAL_LABEL_KEYS
          for e in [_SPONTANEOUS.variable_entries()[k]]),
    )),
     Section("Signals", (
         _e("grain_x", "grain", "d", "free grain centre x", "reference run, final state"),
         _e("grain_z", "grain", "d", "free grain centre z", "reference run, final state"),
         _e("grain_diameter", "grain", "d", "free grain diameter", "reference run"),
         _e("wall_x", "wall_grain", "d", "wall grain centre x", "reference run, final state"),
         _e("wall_z", "wall_grain", "d", "wall grain centre z", "reference run"),
         _e("wall_diameter", "wall_grain", "d", "wall grain diameter", "reference run"),
         _e("u_hat_z", "trace_strain", "sqrt(P/rho)",
            "u_hat_z(t): projection of u_z on sin(pi z/H)", "mode 1, first strains"),
         _e("autocorrelation", ("c_run", "strain_lag"), "1",
            "normalised autocorrelation C of u_hat_z", "Fig. 1c"),
         _e("psd", ("run", "frequency"), _PSD_PER_FREQUENCY, "PSD D(omega) of u_hat_z",
            "Fig. 2 insets"),
         _e("psd_gaussian_fit", ("run", "frequency"), _PSD_PER_FREQUENCY, "Gaussian fit of D",
            "Fig. 2 insets"),
     ))),
    (Section("Attributes", (
        *_DATASET_ATTRS,
        _attr("reference_run", "", "path of the reference run", "figures.reference"),
        *(_from_run(n, ()) for n in ("cell_length", "pressure", "shear_rate_nominal",
                                     "phi_bulk", "inertial_number")),
        _attr("gap_height", "d", "H of the reference run", "gap_height"),
    )),),
)

#: The per-mode variables of a spontaneous run's analysis file (analysis/modes.py).
MODE_ANALYSIS = FileSpec(
    "The analysis file: the spectrum of every mode (spontaneous runs)",
    "`granwaves analyse` adds these to a spontaneous run's analysis file (beside the mode-1 "
    "spectrum and the attributes of docs/analysis.md): for each mode n and component of "
    "u_hat, the damped-oscillator fit of its Welch PSD, and the polarisation of the mode "
    "from the cross-spectrum of u_hat_x and u_hat_z over the half-power band of the u_hat_z "
    "peak. A mode the fit cannot measure is NaN with the reason in `mode_status`.",
    (Section("Coordinates", (
        _e("mode", "mode", "1", "n of the projection on sin(n pi z / H)", "1..n_modes"),
        _e("component", "component", "1", "velocity component of u_hat", "x, z"),
        _e("mode_omega", "mode_omega", _OMEGA_UNITS, "angular frequency of mode_psd",
           "uniform, 0 to the Nyquist frequency"),
    )),
     Section("Per mode and component", (
         _e("mode_omega0", ("mode", "component"), _OMEGA_UNITS,
            "omega_0 of the damped-oscillator fit of the PSD of u_hat (mode n)",
            "NaN where the mode is not measured (mode_status)"),
         _e("mode_omega0_stderr", ("mode", "component"), _OMEGA_UNITS,
            "standard error of mode_omega0 (block spread)", "block spread / sqrt(n_blocks)"),
         _e("mode_quality", ("mode", "component"), "1",
            "quality factor Q of the damped-oscillator fit (mode n)", "NaN as mode_omega0"),
         _e("mode_quality_stderr", ("mode", "component"), "1",
            "standard error of mode_quality (block spread)", "block spread / sqrt(n_blocks)"),
         _e("mode_status", ("mode", "component"), "1",
            "ok, or why the mode is not measured",
            "no fit / overdamped (Q < 1/2) / no peak (omega_0 outside the searched band) / "
            "drowned (line < 2 x its background, or omega_0 block error > 50 %)"),
         _e("mode_variance", ("mode", "component"), f"({_VELOCITY})^2", "variance of u_hat",
            "over the record"),
         _e("mode_psd", ("mode", "component", "mode_omega"), "(d/time)^2 per (rad/time)",
            "Welch PSD D(omega) of u_hat (mode n)", "one-sided, integral = variance"),
     )),
     Section("Per mode", (
         _e("mode_polarisation_amplitude", "mode", "1",
            "|S_zx / S_zz|: |u_x / u_z| of the part of u_x coherent with u_z",
            "cross-spectra summed over the half-power band of the u_hat_z peak"),
         _e("mode_polarisation_amplitude_stderr", "mode", "1",
            "standard error of mode_polarisation_amplitude (block spread)", "blocks"),
         _e("mode_polarisation_phase", "mode", "rad",
            "arg(S_zx / S_zz): phase of u_x relative to u_z (> 0: u_x leads)",
            "u = Re[A exp(i omega t)], as the continuum model's u_x / u_z"),
         _e("mode_polarisation_phase_stderr", "mode", "rad",
            "standard error of mode_polarisation_phase (block spread)", "blocks"),
         _e("mode_coherence", "mode", "1", "coherence |S_zx|^2 / (S_xx S_zz) in that band",
            "1: u_x a linear response to u_z; 0: unrelated"),
         _e("mode_coherence_stderr", "mode", "1",
            "standard error of mode_coherence (block spread)", "blocks"),
         _e("mode_polarisation_status", "mode", "1", "ok, or why there is no polarisation",
            "no u_hat_z peak, or no cross-spectrum"),
     ))),
    (Section("Attributes", (
        _attr("mode_n_blocks", "1", "blocks of the per-mode errors", "the analysis's"),
        _attr("mode_estimator", "", "estimator of mode_omega0 and mode_quality",
              OSCILLATOR_METHOD),
    )),),
)


def _dispersion_model(dim: str, what: str) -> tuple[Entry, ...]:
    """The continuum model's per-mode prediction along `dim` (run or condition)."""
    prefix = "" if dim == "run" else "condition_"
    g_dims = (dim, "mode", "g")
    return (
        _e(f"{prefix}model_omega0", g_dims, "1",
           "model omega_0 / gamma_dot: oscillator fit of |chi_z|^2, forcing sin(n pi z/H)",
           f"{what}; the DEM estimator on the model's forced spectrum between the walls"),
        _e(f"{prefix}model_quality", g_dims, "1", "model Q of that oscillator fit", what),
        _e(f"{prefix}model_omega0_free", g_dims, "1",
           "model |omega| / gamma_dot of the free mode at k_n (its oscillator omega_0)",
           f"{what}; sagittal dispersion relation at real k_n = n pi / H"),
        _e(f"{prefix}model_quality_free", g_dims, "1",
           "model |omega| / (2 Im omega) of the free mode at k_n (its oscillator Q)", what),
        _e(f"{prefix}model_omega_phase_zero", (dim, "mode"), "1",
           "model omega / gamma_dot where the forced u_hat_z is in phase with sin(n pi z/H)",
           f"{what}; independent of g"),
        _e(f"{prefix}model_omega_standing_wave", (dim, "mode"), "1",
           "n pi c / H / gamma_dot, c = gamma_dot d sqrt(f'): undamped", what),
        _e(f"{prefix}base_state_omega0", g_dims, "1",
           "model |omega| / gamma_dot (bulk) of the free mode on the run's measured base "
           "state (phi(z), shear rate(z), wall slip)",
           f"{what}; present when the run files are given", optional=True),
        _e(f"{prefix}base_state_quality", g_dims, "1",
           "model |omega| / (2 Im omega) of the free mode on the measured base state",
           f"{what}; present when the run files are given", optional=True),
    )


def _pooled(name: str, dims, units: str, long_name: str) -> tuple[Entry, ...]:
    return (_e(f"pooled_{name}", dims, units, f"{long_name}, pooled over replicas",
               "analysis.pooling.pool_replicas of the measured replicas"),
            _e(f"pooled_{name}_stderr", dims, units,
               f"standard error of pooled_{name} (replicas)",
               "within-run errors, widened by the scatter between replicas"))


_DISPERSION = FileSpec(
    "dispersion.nc",
    "The dispersion relation over modes sin(n pi z / H): per spontaneous run (dim `run`) and "
    "pooled per condition (its replicas, dim `condition`), each mode's omega_0 and Q (the "
    "damped-oscillator fit, frequencies over the bulk shear rate) and polarisation, beside "
    "the continuum model's prediction per mode at each run's own phi_bulk and shear rate, "
    "for each g, from the free mode and from the forced resonance between the walls.",
    (Section("Coordinates", (
        *_run_coords("spontaneous", "run"),
        _e("mode", "mode", "1", "n of the projection on sin(n pi z / H)", "1..n_modes"),
        _e("component", "component", "1", "velocity component of u_hat", "x, z"),
        _e("g", "g", "1", "bulk viscosity g of the model", "continuum.g_values, then "
           "'fitted' where a fitted g is given"),
        _e("g_value", "g", "1", "value of g", "the model's g"),
        _e("condition", "condition", "1", "condition: the run path without its replica key",
           "granwaves.points.condition_path"),
        _e("condition_group", "condition", "1", "sweep groups holding the condition",
           "comma-separated"),
        _e("condition_swept_values", "condition", "1",
           "the condition's swept values, JSON {key: value}", "the point without seed"),
    )),
     Section("Per run", (
         _from_run("phi_bulk", "run"), _from_run("shear_rate_bulk", "run"),
         _e("gap_height", "run", PARAMETER_UNITS["gap_height"], "H between the wall lines",
            "the run's parameter"),
         _e("wavenumber", ("run", "mode"), "1/d", "k_n = n pi / H", "of each mode"),
         _e("omega0", ("run", "mode", "component"), "1",
            "omega_0 / gamma_dot (bulk) of the damped-oscillator fit of u_hat's PSD",
            "NaN where the mode is not measured (status)"),
         _e("omega0_stderr", ("run", "mode", "component"), "1",
            "standard error of omega_0 / gamma_dot (blocks)", "block spread"),
         _e("quality", ("run", "mode", "component"), "1",
            "quality factor Q of the damped-oscillator fit", "NaN as omega0"),
         _e("quality_stderr", ("run", "mode", "component"), "1",
            "standard error of Q (blocks)", "block spread"),
         _e("status", ("run", "mode", "component"), "1", "ok, or why the mode is not measured",
            "the analysis file's mode_status"),
         _e("polarisation_amplitude", ("run", "mode"), "1",
            "|u_x / u_z| of the mode (coherent part, cross-spectrum at the peak)",
            "mode_polarisation_amplitude"),
         _e("polarisation_amplitude_stderr", ("run", "mode"), "1",
            "standard error of polarisation_amplitude (blocks)", "block spread"),
         _e("polarisation_phase", ("run", "mode"), "rad",
            "phase of u_x relative to u_z (> 0: u_x leads)", "mode_polarisation_phase"),
         _e("polarisation_phase_stderr", ("run", "mode"), "rad",
            "standard error of polarisation_phase (blocks)", "block spread"),
         _e("coherence", ("run", "mode"), "1", "coherence of u_x and u_z at the peak",
            "mode_coherence"),
         *_dispersion_model("run", "at the run's phi_bulk and bulk shear rate"),
         _e("model_polarisation_amplitude", ("run", "mode", "g"), "1",
            "model |u_x / u_z| of the free mode at k_n", "sagittal null vector"),
         _e("model_polarisation_phase", ("run", "mode", "g"), "rad",
            "model arg(u_x / u_z) of the free mode at k_n", "> 0: u_x leads"),
         _e("model_status", ("run", "g"), "1", "ok, or why the model has no prediction",
            "e.g. phi_bulk beyond the fitted phi_c"),
         _e("base_state_status", ("run", "g"), "1",
            "ok, or why the base-state model has no prediction",
            "present when the run files are given", optional=True),
         _e("fitted_g", "run", "1", "the fitted g the model uses for the run",
            "its condition's (fitted_g_mapping); present with a fitted g", optional=True),
         _e("stationarity_passed", "run", "1", "1 if the record's halves agree in P and "
            "phi_bulk (and the engine's P and tau test passed)",
            "runs with 0 are left out of the pooled values (granwaves.contract.replicas)"),
         _e("stationarity_failures", "run", "1", "series whose halves disagree",
            "pressure, phi_bulk, or the engine's P/tau test (engine), or none"),
     )),
     Section("Per condition (replicas pooled)", (
         _e("condition_phi_bulk", "condition", "1", "mean measured bulk phi of the replicas",
            "phi_bulk averaged over the pooled replicas"),
         _e("condition_gap_height", "condition", PARAMETER_UNITS["gap_height"],
            "H between the wall lines", "the condition's parameter"),
         _e("condition_n_replicas", "condition", "1", "replicas of the condition",
            "runs that differ only by their seed"),
         _e("condition_n_pooled", "condition", "1", "replicas pooled (stationary records)",
            "condition_n_replicas less the non-stationary runs"),
         _e("condition_stationary", "condition", "1", "1 if at least one replica is "
            "stationary", "0: every replica pooled (granwaves.contract.replicas)"),
         _e("condition_runs", "condition", "1", "runs pooled", "comma-separated paths"),
         _e("pooled_n_replicas", ("condition", "mode", "component"), "1",
            "replicas in which the mode is measured", "those pooled"),
         *_pooled("omega0", ("condition", "mode", "component"), "1",
                  "omega_0 / gamma_dot (bulk)"),
         *_pooled("quality", ("condition", "mode", "component"), "1", "quality factor Q"),
         *_pooled("polarisation_amplitude", ("condition", "mode"), "1", "|u_x / u_z|"),
         *_pooled("polarisation_phase", ("condition", "mode"), "rad",
                  "phase of u_x relative to u_z"),
         *_dispersion_model("condition", "mean over the pooled replicas of the per-run model"),
         _e("condition_fitted_g", "condition", "1", "the fitted g at the condition's phi_bulk",
            "fitted_g_mapping; NaN outside the fitted range; present with a fitted g",
            optional=True),
     ))),
    (Section("Attributes", (
        *_DATASET_ATTRS,
        _attr("scan_group", "", "the sweep group of the phi scan", "rheology.group"),
        _attr("fitted_g_source", "", "where the fitted g comes from",
              "a number or FILE:VARIABLE given to workflow-reduce, or none"),
        _attr("fitted_g_mapping", "", "how the fitted g is read at a condition's phi",
              "one g, or interpolation in phi_bulk within the fitted range; or none"),
        _attr("base_state_model", "", "the base-state model of base_state_*",
              "its solver and choices, or none without run files"),
        *(_attr(f"rheology_{k}", "1", f"fitted {k} the model uses", "from rheology.nc")
          for k in ("phi_c", "a", "b", "mu_c", "delta_mu")),
    )),),
)

DATASETS = {"spontaneous": _SPONTANEOUS, "forced": _FORCED, "rheology": _RHEOLOGY,
            "continuum": _CONTINUUM, "signals": _SIGNALS, "dispersion": _DISPERSION}


def _check_selections() -> None:
    """Every selection of names above names something the contract declares."""
    known = {"RUN_SCALARS": (RUN_SCALARS, RUN_ATTRIBUTES),
             "SIGNAL_LABEL_KEYS": (SIGNAL_LABEL_KEYS, _SPONTANEOUS.variable_entries()),
             "CONFIG_KEYS": (CONFIG_KEYS, PARAMETER_UNITS),
             "SPONTANEOUS_ESTIMATES": (SPONTANEOUS_ESTIMATES, SPECTRUM_ESTIMATE_BY_NAME),
             "ESTIMATORS": ([e.variable for e in ESTIMATORS], SPECTRUM_ESTIMATE_BY_NAME)}
    for what, (names, declared) in known.items():
        unknown = [n for n in names if n not in declared]
        if unknown:
            raise RuntimeError(f"runfile.{what}: {unknown} not declared by the contract")


_check_selections()

# ---------------------------------------------------------------------- use


def run_dataset(variables: Mapping[str, Any], attrs: Mapping[str, Any]):
    """The run file's xarray Dataset from {name: values} for every run-file variable
    (coordinates included) and the global attributes, with each variable's dims, units,
    long_name and fixed attributes from the contract. ContractError on a missing or an
    undeclared name."""
    import numpy as np
    import xarray as xr

    _same_names("run file variables", variables, RUN_VARIABLES)
    _same_names("run file attributes", attrs, RUN_ATTRIBUTES)

    def triple(name):
        e = RUN_VARIABLES[name]
        values = np.asarray(variables[name])
        extra = {k: (np.asarray(v, dtype=values.dtype) if isinstance(v, tuple) else v)
                 for k, v in e.fixed_attrs.items()}
        return e.dims, values, {"units": e.units, "long_name": e.long_name, **extra}

    return xr.Dataset(
        data_vars={n: triple(n) for n in RUN_VARIABLES if n not in RUN_COORDS},
        coords={n: triple(n) for n in RUN_COORDS}, attrs=dict(attrs))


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


def _same_names(what: str, given: Mapping, declared: Mapping) -> None:
    missing = [n for n in declared if n not in given]
    extra = [n for n in given if n not in declared]
    if missing or extra:
        raise ContractError(f"{what}: missing {missing}, not in the contract {extra}; allowed: "
                            "exactly the names of granwaves.runfile (docs/run-file.md)")


def check(ds, spec: FileSpec) -> list[str]:
    """Where the Dataset `ds` differs from `spec`: one message per missing, undeclared or
    mismatched name (dims, units, long_name, variable attributes); [] when it matches."""
    declared = spec.variable_entries()
    problems = []
    names = set(ds.variables)
    for name, e in declared.items():
        if name not in names:
            if not e.optional:
                problems.append(f"{name}: missing")
            continue
        v = ds[name]
        want_attrs = {"units", "long_name", *e.fixed_attrs, *e.extra_attrs}
        if tuple(v.dims) != e.dims:
            problems.append(f"{name}: dims {tuple(v.dims)}; contract {e.dims}")
        if v.attrs.get("units") != e.units:
            problems.append(f"{name}: units {v.attrs.get('units')!r}; contract {e.units!r}")
        long_name = v.attrs.get("long_name")
        if long_name != e.long_name and not _matches_template(long_name, e.long_name):
            problems.append(f"{name}: long_name {long_name!r}; contract {e.long_name!r}")
        if set(v.attrs) != want_attrs:
            problems.append(f"{name}: attributes {sorted(v.attrs)}; contract "
                            f"{sorted(want_attrs)}")
        for key, value in e.fixed_attrs.items():
            got = v.attrs.get(key)
            got = tuple(got.tolist()) if hasattr(got, "tolist") else got
            if got != value:
                problems.append(f"{name}.{key}: {got!r}; contract {value!r}")
    problems += [f"{n}: not in the contract" for n in sorted(names - set(declared))]
    attrs = spec.attribute_entries()
    problems += [f"attribute {n}: missing" for n in attrs if n not in ds.attrs]
    problems += [f"attribute {n}: not in the contract" for n in ds.attrs if n not in attrs]
    return problems


def _matches_template(text, template: str) -> bool:
    """A long_name with a <placeholder> (the estimator chosen) matches any text there."""
    if not isinstance(text, str) or "<" not in template:
        return False
    head, _, rest = template.partition("<")
    tail = rest.partition(">")[2]
    return text.startswith(head) and text.endswith(tail)


# ---------------------------------------------------------------------- docs/run-file.md


def _cell(text: str) -> str:
    return text.replace("|", "\\|") if text else "-"


def _table(section: Section, level: str, with_dims: bool) -> list[str]:
    head = ("| name | dims | units | long_name | meaning |" if with_dims
            else "| name | units | long_name | meaning |")
    lines = [f"{level} {section.title}", "", head, "|" + "---|" * (head.count("|") - 1)]
    seen = set()
    for e in section.entries:
        if e.family:
            if e.family in seen:
                continue
            seen.add(e.family)
            name = e.family
            units, long_name = _family_columns([m for m in section.entries
                                                if m.family == e.family])
        else:
            name, units, long_name = e.name, e.units, e.long_name
        meaning = "" if e.meaning == e.long_name else e.meaning
        extras = [f"`{k}` = {v}" for k, v in e.fixed_attrs.items()]
        extras += [f"`{k}`: {v}" for k, v in e.extra_attrs.items()]
        if extras:
            meaning = "; ".join(filter(None, [meaning, "attributes " + ", ".join(extras)]))
        row = [f"`{name}`"] + ([", ".join(e.dims) or "scalar"] if with_dims else [])
        row += [_cell(units), _cell(long_name), _cell(meaning)]
        lines.append("| " + " | ".join(row) + " |")
    if section.note:
        lines += ["", section.note]
    return lines + [""]


def _family_columns(members: list[Entry]) -> tuple[str, str]:
    """(units, long_name) of a family's row: the members' own where they share them (with
    the key as <key>), else a pointer to the key."""
    prefix = members[0].family.partition("<")[0]
    units = {m.units for m in members}
    long_names = {m.long_name.replace(m.name[len(prefix):], "<key>") for m in members}
    return (units.pop() if len(units) == 1 else "that of <key>",
            long_names.pop() if len(long_names) == 1 else "that of <key>")


def _file(spec: FileSpec, level: str) -> list[str]:
    lines = [f"{level} {spec.title}", "", spec.intro, ""]
    for section in spec.variables:
        lines += _table(section, level + "#", with_dims=True)
    for section in spec.attributes:
        lines += _table(section, level + "#", with_dims=False)
    return lines


def render_markdown() -> str:
    """docs/run-file.md: the run file, the omega* estimators and the datasets."""
    lines = ["# The run file and the datasets: the contract between the stages", "",
             "Generated from `src/granwaves/runfile.py` by `granwaves contract --markdown > "
             "docs/run-file.md`; a test fails when this page and the module differ. Edit the "
             "module, not this page.", ""]
    lines += _file(RUN_FILE, "##")
    lines += ["## The omega* estimators", "",
              "One record per estimator (`runfile.ESTIMATORS`): its name in the workflow "
              "config (`analysis.omega_star_estimator`), the CLI and `omega_star_estimator`; "
              "the analysis-file attribute and spontaneous.nc variable of its omega* "
              f"[{_OMEGA_UNITS}]; the `estimator` of its block Estimate. Default: "
              f"`{DEFAULT_ESTIMATOR}`.", "",
              "| name | variable | method | label | description |", "|---|---|---|---|---|"]
    lines += [f"| `{e.name}` | `{e.variable}` | `{e.method}` | {e.label} | {e.description} |"
              for e in ESTIMATORS]
    lines += ["", "The analysis file holds each spectrum estimate below as the attributes "
              "`<name>`, `<name>_stderr`, `_ci_low`, `_ci_high`, `_n_blocks`, `_estimator`, "
              "`_unit`, `_confidence` (95 % Student-t interval, n_blocks - 1 dof).", "",
              "| name | units | long_name | standard error |", "|---|---|---|---|"]
    lines += [f"| `{q.name}` | {q.units} | {q.long_name} | {q.stderr_long_name} |"
              for q in SPECTRUM_ESTIMATES]
    lines += [""] + _file(MODE_ANALYSIS, "##")
    lines += ["## The datasets (results/datasets/)", "",
              "Built by `granwaves workflow-reduce`; every variable and coordinate carries "
              "`units` and `long_name`.", ""]
    for spec in DATASETS.values():
        lines += _file(spec, "###")
    return "\n".join(lines).rstrip() + "\n"
