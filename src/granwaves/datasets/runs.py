"""Datasets from run files and their analyses (SPEC §1, §6): what the figures read.

Every builder returns an xarray Dataset whose variables and coordinates all carry `units`
and `long_name` (CF style; `finish` adds Conventions, history and provenance and refuses a
variable without them). Frequencies and stresses are also given in the paper's units:
omega / gamma_dot (bulk shear rate), P / (rho d^2 gamma_dot^2), and for the forced response
omega d sqrt(rho/P) and |chi| sqrt(rho P) / d (velocity per force density, in units of
sqrt(P/rho) per P/d). Code units: rho = d = 1.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from granwaves.analysis.lockin import linearity_check
from granwaves.analysis.series import AnalysisError
from granwaves.analysis.summary import forced_response, spontaneous_spectrum, steady_state
from granwaves.io import provenance_attrs
from granwaves.pipeline.resolve import (
    DEFAULT_ESTIMATOR,
    OMEGA_STAR_ESTIMATORS,
    OMEGA_STAR_FALLBACK,
)
from granwaves.pipeline.sweep import parse_path, path_without

# Common axes of the stacked spectra and autocorrelations.
N_COMMON = 400
# Strain shown by Fig. 1b.
TRACE_STRAIN = 60.0
RUN_ATTRS = {  # run-file attribute -> (units, long_name)
    "phi_bulk": ("1", "measured bulk area fraction (central half of the gap)"),
    "phi_global": ("1", "global area fraction"),
    "inertial_number": ("1", "inertial number I (bulk shear rate)"),
    "kappa_n": ("1", "kappa_n = kn / P"),
    "kappa_t": ("1", "kappa_t = kt / P"),
    "shear_rate_bulk": ("1/time (code)", "bulk shear rate (central half of the gap)"),
    "shear_rate_nominal": ("1/time (code)", "nominal shear rate V/H"),
    "number_density": ("1/d^2", "number density of free grains in the bulk"),
    "stationary": ("1", "1 if the first and second halves of the record agree"),
    "phi_target_missed": ("1", "1 if the measured bulk phi missed its target"),
}
CONFIG_KEYS = {"restitution": "restitution coefficient e", "kn": "normal stiffness kn",
               "kt_ratio": "kt / kn", "gap_height": "H between the wall lines",
               "n_grains": "number of free grains"}
PARAMETER_UNITS = {"n_grains": "1", "phi": "1", "kn": "rho d^2 gamma_dot^2", "kt_ratio": "1",
                   "restitution": "1", "friction": "1", "gap_height": "d",
                   "forcing_amplitude": "P/d", "omega_ratio": "1"}


# A p-value below this says the response depends on the forcing amplitude (not linear).
LINEARITY_SIGNIFICANCE = 0.01
# What each dataset must hold as finite numbers for a finished workflow (workflow-check).
DATASET_KEYS = {"spontaneous": ("omega_star", "reduced_pressure", "mu", "phi_bulk"),
                "forced": ("response_z", "phase_z", "response_x"),
                "rheology": ("phi_c", "b", "mu_c"),
                "continuum": ("amplitude", "omega_resonance"),
                "signals": ("u_hat_z", "autocorrelation", "grain_x")}


class ReduceError(ValueError):
    """Inputs that cannot be reduced; the message names the run and what is missing."""


def var(dims, values, units: str, long_name: str, **attrs):
    """A (dims, values, attrs) triple with the CF attributes every variable carries."""
    return (dims, values, {"units": units, "long_name": long_name, **attrs})


def finish(ds: xr.Dataset, history: str, **attrs) -> xr.Dataset:
    """Add Conventions/history/provenance; refuse any variable or coordinate lacking
    `units` or `long_name`."""
    missing = [n for n in list(ds.data_vars) + list(ds.coords)
               if not {"units", "long_name"} <= set(ds[n].attrs)]
    if missing:
        raise ReduceError(f"variables without units/long_name: {missing}; allowed: every "
                          "variable and coordinate has both (CF)")
    ds.attrs.update({**provenance_attrs(), "history": history, **attrs})
    return ds


def omega_star_name(estimator: str) -> str:
    if estimator not in OMEGA_STAR_ESTIMATORS:
        raise ReduceError(f"omega_star estimator: {estimator!r}; allowed: one of "
                          f"{list(OMEGA_STAR_ESTIMATORS)}")
    return OMEGA_STAR_ESTIMATORS[estimator]


# ---------------------------------------------------------------------- one run
def analyse_run(ds: xr.Dataset, segment_periods: float | Sequence[float] | None = None,
                n_blocks: int = 4) -> xr.Dataset:
    """The analysis file of one run: spectrum (spontaneous; Welch segments of
    segment_periods periods of omega*, n_blocks blocks for the errors) or lock-in (forced),
    with the steady-state P, tau, mu and their block errors as attributes.

    segment_periods None: analysis.spectra.SEGMENT_PERIODS, shortened where a block cannot
    hold enough segments of it (the slow oscillation of a loose flow). A list is tried in
    order until the peak fits succeed: the Gaussian fit refuses a ragged peak at some segment
    lengths and not at others (a test-cell run at phi 0.77 failed at 16 and 24 periods,
    fitted at 20 and 32). The length used is stored (setting_welch_nperseg) and the refusals
    in `spectrum_refusals`. Where every length is refused, the default length is used with
    the failed peak fits as NaN (reasons in `peak_fit_status`): the ACF's omega* does not
    need them, and one fragile fit must not stop a study (paper cell, phi 0.74: a peak of
    4 bins at the longest segments 4 blocks of 300 strain hold).
    """
    forced = "forcing_angular_frequency" in ds and ds["forcing_angular_frequency"].size > 0
    if forced:
        out = forced_response(ds)
    else:
        out, refusals = None, []
        tries = [None] if segment_periods is None else np.atleast_1d(segment_periods)
        for periods in tries:
            periods = None if periods is None else float(periods)
            try:
                out = spontaneous_spectrum(ds, n_blocks=n_blocks, segment_periods=periods)
                break
            except AnalysisError as err:
                label = "default" if periods is None else f"{periods:g}"
                refusals.append(f"segment_periods={label}: {err}")
        if out is None:
            out = spontaneous_spectrum(ds, n_blocks=n_blocks, require_peak_fits=False)
        out.attrs["spectrum_refusals"] = "; ".join(refusals) or "none"
    steady = steady_state(ds)
    for key in ("pressure", "shear_stress", "mu"):
        out.attrs.update(steady[key].as_dict(key))
    out.attrs.update({k: ds.attrs[k] for k in RUN_ATTRS if k in ds.attrs})
    out.attrs.update({k: ds.attrs[k] for k in ("config_json", "gap_height", "cell_length")
                      if k in ds.attrs})
    return out


def analysis_omega_star(analysis: xr.Dataset,
                        estimator: str = DEFAULT_ESTIMATOR) -> tuple[float, float, str]:
    """(omega*, its standard error) [rad per code time] of a spontaneous run's analysis
    file, and the estimator that gave them: `estimator`, or where it is undefined (NaN) the
    first defined one of OMEGA_STAR_FALLBACK (NaN and `estimator` if none is)."""
    for name in (estimator, *(e for e in OMEGA_STAR_FALLBACK if e != estimator)):
        value = float(analysis.attrs[omega_star_name(name)])
        if np.isfinite(value):
            return value, float(analysis.attrs[f"{omega_star_name(name)}_stderr"]), name
    return math.nan, math.nan, estimator


# ---------------------------------------------------------------------- helpers
def _manifest(files: Sequence, manifest: Sequence[Mapping]) -> list[tuple[str, str]]:
    if not manifest or len(files) != len(manifest):
        raise ReduceError(f"manifest: {len(manifest)} runs for {len(files)} analysis files; "
                          "allowed: one {path, groups} per file, in the same order")
    return [(m["path"], ",".join(m["groups"])) for m in manifest]


def _open(file: str | Path) -> xr.Dataset:
    file = Path(file)
    if not file.exists():
        raise ReduceError(f"{file}: missing; allowed: the workflow's run and analysis files")
    with xr.open_dataset(file) as ds:
        return ds.load()


def _parameter_coords(paths: Sequence[str], dim: str, configs: Sequence[dict]) -> dict:
    """One coordinate per swept key (union over paths), valued from each run's config."""
    keys = sorted({k for p in paths for k in parse_path(p)} - {"omega_ratio"})
    coords = {}
    for key in keys:
        values = [c.get(key) for c in configs]
        if all(isinstance(v, int | float) for v in values):
            values = np.asarray(values, dtype=float)
        else:
            values = np.asarray([str(v) for v in values])
        coords[f"param_{key}"] = (dim, values, {
            "units": PARAMETER_UNITS.get(key, "see RunConfig"),
            "long_name": f"run parameter {key} (target, as configured)"})
    return coords


def _interp_rows(xs: Sequence[np.ndarray], ys: Sequence[np.ndarray], grid: np.ndarray):
    return np.stack([np.interp(grid, x, y, left=np.nan, right=np.nan)
                     for x, y in zip(xs, ys, strict=True)])


# ---------------------------------------------------------------------- spontaneous
def reduce_spontaneous(files: Sequence[str | Path], manifest: Sequence[Mapping],
                       estimator: str = DEFAULT_ESTIMATOR) -> xr.Dataset:
    """results/datasets/spontaneous.nc: one entry per spontaneous run (dim `run`), from
    the runs' analysis files and the manifest [{path, groups}] in the same order.

    Scalars with block standard errors (omega* from each estimator, FWHM, P, mu), the
    measured run scalars, the swept parameters, and the autocorrelations C(gamma_dot tau)
    [run, strain_lag] and spectra D(omega) with their Gaussian fits [run, frequency] on
    common axes (frequency = omega / nominal shear rate).
    """
    entries = _manifest(files, manifest)
    paths = [p for p, _ in entries]
    analyses = [_open(f) for f in files]
    configs = [json.loads(a.attrs["config_json"]) for a in analyses]
    data: dict = {}

    def scalar(name):
        return np.array([float(a.attrs[name]) for a in analyses])

    omega, omega_err, used = zip(*(analysis_omega_star(a, estimator) for a in analyses),
                                 strict=True)
    omega, omega_err = np.array(omega), np.array(omega_err)

    rate = scalar("shear_rate_bulk")
    nominal = scalar("shear_rate_nominal")
    pressure, pressure_err = scalar("pressure"), scalar("pressure_stderr")
    for prefix, long in (("omega_star_autocorrelation", "omega* from the first maximum of "
                          "the autocorrelation"),
                         ("omega_peak_gaussian", "centre of a Gaussian fit of the PSD peak"),
                         ("omega0_oscillator", "omega_0 of a damped-oscillator fit of the PSD"),
                         ("fwhm_gaussian", "FWHM of the Gaussian fit of the PSD peak")):
        data[prefix] = var("run", scalar(prefix), "rad per code time", long)
        data[f"{prefix}_stderr"] = var("run", scalar(f"{prefix}_stderr"), "rad per code time",
                                       f"standard error (blocks) of {prefix}")
    data["omega_star"] = var("run", omega / rate, "1",
                             "spontaneous angular frequency omega* / gamma_dot (bulk)",
                             estimator=estimator)
    data["omega_star_stderr"] = var("run", omega_err / rate, "1",
                                    "standard error of omega* / gamma_dot (blocks)")
    data["omega_star_estimator"] = var("run", np.array(used), "1",
                                       f"estimator of the run's omega* ({estimator} unless it "
                                       "is undefined for the run)")
    data["fwhm_over_omega_star"] = var("run", scalar("fwhm_gaussian") / omega, "1",
                                       "FWHM of the PSD peak / omega*")
    data["pressure"] = var("run", pressure, "rho d gamma_dot^2 (code)",
                           "P: mean normal stress on the walls")
    data["pressure_stderr"] = var("run", pressure_err, "rho d gamma_dot^2 (code)",
                                  "standard error of P (blocks)")
    data["reduced_pressure"] = var("run", pressure / rate**2, "1",
                                   "P / (rho d^2 gamma_dot^2), bulk shear rate")
    data["reduced_pressure_stderr"] = var("run", pressure_err / rate**2, "1",
                                          "standard error of P / (rho d^2 gamma_dot^2)")
    data["mu"] = var("run", scalar("mu"), "1", "mu = tau / P on the walls")
    data["mu_stderr"] = var("run", scalar("mu_stderr"), "1", "standard error of mu")
    for key, (units, long) in RUN_ATTRS.items():
        data[key] = var("run", scalar(key), units, long)
    for key, long in CONFIG_KEYS.items():
        data[key] = var("run", np.array([float(c[key]) for c in configs]),
                        PARAMETER_UNITS[key], long)

    lag_max = min(float(a["strain_lag"].values[-1]) for a in analyses)
    lag = np.linspace(0.0, lag_max, N_COMMON)
    data["autocorrelation"] = var(("run", "strain_lag"), _interp_rows(
        [a["strain_lag"].values for a in analyses], [a["autocorrelation"].values
                                                     for a in analyses], lag),
        "1", "normalised autocorrelation C of u_hat_z")
    freq_max = min(float(a["omega"].values[-1]) / n for a, n in zip(analyses, nominal,
                                                                     strict=True))
    freq = np.linspace(0.0, freq_max, N_COMMON)
    omegas = [a["omega"].values / n for a, n in zip(analyses, nominal, strict=True)]
    for name, long in (("psd", "Welch PSD D(omega) of u_hat_z"),
                       ("psd_gaussian_fit", "Gaussian fit of the PSD peak")):
        data[name] = var(("run", "frequency"), _interp_rows(
            omegas, [a[name].values * n for a, n in zip(analyses, nominal, strict=True)],
            freq), "(d gamma_dot)^2 / gamma_dot", f"{long}, per unit omega/gamma_dot")
    coords = {
        "run": ("run", np.asarray(paths), {"units": "1", "long_name": "run path "
                                           "(key~value under results/runs/spontaneous)"}),
        "group": ("run", np.asarray([g for _, g in entries]),
                  {"units": "1", "long_name": "sweep groups holding the run"}),
        "strain_lag": ("strain_lag", lag, {"units": "1",
                                           "long_name": "gamma_dot tau (nominal shear rate)"}),
        "frequency": ("frequency", freq, {"units": "1",
                                          "long_name": "omega / gamma_dot (nominal)"}),
        **_parameter_coords(paths, "run", configs),
    }
    ds = xr.Dataset(data, coords=coords)
    return finish(ds, "granwaves workflow-reduce spontaneous", omega_star_estimator=estimator)


def in_group(ds: xr.Dataset, group: str) -> np.ndarray:
    """Boolean mask [run] of the runs that belong to sweep group `group`."""
    return np.array([group in str(g).split(",") for g in ds["group"].values])


# ---------------------------------------------------------------------- forced
def reduce_forced(files: Sequence[str | Path], manifest: Sequence[Mapping]) -> xr.Dataset:
    """results/datasets/forced.nc: one entry per (run, tone) (dim `point`).

    |chi| and alpha of u_hat_x and u_hat_z per unit force density with block errors, in code
    units and in the paper's (rho, P, d), the tone's omega (code, / gamma_dot, d sqrt(rho/P),
    / omega* of the reference), its force density in P/d, and the run's scalars.
    """
    entries = _manifest(files, manifest)
    rows: dict[str, list] = {}
    paths, groups, configs = [], [], []
    for file, (path, group) in zip(files, entries, strict=True):
        a = _open(file)
        config = json.loads(a.attrs["config_json"])
        ratios = parse_path(path).get("omega_ratio")
        ratios = ratios if isinstance(ratios, list) else [ratios]
        n_tone = a.sizes["tone"]
        if len(ratios) != n_tone:
            raise ReduceError(f"{path}: {n_tone} tones in the analysis but omega_ratio "
                              f"{ratios!r} in its path; allowed: one tone per omega_ratio")
        p = float(a.attrs["pressure"])
        rate = float(a.attrs["shear_rate_bulk"])
        omega = a["angular_frequency"].values
        cols = {"omega_code": omega, "omega_over_shear_rate": omega / rate,
                "omega_paper": omega / np.sqrt(p), "omega_ratio": np.asarray(ratios, float),
                "forcing_in_P_per_d": a["forcing_density"].values / p}
        for c in ("x", "z"):
            sel = a.sel(component=c)
            for name in ("chi_amplitude", "phase"):
                cols[f"{name}_{c}"] = sel[name].values
                cols[f"{name}_{c}_stderr"] = sel[f"{name}_stderr"].values
            force = a["forcing_density"].values
            for part in ("real", "imag"):
                cols[f"chi_{part}_{c}"] = sel[f"amplitude_{part}"].values / force
                cols[f"chi_{part}_{c}_stderr"] = sel[f"amplitude_stderr_{part}"].values / force
            cols[f"response_{c}"] = sel["chi_amplitude"].values * np.sqrt(p)
            cols[f"response_{c}_stderr"] = sel["chi_amplitude_stderr"].values * np.sqrt(p)
        for key in ("phi_bulk", "kappa_n", "inertial_number", "pressure", "shear_rate_bulk"):
            cols[key] = np.full(n_tone, float(a.attrs[key]))
        for k, v in cols.items():
            rows.setdefault(k, []).append(np.asarray(v, dtype=float))
        paths += [path] * n_tone
        groups += [group] * n_tone
        configs += [{**config, **parse_path(path)}] * n_tone
    col = {k: np.concatenate(v) for k, v in rows.items()}
    data = {
        "omega_code": var("point", col["omega_code"], "rad per code time",
                          "forcing angular frequency"),
        "omega_over_shear_rate": var("point", col["omega_over_shear_rate"], "1",
                                     "omega / gamma_dot (bulk)"),
        "omega_paper": var("point", col["omega_paper"], "sqrt(P/rho)/d",
                           "omega d sqrt(rho/P)"),
        "omega_ratio": var("point", col["omega_ratio"], "1",
                           "omega / omega* of the spontaneous reference run (target)"),
        "forcing_in_P_per_d": var("point", col["forcing_in_P_per_d"], "P/d",
                                  "force density F = n f of the tone"),
        "pressure": var("point", col["pressure"], "rho d gamma_dot^2 (code)", "P of the run"),
    }
    for c in ("x", "z"):
        data[f"response_{c}"] = var("point", col[f"response_{c}"], "sqrt(P/rho) per (P/d)",
                                    f"|u_hat_{c}| / F (paper units)")
        data[f"response_{c}_stderr"] = var("point", col[f"response_{c}_stderr"],
                                           "sqrt(P/rho) per (P/d)",
                                           f"standard error of |u_hat_{c}| / F (blocks)")
        data[f"chi_amplitude_{c}"] = var("point", col[f"chi_amplitude_{c}"],
                                         "d per code time per force density (code)",
                                         f"|u_hat_{c}| / F (code units)")
        data[f"chi_amplitude_{c}_stderr"] = var("point", col[f"chi_amplitude_{c}_stderr"],
                                                "d per code time per force density (code)",
                                                f"standard error of |u_hat_{c}| / F")
        data[f"phase_{c}"] = var("point", col[f"phase_{c}"], "rad",
                                 f"phase alpha of u_hat_{c} = |chi| F sin(omega t + alpha)")
        data[f"phase_{c}_stderr"] = var("point", col[f"phase_{c}_stderr"], "rad",
                                        f"standard error of alpha_{c}")
    for key in ("phi_bulk", "kappa_n", "inertial_number", "shear_rate_bulk"):
        data[key] = var("point", col[key], *RUN_ATTRS[key])
    coords = {
        "run": ("point", np.asarray(paths), {"units": "1", "long_name": "run path "
                                             "(key~value under results/runs/forced)"}),
        "group": ("point", np.asarray(groups), {"units": "1",
                                                "long_name": "sweep groups holding the run"}),
        **_parameter_coords(paths, "point", configs),
    }
    ds = xr.Dataset(data, coords=coords)
    ds = ds.merge(_linearity(paths, col))
    return finish(ds, "granwaves workflow-reduce forced")


def _linearity(paths: Sequence[str], col: Mapping[str, np.ndarray]) -> xr.Dataset:
    """Linearity of the z response (SPEC §4): for each tone measured at several forcing
    amplitudes (runs whose paths differ only by forcing_amplitude), the chi-square test of
    analysis.lockin.linearity_check on the complex chi = A / F (dim `linearity_test`)."""
    def key(i):
        return (path_without(paths[i], "forcing_amplitude"),
                round(float(col["omega_ratio"][i]), 9))

    sets: dict = {}
    for i in range(len(paths)):
        sets.setdefault(key(i), []).append(i)
    sets = {k: v for k, v in sets.items() if len(v) >= 2}
    out = {n: [] for n in ("p_value", "chi2", "dof", "max_deviation_in_stderr")}
    for idx in sets.values():
        chi = col["chi_real_z"][idx] + 1j * col["chi_imag_z"][idx]
        res = linearity_check(col["forcing_in_P_per_d"][idx], chi,
                              col["chi_real_z_stderr"][idx], col["chi_imag_z_stderr"][idx],
                              LINEARITY_SIGNIFICANCE)
        for n in out:
            out[n].append(res[n])
    dim = "linearity_test"
    return xr.Dataset(
        {"linearity_p_value": var(dim, np.asarray(out["p_value"], float), "1",
                                  "p-value: chi_z the same at every forcing amplitude"),
         "linearity_chi2": var(dim, np.asarray(out["chi2"], float), "1",
                               "chi-square of chi_z about its weighted mean"),
         "linearity_dof": var(dim, np.asarray(out["dof"], float), "1", "degrees of freedom"),
         "linearity_max_deviation": var(dim, np.asarray(out["max_deviation_in_stderr"], float),
                                        "1", "largest deviation from the mean [standard errors]")},
        coords={"linearity_run": (dim, np.asarray([k[0] for k in sets], dtype=str),
                                  {"units": "1", "long_name": "run path without its amplitude"}),
                "linearity_omega_ratio": (dim, np.asarray([k[1] for k in sets], float),
                                          {"units": "1", "long_name": "omega / omega*"})},
        attrs={"linearity_significance": LINEARITY_SIGNIFICANCE})
