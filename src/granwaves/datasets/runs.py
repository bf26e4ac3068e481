"""spontaneous.nc and forced.nc from the runs' analysis files and the manifest that names
each run (docs/workflow.md, "Datasets"): what the fits, the model and the figures read.

Every reducer returns its dataset through granwaves.contract.build.build_dataset, from plain
{name: values}: names, dims, units and long names are its spec's (granwaves.contract).
Frequencies and stresses are also given in the paper's units: omega / gamma_dot (bulk shear
rate), P / (rho d^2 gamma_dot^2), and for the forced response omega d sqrt(rho/P) and
|chi| sqrt(rho P) / d (velocity per force density, in units of sqrt(P/rho) per P/d). Code
units: rho = d = 1.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from granwaves.analysis.defaults import OMEGA_STAR_ESTIMATORS
from granwaves.analysis.lees_edwards import is_lees_edwards
from granwaves.analysis.lockin import linearity_check
from granwaves.config import RECORD_KEYS
from granwaves.contract.catalogue import build_dataset
from granwaves.contract.estimators import SPONTANEOUS_ESTIMATES
from granwaves.contract.replicas import run_verdict, select_conditions
from granwaves.contract.run_file import CONFIG_KEYS, RUN_ATTRS
from granwaves.datasets.cf import open_dataset, swept_json
from granwaves.datasets.conditions import pool_conditions
from granwaves.errors import DatasetError
from granwaves.points import condition_path, group_replicas, point_path

# Common axes of the stacked spectra and autocorrelations.
N_COMMON = 400
# A p-value below this says the response depends on the forcing amplitude (not linear).
LINEARITY_SIGNIFICANCE = 0.01


# ---------------------------------------------------------------------- helpers
def manifest_entries(files: Sequence, manifest: Sequence[Mapping], forced: bool = False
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


def require_lees_edwards(files: Sequence, analyses: Sequence[xr.Dataset], wanted: bool) -> None:
    """DatasetError naming the analysis files whose cell is not the one a reducer takes:
    bulk.nc the Lees-Edwards runs (wanted True), the wall cell's datasets the others."""
    wrong = [str(f) for f, a in zip(files, analyses, strict=True)
             if is_lees_edwards(a) != wanted]
    if wrong:
        cell, other = (("lees_edwards", "walls") if wanted else ("walls", "lees_edwards"))
        raise DatasetError(f"analyses: {wrong} are of the {other} cell; allowed: {cell} runs "
                           "only (bulk.nc holds the Lees-Edwards runs, the other datasets the "
                           "wall cell's)")


def replica_selection(entries: Sequence[Mapping], files: Sequence,
                      analyses: Sequence[xr.Dataset]):
    """The conditions of the runs and the replicas each pools (granwaves.contract.replicas):
    (groups {condition: run indices}, stationary [run], failures [run],
    selected {condition: Replicas}, pooled_runs [[run index]] per condition)."""
    groups = group_replicas([e["point"] for e in entries])
    stationary, failures = stationarity_of_runs(files, analyses)
    selected = select_conditions(groups, stationary)
    return groups, stationary, failures, selected, [list(r.pooled) for r in selected.values()]


def run_coordinates(entries: Sequence[Mapping], configs: Sequence[dict]) -> dict:
    """What names each run [run]: run, group, swept_values and one param_<key> per swept key
    (union over the points, and phi always), valued from each run's config; omega_ratio, a
    list per run, is a variable of its own (forced.nc)."""
    points = [e["point"] for e in entries]
    out = {"run": np.asarray([e["path"] for e in entries]),
           "group": np.asarray([",".join(e["groups"]) for e in entries]),
           "swept_values": swept_json(points)}
    for key in sorted({k for p in points for k in p} - {"omega_ratio"} | {"phi"}):
        values = [c.get(key) for c in configs]
        if all(isinstance(v, int | float) for v in values):
            out[f"param_{key}"] = np.asarray(values, dtype=float)
        else:
            out[f"param_{key}"] = np.asarray([str(v) for v in values])
    return out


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


class _Scalars:
    """The analyses' scalar attributes, one value per run."""

    def __init__(self, analyses: Sequence[xr.Dataset]):
        self.analyses = analyses

    def __call__(self, name: str) -> np.ndarray:
        return np.array([float(a.attrs[name]) for a in self.analyses])

    def dof(self, prefix: str) -> np.ndarray:
        """Degrees of freedom of an estimate's block error: its blocks - 1."""
        return self(f"{prefix}_n_blocks") - 1


#: Frequencies of spontaneous.nc over the bulk shear rate: {name: analysis estimate}.
_OVER_SHEAR_RATE = {"omega0_over_shear_rate": "omega0_oscillator",
                    "fwhm_over_shear_rate": "fwhm_oscillator",
                    "omega_acf_over_shear_rate": "omega_star_autocorrelation"}


def reduce_spontaneous(files: Sequence[str | Path], manifest: Sequence[Mapping]
                       ) -> xr.Dataset:
    """results/datasets/spontaneous.nc: one entry per spontaneous run (dim `run`), from
    the runs' analysis files and the manifest [{path, groups, point}] in the same order.

    Scalars with block standard errors (the study's omega* and each estimator's, FWHM, P,
    mu), the measured run scalars, the swept parameters, and the autocorrelations
    C(gamma_dot tau) [run, strain_lag] and spectra D(omega) with their Gaussian fits
    [run, frequency] on common axes (frequency = omega / nominal shear rate); per condition
    the replicas pooled.
    """
    entries = manifest_entries(files, manifest)
    analyses = [open_dataset(f) for f in files]
    require_lees_edwards(files, analyses, False)
    estimator = _study_estimator(files, analyses)
    scalar = _Scalars(analyses)
    configs = [json.loads(a.attrs["config_json"]) for a in analyses]
    stationary, failures = stationarity_of_runs(files, analyses)
    data = {**run_coordinates(entries, configs),
            "run_condition": np.asarray([condition_path(e["point"]) for e in entries]),
            **_spectrum_estimates(scalar),
            **_study_omega_star(scalar, analyses, estimator),
            **_frequencies(scalar),
            **_stresses(scalar),
            **{key: scalar(key) for key in RUN_ATTRS},
            **{key: np.array([float(c[key]) for c in configs]) for key in CONFIG_KEYS},
            "phi_bulk_stderr": scalar("phi_bulk_stderr"),
            "spectrum_error_dof": scalar.dof("omega0_oscillator"),
            "stationarity_passed": stationary.astype(int),
            "stationarity_failures": np.asarray(failures),
            **_stacked_curves(analyses, scalar("shear_rate_nominal"))}
    paths = [e["path"] for e in entries]
    data.update(pool_conditions(paths, [e["point"] for e in entries], data["group"].tolist(),
                                _pooled_quantities(data, scalar, estimator), stationary))
    left_out = [f"{p} ({f})" for p, f, ok in zip(paths, failures, stationary, strict=True)
                if not ok]
    return build_dataset("spontaneous", data, "granwaves workflow-reduce spontaneous",
                         {"omega_star_estimator": estimator,
                          "non_stationary_runs": ", ".join(left_out) or "none"},
                         extra_attrs={"omega_star": {"estimator": estimator}},
                         fields={"estimator": estimator})


def _spectrum_estimates(scalar: _Scalars) -> dict:
    """Each stacked spectrum estimate and its error, in code units."""
    return {f"{q}{s}": scalar(f"{q}{s}") for q in SPONTANEOUS_ESTIMATES for s in ("", "_stderr")}


def _study_omega_star(scalar: _Scalars, analyses, estimator: str) -> dict:
    """The study's omega* over the bulk shear rate, its error and the estimator of each run's
    (the study's, or its stand-in where it is undefined for the run)."""
    rate = scalar("shear_rate_bulk")
    return {"omega_star": scalar("omega_star") / rate,
            "omega_star_stderr": scalar("omega_star_stderr") / rate,
            "omega_star_estimator": np.array([str(a.attrs["omega_star_estimator"])
                                              for a in analyses])}


def _frequencies(scalar: _Scalars) -> dict:
    """The frequencies compared (docs/analysis.md): omega_0, Q and FWHM from one fit, the
    paper's ACF omega* beside them, each over the bulk shear rate, with its error."""
    rate = scalar("shear_rate_bulk")
    out = {}
    for name, source in _OVER_SHEAR_RATE.items():
        out[name] = scalar(source) / rate
        out[f"{name}_stderr"] = scalar(f"{source}_stderr") / rate
    out["fwhm_over_omega0"] = scalar("fwhm_oscillator") / scalar("omega0_oscillator")
    return out


def _stresses(scalar: _Scalars) -> dict:
    """P (code units) and P / (rho d^2 gamma_dot^2) (bulk rate), mu, with their errors."""
    rate = scalar("shear_rate_bulk")
    pressure, pressure_err = scalar("pressure"), scalar("pressure_stderr")
    return {"pressure": pressure, "pressure_stderr": pressure_err,
            "reduced_pressure": pressure / rate**2,
            "reduced_pressure_stderr": pressure_err / rate**2,
            "mu": scalar("mu"), "mu_stderr": scalar("mu_stderr")}


def _stacked_curves(analyses: Sequence[xr.Dataset], nominal: np.ndarray) -> dict:
    """The autocorrelations over gamma_dot tau and the spectra (and their Gaussian fits)
    over omega / gamma_dot (nominal), each on a common axis."""
    lag_max = min(float(a["strain_lag"].values[-1]) for a in analyses)
    lag = np.linspace(0.0, lag_max, N_COMMON)
    freq_max = min(float(a["omega"].values[-1]) / n for a, n in zip(analyses, nominal,
                                                                     strict=True))
    freq = np.linspace(0.0, freq_max, N_COMMON)
    omegas = [a["omega"].values / n for a, n in zip(analyses, nominal, strict=True)]
    out = {"strain_lag": lag, "frequency": freq,
           "autocorrelation": _interp_rows([a["strain_lag"].values for a in analyses],
                                           [a["autocorrelation"].values for a in analyses],
                                           lag)}
    for name in ("psd", "psd_gaussian_fit"):
        out[name] = _interp_rows(omegas, [a[name].values * n for a, n in
                                          zip(analyses, nominal, strict=True)], freq)
    return out


def _pooled_quantities(data: Mapping, scalar: _Scalars, estimator: str) -> dict:
    """What is pooled per condition (contract.spontaneous.POOLED_QUANTITIES): {name: (values
    [run], stderrs [run] or None, dof [run] or None)}; the study's omega* from the runs
    measured by its estimator only."""
    chosen = data["omega_star_estimator"] == estimator
    dof = scalar.dof
    return {
        **{name: (data[name], data[f"{name}_stderr"], dof(source))
           for name, source in _OVER_SHEAR_RATE.items()},
        "quality_oscillator": (scalar("quality_oscillator"),
                               scalar("quality_oscillator_stderr"), dof("quality_oscillator")),
        "omega_star": (np.where(chosen, data["omega_star"], np.nan), data["omega_star_stderr"],
                       dof(OMEGA_STAR_ESTIMATORS[estimator])),
        "pressure": (data["pressure"], data["pressure_stderr"], dof("pressure")),
        "reduced_pressure": (data["reduced_pressure"], data["reduced_pressure_stderr"],
                             dof("pressure")),
        "mu": (data["mu"], data["mu_stderr"], dof("mu")),
        "phi_bulk": (data["phi_bulk"], data["phi_bulk_stderr"], dof("phi_bulk")),
        "shear_rate_bulk": (data["shear_rate_bulk"], None, None),
    }


def stationarity_of_runs(files: Sequence, analyses: Sequence[xr.Dataset]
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
#: Per point of forced.nc beside the responses: the run's scalars, one value per tone.
_FORCED_RUN_SCALARS = ("phi_bulk", "kappa_n", "inertial_number", "pressure", "shear_rate_bulk")
#: The columns of forced.nc that are computed only for the linearity tests.
_LINEARITY_ONLY = tuple(f"chi_{part}_{c}{s}" for part in ("real", "imag") for c in ("x", "z")
                        for s in ("", "_stderr"))


def reduce_forced(files: Sequence[str | Path], manifest: Sequence[Mapping],
                  lees_edwards: bool = False) -> xr.Dataset:
    """results/datasets/forced.nc: one entry per (run, tone) (dim `point`); with
    lees_edwards, bulk_forced.nc: the same of the Lees-Edwards cell's forced runs.

    |chi| and alpha of u_hat_x and u_hat_z per unit force density with block errors, in code
    units and in the paper's (rho, P, d), the tone's omega (code, / gamma_dot, d sqrt(rho/P),
    / omega* of the reference), its force density in P/d, and the run's scalars.
    """
    entries = manifest_entries(files, manifest, forced=True)
    rows: dict[str, list] = {}
    point_entries, configs = [], []
    for file, entry in zip(files, entries, strict=True):
        a = open_dataset(file)
        require_lees_edwards([file], [a], lees_edwards)
        for k, v in _forced_columns(a, entry).items():
            rows.setdefault(k, []).append(np.asarray(v, dtype=float))
        n_tone = a.sizes["tone"]
        point_entries += [entry] * n_tone
        configs += [{**json.loads(a.attrs["config_json"]), **entry["forcing"]}] * n_tone
    col = {k: np.concatenate(v) for k, v in rows.items()}
    data = {**run_coordinates(point_entries, configs),
            **{k: v for k, v in col.items() if k not in _LINEARITY_ONLY},
            "lockin_blocks": col["lockin_blocks"].astype(int),
            **_linearity([e["point"] for e in point_entries], col)}
    kind = "bulk_forced" if lees_edwards else "forced"
    return build_dataset(kind, data, f"granwaves workflow-reduce {kind}")


def _forced_columns(a: xr.Dataset, entry: Mapping) -> dict[str, np.ndarray]:
    """One forced run's columns [tone]: the tones' frequencies and force densities, the
    responses of u_hat_x and u_hat_z (code and paper units, the complex chi for the
    linearity tests) and the run's scalars."""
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
    force = a["forcing_density"].values
    cols = {"omega_code": omega, "omega_over_shear_rate": omega / rate,
            "omega_paper": omega / np.sqrt(p), "omega_ratio": np.asarray(ratios, float),
            "forcing_in_P_per_d": force / p}
    for c in ("x", "z"):
        sel = a.sel(component=c)
        for name in ("chi_amplitude", "phase"):
            cols[f"{name}_{c}"] = sel[name].values
            cols[f"{name}_{c}_stderr"] = sel[f"{name}_stderr"].values
        for part in ("real", "imag"):
            cols[f"chi_{part}_{c}"] = sel[f"amplitude_{part}"].values / force
            cols[f"chi_{part}_{c}_stderr"] = sel[f"amplitude_stderr_{part}"].values / force
        cols[f"response_{c}"] = sel["chi_amplitude"].values * np.sqrt(p)
        cols[f"response_{c}_stderr"] = sel["chi_amplitude_stderr"].values * np.sqrt(p)
    for key in _FORCED_RUN_SCALARS:
        cols[key] = np.full(n_tone, float(a.attrs[key]))
    cols["lockin_blocks"] = np.full(n_tone, float(a.attrs["n_blocks"]))
    return cols


def _linearity(points: Sequence[Mapping], col: Mapping[str, np.ndarray]) -> dict:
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
    return {"linearity_p_value": np.asarray(out["p_value"], float),
            "linearity_chi2": np.asarray(out["chi2"], float),
            "linearity_dof": np.asarray(out["dof"], float),
            "linearity_max_deviation": np.asarray(out["max_deviation_in_stderr"], float),
            "linearity_run": np.asarray([k[0] for k in sets], dtype=str),
            "linearity_omega_ratio": np.asarray([k[1] for k in sets], float)}
