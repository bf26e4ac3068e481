"""spontaneous.nc and forced.nc from the runs' analysis files and the manifest that names
each run (docs/workflow.md, "Datasets"): what the fits, the model and the figures read.

Every builder returns an xarray Dataset whose variables and coordinates all carry `units`
and `long_name` (CF style; cf.finish adds Conventions, history and provenance and refuses a
variable without them). Frequencies and stresses are also given in the paper's units:
omega / gamma_dot (bulk shear rate), P / (rho d^2 gamma_dot^2), and for the forced response
omega d sqrt(rho/P) and |chi| sqrt(rho P) / d (velocity per force density, in units of
sqrt(P/rho) per P/d). Code units: rho = d = 1.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from granwaves.analysis.defaults import OMEGA_STAR_ESTIMATORS
from granwaves.analysis.lockin import linearity_check
from granwaves.config import RECORD_KEYS
from granwaves.contract.replicas import run_verdict
from granwaves.datasets.cf import finish, open_dataset, swept_coord, var
from granwaves.datasets.conditions import pool_conditions
from granwaves.errors import DatasetError
from granwaves.points import condition_path, point_path
from granwaves.runfile import (
    CONFIG_KEYS,
    PARAMETER_UNITS,
    RUN_ATTRS,
    SPECTRUM_ESTIMATE_BY_NAME,
    SPONTANEOUS_ESTIMATES,
)

# Common axes of the stacked spectra and autocorrelations.
N_COMMON = 400
# A p-value below this says the response depends on the forcing amplitude (not linear).
LINEARITY_SIGNIFICANCE = 0.01


# ---------------------------------------------------------------------- helpers
def _manifest(files: Sequence, manifest: Sequence[Mapping], forced: bool = False
              ) -> list[dict]:
    """The manifest's entries, one per analysis file: {path, groups, point} and, for forced
    runs, {forcing}: the run's swept values, carried as data from the workflow's plan."""
    if not manifest or len(files) != len(manifest):
        raise DatasetError(f"manifest: {len(manifest)} runs for {len(files)} analysis "
                           "files; allowed: one {path, groups, point} per file, in the same "
                           "order")
    need = ("path", "groups", "point") + (("forcing",) if forced else ())
    for i, entry in enumerate(manifest):
        missing = [k for k in need if k not in entry]
        if missing:
            raise DatasetError(f"manifest[{i}]: {missing} missing; allowed: entries with "
                               f"{list(need)} (granwaves.pipeline's manifest)")
    return [dict(m) for m in manifest]


def _parameter_coords(points: Sequence[Mapping], dim: str, configs: Sequence[dict]) -> dict:
    """One coordinate per swept key (union over the points, and phi always), valued from
    each run's config; omega_ratio, a list per run, is a variable of its own (forced.nc)."""
    keys = sorted({k for p in points for k in p} - {"omega_ratio"} | {"phi"})
    coords = {}
    for key in keys:
        values = [c.get(key) for c in configs]
        if all(isinstance(v, int | float) for v in values):
            values = np.asarray(values, dtype=float)
        else:
            values = np.asarray([str(v) for v in values])
        coords[f"param_{key}"] = (dim, values, {
            "units": PARAMETER_UNITS[key],
            "long_name": f"run parameter {key} (target, as configured)"})
    return coords


def _interp_rows(xs: Sequence[np.ndarray], ys: Sequence[np.ndarray], grid: np.ndarray):
    return np.stack([np.interp(grid, x, y, left=np.nan, right=np.nan)
                     for x, y in zip(xs, ys, strict=True)])


# ---------------------------------------------------------------------- spontaneous
def _study_estimator(files: Sequence, analyses: Sequence[xr.Dataset]) -> str:
    """The omega* estimator every analysis was asked for (per_run.analyse_run), the same for
    all; DatasetError naming the files otherwise."""
    asked = {}
    for file, a in zip(files, analyses, strict=True):
        if "omega_star_requested" not in a.attrs:
            raise DatasetError(f"{file}: no omega_star; allowed: an analysis file written by "
                               "`granwaves analyse` (analyse the run again)")
        asked.setdefault(str(a.attrs["omega_star_requested"]), []).append(str(file))
    if len(asked) > 1:
        raise DatasetError(f"omega_star_requested: {sorted(asked)} in {asked}; allowed: one "
                           "estimator for every run of a study (analyse them again)")
    return next(iter(asked))


def reduce_spontaneous(files: Sequence[str | Path], manifest: Sequence[Mapping]
                       ) -> xr.Dataset:
    """results/datasets/spontaneous.nc: one entry per spontaneous run (dim `run`), from
    the runs' analysis files and the manifest [{path, groups, point}] in the same order.

    Scalars with block standard errors (the study's omega* and each estimator's, FWHM, P,
    mu), the measured run scalars, the swept parameters, and the autocorrelations
    C(gamma_dot tau) [run, strain_lag] and spectra D(omega) with their Gaussian fits
    [run, frequency] on common axes (frequency = omega / nominal shear rate).
    """
    entries = _manifest(files, manifest)
    analyses = [open_dataset(f) for f in files]
    estimator = _study_estimator(files, analyses)
    configs = [json.loads(a.attrs["config_json"]) for a in analyses]
    data: dict = {}

    def scalar(name):
        return np.array([float(a.attrs[name]) for a in analyses])

    omega, omega_err = scalar("omega_star"), scalar("omega_star_stderr")
    used = [str(a.attrs["omega_star_estimator"]) for a in analyses]

    rate = scalar("shear_rate_bulk")
    nominal = scalar("shear_rate_nominal")
    pressure, pressure_err = scalar("pressure"), scalar("pressure_stderr")
    for prefix in SPONTANEOUS_ESTIMATES:
        est = SPECTRUM_ESTIMATE_BY_NAME[prefix]
        data[prefix] = var("run", scalar(prefix), est.units, est.long_name)
        data[f"{prefix}_stderr"] = var("run", scalar(f"{prefix}_stderr"), est.units,
                                       est.stderr_long_name)
    data["omega_star"] = var("run", omega / rate, "1",
                             "spontaneous angular frequency omega* / gamma_dot (bulk)",
                             estimator=estimator)
    data["omega_star_stderr"] = var("run", omega_err / rate, "1",
                                    "standard error of omega* / gamma_dot (the estimator's: "
                                    "delete-one-block jackknife for autocorrelation, block "
                                    "spread for the peak fits)")
    data["omega_star_estimator"] = var("run", np.array(used), "1",
                                       f"estimator of the run's omega* ({estimator} unless it "
                                       "is undefined for the run)")
    # the frequencies compared (docs/analysis.md): omega_0, Q and FWHM from one fit; the
    # paper's ACF omega* beside them
    for name, source, long in (
            ("omega0_over_shear_rate", "omega0_oscillator",
             "omega_0 / gamma_dot (damped-oscillator fit, bulk rate)"),
            ("fwhm_over_shear_rate", "fwhm_oscillator",
             "FWHM / gamma_dot of the damped-oscillator fit (omega_0 / Q)"),
            ("omega_acf_over_shear_rate", "omega_star_autocorrelation",
             "the paper's omega*: first maximum of the autocorrelation / gamma_dot (bulk)")):
        data[name] = var("run", scalar(source) / rate, "1", long)
    data["omega0_over_shear_rate_stderr"] = var(
        "run", scalar("omega0_oscillator_stderr") / rate, "1",
        "standard error of omega_0 / gamma_dot")
    data["fwhm_over_shear_rate_stderr"] = var(
        "run", scalar("fwhm_oscillator_stderr") / rate, "1",
        "standard error of FWHM / gamma_dot")
    data["omega_acf_over_shear_rate_stderr"] = var(
        "run", scalar("omega_star_autocorrelation_stderr") / rate, "1",
        "standard error of the ACF's omega* / gamma_dot (delete-one-block jackknife)")
    data["fwhm_over_omega0"] = var("run", scalar("fwhm_oscillator")
                                   / scalar("omega0_oscillator"), "1",
                                   "FWHM / omega_0 of the damped-oscillator fit (1/Q)")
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
    stationary, failures = _stationarity(files, analyses)
    data["phi_bulk_stderr"] = var("run", scalar("phi_bulk_stderr"), "1",
                                  "standard error of the record's bulk phi (blocks)")
    data["stationarity_passed"] = var("run", stationary.astype(int), "1",
                                      "1 if the record's halves agree in P and phi_bulk "
                                      "(and the engine's P and tau test passed)")
    data["stationarity_failures"] = var("run", np.asarray(failures), "1",
                                        "series whose halves disagree")
    paths = [e["path"] for e in entries]
    groups = [",".join(e["groups"]) for e in entries]
    points = [e["point"] for e in entries]

    def dof(prefix):
        return scalar(f"{prefix}_n_blocks") - 1

    chosen = np.array(used) == estimator
    quantities = {
        "omega0_over_shear_rate": (scalar("omega0_oscillator") / rate,
                                   scalar("omega0_oscillator_stderr") / rate,
                                   dof("omega0_oscillator")),
        "quality_oscillator": (scalar("quality_oscillator"),
                               scalar("quality_oscillator_stderr"), dof("quality_oscillator")),
        "fwhm_over_shear_rate": (scalar("fwhm_oscillator") / rate,
                                 scalar("fwhm_oscillator_stderr") / rate,
                                 dof("fwhm_oscillator")),
        "omega_acf_over_shear_rate": (scalar("omega_star_autocorrelation") / rate,
                                      scalar("omega_star_autocorrelation_stderr") / rate,
                                      dof("omega_star_autocorrelation")),
        "omega_star": (np.where(chosen, omega / rate, np.nan), omega_err / rate,
                       dof(OMEGA_STAR_ESTIMATORS[estimator])),
        "pressure": (pressure, pressure_err, dof("pressure")),
        "reduced_pressure": (pressure / rate**2, pressure_err / rate**2, dof("pressure")),
        "mu": (scalar("mu"), scalar("mu_stderr"), dof("mu")),
        "phi_bulk": (scalar("phi_bulk"), scalar("phi_bulk_stderr"), dof("phi_bulk")),
        "shear_rate_bulk": (rate, None, None),
    }
    pooled = pool_conditions(paths, points, groups, quantities, stationary)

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
        "run": ("run", np.asarray(paths),
                {"units": "1", "long_name": "run path (key~value under "
                                            "results/runs/spontaneous)"}),
        "group": ("run", np.asarray(groups),
                  {"units": "1", "long_name": "sweep groups holding the run"}),
        "swept_values": swept_coord("run", points),
        "run_condition": ("run", np.asarray([condition_path(p) for p in points]),
                          {"units": "1", "long_name": "condition of the run (its swept "
                                                      "values without the seed and the "
                                                      "record keys)"}),
        "strain_lag": ("strain_lag", lag, {"units": "1",
                                           "long_name": "gamma_dot tau (nominal shear rate)"}),
        "frequency": ("frequency", freq, {"units": "1",
                                          "long_name": "omega / gamma_dot (nominal)"}),
        **_parameter_coords([e["point"] for e in entries], "run", configs),
    }
    ds = xr.Dataset(data, coords=coords).merge(pooled)
    left_out = [f"{p} ({f})" for p, f, ok in zip(paths, failures, stationary, strict=True)
                if not ok]
    return finish(ds, "granwaves workflow-reduce spontaneous", omega_star_estimator=estimator,
                  non_stationary_runs=", ".join(left_out) or "none")


def _stationarity(files: Sequence, analyses: Sequence[xr.Dataset]
                  ) -> tuple[np.ndarray, list[str]]:
    """Each run's verdict [run] bool and what failed (the replica policy's run_verdict: the
    analysis' check of P and phi_bulk and the engine's of P and tau)."""
    passed, failures = [], []
    for file, a in zip(files, analyses, strict=True):
        if "stationarity_passed" not in a.attrs:
            raise DatasetError(f"{file}: no stationarity check; allowed: an analysis file "
                               "written by this version of `granwaves analyse` (analyse the "
                               "run again, e.g. snakemake --forcerun analyse)")
        ok, failed = run_verdict(a.attrs)
        passed.append(ok)
        failures.append(failed)
    return np.asarray(passed), failures


# ---------------------------------------------------------------------- forced
def reduce_forced(files: Sequence[str | Path], manifest: Sequence[Mapping]) -> xr.Dataset:
    """results/datasets/forced.nc: one entry per (run, tone) (dim `point`).

    |chi| and alpha of u_hat_x and u_hat_z per unit force density with block errors, in code
    units and in the paper's (rho, P, d), the tone's omega (code, / gamma_dot, d sqrt(rho/P),
    / omega* of the reference), its force density in P/d, and the run's scalars.
    """
    entries = _manifest(files, manifest, forced=True)
    rows: dict[str, list] = {}
    paths, groups, points, configs = [], [], [], []
    for file, entry in zip(files, entries, strict=True):
        a = open_dataset(file)
        config = json.loads(a.attrs["config_json"])
        ratios = entry["forcing"].get("omega_ratio")
        ratios = ratios if isinstance(ratios, list) else [ratios]
        n_tone = a.sizes["tone"]
        if len(ratios) != n_tone:
            raise DatasetError(f"{entry['path']}: {n_tone} tones in the analysis but "
                               f"omega_ratio {ratios!r} in its plan; allowed: one tone per "
                               "omega_ratio")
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
        cols["lockin_blocks"] = np.full(n_tone, float(a.attrs["n_blocks"]))
        for k, v in cols.items():
            rows.setdefault(k, []).append(np.asarray(v, dtype=float))
        paths += [entry["path"]] * n_tone
        groups += [",".join(entry["groups"])] * n_tone
        points += [entry["point"]] * n_tone
        configs += [{**config, **entry["forcing"]}] * n_tone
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
        "lockin_blocks": var("point", col["lockin_blocks"].astype(int), "1",
                             "blocks of the lock-in (its errors have lockin_blocks - 1 dof)"),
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
        "swept_values": swept_coord("point", points),
        **_parameter_coords(points, "point", configs),
    }
    ds = xr.Dataset(data, coords=coords)
    ds = ds.merge(_linearity(points, col))
    return finish(ds, "granwaves workflow-reduce forced")


def _linearity(points: Sequence[Mapping], col: Mapping[str, np.ndarray]) -> xr.Dataset:
    """Linearity of the z response (docs/analysis.md): for each tone measured at several
    forcing amplitudes (runs whose points differ only by forcing_amplitude), the chi-square
    test of analysis.lockin.linearity_check on the complex chi = A / F (dim
    `linearity_test`). The record keys do not tell runs apart here: a run at 2F may be
    recorded for less strain than the run at F it is compared with."""
    def key(i):
        rest = {k: v for k, v in points[i].items()
                if k != "forcing_amplitude" and k not in RECORD_KEYS}
        return point_path(rest), round(float(col["omega_ratio"][i]), 9)

    sets: dict = {}
    for i in range(len(points)):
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
