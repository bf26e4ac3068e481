"""continuum.nc's spec: the continuum model at the fitted rheology."""

from __future__ import annotations

from granwaves.contract import units as U
from granwaves.contract.common import DATASET_ATTRS
from granwaves.contract.records import Entry, FileSpec, Section
from granwaves.contract.records import attribute as _attr
from granwaves.contract.records import entry as _e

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


CONTINUUM = FileSpec(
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
         _e("amplitude", ("phi", "g", "omega_index", "component"), U.PAPER_SUSCEPTIBILITY,
            "model |u_hat| / F, projection on sin(pi z/H)", "paper units"),
         _e("phase", ("phi", "g", "omega_index", "component"), "rad",
            "model phase alpha (u = |chi| F sin(omega t + alpha))", "of the model response"),
         _e("omega_paper", ("phi", "omega_index"), U.PAPER_FREQUENCY,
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
        *DATASET_ATTRS,
        _attr("gap_height", U.LENGTH, "H of the runs", "the model's gap"),
        _attr("model_g", "1", "g of the per-run predictions", "the first of "
              "continuum.g_values"),
        *(_attr(f"rheology_{k}", "1", f"fitted {k} the model uses", "from rheology.nc")
          for k in ("phi_c", "a", "b", "mu_c", "delta_mu")),
    )),),
)
