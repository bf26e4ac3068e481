"""forced.nc's spec: one entry per (forced run, tone) and the linearity tests."""

from __future__ import annotations

from granwaves.contract import units as U
from granwaves.contract.common import DATASET_ATTRS, from_run, run_coords
from granwaves.contract.records import Entry, FileSpec, Section
from granwaves.contract.records import entry as _e


def _forced_component(c: str) -> tuple[Entry, ...]:
    return (
        _e(f"response_{c}", "point", U.PAPER_SUSCEPTIBILITY, f"|u_hat_{c}| / F (paper units)",
           f"|chi_{c}| sqrt(rho P) / d"),
        _e(f"response_{c}_stderr", "point", U.PAPER_SUSCEPTIBILITY,
           f"standard error of |u_hat_{c}| / F (blocks)", "block spread of the lock-in"),
        _e(f"chi_amplitude_{c}", "point", U.SUSCEPTIBILITY, f"|u_hat_{c}| / F (code units)",
           "amplitude of the response per unit force density"),
        _e(f"chi_amplitude_{c}_stderr", "point", U.SUSCEPTIBILITY,
           f"standard error of |u_hat_{c}| / F",
           "block spread of the lock-in"),
        _e(f"phase_{c}", "point", "rad",
           f"phase alpha of u_hat_{c} = |chi| F sin(omega t + alpha)",
           "t = time + record_start_time"),
        _e(f"phase_{c}_stderr", "point", "rad", f"standard error of alpha_{c}",
           "block spread of the lock-in"),
    )


FORCED = FileSpec(
    "forced.nc",
    "One entry per (run, tone) (dim `point`), and the linearity tests (dim `linearity_test`).",
    (Section("Coordinates", (
        *run_coords("forced", "point"),
        _e("linearity_run", "linearity_test", "1", "run path without its amplitude",
           "the runs compared by one test"),
        _e("linearity_omega_ratio", "linearity_test", "1", "omega / omega*",
           "the tone compared by one test"),
    )),
     Section("Per point", (
         _e("omega_code", "point", U.ANGULAR_FREQUENCY, "forcing angular frequency", "code units"),
         _e("omega_over_shear_rate", "point", "1", "omega / gamma_dot (bulk)",
            "over the run's bulk shear rate"),
         _e("omega_paper", "point", U.PAPER_FREQUENCY, "omega d sqrt(rho/P)", "paper units"),
         _e("omega_ratio", "point", "1", "omega / omega* of the spontaneous reference run "
            "(target)", "as configured"),
         _e("forcing_in_P_per_d", "point", U.PAPER_FORCE_DENSITY,
            "force density F = n f of the tone",
            "in units of the run's P/d"),
         _e("pressure", "point", U.STRESS, "P of the run", "time average"),
         _e("lockin_blocks", "point", "1",
            "blocks of the lock-in (its errors have lockin_blocks - 1 dof)",
            "the analysis' n_blocks"),
         *_forced_component("x"), *_forced_component("z"),
         *(from_run(n, "point") for n in ("phi_bulk", "kappa_n", "inertial_number",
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
    (Section("Attributes", DATASET_ATTRS),),
)

