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
from granwaves.datasets.model import rheology_of
from granwaves.datasets.runs import in_group
from granwaves.pipeline.sweep import parse_path, path_without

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
#: The study's error budget (config/config.yaml): omega* and forced amplitudes.
OMEGA_STAR_BUDGET, AMPLITUDE_BUDGET = 0.05, 0.10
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


def variant_rows(spontaneous: xr.Dataset, group: str, reference: dict) -> list[tuple]:
    """omega*/gamma_dot of the Fig. 1c variants and of the reference run, with their spread."""
    keep = in_group(spontaneous, group)
    paths = [str(p) for p in spontaneous["run"].values]
    for j, path in enumerate(paths):
        keep[j] |= parse_path(path) == reference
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
    """Each forced point's series: its run path without the omega_ratio part [point]."""
    return np.array([path_without(str(p), "omega_ratio") for p in forced["run"].values])


def resonance_rows(forced: xr.Dataset, continuum: xr.Dataset) -> list[tuple]:
    """Per forced series (its path without omega_ratio): the phase-zero resonance of u_hat_z
    in units of the reference run's omega*, and the model's at that phi."""
    series: dict[str, list[int]] = {}
    for j, name in enumerate(_series_names(forced)):
        series.setdefault(name, []).append(j)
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


def budget_rows(spontaneous: xr.Dataset, forced: xr.Dataset) -> list[tuple]:
    """The error budget checked: omega*'s relative standard error per spontaneous run, the
    largest relative |chi_z| error per forced series (config/config.yaml sizes them)."""
    rows = []
    for j in range(spontaneous.sizes["run"]):
        run = spontaneous.isel(run=j)
        rel = float(run["omega_star_stderr"]) / float(run["omega_star"])
        rows.append((f"{run['run'].item()}: omega* relative error", f"{rel:.1%}",
                     f"<= {OMEGA_STAR_BUDGET:.0%}"))
    rel = forced["chi_amplitude_z_stderr"].values / forced["chi_amplitude_z"].values
    series = _series_names(forced)
    for name in np.unique(series):
        rows.append((f"{name}: largest \\|chi_z\\| relative error",
                     f"{np.max(rel[series == name]):.1%}", f"<= {AMPLITUDE_BUDGET:.0%}"))
    return rows


def comparison_markdown(spontaneous: xr.Dataset, rheology: xr.Dataset, forced: xr.Dataset,
                        continuum: xr.Dataset, rheology_group: str, variants_group: str,
                        reference: dict) -> str:
    """The comparison tables as Markdown, one section per claim of the paper."""
    sections = [
        ("Rheology fits (Eqs. 2-3) and the omega* power law", "quantity", "paper",
         rheology_rows(rheology, spontaneous, rheology_group)),
        ("omega* against the no-free-parameter prediction", "run", "model (fitted rheology)",
         prediction_rows(rheology, spontaneous, rheology_group)),
        ("omega* over e, kappa_n, kappa_t (Fig. 1c)", "run", "paper",
         variant_rows(spontaneous, variants_group, reference)),
        ("Forced resonance (phase of u_hat_z crossing zero)", "series", "paper; model",
         resonance_rows(forced, continuum)),
        ("Bulk viscosity g fitted to |chi_z| near the resonance", "phi", "paper",
         g_rows(continuum)),
        ("Error budget", "run", "target (config/config.yaml)",
         budget_rows(spontaneous, forced)),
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
                     variants_group: str, reference: dict) -> None:
    """datasets: spontaneous, rheology, forced, continuum; output: a .md file, atomically."""
    from granwaves.io import atomic_path

    text = comparison_markdown(*datasets, rheology_group, variants_group, reference)
    with atomic_path(output) as tmp:
        tmp.write_text(text)
