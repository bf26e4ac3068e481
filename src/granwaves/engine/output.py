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

from granwaves.config import RunConfig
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
from granwaves.io import provenance_attrs
from granwaves.measure.sample import PR_AREA, PR_MASS, PR_MUX, PR_MUX2, PR_MUZ, PR_MUZ2

log = logging.getLogger("granwaves.engine")

#: Blocks per half of the record for the stationarity test's standard errors.
STATIONARITY_BLOCKS = 5
#: First and second half of the record agree if their means differ by less than this many
#: combined standard errors (block averages).
STATIONARITY_SIGMAS = 3.0

_SERIES = {  # name: (row, units, long_name)
    "pressure_bottom": (SR_P_BOTTOM, "code force/length",
                        "normal force per unit length on the bottom wall, compressive > 0"),
    "pressure_top": (SR_P_TOP, "code force/length",
                     "normal force per unit length on the top wall, compressive > 0"),
    "shear_stress_bottom": (SR_TAU_BOTTOM, "code force/length",
                            "tangential force per unit length on the bottom wall"),
    "shear_stress_top": (SR_TAU_TOP, "code force/length",
                         "tangential force per unit length on the top wall"),
    "bulk_stress_xx": (SR_SXX, "code force/length", "bulk stress xx, central half, tension > 0"),
    "bulk_stress_zz": (SR_SZZ, "code force/length", "bulk stress zz, central half, tension > 0"),
    "bulk_stress_xz": (SR_SXZ, "code force/length", "bulk stress xz, central half, tension > 0"),
    "kinetic_energy": (SR_KE, "code energy", "kinetic energy of the free grains (trans + rot)"),
    "max_overlap": (SR_MAX_OV, "d", "largest contact overlap"),
    "mean_overlap": (SR_MEAN_OV, "d", "mean contact overlap"),
    "n_contacts": (SR_N_CONTACTS, "1", "grain-grain plus grain-wall contacts"),
    "phi_bulk_series": (SR_PHI_BULK, "1", "area fraction of the central half of the gap"),
}


def build_dataset(cfg: RunConfig, state: State, sched: Schedule) -> xr.Dataset:
    """The run file's Dataset (docs/run-file.md) from the state at the end of the record."""
    g = state.grains
    n = state.n_free
    dt = cfg.time_step
    length = state.length
    gap = cfg.gap_height
    rec_start = state.params.record_start
    k = np.arange(sched.n_samples)
    time = ((k + 1) * sched.n_sample - 1) * dt
    series = state.record.series
    ds = xr.Dataset(coords={
        "time": ("time", time, {"units": "code time", "long_name": "time since the start "
                                "of the record"}),
        "strain": ("time", cfg.shear_rate * time, {"units": "1", "long_name":
                                                   "nominal strain since the record start"}),
        "mode": ("mode", np.arange(1, cfg.n_modes + 1),
                 {"units": "1", "long_name": "n of the projection on sin(n pi z / H)"}),
    })
    for comp, row in (("x", 0), ("z", 1)):
        ds[f"u_hat_{comp}"] = (("mode", "time"), state.record.u_hat[row].copy(), {
            "units": "d gamma_dot (code velocity)",
            "long_name": f"projection of v_{comp} on sin(n pi z/H), 2 sum m v sin / sum m"})
    for name, (row, units, long_name) in _SERIES.items():
        ds[name] = ("time", series[row].copy(), {"units": units, "long_name": long_name})
    ds["pressure"] = ("time", 0.5 * (series[SR_P_BOTTOM] + series[SR_P_TOP]),
                      {"units": ds["pressure_top"].attrs["units"],
                       "long_name": "mean wall normal stress P(t)"})
    ds["shear_stress"] = ("time", 0.5 * (series[SR_TAU_BOTTOM] + series[SR_TAU_TOP]),
                          {"units": ds["pressure_top"].attrs["units"],
                           "long_name": "mean wall shear stress tau(t)"})
    _add_profiles(ds, cfg, state.record.prof, sched.n_samples, length)
    _add_forcing(ds, cfg)
    wall_x, wall_z = g.pos[n:, 0].copy(), g.pos[n:, 1].copy()
    ds["grain_x"] = ("grain", g.pos[:n, 0].copy(), {"units": "d", "long_name": "final x"})
    ds["grain_z"] = ("grain", g.pos[:n, 1].copy(), {"units": "d", "long_name": "final z"})
    ds["grain_diameter"] = ("grain", g.diameter.copy(), {"units": "d",
                                                            "long_name": "grain diameter"})
    ds["wall_x"] = ("wall_grain", wall_x, {"units": "d", "long_name": "final wall-grain x"})
    ds["wall_z"] = ("wall_grain", wall_z, {"units": "d", "long_name": "wall-grain z"})
    ds["wall_diameter"] = ("wall_grain", 2.0 * g.rad[n:], {"units": "d",
                                                               "long_name": "wall-grain diameter"})
    ds.attrs.update(_config_attrs(cfg))
    ds.attrs.update(_measured_attrs(cfg, ds, state, sched, length, gap, rec_start))
    ds.attrs.update(provenance_attrs())
    return ds


def _add_profiles(ds, cfg, prof, n_samples, length) -> None:
    n_bins = prof.shape[1]
    bw = cfg.gap_height / n_bins
    z = (np.arange(n_bins) + 0.5) * bw
    m = np.where(prof[PR_MASS] > 0, prof[PR_MASS], np.nan)
    ux = prof[PR_MUX] / m
    uz = prof[PR_MUZ] / m
    ds.coords["z"] = ("z", z, {"units": "d", "long_name": "bin centre above the bottom wall"})
    ds["phi_profile"] = ("z", prof[PR_AREA] / (n_samples * length * bw),
                         {"units": "1", "long_name": "area fraction of free grains"})
    ds["u_x_profile"] = ("z", ux, {"units": "d gamma_dot", "long_name": "mean u_x (mass)"})
    ds["u_x_rms"] = ("z", np.sqrt(np.maximum(prof[PR_MUX2] / m - ux * ux, 0.0)),
                     {"units": "d gamma_dot", "long_name": "rms of u_x about the bin mean"})
    ds["u_z_rms"] = ("z", np.sqrt(np.maximum(prof[PR_MUZ2] / m - uz * uz, 0.0)),
                     {"units": "d gamma_dot", "long_name": "rms of u_z about the bin mean"})


def _add_forcing(ds, cfg) -> None:
    tones = cfg.forcing
    ds["forcing_direction"] = ("tone", np.array([0 if t.direction == "x" else 1
                                                 for t in tones], np.int32),
                               {"units": "1", "long_name": "forcing direction",
                                "flag_values": np.array([0, 1], np.int32),
                                "flag_meanings": "x z"})
    ds["forcing_amplitude"] = ("tone", np.array([t.amplitude for t in tones], float),
                               {"units": "code force", "long_name": "force per grain f"})
    ds["forcing_angular_frequency"] = ("tone", np.array([t.angular_frequency for t in tones],
                                                        float),
                                       {"units": "rad / code time", "long_name": "omega"})


def _config_attrs(cfg: RunConfig) -> dict:
    out = {}
    for key, value in cfg.to_dict().items():
        if key == "forcing":
            value = json.dumps(value)
        elif value is None:
            value = "none"
        out[key] = value
    out["config_json"] = cfg.to_json()
    return out


def bulk_shear_rate(z: np.ndarray, u_x: np.ndarray, gap: float) -> float:
    """Least-squares slope of u_x(z) [1/time] over the bins with centres in [H/4, 3H/4]."""
    sel = (z >= 0.25 * gap) & (z <= 0.75 * gap) & np.isfinite(u_x)
    return float(np.polyfit(z[sel], u_x[sel], 1)[0])


def halves_agree(x: np.ndarray) -> tuple[bool, float, float]:
    """(agree, mean2 - mean1, combined standard error) of the record's two halves, each
    split into STATIONARITY_BLOCKS blocks for the standard error of its mean."""
    half = x.size // 2
    parts = [x[:half], x[half:2 * half]]
    means, errs = [], []
    for p in parts:
        blocks = np.array_split(p, STATIONARITY_BLOCKS)
        bm = np.array([b.mean() for b in blocks])
        means.append(p.mean())
        errs.append(bm.std(ddof=1) / math.sqrt(len(bm)))
    diff = means[1] - means[0]
    err = math.hypot(*errs)
    return bool(abs(diff) <= STATIONARITY_SIGMAS * err), float(diff), float(err)


def _measured_attrs(cfg, ds, state, sched, length, gap, rec_start) -> dict:
    n = state.n_free
    p = float(ds["pressure"].mean())
    tau = float(ds["shear_stress"].mean())
    phi_bulk = float(ds["phi_bulk_series"].mean())
    gdot = bulk_shear_rate(ds["z"].values, ds["u_x_profile"].values, gap)
    n_density = float(state.record.series[SR_N_BULK].mean()) / (length * 0.5 * gap)
    grain_area = float(np.sum(np.pi * state.grains.diameter ** 2 / 4.0))
    missed = abs(phi_bulk - cfg.phi) > cfg.phi_tolerance
    if missed:
        log.warning("PHI TARGET MISSED: measured bulk phi %.5f, target %.5f, tolerance %.4g "
                    "(run seed %d); the run is kept and marked phi_target_missed = 1",
                    phi_bulk, cfg.phi, cfg.phi_tolerance, cfg.seed)
    stat_p, drift_p, err_p = (halves_agree(ds["pressure"].values) if sched.n_samples >= 20
                              else (False, math.nan, math.nan))
    stat_t, drift_t, err_t = (halves_agree(ds["shear_stress"].values)
                              if sched.n_samples >= 20 else (False, math.nan, math.nan))
    forcing = [n_density * t.amplitude / p for t in cfg.forcing] if p > 0 else []
    n_wall = state.params.n_wall_bottom
    return {
        "pressure": p, "shear_stress": tau, "mu": tau / p if p > 0 else math.nan,
        "phi_bulk": phi_bulk,
        "phi_bulk_std": float(ds["phi_bulk_series"].std()),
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
        "wall_grains_per_wall": n_wall, "wall_grain_spacing": length / n_wall,
        "wall_shift_bottom": state.counters.shift_bottom,
        "length_feedback": json.dumps(state.meta["feedback"]),
        "stationary": int(stat_p and stat_t),
        "pressure_drift": drift_p, "pressure_drift_error": err_p,
        "shear_stress_drift": drift_t, "shear_stress_drift_error": err_t,
        "mean_overlap_record": float(ds["mean_overlap"].mean()),
        "phi_target_missed": int(missed),
        "n_free_grains": n,
    }
