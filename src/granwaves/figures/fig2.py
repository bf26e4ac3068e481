"""Fig. 2: (a) omega*/gamma_dot versus phi_c - phi with the model's no-free-parameter line
and a -3/2 slope, insets D(omega) with its Gaussian fit; (b) P/(rho d^2 gamma_dot^2)
versus phi with the fit of f(phi)."""

from __future__ import annotations

import numpy as np

from granwaves.datasets.cf import in_group
from granwaves.figures.common import metadata_of, save, subplots
from granwaves.runfile import ESTIMATOR_BY_NAME


def draw(datasets, pdf: str, png: str, dpi: int = 150, group: str = "phi_scan", **_) -> None:
    """Draw Fig. 2 from spontaneous, rheology, continuum and signals datasets."""
    sp, rh, co, sg = (datasets[k] for k in ("spontaneous", "rheology", "continuum",
                                            "signals"))
    runs = sp.isel(run=in_group(sp, rh.attrs.get("fitted_group", group)))
    phi_c = float(rh["phi_c"])
    x = phi_c - runs["phi_bulk"].values
    y, yerr = runs["omega_star"].values, runs["omega_star_stderr"].values
    fig, (ax, bx) = subplots(1, 2, figsize=(11, 4.5))
    chosen = sp["omega_star"].attrs.get("estimator", "")
    used = runs["omega_star_estimator"].values
    for name in dict.fromkeys(used):  # the chosen estimator filled, stand-ins open
        k = used == name
        label = ESTIMATOR_BY_NAME[name].label
        ax.errorbar(x[k], y[k], yerr=yerr[k], fmt="o", color="k", ms=5, capsize=2,
                    mfc="k" if name == chosen else "none",
                    label=rf"DEM $\omega^*$ ({label})" if name == chosen else
                    rf"DEM, {label} ({ESTIMATOR_BY_NAME[chosen].label} undefined: "
                    "overdamped peak)")
    ax.plot(co["phi_c_minus_phi"].values, co["omega_resonance"].values, "-", color="C0",
            label="model resonance (forced, phase zero; no free parameter)")
    ax.plot(co["phi_c_minus_phi"].values, co["omega_1"].values, "--", color="C0", lw=0.8,
            label=r"$\pi c/H$, $c = \dot\gamma d\sqrt{f'}$")
    ok = x > 0
    anchor = np.exp(np.mean(np.log(y[ok]) + 1.5 * np.log(x[ok])))
    xs = np.geomspace(x[ok].min(), x[ok].max(), 10)
    ax.plot(xs, anchor * xs**-1.5, ":", color="0.4", label="slope -3/2")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(rf"$\phi_c - \phi$ ($\phi_c$ = {phi_c:.4f} fitted, $\phi$ bulk)")
    ax.set_ylabel(r"$\omega^* / \dot\gamma$ (bulk shear rate)")
    expo = float(rh["omega_star_exponent"])
    ax.set_title(f"(a) fitted exponent {expo:.2f} +- "
                 f"{float(rh['omega_star_exponent_stderr']):.2f}" if np.isfinite(expo) else
                 "(a) exponent not identifiable from these runs", fontsize=9)
    ax.legend(fontsize=6, loc="lower left")
    order = np.argsort(runs["phi_bulk"].values)
    for k, pos in enumerate(([0.46, 0.66, 0.24, 0.28], [0.75, 0.66, 0.24, 0.28])):
        idx = np.flatnonzero(sg["run"].values == runs["run"].values[order[[0, -1]][k]])[0]
        inset = ax.inset_axes(pos)
        inset.plot(sg["frequency"].values, sg["psd"].values[idx], "k-", lw=0.8)
        inset.plot(sg["frequency"].values, sg["psd_gaussian_fit"].values[idx], ":",
                   color="0.5", lw=1.2)
        inset.set_xlim(0, 3 * float(runs["omega_star"].values[order[[0, -1]][k]]))
        inset.tick_params(labelsize=6)
        inset.set_title(rf"$D(\omega)$, $\phi$={float(runs['phi_bulk'][order[[0, -1]][k]]):.3f}",
                        fontsize=6)
        inset.set_xlabel(r"$\omega/\dot\gamma$", fontsize=6)

    bx.errorbar(runs["phi_bulk"].values, runs["reduced_pressure"].values,
                yerr=runs["reduced_pressure_stderr"].values, fmt="o", color="k", capsize=2,
                label="DEM")
    if "f_fit" in rh:
        bx.plot(rh["phi_grid"].values, rh["f_fit"].values, "-", color="C0",
                label=rf"$b^2/(\phi_c-\phi)^2$, b = {float(rh['b']):.3f}, "
                      rf"$\phi_c$ = {phi_c:.4f}")
    bx.set_yscale("log")
    bx.set_xlabel(r"$\phi$ (measured bulk)")
    bx.set_ylabel(r"$\mathcal{P} / (\rho d^2 \dot\gamma^2)$ (bulk shear rate)")
    bx.set_title("(b) pressure scaling", fontsize=9)
    bx.legend(fontsize=7)
    fig.tight_layout()
    save(fig, pdf, png, dpi, metadata_of({"rheology": rh, "continuum": co},
                                         "granwaves Fig. 2"))
