"""The replicas of each condition pooled (spontaneous.nc, dim `condition`; docs/analysis.md,
"Replicas and conditions").

A condition is a run's point without its seed (granwaves.points.condition_path); its
replicas are the runs that share it. Each quantity of contract.spontaneous.POOLED_QUANTITIES
is pooled over the replicas the replica policy selects (granwaves.contract.replicas: the
stationary ones) by analysis.pooling: pool_replicas where every
replica has a within-run error (random effects where they scatter beyond those errors),
mean_of_replicas where a run has none (the bulk shear rate; an ACF omega* without a
jackknife error). A condition none of whose replicas is stationary is pooled over all of
them and flagged (condition_stationary = 0): the fits leave it out.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence

import numpy as np
import xarray as xr

from granwaves.analysis.estimator_bias import acf_max_over_omega0
from granwaves.analysis.pooling import PooledEstimate, mean_of_replicas, pool_replicas
from granwaves.contract.replicas import select_conditions
from granwaves.contract.spontaneous import POOLED_FIELDS, POOLED_QUANTITIES
from granwaves.points import condition_point, group_replicas

NO_VALUE = "no replica with a value"


def pool(values: np.ndarray, stderrs: np.ndarray | None,
         dof: np.ndarray | None) -> PooledEstimate | None:
    """One condition's pooled quantity from its replicas' values [R] (NaN: no value), their
    within-run errors [R] (None: none) and those errors' dof [R]; None if no value."""
    ok = np.isfinite(values)
    if not ok.any():
        return None
    if stderrs is not None and np.all(np.isfinite(stderrs[ok]) & (stderrs[ok] > 0)):
        return pool_replicas(values[ok], stderrs[ok], None if dof is None else dof[ok])
    return mean_of_replicas(values[ok])


def _expected_acf_ratio(quality: float, quality_stderr: float) -> tuple[float, float]:
    """acf_max_over_omega0 at Q, and half its change over Q -/+ stderr (kept above 1/2)."""
    if not (np.isfinite(quality) and quality > 0.5):
        return math.nan, math.nan
    centre = float(acf_max_over_omega0(quality))
    if not np.isfinite(quality_stderr):
        return centre, math.nan
    low = float(acf_max_over_omega0(max(quality - quality_stderr, 0.5 + 1e-6)))
    high = float(acf_max_over_omega0(quality + quality_stderr))
    return centre, abs(high - low) / 2


def pool_conditions(runs: Sequence[str], points: Sequence[Mapping], groups: Sequence[str],
                    quantities: Mapping[str, tuple], stationary: np.ndarray) -> dict:
    """The conditions of the runs [run] and their pooled quantities (dim `condition`):
    {name: values} of spontaneous.nc.

    runs: paths; points: each run's point; groups: each run's comma-joined sweep groups;
    quantities: {name of POOLED_QUANTITIES: (values [run], stderrs [run] or None, dof [run]
    or None)}, NaN where a run has no value; stationary [run] bool.
    """
    conditions = group_replicas(points)
    selected = select_conditions(conditions, stationary)
    names = list(conditions)
    n_cond = len(names)
    out = {f"pooled_{q}{s}": np.full(n_cond, np.nan) for q, *_ in POOLED_QUANTITIES
           for s in POOLED_FIELDS if s != "_method"}
    methods = {q: [] for q, *_ in POOLED_QUANTITIES}
    n_pooled, cond_stationary, used_runs, cond_groups = [], [], [], []
    for c, name in enumerate(names):
        members = np.asarray(conditions[name])
        keep = np.asarray(selected[name].pooled)
        cond_stationary.append(int(selected[name].stationary))
        n_pooled.append(keep.size)
        used_runs.append(", ".join(runs[i] for i in keep))
        cond_groups.append(",".join(dict.fromkeys(
            g for i in members for g in groups[i].split(",") if g)))
        for q, *_ in POOLED_QUANTITIES:
            values, stderrs, dof = quantities[q]
            est = pool(values[keep], None if stderrs is None else stderrs[keep],
                       None if dof is None else dof[keep])
            if est is None:
                methods[q].append(NO_VALUE)
                continue
            for suffix, value in (("", est.value), ("_stderr", est.stderr),
                                  ("_between_sd", est.between_sd),
                                  ("_birge_ratio", est.birge_ratio),
                                  ("_dof", est.interval_dof),
                                  ("_max_weight", est.max_weight)):
                out[f"pooled_{q}{suffix}"][c] = value
            methods[q].append(est.method)
    data = {f"pooled_{q}_method": np.asarray(methods[q]) for q, *_ in POOLED_QUANTITIES}
    data.update(out)
    quality, quality_err = out["pooled_quality_oscillator"], out["pooled_quality_oscillator_stderr"]
    expected = np.array([_expected_acf_ratio(q, e) for q, e in zip(quality, quality_err,
                                                                    strict=True)])
    omega0, omega0_err = out["pooled_omega0_over_shear_rate"], \
        out["pooled_omega0_over_shear_rate_stderr"]
    acf, acf_err = out["pooled_omega_acf_over_shear_rate"], \
        out["pooled_omega_acf_over_shear_rate_stderr"]
    measured = acf / omega0
    first = [conditions[n][0] for n in names]
    data.update({
        "n_replicas": np.array([len(conditions[n]) for n in names]),
        "n_pooled": np.asarray(n_pooled),
        "condition_stationary": np.asarray(cond_stationary),
        "condition_runs": np.asarray(used_runs),
        "acf_over_omega0_expected": expected[:, 0],
        "acf_over_omega0_expected_stderr": expected[:, 1],
        "acf_over_omega0_measured": measured,
        "acf_over_omega0_measured_stderr": np.abs(measured) * np.hypot(acf_err / acf,
                                                                       omega0_err / omega0),
        "condition": np.asarray(names),
        "condition_group": np.asarray(cond_groups),
        "condition_swept_values": np.asarray(
            [json.dumps(condition_point(points[i]), sort_keys=True) for i in first]),
    })
    return data


def condition_values(ds: xr.Dataset) -> list[dict]:
    """Each condition's swept values {key: value} (the condition_swept_values coordinate)."""
    return [json.loads(str(s)) for s in ds["condition_swept_values"].values]


def in_group(groups, group: str) -> np.ndarray:
    """Boolean mask of the comma-separated sweep-group lists `groups` that hold `group`."""
    return np.array([group in str(g).split(",") for g in groups], dtype=bool)


def in_condition_group(ds: xr.Dataset, group: str) -> np.ndarray:
    """Boolean mask [condition] of the conditions with a run in sweep group `group`."""
    return in_group(ds["condition_group"].values, group)
