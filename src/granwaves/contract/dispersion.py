"""dispersion.nc's spec: the measured dispersion relation over modes beside the model's."""

from __future__ import annotations

from granwaves.contract import units as U
from granwaves.contract.analysis_file import COMPONENT
from granwaves.contract.common import (
    DATASET_ATTRS,
    MODE_REPLICA_COUNTS,
    STATIONARITY,
    from_run,
    mode_condition_coords,
    run_coords,
)
from granwaves.contract.records import Entry, FileSpec, Section
from granwaves.contract.records import attribute as _attr
from granwaves.contract.records import entry as _e
from granwaves.contract.run_file import MODE, PARAMETER_UNITS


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


DISPERSION = FileSpec(
    "dispersion.nc",
    "The dispersion relation over modes sin(n pi z / H): per spontaneous run (dim `run`) and "
    "pooled per condition (its replicas, dim `condition`), each mode's omega_0 and Q (the "
    "damped-oscillator fit, frequencies over the bulk shear rate) and polarisation, beside "
    "the continuum model's prediction per mode at each run's own phi_bulk and shear rate, "
    "for each g, from the free mode and from the forced resonance between the walls.",
    (Section("Coordinates", (
        *run_coords("spontaneous", "run"),
        MODE, COMPONENT,
        *mode_condition_coords("continuum.g_values, then 'fitted' where a fitted g is given"),
    )),
     Section("Per run", (
         from_run("phi_bulk", "run"), from_run("shear_rate_bulk", "run"),
         _e("gap_height", "run", PARAMETER_UNITS["gap_height"], "H between the wall lines",
            "the run's parameter"),
         _e("wavenumber", ("run", "mode"), U.WAVENUMBER, "k_n = n pi / H", "of each mode"),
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
         *STATIONARITY,
     )),
     Section("Per condition (replicas pooled)", (
         _e("condition_phi_bulk", "condition", "1", "mean measured bulk phi of the replicas",
            "phi_bulk averaged over the pooled replicas"),
         _e("condition_gap_height", "condition", PARAMETER_UNITS["gap_height"],
            "H between the wall lines", "the condition's parameter"),
         *MODE_REPLICA_COUNTS,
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
        *DATASET_ATTRS,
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
