"""The omega_0 power law omega_0 / gamma_dot = A (phi_c - phi)^x fitted on individual runs,
each at its own phi_bulk (docs/analysis.md, "Comparisons at matched phi"), beside
rheology.nc's fit of the pooled conditions.

Points: the selected replicas (the one replica rule) of the phi scan's conditions with a
stationary replica, each run's omega_0 with its within-run error and its phi_bulk error
carried as an effective variance (x s_phi / (phi_c - phi), x from a first fit). Two fits:
phi_c fixed at the pressure fit's (its error propagated: analysis.rheology.
fit_omega_exponent) and phi_c free (fit_omega_exponent_free). Where the power law does not
fit (p of chi^2 below POWER_LAW_SIGNIFICANCE) its exponent is a chord over the runs' phi
range, and the local exponents between neighbouring conditions say how it bends:
d ln omega_0 / d ln(phi_c - phi) over the runs of each pair (analysis.matched.log_slope,
Student-t n - 2 dof).
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from granwaves.analysis.matched import Runs, log_slope
from granwaves.analysis.rheology import (
    FitResult,
    fit_omega_exponent,
    fit_omega_exponent_free,
)
from granwaves.analysis.series import AnalysisError
from granwaves.analysis.weighted_fit import goodness_of_fit
from granwaves.datasets.conditions import in_condition_group
from granwaves.datasets.labels import dataset_condition_labels, number
from granwaves.datasets.matched import nominal_phi, selected_runs, spontaneous_quantity

#: Below this p of its chi^2 the power law does not describe the runs.
POWER_LAW_SIGNIFICANCE = 0.01


def pressure_fit_of(rheology: xr.Dataset) -> FitResult:
    """rheology.nc's phi_c with its error, as the FitResult fit_omega_exponent fixes it from
    (b's covariance with phi_c is not stored: only phi_c's variance is propagated)."""
    phi_c, err = float(rheology["phi_c"]), float(rheology["phi_c_stderr"])
    b = float(rheology["b"])
    return FitResult(names=("phi_c", "b"), values={"phi_c": phi_c, "b": b},
                     stderr={"phi_c": err, "b": float(rheology["b_stderr"])},
                     covariance=np.diag([err**2, float(rheology["b_stderr"]) ** 2]),
                     residuals=np.array([]), chi2=math.nan, dof=0,
                     identifiable={"phi_c": True, "b": True}, message="from rheology.nc")


def scan_runs(spontaneous: xr.Dataset, group: str) -> dict[str, Runs]:
    """{condition: Runs of omega_0 / gamma_dot against phi_bulk} of the scan's conditions
    with a stationary replica (their selected replicas)."""
    keep = in_condition_group(spontaneous, group) & \
        spontaneous["condition_stationary"].values.astype(bool)
    conds = {str(c) for c, k in zip(spontaneous["condition"].values, keep, strict=True) if k}
    return {c: r for c, r in spontaneous_quantity(spontaneous, "omega0_over_shear_rate").items()
            if c in conds}


def _phi_errors(spontaneous: xr.Dataset, conditions) -> np.ndarray:
    sel = selected_runs(spontaneous)
    err = spontaneous["phi_bulk_stderr"].values
    ok_y = np.isfinite(spontaneous["omega0_over_shear_rate"].values) & \
        np.isfinite(spontaneous["omega0_over_shear_rate_stderr"].values)
    return np.concatenate([[err[i] for i in sel[c] if ok_y[i]] for c in conditions])


def _fit(phi, omega, omega_err, phi_err, pressure_fit: FitResult | None) -> FitResult:
    """The fit with the phi error as an effective variance (x from a first fit)."""
    def run(sigma):
        return fit_omega_exponent(phi, omega, sigma, pressure_fit) if pressure_fit \
            else fit_omega_exponent_free(phi, omega, sigma)

    first = run(omega_err)
    expo = first.values["exponent"]
    phi_c = pressure_fit.values["phi_c"] if pressure_fit else first.values["phi_c"]
    if expo is None or phi_c is None:
        return first
    log_sigma = np.hypot(omega_err / omega, expo * np.nan_to_num(phi_err) / (phi_c - phi))
    return run(omega * log_sigma)


def power_law_rows(spontaneous: xr.Dataset, rheology: xr.Dataset, group: str) -> list[tuple]:
    """(quantity, granwaves, verdict) rows of the run-level fits and the local exponents."""
    runs = scan_runs(spontaneous, group)
    phis = nominal_phi(spontaneous)
    conds = sorted(runs, key=lambda c: phis.get(c, math.nan))
    labels = dataset_condition_labels(spontaneous)
    phi = np.concatenate([runs[c].x for c in conds])
    omega = np.concatenate([runs[c].y for c in conds])
    err = np.concatenate([runs[c].stderr for c in conds])
    phi_err = _phi_errors(spontaneous, conds)
    span = f"phi_bulk {phi.min():.4f}-{phi.max():.4f}, {phi.size} runs"
    rows = []
    pressure = pressure_fit_of(rheology)
    for what, fixed in (("phi_c fixed at the pressure fit's", pressure), ("phi_c free", None)):
        try:
            fit = _fit(phi, omega, err, phi_err, fixed)
        except AnalysisError as e:
            rows.append((f"omega_0 ~ (phi_c - phi)^x on individual runs, {what}",
                         f"not fitted: {e}", ""))
            continue
        good = goodness_of_fit(fit.chi2, fit.dof)
        x, xe = fit.values["exponent"], fit.stderr["exponent"]
        text = "exponent not identified" if x is None else \
            f"x = {x:.3g} +- {xe * good.error_scale:.2g}"
        if not fixed and fit.values["phi_c"] is not None:
            text += (f", phi_c = {fit.values['phi_c']:.4f} +- "
                     f"{fit.stderr['phi_c'] * good.error_scale:.2g}")
        text += (f"; chi2/dof {good.chi2_per_dof:.3g} ({fit.dof} dof, p = "
                 f"{number(good.p_value, 2)}), errors x {good.error_scale:.3g}")
        fits = good.p_value >= POWER_LAW_SIGNIFICANCE
        verdict = "a power law over the range" if fits else (
            f"does not fit (p < {POWER_LAW_SIGNIFICANCE:g}): a chord over {span}, "
            "the local exponents below")
        rows.append((f"omega_0 ~ (phi_c - phi)^x on individual runs, {what} ({span})",
                     text, verdict))
    phi_c = pressure.values["phi_c"]
    for lo, hi in zip(conds[:-1], conds[1:], strict=True):
        x = np.log(phi_c - np.concatenate([runs[lo].x, runs[hi].x]))
        y = np.concatenate([runs[lo].y, runs[hi].y])
        name = f"local exponent between {labels[lo]} and {labels[hi]}"
        if x.size < 3 or np.any(~np.isfinite(x)):
            rows.append((name, f"{x.size} runs: not fitted", ""))
            continue
        s = log_slope(x, y)
        rows.append((name, f"{s.slope:.3g} +- {s.stderr:.2g} (Student-t {s.dof:.0f} dof, "
                           f"{s.n_points} runs; phi_c {phi_c:.4f})",
                     "d ln omega_0 / d ln(phi_c - phi) over the pair's runs"))
    return rows
