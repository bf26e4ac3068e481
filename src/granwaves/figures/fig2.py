"""Fig. 2: (a) omega_0/gamma_dot versus phi_c - phi, each condition's replicas pooled, with
the model at each condition's own state (omega_0 of the same fit applied to the model's
spectrum), the model's no-free-parameter lines and a -3/2 slope; insets D(omega) at the
lowest and highest phi; (b) P/(rho d^2 gamma_dot^2) versus phi with the fit of f(phi)."""

from __future__ import annotations

import numpy as np
from matplotlib.ticker import MaxNLocator

from granwaves.datasets.conditions import in_condition_group
from granwaves.figures.common import INSET_FONT, metadata_of, plain_log_axis, save, subplots

INSET_POSITIONS = ([0.50, 0.62, 0.21, 0.3], [0.78, 0.62, 0.21, 0.3])


def _pooled(ds, name):
    return ds[f"pooled_{name}"].values, ds[f"pooled_{name}_stderr"].values


def _insets(ax, sg, sel, order):
    """D(omega) of the first replica of the lowest- and highest-phi conditions."""
    runs = sg["run"].values.tolist()
    for pos, c in zip(INSET_POSITIONS, order[[0, -1]], strict=True):
        first = str(sel["condition_runs"].values[c]).split(", ")[0]
        if first not in runs:
            continue
        idx = runs.index(first)
        inset = ax.inset_axes(pos)
        # D in units of 10^k, so that the ticks read plainly (no offset text)
        k = int(np.floor(np.log10(np.nanmax(sg["psd"].values[idx]))))
        inset.plot(sg["frequency"].values, sg["psd"].values[idx] / 10.0**k, "k-", lw=0.8,
                   label="PSD")
        inset.plot(sg["frequency"].values, sg["psd_gaussian_fit"].values[idx] / 10.0**k, ":",
                   color="0.4", lw=1.2, label="Gaussian fit")
        omega0 = float(sel["pooled_omega0_over_shear_rate"].values[c])
        inset.set_xlim(0, 3 * omega0 if np.isfinite(omega0) else None)
        inset.xaxis.set_major_locator(MaxNLocator(3))
        inset.yaxis.set_major_locator(MaxNLocator(3))
        inset.tick_params(labelsize=INSET_FONT - 1)
        inset.set_title(rf"$\phi$ = {float(sel['pooled_phi_bulk'][c]):.3f}",
                        fontsize=INSET_FONT)
        inset.set_xlabel(r"$\omega/\dot\gamma$", fontsize=INSET_FONT, labelpad=1)
        scale = "" if k == 0 else rf"$10^{{{k}}}\,$"
        inset.set_ylabel(rf"$D$ [{scale}$d^2\dot\gamma$]", fontsize=INSET_FONT, labelpad=1)


def draw(datasets, pdf: str, png: str, dpi: int = 150, group: str = "phi_scan", **_) -> None:
    """Draw Fig. 2 from spontaneous, rheology, continuum and signals datasets."""
    sp, rh, co, sg = (datasets[k] for k in ("spontaneous", "rheology", "continuum",
                                            "signals"))
    keep = in_condition_group(sp, rh.attrs.get("fitted_group", group))
    sel, model = sp.isel(condition=keep), co.isel(condition=keep)
    phi_c = float(rh["phi_c"])
    phi, phi_err = _pooled(sel, "phi_bulk")
    x = phi_c - phi
    y, yerr = _pooled(sel, "omega0_over_shear_rate")
    fig, (ax, bx) = subplots(1, 2, figsize=(12, 5))
    stationary = sel["condition_stationary"].values.astype(bool)
    for k, label, face in ((stationary, r"DEM $\omega_0$ (damped-oscillator fit), replicas "
                                        "pooled", "k"),
                           (~stationary, "DEM, no stationary replica (not fitted)", "none")):
        if k.any():
            ax.errorbar(x[k], y[k], xerr=phi_err[k], yerr=yerr[k], fmt="o", color="k",
                        ms=5, capsize=2, mfc=face, label=label)
    m, merr = (model[f"model_omega0_pooled{s}"].values for s in ("", "_stderr"))
    ax.errorbar(x, m, yerr=merr, fmt="s", color="C1", mfc="none", ms=6, capsize=2,
                label=rf"model $\omega_0$ at each condition's state ($g$ = "
                      f"{co.attrs.get('model_g', np.nan):g})")
    ax.plot(co["phi_c_minus_phi"].values, co["omega_resonance"].values, "-", color="C0",
            label="model phase zero (forced; no free parameter)")
    ax.plot(co["phi_c_minus_phi"].values, co["omega_1"].values, "--", color="C0", lw=0.8,
            label=r"$\pi c/H$, $c = \dot\gamma d\sqrt{f'}$")
    ok = (x > 0) & np.isfinite(y)
    anchor = np.exp(np.mean(np.log(y[ok]) + 1.5 * np.log(x[ok])))
    xs = np.geomspace(x[ok].min(), x[ok].max(), 10)
    ax.plot(xs, anchor * xs**-1.5, ":", color="0.4", label="slope -3/2")
    ax.set_xscale("log")
    ax.set_yscale("log")
    plain_log_axis(ax.xaxis, subs=(1.0, 2.0, 3.0, 5.0))
    plain_log_axis(ax.yaxis, subs=(1.0, 2.0, 3.0, 5.0))
    ax.set_xlabel(rf"$\phi_c - \phi$ ($\phi_c$ = {phi_c:.4f} fitted, $\phi$ bulk)")
    ax.set_ylabel(r"$\omega_0 / \dot\gamma$ (bulk shear rate)")
    expo, err = float(rh["omega_star_exponent"]), float(rh["omega_star_exponent_stderr"])
    ax.set_title(f"(a) exponent {expo:.2f} ± {err:.2f} "
                 f"(χ²/dof {float(rh['omega_fit_chi2_per_dof']):.2g})"
                 if np.isfinite(expo) else "(a) exponent not identifiable from these runs")
    ax.legend(loc="lower left", fontsize=8)
    _insets(ax, sg, sel, np.argsort(phi))

    f, ferr = _pooled(sel, "reduced_pressure")
    bx.errorbar(phi, f, xerr=phi_err, yerr=ferr, fmt="o", color="k", capsize=2,
                label="DEM, replicas pooled")
    if "f_fit" in rh:
        bx.plot(rh["phi_grid"].values, rh["f_fit"].values, "-", color="C0",
                label=rf"$b^2/(\phi_c-\phi)^2$, b = {float(rh['b']):.3f}, "
                      rf"$\phi_c$ = {phi_c:.4f}")
    bx.set_yscale("log")
    plain_log_axis(bx.yaxis)
    bx.set_xlabel(r"$\phi$ (measured bulk)")
    bx.set_ylabel(r"$\mathcal{P} / (\rho d^2 \dot\gamma^2)$ (bulk shear rate)")
    bx.set_title(f"(b) pressure scaling (χ²/dof {float(rh['pressure_fit_chi2_per_dof']):.2g})")
    bx.legend()
    fig.tight_layout()
    save(fig, pdf, png, dpi, metadata_of({"rheology": rh, "continuum": co},
                                         "granwaves Fig. 2"))
