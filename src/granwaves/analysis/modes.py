"""The spontaneous spectrum of every mode sin(n pi z / H): the measured dispersion relation
(docs/analysis.md, "Modes").

    mode_analysis(ds, mode1_z, n_blocks) -> Dataset    variables on dims (mode, component)

For n = 1..n_modes and each component c of the run file's projections u_hat_c(n, t):

- omega_0 and Q of the damped-oscillator fit of the Welch PSD, with jackknife errors: the study's
  estimator (analysis.spectra.analyse_spontaneous, "damped_oscillator_fit"), run on the mode's
  own series with the same defaults (Welch segments of SEGMENT_PERIODS periods of that
  series' own omega*, shortened to fit the record). Mode 1 of u_hat_z is the analysis's own
  spectrum (`mode1_z`, with its segment retries), so that it is the number spontaneous.nc
  holds.
- A mode that the fit cannot measure is NaN with the reason in `mode_status`: the fit failed,
  Q < 1/2 (overdamped: no oscillation in time, the line's maximum is set by its width),
  omega_0 outside the band searched for the peak (a quarter to 4 x the series' omega*), or
  drowned in noise: the fitted line under MIN_CONTRAST x its background in that band, or an
  error of omega_0 above MAX_RELATIVE_ERROR.
- The polarisation of each mode from the cross-spectrum of u_hat_x and u_hat_z, summed over
  the half-power band of the u_hat_z peak, omega_0 (1 -/+ 1/(2Q)) (at least its nearest bin):
  r = S_zx / S_zz, the complex ratio u_x / u_z of the part of u_x coherent with u_z
  (u = Re[A exp(i omega t)]: arg r > 0 when u_x leads u_z; the continuum model's u_x / u_z
  of the free mode is the same quantity), reported as |r| and arg r, and the coherence
  gamma^2 = |S_zx|^2 / (S_xx S_zz) in that band (1: u_x is a linear response to u_z; 0:
  unrelated). Jackknife errors as for the spectra (the phase spread taken about the whole
  record's phase).

Frequencies in rad per code time (the run file's), as the rest of the analysis file.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from granwaves.analysis.blocks import from_jackknife
from granwaves.analysis.series import AnalysisError
from granwaves.analysis.spectra import jackknife_psds, welch_segments
from granwaves.analysis.summary import COMPONENTS, spontaneous_spectrum
from granwaves.contract.analysis_file import MODE_ANALYSIS
from granwaves.contract.build import build
from granwaves.contract.estimators import OSCILLATOR_METHOD

# Below this Q the oscillator has no oscillation in time (real poles): not a mode.
MIN_QUALITY = 0.5
# A mode whose omega_0 has a larger relative block error is not resolved from the noise.
MAX_RELATIVE_ERROR = 0.5
# A fitted line less than this many times its background in the searched band is no peak.
MIN_CONTRAST = 2.0
# The stored PSDs: on a common uniform axis from 0 to the Nyquist frequency.
N_PSD = 400


def _contrast(spectrum: xr.Dataset) -> float:
    """Height of the fitted line over its lowest value in the searched band (its background)."""
    hi = float(np.atleast_1d(spectrum.attrs["setting_peak_search_range"])[-1])
    omega = spectrum["omega"].values
    line = spectrum["psd_oscillator_fit"].values[(omega > 0) & (omega <= hi)]
    return float(line.max() / line.min()) if line.size and line.min() > 0 else math.nan


def _unmeasured(spectrum: xr.Dataset) -> str:
    """Why the oscillator fit of a mode's spectrum is not a measurement, or "" if it is."""
    a = spectrum.attrs
    omega0, q = float(a["omega0_oscillator"]), float(a["quality_oscillator"])
    stderr = float(a["omega0_oscillator_stderr"])
    lo, hi = (float(v) for v in np.atleast_1d(a["setting_peak_search_range"]))
    if not math.isfinite(omega0):
        return f"no fit: {a['peak_fit_status']}"
    if q < MIN_QUALITY:
        return f"overdamped: Q = {q:.3g} < {MIN_QUALITY:g} (omega_0 = {omega0:.4g})"
    if not lo <= omega0 <= hi:
        return f"no peak: omega_0 = {omega0:.4g} outside the searched band ({lo:.4g}, {hi:.4g})"
    contrast = _contrast(spectrum)
    if not contrast >= MIN_CONTRAST:
        return (f"drowned: the fitted peak is {contrast:.3g} x its background (< "
                f"{MIN_CONTRAST:g}; omega_0 = {omega0:.4g})")
    if not stderr <= MAX_RELATIVE_ERROR * omega0:
        return (f"drowned: block error of omega_0 {stderr:.3g} above {MAX_RELATIVE_ERROR:g} x "
                f"omega_0 = {omega0:.4g}")
    return ""


def measured_fit(spectrum: xr.Dataset) -> tuple[dict, str]:
    """{omega0, omega0_stderr, quality, quality_stderr} of a spectrum and its status."""
    a = spectrum.attrs
    values = {"omega0": float(a["omega0_oscillator"]),
              "omega0_stderr": float(a["omega0_oscillator_stderr"]),
              "quality": float(a["quality_oscillator"]),
              "quality_stderr": float(a["quality_oscillator_stderr"])}
    why = _unmeasured(spectrum)
    if why:
        values = dict.fromkeys(values, math.nan)
    return values, why or "ok"


def _band_periodograms(uz, ux, dt, nperseg, omega0, quality):
    """Per Welch segment, (S_zz, S_xx, S_zx) [n_segments] of u_z, u_x [n_time] summed over
    omega0 (1 -/+ 1/(2Q)) (at least its nearest bin); their means over the segments are the
    record's band spectra. u_z, u_x [n_quadrature, n_time] (the quadratures of one mode):
    each segment's spectra are the quadratures' mean (conj(Z_q) X_q averaged over q)."""
    omega, z = welch_segments(uz, dt, nperseg)
    _, x = welch_segments(ux, dt, nperseg)
    band = np.abs(omega - omega0) <= omega0 / (2 * quality)
    if not band.any():
        band = np.abs(omega - omega0) == np.abs(omega - omega0).min()
    z, x = z[..., band], x[..., band]
    # conj(Z) X: u_x = r u_z gives r S_zz (scipy's csd(u_z, u_x))
    spectra = np.stack([np.sum(np.abs(z) ** 2, axis=-1), np.sum(np.abs(x) ** 2, axis=-1),
                        np.sum(np.conj(z) * x, axis=-1)], axis=-1)
    return spectra.mean(axis=0) if spectra.ndim == 3 else spectra


def polarisation(time, u_z, u_x, nperseg: int, omega0: float, quality: float,
                 n_blocks: int) -> dict:
    """The polarisation of one mode (module docstring): {amplitude, phase, coherence} and
    their _stderr (delete-one-group jackknife over n_blocks groups of Welch segments, as the
    spectra), from u_z, u_x [n_time] (or the quadratures of the mode, [n_quadrature, n_time]:
    _band_periodograms) sampled at `time` [code time], Welch segments of nperseg
    samples, the band of the u_z peak (omega0 [rad per code time], Q)."""
    dt = float(time[1] - time[0])
    per_segment = _band_periodograms(u_z, u_x, dt, nperseg, omega0, quality)
    jack = jackknife_psds(per_segment, n_blocks)

    def measures(spectra):
        s_zz, s_xx, s_zx = spectra[..., 0].real, spectra[..., 1].real, spectra[..., 2]
        r = s_zx / s_zz
        return np.abs(r), r, np.abs(s_zx) ** 2 / (s_xx * s_zz)

    amp, r, coh = measures(per_segment.mean(axis=0))
    amp_j, r_j, coh_j = measures(jack)
    phase = float(np.angle(r))
    phase_j = phase + np.angle(r_j / r)  # spread about the record's phase: no 2 pi wrap
    out = {}
    for name, full, jackknife in (("amplitude", amp, amp_j), ("phase", phase, phase_j),
                                  ("coherence", coh, coh_j)):
        est = from_jackknife(float(full), np.asarray(jackknife, dtype=float),
                             "cross_spectrum_band", "1")
        out[name], out[f"{name}_stderr"] = est.value, est.stderr
    return out


def _spectrum_or_reason(ds, component, mode, n_blocks, quadratures=None, **options):
    try:
        return spontaneous_spectrum(ds, component, mode, n_blocks=n_blocks,
                                    require_peak_fits=False, quadratures=quadratures,
                                    **options), ""
    except AnalysisError as err:
        return None, f"no spectrum: {err}"


def mode_series(ds: xr.Dataset, component: str, mode: int,
                quadratures: dict | None = None) -> np.ndarray:
    """The series of one mode and component: u_hat_<component> [n_time], or with
    `quadratures` ({component: run-file variables}) those stacked [n_quadrature, n_time]."""
    if quadratures is None:
        return ds[f"u_hat_{component}"].sel(mode=mode).values
    return np.stack([ds[name].sel(mode=mode).values for name in quadratures[component]])


def mode_analysis(ds: xr.Dataset, mode1_z: xr.Dataset, n_blocks: int,
                  quadratures: dict | None = None) -> xr.Dataset:
    """The per-mode variables of a spontaneous run's analysis file (contract.analysis_file).

    ds: the run file; mode1_z: its mode-1 u_hat_z spectrum (summary.spontaneous_spectrum, as
    the analysis made it); n_blocks: blocks of the error estimates; quadratures: None (each
    component's u_hat_<c>), or {component: run-file variables} analysed together as the
    quadratures of one mode (a Lees-Edwards run's sin and cos projections; mode_variance is
    then their mean variance). Returns a Dataset with coords mode, component, mode_omega and
    the MODE_ANALYSIS variables, every mode present (NaN and a reason where a mode is not
    measured).
    """
    modes = [int(n) for n in np.atleast_1d(ds["mode"].values)]
    time = ds["time"].values
    dt = float(time[1] - time[0])
    grid = np.linspace(0.0, np.pi / dt, N_PSD)
    shape = (len(modes), len(COMPONENTS))
    fits = {k: np.full(shape, np.nan) for k in ("omega0", "omega0_stderr", "quality",
                                                "quality_stderr")}
    status = np.full(shape, "", dtype=object)
    variance = np.full(shape, np.nan)
    psd = np.full((*shape, N_PSD), np.nan)
    pol = {k: np.full(len(modes), np.nan) for k in ("amplitude", "amplitude_stderr", "phase",
                                                   "phase_stderr", "coherence",
                                                   "coherence_stderr")}
    pol_status = np.full(len(modes), "", dtype=object)
    for i, n in enumerate(modes):
        nperseg_z = None
        for j, c in enumerate(COMPONENTS):
            series = mode_series(ds, c, n, quadratures)
            variance[i, j] = float(np.var(series, axis=-1).mean())
            spec, why = ((mode1_z, "") if (c, n) == ("z", 1)
                         else _spectrum_or_reason(ds, c, n, n_blocks,
                                                  quadratures and quadratures[c]))
            if spec is None:
                status[i, j] = why
                continue
            values, status[i, j] = measured_fit(spec)
            for k, v in values.items():
                fits[k][i, j] = v
            psd[i, j] = np.interp(grid, spec["omega"].values, spec["psd"].values,
                                  right=np.nan)
            if c == "z":
                nperseg_z = int(spec.attrs["setting_welch_nperseg"])
        z = COMPONENTS.index("z")
        if not np.isfinite(fits["omega0"][i, z]):
            pol_status[i] = f"no u_hat_z peak: {status[i, z]}"
            continue
        try:
            res = polarisation(time, mode_series(ds, "z", n, quadratures),
                               mode_series(ds, "x", n, quadratures), nperseg_z,
                               fits["omega0"][i, z], fits["quality"][i, z], n_blocks)
        except AnalysisError as err:
            pol_status[i] = f"no cross-spectrum: {err}"
            continue
        for k, v in res.items():
            pol[k][i] = v
        pol_status[i] = "ok"
    arrays = {
        "mode_omega0": fits["omega0"], "mode_omega0_stderr": fits["omega0_stderr"],
        "mode_quality": fits["quality"], "mode_quality_stderr": fits["quality_stderr"],
        "mode_status": status.astype(str), "mode_variance": variance, "mode_psd": psd,
        **{f"mode_polarisation_{k}": v for k, v in pol.items()
           if not k.startswith("coherence")},
        "mode_coherence": pol["coherence"], "mode_coherence_stderr": pol["coherence_stderr"],
        "mode_polarisation_status": pol_status.astype(str),
    }
    arrays.update({"mode": modes, "component": list(COMPONENTS), "mode_omega": grid})
    return build(MODE_ANALYSIS, arrays, {"mode_n_blocks": int(n_blocks),
                                         "mode_estimator": OSCILLATOR_METHOD})
