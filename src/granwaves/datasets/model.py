"""continuum.nc: the continuum model at the fitted rheology (docs/continuum.md).

- Per target phi of the forced study: g fitted by continuum.g_fit (the dissipative part of
  the forced response, with a frequency scale and a reactive scale that take up any offset
  of the model's resonance; profile-likelihood intervals) to the reference series at that
  phi (the condition with the fewest swept keys beyond phi, every replica), at its mean
  measured phi_bulk; and the resonance curves for the configured g values and the fitted g.
- Per spontaneous run: the model at the run's own measured bulk phi (its error propagated)
  and bulk shear rate (continuum.per_run.predict_run), at g = the first of the configured g
  values; pooled per condition like the DEM values (datasets.conditions).
- On a phi grid, for Fig. 2a: the no-free-parameter frequencies pi c / H and the forced
  model's phase-zero resonance.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import xarray as xr

from granwaves.config import RECORD_KEYS
from granwaves.continuum.forced import (
    frequency_prediction,
    resonance_curves,
    standing_wave_frequency,
)
from granwaves.continuum.g_fit import fit_g_at_state
from granwaves.continuum.per_run import predict_run
from granwaves.continuum.rheology_law import ModelInputError
from granwaves.contract.catalogue import build_dataset
from granwaves.contract.continuum import G_FIT_LONG_NAMES
from granwaves.contract.replicas import select_conditions
from granwaves.datasets.cf import swept_values
from granwaves.datasets.conditions import pool
from granwaves.datasets.defaults import (
    DEFAULT_G_VALUES,
    DEFAULT_N_OMEGA,
    DEFAULT_OMEGA_RATIO_RANGE,
)
from granwaves.datasets.rheology_fit import rheology_of
from granwaves.points import REPLICA_KEY, condition_path, point_path

# The Fig. 2a model line: N_PREDICTION phi values over the measured range +- PHI_MARGIN
# (each needs a root search of the forced problem), kept PHI_MARGIN away from phi_c.
N_PREDICTION = 25
PHI_MARGIN = 0.005
#: The model's per-run predictions (continuum.per_run.PREDICTED), as continuum.nc names them.
RUN_PREDICTIONS = {"omega_standing_wave": "model_omega_standing_wave",
                   "omega_phase_zero": "model_omega_phase_zero",
                   "omega0_oscillator": "model_omega0", "quality_oscillator": "model_quality"}


#: The forcing keys of a forced point: without them (and the seed) it names its spontaneous
#: reference condition.
FORCING_KEYS = ("omega_ratio", "forcing_amplitude", "forcing_direction")


def forced_condition(point: dict) -> str:
    """The condition of a forced point: its swept values without the tones and the seed."""
    return condition_path({k: v for k, v in point.items() if k != "omega_ratio"})


def reference_condition(point: dict) -> str:
    """The spontaneous condition a forced point is compared with: its swept values without
    the forcing keys (condition_path drops the record keys and the seed)."""
    return condition_path({k: v for k, v in point.items() if k not in FORCING_KEYS})


def series_points(forced: xr.Dataset) -> list[dict]:
    """Each forced point's series [point]: its swept values without omega_ratio and the
    record keys (the runs of one series, one replica, differ only in their tones and in how
    long each is recorded)."""
    return [{k: v for k, v in p.items() if k != "omega_ratio" and k not in RECORD_KEYS}
            for p in swept_values(forced)]


def forced_series(forced: xr.Dataset) -> dict[str, list[int]]:
    """{series: indices of its points} of the forced points (a series: one replica's runs,
    its path without omega_ratio)."""
    series: dict[str, list[int]] = {}
    for j, p in enumerate(series_points(forced)):
        series.setdefault(point_path(p), []).append(j)
    return series


def lockin_error_dof(forced: xr.Dataset, mask) -> float:
    """Degrees of freedom of the lock-in errors of the forced points `mask` [point]: their
    blocks - 1 (the fewest where the runs differ)."""
    return float(np.min(forced["lockin_blocks"].values[mask]) - 1)


def _g_fit(law, gap, forced, mask):
    """g fitted to the forced points `mask` [point] (model units), or None and why."""
    rate = forced["shear_rate_bulk"].values[mask]
    amp = forced["chi_amplitude_z"].values[mask] * rate
    try:
        return fit_g_at_state(law, float(forced["phi_bulk"].values[mask].mean()), gap,
                              forced["omega_code"].values[mask] / rate, amp,
                              forced["chi_amplitude_z_stderr"].values[mask] * rate,
                              forced["phase_z"].values[mask],
                              forced["phase_z_stderr"].values[mask],
                              sigma_dof=lockin_error_dof(forced, mask)), ""
    except (ModelInputError, ValueError, RuntimeError) as err:
        return None, str(err)


def _per_run(law, spontaneous: xr.Dataset, g: float) -> tuple[dict, dict]:
    """The model at each spontaneous run's state [run] and pooled per condition, over the
    run's bulk shear rate: {name: values}, {name: pooled values} (+ _stderr)."""
    law = law.replace(g=g)
    n_run = spontaneous.sizes["run"]
    per_run = {n: np.full(n_run, np.nan) for v in RUN_PREDICTIONS.values()
               for n in (v, f"{v}_stderr")}
    for i in range(n_run):
        run = spontaneous.isel(run=i)
        phi, rate = float(run["phi_bulk"]), float(run["shear_rate_bulk"])
        phi_err = float(run["phi_bulk_stderr"])
        try:
            pred = predict_run(law, float(run["gap_height"]), phi,
                               phi_err if np.isfinite(phi_err) else 0.0, rate)
        except ModelInputError:
            continue  # at or beyond the fitted phi_c: no prediction (NaN)
        for key, name in RUN_PREDICTIONS.items():
            scale = rate if key != "quality_oscillator" else 1.0
            per_run[name][i] = pred.value[key] / scale
            per_run[f"{name}_stderr"][i] = pred.stderr[key] / scale
    conditions = spontaneous["condition"].values.tolist()
    members = {c: [] for c in conditions}
    for i, c in enumerate(spontaneous["run_condition"].values):
        members[str(c)].append(i)
    stationary = spontaneous["stationarity_passed"].values.astype(bool)
    selected = select_conditions(members, stationary)
    pooled = {n: np.full(len(conditions), np.nan) for n in per_run}
    for c, name in enumerate(conditions):
        idx = np.asarray(selected[name].pooled)
        for key in RUN_PREDICTIONS.values():
            est = pool(per_run[key][idx], per_run[f"{key}_stderr"][idx], None)
            if est is not None:
                pooled[key][c], pooled[f"{key}_stderr"][c] = est.value, est.stderr
    return per_run, pooled


def reduce_continuum(rheology: xr.Dataset, spontaneous: xr.Dataset, forced: xr.Dataset,
                     g_values: Sequence[float] = DEFAULT_G_VALUES,
                     omega_ratio_range: tuple[float, float] = DEFAULT_OMEGA_RATIO_RANGE,
                     n_omega: int = DEFAULT_N_OMEGA) -> xr.Dataset:
    """results/datasets/continuum.nc: the model at the fitted rheology (module docstring).

    Resonance curves [phi, g, omega] for g_values plus the fitted g, in paper units (omega d
    sqrt(rho/P), |chi| sqrt(rho P)/d), at the fitted condition's mean phi_bulk; the fitted g
    with its intervals; the per-run and pooled predictions; the Fig. 2a frequencies over the
    bulk gamma_dot.
    """
    law = rheology_of(rheology)
    gap = float(np.unique(spontaneous["gap_height"].values)[0])
    targets = forced["param_phi"].values
    phis = np.unique(targets)
    points = swept_values(forced)
    conditions = np.array([forced_condition(p) for p in points])
    labels = [f"{g:g}" for g in g_values] + ["fitted"]
    amp = np.full((phis.size, len(labels), n_omega, 2), np.nan)
    phase = np.full_like(amp, np.nan)
    omega_paper = np.full((phis.size, n_omega), np.nan)
    g_out = {k: np.full(phis.size, np.nan) for k in G_FIT_LONG_NAMES}
    g_messages, fitted_conditions, references = [], [], []
    phis_mean = np.empty(phis.size)
    for i, phi_r in enumerate(phis):
        at_phi = targets == phi_r
        # the reference series: the fewest swept keys beyond phi (the base variant), then
        # the most points (all its replicas)
        rank = {}
        for k in np.flatnonzero(at_phi):
            extra = len(set(points[k]) - {"phi", REPLICA_KEY, "omega_ratio", *RECORD_KEYS})
            count = int(np.sum(at_phi & (conditions == conditions[k])))
            rank[conditions[k]] = (extra, -count)
        fitted = min(rank, key=rank.get)
        mask = at_phi & (conditions == fitted)
        fitted_conditions.append(fitted)
        references.append(reference_condition(points[int(np.flatnonzero(mask)[0])]))
        phi = phis_mean[i] = float(forced["phi_bulk"].values[mask].mean())
        fit, why = _g_fit(law, gap, forced, mask)
        if fit is not None:
            g_out["g_fitted"][i] = fit.g
            (g_out["g_one_sigma_low"][i], g_out["g_one_sigma_high"][i]) = fit.interval_one_sigma
            (g_out["g_95_low"][i], g_out["g_95_high"][i]) = fit.interval_95
            g_out["g_fit_chi2_per_dof"][i] = fit.goodness.chi2_per_dof
            g_out["g_frequency_scale"][i] = fit.frequency_scale
            g_out["g_reactive_scale"][i] = fit.reactive_scale
            why = fit.message
        g_messages.append(why)
        omega = standing_wave_frequency(law, phi, gap) * np.geomspace(*omega_ratio_range,
                                                                       n_omega)
        scale = np.sqrt(law.f(phi))  # chi [1/(rho gd)] -> chi sqrt(rho P)/d; omega / sqrt(f)
        omega_paper[i] = omega / scale
        for j, g in enumerate([*g_values, g_out["g_fitted"][i]]):
            if not np.isfinite(g):
                continue
            curves = resonance_curves(law.replace(g=float(g)), phi, gap, omega)
            for k, c in enumerate(("x", "z")):
                amp[i, j, :, k] = curves[f"amplitude_{c}"].values * scale
                phase[i, j, :, k] = curves[f"phase_{c}"].values
    grid = np.linspace(float(spontaneous["phi_bulk"].min()) - PHI_MARGIN,
                       min(float(spontaneous["phi_bulk"].max()) + PHI_MARGIN,
                           law.phi_c - PHI_MARGIN), N_PREDICTION)
    prediction = frequency_prediction(law, grid, gap)
    resonance = frequency_prediction(law, phis_mean, gap)
    model_g = float(g_values[0])
    per_run, pooled = _per_run(law, spontaneous, model_g)
    data = {
        "amplitude": amp, "phase": phase, "omega_paper": omega_paper, **g_out,
        "g_fit_message": np.asarray(g_messages),
        "omega_1": prediction["standing_wave_frequency"].values,
        "omega_resonance": prediction["zero_phase_frequency"].values,
        "omega_resonance_forced": resonance["zero_phase_frequency"].values,
        **per_run,
        **{f"{name}_pooled{s}": pooled[f"{name}{s}"] for name in RUN_PREDICTIONS.values()
           for s in ("", "_stderr")},
        "phi": phis, "phi_bulk": phis_mean, "g_condition": np.asarray(fitted_conditions),
        "g_reference_condition": np.asarray(references), "g": labels,
        "omega_index": np.arange(n_omega), "component": ["x", "z"], "phi_grid": grid,
        "phi_c_minus_phi": law.phi_c - grid, "run": spontaneous["run"].values,
        "condition": spontaneous["condition"].values,
    }
    return build_dataset("continuum", data, "granwaves workflow-reduce continuum",
                         {"gap_height": gap, "model_g": model_g,
                          **{f"rheology_{k}": float(v) for k, v in vars(law).items()
                             if k != "g"}})
