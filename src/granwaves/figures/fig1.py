"""Fig. 1: (a) the cell (a snapshot drawn to scale), (b) u_hat_z(t), (c) C(gamma_dot tau), one
curve per condition (the mean of its replicas), dashed where a replica's record failed the
stationarity check; the legend beside the axes, clear of the curves."""

from __future__ import annotations

import numpy as np
from matplotlib.collections import EllipseCollection

from granwaves.figures.common import metadata_of, save, subplots, tex_number

# Fig. 1c shows C over this many strain units (the paper's few oscillation periods).
LAG_SHOWN = 10.0


def _disks(ax, x, z, diameter, color):
    ax.add_collection(EllipseCollection(diameter, diameter, np.zeros_like(diameter),
                                        units="xy", offsets=np.column_stack([x, z]),
                                        offset_transform=ax.transData, facecolors=color,
                                        edgecolors="k", linewidths=0.2))


def draw(datasets, pdf: str, png: str, dpi: int = 150, **_) -> None:
    """Draw Fig. 1 from datasets["signals"] (snapshot, trace, autocorrelations) and
    datasets["spontaneous"] (which runs are replicas of one condition)."""
    s = datasets["signals"]
    fig, axes = subplots(1, 3, figsize=(15, 4.2),
                         gridspec_kw={"width_ratios": [1.1, 1.3, 1.3]})
    ax = axes[0]
    _disks(ax, s["grain_x"].values, s["grain_z"].values, s["grain_diameter"].values,
           "#9ecae1")
    _disks(ax, s["wall_x"].values, s["wall_z"].values, s["wall_diameter"].values, "0.45")
    length, gap = s.attrs["cell_length"], s.attrs["gap_height"]
    for z in (0.0, gap):
        ax.axhline(z, color="k", ls="--", lw=0.8)
    ax.set_xlim(0, length)
    ax.set_ylim(-1.5, gap + 1.5)
    ax.set_aspect("equal")
    ax.set_xlabel("x / d")
    ax.set_ylabel("z / d")
    ax.set_title(f"(a) cell, H = {gap:g} d, walls at z = 0, H (dashed)")

    ax = axes[1]
    ax.plot(s["trace_strain"].values, s["u_hat_z"].values, lw=0.7, color="k")
    ax.set_xlabel(r"$\dot\gamma t$")
    ax.set_ylabel(r"$\hat u_z / \sqrt{\mathcal{P}/\rho}$")
    ax.set_title(rf"(b) $\phi$ = {s.attrs['phi_bulk']:.3f}, I = "
                 f"{s.attrs['inertial_number']:.3f}")

    ax = axes[2]
    # one curve per condition: the mean C of its replicas (their kappa's mean in the label)
    sp = datasets.get("spontaneous")
    condition = (dict(zip(sp["run"].values, sp["run_condition"].values, strict=True))
                 if sp is not None else {})
    stationary = (dict(zip(sp["run"].values, sp["stationarity_passed"].values, strict=True))
                  if sp is not None and "stationarity_passed" in sp else {})
    runs = [str(r) for r in s["c_run"].values]
    groups: dict[str, list[int]] = {}
    for i, run in enumerate(runs):
        groups.setdefault(str(condition.get(run, run)), []).append(i)
    for idx in groups.values():
        failed = sum(1 for i in idx if not int(stationary.get(runs[i], 1)))
        label = (rf"$\kappa_n$ = {tex_number(float(s['c_kappa_n'][idx].mean()))}, "
                 rf"$\kappa_t$ = {tex_number(float(s['c_kappa_t'][idx].mean()))}, "
                 f"e = {float(s['c_restitution'][idx[0]]):g}"
                 + (f" ({len(idx)} replicas)" if len(idx) > 1 else "")
                 + (f"\n  {failed} of {len(idx)} not stationary (dashed)" if failed else ""))
        ax.plot(s["strain_lag"].values, s["autocorrelation"].values[idx].mean(axis=0), lw=1.2,
                ls="--" if failed else "-", label=label)
    ax.axhline(0, color="0.6", lw=0.5)
    ax.set_xlim(0, min(LAG_SHOWN, float(s["strain_lag"].values[-1])))
    ax.set_xlabel(r"$\dot\gamma \tau$")
    ax.set_ylabel(r"$\mathcal{C}(\dot\gamma\tau)$")
    ax.set_title("(c) autocorrelation of $\\hat u_z$")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, frameon=False)
    fig.tight_layout()
    save(fig, pdf, png, dpi, metadata_of({"signals": s}, "granwaves Fig. 1"))
