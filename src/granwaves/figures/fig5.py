"""Fig. 5: the bulk without walls, for a talk.

(a) omega_0 / gamma_dot and (b) Q of the Lees-Edwards cell's modes (u_hat_z, both
quadratures, replicas pooled, with their errors) against k_n d = 2 pi n d / L_z at every phi,
beside the periodic model's free mode at the first g of bulk.nc (the paper's g = 2: no free
parameter) at each condition's phi, and the wall cell's modes at k_n d = n pi d / H from
dispersion.nc (its phi scan; open squares), coloured by phi on one scale. (c) omega_0(k_1) /
gamma_dot of every Lees-Edwards run against phi_c - phi (phi_c of the rheology fit), with the
power law fitted to the stationary runs (bulk.nc's bulk_exponent, its chi^2/dof in the
title); runs that failed the stationarity check drawn open. Only the bulk's phi scan is
drawn (bulk.nc's scan_group: its variants at one phi are in the tables, not here).
"""

from __future__ import annotations

import numpy as np
from matplotlib import ticker

from granwaves.datasets.conditions import in_condition_group, in_group
from granwaves.datasets.labels import number
from granwaves.figures.common import metadata_of, plain_log_axis, save, subplots
from granwaves.figures.fig4 import phi_colours, scan_conditions


def _wall_modes(axes, dispersion, colour) -> None:
    """The wall cell's pooled u_hat_z modes at k_n = n pi / H, one marker set per condition
    of its phi scan."""
    z = list(dispersion["component"].values).index("z")
    modes = dispersion["mode"].values.astype(float)
    for c in scan_conditions(dispersion):
        phi = float(dispersion["condition_phi_bulk"].values[c])
        k = modes * np.pi / float(dispersion["condition_gap_height"].values[c])
        for ax, name in zip(axes, ("omega0", "quality"), strict=True):
            ax.errorbar(k, dispersion[f"pooled_{name}"].values[c, :, z],
                        yerr=dispersion[f"pooled_{name}_stderr"].values[c, :, z], fmt="s",
                        color=colour(phi), mfc="none", ms=6, capsize=2, zorder=2,
                        label=rf"walls, $\phi$ = {phi:.3f}")


def _scan(bulk) -> tuple[np.ndarray, np.ndarray]:
    """Masks [condition] and [run] of the bulk's phi scan (scan_group; all where empty)."""
    group = bulk.attrs.get("scan_group", "")
    if not group:
        return np.ones(bulk.sizes["condition"], bool), np.ones(bulk.sizes["run"], bool)
    return in_condition_group(bulk, group), in_group(bulk["group"].values, group)


def _bulk_modes(axes, bulk, colour) -> None:
    z = list(bulk["component"].values).index("z")
    k_curve = bulk["curve_wavenumber"].values
    g_label = f"g = {float(bulk['g_value'].values[0]):g}"
    in_scan = _scan(bulk)[0]
    for c in np.argsort(bulk["condition_phi_bulk"].values):
        if not in_scan[c]:
            continue
        phi = float(bulk["condition_phi_bulk"].values[c])
        k = 2 * np.pi * bulk["mode"].values / float(bulk["condition_gap_height"].values[c])
        filled = bool(bulk["condition_stationary"].values[c])
        for ax, name in zip(axes, ("omega0", "quality"), strict=True):
            ax.errorbar(k, bulk[f"pooled_{name}"].values[c, :, z],
                        yerr=bulk[f"pooled_{name}_stderr"].values[c, :, z], fmt="o",
                        color=colour(phi), mfc=colour(phi) if filled else "none", ms=7,
                        capsize=2, zorder=3, label=rf"bulk, $\phi$ = {phi:.3f}")
            ax.plot(k_curve, bulk[f"condition_curve_{name}"].values[c, 0], "-",
                    color=colour(phi), lw=1.3, zorder=1,
                    label=rf"model, {g_label}, $\phi$ = {phi:.3f}")


def _exponent_panel(ax, bulk, colour) -> None:
    z = list(bulk["component"].values).index("z")
    phi_c = float(bulk.attrs["rheology_phi_c"])
    x = phi_c - bulk["phi_bulk"].values
    y = bulk["omega0"].values[:, 0, z]
    err = bulk["omega0_stderr"].values[:, 0, z]
    ok = bulk["stationarity_passed"].values.astype(bool)
    in_scan = _scan(bulk)[1]
    for sel, filled, label in ((ok & in_scan, True, "run (stationary)"),
                               (~ok & in_scan, False, "run (not stationary)")):
        if sel.any():
            ax.errorbar(x[sel], y[sel], yerr=err[sel], fmt="o", ms=6, capsize=2, color="k",
                        mfc="k" if filled else "none", label=label, zorder=3)
    expo, expo_err = float(bulk["bulk_exponent"]), float(bulk["bulk_exponent_stderr"])
    if np.isfinite(expo):
        grid = np.geomspace(np.nanmin(x), np.nanmax(x), 50)
        ax.plot(grid, float(bulk["bulk_prefactor"]) * grid**expo, "-", color="C3", lw=1.3,
                label=rf"fit: $\propto (\phi_c - \phi)^{{{expo:.2f}}}$")
        ax.set_title(rf"(c) bulk exponent {expo:.2f} $\pm$ {expo_err:.2f}, "
                     rf"$\chi^2$/dof = {number(float(bulk['bulk_exponent_chi2_per_dof']))}",
                     fontsize=10)
    else:
        ax.set_title("(c) bulk exponent: no fit (" + bulk.attrs["bulk_exponent_message"][:60]
                     + ")", fontsize=9)
    ax.set_xscale("log")
    ax.set_yscale("log")
    for axis in (ax.xaxis, ax.yaxis):  # a range of less than a decade: every digit labelled
        axis.set_major_locator(ticker.LogLocator(subs=(1, 1.5, 2, 3, 4, 5, 6, 7, 8, 9)))
        axis.set_major_formatter(ticker.FormatStrFormatter("%g"))
        axis.set_minor_formatter(ticker.NullFormatter())
    ax.set_xlabel(rf"$\phi_c - \phi$  ($\phi_c$ = {phi_c:.4f}, rheology fit)")
    ax.set_ylabel(r"$\omega_0(k_1) / \dot\gamma$")
    ax.legend(fontsize=9, frameon=False)


def draw(datasets, pdf: str, png: str, dpi: int = 150, **_) -> None:
    """Draw Fig. 5 from bulk.nc and (for the wall cell's modes) dispersion.nc."""
    bulk = datasets["bulk"]
    dispersion = datasets.get("dispersion")
    phis = list(bulk["condition_phi_bulk"].values[_scan(bulk)[0]])
    if dispersion is not None:
        phis += [float(dispersion["condition_phi_bulk"].values[c])
                 for c in scan_conditions(dispersion)]
    colour = phi_colours(phis)
    fig, axes = subplots(1, 3, figsize=(18, 5.2))
    _bulk_modes(axes[:2], bulk, colour)
    if dispersion is not None:
        _wall_modes(axes[:2], dispersion, colour)
    g = float(bulk["g_value"].values[0])
    axes[0].set_title(f"(a) mode frequencies; lines: periodic model, g = {g:g} (no free "
                      "parameter)", fontsize=10)
    axes[1].set_title("(b) quality factors; filled: Lees-Edwards (bulk), open squares: wall "
                      "cell", fontsize=10)
    for ax in axes[:2]:
        ax.set_xscale("log")
        plain_log_axis(ax.xaxis)
        ax.set_xlabel(r"$k d$  (bulk: $2\pi n d / L_z$; walls: $n \pi d / H$)")
    axes[0].set_yscale("log")
    plain_log_axis(axes[0].yaxis)
    axes[0].set_ylabel(r"$\omega_0 / \dot\gamma$")
    axes[1].set_ylabel(r"quality factor $Q$")
    axes[1].axhline(0.5, color="0.6", lw=0.6)
    _exponent_panel(axes[2], bulk, colour)
    handles, labels = axes[1].get_legend_handles_labels()
    keep = [i for i, label in enumerate(labels) if not label.startswith("model")]
    axes[1].legend([handles[i] for i in keep], [labels[i] for i in keep], fontsize=8,
                   frameon=False, loc="upper right",
                   title="errors: replicas pooled (s.e.)", title_fontsize=8)
    fig.tight_layout()
    save(fig, pdf, png, dpi, metadata_of({"bulk": bulk}, "granwaves Fig. 5"))
