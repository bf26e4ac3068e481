"""rheology.nc's spec: the fits of f(phi), mu(phi) and omega*(phi_c - phi)."""

from __future__ import annotations

from granwaves.contract.common import DATASET_ATTRS
from granwaves.contract.records import Entry, FileSpec, Section
from granwaves.contract.records import attribute as _attr
from granwaves.contract.records import entry as _e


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


RHEOLOGY = FileSpec(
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
        *DATASET_ATTRS,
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

