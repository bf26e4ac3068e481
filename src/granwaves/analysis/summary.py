"""The measurements of one run file (docs/run-file.md), which per_run.analyse_run combines.

    steady_state(ds) -> dict of Estimate  P, tau, mu with block errors; I, kappa_n, phi_bulk
    spontaneous_spectrum(ds) -> Dataset   ACF, Welch PSD, peak fits, omega* per estimator
    forced_response(ds) -> Dataset        lock-in per component (x, z) and tone
    forced_linearity([responses]) -> dict chi independent of the forcing amplitude?

Pure functions of the Dataset (no files written; the caller adds provenance and writes with
granwaves.io.write_netcdf). Frequencies stay in code units [rad per code time]; the nominal
and bulk shear rates are copied into the attributes so that readers can form omega/gamma_dot.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from granwaves.analysis.blocks import Estimate, from_blocks
from granwaves.analysis.defaults import (
    DEFAULT_LOCKIN_BLOCKS,
    DEFAULT_MEAN_BLOCKS,
    DEFAULT_SPECTRUM_BLOCKS,
)
from granwaves.analysis.lockin import linearity_check, lockin
from granwaves.analysis.series import AnalysisError, block_slices, check_finite
from granwaves.analysis.spectra import analyse_spontaneous, oscillator_line
from granwaves.contract import units
from granwaves.contract.analysis_file import FORCED_ANALYSIS, SPECTRUM_ANALYSIS
from granwaves.contract.build import build
from granwaves.contract.estimators import SPECTRUM_ESTIMATES
from granwaves.contract.run_file import DIRECTION_FLAGS, RUN_SCALARS

COMPONENTS = ("x", "z")


def _attr(ds: xr.Dataset, name: str):
    if name not in ds.attrs:
        raise AnalysisError(f"run file: attribute {name!r} is missing; allowed: a run file "
                            "as described in docs/run-file.md")
    return ds.attrs[name]


def _var(ds: xr.Dataset, name: str, mode: int | None = None) -> np.ndarray:
    if name not in ds:
        raise AnalysisError(f"run file: variable {name!r} is missing; allowed: a run file as "
                            "described in docs/run-file.md")
    da = ds[name]
    if mode is not None:
        if "mode" not in da.dims or mode not in da["mode"].values:
            raise AnalysisError(f"mode: {mode!r} not in {name}; allowed: "
                                f"{np.atleast_1d(da['mode'].values).tolist()}")
        da = da.sel(mode=mode)
    return check_finite(name, da.values)


def steady_state(ds: xr.Dataset, n_blocks: int = DEFAULT_MEAN_BLOCKS) -> dict:
    """Steady-state wall stresses with block errors, and the run's measured scalars.

    Returns {"pressure", "shear_stress", "mu": Estimate} (mu = <tau> / <P> over the record and
    per block) plus the RUN_SCALARS attributes present in the file.
    """
    time = _var(ds, "time")
    pressure = _var(ds, "pressure")
    tau = _var(ds, "shear_stress")
    blocks = block_slices(time.size, n_blocks, 2, "the steady-state averages")
    p_b = np.array([pressure[b].mean() for b in blocks])
    t_b = np.array([tau[b].mean() for b in blocks])
    out: dict = {
        "pressure": from_blocks(p_b, "record_mean", units.STRESS,
                                value=pressure.mean()),
        "shear_stress": from_blocks(t_b, "record_mean", units.STRESS,
                                    value=tau.mean()),
        "mu": from_blocks(t_b / p_b, "ratio_of_record_means", "1",
                          value=tau.mean() / pressure.mean()),
    }
    out.update({k: ds.attrs[k] for k in RUN_SCALARS if k in ds.attrs})
    return out


def _estimate_attrs(estimates: dict[str, Estimate]) -> dict:
    attrs = {}
    for prefix, est in estimates.items():
        attrs.update(est.as_dict(prefix))
    return attrs


def spontaneous_spectrum(ds: xr.Dataset, component: str = "z", mode: int = 1,
                         n_blocks: int = DEFAULT_SPECTRUM_BLOCKS,
                         quadratures: tuple[str, ...] | None = None, **options) -> xr.Dataset:
    """Spectrum of u_hat_<component> (projection on sin(mode pi z / H)) of a run; or, with
    `quadratures` (run-file variables on (mode, time), e.g. u_hat_z and u_hat_z_cos of a
    Lees-Edwards run), of those series of `mode` taken together as the quadratures of one
    mode (spectra.analyse_spontaneous; `component` is then not read).

    options go to spectra.analyse_spontaneous (segment_periods, nperseg, window, line_shape,
    max_lag). n_blocks: jackknife groups of the errors (spectra.analyse_spontaneous). Returns
    a Dataset with coords lag [code time], strain_lag (nominal
    gamma_dot tau), omega [rad per code time]; variables autocorrelation (lag), psd,
    psd_gaussian_fit, psd_oscillator_fit (omega); and attributes: every estimate under its
    estimator's name (omega_star_autocorrelation, omega_peak_gaussian, fwhm_gaussian,
    omega0_oscillator, quality_oscillator, fwhm_oscillator, each with _stderr, _ci_low,
    _ci_high, _n_blocks, _estimator, _unit, _confidence; NaN where the autocorrelation's
    lobe is not significant, with the reason in omega_star_autocorrelation_status; NaN where
    a peak fit failed with require_peak_fits=False, with the reasons in peak_fit_status), the
    settings (setting_*), the shear rates.
    """
    if quadratures is None:
        if component not in COMPONENTS:
            raise AnalysisError(f"component: {component!r}; allowed: one of "
                                f"{list(COMPONENTS)}")
        name = f"u_hat_{component}"
        signal = _var(ds, name, mode)
    else:
        name = ", ".join(quadratures)
        signal = np.stack([_var(ds, q, mode) for q in quadratures])
    res = analyse_spontaneous(_var(ds, "time"), signal, n_blocks=n_blocks,
                              unit=units.ANGULAR_FREQUENCY, **options)
    g, o = res.gaussian, res.oscillator
    gauss_line = g.amplitude * np.exp(-0.5 * ((res.omega - g.centre)
                                              / (g.fwhm / (2 * np.sqrt(2 * np.log(2))))) ** 2)
    osc_line = oscillator_line(res.omega, o.amplitude, o.omega0, o.quality, o.baseline,
                               o.line_shape)
    shear_rate = float(_attr(ds, "shear_rate_nominal"))
    settings = {f"setting_{k}": (np.asarray(v, dtype=float) if isinstance(v, tuple) else v)
                for k, v in res.settings.items()
                if k not in ("autocorrelation_status", "peak_fit_status")}
    settings["omega_star_autocorrelation_status"] = res.settings["autocorrelation_status"]
    settings["peak_fit_status"] = res.settings["peak_fit_status"]
    attrs = {"signal": name, "mode": mode, "shear_rate_nominal": shear_rate,
             "shear_rate_bulk": float(ds.attrs.get("shear_rate_bulk", np.nan)),
             "psd_convention": "one-sided, per unit angular frequency: integral_0^inf "
                               "psd domega = variance of the signal",
             **settings,
             **_estimate_attrs({q.name: getattr(res, q.result_field)
                                for q in SPECTRUM_ESTIMATES})}
    return build(SPECTRUM_ANALYSIS,
                 {"autocorrelation": res.autocorrelation, "psd": res.psd,
                  "psd_gaussian_fit": gauss_line, "psd_oscillator_fit": osc_line,
                  "lag": res.lag, "strain_lag": shear_rate * res.lag, "omega": res.omega},
                 attrs, fields={"signal": name})


def _tones(ds: xr.Dataset):
    # run files written before the force per grain had its own name called it
    # forcing_amplitude (the workflow's name for the force density in P/d)
    per_grain = "forcing_force_per_grain" if "forcing_force_per_grain" in ds else \
        "forcing_amplitude"
    for name in ("forcing_angular_frequency", per_grain, "forcing_direction"):
        if name not in ds:
            raise AnalysisError(f"run file: variable {name!r} is missing; allowed: a run file "
                                "as described in docs/run-file.md")
    omegas = check_finite("forcing_angular_frequency", ds["forcing_angular_frequency"].values)
    amps = check_finite(per_grain, ds[per_grain].values)
    if omegas.size == 0:
        raise AnalysisError("forcing: the run has no tones (a spontaneous run); allowed: a "
                            "forced run, or use spontaneous_spectrum")
    if np.any(amps <= 0):
        raise AnalysisError(f"{per_grain}: {amps!r}; allowed: > 0 for every tone (a "
                            "response per unit force needs a force)")
    directions = [DIRECTION_FLAGS.get(int(v), "?") for v in ds["forcing_direction"].values]
    return omegas, amps, directions


def forced_response(ds: xr.Dataset, mode: int = 1, n_blocks: int = DEFAULT_LOCKIN_BLOCKS
                    ) -> xr.Dataset:
    """Lock-in of u_hat_x and u_hat_z (mode `mode`) at every forcing tone of a run.

    Force density F = number_density * forcing_amplitude (n measured in the bulk); the phase
    origin is the forcing sin(omega (time + record_start_time)). Returns a Dataset on dims
    (component: x, z; tone) with chi_amplitude |A|/F [velocity per force density, code
    units], phase alpha [rad] (u = |chi| F sin(omega t + alpha)), their _stderr, _ci_low,
    _ci_high, and amplitude_real/imag with their _stderr (A, [d per code time]).
    """
    omegas, amps, directions = _tones(ds)
    density = float(_attr(ds, "number_density"))
    if not density > 0:
        raise AnalysisError(f"number_density: {density!r}; allowed: > 0")
    forcing = density * amps
    offset = float(_attr(ds, "record_start_time"))
    time = _var(ds, "time")
    series = np.stack([_var(ds, f"u_hat_{c}", mode) for c in COMPONENTS])
    res = lockin(time, series, omegas, n_blocks=n_blocks, forcing_density=forcing,
                 time_offset=offset, unit=units.SUSCEPTIBILITY)
    data = {}
    for prefix, est in (("chi_amplitude", res.chi_amplitude), ("phase", res.phase)):
        data[prefix] = est.value
        data[f"{prefix}_stderr"] = est.stderr
        data[f"{prefix}_ci_low"] = est.ci_low
        data[f"{prefix}_ci_high"] = est.ci_high
    data.update({"amplitude_real": res.amplitude.real, "amplitude_imag": res.amplitude.imag,
                 "amplitude_stderr_real": res.amplitude_stderr_real,
                 "amplitude_stderr_imag": res.amplitude_stderr_imag,
                 "component": list(COMPONENTS), "angular_frequency": omegas,
                 "forcing_density": forcing, "forcing_direction": directions,
                 "periods_per_block": res.periods_per_block})
    return build(FORCED_ANALYSIS, data, {
        "estimator": res.chi_amplitude.estimator, "n_blocks": n_blocks,
        "confidence": res.chi_amplitude.confidence, "mode": mode,
        "record_start_time": offset, "number_density": density,
        "phase_convention": "u_hat(t) = |chi| F sin(omega (time + record_start_time) + alpha)",
        "shear_rate_nominal": float(ds.attrs.get("shear_rate_nominal", np.nan))})


def forced_linearity(responses, component: str = "z", tone: int = 0,
                     significance: float = 0.01) -> dict:
    """lockin.linearity_check across runs forced at one frequency with different amplitudes.

    responses: forced_response() Datasets (>= 2), whose tone `tone` has the same angular
    frequency; component: "x" or "z". chi = A / F per run, its stderr that of A over F.
    Returns linearity_check's dict plus the angular_frequency and the forcing densities.
    """
    if component not in COMPONENTS:
        raise AnalysisError(f"component: {component!r}; allowed: one of {list(COMPONENTS)}")
    if len(responses) < 2:
        raise AnalysisError(f"responses: {len(responses)} run(s); allowed: >= 2 forcing "
                            "amplitudes")
    sel = [r.sel(component=component).isel(tone=tone) for r in responses]
    omegas = np.array([float(r.angular_frequency) for r in sel])
    if not np.allclose(omegas, omegas[0], rtol=1e-9):
        raise AnalysisError(f"angular_frequency: {omegas.tolist()} differ; allowed: runs "
                            "forced at the same frequency")
    force = np.array([float(r.forcing_density) for r in sel])
    chi = np.array([complex(float(r.amplitude_real), float(r.amplitude_imag)) for r in sel])
    s_re = np.array([float(r.amplitude_stderr_real) for r in sel]) / force
    s_im = np.array([float(r.amplitude_stderr_imag) for r in sel]) / force
    out = linearity_check(force, chi / force, s_re, s_im, significance)
    return {**out, "angular_frequency": float(omegas[0]), "forcing_density": force.tolist(),
            "component": component}
