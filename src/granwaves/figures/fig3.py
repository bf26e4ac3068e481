"""Fig. 3: amplitude and phase of the z (a) and x (b) responses versus omega; symbols per
(e, kn, forcing amplitude) variant, lines for the model with g = 2 (solid), g = 0 (dotted)
and the fitted g (dashed)."""

from __future__ import annotations

import numpy as np

from granwaves.datasets.cf import swept_values
from granwaves.figures.common import metadata_of, save, subplots
from granwaves.points import PAIR_SEP, canonical

MARKERS = "osD^v<>phX*"
LINESTYLES = ("-", ":", "-.", "--")
# A forced run belongs to Fig. 3 if its target phi is within this of the figure's phi.
PHI_MATCH = 1e-6


def _variant(point: dict) -> str:
    """The run's swept values but its tones and phi: what tells the symbols apart."""
    keep = [f"{k}{PAIR_SEP}{canonical(v, k)}" for k, v in sorted(point.items())
            if k not in ("omega_ratio", "phi")]
    return ", ".join(keep) or "reference"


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
    fig, axes = subplots(2, 2, figsize=(11, 7.5), sharex=True)
    labels = np.array([_variant(p) for p in swept_values(pts)])
    variants = sorted(set(labels))
    for col, comp in enumerate(("z", "x")):
        amp_ax, ph_ax = axes[0, col], axes[1, col]
        for j, g in enumerate(co["g"].values):
            if not np.isfinite(co["amplitude"].values[i_phi, j]).any():
                continue  # no fitted g at this phi (too few DEM points near resonance)
            style = LINESTYLES[j % len(LINESTYLES)] if g != "fitted" else "--"
            label = f"model g = {g}" if g != "fitted" else \
                f"model g fitted = {float(co['g_fitted'][i_phi]):.2f}"
            omega = co["omega_paper"].values[i_phi]
            amp_ax.plot(omega, co["amplitude"].sel(component=comp).values[i_phi, j], style,
                        color="C0", label=label)
            ph_ax.plot(omega, co["phase"].sel(component=comp).values[i_phi, j], style,
                       color="C0")
        for k, v in enumerate(variants):
            p = pts.isel(point=labels == v)
            kw = {"fmt": MARKERS[k % len(MARKERS)], "ms": 5, "capsize": 2,
                  "color": f"C{k + 1}", "mfc": "none"}
            amp_ax.errorbar(p["omega_paper"].values, p[f"response_{comp}"].values,
                            yerr=p[f"response_{comp}_stderr"].values, label=f"DEM {v}", **kw)
            ph_ax.errorbar(p["omega_paper"].values, p[f"phase_{comp}"].values,
                           yerr=p[f"phase_{comp}_stderr"].values, **kw)
        panel = "a" if comp == "z" else "b"
        amp_ax.set_title(rf"({panel}) $\hat u_{comp}$, force along z, $\phi$ = {phi_bulk:.3f}",
                         fontsize=9)
        amp_ax.set_ylabel(rf"$|\hat u_{comp}| / F_z$  [$\sqrt{{\mathcal{{P}}/\rho}}$ per "
                          r"$\mathcal{P}/d$]")
        ph_ax.set_ylabel(rf"$\alpha_{comp}$ [rad]")
        ph_ax.axhline(0, color="0.6", lw=0.5)
        ph_ax.set_xlabel(r"$\omega\, d\sqrt{\rho/\mathcal{P}}$")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    save(fig, pdf, png, dpi, metadata_of({"forced": fo, "continuum": co}, "granwaves Fig. 3"))
