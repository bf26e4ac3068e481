"""g.nc's spec: the bulk viscosity g per forced condition, in the wall cell on the base-state
model with its systematics, and in the Lees-Edwards cell on the periodic model."""

from __future__ import annotations

from granwaves.contract import units as U
from granwaves.contract.common import DATASET_ATTRS
from granwaves.contract.records import Entry, FileSpec, Section
from granwaves.contract.records import attribute as _attr
from granwaves.contract.records import entry as _e

#: The alternative base-state choices of the wall-cell fit (continuum.g_wall.Choice.key).
WALL_CHOICES = ("walls_surface", "slip_effective_gap", "phi_minus", "phi_plus", "layer_2d",
                "layer_5d")


def _interval(prefix: str, dim: str, what: str, how: str) -> tuple[Entry, ...]:
    return tuple(_e(f"{prefix}_{level}_{end}", dim, "1", f"{level}_{end}: an end (low, high) of "
                    f"the one_sigma (68.27 %) or 95 % interval of {what}", how,
                    family=f"{prefix}_<level>_<end>")
                 for level in ("one_sigma", "95") for end in ("low", "high"))


def _fit(prefix: str, dim: str, what: str, how: str,
         errors: str = "the lock-in's errors") -> tuple[Entry, ...]:
    return (_e(prefix, dim, "1", what, how),
            *_interval(prefix, dim, what, "profile likelihood, inflated by chi^2/dof where "
                       "> 1; low 0 where g = 0 is inside, inf where it has no upper end"),
            _e(f"{prefix}_chi2_per_dof", dim, "1", f"chi^2 per degree of freedom of {what}",
               f"against {errors}, before any inflation"),
            _e(f"{prefix}_message", dim, "1", f"flags of {what}", "goodness of fit, bounds "
               "reached, or why no fit"))


G = FileSpec(
    "g.nc",
    "The bulk viscosity g per forced condition: in the wall cell on the continuum model on "
    "each run's base state (amplitude scale fixed), with its systematic parts (wall "
    "position, slip model, phi, layer template) added to the statistical interval, beside "
    "the uniform model's fit with and without its frequency and reactive scales; in the "
    "Lees-Edwards cell on the periodic model, from the forced response (empty without "
    "Lees-Edwards forced runs) and from the damping of the spontaneous modes (per condition "
    "of bulk.nc; empty without it).",
    (Section("Coordinates", (
        _e("condition", "condition", "1", "forced condition (wall cell)",
           "its swept values without the tones and the seed"),
        _e("reference_condition", "condition", "1", "its spontaneous reference condition",
           "whose base state (dispersion.nc) the runs' base states carry"),
        _e("choice", "choice", "1", "alternative base-state choice",
           "continuum.g_wall.Choice.key: one change from the nominal choice"),
        _e("bulk_condition", "bulk_condition", "1", "forced condition (Lees-Edwards cell)",
           "its swept values without the tones and the seed"),
        _e("bulk_reference_condition", "bulk_condition", "1", "its spontaneous reference "
           "condition", "bulk.nc's condition of the same state (bulk_spontaneous_condition)"),
        _e("bulk_spontaneous_condition", "bulk_spontaneous_condition", "1",
           "spontaneous Lees-Edwards condition", "bulk.nc's condition: its swept values "
           "without the seed and the record keys"),
    )),
     Section("Wall cell", (
         _e("phi", "condition", "1", "target phi of the condition", "param_phi"),
         _e("phi_bulk", "condition", "1", "mean measured bulk phi of the condition's runs",
            "each run is fitted at its own"),
         _e("phi_error", "condition", "1", "phi shift of the phi systematic",
            "standard deviation of the runs' bulk phi (0 for one run: no phi choice)"),
         _e("gap_height", "condition", U.LENGTH, "H of the runs", "dispersion.nc"),
         _e("n_runs", "condition", "1", "forced runs fitted", "each on its own base state"),
         _e("n_tones", "condition", "1", "tones fitted", "3 per run in the study"),
         *_fit("g_wall", "condition", "g on the base-state model (statistical)",
               "continuum.g_wall.fit_g_wall: amplitude scale fixed, walls at the wall "
               "lines, Navier slip, each run's own bulk phi"),
         *(_e(f"g_wall_systematic_{end}", "condition", "1", f"{end}: the systematic part on "
              "that side, the largest deviation of g over the other base-state choices",
              "max(0, g - min over choices) (low), max(0, max over choices - g) (high)",
              family="g_wall_systematic_<end>") for end in ("low", "high")),
         *(_e(f"g_wall_total_95_{end}", "condition", "1", f"{end} end of g's 95 % interval "
              "with its systematics", "g_wall_95_<end> -/+ g_wall_systematic_<end> (low "
              "clipped at 0)", family="g_wall_total_95_<end>") for end in ("low", "high")),
         _e("g_wall_choice", ("condition", "choice"), "1", "g on the base-state model under "
            "each alternative choice", "NaN where the choice does not apply"),
         _e("g_wall_free_amplitude", "condition", "1", "g with the amplitude scale free",
            "a check, not in the interval"),
         *(_e(f"g_wall_free_amplitude_95_{end}", "condition", "1", f"{end} end of its 95 % "
              "interval", "profile likelihood", family="g_wall_free_amplitude_95_<end>")
           for end in ("low", "high")),
         _e("amplitude_scale_free", "condition", "1", "the free amplitude scale A at that "
            "fit", "1: the model's absolute response"),
         _e("base_state_omega0_carried", "condition", "1", "|omega| / gamma_dot (bulk) of "
            "mode 1 on the reference runs' measured base states", "dispersion.nc "
            "condition_base_state_omega0 at base_state_g: the template's target"),
         _e("base_state_quality_carried", "condition", "1", "Q of that mode",
            "dispersion.nc condition_base_state_quality"),
         _e("template_depth", "condition", "1", "phi drop at the walls of the layered "
            "template", "continuum.g_wall.calibrate_template at the nominal layer width"),
         _e("template_rate_per_phi", "condition", "1", "rise of the template's shear rate "
            "(over gamma_dot_bulk) per unit phi drop", "calibrated with the depth"),
         _e("template_mismatch", "condition", "1", "largest relative miss of the template's "
            "mode 1 (|omega|, Q) against the carried one", "over the layer widths"),
         *_fit("g_uniform_rescaled", "condition", "g on the uniform model with its frequency "
               "and reactive scales", "continuum.g_fit.fit_g_at_state at phi_bulk (the "
               "present fit, continuum.nc)"),
         _e("g_uniform_frequency_scale", "condition", "1", "frequency scale s of that fit",
            "the model read at omega / s"),
         _e("g_uniform_reactive_scale", "condition", "1", "reactive scale B of that fit",
            "multiplies the model's reactance"),
         *_fit("g_uniform", "condition", "g on the uniform model without rescaling",
               "continuum.g_fit.fit_g_at_state(rescale=False) at phi_bulk"),
     )),
     Section("Lees-Edwards cell", (
         _e("bulk_phi_bulk", "bulk_condition", "1", "mean bulk phi of the runs",
            "the imposed global phi"),
         _e("bulk_length_z", "bulk_condition", U.LENGTH, "L_z, the period along z",
            "param_gap_height; k_1 = 2 pi / L_z"),
         _e("bulk_pressure", "bulk_condition", "1", "measured P / (rho d^2 gamma_dot^2) of "
            "the runs", "mean over the runs: the model's f (f' = P f_law'/f_law)"),
         _e("bulk_n_tones", "bulk_condition", "1", "tones fitted", "all runs of the "
            "condition"),
         *_fit("g_bulk", "bulk_condition", "g on the periodic model without rescaling",
               "continuum.g_bulk.fit_g_bulk_response at the runs' measured P, the law's mu"),
         *_fit("g_bulk_rescaled", "bulk_condition", "g on the periodic model with the "
               "frequency and reactive scales", "continuum.g_bulk.fit_g_bulk_response"),
         _e("g_bulk_frequency_scale", "bulk_condition", "1", "frequency scale s of that fit",
            "1 where none is needed"),
         _e("g_bulk_reactive_scale", "bulk_condition", "1", "reactive scale B of that fit",
            "1 where none is needed"),
     )),
     Section("Lees-Edwards cell: the damping of the spontaneous modes", (
         _e("bulk_spontaneous_phi_bulk", "bulk_spontaneous_condition", "1",
            "phi of the condition", "bulk.nc condition_phi_bulk (imposed)"),
         _e("bulk_spontaneous_length_z", "bulk_spontaneous_condition", U.LENGTH,
            "L_z, the period along z", "k_n = 2 pi n / L_z"),
         _e("bulk_spontaneous_pressure", "bulk_spontaneous_condition", "1",
            "measured P / (rho d^2 gamma_dot^2): the model's f", "bulk.nc "
            "pooled_pressure_scaled (f' = P f_law'/f_law: continuum.g_bulk.bulk_state)"),
         _e("bulk_spontaneous_mu", "bulk_spontaneous_condition", "1",
            "measured mu: the model's mu", "bulk.nc pooled_mu (mu' the law's)"),
         _e("bulk_spontaneous_n_pooled", "bulk_spontaneous_condition", "1",
            "replicas pooled into the Q fitted", "bulk.nc condition_n_pooled"),
         *_fit("g_damping", "bulk_spontaneous_condition", "g from the damping of the modes, "
               "the oscillator reading (the result)", "continuum.g_bulk.fit_g_from_quality: "
               "bulk.nc's pooled Q of u_hat_z per mode (replica scatter included) against "
               "the damped-oscillator fit of the model's |chi_z|^2, the DEM's estimator",
               "the pooled Q's errors"),
         _e("g_damping_dof", "bulk_spontaneous_condition", "1", "degrees of freedom of that "
            "fit", "modes fitted - 1 (0: one mode, no chi^2 test)"),
         _e("g_damping_interval_dof", "bulk_spontaneous_condition", "1", "Student-t dof of "
            "its intervals", "g_damping_dof where chi^2/dof > 1, else the pooled Q errors' "
            "(pooled_quality_dof) combined by Welch-Satterthwaite over the modes' weights "
            "in g; inf: normal"),
         _e("g_damping_modes", "bulk_spontaneous_condition", "1", "the modes n fitted",
            "comma-separated; a mode is left out where the DEM does not measure it or the "
            "model has no Q at g = 0 (message)"),
         *_fit("g_damping_free", "bulk_spontaneous_condition", "g from the damping of the "
               "modes, the free-mode reading", "the same Q against the model's pole, "
               "|omega_p| / (2 Im omega_p)", "the pooled Q's errors"),
         _e("g_damping_free_dof", "bulk_spontaneous_condition", "1", "degrees of freedom of "
            "that fit", "modes fitted - 1"),
         _e("g_damping_free_interval_dof", "bulk_spontaneous_condition", "1", "Student-t "
            "dof of its intervals", "as g_damping_interval_dof"),
         _e("g_damping_free_modes", "bulk_spontaneous_condition", "1", "the modes n fitted",
            "comma-separated"),
     ))),
    (Section("Attributes", (
        *DATASET_ATTRS,
        _attr("base_state_g", "1", "g at which the template is calibrated to the carried "
              "base state", "dispersion.nc's first numeric g"),
        _attr("template_decay_length", U.LENGTH, "layer width of the nominal template",
              "continuum.g_wall.TEMPLATE_DECAY_LENGTH"),
        _attr("base_state_source", "", "where the runs' base states come from",
              "the layered template calibrated to the reference condition's mode 1"),
        *(_attr(f"rheology_{k}", "1", f"fitted {k} the model uses", "from rheology.nc")
          for k in ("phi_c", "a", "b", "mu_c", "delta_mu")),
    )),),
)
