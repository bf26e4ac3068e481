"""dispersion.nc: the measured dispersion relation over modes sin(n pi z / H) beside the
continuum model's prediction per mode (docs/workflow.md, "Datasets"; contract:
granwaves.runfile, docs/run-file.md).

Per spontaneous run (dim `run`), from its analysis file (analysis/modes.py): each mode's
omega_0 and Q of the damped-oscillator fit (the study's estimator) for u_hat_z and u_hat_x,
frequencies over the run's bulk shear rate, and the polarisation u_x / u_z. Per condition
(its replicas: granwaves.points.group_replicas, dim `condition`): the same pooled with
analysis.pooling.pool_replicas over the replicas in which the mode is measured.

The model (continuum/modes.py) at each run's own phi_bulk, for each g (the given values and,
where given, the fitted g): the free mode at k_n = n pi / H and the forced resonance of the
force sin(n pi z / H) between the walls; per condition the mean over its replicas. The model
on the measured base state (profiles and slip) has its place in the optional variables
base_state_omega0 / base_state_quality, filled by the caller when that model is given.
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from granwaves.analysis.pooling import pool_replicas
from granwaves.analysis.summary import COMPONENTS
from granwaves.continuum.modes import FREE, G_FREE, mode_model
from granwaves.datasets.cf import finish, open_dataset, swept_coord, var
from granwaves.datasets.rheology_fit import rheology_of
from granwaves.datasets.runs import _manifest, _parameter_coords
from granwaves.errors import DatasetError, GranwavesError
from granwaves.points import condition_point, group_replicas
from granwaves.runfile import DATASETS

SPEC = DATASETS["dispersion"]
# The model's names in the dataset: {continuum.modes key: variable suffix}.
MODEL_G = {"omega0_oscillator": "model_omega0", "quality_oscillator": "model_quality",
           "omega0_free": "model_omega0_free", "quality_free": "model_quality_free"}
MODEL_G_FREE = {"omega_phase_zero": "model_omega_phase_zero",
                "omega_standing_wave": "model_omega_standing_wave"}
FITTED = "fitted"


def _entry(name: str, values) -> tuple:
    """(dims, values, attrs) of a contract variable of dispersion.nc."""
    e = SPEC.variable_entries()[name]
    return var(e.dims, values, e.units, e.long_name)


def fitted_g_value(source: str | None) -> tuple[float | None, str]:
    """(g, its source text) from a number or FILE.nc:VARIABLE (a scalar variable of a
    dataset, e.g. the g fit); (None, "none") without one."""
    if source is None:
        return None, "none"
    try:
        return float(source), source
    except ValueError:
        pass
    file, sep, name = source.rpartition(":")
    if not sep or not file:
        raise DatasetError(f"fitted g: {source!r}; allowed: a number or FILE.nc:VARIABLE")
    ds = open_dataset(file)
    if name not in ds or ds[name].ndim != 0:
        raise DatasetError(f"fitted g: {name!r} in {file} is "
                           f"{'missing' if name not in ds else f'of dims {ds[name].dims}'}; "
                           "allowed: a scalar variable holding the fitted g")
    value = float(ds[name])
    if not (math.isfinite(value) and value >= 0):
        raise DatasetError(f"fitted g: {value!r} from {source}; allowed: a finite g >= 0")
    return value, source


def _analysis_modes(files, analyses) -> list[int]:
    modes = None
    for file, a in zip(files, analyses, strict=True):
        if "mode_omega0" not in a:
            raise DatasetError(f"{file}: no per-mode spectra (mode_omega0); allowed: an "
                               "analysis file written by `granwaves analyse` of a spontaneous "
                               "run (analyse the run again)")
        these = [int(n) for n in a["mode"].values]
        modes = these if modes is None else [n for n in modes if n in these]
    if not modes:
        raise DatasetError("mode: the analysis files share no mode; allowed: runs with "
                           "n_modes >= 1")
    return modes


def _model(law_of_g, g_values, phi, gap, modes):
    """Model arrays of one run: {name: [mode, g] or [mode]} and its status per g."""
    out = {n: np.full((len(modes), len(g_values)), np.nan) for n in (*MODEL_G, *FREE)}
    out.update({n: np.full(len(modes), np.nan) for n in G_FREE})
    status = []
    for j, g in enumerate(g_values):
        problems = []
        try:
            law = law_of_g(g)
            law.at(phi)
        except GranwavesError as err:
            status.append(f"no model: {err}")
            continue
        for i, n in enumerate(modes):
            g_free = None
            if np.isfinite(out["omega_phase_zero"][i]):
                g_free = {k: out[k][i] for k in G_FREE}
            values, why = mode_model(law, phi, gap, n, g_free)
            for k in (*MODEL_G, *FREE):
                out[k][i, j] = values[k]
            for k in G_FREE:
                out[k][i] = values[k]
            if why != "ok":
                problems.append(f"mode {n}: {why}")
        status.append("; ".join(problems) or "ok")
    return out, status


def _pool(values, stderrs, dof):
    """(value, stderr, n) pooled over the replicas with a finite value and error > 0."""
    ok = np.isfinite(values) & np.isfinite(stderrs) & (stderrs > 0)
    if not ok.any():
        return math.nan, math.nan, 0
    p = pool_replicas(values[ok], stderrs[ok], np.asarray(dof)[ok])
    return p.value, p.stderr, int(ok.sum())


def reduce_dispersion(files: Sequence[str | Path], manifest: Sequence[Mapping],
                      rheology: xr.Dataset, g_values: Sequence[float],
                      fitted_g: str | None = None, scan_group: str = "") -> xr.Dataset:
    """results/datasets/dispersion.nc from the spontaneous runs' analysis files and the
    manifest [{path, groups, point}] (same order), the fitted rheology (rheology.nc) and the
    model's g values; fitted_g: a number or FILE.nc:VARIABLE (fitted_g_value) added as the
    g labelled 'fitted'. scan_group: the sweep group of the phi scan (an attribute, for the
    figure)."""
    entries = _manifest(files, manifest)
    analyses = [open_dataset(f) for f in files]
    modes = _analysis_modes(files, analyses)
    g_fit, g_source = fitted_g_value(fitted_g)
    g_list = [float(g) for g in g_values] + ([g_fit] if g_fit is not None else [])
    g_labels = [f"{g:g}" for g in g_values] + ([FITTED] if g_fit is not None else [])
    if not g_list:
        raise DatasetError("g_values: empty and no fitted g; allowed: at least one g")
    law0 = rheology_of(rheology)

    def law_of_g(g):
        return law0.replace(g=float(g))

    n_run, n_mode, n_c = len(files), len(modes), len(COMPONENTS)
    rate = np.array([float(a.attrs["shear_rate_bulk"]) for a in analyses])
    phi = np.array([float(a.attrs["phi_bulk"]) for a in analyses])
    configs = [json.loads(a.attrs["config_json"]) for a in analyses]
    gap = np.array([float(c["gap_height"]) for c in configs])
    sel = [a.sel(mode=modes, component=list(COMPONENTS)) for a in analyses]
    per_run = {}
    for name, source in (("omega0", "mode_omega0"), ("omega0_stderr", "mode_omega0_stderr")):
        per_run[name] = np.stack([s[source].values / r for s, r in zip(sel, rate, strict=True)])
    for name in ("quality", "quality_stderr", "status"):
        per_run[name] = np.stack([s[f"mode_{name}"].values for s in sel])
    for name in ("polarisation_amplitude", "polarisation_amplitude_stderr",
                 "polarisation_phase", "polarisation_phase_stderr"):
        per_run[name] = np.stack([s[f"mode_{name}"].values for s in sel])
    per_run["coherence"] = np.stack([s["mode_coherence"].values for s in sel])
    dof = np.array([float(a.attrs["mode_n_blocks"]) - 1 for a in analyses])

    model = {k: np.full((n_run, n_mode, len(g_list)), np.nan) for k in (*MODEL_G, *FREE)}
    model.update({k: np.full((n_run, n_mode), np.nan) for k in G_FREE})
    model_status = np.empty((n_run, len(g_list)), dtype=object)
    for r in range(n_run):
        values, model_status[r] = _model(law_of_g, g_list, phi[r], gap[r], modes)
        for k, v in values.items():
            model[k][r] = v

    groups = group_replicas([e["point"] for e in entries])
    conditions = list(groups)
    n_cond = len(conditions)
    pooled = {k: np.full((n_cond, n_mode, n_c), np.nan) for k in
              ("omega0", "omega0_stderr", "quality", "quality_stderr")}
    pooled["n"] = np.zeros((n_cond, n_mode, n_c), dtype=int)
    pooled_pol = {k: np.full((n_cond, n_mode), np.nan) for k in
                  ("polarisation_amplitude", "polarisation_amplitude_stderr",
                   "polarisation_phase", "polarisation_phase_stderr")}
    for c, members in enumerate(groups.values()):
        for i in range(n_mode):
            for j in range(n_c):
                for q in ("omega0", "quality"):
                    value, err, n = _pool(per_run[q][members, i, j],
                                          per_run[f"{q}_stderr"][members, i, j], dof[members])
                    pooled[q][c, i, j], pooled[f"{q}_stderr"][c, i, j] = value, err
                    pooled["n"][c, i, j] = n
            for q in ("polarisation_amplitude", "polarisation_phase"):
                value, err, _ = _pool(per_run[q][members, i], per_run[f"{q}_stderr"][members, i],
                                      dof[members])
                pooled_pol[q][c, i], pooled_pol[f"{q}_stderr"][c, i] = value, err

    def condition_mean(values):
        with warnings.catch_warnings():  # a mode no replica has: NaN, said by model_status
            warnings.simplefilter("ignore", RuntimeWarning)
            return np.stack([np.nanmean(values[m], axis=0) for m in groups.values()])

    data = {
        "phi_bulk": _entry("phi_bulk", phi), "shear_rate_bulk": _entry("shear_rate_bulk", rate),
        "gap_height": _entry("gap_height", gap),
        "wavenumber": _entry("wavenumber", np.outer(1.0 / gap, np.pi * np.array(modes))),
        **{k: _entry(k, v) for k, v in per_run.items()},
        **{v: _entry(v, model[k]) for k, v in MODEL_G.items()},
        **{v: _entry(v, model[k]) for k, v in MODEL_G_FREE.items()},
        "model_polarisation_amplitude": _entry("model_polarisation_amplitude",
                                               model["polarisation_amplitude"]),
        "model_polarisation_phase": _entry("model_polarisation_phase",
                                           model["polarisation_phase"]),
        "model_status": _entry("model_status", model_status.astype(str)),
        "condition_phi_bulk": _entry("condition_phi_bulk", condition_mean(phi)),
        "condition_gap_height": _entry("condition_gap_height", condition_mean(gap)),
        "condition_n_replicas": _entry("condition_n_replicas",
                                       np.array([len(m) for m in groups.values()])),
        "pooled_n_replicas": _entry("pooled_n_replicas", pooled.pop("n")),
        **{f"pooled_{k}": _entry(f"pooled_{k}", v) for k, v in pooled.items()},
        **{f"pooled_{k}": _entry(f"pooled_{k}", v) for k, v in pooled_pol.items()},
        **{f"condition_{v}": _entry(f"condition_{v}", condition_mean(model[k]))
           for k, v in {**MODEL_G, **MODEL_G_FREE}.items()},
    }
    points = [e["point"] for e in entries]
    condition_groups = [",".join(dict.fromkeys(g for m in members for g in entries[m]["groups"]))
                        for members in groups.values()]
    coords = {
        "run": ("run", np.asarray([e["path"] for e in entries]),
                {"units": "1", "long_name": SPEC.variable_entries()["run"].long_name}),
        "group": ("run", np.asarray([",".join(e["groups"]) for e in entries]),
                  {"units": "1", "long_name": "sweep groups holding the run"}),
        "swept_values": swept_coord("run", points),
        **_parameter_coords(points, "run", configs),
        "mode": _entry("mode", np.array(modes)),
        "component": _entry("component", list(COMPONENTS)),
        "g": _entry("g", g_labels), "g_value": _entry("g_value", np.array(g_list)),
        "condition": _entry("condition", conditions),
        "condition_group": _entry("condition_group", condition_groups),
        "condition_swept_values": _entry("condition_swept_values", [
            json.dumps(condition_point(points[m[0]]), sort_keys=True)
            for m in groups.values()]),
    }
    return finish(xr.Dataset(data, coords=coords), "granwaves workflow-reduce dispersion",
                  scan_group=scan_group, fitted_g_source=g_source,
                  **{f"rheology_{k}": float(v) for k, v in vars(law0).items() if k != "g"})
