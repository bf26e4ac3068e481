"""Run files (docs/run-file.md) built from known signals, for the workflow and figure tests,
through granwaves.contract.build: every name of the run file's spec, no other.

A spontaneous run's u_hat_z is a noise-driven damped oscillator of known omega0 and Q; a
forced run's u_hat is a known |chi| F sin(omega (t + t0) + alpha) per tone plus weak noise.
P follows f(phi) = b^2 / (phi_c - phi)^2 exactly, mu a known law, so the fits have known
answers.
"""

from __future__ import annotations

import functools
import json
import tempfile
from pathlib import Path

import numpy as np
import xarray as xr
import yaml
from scipy import optimize

from granwaves.analysis.synthetic import damped_oscillator_noise
from granwaves.config import TONE_DIRECTIONS, RunConfig
from granwaves.contract.build import build
from granwaves.contract.run_file import RUN_FILE, WALL_CELL_ONLY, config_attrs
from granwaves.io import provenance_attrs, write_netcdf
from granwaves.versions import PHYSICS_ATTR, PHYSICS_VERSION

PHI_C, B = 0.82, 0.33          # the synthetic pressure law
MU_C, DELTA_MU, A = 0.28, 0.5, 0.4
OMEGA0, QUALITY = 8.0, 2.5     # the synthetic spontaneous oscillation [rad per code time]
CHI, ALPHA = (0.02, 0.005), (0.3, -1.2)   # known forced response (x, z): |chi| [code], phase
SAMPLES_PER_STRAIN = 20.0
RECORD_START = 30.0
SEGMENT_PERIODS = 40.0       # Welch segments: the noisy block PSDs need ~10 bins per FWHM
#: The omega* estimator of the paper study (config/config.yaml), which the synthetic datasets
#: use too, so that the study's own choice is taken end to end in the default suite.
PRODUCTION_ESTIMATOR = yaml.safe_load(
    (Path(__file__).resolve().parents[1] / "config" / "config.yaml").read_text()
)["analysis"]["omega_star_estimator"]


def pressure_of(phi):
    return B**2 / (PHI_C - phi) ** 2


def mu_of(phi):
    eps = PHI_C - phi
    return MU_C + DELTA_MU * eps / (eps + A * B)


def expected_omega_star(estimator: str, omega0: float = OMEGA0,
                        quality: float = QUALITY) -> float:
    """What each omega* estimator measures on the synthetic velocity oscillator [rad per code
    time], from its exact spectrum (analysis.spectra.oscillator_line, velocity line shape):

    autocorrelation: 2 pi / the lag of the first maximum after the first zero of
        C(t) = exp(-g t/2) (cos(w_d t) - g/(2 w_d) sin(w_d t)), g = omega0/Q,
        w_d = sqrt(omega0^2 - g^2/4);
    gaussian_peak: a symmetric fit centres at the midpoint of the half maxima, which
        (omega0^2 - w^2)^2 = (g w)^2 puts at omega0 sqrt(1 + 1/(4 Q^2));
    damped_oscillator: omega0.
    """
    g = omega0 / quality
    if estimator == "damped_oscillator":
        return omega0
    if estimator == "gaussian_peak":
        return omega0 * np.sqrt(1 + 1 / (4 * quality**2))
    wd = np.sqrt(omega0**2 - g**2 / 4)
    res = optimize.minimize_scalar(
        lambda t: -np.exp(-g * t / 2) * (np.cos(wd * t) - g / (2 * wd) * np.sin(wd * t)),
        bounds=(np.pi / wd, 3 * np.pi / wd), method="bounded", options={"xatol": 1e-10})
    return 2 * np.pi / res.x


def _oscillator(rng, n, dt, omega0, quality):
    """x'' + (omega0/Q) x' + omega0^2 x = noise, velocity returned (a peak at ~omega0)."""
    x = v = 0.0
    out = np.empty(n)
    gamma = omega0 / quality
    kick = np.sqrt(dt)
    for i in range(n):
        v += (-gamma * v - omega0**2 * x) * dt + kick * rng.standard_normal()
        x += v * dt
        out[i] = v
    return out


def run_dataset(cfg: RunConfig, seed: int = 0) -> xr.Dataset:
    """A run file for cfg (spontaneous if cfg.forcing is empty)."""
    rng = np.random.default_rng(seed)
    dt = 1.0 / (SAMPLES_PER_STRAIN * cfg.shear_rate)
    n = int(cfg.record_strain * SAMPLES_PER_STRAIN)
    time = np.arange(n) * dt
    p = pressure_of(cfg.phi)
    n_density = cfg.phi / cfg.mean_grain_area
    u = np.zeros((2, cfg.n_modes, n))
    if cfg.forcing:
        for tone in cfg.forcing:
            force = n_density * tone.amplitude
            for c in range(2):
                u[c, 0] += CHI[c] * force * np.sin(tone.angular_frequency
                                                   * (time + RECORD_START) + ALPHA[c])
        u += 1e-4 * rng.standard_normal(u.shape)
    else:
        sub = 10
        osc = _oscillator(rng, n * sub, dt / sub, OMEGA0, QUALITY)[::sub]
        u[1, 0] = osc
        u[0, 0] = 0.3 * osc + 0.1 * rng.standard_normal(n)
    u[:, 1:] = 0.01 * rng.standard_normal((2, cfg.n_modes - 1, n))
    length = cfg.n_grains * cfg.mean_grain_area / (cfg.phi * cfg.gap_height)
    gx = rng.uniform(0, length, cfg.n_grains)
    gz = rng.uniform(1, cfg.gap_height - 1, cfg.n_grains)
    wx = np.tile(np.arange(0.5, length, 1.0), 2)
    wz = np.repeat([0.0, cfg.gap_height], wx.size // 2)
    pressure_t = p * (1 + 0.05 * rng.standard_normal(n))
    tau_t = mu_of(cfg.phi) * p * (1 + 0.05 * rng.standard_normal(n))
    diameters = rng.uniform(cfg.diameter_min, cfg.diameter_max, cfg.n_grains)
    # Everything below is deterministic: the signals above are the known answers, the rest
    # of the contract is filled with values consistent with them (a mean shear flow at the
    # nominal rate, stresses equal on both walls, P / kn overlaps).
    n_bins = max(1, round(cfg.gap_height / cfg.profile_bin_width))
    z = (np.arange(n_bins) + 0.5) * cfg.gap_height / n_bins
    mass = cfg.phi * length * cfg.gap_height
    steady = np.ones(n)
    values = {
        "time": time, "strain": time * cfg.shear_rate, "mode": np.arange(1, cfg.n_modes + 1),
        "z": z, "u_hat_x": u[0], "u_hat_z": u[1],
        "pressure_bottom": pressure_t, "pressure_top": pressure_t,
        "shear_stress_bottom": tau_t, "shear_stress_top": tau_t,
        "bulk_stress_xx": -pressure_t, "bulk_stress_zz": -pressure_t, "bulk_stress_xz": -tau_t,
        "kinetic_energy": mass * (cfg.shear_rate * cfg.gap_height) ** 2 / 24 * steady,
        "max_overlap": 5 * p / cfg.kn * steady, "mean_overlap": p / cfg.kn * steady,
        "n_contacts": 2.0 * cfg.n_grains * steady, "phi_bulk_series": cfg.phi * steady,
        "pressure": pressure_t, "shear_stress": tau_t,
        "phi_profile": np.full(n_bins, cfg.phi),
        "u_x_profile": cfg.shear_rate * (z - 0.5 * cfg.gap_height),
        "u_x_rms": np.full(n_bins, 0.1), "u_z_rms": np.full(n_bins, 0.1),
        "forcing_direction": np.array([TONE_DIRECTIONS.index(t.direction) for t in cfg.forcing],
                                      dtype=int),
        "forcing_force_per_grain": np.array([t.amplitude for t in cfg.forcing]),
        "forcing_angular_frequency": np.array([t.angular_frequency for t in cfg.forcing]),
        "grain_x": gx, "grain_z": gz, "grain_diameter": diameters,
        "wall_x": wx, "wall_z": wz, "wall_diameter": np.ones(wx.size),
    }
    attrs = {**config_attrs(cfg), "pressure": p, "shear_stress": mu_of(cfg.phi) * p,
             "mu": mu_of(cfg.phi), "phi_bulk": cfg.phi, "phi_global": cfg.phi - 0.03,
             "shear_rate_bulk": cfg.shear_rate, "shear_rate_nominal": cfg.shear_rate,
             "inertial_number": 1 / np.sqrt(p), "kappa_n": cfg.kn / p,
             "kappa_t": cfg.kt / p, "number_density": n_density,
             "forcing_in_P_per_d": json.dumps([n_density * t.amplitude / p
                                               for t in cfg.forcing]),
             "time_step": cfg.time_step, "contact_duration": cfg.contact_duration,
             "cell_length": length, "record_start_time": RECORD_START,
             "stationary": 1, "phi_target_missed": 0,
             "phi_bulk_std": 0.0, "preparation_strain": cfg.growth_strain,
             "steps_per_sample": max(1, round(dt / cfg.time_step)), "n_steps": 0,
             "neighbour_rebuilds": 0, "wall_grains_per_wall": wx.size // 2,
             "wall_grain_spacing": length / (wx.size // 2), "wall_shift_bottom": 0.0,
             "image_offset": 0.0,
             "length_feedback": "[]", "pressure_drift": 0.0, "pressure_drift_error": 0.0,
             "shear_stress_drift": 0.0, "shear_stress_drift_error": 0.0,
             "mean_overlap_record": p / cfg.kn, "n_free_grains": cfg.n_grains,
             **provenance_attrs(), PHYSICS_ATTR: PHYSICS_VERSION}
    return build(RUN_FILE, values, attrs)


def write_run(cfg: RunConfig, path, seed: int = 0) -> None:
    write_netcdf(run_dataset(cfg, seed), path)


#: The synthetic Lees-Edwards modes n = 1, 2, 3 at phi LE_PHI: omega_0 [rad per code time]
#: and Q of each; at another phi omega_0 scales as ((PHI_C - phi) / (PHI_C - LE_PHI))^LE_EXPONENT.
LE_OMEGA0 = (4.0, 8.0, 12.0)
LE_QUALITY = (3.0, 2.0, 1.5)
LE_PHI, LE_EXPONENT = 0.78, -1.5
#: The density contrast per unit displacement of the synthetic modes.
LE_DENSITY_SCALE = 0.05


def lees_edwards_omega0(phi: float, omega0=LE_OMEGA0) -> tuple[float, ...]:
    """The synthetic modes' omega_0 at phi [rad per code time]."""
    return tuple(w * ((PHI_C - phi) / (PHI_C - LE_PHI)) ** LE_EXPONENT for w in omega0)


def lees_edwards_dataset(cfg: RunConfig, seed: int = 0, omega0=LE_OMEGA0,
                         quality=LE_QUALITY) -> xr.Dataset:
    """A spontaneous Lees-Edwards run file (cfg.cell lees_edwards, cfg.n_modes <= len(omega0)):
    run_dataset's without the wall series and snapshot, and for each mode n (exact spectra:
    analysis.synthetic.damped_oscillator_noise) two independent records of the velocity line
    of lees_edwards_omega0(cfg.phi, omega0)[n-1], quality[n-1] as the sin and cos quadratures
    of u_hat_z, u_hat_x = 0.3 u_hat_z plus noise, and the density contrast's quadratures two
    more of the position line (the displacement's spectrum) of the same omega0, Q,
    LE_DENSITY_SCALE x its scale."""
    if cfg.cell != "lees_edwards" or cfg.forcing or cfg.n_modes > len(omega0):
        raise ValueError("lees_edwards_dataset: a spontaneous Lees-Edwards config with "
                         f"n_modes <= {len(omega0)}")
    ds = run_dataset(cfg, seed).drop_vars(list(WALL_CELL_ONLY))
    omega0 = lees_edwards_omega0(cfg.phi, omega0)
    rng = np.random.default_rng(seed + 1000)
    dt = float(ds["time"].values[1] - ds["time"].values[0])
    n = ds.sizes["time"]
    uz = np.stack([damped_oscillator_noise(rng, n, dt, omega0[i], quality[i], shape=(2,))
                   for i in range(cfg.n_modes)], axis=1)
    ux = 0.3 * uz + 0.1 * uz.std() * rng.standard_normal(uz.shape)
    rho = LE_DENSITY_SCALE * np.stack(
        [damped_oscillator_noise(rng, n, dt, omega0[i], quality[i], "position", shape=(2,))
         for i in range(cfg.n_modes)], axis=1)
    values = {name: ds[name].values for name in ds.variables}
    values.update({"u_hat_z": uz[0], "u_hat_z_cos": uz[1], "u_hat_x": ux[0],
                   "u_hat_x_cos": ux[1], "density_hat_sin": rho[0], "density_hat_cos": rho[1]})
    return build(RUN_FILE, values, ds.attrs)


def write_lees_edwards_run(cfg: RunConfig, path, seed: int = 0) -> None:
    write_netcdf(lees_edwards_dataset(cfg, seed), path)


SYNTHETIC_CONFIG = {
    "run_defaults": {"n_grains": 200, "gap_height": 12.0, "kn": 1.0e4, "transient_strain": 5.0},
    "studies": {
        "spontaneous": {"base": {"record_strain": 1500.0}, "sweeps": [
            {"name": "phi_scan", "axes": {"phi": [0.72, 0.74, 0.76, 0.78, 0.80]}},
            # replicas (seeds 1-3) of one condition: the reduce pools them
            {"name": "phi_scan", "axes": {"phi": [0.76], "seed": [2, 3]}},
            {"name": "variants", "axes": {"phi": [0.78], "restitution": [0.2]}},
            # the bulk without walls: Lees-Edwards runs, replicas at 0.76 (bulk.nc)
            {"name": "bulk", "axes": {"cell": ["lees_edwards"], "gap_height": [80.0],
                                      "n_grains": [2000], "phi": [0.74, 0.75, 0.76, 0.77, 0.78]}},
            {"name": "bulk", "axes": {"cell": ["lees_edwards"], "gap_height": [80.0],
                                      "n_grains": [2000], "phi": [0.76], "seed": [2, 3]}}]},
        "forced": {"base": {"record_strain": 100.0, "forcing_amplitude": 0.05}, "sweeps": [
            {"name": "variants", "axes": {"phi": [0.78], "forcing_amplitude": [0.05, 0.1],
                                          "omega_ratio": [[0.6, 1.3], [1.0]]}},
            {"name": "g_fit", "axes": {"phi": [0.76], "seed": [2, 3],
                                       "omega_ratio": [[0.8, 1.2]]}}]},
    },
    "rheology": {"group": "phi_scan"},
    "continuum": {"g_values": [2.0, 0.0]},
    "figures": {"reference": {"phi": 0.78}, "fig1_group": "variants", "fig3_phi": 0.78},
}


def build_datasets(root, estimator: str = "gaussian_peak"):
    """Plan SYNTHETIC_CONFIG, write synthetic runs + analyses (omega* by `estimator`),
    reduce: the datasets (the Lees-Edwards runs into bulk.nc only, as the workflow).

    Returns {name: Dataset} and writes them under root/datasets/.
    """
    from granwaves.analysis.per_run import analyse_run
    from granwaves.datasets import (
        bulk,
        bulk_viscosity,
        dispersion,
        model,
        rheology_fit,
        runs,
        signals,
    )
    from granwaves.datasets.cf import open_dataset
    from granwaves.pipeline.resolve import forced_run_config, plan, reference_path

    root = Path(root)
    planned = plan(SYNTHETIC_CONFIG)
    out = {}
    # (the Lees-Edwards runs last: the wall cell's runs keep their seeds)
    for i, run in enumerate(sorted(planned, key=lambda r: (r.config.cell == "lees_edwards",
                                                           r.study != "spontaneous"))):
        folder = root / run.study / run.path
        if run.study == "spontaneous":
            cfg = run.config
        else:
            # loaded and closed: a handle left open to be collected later can crash netCDF4
            # while the same file is opened again (a segfault, seen in the dispersion reduce)
            ref = open_dataset(root / "spontaneous" / run.reference / "run.nc")
            ana = open_dataset(root / "spontaneous" / run.reference / "analysis.nc")
            cfg = forced_run_config(run.values, run.forcing, pressure=ref.attrs["pressure"],
                                    number_density=ref.attrs["number_density"],
                                    omega_star=ana.attrs["omega_star"],
                                    cell_length=ref.attrs["cell_length"])
        if cfg.cell == "lees_edwards":
            write_lees_edwards_run(cfg, folder / "run.nc", seed=i)
        else:
            write_run(cfg, folder / "run.nc", seed=i)
        with xr.open_dataset(folder / "run.nc") as ds:
            write_netcdf(analyse_run(ds.load(), estimator, segment_periods=SEGMENT_PERIODS),
                         folder / "analysis.nc")

    def in_cell(run, cell):
        return run.config.cell == cell

    def manifest(study, cell="walls"):
        return [{"path": r.path, "groups": list(r.groups), "point": r.point,
                 "forcing": r.forcing} for r in planned if r.study == study and in_cell(r, cell)]

    def files(study, cell="walls"):
        return [root / study / r.path / "analysis.nc" for r in planned
                if r.study == study and in_cell(r, cell)]

    out["spontaneous"] = runs.reduce_spontaneous(files("spontaneous"), manifest("spontaneous"))
    out["forced"] = runs.reduce_forced(files("forced"), manifest("forced"))
    out["rheology"] = rheology_fit.reduce_rheology(out["spontaneous"], "phi_scan")
    out["continuum"] = model.reduce_continuum(out["rheology"], out["spontaneous"],
                                              out["forced"], [2.0, 0.0], n_omega=40)
    # as the workflow: the g fitted per phi (continuum.nc) and the runs' measured base states
    write_netcdf(out["continuum"], root / "datasets" / "continuum.nc")
    out["dispersion"] = dispersion.reduce_dispersion(
        files("spontaneous"), manifest("spontaneous"), out["rheology"], [2.0, 0.0],
        fitted_g=f"{root / 'datasets' / 'continuum.nc'}:g_fitted", scan_group="phi_scan",
        runs=[f.parent / "run.nc" for f in files("spontaneous")])
    out["g"] = bulk_viscosity.reduce_g(out["forced"], out["rheology"], out["dispersion"])
    ref_path = reference_path(SYNTHETIC_CONFIG, {"phi": 0.78})
    with xr.open_dataset(root / "spontaneous" / ref_path / "run.nc") as ref:
        out["signals"] = signals.reduce_signals(signals.run_reference(ref.load()), ref_path,
                                                out["spontaneous"], "variants")
    out["bulk"] = bulk.reduce_bulk(files("spontaneous", "lees_edwards"),
                                   manifest("spontaneous", "lees_edwards"), out["rheology"],
                                   [2.0, 0.0])
    for name, ds in out.items():
        write_netcdf(ds, root / "datasets" / f"{name}.nc")
    return out


@functools.lru_cache(maxsize=1)
def cached_datasets() -> tuple[dict, str]:
    """build_datasets once per test session with the study's estimator, in a scratch folder:
    (datasets, folder)."""
    root = tempfile.mkdtemp(prefix="granwaves-synthetic-")
    return build_datasets(root, PRODUCTION_ESTIMATOR), root
