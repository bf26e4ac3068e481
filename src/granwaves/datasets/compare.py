"""The study side by side with the paper's claims (results/tables/comparison.md).

Every number in the "granwaves" column is read from the workflow's datasets; the paper's
values (PAPER) are printed beside them for comparison only and enter no computation.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import xarray as xr

from granwaves.analysis.lockin import phase_zero_resonance
from granwaves.continuum.forced import standing_wave_frequency
from granwaves.datasets.cf import in_group, swept_values
from granwaves.datasets.defaults import DEFAULT_AMPLITUDE_BUDGET, DEFAULT_OMEGA_STAR_BUDGET
from granwaves.datasets.rheology_fit import rheology_of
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
#: A fitted g below this is the fit's lower bound (g >= 0), not a measured value.
G_AT_BOUND = 1e-6


def _pm(value: float, err: float, digits: int = 3) -> str:
    if not np.isfinite(value):
        return "not measured (NaN)"
    if not np.isfinite(err):
        return f"{value:.{digits}g} (no error bar)"
    return f"{value:.{digits}g} +- {err:.2g}"


def _scalar(ds: xr.Dataset, name: str) -> tuple[float, float]:
    return float(ds[name]), float(ds[f"{name}_stderr"])


def rheology_rows(rheology: xr.Dataset, spontaneous: xr.Dataset, group: str) -> list[tuple]:
    """(quantity, granwaves, paper) rows of the fits (Eqs. 2-3, the omega* power law)."""
    rows = [(name, _pm(*_scalar(rheology, name)), PAPER[name])
            for name in ("phi_c", "b", "a", "mu_c", "delta_mu")]
    left_out = rheology.attrs.get("omega_fit_left_out", "none")
    rows.append(("omega*/gamma_dot ~ (phi_c - phi)^x: x",
                 _pm(*_scalar(rheology, "omega_star_exponent"))
                 + ("" if left_out == "none" else f" (left out: {left_out})"),
                 PAPER["omega_star_exponent"]))
    sel = spontaneous.isel(run=in_group(spontaneous, group))
    ratio = sel["fwhm_over_omega_star"].values
    ok = np.isfinite(ratio)
    spread = (f" (runs: {', '.join(f'{r:.2f}' for r in ratio[ok])}; "
              f"{int((~ok).sum())} without a Gaussian fit)") if ok.any() else ""
    rows.append(("FWHM / omega*", _pm(float(rheology["fwhm_over_omega_star_mean"]),
                                      float(rheology["fwhm_over_omega_star_stderr"]), 2)
                 + spread, PAPER["fwhm_over_omega_star"]))
    return rows


def prediction_rows(rheology: xr.Dataset, spontaneous: xr.Dataset, group: str) -> list[tuple]:
    """Per run of the phi scan: omega*/gamma_dot against pi c/H and 2 pi c/H at its bulk
    phi (c from the fitted f(phi), no free parameter)."""
    law = rheology_of(rheology)
    sel = spontaneous.isel(run=in_group(spontaneous, group))
    chosen = spontaneous.attrs["omega_star_estimator"]
    rows = []
    for i in np.argsort(sel["phi_bulk"].values):
        run = sel.isel(run=i)
        phi, gap = float(run["phi_bulk"]), float(run["gap_height"])
        omega, err = float(run["omega_star"]), float(run["omega_star_stderr"])
        by = str(run["omega_star_estimator"].values)
        estimator_note = f" [{by}: {chosen} undefined]" if by != chosen else ""
        if phi >= law.phi_c:
            rows.append((f"phi_bulk {phi:.4f}", _pm(omega, err), "above the fitted phi_c"))
            continue
        one = standing_wave_frequency(law, phi, gap)
        rows.append((f"phi_bulk {phi:.4f}: omega*/gamma_dot{estimator_note}", _pm(omega, err),
                     f"pi c/H = {one:.3g}, 2 pi c/H = {2 * one:.3g}; "
                     f"omega*/(pi c/H) = {omega / one:.2f}"))
    rows.append(("the paper's claim", "", PAPER["prediction"]))
    return rows


def variant_rows(spontaneous: xr.Dataset, group: str, reference_run: str) -> list[tuple]:
    """omega*/gamma_dot of the Fig. 1c variants and of the reference run (its run path),
    with their spread."""
    keep = in_group(spontaneous, group) | (spontaneous["run"].values == reference_run)
    sel = spontaneous.isel(run=keep)
    rows = []
    for j in range(sel.sizes["run"]):
        run = sel.isel(run=j)
        label = (f"{run['run'].item()}: e {float(run['restitution']):g}, kappa_n "
                 f"{float(run['kappa_n']):.3g}, kappa_t {float(run['kappa_t']):.3g}, "
                 f"phi_bulk {float(run['phi_bulk']):.4f}")
        rows.append((label, _pm(float(run["omega_star"]), float(run["omega_star_stderr"])),
                     ""))
    omega = sel["omega_star"].values
    if omega.size >= 2 and np.isfinite(omega).all():
        rows.append(("spread of omega*/gamma_dot over these runs (max - min) / mean",
                     f"{(omega.max() - omega.min()) / omega.mean():.1%}", PAPER["insensitive"]))
    return rows


def _series_names(forced: xr.Dataset) -> np.ndarray:
    """Each forced point's series [point]: the canonical text of its run's swept values
    without omega_ratio (the runs of one series differ only in their tones)."""
    return np.array([point_path({k: v for k, v in p.items() if k != "omega_ratio"})
                     for p in swept_values(forced)])


def forced_series(forced: xr.Dataset) -> dict[str, list[int]]:
    """{series: indices of its points} of the forced points (a series: its runs' path
    without omega_ratio)."""
    series: dict[str, list[int]] = {}
    for j, name in enumerate(_series_names(forced)):
        series.setdefault(name, []).append(j)
    return series


def resonance_rows(forced: xr.Dataset, continuum: xr.Dataset) -> list[tuple]:
    """Per forced series (its path without omega_ratio): the phase-zero resonance of u_hat_z
    in units of the reference run's omega*, and the model's at that phi."""
    series = forced_series(forced)
    model = dict(zip(continuum["phi"].values.tolist(),
                     continuum["omega_resonance_forced"].values.tolist(), strict=True))
    rows = []
    for name, idx in sorted(series.items()):
        pts = forced.isel(point=idx)
        res = phase_zero_resonance(pts["omega_ratio"].values, pts["phase_z"].values,
                                   pts["phase_z_stderr"].values)
        # omega* / gamma_dot of the reference: omega / gamma_dot over omega / omega*
        star = float(np.median(pts["omega_over_shear_rate"].values / pts["omega_ratio"].values))
        phi = float(np.unique(pts["param_phi"].values)[0])
        theory = model.get(phi, np.nan) / star
        measured = _pm(res["omega"], res["stderr"]) if res["status"] == "ok" else res["status"]
        rows.append((f"{name}: resonance / omega*", measured,
                     f"{PAPER['resonance']}; model (phase zero) {theory:.2f}"))
    return rows


def g_rows(continuum: xr.Dataset) -> list[tuple]:
    """g per forced phi; a fit that ends on the bound g >= 0 says so (its error bar is then
    the curvature at the bound, not a two-sided error)."""
    rows = []
    for phi, pb, g, e in zip(continuum["phi"].values, continuum["phi_bulk"].values,
                             continuum["g_fitted"].values, continuum["g_fitted_stderr"].values,
                             strict=True):
        text = "0 (at the bound g >= 0)" if 0 <= g < G_AT_BOUND else _pm(float(g), float(e), 2)
        rows.append((f"g at phi {float(phi):g} (phi_bulk {float(pb):.4f})", text, PAPER["g"]))
    return rows


def budget_rows(spontaneous: xr.Dataset, forced: xr.Dataset,
                omega_star_budget: float = DEFAULT_OMEGA_STAR_BUDGET,
                amplitude_budget: float = DEFAULT_AMPLITUDE_BUDGET) -> list[tuple]:
    """The error budget checked: omega*'s relative standard error per spontaneous run against
    omega_star_budget, the largest relative |chi_z| error per forced series against
    amplitude_budget (config error_budget; config/config.yaml sizes the runs for them)."""
    rows = []
    for j in range(spontaneous.sizes["run"]):
        run = spontaneous.isel(run=j)
        rel = float(run["omega_star_stderr"]) / float(run["omega_star"])
        rows.append((f"{run['run'].item()}: omega* relative error", f"{rel:.1%}",
                     f"<= {omega_star_budget:.0%}"))
    rel = forced["chi_amplitude_z_stderr"].values / forced["chi_amplitude_z"].values
    series = _series_names(forced)
    for name in np.unique(series):
        rows.append((f"{name}: largest \\|chi_z\\| relative error",
                     f"{np.max(rel[series == name]):.1%}", f"<= {amplitude_budget:.0%}"))
    return rows


def comparison_markdown(spontaneous: xr.Dataset, rheology: xr.Dataset, forced: xr.Dataset,
                        continuum: xr.Dataset, rheology_group: str, variants_group: str,
                        reference_run: str,
                        omega_star_budget: float = DEFAULT_OMEGA_STAR_BUDGET,
                        amplitude_budget: float = DEFAULT_AMPLITUDE_BUDGET) -> str:
    """The comparison tables as Markdown, one section per claim of the paper.
    reference_run: the run path of the Fig. 1 reference; the budgets: relative errors."""
    sections = [
        ("Rheology fits (Eqs. 2-3) and the omega* power law", "quantity", "paper",
         rheology_rows(rheology, spontaneous, rheology_group)),
        ("omega* against the no-free-parameter prediction", "run", "model (fitted rheology)",
         prediction_rows(rheology, spontaneous, rheology_group)),
        ("omega* over e, kappa_n, kappa_t (Fig. 1c)", "run", "paper",
         variant_rows(spontaneous, variants_group, reference_run)),
        ("Forced resonance (phase of u_hat_z crossing zero)", "series", "paper; model",
         resonance_rows(forced, continuum)),
        ("Bulk viscosity g fitted to |chi_z| near the resonance", "phi", "paper",
         g_rows(continuum)),
        ("Error budget", "run", "target (config/config.yaml)",
         budget_rows(spontaneous, forced, omega_star_budget, amplitude_budget)),
    ]
    lines = ["# granwaves study against the paper's claims", "",
             f"From {spontaneous.attrs.get('git_commit', '?')[:7]} datasets "
             "(results/datasets). Errors: one standard error (block spread; the ACF's "
             "omega*: delete-one-block jackknife).", ""]
    for title, what, other, rows in sections:
        lines += [f"## {title}", "", f"| {what} | granwaves | {other} |", "|---|---|---|"]
        lines += [f"| {a} | {b} | {c} |" for a, b, c in rows]
        lines.append("")
    return "\n".join(lines)


def write_comparison(datasets: Sequence[xr.Dataset], output: str, rheology_group: str,
                     variants_group: str, reference_run: str, **budgets: float) -> None:
    """datasets: spontaneous, rheology, forced, continuum; output: a .md file, atomically;
    budgets: omega_star_budget, amplitude_budget (comparison_markdown)."""
    from granwaves.io import atomic_path

    text = comparison_markdown(*datasets, rheology_group, variants_group, reference_run,
                               **budgets)
    with atomic_path(output) as tmp:
        tmp.write_text(text)
