"""The datasets' runs at a matched state (docs/analysis.md, "Comparisons at matched
phi"): each quantity compared between conditions is gathered per condition as its
selected replicas' own values at their own bulk phi (analysis.matched.Runs), and corrected
to one phi by the local slope d ln y / d phi_bulk of the runs of the conditions next to
it in phi in the phi scan (analysis.matched).

Which runs: the one replica rule (granwaves.contract.replicas.select_conditions) on each
run's verdict (`stationarity_passed`); for the forced response every series (one replica:
its runs that differ only in their tones), its phi the mean phi_bulk of its runs.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence

import numpy as np
import xarray as xr

from granwaves.analysis.lockin import amplitude_at, phase_zero_resonance
from granwaves.analysis.matched import LogSlope, Runs, log_slope
from granwaves.contract.replicas import select_conditions
from granwaves.datasets.model import (
    forced_condition,
    forced_series,
    lockin_error_dof,
    reference_condition,
    series_points,
)

#: The dof of a spectral error where a dataset does not record it per run (made before it
#: did): the fewest a block error has (2 blocks), the published study's.
FEWEST_DOF = 1.0
#: The conditions on each side of the matched phi whose runs give the local slope.
NEIGHBOURS_PER_SIDE = 1


def selected_runs(ds: xr.Dataset) -> dict[str, tuple[int, ...]]:
    """{condition: indices [run] of the replicas its values pool} by the one replica rule,
    conditions in the dataset's order."""
    run_condition = [str(c) for c in ds["run_condition"].values] if "run_condition" in ds \
        else _run_conditions(ds)
    members = {str(c): [i for i, rc in enumerate(run_condition) if rc == str(c)]
               for c in ds["condition"].values}
    stationary = ds["stationarity_passed"].values.astype(bool) if "stationarity_passed" in ds \
        else np.ones(ds.sizes["run"], bool)
    return {c: r.pooled for c, r in select_conditions(members, stationary).items()}


def _run_conditions(ds: xr.Dataset) -> list[str]:
    from granwaves.points import condition_path

    return [condition_path(json.loads(str(p))) for p in ds["swept_values"].values]


def nominal_phi(ds: xr.Dataset) -> dict[str, float]:
    """{condition: its target phi (swept value)} of a dataset with condition_swept_values."""
    return {str(c): float(json.loads(str(v))["phi"])
            for c, v in zip(ds["condition"].values, ds["condition_swept_values"].values,
                            strict=True) if "phi" in json.loads(str(v))}


def _runs(x, y, err, dof) -> Runs | None:
    ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(err) & (y > 0) & (err > 0)
    return Runs(x[ok], y[ok], err[ok], dof[ok]) if ok.any() else None


def _by_condition(spontaneous: xr.Dataset, y, err, dof) -> dict[str, Runs]:
    """{condition: Runs} of per-run values y, err, dof [run] against phi_bulk, over each
    condition's selected replicas with a value."""
    x = spontaneous["phi_bulk"].values
    out = {}
    for cond, sel in selected_runs(spontaneous).items():
        i = list(sel)
        runs = _runs(x[i], y[i], err[i], dof[i])
        if runs is not None:
            out[cond] = runs
    return out


def spectrum_dof(spontaneous: xr.Dataset) -> np.ndarray:
    """Each run's dof of its spectral errors [run] (FEWEST_DOF where not recorded)."""
    if "spectrum_error_dof" in spontaneous:
        return spontaneous["spectrum_error_dof"].values.astype(float)
    return np.full(spontaneous.sizes["run"], FEWEST_DOF)


def run_quality(spontaneous: xr.Dataset) -> tuple[np.ndarray, np.ndarray]:
    """Q of each run's oscillator fit and its error [run]; a dataset without them (made
    before they were recorded per run) gives omega_0 / FWHM of the same fit, its error
    from the FWHM's."""
    if "quality_oscillator" in spontaneous:
        return (spontaneous["quality_oscillator"].values,
                spontaneous["quality_oscillator_stderr"].values)
    q = 1.0 / spontaneous["fwhm_over_omega0"].values
    rel = (spontaneous["fwhm_over_shear_rate_stderr"].values
           / spontaneous["fwhm_over_shear_rate"].values)
    return q, q * rel


def spontaneous_quantity(spontaneous: xr.Dataset, name: str) -> dict[str, Runs]:
    """{condition: Runs} of a per-run quantity of spontaneous.nc (omega0_over_shear_rate,
    or quality: the oscillator's Q) against each run's phi_bulk, selected replicas only."""
    if name == "quality":
        y, err = run_quality(spontaneous)
    else:
        y, err = spontaneous[name].values, spontaneous[f"{name}_stderr"].values
    return _by_condition(spontaneous, y, err, spectrum_dof(spontaneous))


def model_quantity(continuum: xr.Dataset, spontaneous: xr.Dataset,
                   name: str = "model_omega0") -> dict[str, Runs]:
    """{condition: Runs} of the model at each selected run's own state (continuum.nc,
    per run, in the runs' order of spontaneous.nc) against the run's phi_bulk; its error
    (from the run's phi_bulk error) with FEWEST_DOF (the phi error's dof is not kept)."""
    return _by_condition(spontaneous, continuum[name].values,
                         continuum[f"{name}_stderr"].values,
                         np.full(spontaneous.sizes["run"], FEWEST_DOF))


def mode_quantity(dispersion: xr.Dataset, spontaneous: xr.Dataset, mode: int,
                  name: str = "quality", component: str = "z") -> dict[str, Runs]:
    """{condition: Runs} of a mode's fit (dispersion.nc: quality or omega0 of mode `mode`,
    component) against each run's phi_bulk, over its runs whose fit is ok, selected by the
    verdicts of spontaneous.nc (the same runs); the spectral dof of spontaneous.nc."""
    one = dispersion.sel(mode=mode, component=component)
    runs = [str(r) for r in dispersion["run"].values]
    index = {str(r): i for i, r in enumerate(spontaneous["run"].values)}
    dof_sp = spectrum_dof(spontaneous)
    ok = one["status"].values == "ok"
    x = dispersion["phi_bulk"].values
    y = np.where(ok, one[name].values, np.nan)
    err = one[f"{name}_stderr"].values
    dof = np.array([dof_sp[index[r]] if r in index else FEWEST_DOF for r in runs])
    out = {}
    sp_runs = [str(r) for r in spontaneous["run"].values]
    for cond, sel in selected_runs(spontaneous).items():
        i = [runs.index(sp_runs[j]) for j in sel if sp_runs[j] in runs]
        found = _runs(x[i], y[i], err[i], dof[i]) if i else None
        if found is not None:
            out[cond] = found
    return out


def forced_peaks(forced: xr.Dataset) -> list[dict]:
    """One entry per forced series (one replica): {series, condition (forced), reference
    (its spontaneous condition), point, phi (mean phi_bulk), resonance and its stderr
    (phase zero of u_hat_z over gamma_dot), peak and its stderr (|chi_z| sqrt(rho P) / d at
    the resonance: analysis.lockin.amplitude_at), dof (lock-in blocks - 1), status}."""
    points = series_points(forced)
    out = []
    for series, idx in sorted(forced_series(forced).items()):
        pts = forced.isel(point=idx)
        omega = pts["omega_over_shear_rate"].values
        res = phase_zero_resonance(omega, pts["phase_z"].values, pts["phase_z_stderr"].values)
        peak = amplitude_at(omega, pts["response_z"].values, pts["response_z_stderr"].values,
                            res["omega"], res["stderr"]) if res["status"] == "ok" else res
        out.append({"series": series, "condition": forced_condition(points[idx[0]]),
                    "reference": reference_condition(points[idx[0]]), "point": points[idx[0]],
                    "phi": float(pts["phi_bulk"].mean()), "resonance": res["omega"],
                    "resonance_stderr": res["stderr"],
                    "peak": peak.get("amplitude", math.nan),
                    "peak_stderr": peak.get("stderr", math.nan),
                    "dof": lockin_error_dof(forced, idx),
                    "status": res["status"] if res["status"] != "ok" else peak["status"]})
    return out


def forced_quantity(peaks: Sequence[Mapping], name: str) -> dict[str, Runs]:
    """{forced condition: Runs} of the series' `name` (resonance or peak) against their
    phi."""
    groups: dict[str, list[Mapping]] = {}
    for p in peaks:
        groups.setdefault(p["condition"], []).append(p)
    out = {}
    for cond, ps in groups.items():
        runs = _runs(*(np.array([p[k] for p in ps], float)
                       for k in ("phi", name, f"{name}_stderr", "dof")))
        if runs is not None:
            out[cond] = runs
    return out


def neighbours(phis: Mapping[str, float], phi_at: float,
               per_side: int = NEIGHBOURS_PER_SIDE) -> list[str]:
    """The conditions {condition: target phi} at phi_at and the per_side nearest below and
    above it (its neighbours in the phi scan)."""
    at = [c for c, p in phis.items() if math.isclose(p, phi_at, abs_tol=1e-9)]
    below = sorted((c for c, p in phis.items() if p < phi_at - 1e-9), key=lambda c: -phis[c])
    above = sorted((c for c, p in phis.items() if p > phi_at + 1e-9), key=lambda c: phis[c])
    return below[:per_side][::-1] + at + above[:per_side]


def slope_near(quantity: Mapping[str, Runs], phis: Mapping[str, float],
               phi_at: float) -> tuple[LogSlope | None, list[str], str]:
    """d ln y / d phi_bulk over the runs of the conditions next to phi_at (`phis`: the phi
    scan's conditions and their target phi): (slope, the conditions used, why not)."""
    conds = [c for c in neighbours({c: p for c, p in phis.items() if c in quantity}, phi_at)]
    if not conds:
        return None, [], f"no condition of the phi scan at or near phi {phi_at:g}"
    x = np.concatenate([quantity[c].x for c in conds])
    y = np.concatenate([quantity[c].y for c in conds])
    if x.size < 3 or np.unique(x).size < 2:
        return None, conds, f"{x.size} runs near phi {phi_at:g}; allowed: >= 3"
    return log_slope(x, y), conds, ""
