"""The study side by side with the paper's claims (results/tables/comparison.md).

Every number in the "granwaves" columns is read from the workflow's datasets; the paper's
values (PAPER) are printed beside them for comparison only and enter no computation.

Like for like (docs/analysis.md, "Replicas and conditions"): frequencies compared with the
model or with the forced runs are omega_0 of the damped-oscillator fit (Q and FWHM from the
same fit), the paper's ACF omega* is reported beside them; every error is pooled over the
replicas of a condition; every "n standard errors" is computed from those pooled errors with
the quantile of their degrees of freedom (Student-t where the scatter was estimated).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence

import numpy as np
import xarray as xr
from scipy import stats

from granwaves.analysis.lockin import phase_zero_resonance
from granwaves.analysis.pooling import pool_replicas
from granwaves.config import RECORD_KEYS
from granwaves.continuum.forced import zero_phase_frequency
from granwaves.continuum.g_fit import wrapped_phase
from granwaves.datasets.cf import swept_values
from granwaves.datasets.compare_matched import matched_sections
from granwaves.datasets.conditions import in_condition_group
from granwaves.datasets.defaults import DEFAULT_AMPLITUDE_BUDGET, DEFAULT_OMEGA0_BUDGET
from granwaves.datasets.labels import (
    condition_label,
    condition_labels,
    dataset_condition_labels,
    number,
)
from granwaves.datasets.model import (
    forced_condition,
    forced_series,
    lockin_error_dof,
    reference_condition,
    series_points,
)
from granwaves.datasets.power_law import power_law_rows
from granwaves.datasets.rheology_fit import rheology_of
from granwaves.datasets.runs import LINEARITY_SIGNIFICANCE
from granwaves.points import point_path

#: The paper's statements (its text and Fig. 2-3 captions), for the comparison column.
PAPER = {
    "phi_c": "0.817 (earlier 2D homogeneous flows)",
    "b": "0.33",
    "a": "0.36",
    "mu_c": "not given",
    "delta_mu": "0.57",
    "omega_star_exponent": "-3/2",
    "fwhm_over_omega_star": "about 1/4",
    "prediction": "omega* = 2 pi c / H (Fig. 2 caption)",
    "resonance": "coincides with omega*",
    "insensitive": "insensitive to e and to the spring constants",
    "g": "about 2 at every phi",
}
#: The comparison targets the deviations are measured from (the paper's values).
PAPER_EXPONENT = -1.5
PAPER_G = 2.0
#: A fitted g below this is the fit's lower bound (g >= 0), not a measured value.
G_AT_BOUND = 1e-6


def _pm(value: float, err: float, digits: int = 3) -> str:
    if not np.isfinite(value):
        return "not measured (NaN)"
    if not np.isfinite(err):
        return f"{number(value, digits)} (no error bar)"
    return f"{number(value, digits)} +- {number(err, 2)}"


def deviation(value: float, err: float, target: float, dof: float = math.inf) -> str:
    """'(value - target) = n standard errors, two-sided p' with the quantile of dof
    (Student-t, or normal for inf): the one way this table states a distance."""
    if not (np.isfinite(value) and np.isfinite(err) and err > 0):
        return "no error bar: not tested"
    n = (value - target) / err
    dist = stats.norm if not np.isfinite(dof) else stats.t(dof)
    p = 2 * float(dist.sf(abs(n)))
    quantile = "normal" if not np.isfinite(dof) else f"Student-t {dof:.3g} dof"
    return f"{n:+.1f} standard errors from {target:g} (p = {number(p, 2)}, {quantile})"


def _scalar(ds: xr.Dataset, name: str) -> tuple[float, float]:
    return float(ds[name]), float(ds[f"{name}_stderr"])


def _fit_dof(rheology: xr.Dataset, fit: str) -> float:
    """The interval dof of a fit's errors: its dof where they were inflated, else normal."""
    scale = float(rheology[f"{fit}_error_scale"])
    return float(rheology[f"{fit}_dof"]) if scale > 1 else math.inf


def _chi2(rheology: xr.Dataset, fit: str) -> str:
    return (f"chi2/dof {float(rheology[f'{fit}_chi2_per_dof']):.3g} "
            f"({float(rheology[f'{fit}_dof']):.0f} dof), errors x "
            f"{float(rheology[f'{fit}_error_scale']):.3g}")


def rheology_rows(rheology: xr.Dataset, labels: dict[str, str] | None = None) -> list[tuple]:
    """(quantity, granwaves, paper) rows of the fits (Eqs. 2-3, the omega_0 power law);
    labels: {condition: label} (dataset_condition_labels) naming the condition left out."""
    rows = []
    for fit, names in (("pressure_fit", ("phi_c", "b")),
                       ("friction_fit", ("a", "mu_c", "delta_mu"))):
        rows += [(name, _pm(*_scalar(rheology, name)), PAPER[name]) for name in names]
        rows.append((f"{fit} goodness", _chi2(rheology, fit), ""))
    left_out = rheology.attrs.get("omega_fit_left_out", "none")
    estimator = rheology.attrs.get("omega_fit_estimator", "")
    lowest = str(rheology.attrs.get("omega_fit_lowest_phi", "?"))
    for fit, prefix, what in (("omega_fit", "omega_star_", "all conditions"),
                              ("omega_fit_without_lowest_phi", "omega_star_without_lowest_phi_",
                               f"without {(labels or {}).get(lowest, lowest)}")):
        value, err = _scalar(rheology, f"{prefix}exponent")
        rows.append((f"omega*/gamma_dot ~ (phi_c - phi)^x ({estimator}), {what}: x",
                     f"{_pm(value, err)}; {_chi2(rheology, fit)}"
                     + ("" if left_out == "none" else f" (left out: {left_out})"),
                     f"{PAPER['omega_star_exponent']}: "
                     f"{deviation(value, err, PAPER_EXPONENT, _fit_dof(rheology, fit))}"))
    rows.append(("FWHM / omega_0 (damped-oscillator fit: 1/Q), mean over the conditions",
                 _pm(float(rheology["fwhm_over_omega0_mean"]),
                     float(rheology["fwhm_over_omega0_stderr"]), 2),
                 PAPER["fwhm_over_omega_star"]))
    non_stationary = rheology.attrs.get("non_stationary_left_out", "none")
    if non_stationary != "none":
        rows.append(("conditions left out (no stationary replica)", non_stationary, ""))
    return rows


def _replicas_cell(cond) -> str:
    """R: replicas pooled / runs of the condition (the replica policy's), flagged where no
    replica is stationary (all pooled, left out of the fits)."""
    cell = f"{int(cond['n_pooled'])}/{int(cond['n_replicas'])}"
    return cell if int(cond["condition_stationary"]) else f"{cell} (none stationary)"


def _pooling_cell(cond, name: str) -> str:
    """The pooled quantity's largest replica weight and interval dof ("not recorded" in a
    dataset made before the weights were)."""
    dof = float(cond[f"pooled_{name}_dof"])
    dof_text = "normal" if math.isinf(dof) else f"{dof:.3g} dof"
    key = f"pooled_{name}_max_weight"
    weight = f"{float(cond[key]):.2f}" if key in cond else "weight not recorded"
    return f"{weight}; {dof_text}"


CONDITION_HEADER = ("condition", "R", "omega_0 pooling: largest replica weight; dof",
                    "phi_bulk", "omega_0/gd", "Q", "FWHM/omega_0",
                    "ACF omega*/gd", "ACF/omega_0 (expected at Q)", "replica scatter of "
                    "omega_0 (sd; Birge)", "model omega_0/gd (g = {g})", "model Q",
                    "omega_0 DEM vs model", "model phase zero/gd")


def condition_rows(spontaneous: xr.Dataset, continuum: xr.Dataset) -> list[tuple]:
    """One row per spontaneous condition: the pooled DEM values and the model at the
    replicas' own states (continuum.nc), omega_0 against omega_0."""
    rows = []
    names = dataset_condition_labels(spontaneous)
    order = np.argsort(spontaneous["pooled_phi_bulk"].values, kind="stable")
    for c in order:
        cond = spontaneous.isel(condition=c)
        mod = continuum.isel(condition=c)

        def pooled(name, ds=cond):
            return float(ds[f"pooled_{name}"]), float(ds[f"pooled_{name}_stderr"])

        omega0, omega0_err = pooled("omega0_over_shear_rate")
        quality, quality_err = pooled("quality_oscillator")
        model, model_err = (float(mod["model_omega0_pooled"]),
                            float(mod["model_omega0_pooled_stderr"]))
        # DEM - model in combined pooled errors; the DEM's dof (the model's error is that of
        # the same replicas' phi)
        combined = math.hypot(omega0_err, model_err) if np.isfinite(model_err) else omega0_err
        dof = float(cond["pooled_omega0_over_shear_rate_dof"])
        versus = (f"ratio {omega0 / model:.3f}; "
                  f"{deviation(omega0 - model, combined, 0.0, dof)}"
                  if np.isfinite(model) else "no model (phi beyond the fitted phi_c)")
        rows.append((
            names[str(cond["condition"].values)], _replicas_cell(cond),
            _pooling_cell(cond, "omega0_over_shear_rate"),
            _pm(*pooled("phi_bulk"), 4), _pm(omega0, omega0_err), _pm(quality, quality_err),
            _pm(1 / quality, quality_err / quality**2, 2),  # FWHM/omega_0 = 1/Q, one fit
            _pm(*pooled("omega_acf_over_shear_rate")),
            f"{_pm(*_scalar(cond, 'acf_over_omega0_measured'))} "
            f"({_pm(*_scalar(cond, 'acf_over_omega0_expected'))})",
            f"{float(cond['pooled_omega0_over_shear_rate_between_sd']):.2g}; "
            f"{float(cond['pooled_omega0_over_shear_rate_birge_ratio']):.2g}",
            _pm(model, model_err), _pm(float(mod["model_quality_pooled"]),
                                       float(mod["model_quality_pooled_stderr"])),
            versus, _pm(float(mod["model_omega_phase_zero_pooled"]),
                        float(mod["model_omega_phase_zero_pooled_stderr"]))))
    return rows


def variant_rows(spontaneous: xr.Dataset, group: str, reference_condition: str) -> list[tuple]:
    """omega_0/gamma_dot of the Fig. 1c variants' conditions against the reference
    condition's, pooled errors, and the spread over them."""
    keep = in_condition_group(spontaneous, group) | (
        spontaneous["condition"].values == reference_condition)
    sel = spontaneous.isel(condition=keep)
    names = sel["condition"].values.tolist()
    omega = sel["pooled_omega0_over_shear_rate"].values
    err = sel["pooled_omega0_over_shear_rate_stderr"].values
    dof = sel["pooled_omega0_over_shear_rate_dof"].values
    ref = names.index(reference_condition) if reference_condition in names else None
    labels = dataset_condition_labels(spontaneous)
    rows = []
    for j, name in enumerate(names):
        against = ""
        if ref is not None and j != ref:
            # Welch-Satterthwaite dof of the difference of two pooled values
            s2 = np.array([err[j], err[ref]]) ** 2
            nu = np.array([dof[j], dof[ref]])
            diff_dof = (s2.sum() ** 2 / np.sum(s2**2 / nu)) if np.all(np.isfinite(nu)) \
                else math.inf
            against = "vs reference: " + deviation(omega[j] - omega[ref],
                                                   math.sqrt(s2.sum()), 0.0, diff_dof)
        rows.append((labels[name], _pm(omega[j], err[j]), against))
    if omega.size >= 2 and np.isfinite(omega).all():
        rows.append(("spread of omega_0/gamma_dot over these conditions (max - min) / mean",
                     f"{(omega.max() - omega.min()) / omega.mean():.1%}",
                     PAPER["insensitive"]))
    return rows


def resonance_rows(forced: xr.Dataset, spontaneous: xr.Dataset,
                   rheology: xr.Dataset) -> list[tuple]:
    """Per forced series (one replica) and pooled per forced condition: the phase-zero
    resonance of u_hat_z over gamma_dot, against the pooled spontaneous omega_0 of the
    reference condition and the model's phase zero at the series' own phi_bulk."""
    law = rheology_of(rheology)
    points = series_points(forced)
    series = forced_series(forced)
    spont = {str(c): j for j, c in enumerate(spontaneous["condition"].values)}
    names = dataset_condition_labels(spontaneous)
    by_condition: dict[str, list[tuple]] = {}
    rows = []
    for _series, idx in sorted(series.items()):
        pts = forced.isel(point=idx)
        res = phase_zero_resonance(pts["omega_over_shear_rate"].values, pts["phase_z"].values,
                                   pts["phase_z_stderr"].values)
        phi = float(pts["phi_bulk"].mean())
        gap = float(spontaneous["gap_height"].values[0])
        model = (zero_phase_frequency(law, phi, gap) if phi < law.phi_c else math.nan)
        measured = (f"{_pm(res['omega'], res['stderr'])} (line chi2/dof "
                    f"{res['chi2_per_dof']:.2g})" if res["status"] == "ok" else res["status"])
        rows.append((f"{condition_label(points[idx[0]])}: resonance / gamma_dot", measured,
                     f"model phase zero at its phi_bulk {phi:.4f}: {model:.3g}"))
        if res["status"] == "ok":
            by_condition.setdefault(forced_condition(points[idx[0]]), []).append(
                (res["omega"], res["stderr"], points[idx[0]], lockin_error_dof(forced, idx)))
    for _condition, found in sorted(by_condition.items()):
        values, errors, dofs = (np.array([f[i] for f in found]) for i in (0, 1, 3))
        pooled = pool_replicas(values, errors, dofs)
        ref = reference_condition(found[0][2])
        text = f"{_pm(pooled.value, pooled.stderr)} ({len(found)} replicas; {pooled.method})"
        if ref in spont:
            s = spontaneous.isel(condition=spont[ref])
            w0, e0 = (float(s["pooled_omega0_over_shear_rate"]),
                      float(s["pooled_omega0_over_shear_rate_stderr"]))
            dofs = [pooled.interval_dof, float(s["pooled_omega0_over_shear_rate_dof"])]
            other = (f"spontaneous omega_0 of {names[ref]}: {_pm(w0, e0)}; forced / spontaneous "
                     f"{pooled.value / w0:.3f}; "
                     + deviation(pooled.value - w0, math.hypot(pooled.stderr, e0), 0.0,
                                 min(dofs)))
        else:
            other = f"no spontaneous condition {ref}"
        label = condition_label({k: v for k, v in found[0][2].items() if k != "seed"})
        rows.append((f"{label}: resonance / gamma_dot, replicas pooled", text,
                     f"{PAPER['resonance']}; {other}"))
    return rows


def g_rows(continuum: xr.Dataset, spontaneous: xr.Dataset) -> list[tuple]:
    """g per forced phi with its profile-likelihood intervals, whether the paper's g = 2 is
    inside them, and the spontaneous Q of the g-fit condition's reference against the
    model's at g = model_g."""
    rows = []
    spont = {str(c): j for j, c in enumerate(spontaneous["condition"].values)}
    names = dataset_condition_labels(spontaneous)
    model_g = float(continuum.attrs.get("model_g", np.nan))
    for i in range(continuum.sizes["phi"]):
        c = continuum.isel(phi=i)
        g = float(c["g_fitted"])
        lo95, hi95 = float(c["g_95_low"]), float(c["g_95_high"])
        if not np.isfinite(g):
            rows.append((f"g at phi {float(c['phi']):g}", "not fitted",
                         str(c["g_fit_message"].values)))
            continue
        text = ("0 (at the bound g >= 0)" if g < G_AT_BOUND else f"{g:.3g}") + (
            f"; 68 % [{float(c['g_one_sigma_low']):.3g}, {float(c['g_one_sigma_high']):.3g}]"
            f", 95 % [{lo95:.3g}, {hi95:.3g}]; chi2/dof {float(c['g_fit_chi2_per_dof']):.3g}; "
            f"s {float(c['g_frequency_scale']):.3g}, B {float(c['g_reactive_scale']):.3g}")
        inside = "inside" if lo95 <= PAPER_G <= hi95 else "outside"
        note = f"{PAPER['g']}: g = {PAPER_G:g} is {inside} the 95 % interval"
        ref = str(c["g_reference_condition"].values)
        if ref in spont:
            s = spontaneous.isel(condition=spont[ref])
            q, qe = (float(s["pooled_quality_oscillator"]),
                     float(s["pooled_quality_oscillator_stderr"]))
            j = spont[ref]
            mq, mqe = (float(continuum["model_quality_pooled"].values[j]),
                       float(continuum["model_quality_pooled_stderr"].values[j]))
            note += (f"; spontaneous Q of {names[ref]} {_pm(q, qe)}, model Q at g = "
                     f"{model_g:g}: "
                     f"{_pm(mq, mqe)}, "
                     + deviation(q - mq, math.hypot(qe, mqe if np.isfinite(mqe) else 0.0), 0.0,
                                 float(s["pooled_quality_oscillator_dof"])))
        rows.append((f"g at phi {float(c['phi']):g} (forced at {names.get(ref, ref)}, "
                     f"phi_bulk {float(c['phi_bulk']):.4f})", text, note))
    return rows


def _g_text(g: xr.Dataset, prefix: str, i: int, dim: str) -> str:
    """One g of g.nc (row i of dim) with its intervals and chi^2/dof, or why there is none."""
    row = g.isel({dim: i})
    value = float(row[prefix])
    if not np.isfinite(value):
        return str(row[f"{prefix}_message"].values) or "not fitted"
    return (("0 (at the bound g >= 0)" if value < G_AT_BOUND else f"{value:.3g}")
            + f"; 68 % [{float(row[f'{prefix}_one_sigma_low']):.3g}, "
            f"{float(row[f'{prefix}_one_sigma_high']):.3g}], 95 % "
            f"[{float(row[f'{prefix}_95_low']):.3g}, {float(row[f'{prefix}_95_high']):.3g}]; "
            f"chi2/dof {float(row[f'{prefix}_chi2_per_dof']):.3g}")


def _g_sigma_towards(g: xr.Dataset, prefix: str, i: int, dim: str, other: float) -> float:
    """The one-sigma half-width of a g of g.nc on the side facing `other` (inf where open)."""
    row = g.isel({dim: i})
    value = float(row[prefix])
    end = float(row[f"{prefix}_one_sigma_high" if other > value else f"{prefix}_one_sigma_low"])
    return abs(end - value)


def bulk_g_rows(g: xr.Dataset, labels: dict[str, str]) -> list[tuple]:
    """Per spontaneous Lees-Edwards condition (g.nc): g from the damping of its modes (the
    oscillator reading, the free-mode reading beside it) and, where the condition is also
    forced, g from its forced response (no rescaling), with the distance between the two in
    their one-sigma half-widths facing each other (normal quantile)."""
    dim = "bulk_spontaneous_condition"
    forced = {str(r): j for j, r in enumerate(g["bulk_reference_condition"].values)}
    rows = []
    for i, name in enumerate(str(c) for c in g[dim].values):
        row = g.isel({dim: i})
        damping = f"{_g_text(g, 'g_damping', i, dim)}; modes {row['g_damping_modes'].item()}"
        free = _g_text(g, "g_damping_free", i, dim)
        label = f"{labels.get(name, name)} (R = {int(row['bulk_spontaneous_n_pooled'])})"
        if name not in forced:
            rows.append((label, damping, free, "not forced", ""))
            continue
        j = forced[name]
        g_d, g_f = float(row["g_damping"]), float(g["g_bulk"].values[j])
        combined = math.hypot(_g_sigma_towards(g, "g_damping", i, dim, g_f),
                              _g_sigma_towards(g, "g_bulk", j, "bulk_condition", g_d))
        rows.append((label, damping, free, _g_text(g, "g_bulk", j, "bulk_condition"),
                     deviation(g_d - g_f, combined, 0.0)))
    return rows


def _polarisation_test(bulk: xr.Dataset, c: int, i: int, j: int, model: str) -> tuple[str, str]:
    """(the model's u_x / u_z, the pooled DEM's against it) at condition c, mode i, g index j;
    model: the bulk.nc prefix of the model's reading."""
    amp, amp_err, amp_dof, phase, phase_err, phase_dof = (
        float(bulk[f"pooled_polarisation_{q}{s}"].values[c, i])
        for q in ("amplitude", "phase") for s in ("", "_stderr", "_dof"))
    model_amp = float(bulk[f"condition_{model}_amplitude"].values[c, i, j])
    model_phase = float(bulk[f"condition_{model}_phase"].values[c, i, j])
    return (f"\\|u_x/u_z\\| {model_amp:.3g}, arg {model_phase:.3g} rad",
            f"\\|u_x/u_z\\| ratio {amp / model_amp:.3g}: "
            + deviation(amp - model_amp, amp_err, 0.0, amp_dof) + "; arg difference "
            f"{float(wrapped_phase(phase - model_phase)):+.3g} rad: "
            + deviation(float(wrapped_phase(phase - model_phase)), phase_err, 0.0, phase_dof))


def bulk_polarisation_rows(bulk: xr.Dataset, phi: float) -> list[tuple]:
    """Per mode of the Lees-Edwards conditions at the swept phi: the pooled DEM polarisation
    u_x / u_z (|r|, arg r) against the periodic model at g = PAPER_G (bulk.nc's condition
    means over the pooled replicas' states), read as the analysis reads the DEM (the
    cross-spectral ratio over the half-power band, on the response to a force along z) and
    as the free mode's eigenvector; each difference in standard errors of the pooled DEM
    value (the model's spread over the replicas' states is negligible)."""
    labels = dataset_condition_labels(bulk)
    g_values = [float(v) for v in bulk["g_value"].values]
    j = g_values.index(PAPER_G) if PAPER_G in g_values else 0
    rows = []
    for c, name in enumerate(str(v) for v in bulk["condition"].values):
        point = json.loads(str(bulk["condition_swept_values"].values[c]))
        if point.get("phi") != phi:
            continue
        for i, n in enumerate(int(m) for m in bulk["mode"].values):
            amp, amp_err, phase, phase_err = (
                float(bulk[f"pooled_polarisation_{q}{s}"].values[c, i])
                for q in ("amplitude", "phase") for s in ("", "_stderr"))
            if not np.isfinite(amp):
                continue
            k = 2 * math.pi * n / float(bulk["condition_gap_height"].values[c])
            rows.append((f"{labels[name]}, mode {n} (k d = {k:.3g}), g = {g_values[j]:g}",
                         f"\\|u_x/u_z\\| {_pm(amp, amp_err)}, arg {_pm(phase, phase_err)} rad",
                         *_polarisation_test(bulk, c, i, j, "model_polarisation_band"),
                         *_polarisation_test(bulk, c, i, j, "model_polarisation")))
    return rows


def _condition_phi(spontaneous: xr.Dataset, condition: str) -> float:
    """The swept phi of a spontaneous condition (NaN where it is not one)."""
    names = [str(c) for c in spontaneous["condition"].values]
    if condition not in names:
        return math.nan
    point = json.loads(str(spontaneous["condition_swept_values"].values[names.index(condition)]))
    return float(point.get("phi", math.nan))


def bulk_sections(bulk: xr.Dataset, g: xr.Dataset, phi: float) -> list[tuple]:
    """comparison.md's sections of the bulk without walls: (title, header, rows) each."""
    return [
        ("Bulk viscosity g in the bulk (Lees-Edwards cell, the periodic model at each "
         "condition's measured P and mu; profile likelihood, intervals widened by chi2/dof "
         "where > 1)",
         ("condition (R: replicas pooled)", "g from the damping of the modes (pooled Q of "
          "u_hat_z, the DEM's oscillator reading)", "the same, the model's free-mode reading",
          "g from the forced response at k_1 (no rescaling)", "damping vs forced"),
         bulk_g_rows(g, dataset_condition_labels(bulk))),
        (f"Polarisation of the bulk's modes at phi = {phi:g} (u_x / u_z in the half-power "
         "band of the u_hat_z peak, replicas pooled) against the periodic model",
         ("condition, mode", "DEM", "model, the analysis's reading (force along z)",
          "DEM vs that", "model, the free mode", "DEM vs the free mode"),
         bulk_polarisation_rows(bulk, phi)),
    ]


def budget_rows(spontaneous: xr.Dataset, forced: xr.Dataset,
                omega0_budget: float = DEFAULT_OMEGA0_BUDGET,
                amplitude_budget: float = DEFAULT_AMPLITUDE_BUDGET) -> list[tuple]:
    """The error budget checked: the pooled omega_0's relative standard error per
    spontaneous condition against omega0_budget, the relative |chi_z| error of each forced
    point against amplitude_budget (the largest per series shown, and how many exceed it)."""
    rows = []
    names = dataset_condition_labels(spontaneous)
    for c in range(spontaneous.sizes["condition"]):
        cond = spontaneous.isel(condition=c)
        rel = (float(cond["pooled_omega0_over_shear_rate_stderr"])
               / float(cond["pooled_omega0_over_shear_rate"]))
        verdict = "met" if rel <= omega0_budget else "missed"
        rows.append((f"{names[cond['condition'].item()]}: pooled omega_0 relative error",
                     f"{rel:.1%} ({verdict})", f"<= {omega0_budget:.0%}"))
    rel = forced["chi_amplitude_z_stderr"].values / forced["chi_amplitude_z"].values
    points = series_points(forced)
    series = np.array([point_path(p) for p in points])
    for name in np.unique(series):
        r = rel[series == name]
        label = condition_label(points[int(np.flatnonzero(series == name)[0])])
        rows.append((f"{label}: \\|chi_z\\| relative error, largest of {r.size} points",
                     f"{np.max(r):.1%} ({int(np.sum(r > amplitude_budget))} above)",
                     f"<= {amplitude_budget:.0%} per point"))
    return rows


def linearity_rows(forced: xr.Dataset) -> list[tuple]:
    """Per tone measured at several forcing amplitudes: the chi-square test that chi_z is
    the same at each (forced.nc, dim linearity_test), and the tests passed in all."""
    n = forced.sizes.get("linearity_test", 0)
    if n == 0:
        return [("tones measured at more than one forcing amplitude", "none", "")]
    rows = []
    # linearity_run: a point's path without its amplitude and record keys
    runs = {}
    for p in swept_values(forced):
        rest = {k: v for k, v in p.items() if k != "forcing_amplitude" and k not in RECORD_KEYS}
        runs[point_path(rest)] = condition_label(rest)
    for t in range(n):
        test = forced.isel(linearity_test=t)
        p = float(test["linearity_p_value"])
        run = str(test["linearity_run"].item())
        rows.append((f"{runs.get(run, run)} at {float(test['linearity_omega_ratio']):g}"
                     " omega*", f"p = {p:.2g}; chi2 {float(test['linearity_chi2']):.3g} "
                     f"({int(test['linearity_dof'])} dof); largest deviation "
                     f"{float(test['linearity_max_deviation']):.2g} standard errors",
                     "linear" if p >= LINEARITY_SIGNIFICANCE else "not linear"))
    passed = int(np.sum(forced["linearity_p_value"].values >= LINEARITY_SIGNIFICANCE))
    rows.append(("tones consistent with a linear response", f"{passed} of {n}",
                 f"p >= {LINEARITY_SIGNIFICANCE:g} (chi-square of the complex chi_z about its "
                 "mean)"))
    return rows


def non_stationary_rows(spontaneous: xr.Dataset) -> list[tuple]:
    """The runs whose record failed the stationarity check, by their physics, with the
    checks they failed."""
    failed = spontaneous["stationarity_passed"].values == 0
    labels = condition_labels(swept_values(spontaneous))
    text = "; ".join(f"{label} ({failures})" for label, failures, bad in zip(
        labels, spontaneous["stationarity_failures"].values, failed, strict=True) if bad)
    return [("runs whose record failed the stationarity check (left out of the pooled "
             "values and the fits)", text or "none", "")]


def comparison_markdown(spontaneous: xr.Dataset, rheology: xr.Dataset, forced: xr.Dataset,
                        continuum: xr.Dataset, rheology_group: str, variants_group: str,
                        reference_run: str,
                        omega0_budget: float = DEFAULT_OMEGA0_BUDGET,
                        amplitude_budget: float = DEFAULT_AMPLITUDE_BUDGET,
                        dispersion: xr.Dataset | None = None, bulk: xr.Dataset | None = None,
                        g: xr.Dataset | None = None) -> str:
    """The comparison tables as Markdown, one section per claim of the paper.
    reference_run: the run path of the Fig. 1 reference (its condition is the variants'
    reference; the bulk's polarisation is compared at its phi); the budgets: relative
    errors; dispersion: dispersion.nc (the modes' Q in the kappa_n convergence; None:
    without them); bulk, g: bulk.nc and g.nc (the bulk's sections; None: without them)."""
    runs = spontaneous["run"].values.tolist()
    reference_condition = (str(spontaneous["run_condition"].values[runs.index(reference_run)])
                           if reference_run in runs else reference_run)
    model_g = continuum.attrs.get("model_g", float("nan"))
    header = tuple(h.format(g=f"{model_g:g}") for h in CONDITION_HEADER)
    sections = [
        ("Rheology fits (Eqs. 2-3) and the omega* power law, on the pooled conditions of "
         f"{rheology_group}", ("quantity", "granwaves", "paper"),
         rheology_rows(rheology, dataset_condition_labels(spontaneous))),
        ("The omega_0 power law on individual runs (each at its own phi_bulk)",
         ("quantity", "granwaves", "verdict"),
         power_law_rows(spontaneous, rheology, rheology_group)),
        ("Conditions: DEM (replicas pooled) against the model at the replicas' own states",
         header, condition_rows(spontaneous, continuum)),
        ("omega_0 over e, kappa_n, kappa_t (Fig. 1c), as measured (each at its own bulk phi; "
         "at matched phi: \"Comparisons at matched state\")", ("condition", "omega_0/gamma_dot",
                                                         "against the reference"),
         variant_rows(spontaneous, variants_group, reference_condition)),
        ("Forced resonance (phase of u_hat_z crossing zero) against the spontaneous omega_0, "
         "as measured (at matched phi: \"Comparisons at matched state\")",
         ("series", "granwaves", "paper; spontaneous; model"),
         resonance_rows(forced, spontaneous, rheology)),
        *matched_sections(spontaneous, forced, dispersion, rheology_group,
                          reference_condition, continuum, variants_group),
        ("Linearity: chi_z at several forcing amplitudes", ("tone", "granwaves", "verdict"),
         linearity_rows(forced)),
        ("Bulk viscosity g (profile likelihood of the forced response's dissipative part)",
         ("phi", "granwaves", "paper; spontaneous Q"), g_rows(continuum, spontaneous)),
        *(bulk_sections(bulk, g, _condition_phi(spontaneous, reference_condition))
          if bulk is not None and g is not None else ()),
        ("Stationarity", ("check", "granwaves", ""), non_stationary_rows(spontaneous)),
        ("Error budget", ("condition or series", "granwaves", "target (config error_budget)"),
         budget_rows(spontaneous, forced, omega0_budget, amplitude_budget)),
    ]
    lines = ["# granwaves study against the paper's claims", "",
             f"From {spontaneous.attrs.get('git_commit', '?')[:7]} datasets "
             "(results/datasets). Errors: one standard error, pooled over a condition's "
             "replicas (random effects where they scatter beyond their block errors; "
             "docs/analysis.md). Frequencies over the bulk shear rate gd; omega_0, Q, FWHM "
             "from the damped-oscillator fit of the PSD peak; ACF omega*: the paper's first "
             "maximum of the autocorrelation.", ""]
    for title, head, rows in sections:
        lines += [f"## {title}", "", "| " + " | ".join(head) + " |",
                  "|" + "---|" * len(head)]
        lines += ["| " + " | ".join(str(v) for v in row) + " |" for row in rows]
        lines.append("")
    return "\n".join(lines)


def write_comparison(datasets: Sequence[xr.Dataset], output: str, rheology_group: str,
                     variants_group: str, reference_run: str,
                     dispersion: xr.Dataset | None = None, bulk: xr.Dataset | None = None,
                     g: xr.Dataset | None = None, **budgets: float) -> None:
    """datasets: spontaneous, rheology, forced, continuum; output: a .md file, atomically;
    dispersion, bulk, g and budgets: omega0_budget, amplitude_budget (comparison_markdown)."""
    from granwaves.io import atomic_path

    text = comparison_markdown(*datasets, rheology_group, variants_group, reference_run,
                               dispersion=dispersion, bulk=bulk, g=g, **budgets)
    with atomic_path(output) as tmp:
        tmp.write_text(text)

