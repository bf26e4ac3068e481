"""Fig. 3: amplitude and phase of the z (a) and x (b) responses versus omega; symbols per
variant (e, kappa_n, forcing amplitude; the replicas of one variant share a symbol), lines
for the model with the configured g values and the fitted g (a wide pale line under them, so
that a fitted g equal to a configured one leaves both visible), broken where the phase wraps
from +pi to -pi; the legend below the panels, clear of the data. The forced dataset holds
no stationarity check of the forced runs, so none is marked here."""

from __future__ import annotations

import numpy as np

from granwaves.config import RECORD_KEYS
from granwaves.datasets.cf import swept_values
from granwaves.figures.common import (
    metadata_of,
    save,
    subplots,
    tex_number,
    value_label,
    without_wraps,
)
from granwaves.points import REPLICA_KEY

MARKERS = "osD^v<>phX*"
LINESTYLES = ("-", ":", "-.", (0, (5, 2, 1, 2)))
# A forced run belongs to Fig. 3 if its target phi is within this of the figure's phi.
PHI_MATCH = 1e-6
#: What does not tell the variants apart: the tones, the phi of the figure, the replica and
#: how long a run is recorded.
NOT_A_VARIANT = ("omega_ratio", "phi", REPLICA_KEY, *RECORD_KEYS)


def variant_label(point: dict, kappa_n: float, reference: str) -> str:
    """A variant's legend text from its swept values (physics symbols, never path tokens):
    'e = 0.1', 'kappa_n = 5 x 10^3', 'F = 0.0072 P/d'; `reference` where nothing differs."""
    parts = []
    for key in sorted(point):
        if key in NOT_A_VARIANT:
            continue
        parts.append(rf"$\kappa_n$ = {tex_number(kappa_n)}" if key == "kn"
                     else value_label(key, point[key]))
    return ", ".join(parts) or reference


def _reference_label(pts) -> str:
    """The reference variant's physics: its e, kappa_n and F where the dataset has them."""
    parts = []
    if "param_restitution" in pts.coords:
        parts.append(value_label("restitution", float(pts["param_restitution"].values[0])))
    parts.append(rf"$\kappa_n$ = {tex_number(float(pts['kappa_n'].mean()))}")
    parts.append(f"F = {float(np.median(pts['forcing_in_P_per_d'].values)):.2g} P/d")
    return "reference: " + ", ".join(parts)


def draw(datasets, pdf: str, png: str, dpi: int = 150, phi: float = 0.78, **_) -> None:
    """Draw Fig. 3 from datasets["forced"] and datasets["continuum"] at target `phi`."""
    fo, co = datasets["forced"], datasets["continuum"]
    mask = np.abs(fo["param_phi"].values - phi) < PHI_MATCH
    if not mask.any():
        raise ValueError(f"fig3 phi: {phi!r} has no forced run; allowed: one of "
                         f"{sorted(set(fo['param_phi'].values.tolist()))}")
    pts = fo.isel(point=mask)
    phi_bulk = float(pts["phi_bulk"].mean())
    i_phi = int(np.argmin(np.abs(co["phi"].values - phi)))
    fig, axes = subplots(2, 2, figsize=(12, 9), sharex=True)
    points = swept_values(pts)
    keys = [tuple(sorted((k, str(v)) for k, v in p.items() if k not in NOT_A_VARIANT))
            for p in points]
    variants = list(dict.fromkeys(keys))
    plain = [i for i, k in enumerate(keys) if not k]
    reference = _reference_label(pts.isel(point=plain)) if plain else "reference"
    fitted = float(co["g_fitted"][i_phi])
    for col, comp in enumerate(("z", "x")):
        amp_ax, ph_ax = axes[0, col], axes[1, col]
        omega = co["omega_paper"].values[i_phi]
        for j, g in enumerate(co["g"].values):
            if not np.isfinite(co["amplitude"].values[i_phi, j]).any():
                continue  # no fitted g at this phi
            if g == "fitted":
                style = {"color": "C0", "lw": 5, "alpha": 0.3, "zorder": 1,
                         "label": f"model, fitted g = {fitted:.2g} (95 %: "
                                  f"{float(co['g_95_low'][i_phi]):.2g}-"
                                  f"{float(co['g_95_high'][i_phi]):.2g})"}
            else:
                style = {"color": "C0", "lw": 1.3, "zorder": 2,
                         "ls": LINESTYLES[j % len(LINESTYLES)], "label": f"model, g = {g}"}
            amp_ax.plot(omega, co["amplitude"].sel(component=comp).values[i_phi, j], **style)
            ph_ax.plot(*without_wraps(omega, co["phase"].sel(component=comp).values[i_phi, j]),
                       **{k: v for k, v in style.items() if k != "label"})
        for k, v in enumerate(variants):
            idx = [i for i, key in enumerate(keys) if key == v]
            p = pts.isel(point=idx)
            label = variant_label(points[idx[0]], float(p["kappa_n"].mean()), reference)
            kw = {"fmt": MARKERS[k % len(MARKERS)], "ms": 5, "capsize": 2,
                  "color": f"C{k + 1}", "mfc": "none", "zorder": 3}
            amp_ax.errorbar(p["omega_paper"].values, p[f"response_{comp}"].values,
                            yerr=p[f"response_{comp}_stderr"].values,
                            label=f"DEM, {label}", **kw)
            ph_ax.errorbar(p["omega_paper"].values, p[f"phase_{comp}"].values,
                           yerr=p[f"phase_{comp}_stderr"].values, **kw)
        panel = "a" if comp == "z" else "b"
        amp_ax.set_title(rf"({panel}) $\hat u_{comp}$, force along z, $\phi$ = {phi_bulk:.3f}")
        amp_ax.set_ylabel(rf"$|\hat u_{comp}| / F_z$  [$\sqrt{{\mathcal{{P}}/\rho}}$ per "
                          r"$\mathcal{P}/d$]")
        ph_ax.set_ylabel(rf"$\alpha_{comp}$ [rad]")
        ph_ax.axhline(0, color="0.6", lw=0.5)
        ph_ax.set_xlabel(r"$\omega\, d\sqrt{\rho/\mathcal{P}}$")
    # below the panels: panel a's curves and symbols name every panel's
    fig.tight_layout(rect=(0, 0.13, 1, 1))
    fig.legend(*axes[0, 0].get_legend_handles_labels(), fontsize=9, loc="lower center",
               ncol=2, frameon=False)
    save(fig, pdf, png, dpi, metadata_of({"forced": fo, "continuum": co}, "granwaves Fig. 3"))
