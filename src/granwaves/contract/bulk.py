"""bulk.nc's spec: the modes of the Lees-Edwards cell (the bulk without walls) beside the
periodic model's."""

from __future__ import annotations

from granwaves.contract import common
from granwaves.contract import units as U
from granwaves.contract.analysis_file import COMPONENT
from granwaves.contract.records import Entry, FileSpec, Section
from granwaves.contract.records import attribute as _attr
from granwaves.contract.records import entry as _e
from granwaves.contract.run_file import MODE, PARAMETER_UNITS

_MC = ("mode", "component")


#: The periodic model's per-mode readings: {variable: (long name, meaning after `what`)}.
_MODEL_READINGS = {
    "model_omega0_free": ("model |omega| / gamma_dot of the free mode at k_n (its oscillator "
                          "omega_0)", "; continuum.periodic.periodic_modes, exact for "
                                      "homogeneous shear"),
    "model_quality_free": ("model |omega| / (2 Im omega) of the free mode at k_n", ""),
    "model_omega0": ("model omega_0 / gamma_dot: oscillator fit of |chi_z|^2, forcing "
                     "sin(k_n z) along z", "; the DEM estimator on the model's forced spectrum"),
    "model_quality": ("model Q of that oscillator fit", ""),
    "model_omega_sound": ("c k_n / gamma_dot: the long-wave limit",
                          "; c^2 = gamma_dot^2 (f' + 2 f / phi)"),
    "model_polarisation_amplitude": ("model |u_x / u_z| of the free mode at k_n",
                                     "; its eigenvector (u = Re[A exp(i omega t)], omega > 0)"),
    "model_polarisation_phase": ("model arg(u_x / u_z) of the free mode [rad]",
                                 "; > 0: u_x leads, as polarisation_phase"),
    "model_polarisation_band_amplitude": (
        "model |S_zx / S_zz| of the forced response, force along z",
        "; the analysis's estimator on chi: sum conj(chi_z) chi_x / sum |chi_z|^2 over the "
        "half-power band of the oscillator fit of |chi_z|^2"),
    "model_polarisation_band_phase": ("model arg(S_zx / S_zz) of that response [rad]", ""),
}
#: The model readings in rad (the others are dimensionless).
_RADIANS = ("model_polarisation_phase", "model_polarisation_band_phase")


def _model(dim: str, what: str) -> tuple[Entry, ...]:
    """The periodic model's per-mode prediction along `dim` (run or condition) and g."""
    prefix = "" if dim == "run" else "condition_"
    return tuple(_e(prefix + name, (dim, "mode", "g"), "rad" if name in _RADIANS else "1",
                    long_name, what + meaning)
                 for name, (long_name, meaning) in _MODEL_READINGS.items())


def _pooled(name: str, dims, units: str, long_name: str) -> tuple[Entry, ...]:
    dims = ("condition", *dims)
    return (_e(f"pooled_{name}", dims, units, f"{long_name}, pooled over replicas",
               "datasets.conditions.pool over the pooled replicas that measure it"),
            _e(f"pooled_{name}_stderr", dims, units,
               f"standard error of pooled_{name} (replicas)",
               "within-run errors, widened by the scatter between replicas"),
            _e(f"pooled_{name}_max_weight", dims, "1",
               f"largest replica's share of pooled_{name}", "1/R for equal records"),
            _e(f"pooled_{name}_dof", dims, "1", f"degrees of freedom of pooled_{name}'s error",
               "the interval's Student-t dof"))


def _measured(name: str, dims, units: str, long_name: str) -> tuple[Entry, ...]:
    dims = ("run", *dims)
    return (_e(name, dims, units, long_name, "NaN where the mode is not measured (its status)"),
            _e(f"{name}_stderr", dims, units, f"standard error of {name} (blocks)",
               "jackknife over the analysis's groups"))


#: The exponent fit of omega_0(k_1) on individual runs: {name: (units, long name)}.
EXPONENT_FIT = {
    "bulk_exponent": ("1", "exponent x of omega_0(k_1) / gamma_dot = A (phi_c - phi)^x"),
    "bulk_exponent_stderr": ("1", "standard error of bulk_exponent"),
    "bulk_prefactor": ("1", "prefactor A of that power law"),
    "bulk_prefactor_stderr": ("1", "standard error of bulk_prefactor"),
    "bulk_exponent_chi2_per_dof": ("1", "chi^2 / dof of the power-law fit"),
    "bulk_exponent_dof": ("1", "degrees of freedom of the power-law fit"),
    "bulk_exponent_error_scale": ("1", "factor the errors were inflated by (sqrt(chi^2/dof) "
                                       "where > 1)"),
}

BULK = FileSpec(
    "bulk.nc",
    "The modes of the Lees-Edwards cell, the bulk without walls: per spontaneous "
    "Lees-Edwards run (dim `run`) and pooled per condition (its replicas, dim `condition`), "
    "each mode's omega_0 and Q (the damped-oscillator fit of both quadratures, sin and "
    "cos(k_n z), k_n = 2 pi n / L_z; frequencies over the shear rate) for u_hat_x, u_hat_z "
    "and the density, and the polarisation u_x / u_z, with the steady phi, P and mu, beside "
    "the periodic continuum model at "
    "each run's own phi and shear rate (exact for homogeneous shear), and the power law of "
    "omega_0(k_1) fitted on the individual runs.",
    (Section("Coordinates", (
        *common.run_coords("spontaneous", "run"),
        MODE, COMPONENT,
        *common.mode_condition_coords("continuum.g_values"),
        _e("curve_wavenumber", "curve_wavenumber", U.WAVENUMBER, "k of the model curves",
           "geometric grid over the cells' k range"),
    )),
     Section("Per run", (
         common.from_run("phi_bulk", "run"), common.from_run("shear_rate_bulk", "run"),
         _e("gap_height", "run", PARAMETER_UNITS["gap_height"], "L_z: the period along z",
            "the run's gap_height"),
         _e("wavenumber", ("run", "mode"), U.WAVENUMBER, "k_n = 2 pi n / L_z", "of each mode"),
         _e("pressure", "run", U.STRESS, "steady P = -bulk stress zz over the whole cell",
            "record mean"),
         _e("pressure_stderr", "run", U.STRESS, "standard error of pressure (blocks)",
            "block spread"),
         _e("pressure_scaled", "run", "1", "P / (rho d^2 gamma_dot^2)",
            "the rheology's f(phi), with the run's shear rate"),
         _e("mu", "run", "1", "steady mu = tau / P", "ratio of the record means"),
         _e("mu_stderr", "run", "1", "standard error of mu (blocks)", "block spread"),
         *_measured("omega0", _MC, "1", "omega_0 / gamma_dot of the damped-oscillator fit of "
                    "both quadratures of u_hat's mode"),
         *_measured("quality", _MC, "1", "Q of the damped-oscillator fit"),
         _e("status", ("run", "mode", "component"), "1",
            "ok, or why the mode is not measured", "the analysis file's mode_status"),
         *_measured("density_omega0", ("mode",), "1",
                    "omega_0 / gamma_dot of the density contrast's position-line fit"),
         *_measured("density_quality", ("mode",), "1", "Q of the density's fit"),
         _e("density_status", ("run", "mode"), "1", "ok, or why the density mode is not "
            "measured", "the analysis file's density_status"),
         *_measured("polarisation_amplitude", ("mode",), "1", "|S_zx / S_zz|: |u_x / u_z| "
                    "of the part of u_x coherent with u_z, in the half-power band of the "
                    "u_hat_z peak (both quadratures)"),
         *_measured("polarisation_phase", ("mode",), "rad", "arg(S_zx / S_zz): phase of "
                    "u_x relative to u_z (> 0: u_x leads)"),
         _e("polarisation_status", ("run", "mode"), "1", "ok, or why there is no "
            "polarisation", "the analysis file's mode_polarisation_status"),
         *_model("run", "at the run's phi_bulk and shear rate"),
         _e("model_status", ("run", "g"), "1", "ok, or why the model has no prediction",
            "e.g. phi_bulk beyond the fitted phi_c, an overdamped mode"),
         *common.STATIONARITY,
     )),
     Section("Per condition (replicas pooled)", (
         _e("condition_phi_bulk", "condition", "1", "mean phi of the pooled replicas",
            "imposed: the global phi"),
         _e("condition_gap_height", "condition", PARAMETER_UNITS["gap_height"], "L_z",
            "the condition's parameter"),
         *common.MODE_REPLICA_COUNTS,
         *_pooled("omega0", _MC, "1", "omega_0 / gamma_dot"),
         *_pooled("quality", _MC, "1", "quality factor Q"),
         *_pooled("density_omega0", ("mode",), "1", "the density's omega_0 / gamma_dot"),
         *_pooled("density_quality", ("mode",), "1", "the density's Q"),
         *_pooled("polarisation_amplitude", ("mode",), "1", "|u_x / u_z|"),
         *_pooled("polarisation_phase", ("mode",), "rad", "arg(u_x / u_z)"),
         *_pooled("pressure_scaled", (), "1", "P / (rho d^2 gamma_dot^2)"),
         *_pooled("mu", (), "1", "mu"),
         *_model("condition", "mean over the pooled replicas of the per-run model"),
         _e("condition_curve_omega0", ("condition", "g", "curve_wavenumber"), "1",
            "model |omega| / gamma_dot of the free mode against k",
            "at the condition's phi; NaN where overdamped"),
         _e("condition_curve_quality", ("condition", "g", "curve_wavenumber"), "1",
            "model Q of the free mode against k", "NaN where overdamped"),
     )),
     Section("The power law of omega_0(k_1) (individual stationary runs)", tuple(
         _e(name, (), units, long_name, "log omega_0 weighted by its error, phi_c from "
            "rheology.nc with its error (analysis.rheology.fit_omega_exponent)")
         for name, (units, long_name) in EXPONENT_FIT.items()))),
    (Section("Attributes", (
        *common.DATASET_ATTRS,
        _attr("model", "", "the model of model_* and condition_curve_*",
              "continuum.periodic at the fitted rheology and each g"),
        _attr("bulk_exponent_message", "", "the power-law fit's message and runs",
              "which runs it took, or why there is no fit"),
        _attr("scan_group", "", "the sweep group of the phi scan (Fig. 5, the exponent)",
              "rheology.bulk_group; empty: every run"),
        *(_attr(f"rheology_{k}", "1", f"fitted {k} the model uses", "from rheology.nc")
          for k in ("phi_c", "a", "b", "mu_c", "delta_mu")),
    )),),
)
