"""spontaneous.nc's spec: one entry per spontaneous run and the replicas of each condition
pooled."""

from __future__ import annotations

from granwaves.contract import units as U
from granwaves.contract.common import (
    DATASET_ATTRS,
    POOLED_RUNS,
    STATIONARITY,
    from_run,
    run_coords,
)
from granwaves.contract.estimators import (
    ESTIMATOR_NAMES,
    JACKKNIFE,
    SPECTRUM_ESTIMATE_BY_NAME,
    SPONTANEOUS_ESTIMATES,
)
from granwaves.contract.records import Entry, FileSpec, Section
from granwaves.contract.records import attribute as _attr
from granwaves.contract.records import entry as _e
from granwaves.contract.run_file import CONFIG_KEYS, PARAMETER_UNITS, RUN_ATTRS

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
    ("pressure", U.STRESS, "P: mean normal stress on the walls"),
    ("reduced_pressure", "1", "P / (rho d^2 gamma_dot^2), bulk shear rate"),
    ("mu", "1", "mu = tau / P on the walls"),
    ("phi_bulk", "1", "measured bulk area fraction"),
    ("shear_rate_bulk", U.RATE, "bulk shear rate"),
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
    "_max_weight": ("1", "largest replica weight in the pooled {q}",
                    "the largest replica's share of the value (1/R for equal records)"),
    "_method": ("1", "pooling method of {q}", "analysis.pooling's method text"),
}


def _pooled_entries() -> tuple[Entry, ...]:
    out = []
    for name, units, long in POOLED_QUANTITIES:
        for suffix, (u, template, meaning) in POOLED_FIELDS.items():
            out.append(_e(f"pooled_{name}{suffix}", "condition", units if u == "same" else u,
                          template.format(q=long), meaning, family=f"pooled_<q>{suffix}"))
    return tuple(out)


SPONTANEOUS = FileSpec(
    "spontaneous.nc",
    "One entry per spontaneous run (dim `run`), from the runs' analysis files, and per "
    "condition (dim `condition`: the runs that differ only by their seed) the replicas "
    "pooled.",
    (Section("Coordinates", (
        *run_coords("spontaneous", "run"),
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
            "estimator of the run's omega* (<estimator> unless it is undefined for the run)",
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
         _e("spectrum_error_dof", "run", "1", "degrees of freedom of the run's spectral "
            "errors (omega_0, Q, FWHM of the oscillator fit)",
            "its jackknife groups (or blocks) - 1: the dof its errors are pooled and tested "
            "with"),
         _e("phi_bulk_stderr", "run", "1", "standard error of the record's bulk phi (blocks)",
            "analysis.stationarity"),
         *STATIONARITY,
         _e("pressure", "run", U.STRESS, "P: mean normal stress on the walls",
            "time average of the run's pressure"),
         _e("pressure_stderr", "run", U.STRESS, "standard error of P (blocks)",
            "block spread"),
         _e("reduced_pressure", "run", "1", "P / (rho d^2 gamma_dot^2), bulk shear rate",
            "the paper's f(phi)"),
         _e("reduced_pressure_stderr", "run", "1", "standard error of P / (rho d^2 gamma_dot^2)",
            "block spread"),
         _e("mu", "run", "1", "mu = tau / P on the walls", "ratio of the record means"),
         _e("mu_stderr", "run", "1", "standard error of mu", "block spread"),
         *(from_run(n, "run") for n in RUN_ATTRS),
         *(_e(k, "run", PARAMETER_UNITS[k], long, "the run's parameter")
           for k, long in CONFIG_KEYS.items()),
     )),
     Section("Stacked curves", (
         _e("autocorrelation", ("run", "strain_lag"), "1",
            "normalised autocorrelation C of u_hat_z", "C(gamma_dot tau), mode 1"),
         _e("psd", ("run", "frequency"), U.VELOCITY_SQUARED,
            "Welch PSD D(omega) of u_hat_z, per unit omega/gamma_dot",
            "one-sided, integral over omega/gamma_dot = variance"),
         _e("psd_gaussian_fit", ("run", "frequency"), U.VELOCITY_SQUARED,
            "Gaussian fit of the PSD peak, per unit omega/gamma_dot",
            "the line of omega_peak_gaussian and fwhm_gaussian"),
     )),
     Section("Per condition (replicas pooled)", (
         _e("n_replicas", "condition", "1", "runs of the condition", "its replicas"),
         _e("n_pooled", "condition", "1", "replicas pooled (stationary records)",
            "n_replicas less the non-stationary runs"),
         *POOLED_RUNS,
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
    (Section("Attributes", (*DATASET_ATTRS,
                            _attr("omega_star_estimator", "", "the estimator chosen for the "
                                  "study", f"one of {list(ESTIMATOR_NAMES)}"),
                            _attr("non_stationary_runs", "", "runs whose record failed the "
                                  "stationarity check", "path (what failed), or none"))),),
)

