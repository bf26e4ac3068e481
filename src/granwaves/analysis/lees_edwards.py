"""The spontaneous analysis of a Lees-Edwards run: every mode from its complex amplitude
(docs/analysis.md, "The bulk without walls").

    is_lees_edwards(ds) -> bool                   the run file's (or analysis file's) cell
    density_modes(ds, n_blocks) -> Dataset        DENSITY_MODE_ANALYSIS variables on `mode`

A periodic cell has two standing waves per wavenumber k_n = 2 pi n / L_z, sin(k_n z) and
cos(k_n z): the run file projects u_x, u_z and the mass density on both (QUADRATURES,
DENSITY_QUADRATURES). A homogeneous cell has no preferred phase along z, so the two
projections are two records of one mode's complex amplitude, with the same spectrum: each
mode is analysed as one record of both (spectra.analyse_spontaneous with [2, n_time]), by the
study's estimator (the damped-oscillator fit, jackknife errors over the analysis's groups).
The wall cell's analysis does not pass here (per_run.analyse_run: `cell` walls, or no `cell`
attribute).

The density contrast follows the displacement (continuity: phi1 = -phi k u_z / omega), so
its spectrum is the velocity's divided by omega^2: it is fitted with the oscillator's
position line, whose omega_0 and Q are the same parameters; the diffusive root of the mode
(a line at omega = 0) can hide that peak, and the density mode is then NaN with its reason
(modes.measured_fit's rules).
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from granwaves.analysis.modes import N_PSD, measured_fit
from granwaves.analysis.series import AnalysisError
from granwaves.analysis.summary import spontaneous_spectrum
from granwaves.contract.analysis_file import DENSITY_MODE_ANALYSIS
from granwaves.contract.build import build

LEES_EDWARDS = "lees_edwards"
WALLS = "walls"
#: The run-file series of each component's mode n: the projections on sin and cos(k_n z).
QUADRATURES = {"x": ("u_hat_x", "u_hat_x_cos"), "z": ("u_hat_z", "u_hat_z_cos")}
#: The same for the mass-density contrast.
DENSITY_QUADRATURES = ("density_hat_sin", "density_hat_cos")


def is_lees_edwards(ds: xr.Dataset) -> bool:
    """True for a run file or analysis file of a Lees-Edwards run (attribute `cell`; a file
    without it is of the wall cell); AnalysisError for another cell."""
    cell = str(ds.attrs.get("cell", WALLS))
    if cell not in (WALLS, LEES_EDWARDS):
        raise AnalysisError(f"cell: {cell!r}; allowed: {WALLS} or {LEES_EDWARDS}")
    return cell == LEES_EDWARDS


def quadrature_names() -> str:
    """The mode_quadratures attribute: which series each mode is made of."""
    rows = [f"{c}: {', '.join(names)}" for c, names in QUADRATURES.items()]
    return "; ".join([*rows, f"density: {', '.join(DENSITY_QUADRATURES)}"])


def density_modes(ds: xr.Dataset, n_blocks: int) -> xr.Dataset:
    """The density modes of a spontaneous Lees-Edwards run file (module docstring): for each
    mode, omega_0 and Q of the position-line fit of the density contrast's PSD (both
    quadratures) with jackknife errors over n_blocks groups, NaN and the reason where there
    is no measured peak; its variance and PSD on the modes' common axis; k_n [1/d]."""
    modes = [int(n) for n in np.atleast_1d(ds["mode"].values)]
    dt = float(ds["time"].values[1] - ds["time"].values[0])
    grid = np.linspace(0.0, np.pi / dt, N_PSD)
    keys = ("omega0", "omega0_stderr", "quality", "quality_stderr")
    fits = {k: np.full(len(modes), math.nan) for k in keys}
    status = np.full(len(modes), "", dtype=object)
    variance = np.full(len(modes), math.nan)
    psd = np.full((len(modes), N_PSD), math.nan)
    for i, n in enumerate(modes):
        series = np.stack([ds[q].sel(mode=n).values for q in DENSITY_QUADRATURES])
        variance[i] = float(np.var(series, axis=-1).mean())
        try:
            spec = spontaneous_spectrum(ds, mode=n, n_blocks=n_blocks,
                                        quadratures=DENSITY_QUADRATURES,
                                        line_shape="position", require_peak_fits=False)
        except AnalysisError as err:
            status[i] = f"no spectrum: {err}"
            continue
        values, status[i] = measured_fit(spec)
        for k in keys:
            fits[k][i] = values[k]
        psd[i] = np.interp(grid, spec["omega"].values, spec["psd"].values, right=np.nan)
    length_z = float(ds.attrs["gap_height"])
    arrays = {**{f"density_{k}": v for k, v in fits.items()},
              "density_status": status.astype(str), "density_variance": variance,
              "density_psd": psd,
              "mode_wavenumber": 2 * math.pi * np.asarray(modes, float) / length_z}
    return build(DENSITY_MODE_ANALYSIS, arrays,
                 {"cell": LEES_EDWARDS, "mode_quadratures": quadrature_names()})
