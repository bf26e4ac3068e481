"""`granwaves analyse RUN.nc`: the steady-state summary of one run, and its spectrum or
lock-in results (the same functions as the workflow's reduce steps, summary.summarise_run)."""

from __future__ import annotations

import json
import sys

from granwaves.runfile import SPECTRUM_ESTIMATES


def register(sub) -> None:
    p = sub.add_parser("analyse", help="print the steady-state summary of a run file")
    p.add_argument("run", help="run file (netCDF, docs/run-file.md)")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--blocks", type=int, default=None, metavar="N",
                   help="blocks for the spectrum / lock-in errors (default 4 / 8)")
    p.add_argument("--segment-periods", type=float, default=None, metavar="P",
                   help="Welch segment length in periods of omega* (default 28, shortened to "
                   "fit 4 segments in a block)")
    p.set_defaults(func=_analyse)


def _analyse(args) -> int:
    import xarray as xr

    from granwaves.analysis.series import AnalysisError
    from granwaves.analysis.summary import summarise_run

    kwargs = {} if args.blocks is None else {"n_blocks_spectrum": args.blocks,
                                             "n_blocks_lockin": args.blocks}
    if args.segment_periods is not None:
        kwargs["segment_periods"] = args.segment_periods
    try:
        with xr.open_dataset(args.run) as ds:
            summary = summarise_run(ds.load(), **kwargs)
    except (OSError, AnalysisError) as err:
        print(f"granwaves analyse: {args.run}: {err}", file=sys.stderr)
        return 2
    print(json.dumps(summary, indent=2, default=str) if args.json else format_summary(summary))
    return 0


def _pm(est: dict, fmt: str = ".4g") -> str:
    half = est["ci_high"] - est["value"]
    return (f"{est['value']:{fmt}} +- {est['stderr']:{fmt}} (stderr; {est['confidence']:.0%} "
            f"+- {half:{fmt}}, {est['n_blocks']} blocks)")


def format_summary(s: dict) -> str:
    """Human-readable lines of summarise_run's dict."""
    lines = [f"P (wall mean)     {_pm(s['pressure'])}",
             f"mu = tau / P      {_pm(s['mu'])}"]
    for key in ("inertial_number", "kappa_n", "phi_bulk", "phi_global", "shear_rate_bulk",
                "shear_rate_nominal", "number_density"):
        if key in s:
            lines.append(f"{key:<17} {s[key]:.5g}")
    for flag, bad, text in (("stationary", 0, "the run is NOT STATIONARY (first vs second half)"),
                            ("phi_target_missed", 1, "the measured bulk phi MISSED its target")):
        if s.get(flag) == bad:
            lines.append(f"WARNING: {text}")
    if "spectrum" in s:
        sp = s["spectrum"]
        rate = sp["shear_rate_nominal"]
        lines.append(f"spectrum of {sp['signal']} (mode {sp['mode']}), rad per code time; "
                     f"/gamma_dot uses the nominal {rate:.4g}")
        for prefix in (q.name for q in SPECTRUM_ESTIMATES):
            est = {k: sp[f"{prefix}_{k}"] for k in ("stderr", "ci_high", "confidence",
                                                     "n_blocks")}
            est["value"] = sp[prefix]
            ratio = "" if prefix.startswith("quality") else f"  ({sp[prefix] / rate:.4g} gd)"
            lines.append(f"  {prefix:<27} {_pm(est)}{ratio}")
        if sp["omega_star_autocorrelation_status"] != "ok":
            lines.append(f"  autocorrelation: {sp['omega_star_autocorrelation_status']}")
        lines.append(f"  Welch: {sp['setting_welch_window']} window, nperseg "
                     f"{sp['setting_welch_nperseg']} ({sp['setting_welch_segment_duration']:.4g}"
                     f" time), resolution {sp['setting_frequency_resolution']:.4g}")
    if "lockin" in s:
        lines.append(f"lock-in ({s['lockin']['n_blocks']} blocks), |chi| per force density, "
                     "phase alpha of u = |chi| F sin(omega t + alpha)")
        for tone in s["lockin"]["tones"]:
            lines.append(f"  tone omega={tone['angular_frequency']:.5g} along "
                         f"{tone['direction']}, F={tone['forcing_density']:.4g}")
            for c in ("x", "z"):
                r = tone[c]
                lines.append(f"    u_hat_{c}: |chi| {r['chi_amplitude']:.4g} +- "
                             f"{r['chi_amplitude_stderr']:.2g}, alpha {r['phase']:+.3f} +- "
                             f"{r['phase_stderr']:.2g} rad")
    return "\n".join(lines)
