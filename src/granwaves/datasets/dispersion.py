"""dispersion.nc: the measured dispersion relation over modes sin(n pi z / H) beside the
continuum model's prediction per mode (docs/workflow.md, "Datasets"; contract:
granwaves.contract, docs/run-file.md).

Per spontaneous run (dim `run`), from its analysis file (analysis/modes.py): each mode's
omega_0 and Q of the damped-oscillator fit (the study's estimator) for u_hat_z and u_hat_x,
frequencies over the run's bulk shear rate, the polarisation u_x / u_z, and the run's
stationarity. Per condition (its replicas: granwaves.points.group_replicas, dim
`condition`): the same pooled with analysis.pooling.pool_replicas over the replicas the
replica policy selects (granwaves.contract.replicas: the stationary ones, as spontaneous.nc)
in which the mode is measured; every per-condition mean is over the same replicas.

The model (continuum/modes.py) at each run's own phi_bulk, for each g (the given values and,
where given, the fitted g): the free mode at k_n = n pi / H and the forced resonance of the
force sin(n pi z / H) between the walls; per condition the mean over its pooled replicas.

The fitted g (fitted_g_value): one number, or the g fitted per phi (continuum.nc's g_fitted
at its fitted conditions' phi_bulk), read at each condition's mean phi_bulk by linear
interpolation between the fitted phi_bulk, NaN outside their range (no extrapolation); the
condition's replicas share it.

Where the run files are given: the model on each run's measured base state (its
time-averaged phi(z), shear rate(z) and wall slip: continuum.base_state.free_modes_of_run,
Navier slip, walls at the wall lines), the free modes only, for each g: omega_0 = |omega| and
Q = |omega| / (2 Im omega), as the uniform model's free mode (model_omega0_free), to which it
reduces for flat profiles without slip; per condition the mean over its pooled replicas.
"""

from __future__ import annotations

import contextlib
import json
import math
import multiprocessing
import os
import warnings
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from granwaves.analysis.pooling import pool_replicas
from granwaves.analysis.summary import COMPONENTS
from granwaves.continuum.base_state import CONVERGENCE_TOLERANCE, free_modes_of_run
from granwaves.continuum.modes import FREE, G_FREE, mode_model
from granwaves.contract.catalogue import build_dataset
from granwaves.datasets.cf import open_dataset
from granwaves.datasets.rheology_fit import rheology_of
from granwaves.datasets.runs import (
    manifest_entries,
    replica_selection,
    require_lees_edwards,
    run_coordinates,
)
from granwaves.errors import DatasetError, GranwavesError
from granwaves.points import condition_point

# The model's names in the dataset: {continuum.modes key: variable suffix}.
MODEL_G = {"omega0_oscillator": "model_omega0", "quality_oscillator": "model_quality",
           "omega0_free": "model_omega0_free", "quality_free": "model_quality_free"}
MODEL_G_FREE = {"omega_phase_zero": "model_omega_phase_zero",
                "omega_standing_wave": "model_omega_standing_wave"}
FITTED = "fitted"
BASE_STATE_MODEL = ("continuum.base_state.free_modes_of_run: free modes on each run's "
                    "measured phi(z), shear rate(z) and Navier wall slip, walls at the wall "
                    "lines, 2 Chebyshev degrees per profile bin (converged below "
                    f"{CONVERGENCE_TOLERANCE:g})")


@dataclass(frozen=True)
class FittedG:
    """The fitted g: one value (phi None), or values g [1] fitted at the measured bulk volume
    fractions phi [1] (shape [n], increasing), read at a phi by linear interpolation between
    them and NaN outside [phi[0], phi[-1]] (no extrapolation). source: where it comes from."""

    g: float | np.ndarray
    phi: np.ndarray | None
    source: str

    def at(self, phi: float) -> float:
        """g at the bulk volume fraction phi (NaN outside the fitted range; one g: that g
        at any phi, NaN included)."""
        if self.phi is None:
            return float(self.g)
        if not self.phi[0] <= phi <= self.phi[-1]:
            return math.nan
        return float(np.interp(phi, self.phi, self.g))

    def describe(self) -> str:
        """The mapping in words (the dataset's fitted_g_mapping attribute)."""
        if self.phi is None:
            return "one g for every run"
        fits = ", ".join(f"{g:.3g} at {p:.4f}" for g, p in zip(self.g, self.phi, strict=True))
        return (f"g fitted per phi ({fits}), interpolated linearly in phi_bulk at each "
                f"condition's mean phi_bulk; NaN outside [{self.phi[0]:.4f}, "
                f"{self.phi[-1]:.4f}] (no extrapolation)")


#: What a carried base state's status says (once, however often it was carried).
CARRIED_NOTE = " (published: no run file here)"

def fitted_g_value(source: str | None) -> FittedG | None:
    """The fitted g from a number or FILE.nc:VARIABLE: a scalar variable, or one along a dim
    that holds a `phi_bulk` coordinate (the g fitted per phi, e.g. continuum.nc:g_fitted;
    NaN fits are left out); None without one."""
    if source is None:
        return None
    try:
        number = float(source)
    except ValueError:
        number = None
    if number is not None:
        return FittedG(_checked_g(number, source), None, source)
    file, sep, name = source.rpartition(":")
    if not sep or not file:
        raise DatasetError(f"fitted g: {source!r}; allowed: a number or FILE.nc:VARIABLE")
    ds = open_dataset(file)
    if name not in ds:
        raise DatasetError(f"fitted g: {name!r} in {file} is missing; allowed: a scalar "
                           "variable, or one along a dim with a phi_bulk coordinate")
    da = ds[name]
    if da.ndim == 0:
        return FittedG(_checked_g(float(da), source), None, source)
    if da.ndim != 1 or "phi_bulk" not in da.coords or da["phi_bulk"].dims != da.dims:
        raise DatasetError(f"fitted g: {name!r} in {file} is of dims {da.dims} with coords "
                           f"{sorted(da.coords)}; allowed: a scalar variable, or one along a "
                           "dim with a phi_bulk coordinate")
    g, phi = np.asarray(da.values, float), np.asarray(da["phi_bulk"].values, float)
    ok = np.isfinite(g) & np.isfinite(phi)
    if not ok.any():
        raise DatasetError(f"fitted g: {source} holds no finite g; allowed: at least one fit")
    order = np.argsort(phi[ok])
    for value in g[ok]:
        _checked_g(float(value), source)
    return FittedG(g[ok][order], phi[ok][order], source)


def _checked_g(value: float, source: str) -> float:
    if not (math.isfinite(value) and value >= 0):
        raise DatasetError(f"fitted g: {value!r} from {source}; allowed: a finite g >= 0")
    return value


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
        if not math.isfinite(g):
            status.append(f"no model: no fitted g at phi_bulk = {phi:.4f} (outside the "
                          "fitted range)")
            continue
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


def _base_state(run_file, law0, g_values, modes):
    """The base-state model of one run: (omega_0 [mode, g], Q [mode, g], status per g).
    law0: the fitted rheology (its g replaced by each of g_values)."""
    omega0 = np.full((len(modes), len(g_values)), np.nan)
    quality = np.full_like(omega0, np.nan)
    status = []
    with xr.open_dataset(run_file) as run:
        for j, g in enumerate(g_values):
            if not math.isfinite(g):
                status.append("no model: no fitted g at this phi")
                continue
            try:
                omega, _ = free_modes_of_run(run, law0.replace(g=float(g)), max(modes))
            except GranwavesError as err:
                status.append(f"no model: {err}")
                continue
            pole = omega[np.asarray(modes) - 1]
            omega0[:, j] = np.abs(pole)
            quality[:, j] = np.abs(pole) / (2 * pole.imag)
            missing = [str(n) for n, w in zip(modes, pole, strict=True) if not np.isfinite(w)]
            status.append(f"no oscillating root for mode {', '.join(missing)}" if missing
                          else "ok")
    return omega0, quality, status


#: A run without its run file here, in the runs given to reduce_dispersion.
NO_RUN_FILE = "-"


def carried_base_state(carried: xr.Dataset | None, path: str, law0, g_values, modes):
    """_base_state's (omega_0 [mode, g], Q [mode, g], status per g) of a published run
    without its run file, from the published dispersion.nc `carried`: each g's column where
    that dataset solved this run with the same rheology fit, g and modes; else NaN, the
    status saying why (the base state needs the run's profiles, which only its run file
    holds)."""
    omega0 = np.full((len(modes), len(g_values)), np.nan)
    quality = np.full_like(omega0, np.nan)
    why = _not_carried(carried, path, law0, modes)
    if why:
        return omega0, quality, [f"no model: {why}"] * len(g_values)
    row = carried.sel(run=path, mode=list(modes))
    old_g = np.array(row["g_value"].values, dtype=float)
    if "fitted_g" in row and FITTED in list(row["g"].values):
        old_g[list(row["g"].values).index(FITTED)] = float(row["fitted_g"])
    status = []
    for j, g in enumerate(g_values):
        same = [i for i, v in enumerate(old_g) if math.isclose(v, g, rel_tol=1e-12)
                or (math.isnan(v) and math.isnan(g))]
        if not same:
            status.append("no model: no run file here, and the published base state is of "
                          "other g values")
            continue
        i = same[0]
        omega0[:, j] = row["base_state_omega0"].values[:, i]
        quality[:, j] = row["base_state_quality"].values[:, i]
        status.append(_carried_status(str(row["base_state_status"].values[i])))
    return omega0, quality, status


def _carried_status(status: str) -> str:
    """A carried base state's status, noted once as carried (a dataset carried from one that
    was itself carried already says so)."""
    while status.endswith(CARRIED_NOTE):
        status = status[:-len(CARRIED_NOTE)]
    return status + CARRIED_NOTE


def _not_carried(carried, path, law0, modes) -> str:
    """Why `carried` cannot give the published base state of run `path` ('' if it can)."""
    if carried is None or "base_state_omega0" not in carried:
        return "no run file here and no published base state (--carried)"
    if path not in list(carried["run"].values):
        return "no run file here, and the published dispersion.nc has no such run"
    if not set(modes) <= set(int(m) for m in carried["mode"].values):
        return "no run file here, and the published base state is of other modes"
    fit = {k: float(v) for k, v in vars(law0).items() if k != "g"}
    if any(not math.isclose(float(carried.attrs.get(f"rheology_{k}", math.nan)), v,
                            rel_tol=1e-12) for k, v in fit.items()):
        return ("no run file here, and the published base state was solved with another "
                "rheology fit")
    return ""


#: BLAS thread variables: a worker solves with one thread, or the solves oversubscribe the
#: cores (a scheduler such as Snakemake sets them to the job's threads; two workers of two
#: BLAS threads each on two cores ran the study's base states ~3x slower).
BLAS_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                         "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS", "GOTO_NUM_THREADS")


@contextlib.contextmanager
def _solver_pool(workers: int):
    """A pool of fresh processes with single-threaded BLAS (spawned, so that each reads the
    thread variables at its own import of numpy)."""
    saved = {k: os.environ.get(k) for k in BLAS_THREAD_VARIABLES}
    os.environ.update({k: "1" for k in BLAS_THREAD_VARIABLES})
    try:
        with ProcessPoolExecutor(workers,
                                 mp_context=multiprocessing.get_context("spawn")) as pool:
            yield pool
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _pool(values, stderrs, dof):
    """(value, stderr, n) pooled over the replicas with a finite value and error > 0."""
    ok = np.isfinite(values) & np.isfinite(stderrs) & (stderrs > 0)
    if not ok.any():
        return math.nan, math.nan, 0
    p = pool_replicas(values[ok], stderrs[ok], np.asarray(dof)[ok])
    return p.value, p.stderr, int(ok.sum())


def reduce_dispersion(files: Sequence[str | Path], manifest: Sequence[Mapping],
                      rheology: xr.Dataset, g_values: Sequence[float],
                      fitted_g: str | None = None, scan_group: str = "",
                      runs: Sequence[str | Path] | None = None,
                      workers: int = 1, carried: xr.Dataset | None = None) -> xr.Dataset:
    """results/datasets/dispersion.nc from the spontaneous runs' analysis files and the
    manifest [{path, groups, point}] (same order), the fitted rheology (rheology.nc) and the
    model's g values; fitted_g: a number or FILE.nc:VARIABLE (fitted_g_value) added as the
    g labelled 'fitted'. scan_group: the sweep group of the phi scan (an attribute, for the
    figure). runs: the run files (same order), whose measured base states give the
    base_state_* variables (module docstring); without them, none; '-' for a run without
    its run file here, whose base state is taken from `carried` (the published
    dispersion.nc: carried_base_state). workers: processes that solve the base states (the
    numbers do not depend on it)."""
    entries = manifest_entries(files, manifest)
    if runs is not None and len(runs) != len(files):
        raise DatasetError(f"runs: {len(runs)} run files for {len(files)} analysis files; "
                           "allowed: one run file per analysis file, in the same order")
    analyses = [open_dataset(f) for f in files]
    require_lees_edwards(files, analyses, False)
    modes = _analysis_modes(files, analyses)
    g_fit = fitted_g_value(fitted_g)
    g_labels = [f"{g:g}" for g in g_values] + ([FITTED] if g_fit is not None else [])
    if not g_labels:
        raise DatasetError("g_values: empty and no fitted g; allowed: at least one g")
    law0 = rheology_of(rheology)
    configs = [json.loads(a.attrs["config_json"]) for a in analyses]
    measured = _measured_modes(analyses, modes)
    groups, stationary, failures, selected, pooled_runs = replica_selection(entries, files,
                                                                            analyses)
    condition_phi = np.array([measured["phi_bulk"][m].mean() for m in pooled_runs])
    g_run, condition_fitted_g = _g_of_runs(g_values, g_fit, groups, condition_phi)
    model, model_status = _uniform_model(law0, g_run, measured, modes)
    data = {**run_coordinates(entries, configs), **measured,
            "wavenumber": np.outer(1.0 / measured["gap_height"], np.pi * np.array(modes)),
            **{v: model[k] for k, v in {**MODEL_G, **MODEL_G_FREE}.items()},
            "model_polarisation_amplitude": model["polarisation_amplitude"],
            "model_polarisation_phase": model["polarisation_phase"],
            "model_status": model_status.astype(str),
            "stationarity_passed": stationary.astype(int),
            "stationarity_failures": np.asarray(failures),
            **_pooled_modes(measured, pooled_runs, analyses)}

    def condition_mean(values):
        with warnings.catch_warnings():  # a mode no replica has: NaN, said by model_status
            warnings.simplefilter("ignore", RuntimeWarning)
            return np.stack([np.nanmean(values[m], axis=0) for m in pooled_runs])

    data.update({"condition_phi_bulk": condition_mean(measured["phi_bulk"]),
                 "condition_gap_height": condition_mean(measured["gap_height"]),
                 "condition_n_replicas": np.array([len(m) for m in groups.values()]),
                 "condition_n_pooled": np.array([len(m) for m in pooled_runs]),
                 "condition_stationary": np.array([int(r.stationary)
                                                   for r in selected.values()]),
                 "condition_runs": np.asarray([", ".join(entries[i]["path"] for i in m)
                                               for m in pooled_runs]),
                 **{f"condition_{v}": condition_mean(model[k])
                    for k, v in {**MODEL_G, **MODEL_G_FREE}.items()}})
    if g_fit is not None:
        data["fitted_g"] = g_run[:, -1]
        data["condition_fitted_g"] = condition_fitted_g
    if runs is not None:
        base, base_status = _base_states(runs, [e["path"] for e in entries], law0, g_run,
                                         modes, workers, carried)
        for k, v in base.items():
            data[f"base_state_{k}"] = v
            data[f"condition_base_state_{k}"] = condition_mean(v)
        data["base_state_status"] = base_status.astype(str)
    data.update(condition_axes(modes, g_labels, g_values, g_fit, groups, entries))
    attrs = {"scan_group": scan_group,
             "fitted_g_source": g_fit.source if g_fit else "none",
             "fitted_g_mapping": g_fit.describe() if g_fit else "none",
             "base_state_model": BASE_STATE_MODEL if runs is not None else "none",
             **{f"rheology_{k}": float(v) for k, v in vars(law0).items() if k != "g"}}
    return build_dataset("dispersion", data, "granwaves workflow-reduce dispersion", attrs)


def condition_axes(modes, g_labels, g_values, g_fit: FittedG | None, groups: Mapping,
          entries: Sequence[Mapping]) -> dict:
    """The mode, component and g axes, and what names each condition (its groups and
    swept values, from its first replica's point)."""
    points = [e["point"] for e in entries]
    return {
        "mode": np.array(modes), "component": list(COMPONENTS), "g": g_labels,
        "g_value": np.array([float(g) for g in g_values]
                            + ([g_fit.at(math.nan)] if g_fit else [])),
        "condition": list(groups),
        "condition_group": [",".join(dict.fromkeys(g for m in members
                                                   for g in entries[m]["groups"]))
                            for members in groups.values()],
        "condition_swept_values": [json.dumps(condition_point(points[m[0]]), sort_keys=True)
                                   for m in groups.values()]}


#: The per-mode measurements of dispersion.nc: {name: analysis-file variable}.
_MEASURED = {name: f"mode_{name}" for name in (
    "quality", "quality_stderr", "status", "polarisation_amplitude",
    "polarisation_amplitude_stderr", "polarisation_phase", "polarisation_phase_stderr",
    "coherence")}


def _measured_modes(analyses: Sequence[xr.Dataset], modes: Sequence[int]) -> dict:
    """Each run's state (phi_bulk, bulk shear rate, H) and its modes' measurements [run,
    mode(, component)], frequencies over the bulk shear rate."""
    rate = np.array([float(a.attrs["shear_rate_bulk"]) for a in analyses])
    sel = [a.sel(mode=modes, component=list(COMPONENTS)) for a in analyses]
    out = {"phi_bulk": np.array([float(a.attrs["phi_bulk"]) for a in analyses]),
           "shear_rate_bulk": rate,
           "gap_height": np.array([float(json.loads(a.attrs["config_json"])["gap_height"])
                                   for a in analyses])}
    for name in ("omega0", "omega0_stderr"):
        out[name] = np.stack([s[f"mode_{name}"].values / r for s, r in zip(sel, rate,
                                                                            strict=True)])
    out.update({name: np.stack([s[source].values for s in sel])
                for name, source in _MEASURED.items()})
    return out


def _g_of_runs(g_values: Sequence[float], g_fit: FittedG | None, groups: Mapping,
               condition_phi: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """g per run [run, g]: the given values, then the fitted g at the run's condition's mean
    phi_bulk (shared by its replicas); and that fitted g per condition (None without)."""
    n_run = sum(len(m) for m in groups.values())
    g_run = np.tile(np.array([float(g) for g in g_values] + [math.nan] * (g_fit is not None)),
                    (n_run, 1))
    if g_fit is None:
        return g_run, None
    condition_fitted_g = np.array([g_fit.at(p) for p in condition_phi])
    for c, members in enumerate(groups.values()):
        g_run[members, -1] = condition_fitted_g[c]
    return g_run, condition_fitted_g


def _uniform_model(law0, g_run: np.ndarray, measured: Mapping, modes: Sequence[int]):
    """The uniform model at each run's phi_bulk and H, for each of its g: {name: [run, mode,
    g] or [run, mode]} and its status [run, g]."""
    n_run, n_g = g_run.shape
    model = {k: np.full((n_run, len(modes), n_g), np.nan) for k in (*MODEL_G, *FREE)}
    model.update({k: np.full((n_run, len(modes)), np.nan) for k in G_FREE})
    status = np.empty((n_run, n_g), dtype=object)

    def law_of_g(g):
        return law0.replace(g=float(g))

    for r in range(n_run):
        values, status[r] = _model(law_of_g, g_run[r], measured["phi_bulk"][r],
                                   measured["gap_height"][r], modes)
        for k, v in values.items():
            model[k][r] = v
    return model, status


def _base_states(runs, paths: Sequence[str], law0, g_run: np.ndarray, modes: Sequence[int],
                 workers: int, carried: xr.Dataset | None):
    """The free modes on each run's measured base state: {omega0, quality} [run, mode, g]
    and the status [run, g]; a run given as NO_RUN_FILE (its path in `paths`) takes its
    from `carried` (carried_base_state)."""
    n_run, n_g = g_run.shape
    base = {k: np.full((n_run, len(modes), n_g), np.nan) for k in ("omega0", "quality")}
    status = np.empty((n_run, n_g), dtype=object)
    # ~0.5 s per run and g at H = 40, ~2.6 s at H = 80: the study's last job, so spread over
    # the cores it has (one solve per process: each is serial)
    solved = [r for r, f in enumerate(runs) if str(f) != NO_RUN_FILE]
    args = [(str(runs[r]), law0, list(g_run[r]), modes) for r in solved]
    with _solver_pool(workers) if workers > 1 and len(args) > 1 else \
            contextlib.nullcontext() as pool:
        results = (pool.map(_base_state, *zip(*args, strict=True)) if pool else
                   (_base_state(*a) for a in args))
        for r, (omega0, quality, run_status) in zip(solved, results, strict=True):
            base["omega0"][r], base["quality"][r], status[r] = omega0, quality, run_status
    for r in sorted(set(range(n_run)) - set(solved)):
        base["omega0"][r], base["quality"][r], status[r] = carried_base_state(
            carried, paths[r], law0, g_run[r], modes)
    return base, status


def _pooled_modes(measured: Mapping, pooled_runs: Sequence[Sequence[int]],
                  analyses: Sequence[xr.Dataset]) -> dict:
    """Per condition (the runs it pools), each mode's omega_0, Q and polarisation pooled over
    those replicas in which it is measured (with their errors' dof: the blocks - 1), and how
    many."""
    dof = np.array([float(a.attrs["mode_n_blocks"]) - 1 for a in analyses])
    n_cond, (n_mode, n_c) = len(pooled_runs), measured["omega0"].shape[1:]
    out = {f"pooled_{k}": np.full((n_cond, n_mode, n_c), np.nan) for k in
           ("omega0", "omega0_stderr", "quality", "quality_stderr")}
    out["pooled_n_replicas"] = np.zeros((n_cond, n_mode, n_c), dtype=int)
    out.update({f"pooled_{k}": np.full((n_cond, n_mode), np.nan) for k in
                ("polarisation_amplitude", "polarisation_amplitude_stderr",
                 "polarisation_phase", "polarisation_phase_stderr")})
    for c, members in enumerate(pooled_runs):
        for i in range(n_mode):
            for j in range(n_c):
                for q in ("omega0", "quality"):
                    value, err, n = _pool(measured[q][members, i, j],
                                          measured[f"{q}_stderr"][members, i, j], dof[members])
                    out[f"pooled_{q}"][c, i, j], out[f"pooled_{q}_stderr"][c, i, j] = value, err
                    out["pooled_n_replicas"][c, i, j] = n
            for q in ("polarisation_amplitude", "polarisation_phase"):
                value, err, _ = _pool(measured[q][members, i],
                                      measured[f"{q}_stderr"][members, i], dof[members])
                out[f"pooled_{q}"][c, i], out[f"pooled_{q}_stderr"][c, i] = value, err
    return out
