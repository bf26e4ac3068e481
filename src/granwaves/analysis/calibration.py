"""Calibration of the within-run errors on synthetic records built like the study's runs
(docs/analysis.md, "Errors"): does each estimator's reported standard error predict its
scatter over independent records, and do its 68 % and 95 % Student-t intervals cover?

    CONDITIONS                          sampling, record, omega_0 and Q of study conditions
    calibrate(condition, n_trials, rng) -> list[Calibration]  one row per estimator
    replica_calibration(name, values, stderrs, dof, phi_bulk) -> ReplicaCalibration
        the same question on the study's own independent replicas of one condition

Records (code units, gamma_dot = 1):
- spontaneous: u_hat_z as the velocity of a noise-driven damped oscillator of the
  condition's omega_0 and Q (synthetic.damped_oscillator_noise), analysed by
  spectra.analyse_spontaneous at the study's defaults (8 jackknife groups). Truths: omega_0,
  Q, FWHM = omega_0 / Q; the ACF's first maximum of the infinite record
  (estimator_bias.acf_max_over_omega0); the Gaussian centre at the midpoint of the line's
  half maxima, sqrt(g^2 + 4 omega_0^2) / 2, and its FWHM g = omega_0 / Q.
- record means: P(t), tau(t) = mu P(t) (1 + noise) and phi_bulk(t) as Gaussian AR(1)
  series of correlation time MEAN_CORRELATION_STRAIN (an assumption: the run files of the
  study are not kept), analysed by summary.steady_state and stationarity's phi_bulk error.
- forced: three tones of the study's reference row (0.40, 0.97, 1.61 omega*) over the
  spontaneous noise of phi 0.78, 190 strain, 16 lock-in blocks (the study's), amplitudes that
  give |chi| errors of 3-10 % (unit noise variance); lockin.lockin. Truths: each tone's
  amplitude and phase.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy import signal as sps
from scipy import stats

from granwaves.analysis.estimator_bias import acf_max_over_omega0
from granwaves.analysis.lockin import lockin
from granwaves.analysis.series import AnalysisError
from granwaves.analysis.spectra import analyse_spontaneous
from granwaves.analysis.stationarity import record_stationarity
from granwaves.analysis.summary import steady_state
from granwaves.analysis.synthetic import damped_oscillator_noise

# The published study's runs (their analysis files, results/runs/spontaneous): sampling
# interval and record [code time], and the pooled omega_0 [rad per code time] and Q.
CONDITIONS = {
    "phi 0.78": {"dt": 0.02, "n_time": 5000, "omega0": 3.7, "quality": 1.6},
    "phi 0.74": {"dt": 0.02, "n_time": 15000, "omega0": 0.92, "quality": 3.5},
}
MEAN_CORRELATION_STRAIN = 1.0
FORCED = {"dt": 0.02, "n_time": 9500, "omega_star": 4.0, "ratios": (0.40, 0.97, 1.61),
          "n_blocks": 16, "amplitude": 1.0}
LEVELS = (0.68, 0.95)


@dataclass(frozen=True)
class Calibration:
    """One estimator over n_trials independent records.

    truth; bias: mean - truth, relative to the truth; observed_sd: the estimates' scatter;
    predicted_sd: rms of the reported standard errors (median_predicted_sd: their median, which
    a few runaway jackknife errors do not set); dof: their degrees of freedom;
    coverage_68/95: fraction of the Student-t intervals holding the truth; coverage_68/95_mean:
    holding the ensemble mean instead (the error model alone, without the estimator's
    bias); n_trials: records with a finite estimate and error."""

    name: str
    truth: float
    bias: float
    observed_sd: float
    predicted_sd: float
    median_predicted_sd: float
    dof: int
    coverage_68: float
    coverage_95: float
    coverage_68_mean: float
    coverage_95_mean: float
    n_trials: int


def _row(name, truth, values, stderrs, dof) -> Calibration:
    v, s = np.asarray(values, dtype=float), np.asarray(stderrs, dtype=float)
    ok = np.isfinite(v) & np.isfinite(s)
    v, s = v[ok], s[ok]
    mean = float(v.mean())

    def cover(level, centre):
        half = float(stats.t.ppf(0.5 + 0.5 * level, dof)) * s
        return float(np.mean(np.abs(v - centre) <= half))

    return Calibration(name=name, truth=float(truth), bias=(mean - truth) / truth,
                       observed_sd=float(v.std(ddof=1)), predicted_sd=float(np.sqrt(np.mean(s**2))),
                       median_predicted_sd=float(np.median(s)),
                       dof=int(dof), coverage_68=cover(0.68, truth), coverage_95=cover(0.95, truth),
                       coverage_68_mean=cover(0.68, mean), coverage_95_mean=cover(0.95, mean),
                       n_trials=int(ok.sum()))


def _spectral(condition: dict, n_trials: int, rng, n_blocks: int) -> list[Calibration]:
    dt, n, w0, q = (condition[k] for k in ("dt", "n_time", "omega0", "quality"))
    time = dt * np.arange(n)
    fields = {"omega_0 (oscillator fit)": ("oscillator_omega0", w0),
              "Q (oscillator fit)": ("oscillator_quality", q),
              "FWHM (oscillator fit)": ("oscillator_fwhm", w0 / q),
              "omega* (ACF first maximum)": ("omega_star",
                                             w0 * float(acf_max_over_omega0(q))),
              "Gaussian centre": ("gaussian_centre", math.sqrt((w0 / q) ** 2 + 4 * w0**2) / 2),
              "FWHM (Gaussian)": ("gaussian_fwhm", w0 / q)}
    values = {k: [] for k in fields}
    errors = {k: [] for k in fields}
    for _ in range(n_trials):
        x = damped_oscillator_noise(rng, n, dt, w0, q)
        try:
            res = analyse_spontaneous(time, x, n_blocks=n_blocks, require_peak_fits=False)
        except AnalysisError:  # no peak found at all: a record without any estimate
            res = None
        for key, (attr, _) in fields.items():
            est = getattr(res, attr) if res is not None else None
            values[key].append(est.value if est else math.nan)
            errors[key].append(est.stderr if est else math.nan)
    return [_row(k, truth, values[k], errors[k], n_blocks - 1)
            for k, (_, truth) in fields.items()]


def _ar1(rng, n: int, dt: float, correlation_time: float, size=()) -> np.ndarray:
    """Stationary Gaussian AR(1) series of unit variance and correlation time [code time]."""
    a = math.exp(-dt / correlation_time)
    drive = rng.standard_normal(size + (n,)) * math.sqrt(1 - a * a)
    drive[..., 0] = rng.standard_normal(size)
    return sps.lfilter([1.0], [1.0, -a], drive, axis=-1)


def _means(condition: dict, n_trials: int, rng) -> list[Calibration]:
    dt, n = condition["dt"], condition["n_time"]
    p0, mu0, phi0 = 60.0, 0.35, 0.78
    rows = {"P": [], "mu": [], "phi_bulk": []}
    for _ in range(n_trials):
        noise = _ar1(rng, n, dt, MEAN_CORRELATION_STRAIN, (3,))
        pressure = p0 * (1 + 0.05 * noise[0])
        ds = xr.Dataset({"time": ("time", dt * np.arange(n)), "pressure": ("time", pressure),
                         "shear_stress": ("time", mu0 * pressure * (1 + 0.03 * noise[1])),
                         "phi_bulk_series": ("time", phi0 + 0.002 * noise[2])})
        steady = steady_state(ds)
        phi = record_stationarity(ds)
        rows["P"].append((steady["pressure"].value, steady["pressure"].stderr))
        rows["mu"].append((steady["mu"].value, steady["mu"].stderr))
        rows["phi_bulk"].append((float(ds["phi_bulk_series"].mean()), phi["phi_bulk_stderr"]))
    dof = steady["pressure"].dof
    return [_row(k, t, *np.array(rows[k]).T, dof)
            for k, t in (("P", p0), ("mu", mu0), ("phi_bulk", phi0))]


def _forced(n_trials: int, rng) -> list[Calibration]:
    f = FORCED
    cond = CONDITIONS["phi 0.78"]
    time = f["dt"] * np.arange(f["n_time"])
    omegas = f["omega_star"] * np.array(f["ratios"])
    phases = np.array([0.8, -0.3, -1.2])
    chi, chi_err, alpha, alpha_err = ([] for _ in range(4))
    for _ in range(n_trials):
        x = damped_oscillator_noise(rng, f["n_time"], f["dt"], cond["omega0"], cond["quality"])
        x = x / x.std() + f["amplitude"] * np.sin(np.outer(omegas, time)
                                                  + phases[:, None]).sum(axis=0)
        res = lockin(time, x, omegas, n_blocks=f["n_blocks"])
        chi.append(res.chi_amplitude.value)
        chi_err.append(res.chi_amplitude.stderr)
        alpha.append(res.phase.value)
        alpha_err.append(res.phase.stderr)
    rows = []
    for j, r in enumerate(f["ratios"]):
        rows.append(_row(f"|chi| at {r:g} omega*", f["amplitude"], np.array(chi)[:, j],
                         np.array(chi_err)[:, j], f["n_blocks"] - 1))
        rows.append(_row(f"phase at {r:g} omega*", phases[j], np.array(alpha)[:, j],
                         np.array(alpha_err)[:, j], f["n_blocks"] - 1))
    return rows


def calibrate(condition: str, n_trials: int, rng: np.random.Generator, n_blocks: int = 8,
              parts: tuple[str, ...] = ("spectrum", "means", "forced")) -> list[Calibration]:
    """The calibration rows of one condition of CONDITIONS (module docstring).

    n_trials independent records per part (>= 10); n_blocks: the spectrum's jackknife groups;
    parts: which of "spectrum", "means", "forced" (the forced rows are the same for every
    condition: the study forces at phi 0.78)."""
    if condition not in CONDITIONS:
        raise AnalysisError(f"condition: {condition!r}; allowed: one of {list(CONDITIONS)}")
    if not (isinstance(n_trials, int) and n_trials >= 10):
        raise AnalysisError(f"n_trials: {n_trials!r}; allowed: an integer >= 10")
    out: list[Calibration] = []
    if "spectrum" in parts:
        out += _spectral(CONDITIONS[condition], n_trials, rng, n_blocks)
    if "means" in parts:
        out += _means(CONDITIONS[condition], n_trials, rng)
    if "forced" in parts:
        out += _forced(n_trials, rng)
    return out


@dataclass(frozen=True)
class ReplicaCalibration:
    """One estimator over the independent replicas of one condition (the study's own runs).

    Each replica is predicted from the others, leave-one-out: their straight line against
    the bulk phi (phi_corrected: the replicas differ in phi_bulk by ~0.001, which moves
    omega_0 by ~4 % at phi 0.78) or their mean, at the replica's own phi; z_i = (x_i -
    prediction) / sqrt(s_i^2 + var(prediction)), var(prediction) from the others' reported
    errors. predicted_sd: rms of the reported errors; observed_sd: the scatter the
    predictions leave, sqrt(mean (x_i - prediction)^2 / (1 + leverage_i)) (equal errors); ratio:
    predicted / observed; rms_z: 1 when the errors are right; coverage_68/95: fraction of
    |z_i| within the Student-t quantiles of the errors' dof; n_replicas."""

    name: str
    phi_corrected: bool
    predicted_sd: float
    observed_sd: float
    ratio: float
    rms_z: float
    coverage_68: float
    coverage_95: float
    dof: int
    n_replicas: int


def replica_calibration(name: str, values, stderrs, dof: int, phi_bulk=None
                        ) -> ReplicaCalibration:
    """The leave-one-out calibration of one estimator over R >= 4 replicas (values and
    their reported stderrs [R]; dof of each error; phi_bulk [R] or None for no correction,
    the phi_bulk row itself). Non-finite entries are left out."""
    v, s = np.asarray(values, dtype=float), np.asarray(stderrs, dtype=float)
    phi = np.zeros_like(v) if phi_bulk is None else np.asarray(phi_bulk, dtype=float)
    ok = np.isfinite(v) & np.isfinite(s) & np.isfinite(phi)
    v, s, phi = v[ok], s[ok], phi[ok]
    n = v.size
    n_par = 1 if phi_bulk is None else 2
    if n < n_par + 3:
        raise AnalysisError(f"{name}: {n} replicas with finite values; allowed: at least "
                            f"{n_par + 3}")
    z, resid2 = np.empty(n), np.empty(n)
    for i in range(n):
        keep = np.arange(n) != i
        x = phi[keep] - phi[keep].mean()
        design = np.column_stack([np.ones(n - 1), x])[:, :n_par]
        coef = np.linalg.lstsq(design, v[keep], rcond=None)[0]
        at = np.array([1.0, phi[i] - phi[keep].mean()])[:n_par]
        # the prediction's variance from the others' errors (ordinary least squares)
        inv = np.linalg.inv(design.T @ design)
        weights = at @ inv @ design.T
        var_pred = float(np.sum(weights**2 * s[keep] ** 2))
        leverage = var_pred / float(np.mean(s[keep] ** 2))
        d = v[i] - float(at @ coef)
        z[i] = d / math.sqrt(s[i] ** 2 + var_pred)
        resid2[i] = d * d / (1.0 + leverage)
    predicted = float(np.sqrt(np.mean(s**2)))
    observed = float(np.sqrt(np.mean(resid2)))

    def cover(level):
        return float(np.mean(np.abs(z) <= stats.t.ppf(0.5 + 0.5 * level, dof)))

    return ReplicaCalibration(name=name, phi_corrected=phi_bulk is not None,
                              predicted_sd=predicted, observed_sd=observed,
                              ratio=predicted / observed, rms_z=float(np.sqrt(np.mean(z**2))),
                              coverage_68=cover(0.68), coverage_95=cover(0.95), dof=int(dof),
                              n_replicas=n)
