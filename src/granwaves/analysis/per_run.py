"""The analysis of one run file: the one function behind `granwaves analyse` and the
workflow's analyse job (docs/analysis.md, docs/workflow.md).

    analyse_run(ds, estimator, segment_periods, n_blocks, n_blocks_lockin) -> Dataset
        spontaneous run: spectrum with its Welch segment retries and NaN fallback, and the
        study's omega* (`estimator`, or the first defined one of OMEGA_STAR_FALLBACK);
        forced run: lock-in at every tone; both with the steady-state P, tau, mu and the
        record's stationarity (analysis.stationarity).
    choose_omega_star(attrs, estimator) -> (omega*, stderr, estimator used)
    summarise(analysis) -> dict              the same numbers, JSON-able

Frequencies stay in code units [rad per code time] in the analysis file; the bulk and
nominal shear rates are among its attributes, and `summarise` adds omega / gamma_dot with
the bulk rate, as the datasets give it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import xarray as xr

from granwaves.analysis.defaults import (
    DEFAULT_ESTIMATOR,
    DEFAULT_LOCKIN_BLOCKS,
    DEFAULT_SPECTRUM_BLOCKS,
    OMEGA_STAR_ESTIMATORS,
    OMEGA_STAR_FALLBACK,
)
from granwaves.analysis.lees_edwards import (
    LEES_EDWARDS,
    QUADRATURES,
    density_modes,
    is_lees_edwards,
)
from granwaves.analysis.modes import mode_analysis
from granwaves.analysis.series import AnalysisError
from granwaves.analysis.stationarity import record_stationarity
from granwaves.analysis.summary import (
    COMPONENTS,
    forced_response,
    spontaneous_spectrum,
    steady_state,
)
from granwaves.contract.run_file import RUN_SCALARS

STEADY_KEYS = ("pressure", "shear_stress", "mu")
# Attributes of the run file the analysis file keeps, beside RUN_SCALARS.
KEPT_RUN_ATTRS = ("config_json", "gap_height", "cell_length")


def is_forced(ds: xr.Dataset) -> bool:
    """True if the run file has forcing tones."""
    return "forcing_angular_frequency" in ds and ds["forcing_angular_frequency"].size > 0


def check_estimator(estimator: str) -> str:
    """`estimator`, or AnalysisError naming the allowed ones."""
    if estimator not in OMEGA_STAR_ESTIMATORS:
        raise AnalysisError(f"omega_star estimator: {estimator!r}; allowed: one of "
                            f"{list(OMEGA_STAR_ESTIMATORS)}")
    return estimator


def choose_omega_star(attrs: Mapping, estimator: str = DEFAULT_ESTIMATOR
                      ) -> tuple[float, float, str]:
    """(omega*, its standard error) [rad per code time] from a spectrum's attributes, and the
    estimator that gave them: `estimator`, or where it is undefined (NaN) the first defined
    one of OMEGA_STAR_FALLBACK (NaN, NaN and `estimator` if none is)."""
    check_estimator(estimator)
    for name in (estimator, *(e for e in OMEGA_STAR_FALLBACK if e != estimator)):
        key = OMEGA_STAR_ESTIMATORS[name]
        value = float(attrs[key])
        if np.isfinite(value):
            return value, float(attrs[f"{key}_stderr"]), name
    return math.nan, math.nan, estimator


def _spectrum_with_retries(ds: xr.Dataset, segment_periods, n_blocks: int,
                           quadratures: tuple[str, ...] | None = None) -> xr.Dataset:
    """The spectrum at the first segment length (periods of omega*) whose peak fits succeed.

    segment_periods None: analysis.spectra.SEGMENT_PERIODS, shortened where the record cannot
    hold enough segments of it (the slow oscillation of a loose flow). A list is tried in
    order: the Gaussian fit refuses a ragged peak at some segment lengths and not at others
    (a test-cell run at phi 0.77 failed at 16 and 24 periods, fitted at 20 and 32). The
    length used is stored (setting_welch_nperseg) and the refusals in `spectrum_refusals`.
    Where every length is refused, the default length is used with the failed peak fits as
    NaN (reasons in `peak_fit_status`): the ACF's omega* does not need them, and one fragile
    fit must not stop a study (paper cell, phi 0.74: a peak of 4 bins at the longest
    segments 4 blocks of 300 strain hold).
    """
    refusals = []
    tries = [None] if segment_periods is None else np.atleast_1d(segment_periods)
    for periods in tries:
        periods = None if periods is None else float(periods)
        try:
            out = spontaneous_spectrum(ds, n_blocks=n_blocks, segment_periods=periods,
                                       quadratures=quadratures)
            break
        except AnalysisError as err:
            label = "default" if periods is None else f"{periods:g}"
            refusals.append(f"segment_periods={label}: {err}")
    else:
        out = spontaneous_spectrum(ds, n_blocks=n_blocks, require_peak_fits=False,
                                   quadratures=quadratures)
    out.attrs["spectrum_refusals"] = "; ".join(refusals) or "none"
    return out


def analyse_run(ds: xr.Dataset, estimator: str = DEFAULT_ESTIMATOR,
                segment_periods: float | Sequence[float] | None = None,
                n_blocks: int = DEFAULT_SPECTRUM_BLOCKS,
                n_blocks_lockin: int = DEFAULT_LOCKIN_BLOCKS) -> xr.Dataset:
    """The analysis file of one run (docs/workflow.md): spectrum (spontaneous; Welch segments
    of segment_periods periods of omega*, tried in order, n_blocks jackknife groups for the
    errors) or lock-in (forced, n_blocks_lockin blocks), with the steady-state P, tau, mu
    and their block errors (analysis.defaults.DEFAULT_MEAN_BLOCKS), the run's measured
    scalars and its config_json as attributes.

    A Lees-Edwards run (attribute `cell`; analysis.lees_edwards) is analysed mode by mode
    from both quadratures, sin and cos(k_n z), its density modes added, and `cell` kept; a
    wall-cell run's analysis does not change.

    A spontaneous run's analysis also holds the study's omega*: `omega_star`,
    `omega_star_stderr` [rad per code time], `omega_star_estimator` (the estimator that gave
    them) and `omega_star_requested` (`estimator`; they differ where it is undefined for the
    run: choose_omega_star).
    """
    check_estimator(estimator)
    periodic = is_lees_edwards(ds)
    if is_forced(ds):
        out = forced_response(ds, n_blocks=n_blocks_lockin)
    else:
        quadratures = QUADRATURES if periodic else None
        out = _spectrum_with_retries(ds, segment_periods, n_blocks,
                                     quadratures and quadratures["z"])
        value, stderr, used = choose_omega_star(out.attrs, estimator)
        out.attrs.update({"omega_star": value, "omega_star_stderr": stderr,
                          "omega_star_estimator": used, "omega_star_requested": estimator})
        out = out.merge(mode_analysis(ds, out, n_blocks, quadratures),
                        combine_attrs="no_conflicts")
        if periodic:
            out = out.merge(density_modes(ds, n_blocks), combine_attrs="no_conflicts")
    if periodic:  # a forced Lees-Edwards run's lock-in is the wall cell's, on sin(k_1 z)
        out.attrs["cell"] = LEES_EDWARDS
    steady = steady_state(ds)
    for key in STEADY_KEYS:
        out.attrs.update(steady[key].as_dict(key))
    out.attrs.update({k: steady[k] for k in RUN_SCALARS if k in steady})
    out.attrs.update(record_stationarity(ds))
    out.attrs.update({k: ds.attrs[k] for k in KEPT_RUN_ATTRS if k in ds.attrs})
    return out


# ---------------------------------------------------------------------- plain numbers
def _plain(value):
    return value.item() if isinstance(value, np.generic) else value


# The fields of an Estimate besides its value, as attribute suffixes (blocks.Estimate.as_dict).
ESTIMATE_FIELDS = ("stderr", "ci_low", "ci_high", "n_blocks", "estimator", "unit",
                   "confidence")


def _estimate(attrs: Mapping, prefix: str) -> dict:
    return {"value": _plain(attrs[prefix]),
            **{f: _plain(attrs[f"{prefix}_{f}"]) for f in ESTIMATE_FIELDS}}


def summarise(analysis: xr.Dataset) -> dict:
    """An analysis file (analyse_run) as plain numbers (JSON-able).

    Steady state: {pressure, shear_stress, mu: {value, stderr, ci_low, ci_high, ...}} and the
    run scalars. Spontaneous run: "spectrum", its attributes (every estimator with stderr
    and interval, settings, the study's omega* and the estimator used) plus
    "omega_star_over_shear_rate_bulk" and its stderr. Forced run: "lockin", per tone and
    component |chi| and alpha with stderr and interval.
    """
    attrs = {k: _plain(v) for k, v in analysis.attrs.items()}
    out: dict = {k: _estimate(attrs, k) for k in STEADY_KEYS}
    out.update({k: attrs[k] for k in RUN_SCALARS if k in attrs})
    if "tone" in analysis.dims:
        tones = []
        for j in range(analysis.sizes["tone"]):
            tone = {"angular_frequency": float(analysis.angular_frequency[j]),
                    "direction": str(analysis.forcing_direction.values[j]),
                    "forcing_density": float(analysis.forcing_density[j])}
            for c in COMPONENTS:
                sel = analysis.sel(component=c).isel(tone=j)
                tone[c] = {k: float(sel[k]) for k in (
                    "chi_amplitude", "chi_amplitude_stderr", "chi_amplitude_ci_low",
                    "chi_amplitude_ci_high", "phase", "phase_stderr", "phase_ci_low",
                    "phase_ci_high")}
            tones.append(tone)
        out["lockin"] = {"n_blocks": attrs["n_blocks"], "tones": tones}
        return out
    skip = set(out) | {f"{k}_{f}" for k in STEADY_KEYS for f in ESTIMATE_FIELDS} \
        | set(KEPT_RUN_ATTRS) | {"history"}
    spectrum = {k: v for k, v in attrs.items() if k not in skip and not isinstance(v, np.ndarray)}
    rate = float(attrs.get("shear_rate_bulk", math.nan))
    spectrum["omega_star_over_shear_rate_bulk"] = spectrum["omega_star"] / rate
    spectrum["omega_star_over_shear_rate_bulk_stderr"] = spectrum["omega_star_stderr"] / rate
    out["spectrum"] = spectrum
    return out
