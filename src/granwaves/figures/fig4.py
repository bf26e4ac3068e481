"""Fig. 4: the dispersion relation over modes sin(n pi z / H), measured and modelled, one model
reading per panel (its title names it), for a talk.

(a) omega_0 / gamma_dot and (b) Q of modes n = 1..n_modes of u_hat_z (damped-oscillator fit,
replicas pooled) against k_n H / pi = n at each phi of the scan, beside the continuum model's
forced resonance of each mode on the uniform state at the replicas' phi_bulk for the first g
(the paper's); (c), (d) the same beside the free modes of the model on the measured base
state (wall layers and slip), first g, where the dataset holds it (else the uniform model at
the fitted g); (e), (f) that reading against k_n d for the conditions run at two gaps
(H = 40 d and 80 d), where a dispersion relation of the bulk puts both gaps on one curve.
The other g of dispersion.nc are in the dataset and in the comparison table, not drawn.
Conditions with a replica whose record failed the stationarity check (spontaneous.nc) are
marked in the legend, drawn open where no replica passed.
"""

from __future__ import annotations

import json

import matplotlib.lines as mlines
import numpy as np

from granwaves.figures.common import metadata_of, plain_log_axis, save, subplots


def _phi_of(ds, c: int) -> float:
    return float(json.loads(str(ds["condition_swept_values"].values[c])).get("phi", np.nan))


def scan_conditions(ds) -> list[int]:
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
        return f"fitted g = {value:.2g}"
    return "g fitted at each condition's phi (none outside the fits' phi range)"


def readings(ds) -> list[tuple[str, int, str]]:
    """The model readings drawn, one per row of panels: (variable prefix, g index, title).
    The uniform model at the first g; the measured base state at the first g where the
    dataset holds it, else the uniform model at the fitted g."""
    first = ("condition_model_", 0, f"uniform state, forced resonance, {_g_label(ds, 0)}")
    if "condition_base_state_omega0" in ds:
        return [first, ("condition_base_state_", 0, "measured base state (wall layers, "
                                                    f"slip), free modes, {_g_label(ds, 0)}")]
    labels = list(ds["g"].values)
    if "fitted" in labels:
        j = labels.index("fitted")
        return [first, ("condition_model_", j, "uniform state, forced resonance, "
                                               f"{_g_label(ds, j)}")]
    return [first]


def stationarity_notes(ds, spontaneous) -> dict[int, tuple[str, bool]]:
    """{condition index: (legend note, drawn filled)} of the conditions with a replica whose
    record failed the stationarity check (spontaneous.nc's stationarity_passed); empty
    without spontaneous.nc."""
    if spontaneous is None or "stationarity_passed" not in spontaneous:
        return {}
    passed: dict[str, list[int]] = {}
    for cond, ok in zip(spontaneous["run_condition"].values,
                        spontaneous["stationarity_passed"].values, strict=True):
        passed.setdefault(str(cond), []).append(int(ok))
    notes = {}
    for c, cond in enumerate(ds["condition"].values):
        flags = passed.get(str(cond), [])
        if flags and not all(flags):
            notes[c] = ((" (no replica stationary)", False) if not any(flags) else
                        (f" ({sum(flags)} of {len(flags)} stationary)", True))
    return notes


def _draw_condition(axes, ds, c, x, colour, marker, filled, label, reading):
    """DEM points (u_hat_z, pooled) and one model reading of condition c on (omega, Q)
    axes."""
    prefix, j, _ = reading
    z = list(ds["component"].values).index("z")
    for ax, name in zip(axes, ("omega0", "quality"), strict=True):
        y = ds[f"pooled_{name}"].values[c, :, z]
        err = ds[f"pooled_{name}_stderr"].values[c, :, z]
        ax.errorbar(x, y, yerr=err, fmt=marker, color=colour, ms=6, capsize=2,
                    mfc=colour if filled else "none", label=label, zorder=3)
        ax.plot(x, ds[f"{prefix}{name}"].values[c, :, j], "-", color=colour, lw=1.2, zorder=2)


def _model_handle():
    return mlines.Line2D([], [], color="k", lw=1.2, label="model (as titled), in the\n"
                                                         "colour of its condition")


def draw(datasets, pdf: str, png: str, dpi: int = 150, **_) -> None:
    """Draw Fig. 4 from the dispersion dataset (and spontaneous.nc, if given, for the
    stationarity marks)."""
    ds = datasets["dispersion"]
    notes = stationarity_notes(ds, datasets.get("spontaneous"))
    modes = ds["mode"].values.astype(float)
    scan = scan_conditions(ds)
    pairs = _gap_pairs(ds, scan)
    rows = readings(ds)
    fig, axes = subplots(len(rows) + 1, 2, figsize=(15, 4.2 * (len(rows) + 1)), squeeze=False)
    phis = [float(ds["condition_phi_bulk"].values[c]) for c in scan]
    cmap = phi_colours(phis)
    letters = iter("abcdefgh")
    gap = float(ds["condition_gap_height"].values[scan[0]])
    for row, reading in zip(axes[:-1], rows, strict=True):
        for c, phi in zip(scan, phis, strict=True):
            note, filled = notes.get(c, ("", True))
            _draw_condition(row, ds, c, modes, cmap(phi), "o", filled,
                            rf"DEM, $\phi$ = {phi:.3f}{note}", reading)
        for axis, what in zip(row, ("mode frequencies", "quality factors"), strict=True):
            axis.set_title(f"({next(letters)}) {what}\nmodel: {reading[2]}", fontsize=10)
            axis.set_xlabel(r"$k_n H / \pi = n$" + f"  (H = {gap:g} d)")
            axis.set_xticks(modes)
    two_gaps = axes[-1]
    for s, w in pairs:
        for c, marker in ((s, "o"), (w, "s")):
            g_c = float(ds["condition_gap_height"].values[c])
            phi = float(ds["condition_phi_bulk"].values[c])
            note, filled = notes.get(c, ("", True))
            _draw_condition(two_gaps, ds, c, modes * np.pi / g_c, cmap(phi), marker, filled,
                            rf"DEM, H = {g_c:g} d, $\phi$ = {phi:.3f}{note}", rows[-1])
    for axis, what in zip(two_gaps, ("two gaps: frequency", "two gaps: quality factor"),
                          strict=True):
        axis.set_title(f"({next(letters)}) {what}\nmodel: {rows[-1][2]}", fontsize=10)
        axis.set_xlabel(r"$k_n d = n \pi d / H$")
        if not pairs:
            axis.text(0.5, 0.5, "no condition of this study at a second gap",
                      transform=axis.transAxes, ha="center", va="center", fontsize=9)
    for axis in axes[:, 0]:
        axis.set_yscale("log")
        plain_log_axis(axis.yaxis)
        axis.set_ylabel(r"$\omega_0 / \dot\gamma$ (bulk shear rate)")
    for axis in axes[:, 1]:
        axis.set_ylabel(r"quality factor $Q$")
        axis.axhline(0.5, color="0.6", lw=0.6)
        axis.text(0.01, 0.5, "Q = 1/2", transform=axis.get_yaxis_transform(), ha="left",
                  va="bottom", fontsize=8, color="0.4")
    fig.tight_layout(rect=(0, 0, 0.74, 1))
    for axis in (axes[0, 1], axes[-1, 1]):
        if axis is axes[-1, 1] and not pairs:
            continue
        source = axes[0, 0] if axis is axes[0, 1] else axes[-1, 0]
        handles, labels = source.get_legend_handles_labels()
        axis.legend([*handles, _model_handle()], [*labels, _model_handle().get_label()],
                    loc="upper left", bbox_to_anchor=(1.03, 1.0), fontsize=9, frameon=False,
                    title="errors: replicas pooled (s.e.);\nopen: no stationary replica",
                    title_fontsize=9)
    save(fig, pdf, png, dpi, metadata_of({"dispersion": ds}, "granwaves Fig. 4"))


def phi_colours(phis):
    import matplotlib

    lo, hi = (min(phis), max(phis)) if phis else (0.0, 1.0)
    span = hi - lo or 1.0
    cmap = matplotlib.colormaps["viridis"]
    return lambda phi: cmap(0.85 * (phi - lo) / span)
