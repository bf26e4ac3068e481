"""Fig. 4: the dispersion relation over modes sin(n pi z / H), measured and modelled.

(a) omega_0 / gamma_dot and (b) Q of modes n = 1..n_modes of u_hat_z (damped-oscillator fit,
replicas pooled) against k_n H / pi = n, at each phi of the scan, with the continuum model's
forced resonance of each mode (uniform base state at the replicas' phi_bulk, for each g, the
fitted g included: NaN, so not drawn, outside its fitted phi range) and, where the dataset
holds it, the free modes of the model on the measured base state (wall layers and slip),
for the first g (the paper's) and the fitted g; (c), (d) the same against k_n d for the
conditions run at two gaps (H = 40 d and 80 d), where a dispersion relation of the bulk puts
both gaps on one curve. From dispersion.nc only.
"""

from __future__ import annotations

import json

import matplotlib.lines as mlines
import numpy as np
from matplotlib.ticker import LogLocator, NullFormatter, ScalarFormatter

from granwaves.figures.common import metadata_of, save, subplots

G_STYLES = ("-", "--", ":", "-.")
BASE_STATE_MARKERS = ("D", "v")   # the first g, the fitted g


def _base_state_g(ds) -> list[int]:
    """The g drawn on the measured base state: the first (the paper's g) and the fitted."""
    labels = list(ds["g"].values)
    return [0] + ([labels.index("fitted")] if "fitted" in labels[1:] else [])


def _phi_of(ds, c: int) -> float:
    return float(json.loads(str(ds["condition_swept_values"].values[c])).get("phi", np.nan))


def _scan_conditions(ds) -> list[int]:
    """The conditions of the phi scan at its gap (the smallest gap of the scan group)."""
    group = ds.attrs.get("scan_group", "")
    in_scan = [c for c in range(ds.sizes["condition"])
               if group in str(ds["condition_group"].values[c]).split(",")] \
        or list(range(ds.sizes["condition"]))
    gap = min(float(ds["condition_gap_height"].values[c]) for c in in_scan)
    scan = [c for c in in_scan if float(ds["condition_gap_height"].values[c]) == gap]
    return sorted(scan, key=lambda c: float(ds["condition_phi_bulk"].values[c]))


def _gap_pairs(ds, scan: list[int]) -> list[tuple[int, int]]:
    """(scan condition, condition at another gap) with the same target phi."""
    pairs = []
    scan_gap = float(ds["condition_gap_height"].values[scan[0]])
    for c in range(ds.sizes["condition"]):
        if float(ds["condition_gap_height"].values[c]) == scan_gap:
            continue
        same = [s for s in scan if _phi_of(ds, s) == _phi_of(ds, c)]
        if same:
            pairs.append((same[0], c))
    return pairs


def _g_label(ds, j: int) -> str:
    label = str(ds["g"].values[j])
    value = float(ds["g_value"].values[j])
    if label != "fitted":
        return f"g = {value:g}"
    if np.isfinite(value):
        return f"g fitted = {value:.2g}"
    return "fitted g at each condition's phi (interpolated; none outside the fits' phi range)"


def _draw_condition(axes, ds, c, x, colour, marker, filled, label):
    """DEM points (u_hat_z, pooled) and the model lines of condition c on (omega, Q) axes."""
    z = list(ds["component"].values).index("z")
    for ax, name in zip(axes, ("omega0", "quality"), strict=True):
        y = ds[f"pooled_{name}"].values[c, :, z]
        err = ds[f"pooled_{name}_stderr"].values[c, :, z]
        ax.errorbar(x, y, yerr=err, fmt=marker, color=colour, ms=5, capsize=2,
                    mfc=colour if filled else "none", label=label, zorder=3)
        for j in range(ds.sizes["g"]):
            ax.plot(x, ds[f"condition_model_{name}"].values[c, :, j],
                    linestyle=G_STYLES[j % len(G_STYLES)], color=colour, lw=0.9)
        base = f"condition_base_state_{name}"
        if base in ds:
            for k, j in enumerate(_base_state_g(ds)):
                ax.plot(x, ds[base].values[c, :, j], linestyle=G_STYLES[j % len(G_STYLES)],
                        marker=BASE_STATE_MARKERS[k], ms=4, mfc="white", color=colour,
                        lw=0.5, zorder=2)


def _style_legend(ds) -> list:
    handles = [mlines.Line2D([], [], color="k", linestyle=G_STYLES[j % len(G_STYLES)], lw=0.9,
                             label=f"model, uniform, forced resonance, {_g_label(ds, j)}")
               for j in range(ds.sizes["g"])]
    if "condition_base_state_omega0" in ds:
        handles += [mlines.Line2D([], [], color="k", linestyle=G_STYLES[j % len(G_STYLES)],
                                  marker=BASE_STATE_MARKERS[k], ms=4, mfc="white", lw=0.5,
                                  label="model, measured base state (wall layers, slip), "
                                        f"free modes, {_g_label(ds, j)}")
                    for k, j in enumerate(_base_state_g(ds))]
    return handles


def draw(datasets, pdf: str, png: str, dpi: int = 150, **_) -> None:
    """Draw Fig. 4 from the dispersion dataset."""
    ds = datasets["dispersion"]
    modes = ds["mode"].values.astype(float)
    scan = _scan_conditions(ds)
    pairs = _gap_pairs(ds, scan)
    fig, axes = subplots(2, 2, figsize=(11, 8.5))
    (ax, bx), (cx, dx) = axes
    phis = [float(ds["condition_phi_bulk"].values[c]) for c in scan]
    cmap = _colours(phis)
    for c, phi in zip(scan, phis, strict=True):
        _draw_condition((ax, bx), ds, c, modes, cmap(phi), "o", True,
                        rf"DEM, $\phi$ = {phi:.3f}")
    for s, w in pairs:
        for c, marker, filled in ((s, "o", True), (w, "s", False)):
            gap = float(ds["condition_gap_height"].values[c])
            phi = float(ds["condition_phi_bulk"].values[c])
            _draw_condition((cx, dx), ds, c, modes * np.pi / gap, cmap(phi), marker, filled,
                            rf"DEM, H = {gap:g} d, $\phi$ = {phi:.3f}")
    gap = float(ds["condition_gap_height"].values[scan[0]])
    for axis in (ax, bx):
        axis.set_xlabel(r"$k_n H / \pi = n$" + f"  (H = {gap:g} d)")
        axis.set_xticks(modes)
    for axis in (cx, dx):
        axis.set_xlabel(r"$k_n d = n \pi d / H$")
        if not pairs:
            axis.text(0.5, 0.5, "no condition of this study at a second gap",
                      transform=axis.transAxes, ha="center", va="center", fontsize=9)
    for axis in (ax, cx):
        axis.set_yscale("log")
        axis.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
        axis.yaxis.set_major_formatter(ScalarFormatter())
        axis.yaxis.set_minor_formatter(NullFormatter())
        axis.set_ylabel(r"$\omega_0 / \dot\gamma$ (bulk shear rate)")
    for axis in (bx, dx):
        axis.set_ylabel(r"quality factor $Q$")
        axis.axhline(0.5, color="0.6", lw=0.6)
    ax.set_title(r"(a) mode frequencies, damped-oscillator fit of $\hat u_z$", fontsize=9)
    bx.set_title(r"(b) quality factors ($Q < 1/2$: overdamped, not shown)", fontsize=9)
    cx.set_title("(c) two gaps: frequency against the wavenumber", fontsize=9)
    dx.set_title("(d) two gaps: quality factor against the wavenumber", fontsize=9)
    ax.legend(fontsize=6, loc="upper left")
    if pairs:
        cx.legend(fontsize=6, loc="upper left")
    styles = _style_legend(ds)
    fig.legend(handles=styles, fontsize=7, loc="lower center", frameon=False)
    fig.suptitle(r"Errors: replicas pooled (standard error). Model, uniform: forced resonance "
                 r"of $\sin(n\pi z/H)$ between the walls, at the replicas' bulk $\phi$"
                 + (r"; on the measured base state: $|\omega|$ and $|\omega| / 2\,"
                    r"\mathrm{Im}\,\omega$ of the free modes"
                    if "condition_base_state_omega0" in ds else ""), fontsize=8)
    fig.tight_layout(rect=(0, 0.018 * len(styles) + 0.005, 1, 1))
    save(fig, pdf, png, dpi, metadata_of({"dispersion": ds}, "granwaves Fig. 4"))


def _colours(phis):
    import matplotlib

    lo, hi = (min(phis), max(phis)) if phis else (0.0, 1.0)
    span = hi - lo or 1.0
    cmap = matplotlib.colormaps["viridis"]
    return lambda phi: cmap(0.85 * (phi - lo) / span)
