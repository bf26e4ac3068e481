"""g.nc: the bulk viscosity g per forced condition (docs/continuum.md, "g in the wall cell"
and "g in the bulk").

- Wall cell, per forced condition (per phi and variant): g on the base-state model
  (continuum.g_wall), every forced run on its own base state at its own bulk phi, the
  amplitude scale fixed, with the systematic parts of the base-state choices; beside it the
  uniform model's fit at the condition's mean phi, with its frequency and reactive scales
  (continuum.nc's) and without them.
- The base states: the published study keeps no run files, so no measured profile; what it
  keeps is each reference run's mode 1 on its measured base state (dispersion.nc). Each
  run's base state is the layered template (continuum.g_wall.layered_state) whose depth and
  shear-rate rise are calibrated so that its mode 1 is the reference condition's on the
  measured base state (|omega| and Q: condition_base_state_omega0 and _quality at
  dispersion.nc's first numeric g), then placed at the run's own phi. The template's layer
  width is one more systematic.
- Lees-Edwards cell: forced points with param_cell = lees_edwards (k_1 = 2 pi /
  param_gap_height), g on the periodic model (continuum.g_bulk) at the runs' measured
  pressure (f = P, f' = P f_law'/f_law; mu the law's: forced.nc holds no shear stress), with
  and without rescaling; empty where there are none.
- The damping of the spontaneous Lees-Edwards modes, per condition of bulk.nc (every L_z,
  phi and variant it holds): g from the replicas' pooled Q of u_hat_z's modes (its error
  carries their scatter) against the periodic model's Q(k_n; g) (continuum.g_bulk
  .fit_g_from_quality), read as the DEM reads its spectra ("oscillator", the result) and as
  the pole ("free"), at the condition's measured state (its pooled P and mu: bulk_state);
  empty without bulk.nc.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from granwaves.continuum import g_wall
from granwaves.continuum.g_bulk import (
    READINGS,
    bulk_state,
    fit_g_bulk_response,
    fit_g_from_quality,
    model_quality,
)
from granwaves.continuum.g_fit import fit_g_at_state
from granwaves.continuum.rheology_law import ModelInputError
from granwaves.contract.bulk_viscosity import WALL_CHOICES
from granwaves.contract.catalogue import build_dataset
from granwaves.datasets.cf import swept_values
from granwaves.datasets.model import forced_condition, lockin_error_dof, reference_condition
from granwaves.datasets.rheology_fit import rheology_of
from granwaves.errors import GranwavesError

LEES_EDWARDS = "lees_edwards"
FIT_FIELDS = ("", "_one_sigma_low", "_one_sigma_high", "_95_low", "_95_high",
              "_chi2_per_dof")
#: The g.nc prefix of each reading of the modes' Q (continuum.g_bulk.READINGS).
DAMPING = {"oscillator": "g_damping", "free": "g_damping_free"}
DAMPING_SCALARS = ("bulk_spontaneous_phi_bulk", "bulk_spontaneous_length_z",
                   "bulk_spontaneous_pressure", "bulk_spontaneous_mu",
                   "bulk_spontaneous_n_pooled")


def _tones(forced: xr.Dataset, idx) -> dict:
    """The tones of points idx in model units (omega / gamma_dot_bulk, |chi| gamma_dot_bulk)."""
    rate = forced["shear_rate_bulk"].values[idx]
    return {"omega": forced["omega_code"].values[idx] / rate,
            "amplitude": forced["chi_amplitude_z"].values[idx] * rate,
            "amplitude_stderr": forced["chi_amplitude_z_stderr"].values[idx] * rate,
            "phase": forced["phase_z"].values[idx],
            "phase_stderr": forced["phase_z_stderr"].values[idx]}


def _fit_values(out: dict, prefix: str, i: int, fit) -> None:
    out[prefix][i] = fit.g
    (out[f"{prefix}_one_sigma_low"][i], out[f"{prefix}_one_sigma_high"][i]) = \
        fit.interval_one_sigma
    out[f"{prefix}_95_low"][i], out[f"{prefix}_95_high"][i] = fit.interval_95
    out[f"{prefix}_chi2_per_dof"][i] = fit.goodness.chi2_per_dof
    out[f"{prefix}_message"][i] = fit.message


def _empty(prefixes, n: int) -> dict:
    out = {f"{p}{f}": np.full(n, np.nan) for p in prefixes for f in FIT_FIELDS}
    out.update({f"{p}_message": np.full(n, "", dtype=object) for p in prefixes})
    return out


def _carried_mode(dispersion: xr.Dataset, reference: str):
    """(omega0, Q, g, gap, phi) of mode 1 on the reference condition's measured base state."""
    labels = [str(v) for v in dispersion["g"].values]
    numeric = [j for j, v in enumerate(labels) if _is_number(v)]
    conditions = [str(c) for c in dispersion["condition"].values]
    if not numeric or reference not in conditions:
        raise ModelInputError([f"reference condition {reference}: not in dispersion.nc with a "
                               "numeric g; allowed: a dispersion.nc that holds it"])
    c, j = conditions.index(reference), numeric[0]
    sel = {"condition": c, "mode": 0, "g": j}
    return (float(dispersion["condition_base_state_omega0"].isel(sel)),
            float(dispersion["condition_base_state_quality"].isel(sel)), float(labels[j]),
            float(dispersion["condition_gap_height"].values[c]),
            float(dispersion["condition_phi_bulk"].values[c]))


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _wall_condition(law, forced, mask, reference, dispersion, out, i):
    """Fill row i of `out` for the wall-cell condition of points `mask`."""
    omega0, quality, g_ref, gap, phi_ref = _carried_mode(dispersion, reference)
    out["gap_height"][i] = gap
    out["base_state_omega0_carried"][i], out["base_state_quality_carried"][i] = omega0, quality
    law_ref = law.replace(g=g_ref)
    widths = (g_wall.TEMPLATE_DECAY_LENGTH, *g_wall.TEMPLATE_DECAY_LENGTHS_SYSTEMATIC)
    target_q = quality if math.isfinite(quality) else None
    templates = {w: g_wall.calibrate_template(law_ref, phi_ref, gap, omega0, target_q, w)
                 for w in widths}
    nominal = templates[g_wall.TEMPLATE_DECAY_LENGTH]
    out["template_depth"][i], out["template_rate_per_phi"][i] = (nominal.depth,
                                                                 nominal.rate_per_phi)
    out["template_mismatch"][i] = max(t.mismatch for t in templates.values())

    idx = np.flatnonzero(mask)
    runs = list(dict.fromkeys(forced["run"].values[idx].tolist()))
    per_run = [idx[forced["run"].values[idx] == r] for r in runs]
    tones = [_tones(forced, j) for j in per_run]
    phis = [float(forced["phi_bulk"].values[j[0]]) for j in per_run]
    phi_error = float(np.std(phis, ddof=1)) if len(phis) > 1 else 0.0
    out["phi_error"][i], out["n_runs"][i], out["n_tones"][i] = phi_error, len(runs), idx.size
    series = g_wall.RunSeries(phi_bulk=tuple(phis), **{k: tuple(t[k] for t in tones) for k in
                                                       tones[0]},
                              sigma_dof=lockin_error_dof(forced, mask))

    def base_of(phi, choice):
        template = templates[choice.decay_length]
        return g_wall.layered_state(law, phi, gap, template.depth, template.decay_length,
                                    choice.wall_position, template.rate_per_phi)

    result = g_wall.fit_g_wall_cell(law, series, base_of,
                                    g_wall.systematic_choices(phi_error, template=True))
    _fit_values(out, "g_wall", i, result.nominal)
    out["g_wall_systematic_low"][i] = result.systematic_low
    out["g_wall_systematic_high"][i] = result.systematic_high
    out["g_wall_total_95_low"][i], out["g_wall_total_95_high"][i] = result.interval_95
    for k, name in enumerate(WALL_CHOICES):
        out["g_wall_choice"][i, k] = result.by_choice.get(name, math.nan)
    free = result.free_amplitude
    out["g_wall_free_amplitude"][i] = free.g
    out["g_wall_free_amplitude_95_low"][i], out["g_wall_free_amplitude_95_high"][i] = \
        free.interval_95
    out["amplitude_scale_free"][i] = free.amplitude_scale



def _uniform_condition(law, forced, mask, gap, out, i):
    """The uniform model's fits (with and without s, B) at the condition's mean phi_bulk."""
    t = _tones(forced, np.flatnonzero(mask))
    phi_mean = float(forced["phi_bulk"].values[mask].mean())
    for prefix, rescale in (("g_uniform_rescaled", True), ("g_uniform", False)):
        try:
            fit = fit_g_at_state(law, phi_mean, gap, t["omega"], t["amplitude"],
                                 t["amplitude_stderr"], t["phase"], t["phase_stderr"],
                                 sigma_dof=lockin_error_dof(forced, mask), rescale=rescale)
        except (GranwavesError, ValueError, RuntimeError) as err:
            out[f"{prefix}_message"][i] = f"no fit: {err}"
            continue
        _fit_values(out, prefix, i, fit)
        if rescale:
            out["g_uniform_frequency_scale"][i] = fit.frequency_scale
            out["g_uniform_reactive_scale"][i] = fit.reactive_scale


def _bulk_condition(law, forced, mask, out, i):
    idx = np.flatnonzero(mask)
    length = float(forced["param_gap_height"].values[idx[0]])
    phi = float(forced["phi_bulk"].values[idx].mean())
    out["bulk_phi_bulk"][i], out["bulk_length_z"][i], out["bulk_n_tones"][i] = (phi, length,
                                                                                 idx.size)
    rate = forced["shear_rate_bulk"].values[idx]
    pressure = float(np.mean(forced["pressure"].values[idx] / rate**2))
    out["bulk_pressure"][i] = pressure
    t = _tones(forced, idx)
    fit = fit_g_bulk_response(bulk_state(law, phi, pressure), 2 * math.pi / length, t["omega"],
                              t["amplitude"], t["amplitude_stderr"], t["phase"],
                              t["phase_stderr"], sigma_dof=lockin_error_dof(forced, mask))
    _fit_values(out, "g_bulk", i, fit.unscaled)
    _fit_values(out, "g_bulk_rescaled", i, fit.rescaled)
    out["g_bulk_frequency_scale"][i] = fit.rescaled.frequency_scale
    out["g_bulk_reactive_scale"][i] = fit.rescaled.reactive_scale


def _damping_condition(law, bulk: xr.Dataset, c: int, out: dict, i: int) -> None:
    """Row i of the spontaneous Lees-Edwards section from condition c of bulk.nc: g from the
    pooled Q of u_hat_z's modes, each reading on the modes it can read (a mode without a
    model Q at g = 0, overdamped at every g, is left out and named)."""
    cond = bulk.isel(condition=c)
    modes = [int(n) for n in bulk["mode"].values]
    length = float(cond["condition_gap_height"])
    k = 2 * math.pi * np.asarray(modes, float) / length
    quality = {name: cond[f"pooled_quality{suffix}"].sel(component="z").values
               for name, suffix in (("value", ""), ("stderr", "_stderr"), ("dof", "_dof"))}
    measured = (np.isfinite(quality["value"]) & np.isfinite(quality["stderr"])
                & (quality["stderr"] > 0))
    state = bulk_state(law, float(cond["condition_phi_bulk"]),
                       float(cond["pooled_pressure_scaled"]), float(cond["pooled_mu"]))
    out["bulk_spontaneous_phi_bulk"][i] = state.phi
    out["bulk_spontaneous_length_z"][i] = length
    out["bulk_spontaneous_pressure"][i], out["bulk_spontaneous_mu"][i] = state.f, state.mu
    out["bulk_spontaneous_n_pooled"][i] = int(cond["condition_n_pooled"])
    # the pooled Q's errors have their own dof (Student-t; none recorded: exact)
    dofs = np.where(np.isfinite(quality["dof"]) & (quality["dof"] > 0), quality["dof"],
                    math.inf)
    for reading in READINGS:
        prefix = DAMPING[reading]
        readable = np.isfinite(model_quality(state, k, [0.0], reading)[0])
        use = measured & readable
        left_out = [f"mode {n}: no model Q at g = 0 ({reading} reading)"
                    for n, m, r in zip(modes, measured, readable, strict=True) if m and not r]
        out[f"{prefix}_modes"][i] = ", ".join(str(n) for n, u in zip(modes, use, strict=True)
                                              if u)
        try:
            fit = fit_g_from_quality(state, k[use], quality["value"][use],
                                     quality["stderr"][use], reading, sigma_dof=dofs[use])
        except (GranwavesError, ValueError, RuntimeError) as err:
            out[f"{prefix}_message"][i] = "; ".join([f"no fit: {err}", *left_out])
            continue
        _fit_values(out, prefix, i, fit)
        out[f"{prefix}_dof"][i] = fit.goodness.dof
        out[f"{prefix}_interval_dof"][i] = fit.goodness.interval_dof
        out[f"{prefix}_message"][i] = "; ".join(m for m in (fit.message, *left_out) if m)


WALL_SCALARS = ("phi", "phi_bulk", "phi_error", "gap_height", "n_runs", "n_tones",
                "g_wall_systematic_low", "g_wall_systematic_high", "g_wall_total_95_low",
                "g_wall_total_95_high", "g_wall_free_amplitude", "g_wall_free_amplitude_95_low",
                "g_wall_free_amplitude_95_high", "amplitude_scale_free",
                "base_state_omega0_carried", "base_state_quality_carried", "template_mismatch",
                "template_depth", "template_rate_per_phi", "g_uniform_frequency_scale",
                "g_uniform_reactive_scale")


def _cells_and_conditions(forced: xr.Dataset, default_cell: str):
    """(points, condition name per point, True where a point is the Lees-Edwards cell's)."""
    points = swept_values(forced)
    conditions = np.array([forced_condition(p) for p in points])
    cells = (forced["param_cell"].values.astype(str) if "param_cell" in forced.coords
             else np.full(len(points), default_cell))
    return points, conditions, cells == LEES_EDWARDS


def _damping(law, bulk: xr.Dataset | None) -> dict:
    """The spontaneous Lees-Edwards section: one row per condition of bulk.nc (none
    without it)."""
    names = [] if bulk is None else [str(c) for c in bulk["condition"].values]
    m = len(names)
    out = {**_empty(DAMPING.values(), m), **{k: np.full(m, np.nan) for k in DAMPING_SCALARS},
           **{f"{p}{f}": np.full(m, np.nan) for p in DAMPING.values()
              for f in ("_dof", "_interval_dof")},
           **{f"{p}_modes": np.full(m, "", dtype=object) for p in DAMPING.values()}}
    for i in range(m):
        try:
            _damping_condition(law, bulk, i, out, i)
        except (GranwavesError, ValueError, RuntimeError) as err:
            for prefix in DAMPING.values():
                out[f"{prefix}_message"][i] = f"no fit: {err}"
    out["bulk_spontaneous_condition"] = np.asarray(names, dtype=str)
    for key in [f"{p}_modes" for p in DAMPING.values()]:
        out[key] = np.asarray(out[key], dtype=str)
    return out


def reduce_g(forced: xr.Dataset, rheology: xr.Dataset, dispersion: xr.Dataset,
             bulk_forced: xr.Dataset | None = None,
             bulk: xr.Dataset | None = None) -> xr.Dataset:
    """results/datasets/g.nc (module docstring) from forced.nc, rheology.nc and dispersion.nc
    (the study's, or the published one carried over), the Lees-Edwards cell's forced
    points from bulk_forced.nc (forced.nc's spec; the wall cell's datasets hold none) and its
    spontaneous modes from bulk.nc."""
    law = rheology_of(rheology)
    points, conditions, lees_edwards = _cells_and_conditions(forced, "walls")
    in_walls = ~lees_edwards
    wall_names = list(dict.fromkeys(conditions[in_walls].tolist()))
    bulk_source = forced if bulk_forced is None else bulk_forced
    bulk_points, bulk_conditions, in_bulk = (
        (points, conditions, lees_edwards) if bulk_forced is None
        else _cells_and_conditions(bulk_forced, LEES_EDWARDS))
    bulk_names = list(dict.fromkeys(bulk_conditions[in_bulk].tolist()))
    bulk_references = [reference_condition(bulk_points[int(np.flatnonzero(
        in_bulk & (bulk_conditions == name))[0])]) for name in bulk_names]
    n, m = len(wall_names), len(bulk_names)
    wall = {**_empty(("g_wall", "g_uniform_rescaled", "g_uniform"), n),
            **{k: np.full(n, np.nan) for k in WALL_SCALARS},
            "g_wall_choice": np.full((n, len(WALL_CHOICES)), np.nan)}
    references = []
    for i, name in enumerate(wall_names):
        mask = in_walls & (conditions == name)
        first = int(np.flatnonzero(mask)[0])
        references.append(reference_condition(points[first]))
        wall["phi"][i] = float(forced["param_phi"].values[first])
        wall["phi_bulk"][i] = float(forced["phi_bulk"].values[mask].mean())
        try:
            _wall_condition(law, forced, mask, references[-1], dispersion, wall, i)
        except (GranwavesError, ValueError, RuntimeError) as err:
            wall["g_wall_message"][i] = f"no fit: {err}"
        if np.isfinite(wall["gap_height"][i]):
            _uniform_condition(law, forced, mask, wall["gap_height"][i], wall, i)
        else:
            wall["g_uniform_message"][i] = wall["g_uniform_rescaled_message"][i] = \
                wall["g_wall_message"][i]
    lees = {**_empty(("g_bulk", "g_bulk_rescaled"), m),
            **{k: np.full(m, np.nan) for k in ("bulk_phi_bulk", "bulk_length_z", "bulk_pressure",
                                               "bulk_n_tones", "g_bulk_frequency_scale",
                                               "g_bulk_reactive_scale")}}
    for i, name in enumerate(bulk_names):
        try:
            _bulk_condition(law, bulk_source, in_bulk & (bulk_conditions == name), lees, i)
        except (GranwavesError, ValueError, RuntimeError) as err:
            lees["g_bulk_message"][i] = f"no fit: {err}"
    data = {**wall, **lees, **_damping(law, bulk),
            "condition": np.asarray(wall_names, dtype=str),
            "reference_condition": np.asarray(references, dtype=str),
            "choice": np.asarray(WALL_CHOICES),
            "bulk_condition": np.asarray(bulk_names, dtype=str),
            "bulk_reference_condition": np.asarray(bulk_references, dtype=str)}
    for key in [k for k in data if k.endswith("_message")]:
        data[key] = np.asarray(data[key], dtype=str)
    labels = [str(v) for v in dispersion["g"].values]
    return build_dataset("g", data, "granwaves workflow-reduce g", {
        "base_state_g": float(next((v for v in labels if _is_number(v)), math.nan)),
        "template_decay_length": g_wall.TEMPLATE_DECAY_LENGTH,
        "base_state_source": "the layered template (continuum.g_wall.layered_state) "
                             "calibrated to the reference condition's mode 1 (|omega| and Q) "
                             "on its measured base state (dispersion.nc "
                             "condition_base_state_omega0, condition_base_state_quality), at "
                             "each run's own bulk phi",
        **{f"rheology_{k}": float(v) for k, v in vars(law).items() if k != "g"}})
