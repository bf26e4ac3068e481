"""What every dataset's spec shares: the provenance and discovery attributes, the
coordinates that name its runs, and the run scalars it carries."""

from __future__ import annotations

from granwaves.contract.discovery import CONVENTIONS, DISCOVERY
from granwaves.contract.records import Entry
from granwaves.contract.records import attribute as _attr
from granwaves.contract.records import entry as _e
from granwaves.contract.run_file import PARAMETER_UNITS, PROVENANCE, RUN_ATTRIBUTES
from granwaves.versions import REDUCTION_ATTR

DATASET_ATTRS = (*(e for e in PROVENANCE if e.name != "Conventions"),
                 _attr("Conventions", "", CONVENTIONS, "netCDF conventions: CF and ACDD"),
                 _attr("history", "", "the command that wrote the file",
                       "granwaves workflow-reduce <kind>"),
                 _attr(REDUCTION_ATTR, "", "hash of the analysis and reduction code",
                       "granwaves.versions.reduction_code(): the workflow recomputes a "
                       "dataset whose hash is not the current one (docs/workflow.md)"),
                 _attr("source", "", "what made the file", "the project, its version and "
                       "commit (CF)"),
                 _attr("references", "", "where the project and its method are described",
                       "the project's repository and docs/results.md (CF)"),
                 *DISCOVERY)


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


def run_coords(study: str, dim: str) -> tuple[Entry, ...]:
    return (_e("run", dim, "1", f"run path (key~value under results/runs/{study})",
               "the run's folder under results/runs/" + study),
            _e("group", dim, "1", "sweep groups holding the run", "comma-separated"),
            _e("swept_values", dim, "1", SWEPT_VALUES_LONG_NAME,
               "the swept values that name the run, from the workflow's plan (datasets "
               "read them, never the path)"),
            *_params(dim))


def from_run(name: str, dim: str) -> Entry:
    e = RUN_ATTRIBUTES[name]
    return _e(name, dim, e.units, e.long_name, e.meaning)




#: Each run's verdict and each condition's pooled replicas (granwaves.contract.replicas), in
#: every dataset that pools replicas.
STATIONARITY = (
    _e("stationarity_passed", "run", "1", "1 if the record's halves agree in P and phi_bulk "
       "(and the engine's P and tau test passed)",
       "runs with 0 are left out of the pooled values and the fits "
       "(granwaves.contract.replicas)"),
    _e("stationarity_failures", "run", "1", "series whose halves disagree",
       "pressure, phi_bulk, or the engine's P/tau test (engine), or none"))
POOLED_RUNS = (
    _e("condition_stationary", "condition", "1", "1 if at least one replica is stationary",
       "0: every replica pooled, and the condition left out of the fits"),
    _e("condition_runs", "condition", "1", "runs pooled", "comma-separated paths"))


def mode_condition_coords(g_meaning: str) -> tuple[Entry, ...]:
    """The g axis and the conditions of the per-mode datasets (dispersion.nc, bulk.nc)."""
    return (_e("g", "g", "1", "bulk viscosity g of the model", g_meaning),
            _e("g_value", "g", "1", "value of g", "the model's g"),
            _e("condition", "condition", "1", "condition: the run path without its replica "
               "key", "granwaves.points.condition_path"),
            _e("condition_group", "condition", "1", "sweep groups holding the condition",
               "comma-separated"),
            _e("condition_swept_values", "condition", "1",
               "the condition's swept values, JSON {key: value}", "the point without seed"))


#: The replica counts of the per-mode datasets' conditions (dispersion.nc, bulk.nc).
MODE_REPLICA_COUNTS = (
    _e("condition_n_replicas", "condition", "1", "replicas of the condition",
       "runs that differ only by their seed"),
    _e("condition_n_pooled", "condition", "1", "replicas pooled (stationary records)",
       "condition_n_replicas less the non-stationary runs"),
    *POOLED_RUNS,
    _e("pooled_n_replicas", ("condition", "mode", "component"), "1",
       "replicas in which the mode is measured", "those pooled"))
