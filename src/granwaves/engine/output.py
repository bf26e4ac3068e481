"""The run Dataset of docs/run-file.md, built from a finished State.

Measured scalars (attributes): time averages over the record of the wall stresses, the
bulk phi and the bulk shear rate (slope of the time-averaged u_x(z) over the bins whose
centres lie in the central half), and the paper's dimensionless numbers from them.
"""

from __future__ import annotations

import json
import logging
import math

import numpy as np
import xarray as xr

from granwaves.config import TONE_DIRECTIONS, RunConfig
from granwaves.contract.build import build
from granwaves.contract.replicas import halves_drift, passes
from granwaves.contract.run_file import RUN_FILE, config_attrs
from granwaves.engine.integrate import (
    SR_KE,
    SR_MAX_OV,
    SR_MEAN_OV,
    SR_N_BULK,
    SR_N_CONTACTS,
    SR_P_BOTTOM,
    SR_P_TOP,
    SR_PHI_BULK,
    SR_SXX,
    SR_SXZ,
    SR_SZZ,
    SR_TAU_BOTTOM,
    SR_TAU_TOP,
)
from granwaves.engine.schedule import Schedule
from granwaves.engine.state import State
from granwaves.errors import AnalysisError
from granwaves.io import provenance_attrs
from granwaves.measure.sample import PR_AREA, PR_MASS, PR_MUX, PR_MUX2, PR_MUZ, PR_MUZ2
from granwaves.versions import PHYSICS_ATTR, PHYSICS_VERSION

log = logging.getLogger("granwaves.engine")

#: Run-file time series (units and long names: granwaves.contract.run_file) -> row of `series`.
_SERIES = {"pressure_bottom": SR_P_BOTTOM, "pressure_top": SR_P_TOP,
           "shear_stress_bottom": SR_TAU_BOTTOM, "shear_stress_top": SR_TAU_TOP,
           "bulk_stress_xx": SR_SXX, "bulk_stress_zz": SR_SZZ, "bulk_stress_xz": SR_SXZ,
           "kinetic_energy": SR_KE, "max_overlap": SR_MAX_OV, "mean_overlap": SR_MEAN_OV,
           "n_contacts": SR_N_CONTACTS, "phi_bulk_series": SR_PHI_BULK}
#: The series of the walls (a Lees-Edwards cell has none).
_WALL_SERIES = ("pressure_bottom", "pressure_top", "shear_stress_bottom", "shear_stress_top")


def build_dataset(cfg: RunConfig, state: State, sched: Schedule) -> xr.Dataset:
    """The run file's Dataset (docs/run-file.md) from the state at the end of the record;
    names, dims, units and long names from granwaves.contract.run_file."""
    g, rec = state.grains, state.record
    n = state.n_free
    dt = cfg.time_step
    length = state.length
    gap = cfg.gap_height
    rec_start = state.params.record_start
    k = np.arange(sched.n_samples)
    time = ((k + 1) * sched.n_sample - 1) * dt
    series = rec.series
    values = {"time": time, "strain": cfg.shear_rate * time,
              "mode": np.arange(1, cfg.n_modes + 1),
              "u_hat_x": rec.u_hat[0].copy(), "u_hat_z": rec.u_hat[1].copy(),
              **{name: series[row].copy() for name, row in _SERIES.items()},
              **_profiles(cfg, rec.prof, sched.n_samples, length),
              **_forcing(cfg),
              "grain_x": g.pos[:n, 0].copy(), "grain_z": g.pos[:n, 1].copy(),
              "grain_diameter": g.diameter.copy()}
    if cfg.lees_edwards:  # no walls: the stresses are the bulk's, over the whole cell
        for name in _WALL_SERIES:
            del values[name]
        values.update({"pressure": -series[SR_SZZ], "shear_stress": series[SR_SXZ].copy(),
                       "u_hat_x_cos": rec.u_hat_cos[0].copy(),
                       "u_hat_z_cos": rec.u_hat_cos[1].copy(),
                       "density_hat_sin": rec.density_hat[0].copy(),
                       "density_hat_cos": rec.density_hat[1].copy()})
    else:
        values.update({"pressure": 0.5 * (series[SR_P_BOTTOM] + series[SR_P_TOP]),
                       "shear_stress": 0.5 * (series[SR_TAU_BOTTOM] + series[SR_TAU_TOP]),
                       "wall_x": g.pos[n:, 0].copy(), "wall_z": g.pos[n:, 1].copy(),
                       "wall_diameter": 2.0 * g.rad[n:]})
    attrs = config_attrs(cfg)
    attrs.update(_measured_attrs(cfg, values, state, sched, length, gap, rec_start))
    attrs.update({**provenance_attrs(), PHYSICS_ATTR: PHYSICS_VERSION})
    return build(RUN_FILE, values, attrs)


def _profiles(cfg, prof, n_samples, length) -> dict:
    n_bins = prof.shape[1]
    bw = cfg.gap_height / n_bins
    m = np.where(prof[PR_MASS] > 0, prof[PR_MASS], np.nan)
    ux = prof[PR_MUX] / m
    uz = prof[PR_MUZ] / m
    return {"z": (np.arange(n_bins) + 0.5) * bw,
            "phi_profile": prof[PR_AREA] / (n_samples * length * bw),
            "u_x_profile": ux,
            "u_x_rms": np.sqrt(np.maximum(prof[PR_MUX2] / m - ux * ux, 0.0)),
            "u_z_rms": np.sqrt(np.maximum(prof[PR_MUZ2] / m - uz * uz, 0.0))}


def _forcing(cfg) -> dict:
    tones = cfg.forcing
    return {"forcing_direction": np.array([TONE_DIRECTIONS.index(t.direction) for t in tones],
                                          np.int32),
            "forcing_force_per_grain": np.array([t.amplitude for t in tones], float),
            "forcing_angular_frequency": np.array([t.angular_frequency for t in tones],
                                                  float)}


def bulk_shear_rate(z: np.ndarray, u_x: np.ndarray, gap: float) -> float:
    """Least-squares slope of u_x(z) [1/time] over the bins with centres in [H/4, 3H/4]."""
    sel = (z >= 0.25 * gap) & (z <= 0.75 * gap) & np.isfinite(u_x)
    return float(np.polyfit(z[sel], u_x[sel], 1)[0])


def halves_agree(x: np.ndarray) -> tuple[bool, float, float]:
    """(agree, mean2 - mean1, combined standard error) of the record's two halves: the
    replica policy's stationarity test (granwaves.contract.replicas); a record of fewer
    than 20 samples does not agree (NaN drift)."""
    try:
        drift, error = halves_drift(x)
    except AnalysisError:
        return False, math.nan, math.nan
    return passes(drift, error), drift, error


def _measured_attrs(cfg, values, state, sched, length, gap, rec_start) -> dict:
    """The measured attributes from the run file's `values` {name: array}."""
    n = state.n_free
    p = float(values["pressure"].mean())
    tau = float(values["shear_stress"].mean())
    phi_bulk = float(values["phi_bulk_series"].mean())
    gdot = bulk_shear_rate(values["z"], values["u_x_profile"], gap)
    bulk_height = gap if cfg.lees_edwards else 0.5 * gap
    n_density = float(state.record.series[SR_N_BULK].mean()) / (length * bulk_height)
    grain_area = float(np.sum(np.pi * state.grains.diameter ** 2 / 4.0))
    missed = abs(phi_bulk - cfg.phi) > cfg.phi_tolerance
    if missed:
        log.warning("PHI TARGET MISSED: measured bulk phi %.5f, target %.5f, tolerance %.4g "
                    "(run seed %d); the run is kept and marked phi_target_missed = 1",
                    phi_bulk, cfg.phi, cfg.phi_tolerance, cfg.seed)
    stat_p, drift_p, err_p = halves_agree(values["pressure"])
    stat_t, drift_t, err_t = halves_agree(values["shear_stress"])
    forcing = [n_density * t.amplitude / p for t in cfg.forcing] if p > 0 else []
    n_wall = state.params.n_wall_bottom
    return {
        "pressure": p, "shear_stress": tau, "mu": tau / p if p > 0 else math.nan,
        "phi_bulk": phi_bulk,
        "phi_bulk_std": float(values["phi_bulk_series"].std()),
        "phi_global": grain_area / (length * gap),
        "shear_rate_bulk": gdot, "shear_rate_nominal": cfg.shear_rate,
        "inertial_number": gdot / math.sqrt(p) if p > 0 else math.nan,
        "kappa_n": cfg.kn / p if p > 0 else math.nan,
        "kappa_t": cfg.kt / p if p > 0 else math.nan,
        "number_density": n_density,
        "forcing_in_P_per_d": json.dumps(forcing),
        "time_step": cfg.time_step, "contact_duration": cfg.contact_duration,
        "cell_length": length, "record_start_time": rec_start * cfg.time_step,
        "preparation_strain": sched.growth_steps / sched.steps_per_strain,
        "steps_per_sample": sched.n_sample,
        "n_steps": state.counters.step,
        "neighbour_rebuilds": state.counters.n_rebuilds,
        "wall_grains_per_wall": n_wall,
        "wall_grain_spacing": length / n_wall if n_wall else math.nan,
        "wall_shift_bottom": state.counters.shift_bottom,
        "image_offset": (state.counters.shift_top - state.counters.shift_bottom) % length,
        "length_feedback": json.dumps(state.meta["feedback"]),
        "stationary": int(stat_p and stat_t),
        "pressure_drift": drift_p, "pressure_drift_error": err_p,
        "shear_stress_drift": drift_t, "shear_stress_drift_error": err_t,
        "mean_overlap_record": float(values["mean_overlap"].mean()),
        "phi_target_missed": int(missed),
        "n_free_grains": n,
    }
