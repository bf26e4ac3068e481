"""bulk.nc: the modes of the Lees-Edwards cell (the bulk without walls) beside the periodic
continuum model (docs/continuum.md, "The bulk without walls"; contract: contract/bulk.py).

Per spontaneous Lees-Edwards run (dim `run`), from its analysis file (analysis/lees_edwards.py):
each mode's omega_0 and Q of the damped-oscillator fit of both quadratures, for u_hat_x,
u_hat_z and the density, over the run's shear rate; its polarisation u_x / u_z (|r| and arg r
of the cross-spectral ratio over the half-power band of the u_hat_z peak,
analysis.modes.polarisation); its steady P, mu and phi; its verdict
(granwaves.contract.replicas). Per condition (its replicas: granwaves.points.group_replicas)
the same pooled over the replicas the replica policy selects, in which the quantity is
measured (datasets.conditions.pool: analysis.pooling).

The model at each run's own state: the uniform model's inputs as for the wall cell
(datasets.model, continuum.per_run: the fitted rheology of rheology.nc at the run's measured
phi_bulk, frequencies over its shear rate), here in the periodic cell, where it is exact:
continuum.periodic.periodic_mode_model at k_n = 2 pi n / L_z for each g, the polarisation
both as the free mode's u_x / u_z and as the analysis reads it on the model's forced response
to a force along z (MODEL_POLARISATION). The Lees-Edwards phi
is imposed (the global phi, no error to propagate). Per condition, the mean over its pooled
replicas, and the free mode's omega_0(k) and Q(k) on a k grid (the figure's curves).

The power law omega_0(k_1) / gamma_dot = A (phi_c - phi)^x fitted to the individual
stationary runs (u_hat_z, mode 1; phi_c of rheology.nc with its error: the wall cell's
omega* law, analysis.rheology.fit_omega_exponent), with chi^2/dof.
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from granwaves.analysis.rheology import FitResult, fit_omega_exponent, with_goodness_of_fit
from granwaves.analysis.series import AnalysisError
from granwaves.analysis.summary import COMPONENTS
from granwaves.continuum.g_fit import wrapped_phase
from granwaves.continuum.periodic import periodic_mode_model, periodic_modes
from granwaves.contract.bulk import EXPONENT_FIT
from granwaves.contract.catalogue import build_dataset
from granwaves.datasets.cf import open_dataset
from granwaves.datasets.conditions import pool
from granwaves.datasets.dispersion import condition_axes
from granwaves.datasets.rheology_fit import rheology_of
from granwaves.datasets.runs import (
    manifest_entries,
    replica_selection,
    require_lees_edwards,
    run_coordinates,
)
from granwaves.errors import DatasetError, GranwavesError

#: The model's names in bulk.nc: {continuum.periodic.MODE_PREDICTED key: variable}.
MODEL = {"omega0_free": "model_omega0_free", "quality_free": "model_quality_free",
         "omega0_oscillator": "model_omega0", "quality_oscillator": "model_quality",
         "omega_sound": "model_omega_sound"}
#: The analysis files' polarisation of each mode (analysis.modes.polarisation), [run, mode].
POLARISATION = ("polarisation_amplitude", "polarisation_amplitude_stderr",
                "polarisation_phase", "polarisation_phase_stderr")
#: The model's polarisation u_x / u_z, {MODE_PREDICTED prefix: variable prefix}: the free
#: mode's eigenvector, and the cross-spectral ratio of the forced response over the half-power
#: band of its |chi_z|^2 line (the analysis's estimator); each as _amplitude and _phase.
MODEL_POLARISATION = {"polarisation_x": "model_polarisation",
                      "polarisation_band_x": "model_polarisation_band"}
MODEL_NAMES = (*MODEL.values(), *(f"{v}_{part}" for v in MODEL_POLARISATION.values()
                                  for part in ("amplitude", "phase")))
#: The k grid of the model curves [1/d]: the cells' range, n pi / H and 2 pi n / L_z.
CURVE_WAVENUMBERS = np.geomspace(0.02, 0.4, 60)
MODEL_NAME = ("continuum.periodic.periodic_mode_model (free mode and the oscillator fit of "
              "the forced |chi_z|^2) at the fitted rheology, each run's phi_bulk, each g; "
              "curves: periodic_modes' free mode")


def _measured(analyses: Sequence[xr.Dataset], modes: Sequence[int]) -> dict:
    """Each run's state and its modes' fits [run, mode(, component)], over its shear rate."""
    rate = np.array([float(a.attrs["shear_rate_bulk"]) for a in analyses])
    sel = [a.sel(mode=list(modes), component=list(COMPONENTS)) for a in analyses]

    def stack(name, scale=True):
        return np.stack([s[name].values / r if scale else s[name].values
                         for s, r in zip(sel, rate, strict=True)])

    gap = np.array([float(a.attrs["gap_height"]) for a in analyses])
    out = {"phi_bulk": np.array([float(a.attrs["phi_bulk"]) for a in analyses]),
           "shear_rate_bulk": rate, "gap_height": gap,
           "wavenumber": np.outer(1.0 / gap, 2 * math.pi * np.asarray(modes, float)),
           "pressure": np.array([float(a.attrs["pressure"]) for a in analyses]),
           "pressure_stderr": np.array([float(a.attrs["pressure_stderr"]) for a in analyses]),
           "mu": np.array([float(a.attrs["mu"]) for a in analyses]),
           "mu_stderr": np.array([float(a.attrs["mu_stderr"]) for a in analyses])}
    out["pressure_scaled"] = out["pressure"] / rate**2
    for name in ("omega0", "omega0_stderr"):
        out[name] = stack(f"mode_{name}")
        out[f"density_{name}"] = stack(f"density_{name}")
    for name in ("quality", "quality_stderr"):
        out[name] = stack(f"mode_{name}", scale=False)
        out[f"density_{name}"] = stack(f"density_{name}", scale=False)
    out["status"] = stack("mode_status", scale=False).astype(str)
    out["density_status"] = stack("density_status", scale=False).astype(str)
    for name in POLARISATION:
        out[name] = np.stack([s[f"mode_{name}"].values for s in sel])
    out["polarisation_status"] = np.stack(
        [s["mode_polarisation_status"].values for s in sel]).astype(str)
    return out


def _model(law0, g_values: Sequence[float], measured: Mapping, modes: Sequence[int]):
    """The periodic model at each run's phi_bulk for each g: {variable: [run, mode, g]} and
    the status [run, g]."""
    n_run = measured["phi_bulk"].size
    out = {v: np.full((n_run, len(modes), len(g_values)), math.nan) for v in MODEL_NAMES}
    status = np.empty((n_run, len(g_values)), dtype=object)
    for r in range(n_run):
        for j, g in enumerate(g_values):
            problems = []
            for i, k in enumerate(measured["wavenumber"][r]):
                try:
                    values, why = periodic_mode_model(law0.replace(g=float(g)),
                                                      float(measured["phi_bulk"][r]), float(k))
                except GranwavesError as err:
                    problems.append(f"no model: {err}")
                    break
                for key, name in MODEL.items():
                    out[name][r, i, j] = values[key]
                for key, name in MODEL_POLARISATION.items():
                    ratio = complex(values[f"{key}_real"], values[f"{key}_imag"])
                    out[f"{name}_amplitude"][r, i, j] = abs(ratio)
                    out[f"{name}_phase"][r, i, j] = math.atan2(ratio.imag, ratio.real)
                if why != "ok":
                    problems.append(f"mode {modes[i]}: {why}")
            status[r, j] = "; ".join(problems) or "ok"
    return out, status.astype(str)


def _curves(law0, g_values: Sequence[float], phis: np.ndarray) -> dict:
    """The free mode's omega_0 / gamma_dot and Q against CURVE_WAVENUMBERS [condition, g, k]
    at each condition's phi (NaN beyond the fitted phi_c or where overdamped)."""
    shape = (phis.size, len(g_values), CURVE_WAVENUMBERS.size)
    omega0, quality = np.full(shape, math.nan), np.full(shape, math.nan)
    for c, phi in enumerate(phis):
        for j, g in enumerate(g_values):
            try:
                modes = periodic_modes(law0.replace(g=float(g)), float(phi), CURVE_WAVENUMBERS)
            except GranwavesError:
                continue  # no model at this phi: said per run by model_status
            omega0[c, j], quality[c, j] = modes.omega0, modes.quality
    return {"condition_curve_omega0": omega0, "condition_curve_quality": quality}


def _pool_into(out: dict, name: str, index, values, stderrs, dof) -> int:
    """Pool one quantity over a condition's replicas into out[pooled_<name>*][index]; the
    replicas that measure it."""
    est = pool(values, stderrs, dof)
    if est is None:
        return 0
    out[f"pooled_{name}"][index] = est.value
    out[f"pooled_{name}_stderr"][index] = est.stderr
    out[f"pooled_{name}_max_weight"][index] = est.max_weight
    out[f"pooled_{name}_dof"][index] = est.interval_dof
    return est.n_replicas


def _pooled(measured: Mapping, pooled_runs: Sequence[Sequence[int]], dof: np.ndarray,
            n_modes: int) -> dict:
    """Per condition, every measured quantity pooled over the replicas that measure it."""
    shapes = {"omega0": (n_modes, len(COMPONENTS)), "quality": (n_modes, len(COMPONENTS)),
              "density_omega0": (n_modes,), "density_quality": (n_modes,),
              "polarisation_amplitude": (n_modes,), "polarisation_phase": (n_modes,),
              "pressure_scaled": (), "mu": ()}
    n_cond = len(pooled_runs)
    out = {f"pooled_{q}{s}": np.full((n_cond, *shape), math.nan) for q, shape in shapes.items()
           for s in ("", "_stderr", "_max_weight", "_dof")}
    out["pooled_n_replicas"] = np.zeros((n_cond, n_modes, len(COMPONENTS)), dtype=int)
    stderr = {**{q: measured[f"{q}_stderr"] for q in shapes if q != "pressure_scaled"},
              "pressure_scaled": measured["pressure_stderr"] / measured["shear_rate_bulk"]**2}
    for c, members in enumerate(pooled_runs):
        m = list(members)
        for q, shape in shapes.items():
            for index in np.ndindex(*shape):
                values = measured[q][(m, *index)]
                if q == "polarisation_phase":
                    values = _about_circular_mean(values)
                n = _pool_into(out, q, (c, *index), values, stderr[q][(m, *index)], dof[m])
                if q == "omega0":
                    out["pooled_n_replicas"][(c, *index)] = n
    out["pooled_polarisation_phase"] = wrapped_phase(out["pooled_polarisation_phase"])
    return out


def _about_circular_mean(phase, axis: int = 0):
    """Phases [rad] (NaN: none) moved by whole turns to within pi of their circular mean
    along axis: averaged or pooled as numbers, a spread across -pi/pi is not a spread of
    2 pi."""
    with warnings.catch_warnings():  # no finite phase: NaN stays NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        centre = np.angle(np.nanmean(np.exp(1j * np.asarray(phase)), axis=axis,
                                     keepdims=True))
    return centre + wrapped_phase(np.asarray(phase) - centre)


def _exponent(measured: Mapping, stationary: np.ndarray, in_scan: np.ndarray,
              rheology: xr.Dataset, paths: Sequence[str]) -> tuple[dict, str]:
    """The power law of omega_0(k_1) (u_hat_z) over the individual stationary runs of the
    phi scan (in_scan [run]) that measure it: EXPONENT_FIT {name: value} (NaN without a fit)
    and the message."""
    out = dict.fromkeys(EXPONENT_FIT, math.nan)
    z = COMPONENTS.index("z")
    omega, err = measured["omega0"][:, 0, z], measured["omega0_stderr"][:, 0, z]
    use = in_scan & stationary & np.isfinite(omega) & np.isfinite(err) & (err > 0)
    phi_c, phi_c_err = float(rheology["phi_c"]), float(rheology["phi_c_stderr"])
    phi_c_fit = FitResult(names=("phi_c",), values={"phi_c": phi_c},
                          stderr={"phi_c": phi_c_err},
                          covariance=np.array([[phi_c_err**2]]), residuals=np.array([]),
                          chi2=math.nan, dof=0, identifiable={"phi_c": True},
                          message="rheology.nc")
    try:
        fit, goodness = with_goodness_of_fit(fit_omega_exponent(
            measured["phi_bulk"][use], omega[use], err[use], phi_c_fit))
    except AnalysisError as err_fit:
        return out, f"no fit: {err_fit}"
    for name in ("prefactor", "exponent"):
        if fit.values[name] is not None:
            out[f"bulk_{name}"] = fit.values[name]
            out[f"bulk_{name}_stderr"] = fit.stderr[name]
    out.update({"bulk_exponent_chi2_per_dof": goodness.chi2_per_dof,
                "bulk_exponent_dof": float(goodness.dof),
                "bulk_exponent_error_scale": goodness.error_scale})
    runs = ", ".join(p for p, u in zip(paths, use, strict=True) if u)
    return out, f"{fit.message or 'ok'}; {int(use.sum())} runs: {runs}"


def reduce_bulk(files: Sequence[str | Path], manifest: Sequence[Mapping],
                rheology: xr.Dataset, g_values: Sequence[float],
                scan_group: str = "") -> xr.Dataset:
    """results/datasets/bulk.nc from the spontaneous Lees-Edwards runs' analysis files and the
    manifest [{path, groups, point}] (same order), the fitted rheology (rheology.nc) and the
    model's g values (module docstring). scan_group: the sweep group of the phi scan, whose
    runs alone the exponent fits (every run where empty or where no run is in it); the
    other groups' conditions (variants at one phi) are reduced beside it."""
    entries = manifest_entries(files, manifest)
    analyses = [open_dataset(f) for f in files]
    require_lees_edwards(files, analyses, True)
    if not g_values:
        raise DatasetError("g_values: empty; allowed: at least one g")
    modes = [int(n) for n in analyses[0]["mode"].values]
    if any([int(n) for n in a["mode"].values] != modes for a in analyses):
        raise DatasetError(f"mode: the analysis files differ in their modes; allowed: every "
                           f"Lees-Edwards run with the same n_modes (the first has {modes})")
    law0 = rheology_of(rheology)
    configs = [json.loads(a.attrs["config_json"]) for a in analyses]
    measured = _measured(analyses, modes)
    groups, stationary, failures, selected, pooled_runs = replica_selection(entries, files,
                                                                            analyses)
    dof = np.array([float(a.attrs["mode_n_blocks"]) - 1 for a in analyses])
    model, model_status = _model(law0, g_values, measured, modes)
    in_scan = np.array([scan_group in e["groups"] for e in entries])
    if not in_scan.any():  # no such group: every run, recorded as no scan group
        scan_group, in_scan[:] = "", True
    exponent, exponent_message = _exponent(measured, np.asarray(stationary, bool), in_scan,
                                           rheology, [e["path"] for e in entries])

    def condition_mean(values, phase: bool = False):
        """The mean over each condition's pooled replicas (of phases: about their circular
        mean, in [-pi, pi))."""
        with warnings.catch_warnings():  # a mode no replica has: NaN, said by model_status
            warnings.simplefilter("ignore", RuntimeWarning)
            if phase:
                return np.stack([wrapped_phase(np.nanmean(_about_circular_mean(values[m]), axis=0))
                                 for m in pooled_runs])
            return np.stack([np.nanmean(values[m], axis=0) for m in pooled_runs])

    condition_phi = condition_mean(measured["phi_bulk"])
    data = {**run_coordinates(entries, configs), **measured, **model,
            "model_status": model_status,
            "stationarity_passed": np.asarray(stationary).astype(int),
            "stationarity_failures": np.asarray(failures),
            **_pooled(measured, pooled_runs, dof, len(modes)),
            "condition_phi_bulk": condition_phi,
            "condition_gap_height": condition_mean(measured["gap_height"]),
            "condition_n_replicas": np.array([len(m) for m in groups.values()]),
            "condition_n_pooled": np.array([len(m) for m in pooled_runs]),
            "condition_stationary": np.array([int(r.stationary) for r in selected.values()]),
            "condition_runs": np.asarray([", ".join(entries[i]["path"] for i in m)
                                          for m in pooled_runs]),
            **{f"condition_{v}": condition_mean(model[v], v.endswith("_phase"))
               for v in MODEL_NAMES},
            **_curves(law0, g_values, condition_phi),
            "curve_wavenumber": CURVE_WAVENUMBERS, **exponent}
    data.update(condition_axes(modes, [f"{g:g}" for g in g_values], g_values, None, groups,
                               entries))
    attrs = {"model": MODEL_NAME, "bulk_exponent_message": exponent_message,
             "scan_group": scan_group,
             **{f"rheology_{k}": float(v) for k, v in vars(law0).items() if k != "g"}}
    return build_dataset("bulk", data, "granwaves workflow-reduce bulk", attrs)
